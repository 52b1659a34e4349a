//! `/api/songs`: list, upload (multipart, streamed to a temporary file and probed before it
//! joins the library; the whole decode waits for an analysis worker), details, audio with
//! HTTP Range (tower-http's ServeFile, only ever as the `audio/*` type of the detected
//! container), delete.

use super::error::{clip, ApiError, ApiResult};
use super::library::{incoming_path, SongDetail, SongInfo, SongKind, SongPage};
use raybeat_store::{valid_id, LibraryStatus, Query, SortBy};
use super::AppState;
use axum::body::Body;
use axum::extract::{Multipart, Path, Request, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use tower::ServiceExt;

fn checked_id(id: &str) -> ApiResult<&str> {
    if valid_id(id) {
        Ok(id)
    } else {
        Err(ApiError::bad_request(format!("'{}' is not a song id (lower-case letters, digits, '-' and '_')", clip(id))))
    }
}

/// `GET /api/songs` query: search words, sort column and order, the page.
#[derive(Debug, serde::Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
pub struct ListQuery {
    /// Words that must all appear in title, artist, album, key ("a minor", "8a") or mood.
    pub q: Option<String>,
    /// title | artist | album | bpm | key | mood | duration | added (default title).
    pub sort: Option<String>,
    /// asc | desc (default asc).
    pub order: Option<String>,
    pub offset: Option<usize>,
    /// Rows per page, 1-500 (default 100).
    pub limit: Option<usize>,
}

/// The longest search text accepted.
const MAX_QUERY_CHARS: usize = 200;

impl ListQuery {
    fn parse(self) -> ApiResult<Query> {
        let mut q = Query::default();
        if let Some(text) = self.q {
            if text.chars().count() > MAX_QUERY_CHARS {
                return Err(ApiError::invalid("q", format!("at most {MAX_QUERY_CHARS} characters")));
            }
            q.text = text;
        }
        if let Some(s) = self.sort {
            q.sort = SortBy::parse(&s).ok_or_else(|| ApiError::invalid("sort", format!("'{}' is not one of {}", clip(&s), SortBy::NAMES.join(", "))))?;
        }
        match self.order.as_deref() {
            None | Some("asc") => {}
            Some("desc") => q.descending = true,
            Some(o) => return Err(ApiError::invalid("order", format!("'{}' is not asc or desc", clip(o)))),
        }
        q.offset = self.offset.unwrap_or(0);
        q.limit = self.limit.unwrap_or(100);
        if !(1..=raybeat_store::query::MAX_LIMIT).contains(&q.limit) {
            return Err(ApiError::invalid("limit", format!("must be 1-{}", raybeat_store::query::MAX_LIMIT)));
        }
        Ok(q)
    }
}

/// A page of the library: the songs matching `q`, sorted, with the total and the library's
/// counts. An offset past the end gives an empty page with the real total.
#[utoipa::path(get, path = "/api/songs", params(ListQuery), responses((status = 200, body = SongPage), (status = 422, body = super::error::ErrorBody)))]
pub async fn list_songs(State(st): State<AppState>, query: Result<axum::extract::Query<ListQuery>, axum::extract::rejection::QueryRejection>) -> ApiResult<Json<SongPage>> {
    let axum::extract::Query(lq) = query.map_err(|e| ApiError::bad_request(format!("bad query string: {}", clip(&e.body_text()))))?;
    let q = lq.parse()?;
    let lib = st.library.clone();
    let page = tokio::task::spawn_blocking(move || {
        let (total, rows) = lib.query(&q);
        SongPage { total, offset: q.offset, limit: q.limit, songs: rows.iter().map(|(r, s)| SongInfo::of(r, s)).collect(), library: lib.status() }
    })
    .await
    .map_err(|e| ApiError::internal(e.to_string()))?;
    Ok(Json(page))
}

/// The library's counts: songs ready, queued, in analysis, failed, and a scan running.
#[utoipa::path(get, path = "/api/library", responses((status = 200, body = LibraryStatus)))]
pub async fn library_status(State(st): State<AppState>) -> Json<LibraryStatus> {
    Json(st.library.status())
}

/// Rescans the music folder now (the folder is also watched while the server runs).
#[utoipa::path(post, path = "/api/library/rescan", responses((status = 202, body = LibraryStatus), (status = 409, description = "no music folder was given")))]
pub async fn rescan(State(st): State<AppState>) -> ApiResult<(StatusCode, Json<LibraryStatus>)> {
    let Some(dir) = st.config.music_dir.clone() else {
        return Err(ApiError::new(StatusCode::CONFLICT, "no_music_folder", "the server was started without --music, so there is no folder to rescan"));
    };
    let lib = st.library.clone();
    std::thread::spawn(move || {
        if let Err(e) = raybeat_store::scan(&lib, &dir, SongKind::Library) {
            tracing::warn!("rescan of {} failed: {e}", dir.display());
        }
    });
    let mut status: LibraryStatus = st.library.status();
    status.scanning = true;
    Ok((StatusCode::ACCEPTED, Json(status)))
}

#[utoipa::path(get, path = "/api/songs/{id}", params(("id" = String, Path)),
    responses((status = 200, body = SongDetail), (status = 404, body = super::error::ErrorBody)))]
pub async fn get_song(State(st): State<AppState>, Path(id): Path<String>) -> ApiResult<Json<SongDetail>> {
    let id = checked_id(&id)?.to_string();
    let row = st.library.row(&id).ok_or_else(|| ApiError::not_found(format!("no song '{id}'")))?;
    let lib = st.library.clone();
    let summary = tokio::task::spawn_blocking(move || lib.summary(&id)).await.map_err(|e| ApiError::internal(e.to_string()))?;
    Ok(Json(SongDetail {
        info: SongInfo::of(&row, &row.status),
        mood_detail: summary.as_ref().and_then(|s| s.mood.as_ref()).and_then(|m| serde_json::to_value(m).ok()),
        beat_times: summary.as_ref().map(|s| s.beats.clone()),
        downbeat_times: summary.as_ref().map(|s| s.downbeats.clone()),
    }))
}

#[utoipa::path(get, path = "/api/songs/{id}/audio", params(("id" = String, Path)),
    responses((status = 200, description = "the audio file"), (status = 206, description = "a byte range"), (status = 404)))]
pub async fn song_audio(State(st): State<AppState>, Path(id): Path<String>, req: Request) -> ApiResult<Response> {
    let id = checked_id(&id)?;
    let row = st.library.row(id).ok_or_else(|| ApiError::not_found(format!("no song '{id}'")))?;
    let (path, mime) = (row.path, row.container.map(raybeat_core::audio::decode::Container::mime));
    // Only ever an audio type: a file's name must not make the server's own origin serve
    // it as a page (a WAV with a script in a chunk, uploaded as .html).
    let mime = mime.ok_or_else(|| ApiError::new(StatusCode::UNSUPPORTED_MEDIA_TYPE, "unsupported_media", format!("song '{id}' is not in a served audio format")))?;
    let mut res = tower_http::services::ServeFile::new(path)
        .oneshot(req)
        .await
        .map_err(|e| ApiError::internal(e.to_string()))?;
    if res.status().is_success() {
        res.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static(mime));
    }
    Ok(res.map(Body::new))
}

#[utoipa::path(delete, path = "/api/songs/{id}", params(("id" = String, Path)),
    responses((status = 204), (status = 404), (status = 409, description = "the demo song cannot be deleted")))]
pub async fn delete_song(State(st): State<AppState>, Path(id): Path<String>) -> ApiResult<StatusCode> {
    let id = checked_id(&id)?;
    match st.library.row(id).map(|r| r.kind) {
        None => Err(ApiError::not_found(format!("no song '{id}'"))),
        Some(SongKind::Demo) => Err(ApiError::new(StatusCode::CONFLICT, "demo_song", "the embedded demo song is always in the library")),
        Some(_) => {
            let (lib, id) = (st.library.clone(), id.to_string());
            tokio::task::spawn_blocking(move || lib.remove(&id)).await.map_err(|e| ApiError::internal(e.to_string()))?.map_err(|e| ApiError::internal(e.to_string()))?;
            Ok(StatusCode::NO_CONTENT)
        }
    }
}

/// Removes a temporary upload file unless the upload was accepted (`keep`): a rejected
/// upload, an error, or a client that vanished mid-body (the handler is dropped) leaves nothing.
struct TempUpload(Option<std::path::PathBuf>);

impl TempUpload {
    fn keep(mut self) {
        self.0 = None;
    }
}

impl Drop for TempUpload {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// Upload one song as the multipart field `file`. The body limit (`--max-upload-mb`, 200 MB
/// by default) answers 413, as does a song over the duration or decoded-size limit when its
/// header states the length (`too_long`, `too_large`); content that does not decode answers
/// 415. Nothing of a rejected upload is kept. The file is stored as `<id>.<extension of the
/// detected container>`, whatever it was called.
#[utoipa::path(post, path = "/api/songs", request_body(content_type = "multipart/form-data", description = "field `file`: the audio file"),
    responses((status = 201, body = SongInfo), (status = 413, description = "too large or too long"), (status = 415, description = "not decodable audio"), (status = 400)))]
pub async fn upload_song(State(st): State<AppState>, mut mp: Multipart) -> Result<Response, ApiError> {
    use tokio::io::AsyncWriteExt;
    let too_large = |e: axum::extract::multipart::MultipartError| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, "too_large", format!("upload exceeds the limit of {} bytes (setting --max-upload-mb)", st.config.max_upload_bytes))
        } else {
            ApiError::bad_request(format!("malformed multipart body: {e}"))
        }
    };
    let internal = |e: std::io::Error| ApiError::internal(format!("could not store the upload: {e}"));
    while let Some(mut field) = mp.next_field().await.map_err(too_large)? {
        if field.name() != Some("file") {
            continue;
        }
        let file_name = clip(field.file_name().unwrap_or("upload"));
        let stem = std::path::Path::new(&file_name).file_stem().and_then(|s| s.to_str()).unwrap_or("upload").to_string();
        // The body goes to disk as it arrives: memory holds one chunk, not the file.
        let dir = &st.library.cfg.uploads_dir;
        tokio::fs::create_dir_all(dir).await.map_err(internal)?;
        let tmp_path = incoming_path(dir);
        let tmp = TempUpload(Some(tmp_path.clone()));
        let mut file = tokio::fs::File::create(&tmp_path).await.map_err(internal)?;
        let mut len = 0usize;
        while let Some(chunk) = field.chunk().await.map_err(too_large)? {
            len += chunk.len();
            file.write_all(&chunk).await.map_err(internal)?;
        }
        file.flush().await.map_err(internal)?;
        drop(file);
        if len == 0 {
            return Err(ApiError::new(StatusCode::UNSUPPORTED_MEDIA_TYPE, "empty_file", format!("{file_name}: the file is empty")));
        }
        let limits = st.library.cfg.limits;
        let probe_path = tmp_path.clone();
        let probe = tokio::task::spawn_blocking(move || raybeat_core::audio::decode::probe_file(&probe_path, &limits))
            .await
            .map_err(|e| ApiError::internal(e.to_string()))?
            .map_err(|e| match e {
                raybeat_core::Error::OverLimit { reason, code, .. } => ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, code, format!("{file_name}: {reason}")),
                raybeat_core::Error::BadInput { reason, .. } => ApiError::new(StatusCode::UNSUPPORTED_MEDIA_TYPE, "unsupported_media", format!("{file_name}: {reason}")),
                other => ApiError::internal(other.to_string()),
            })?;
        let (lib, tmp_at) = (st.library.clone(), tmp_path.clone());
        let row = tokio::task::spawn_blocking(move || lib.add_upload(&stem, &probe, &tmp_at))
            .await
            .map_err(|e| ApiError::internal(e.to_string()))?
            .map_err(|e| ApiError::internal(format!("could not store the upload: {e}")))?;
        tmp.keep();
        let info = SongInfo::of(&row, &row.status);
        return Ok((StatusCode::CREATED, Json(info)).into_response());
    }
    Err(ApiError::bad_request("no multipart field named 'file'"))
}
