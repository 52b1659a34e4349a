//! The workspace's dependency rule (docs/architecture.md): cli -> api -> {render, fpga} ->
//! core, the lab crate may use every library crate, and no runtime crate uses the lab.
//! Read from `cargo metadata`, so a new edge fails here until the rule is changed on purpose.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// Each workspace crate and the workspace crates it may depend on (normal dependencies).
const ALLOWED: &[(&str, &[&str])] = &[
    ("raybeat-core", &[]),
    ("raybeat-render", &["raybeat-core"]),
    ("raybeat-fpga", &["raybeat-core"]),
    ("raybeat-store", &["raybeat-core"]),
    ("raybeat-api", &["raybeat-core", "raybeat-render", "raybeat-fpga", "raybeat-store"]),
    ("raybeat-lab", &["raybeat-core", "raybeat-render", "raybeat-fpga", "raybeat-store", "raybeat-api"]),
    ("raybeat", &["raybeat-core", "raybeat-render", "raybeat-fpga", "raybeat-store", "raybeat-api", "raybeat-lab"]),
];

fn workspace_graph() -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline", "--manifest-path"])
        .arg(crate::support::repo("Cargo.toml"))
        .output()
        .expect("run cargo metadata");
    assert!(out.status.success(), "cargo metadata: {}", String::from_utf8_lossy(&out.stderr));
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("cargo metadata JSON");
    let packages = meta["packages"].as_array().expect("packages");
    let names: BTreeSet<String> = packages.iter().map(|p| p["name"].as_str().unwrap().to_string()).collect();
    packages
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|d| d["kind"].is_null()) // normal dependencies; dev and build ones are not the rule's
                .map(|d| d["name"].as_str().unwrap().to_string())
                .filter(|n| names.contains(n))
                .collect();
            (p["name"].as_str().unwrap().to_string(), deps)
        })
        .collect()
}

#[test]
fn workspace_dependencies_point_one_way_and_no_runtime_crate_uses_the_lab() {
    let graph = workspace_graph();
    let allowed: BTreeMap<&str, BTreeSet<&str>> = ALLOWED.iter().map(|(k, v)| (*k, v.iter().copied().collect())).collect();
    let crates: BTreeSet<&str> = graph.keys().map(String::as_str).collect();
    assert_eq!(crates, allowed.keys().copied().collect(), "the workspace's crates changed: update ALLOWED and docs/architecture.md");
    for (krate, deps) in &graph {
        for d in deps {
            assert!(allowed[krate.as_str()].contains(d.as_str()), "{krate} depends on {d}, against the rule in docs/architecture.md");
        }
    }
    for runtime in ["raybeat-core", "raybeat-render", "raybeat-fpga", "raybeat-store", "raybeat-api"] {
        assert!(!graph[runtime].contains("raybeat-lab"), "{runtime} uses the lab crate");
    }
}
