//! The router driven directly (no socket): REST behaviour, errors and persistence.

use crate::support::server as common;
use common::{call, get, json, json_req, multipart};

use axum::body::Body;
use axum::http::{Request, StatusCode};
use raybeat_api::ROUTES;
use std::time::Duration;

#[tokio::test]
async fn openapi_documents_every_route() {
    let t = common::state_with(1 << 20, false);
    let (status, _, body) = call(&t.state, get("/api/openapi.json")).await;
    assert_eq!(status, StatusCode::OK);
    let doc = json(&body);
    assert!(ROUTES.len() >= 12);
    for (method, path) in ROUTES {
        assert!(doc["paths"][path][method].is_object(), "{method} {path} is missing from /api/openapi.json");
    }
}

#[tokio::test]
async fn unknown_song_is_404_and_traversal_ids_are_rejected() {
    let t = common::state_with(1 << 20, false);
    let (status, _, body) = call(&t.state, get("/api/songs/no-such-song")).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert_eq!(json(&body)["error"]["code"], "not_found");
    for uri in ["/api/songs/..%2F..%2Fetc%2Fpasswd/audio", "/api/songs/%2Fetc%2Fpasswd", "/api/songs/..%5Cparams.json/audio", "/api/songs/Demo.WAV"] {
        let (status, _, _) = call(&t.state, get(uri)).await;
        assert!(status == StatusCode::BAD_REQUEST || status == StatusCode::NOT_FOUND, "{uri} gave {status}");
    }
}

#[tokio::test]
async fn demo_song_is_listed_and_served_with_ranges() {
    let t = common::state_with(1 << 20, false);
    let (status, _, body) = call(&t.state, get("/api/songs")).await;
    assert_eq!(status, StatusCode::OK);
    let page = json(&body);
    assert!(page["songs"].as_array().unwrap().iter().any(|s| s["id"] == "demo" && s["kind"] == "demo"));
    assert_eq!(page["total"], 1);
    assert_eq!(page["library"]["total"], 1);

    let req = Request::builder().uri("/api/songs/demo/audio").header("range", "bytes=0-99").body(Body::empty()).unwrap();
    let (status, headers, body) = call(&t.state, req).await;
    assert_eq!(status, StatusCode::PARTIAL_CONTENT);
    assert_eq!(body.len(), 100);
    assert_eq!(&body[..4], b"RIFF");
    assert!(headers["content-range"].to_str().unwrap().starts_with("bytes 0-99/"));

    let (status, _, _) = call(&t.state, Request::builder().method("DELETE").uri("/api/songs/demo").body(Body::empty()).unwrap()).await;
    assert_eq!(status, StatusCode::CONFLICT, "the demo song stays in the library");
}

#[tokio::test]
async fn upload_is_decoded_analysed_listed_and_deletable() {
    let t = common::state_with(4 << 20, false);
    let (status, _, body) = call(&t.state, multipart("My Song (live).wav", &common::small_wav(3.0))).await;
    assert_eq!(status, StatusCode::CREATED, "{}", String::from_utf8_lossy(&body));
    let info = json(&body);
    let id = info["id"].as_str().unwrap().to_string();
    assert_eq!(id, "my-song-live");
    assert_eq!(info["channels"], 2);
    common::wait_ready(&t.state, &id, Duration::from_secs(60)).await;
    let (_, _, body) = call(&t.state, get(&format!("/api/songs/{id}"))).await;
    let info = json(&body);
    assert_eq!(info["status"], "ready");
    assert!((info["duration_s"].as_f64().unwrap() - 3.0).abs() < 0.01);

    let row = t.state.library.row(&id).unwrap();
    let (stored, mime) = (row.path, row.container.map(|c| c.mime()));
    assert_eq!(mime, Some("audio/wav"));
    assert_eq!(stored.file_name().unwrap(), "my-song-live.wav", "stored under the id and the detected container");
    assert!(stored.is_file());
    let (status, _, _) = call(&t.state, Request::builder().method("DELETE").uri(format!("/api/songs/{id}")).body(Body::empty()).unwrap()).await;
    assert_eq!(status, StatusCode::NO_CONTENT);
    assert!(!stored.exists(), "deleting an upload removes its file");
    let (status, _, _) = call(&t.state, get(&format!("/api/songs/{id}"))).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn oversized_upload_gets_413() {
    let t = common::state_with(64 * 1024, false);
    let (status, _, body) = call(&t.state, multipart("big.wav", &common::small_wav(4.0))).await;
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE, "{}", String::from_utf8_lossy(&body));
}

#[tokio::test]
async fn corrupt_upload_gets_a_clear_4xx_and_the_library_loses_nothing() {
    let t = common::state_with(4 << 20, false);
    let (status, _, _) = call(&t.state, multipart("good.wav", &common::small_wav(1.0))).await;
    assert_eq!(status, StatusCode::CREATED);
    let before: Vec<String> = t.state.library.rows().into_iter().map(|s| s.id).collect();

    let mut truncated = common::small_wav(1.0);
    truncated.truncate(40);
    for (name, bytes) in [("noise.mp3", b"this is not audio at all, just text".to_vec()), ("cut.wav", truncated), ("empty.wav", Vec::new())] {
        let (status, _, body) = call(&t.state, multipart(name, &bytes)).await;
        assert!(status.is_client_error(), "{name} gave {status}");
        let msg = json(&body)["error"]["message"].as_str().unwrap().to_string();
        assert!(msg.contains(name), "the error names the file: {msg}");
    }
    let after: Vec<String> = t.state.library.rows().into_iter().map(|s| s.id).collect();
    assert_eq!(before, after);
    let stored: Vec<_> = std::fs::read_dir(t.dir.path().join("uploads")).unwrap().collect();
    assert_eq!(stored.len(), 1, "rejected uploads leave no file behind");
}

#[tokio::test]
async fn invalid_params_get_422_with_the_field() {
    let t = common::state_with(1 << 20, false);
    let (_, _, body) = call(&t.state, get("/api/params")).await;
    let view = json(&body);
    let scene = view["scene"].as_str().unwrap().to_string();
    let catalog = raybeat_core::scene::catalog();
    let def = catalog.get(&scene).unwrap();
    let p = &def.params[0];

    let (status, _, body) = call(&t.state, json_req("PATCH", "/api/params", serde_json::json!({"overrides": {p.name.clone(): p.max + 1000.0}}))).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(json(&body)["error"]["field"], format!("overrides.{}", p.name));

    let (status, _, body) = call(&t.state, json_req("PATCH", "/api/params", serde_json::json!({"overrides": {"no_such_param": 1.0}}))).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(json(&body)["error"]["field"], "overrides.no_such_param");

    let (status, _, body) = call(&t.state, json_req("PUT", "/api/params", serde_json::json!({"scene": "nope"}))).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(json(&body)["error"]["field"], "scene");

    let (status, _, body) = call(&t.state, json_req("PATCH", "/api/params", serde_json::json!({"overrides": "loud"}))).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(json(&body)["error"]["field"], "overrides");

    let (status, _, _) = call(&t.state, Request::builder().method("PATCH").uri("/api/params").header("content-type", "application/json").body(Body::from("{nope")).unwrap()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);

    // Nothing above changed anything.
    let (_, _, body) = call(&t.state, get("/api/params")).await;
    assert_eq!(json(&body)["revision"], view["revision"]);
}

#[tokio::test]
async fn params_persist_across_restarts() {
    let dir = tempfile::tempdir().unwrap();
    let make = || {
        let mut cfg = raybeat_api::ServerConfig::new("127.0.0.1:0".parse().unwrap(), dir.path().to_path_buf());
        cfg.web_dir = dir.path().join("no-page");
        raybeat_api::AppState::new(cfg).unwrap()
    };
    let catalog = raybeat_core::scene::catalog();
    let def = &catalog.scenes[catalog.scenes.len() - 1];
    let p = &def.params[0];
    let value = (p.min + p.max) / 2.0;
    {
        let state = make();
        let body = serde_json::json!({"scene": def.name, "overrides": {p.name.clone(): value}});
        let (status, _, b) = call(&state, json_req("PUT", "/api/params", body)).await;
        assert_eq!(status, StatusCode::OK, "{}", String::from_utf8_lossy(&b));
    }
    let state = make();
    let (_, _, body) = call(&state, get("/api/params")).await;
    let view = json(&body);
    assert_eq!(view["scene"], def.name.as_str());
    assert_eq!(view["overrides"][&p.name].as_f64().unwrap() as f32, value);
    assert!(!dir.path().join("params.json.tmp").exists());
}

#[tokio::test]
async fn scenes_lists_the_catalog() {
    let t = common::state_with(1 << 20, false);
    let (status, _, body) = call(&t.state, get("/api/scenes")).await;
    assert_eq!(status, StatusCode::OK);
    let v = json(&body);
    let n = raybeat_core::scene::catalog().scenes.len();
    assert!(n >= 9);
    assert_eq!(v["scenes"].as_array().map(|a| a.len()), Some(n));
}

#[tokio::test]
async fn fpga_scenes_serves_the_scene_table_of_rtl_scenes_json() {
    let t = common::state_with(1 << 20, false);
    let (status, headers, body) = call(&t.state, get("/api/fpga/scenes")).await;
    assert_eq!(status, StatusCode::OK);
    assert!(headers["content-type"].to_str().unwrap().starts_with("application/json"));
    // the file as it is on disk now (not the copy compiled into the server)
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../rtl/scenes/scenes.json");
    let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(json(&body), file, "GET /api/fpga/scenes differs from {}", path.display());
    let names: Vec<&str> = file["scenes"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    let model: Vec<&str> = raybeat_fpga::sdf::FpgaScene::ALL.iter().map(|s| s.name()).collect();
    assert_eq!(names, model);
}

#[tokio::test]
async fn unknown_api_paths_get_a_json_404_while_page_paths_still_get_the_page() {
    let dir = tempfile::tempdir().unwrap();
    let web = dir.path().join("web");
    std::fs::create_dir_all(&web).unwrap();
    std::fs::write(web.join("index.html"), "<!doctype html><title>raybeat</title>").unwrap();
    let mut cfg = raybeat_api::ServerConfig::new("127.0.0.1:0".parse().unwrap(), dir.path().to_path_buf());
    cfg.web_dir = web;
    cfg.params_file = None;
    let state = raybeat_api::AppState::new(cfg).unwrap();
    for (method, uri) in [("GET", "/api/nonexistent"), ("POST", "/api/songs/x/y/z"), ("DELETE", "/api/"), ("GET", "/api")] {
        let req = Request::builder().method(method).uri(uri).body(Body::empty()).unwrap();
        let (status, _, body) = call(&state, req).await;
        assert_eq!(status, StatusCode::NOT_FOUND, "{method} {uri}");
        let err = &json(&body)["error"];
        assert_eq!(err["code"], "not_found", "{method} {uri}");
        assert!(err["message"].as_str().unwrap().contains(&format!("{method} {uri}")), "{method} {uri}: {err}");
    }
    // the real routes still answer, and a wrong method on one is still 405, not 404
    let (status, _, _) = call(&state, get("/api/health")).await;
    assert_eq!(status, StatusCode::OK);
    let req = Request::builder().method("POST").uri("/api/health").body(Body::empty()).unwrap();
    assert_eq!(call(&state, req).await.0, StatusCode::METHOD_NOT_ALLOWED);
    // the page and its client-side routes are still the page
    for uri in ["/", "/some/view"] {
        let (status, headers, body) = call(&state, get(uri)).await;
        assert_eq!(status, StatusCode::OK, "{uri}");
        assert!(headers["content-type"].to_str().unwrap().starts_with("text/html"), "{uri}");
        assert!(String::from_utf8_lossy(&body).contains("<title>raybeat</title>"), "{uri}");
    }
}
