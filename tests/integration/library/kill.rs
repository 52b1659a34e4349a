//! Nothing lost: `kill -9` of a scan leaves every song that was ready still ready, and a
//! database that passes `PRAGMA integrity_check`; the next run finishes the rest.

use super::{open, settle, write_song};
use raybeat_store::db::Db;
use raybeat_store::Status;
use std::collections::BTreeSet;
use std::time::{Duration, Instant};

#[test]
fn kill_9_during_a_scan_loses_no_ready_song() {
    let dir = tempfile::tempdir().unwrap();
    let (music, data) = (dir.path().join("music"), dir.path().join("data"));
    std::fs::create_dir_all(&music).unwrap();
    write_song(&music.join("song-00.wav"), 0.0, 12.0);
    for i in 1..24 {
        // Hard links: 24 songs, one file's worth of disk.
        std::fs::hard_link(music.join("song-00.wav"), music.join(format!("song-{i:02}.wav"))).unwrap();
    }
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_raybeat"))
        .args(["library", "scan"])
        .arg(&music)
        .arg("--data")
        .arg(&data)
        .args(["--workers", "2"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let db_path = data.join("library.sqlite");
    let t0 = Instant::now();
    let ready_before: BTreeSet<String> = loop {
        assert!(t0.elapsed() < Duration::from_secs(120), "the scan made no progress");
        std::thread::sleep(Duration::from_millis(20));
        let Ok(db) = Db::open(&db_path) else { continue };
        let Ok(rows) = db.all_songs() else { continue };
        let ready: BTreeSet<String> = rows.iter().filter(|r| r.status == Status::Ready).map(|r| r.id.clone()).collect();
        if ready.len() >= 3 {
            break ready;
        }
    };
    child.kill().unwrap(); // SIGKILL
    let _ = child.wait();
    let db = Db::open(&db_path).unwrap();
    assert_eq!(db.integrity_check().unwrap(), "ok");
    let rows = db.all_songs().unwrap();
    let ready_after: BTreeSet<String> = rows.iter().filter(|r| r.status == Status::Ready).map(|r| r.id.clone()).collect();
    assert!(ready_after.is_superset(&ready_before), "ready before the kill: {ready_before:?}, after: {ready_after:?}");
    assert!(ready_after.len() < 24, "the kill came too late to test anything");
    for id in &ready_after {
        assert!(!db.load_blocks(id).unwrap().is_empty(), "{id} is ready without frames");
    }
    drop(db);
    let lib = open(&data, 2);
    settle(&lib, Duration::from_secs(300));
    assert_eq!(lib.analyses_started(), 24 - ready_after.len(), "only the songs not ready were analysed again");
    assert!(lib.rows().iter().all(|r| r.status == Status::Ready));
}
