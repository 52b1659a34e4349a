//! What the integration tests share.
//!
//! * [`server`]  an API server state in a temporary folder
//! * [`signals`] synthetic audio with exact ground truth (clicks, tones)
//! * [`render`]  one renderer per process on the software adapter, golden-image comparison
//! * [`repo`], [`in_own_process`] paths in this repository; a test run alone in a child process
#![allow(dead_code)]

pub mod render;
pub mod server;
pub mod signals;

use std::path::PathBuf;
use std::process::Command;

/// A path in this repository.
pub fn repo(rel: &str) -> PathBuf {
    raybeat_core::source_tree().join(rel)
}

/// For a test that must have the process to itself (it changes the environment, or measures
/// the process's memory): in the test run, starts this test binary again with only `test`
/// (its path without the crate, e.g. `audio::memory::name`) and `env`, asserts the child
/// passed, and returns false; in that child it returns true and the caller runs the body.
pub fn in_own_process(test: &str, env: &[(&str, &str)]) -> bool {
    const MARK: &str = "RAYBEAT_TEST_ALONE";
    if std::env::var(MARK).as_deref() == Ok(test) {
        return true;
    }
    let exe = std::env::current_exe().expect("the test binary's path");
    let out = Command::new(exe)
        .args([test, "--exact", "--test-threads=1", "--nocapture"])
        .env(MARK, test)
        .envs(env.iter().copied())
        .output()
        .expect("start the test binary again");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{test} in its own process failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("1 passed"), "{test}: the child process ran no test:\n{stdout}");
    false
}
