//! Shader composition checks that need no GPU adapter: every pass of every scene composes
//! from the manifest and validates with naga; the WGSL `Globals` struct, reflected by naga,
//! matches the Rust layout field for field; the manifest's bindings match the globals each
//! module declares; each scene's P_* constants match its catalog parameter order.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use raybeat_render::shaders::{compose, compose_without_stats, manifest, PassDef, FILES};
use raybeat_render::uniforms::{FIELDS, GLOBALS_SIZE};
use raybeat_core::scene::{catalog, SceneDef};

fn parse_and_validate(pass: &PassDef, scene: Option<&SceneDef>) -> naga::Module {
    validate_source(pass, scene, &compose(pass, scene).unwrap(), "")
}

fn validate_source(pass: &PassDef, scene: Option<&SceneDef>, src: &str, variant: &str) -> naga::Module {
    let label = format!("{} / {}{variant}", pass.name, scene.map(|s| s.name.as_str()).unwrap_or("-"));
    let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(src)));
    Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(src)));
    assert!(module.entry_points.iter().any(|e| e.name == pass.entry), "{label}: no entry point {}", pass.entry);
    module
}

fn each_pass() -> Vec<(&'static PassDef, Option<&'static SceneDef>)> {
    let m = manifest();
    let mut out = Vec::new();
    for pass in m.passes.iter().chain(&m.tools) {
        if pass.per_scene {
            for s in &catalog().scenes {
                out.push((pass, Some(s)));
            }
        } else {
            out.push((pass, None));
        }
    }
    out
}

#[test]
fn every_pass_of_every_scene_composes_and_validates_with_naga() {
    let all = each_pass();
    assert!(all.len() >= 9 * 3 + 4);
    for (pass, scene) in all {
        parse_and_validate(pass, scene);
    }
}

/// The page's variant (manifest `stats_off`): every pass that counts composes with the no-op
/// counters instead, validates, keeps its entry point and bindings, and holds no barrier or
/// atomic (what made it slow on SwiftShader).
#[test]
fn every_pass_composed_without_stats_validates_and_counts_nothing() {
    let off = &manifest().stats_off;
    let mut replaced = 0;
    for (pass, scene) in each_pass() {
        let src = compose_without_stats(pass, scene).unwrap();
        let module = validate_source(pass, scene, &src, " without stats");
        if !pass.files.contains(&off.file) {
            assert_eq!(src, compose(pass, scene).unwrap(), "{}: a pass without the counters composes the same", pass.name);
            continue;
        }
        replaced += 1;
        assert!(src.contains(&format!("// ---- shaders/{} ----", off.with_file)) && !src.contains(&format!("// ---- shaders/{} ----", off.file)), "{}", pass.name);
        assert!(!src.contains("workgroupBarrier") && !src.contains("atomicAdd"), "{}: the page's variant still synchronises", pass.name);
        assert!(module.global_variables.iter().any(|(_, v)| v.name.as_deref() == Some("stats")), "{}: the stats binding stays declared", pass.name);
    }
    assert!(replaced >= 3 * 9, "cone, march and aa of every scene count: {replaced}");
}

#[test]
fn a_scene_pipeline_contains_only_its_own_scene_file() {
    let march = manifest().pass("march").unwrap();
    for s in &catalog().scenes {
        let src = compose(march, Some(s)).unwrap();
        let scene_files: Vec<&str> = src.lines().filter(|l| l.starts_with("// ---- shaders/scenes/")).collect();
        assert_eq!(scene_files, [format!("// ---- shaders/{} ----", s.file)], "{}", s.name);
    }
}

#[test]
fn globals_struct_reflected_by_naga_matches_the_rust_layout() {
    let module = parse_and_validate(manifest().pass("tonemap").unwrap(), None);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, ty) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some("Globals")).expect("struct Globals");
    let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("Globals is not a struct") };
    assert_eq!(*span as usize, GLOBALS_SIZE, "struct size");
    assert_eq!(layouter[handle].size as usize, GLOBALS_SIZE);
    assert_eq!(members.len(), FIELDS.len(), "field count");
    for (m, f) in members.iter().zip(FIELDS) {
        assert_eq!(m.name.as_deref(), Some(f.name), "field order");
        assert_eq!(m.offset as usize, f.offset, "offset of {}", f.name);
        assert_eq!(layouter[m.ty].size as usize, f.size, "size of {}", f.name);
    }
}

fn binding_matches(kind: &str, format: Option<&str>, var: &naga::GlobalVariable, module: &naga::Module) -> bool {
    use naga::{AddressSpace, ImageClass, StorageAccess, TypeInner};
    match (kind, var.space, &module.types[var.ty].inner) {
        ("uniform", AddressSpace::Uniform, _) => true,
        ("storage_read", AddressSpace::Storage { access }, _) => access == StorageAccess::LOAD,
        ("storage_read_write", AddressSpace::Storage { access }, _) => access.contains(StorageAccess::STORE),
        ("texture_float", AddressSpace::Handle, TypeInner::Image { class: ImageClass::Sampled { kind: naga::ScalarKind::Float, multi: false }, .. }) => true,
        ("storage_texture_write", AddressSpace::Handle, TypeInner::Image { class: ImageClass::Storage { format: f, access }, .. }) => {
            let want = match format {
                Some("rgba8unorm") => naga::StorageFormat::Rgba8Unorm,
                _ => naga::StorageFormat::Rgba16Float,
            };
            *f == want && access.contains(StorageAccess::STORE)
        }
        _ => false,
    }
}

#[test]
fn manifest_bindings_match_the_resources_each_module_declares() {
    for (pass, scene) in each_pass() {
        let module = parse_and_validate(pass, scene);
        let bound: Vec<&naga::GlobalVariable> = module.global_variables.iter().map(|(_, v)| v).filter(|v| v.binding.is_some()).collect();
        assert_eq!(bound.len(), pass.bindings.len(), "{}: declared bindings", pass.name);
        for b in &pass.bindings {
            let var = bound
                .iter()
                .find(|v| v.binding.as_ref().map(|r| (r.group, r.binding)) == Some((0, b.binding)))
                .unwrap_or_else(|| panic!("{}: no global at binding {}", pass.name, b.binding));
            assert_eq!(var.name.as_deref(), Some(b.name.as_str()), "{}: name at binding {}", pass.name, b.binding);
            assert!(binding_matches(&b.kind, b.format.as_deref(), var, &module), "{}: {} is not {}", pass.name, b.name, b.kind);
        }
    }
}

#[test]
fn scene_param_constants_match_the_catalog_order() {
    let lip = manifest().pass("lipschitz").unwrap();
    for s in &catalog().scenes {
        let module = parse_and_validate(lip, Some(s));
        let mut found = 0;
        for (_, c) in module.constants.iter() {
            let Some(name) = c.name.as_deref().and_then(|n| n.strip_prefix("P_")) else { continue };
            let naga::Expression::Literal(naga::Literal::U32(v)) = module.global_expressions[c.init] else {
                panic!("{}: P_{name} is not a u32 literal", s.name)
            };
            let idx = s.param_index(&name.to_ascii_lowercase()).unwrap_or_else(|| panic!("{}: P_{name} has no catalog param", s.name));
            assert_eq!(v as usize, idx, "{}: P_{name}", s.name);
            found += 1;
        }
        assert_eq!(found, s.params.len(), "{}: every catalog param has a P_ constant", s.name);
    }
}

#[test]
fn embedded_shader_table_lists_exactly_the_wgsl_files_on_disk() {
    let root = crate::support::repo("shaders");
    let mut on_disk = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/");
            if p.is_dir() {
                if rel != "fpga" {
                    stack.push(p);
                }
            } else if rel.ends_with(".wgsl") {
                on_disk.push(rel);
            }
        }
    }
    on_disk.sort();
    let mut table: Vec<String> = FILES.iter().map(|(p, _)| p.to_string()).collect();
    table.sort();
    assert_eq!(table, on_disk);
    for s in &catalog().scenes {
        assert!(FILES.iter().any(|(p, _)| *p == s.file), "{} not embedded", s.file);
    }
}

#[test]
fn manifest_states_the_globals_size_the_page_must_allocate() {
    let raw: serde_json::Value = serde_json::from_str(raybeat_render::shaders::MANIFEST_JSON).unwrap();
    assert_eq!(raw["resources"]["globals"]["size"].as_u64(), Some(GLOBALS_SIZE as u64));
}

/// One line per dispatch of the manifest's passes (and tools): what each declared binding
/// binds and how the dispatch is sized, by `Manifest::resolve` (the rule the renderer binds
/// by). web/tests/compose.test.ts writes the same lines with the page's `resolveRef`.
fn bind_plan() -> String {
    use raybeat_render::shaders::Dispatch;
    let m = manifest();
    let name = |r: &raybeat_render::shaders::ResourceRef, i: Option<u32>| match m.resolve(r, i).unwrap() {
        (n, Some(k)) => format!("{n}[{k}]"),
        (n, None) => n.to_string(),
    };
    let mut out = String::new();
    for pass in m.passes.iter().chain(&m.tools) {
        for i in m.iterations(pass).unwrap() {
            out.push_str(&pass.name);
            if let Some(i) = i {
                out.push_str(&format!(" i={i}"));
            }
            if let Some(w) = &pass.when {
                out.push_str(&format!(" when {}[{}]", w.globals, w.component));
                if w.equals != 1.0 {
                    out.push_str(&format!("={}", w.equals));
                }
            }
            out.push(':');
            for b in &pass.bindings {
                out.push_str(&format!(" @{} {}={}", b.binding, b.name, name(&b.resource, i)));
            }
            let dispatch = match &pass.dispatch {
                Dispatch::SizeOf(r) => format!("size_of {}", name(r, i)),
                Dispatch::Given(what) => format!("given {what}"),
                Dispatch::Indirect(r) => format!("indirect {}", name(r, i)),
            };
            let [x, y, z] = pass.workgroup;
            out.push_str(&format!("; dispatch {dispatch}; workgroup {x}x{y}x{z}\n"));
        }
    }
    out
}

/// The manifest's structured bindings resolve, for every dispatch of a frame, to the
/// resources the renderers bound by hand before issue 17 (tests/vectors/bind_plan.txt; the
/// page's test compares its own resolution with the same file).
#[test]
fn manifest_bindings_resolve_to_the_documented_bind_plan() {
    let want = std::fs::read_to_string(crate::support::repo("tests/vectors/bind_plan.txt")).unwrap();
    assert_eq!(bind_plan(), want);
}

#[test]
fn manifest_names_only_declared_resources_and_globals_fields() {
    use raybeat_render::shaders::Dispatch;
    let m = manifest();
    assert!(m.bloom_levels >= 2, "the bloom chain needs a down and an up level");
    for pass in m.passes.iter().chain(&m.tools) {
        for b in &pass.bindings {
            let def = m.resource(&b.resource.name).unwrap_or_else(|e| panic!("{}: {e}", pass.name));
            assert_eq!(b.is_buffer(), def.kind == "buffer", "{}: binding {} ({}) names {} ({})", pass.name, b.binding, b.kind, b.resource.name, def.kind);
        }
        if let Some(w) = &pass.when {
            let f = raybeat_render::uniforms::field(&w.globals).unwrap_or_else(|| panic!("{}: no Globals field {}", pass.name, w.globals));
            assert!(w.component < f.size / 4, "{}: {}[{}]", pass.name, w.globals, w.component);
        }
        if let Some(r) = &pass.repeat {
            assert_eq!(m.resource(&r.over).unwrap().kind, "texture_chain", "{}: repeat over {}", pass.name, r.over);
        }
        if let Dispatch::Indirect(r) = &pass.dispatch {
            assert_eq!(m.resource(&r.name).unwrap().kind, "buffer", "{}: indirect dispatch from {}", pass.name, r.name);
        }
        let tool = m.tools.iter().any(|t| t.name == pass.name);
        assert_eq!(matches!(pass.dispatch, Dispatch::Given(_)), tool, "{}: only tools have a caller-given dispatch", pass.name);
    }
}
