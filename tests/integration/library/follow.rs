//! The library follows the folder: a changed file is re-analysed, a touched one (same
//! bytes) is not, a deleted one disappears, a new one is added; a corrupt file is failed
//! with its reason and blocks nothing; the song a client plays jumps the queue and has
//! frames before its analysis ends.

use super::{open, settle, write_song};
use raybeat_store::{SongKind, Status};
use std::time::{Duration, Instant};

#[test]
fn changed_touched_deleted_and_new_files_are_followed() {
    let dir = tempfile::tempdir().unwrap();
    let (music, data) = (dir.path().join("music"), dir.path().join("data"));
    std::fs::create_dir_all(&music).unwrap();
    for (i, name) in ["a", "b", "c"].iter().enumerate() {
        write_song(&music.join(format!("{name}.wav")), 5.0 * i as f64, 4.0);
    }
    let lib = open(&data, 2);
    raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    settle(&lib, Duration::from_secs(120));
    let hash_a = lib.row("a").unwrap().hash;
    assert_eq!(lib.analyses_started(), 3);

    write_song(&music.join("a.wav"), 30.0, 5.0); // new content
    let b = music.join("b.wav");
    let bytes = std::fs::read(&b).unwrap();
    std::fs::remove_file(&b).unwrap();
    std::fs::write(&b, &bytes).unwrap(); // same bytes, new modification time
    let f = std::fs::File::options().write(true).open(&b).unwrap();
    f.set_modified(std::time::SystemTime::now() + Duration::from_secs(5)).unwrap();
    std::fs::remove_file(music.join("c.wav")).unwrap();
    write_song(&music.join("d.wav"), 50.0, 4.0);

    let r = raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    assert_eq!((r.changed, r.unchanged, r.removed, r.added), (1, 1, 1, 1), "{r:?}");
    assert!(lib.row("c").is_none(), "a deleted file leaves the library");
    settle(&lib, Duration::from_secs(120));
    let t0 = Instant::now();
    while lib.analyses_started() < 5 {
        assert!(t0.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(50));
    }
    settle(&lib, Duration::from_secs(120));
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(lib.analyses_started(), 5, "a and d analysed; b (same bytes) not");
    let a = lib.row("a").unwrap();
    assert_ne!(a.hash, hash_a);
    assert!((a.duration_s.unwrap() - 5.0).abs() < 0.01, "the new a is 5 s long");
    assert_eq!(lib.row("d").unwrap().status, Status::Ready);
    drop(lib);
    let lib = open(&data, 1);
    assert!(lib.row("c").is_none(), "the deletion was stored");
    assert_eq!(lib.rows().len(), 3);
}

#[test]
fn a_corrupt_file_is_failed_with_its_reason_and_blocks_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (music, data) = (dir.path().join("music"), dir.path().join("data"));
    std::fs::create_dir_all(&music).unwrap();
    std::fs::write(music.join("broken.mp3"), b"ID3 this is not an mp3 at all, only words").unwrap();
    std::fs::write(music.join("empty.flac"), b"").unwrap();
    write_song(&music.join("good.wav"), 0.0, 3.0);
    let lib = open(&data, 1);
    raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    settle(&lib, Duration::from_secs(120));
    assert_eq!(lib.row("good").unwrap().status, Status::Ready);
    for id in ["broken", "empty"] {
        let r = lib.row(id).unwrap();
        assert_eq!(r.status, Status::Failed, "{id}");
        let why = r.error.unwrap();
        assert!(why.contains(id), "the reason names the file: {why}");
    }
    // Failed songs are not retried at every start, only when their file changes.
    drop(lib);
    let lib = open(&data, 1);
    raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(lib.analyses_started(), 0);
}

#[test]
fn the_played_song_jumps_the_queue_and_has_frames_before_its_analysis_ends() {
    let dir = tempfile::tempdir().unwrap();
    let (music, data) = (dir.path().join("music"), dir.path().join("data"));
    std::fs::create_dir_all(&music).unwrap();
    for i in 0..6 {
        write_song(&music.join(format!("queued-{i}.wav")), 0.0, 20.0);
    }
    // The song played: the whole demo, sorted last in the queue.
    write_song(&music.join("zz-played.wav"), 0.0, 88.0);
    let lib = open(&data, 1);
    raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    lib.prioritise("zz-played");
    let t0 = Instant::now();
    let mut saw_growing = false;
    // How many queued songs had left the queue when the played one started. The play lane
    // runs beside the worker, so on a loaded machine the six short songs may well *finish*
    // before the long played one; what jumping the queue means is that it *starts* at once.
    let mut started_ahead: Option<usize> = None;
    loop {
        let row = lib.row("zz-played").unwrap();
        if started_ahead.is_none() && row.status != Status::Queued {
            let left = lib.rows().iter().filter(|r| r.id != "zz-played" && r.status != Status::Queued).count();
            started_ahead = Some(left);
        }
        if row.status == Status::Ready {
            break;
        }
        if let (Status::Analyzing(_), Some(mut c)) = (&row.status, lib.frames("zz-played")) {
            if let Some(f) = c.frame_at(0.5, 60.0) {
                assert_eq!(f.index, 30);
                saw_growing = true;
            }
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "not analysed");
        std::thread::sleep(Duration::from_millis(5));
    }
    let ahead = started_ahead.unwrap();
    assert!(ahead <= 2, "{ahead} queued songs had started or finished before the played one started: it did not jump the queue");
    assert!(saw_growing, "no frames were served while the played song was analysed");
}

#[test]
fn a_songs_title_artist_album_and_track_come_from_its_tags() {
    if std::process::Command::new("ffmpeg").arg("-version").output().is_err() {
        eprintln!("SKIPPED: ffmpeg not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (music, data) = (dir.path().join("music"), dir.path().join("data"));
    std::fs::create_dir_all(&music).unwrap();
    let wav = dir.path().join("src.wav");
    write_song(&wav, 10.0, 3.0);
    let st = std::process::Command::new("ffmpeg")
        .args(["-loglevel", "error", "-y", "-i"])
        .arg(&wav)
        .args(["-c:a", "libmp3lame", "-metadata", "title=Café del Mar", "-metadata", "artist=Energy 52", "-metadata", "album=Ibiza", "-metadata", "track=7"])
        .arg(music.join("01 file name.mp3"))
        .status()
        .unwrap();
    assert!(st.success());
    let lib = open(&data, 1);
    raybeat_store::scan(&lib, &music, SongKind::Library).unwrap();
    settle(&lib, Duration::from_secs(120));
    let r = lib.row("01-file-name").expect("the id comes from the file name");
    assert_eq!(r.status, Status::Ready, "{:?}", r.error);
    assert_eq!(r.title, "Café del Mar");
    assert_eq!((r.artist.as_deref(), r.album.as_deref(), r.track), (Some("Energy 52"), Some("Ibiza"), Some(7)));
    assert_eq!(r.container.map(|c| c.extension()), Some("mp3"));
}
