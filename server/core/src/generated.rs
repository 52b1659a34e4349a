//! Files generated from the Rust definitions and committed for the page
//! (`web/src/generated/`): each is pinned by a test that regenerates it in memory and fails
//! when the committed copy differs. `BLESS=1` makes the test write the file instead, as the
//! golden images do.

/// A generated TypeScript file: `header`, then each declaration (ts-rs output, each ending
/// in a blank line), with the trailing spaces ts-rs leaves after each `{ ` removed and one
/// newline at the end.
pub fn typescript_file(header: &str, decls: impl IntoIterator<Item = String>) -> String {
    let mut s = header.to_string();
    s.extend(decls);
    s.trim_end().lines().map(|l| format!("{}\n", l.trim_end())).collect()
}

/// Compares `text` with the committed file at `path` (relative to the repository root); with
/// `BLESS=1` writes it instead. `regenerate` is the command that rewrites it (put in the
/// failure message). Panics on a difference or a missing file: for tests only.
pub fn check_or_bless(path: &str, text: &str, regenerate: &str) {
    let full = crate::source_tree().join(path);
    if std::env::var("BLESS").as_deref() == Ok("1") {
        if let Some(dir) = full.parent() {
            std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("create {}: {e}", dir.display()));
        }
        std::fs::write(&full, text).unwrap_or_else(|e| panic!("write {}: {e}", full.display()));
        return;
    }
    let committed = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{path}: {e}; generate it with `BLESS=1 {regenerate}`"));
    if committed != text {
        let line = committed.lines().zip(text.lines()).position(|(a, b)| a != b).unwrap_or(committed.lines().count().min(text.lines().count()));
        panic!(
            "{path} differs from what the Rust definitions generate (first at line {}):\n  committed: {:?}\n  generated: {:?}\nregenerate it with `BLESS=1 {regenerate}` and commit it",
            line + 1,
            committed.lines().nth(line).unwrap_or("<end of file>"),
            text.lines().nth(line).unwrap_or("<end of file>"),
        );
    }
}
