//! Watching the music folder while the server runs: any change under it schedules a rescan
//! (debounced, so copying an album in is one scan, not one per file). The scan itself
//! decides what changed, so a missed or merged event costs nothing but a later rescan.

use crate::library::Library;
use crate::row::SongKind;
use crate::scan;
use notify::{RecursiveMode, Watcher};
use std::path::PathBuf;
use std::sync::{mpsc, Weak};
use std::time::Duration;

/// Quiet time after the last event before the rescan starts.
pub const DEBOUNCE: Duration = Duration::from_secs(2);

/// Starts watching `dir`; the watcher lives as long as the library. Errors (inotify limits,
/// say) are returned so the server can say that changes need `POST /api/library/rescan`.
pub fn watch(lib: Weak<Library>, dir: PathBuf) -> notify::Result<()> {
    let (tx, rx) = mpsc::channel::<()>();
    let mut watcher = notify::recommended_watcher(move |ev: notify::Result<notify::Event>| {
        if ev.is_ok_and(|e| !e.kind.is_access()) {
            let _ = tx.send(());
        }
    })?;
    watcher.watch(&dir, RecursiveMode::Recursive)?;
    std::thread::Builder::new()
        .name("library-watch".into())
        .spawn(move || {
            let _keep = watcher;
            while rx.recv().is_ok() {
                // Drain until the folder is quiet for DEBOUNCE.
                while rx.recv_timeout(DEBOUNCE).is_ok() {}
                let Some(lib) = lib.upgrade() else { return };
                match scan::scan(&lib, &dir, SongKind::Library) {
                    Ok(r) if r.added + r.changed + r.removed > 0 => tracing::info!("{}: {} added, {} changed, {} removed", dir.display(), r.added, r.changed, r.removed),
                    Ok(_) => {}
                    Err(e) => tracing::warn!("rescan of {} failed: {e}", dir.display()),
                }
            }
        })
        .map_err(notify::Error::io)?;
    Ok(())
}
