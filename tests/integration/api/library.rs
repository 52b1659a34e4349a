//! The library through the REST API: search, sort and paging with totals, their errors,
//! the library's counts, a rescan, and the folder watched while the server runs.

use crate::library::write_song;
use crate::support::server as common;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use common::{call, get, json};
use std::time::{Duration, Instant};

async fn settled(state: &raybeat_api::AppState, total: u64) -> serde_json::Value {
    let t0 = Instant::now();
    loop {
        let (_, _, body) = call(state, get("/api/library")).await;
        let s = json(&body);
        if s["total"] == total && s["ready"].as_u64().unwrap() + s["failed"].as_u64().unwrap() == total && s["scanning"] == false {
            return s;
        }
        assert!(t0.elapsed() < Duration::from_secs(180), "library not settled: {s}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test]
async fn songs_are_searched_sorted_and_paged_with_totals() {
    let dir = tempfile::tempdir().unwrap();
    let music = dir.path().join("music");
    std::fs::create_dir_all(&music).unwrap();
    // The demo's sections: happy at 124 BPM, sad at 80, angry at 160.
    write_song(&music.join("happy part.wav"), 4.0, 12.0);
    write_song(&music.join("sad part.wav"), 40.0, 12.0);
    write_song(&music.join("angry part.wav"), 66.0, 12.0);
    let state = common::state_in(dir.path(), |c| c.music_dir = Some(music.clone()));
    let status = settled(&state, 4).await;
    assert_eq!(status["failed"], 0);

    let page = |q: &str| {
        let state = state.clone();
        let q = q.to_string();
        async move {
            let (code, _, body) = call(&state, get(&format!("/api/songs?{q}"))).await;
            assert_eq!(code, StatusCode::OK, "{q}: {}", String::from_utf8_lossy(&body));
            json(&body)
        }
    };
    let all = page("sort=bpm&order=desc").await;
    assert_eq!(all["total"], 4);
    let ids: Vec<&str> = all["songs"].as_array().unwrap().iter().map(|s| s["id"].as_str().unwrap()).collect();
    let bpms: Vec<f64> = all["songs"].as_array().unwrap().iter().map(|s| s["tempo_bpm"].as_f64().unwrap()).collect();
    assert!(bpms.windows(2).all(|w| w[0] >= w[1]), "{ids:?} {bpms:?}");
    assert_eq!(ids[0], "angry-part", "{ids:?} {bpms:?}");
    let row = &all["songs"][0];
    for field in ["key", "camelot", "mood", "duration_s", "tempo_bpm"] {
        assert!(!row[field].is_null(), "{field} missing: {row}");
    }
    // Search: every word must match, '+' decodes as a space.
    let found = page("q=SAD+part").await;
    assert_eq!(found["total"], 1);
    assert_eq!(found["songs"][0]["id"], "sad-part");
    let by_camelot = page(&format!("q={}", row["camelot"].as_str().unwrap())).await;
    assert!(by_camelot["songs"].as_array().unwrap().iter().any(|s| s["id"] == "angry-part"));
    // Paging: the total stays, the page moves; past the end an empty page.
    let p2 = page("sort=title&offset=1&limit=2").await;
    assert_eq!((p2["total"].as_u64(), p2["songs"].as_array().unwrap().len()), (Some(4), 2));
    let past = page("offset=50").await;
    assert_eq!((past["total"].as_u64(), past["songs"].as_array().unwrap().len()), (Some(4), 0));
    // Detail: the mood timeline and the beats.
    let (_, _, body) = call(&state, get("/api/songs/sad-part")).await;
    let d = json(&body);
    assert!(d["mood_detail"]["timeline"].as_array().is_some_and(|t| !t.is_empty()), "{d}");
    assert!(d["beat_times"].as_array().is_some_and(|b| b.len() > 5));

    for (q, field) in [("sort=loudness", "sort"), ("order=up", "order"), ("limit=0", "limit"), ("limit=501", "limit")] {
        let (code, _, body) = call(&state, get(&format!("/api/songs?{q}"))).await;
        assert_eq!(code, StatusCode::UNPROCESSABLE_ENTITY, "{q}");
        assert_eq!(json(&body)["error"]["field"], field, "{q}");
    }
    let (code, _, _) = call(&state, get("/api/songs?colour=red")).await;
    assert_eq!(code, StatusCode::BAD_REQUEST, "unknown query parameters are refused");
}

#[tokio::test]
async fn the_music_folder_is_watched_and_can_be_rescanned() {
    let dir = tempfile::tempdir().unwrap();
    let music = dir.path().join("music");
    std::fs::create_dir_all(music.join("new album")).unwrap();
    write_song(&music.join("first.wav"), 0.0, 3.0);
    let state = common::state_in(dir.path(), |c| c.music_dir = Some(music.clone()));
    settled(&state, 2).await;
    // Copied in while the server runs: found by the watcher, no request needed.
    write_song(&music.join("new album/second.wav"), 20.0, 3.0);
    settled(&state, 3).await;
    std::fs::remove_file(music.join("first.wav")).unwrap();
    settled(&state, 2).await;
    let rescan = Request::builder().method("POST").uri("/api/library/rescan").body(Body::empty()).unwrap();
    let (code, _, body) = call(&state, rescan).await;
    assert_eq!(code, StatusCode::ACCEPTED, "{}", String::from_utf8_lossy(&body));
    settled(&state, 2).await;

    let plain = common::state_with(1 << 20, false);
    let rescan = Request::builder().method("POST").uri("/api/library/rescan").body(Body::empty()).unwrap();
    assert_eq!(call(&plain.state, rescan).await.0, StatusCode::CONFLICT, "no --music folder: nothing to rescan");
}
