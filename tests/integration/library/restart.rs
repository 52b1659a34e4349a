//! Analysed once: a restart serves every ready song as stored and analyses nothing; an
//! older analysis version is redone in the background while the old result is served.

use super::{open, settle, write_song};
use raybeat_store::{SongKind, Status};
use std::time::Duration;

#[test]
fn a_restart_serves_every_ready_song_and_analyses_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (music, data) = (dir.path().join("music"), dir.path().join("data"));
    std::fs::create_dir_all(music.join("artist/album")).unwrap();
    write_song(&music.join("one.wav"), 0.0, 6.0);
    write_song(&music.join("artist/album/two.wav"), 40.0, 6.0);
    let lib = open(&data, 2);
    let report = raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    assert_eq!((report.files, report.added), (2, 2), "found recursively");
    settle(&lib, Duration::from_secs(120));
    assert_eq!(lib.analyses_started(), 2);
    let before: Vec<_> = lib.rows();
    assert!(before.iter().all(|r| r.status == Status::Ready && r.result.is_some() && r.hash.is_some()), "{before:?}");
    let frame_before = lib.frames("two").unwrap().frame_at(3.0, 60.0).unwrap();
    drop(lib);

    let lib = open(&data, 2);
    // Ready from the first moment: nothing waits for an analysis.
    let after = lib.rows();
    assert_eq!(after, before);
    let report = raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    assert_eq!((report.unchanged, report.added, report.changed), (2, 0, 0));
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(lib.analyses_started(), 0, "a restart re-analysed songs");
    assert_eq!(lib.frames("two").unwrap().frame_at(3.0, 60.0).unwrap(), frame_before, "the stored frames are served");
    assert_eq!(lib.db().integrity_check().unwrap(), "ok");
}

#[test]
fn a_result_of_another_analyser_version_is_redone_and_served_until_then() {
    let dir = tempfile::tempdir().unwrap();
    let (music, data) = (dir.path().join("music"), dir.path().join("data"));
    std::fs::create_dir_all(&music).unwrap();
    write_song(&music.join("song.wav"), 10.0, 8.0);
    let lib = open(&data, 1);
    raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    settle(&lib, Duration::from_secs(120));
    let old_key = lib.row("song").unwrap().analysis_key.unwrap();
    drop(lib);

    // Other analyser settings make another key: the stored result is out of date.
    let mut cfg = raybeat_store::StoreConfig::new(data.clone(), raybeat_core::audio::AnalyzerConfig { fps: 30.0, ..Default::default() });
    cfg.workers = 1;
    let lib = raybeat_store::Library::open(cfg).unwrap();
    assert_ne!(lib.analysis_key(), old_key);
    let row = lib.row("song").unwrap();
    assert_eq!(row.status, Status::Ready, "the old result is served while it is redone");
    assert!(lib.frames("song").is_some());
    settle(&lib, Duration::from_secs(120));
    let t0 = std::time::Instant::now();
    while lib.row("song").unwrap().analysis_key.as_deref() != Some(lib.analysis_key()) {
        assert!(t0.elapsed() < Duration::from_secs(120), "not redone");
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(lib.analyses_started(), 1);
    // 30 frames a second now: frame 45 is at 1.5 s.
    assert_eq!(lib.frames("song").unwrap().frame_at(1.5, 30.0).unwrap().index, 45);
}
