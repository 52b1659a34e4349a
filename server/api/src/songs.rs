//! `/api/songs`: list, upload (multipart, streamed to a temporary file and probed before it
//! joins the library; the whole decode waits for an analysis worker), details, audio with
//! HTTP Range (tower-http's ServeFile, only ever as the `audio/*` type of the detected
//! container), delete.

use super::error::{clip, ApiError, ApiResult};
use super::library::{incoming_path, valid_id, SongInfo, SongKind};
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

#[utoipa::path(get, path = "/api/songs", responses((status = 200, body = [SongInfo])))]
pub async fn list_songs(State(st): State<AppState>) -> Json<Vec<SongInfo>> {
    Json(st.library.list())
}

#[utoipa::path(get, path = "/api/songs/{id}", params(("id" = String, Path)),
    responses((status = 200, body = SongInfo), (status = 404, body = super::error::ErrorBody)))]
pub async fn get_song(State(st): State<AppState>, Path(id): Path<String>) -> ApiResult<Json<SongInfo>> {
    let id = checked_id(&id)?;
    st.library.info(id).map(Json).ok_or_else(|| ApiError::not_found(format!("no song '{id}'")))
}

#[utoipa::path(get, path = "/api/songs/{id}/audio", params(("id" = String, Path)),
    responses((status = 200, description = "the audio file"), (status = 206, description = "a byte range"), (status = 404)))]
pub async fn song_audio(State(st): State<AppState>, Path(id): Path<String>, req: Request) -> ApiResult<Response> {
    let id = checked_id(&id)?;
    let (path, mime) = st.library.audio_file(id).ok_or_else(|| ApiError::not_found(format!("no song '{id}'")))?;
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
    match st.library.kind(id) {
        None => Err(ApiError::not_found(format!("no song '{id}'"))),
        Some(SongKind::Demo) => Err(ApiError::new(StatusCode::CONFLICT, "demo_song", "the embedded demo song is always in the library")),
        Some(kind) => {
            if let Some(song) = st.library.remove(id) {
                if kind == SongKind::Upload {
                    let _ = tokio::fs::remove_file(&song.path).await;
                }
            }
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
        let dir = &st.library.uploads_dir;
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
        let limits = st.library.limits;
        let probe_path = tmp_path.clone();
        let probe = tokio::task::spawn_blocking(move || raybeat_core::audio::decode::probe_file(&probe_path, &limits))
            .await
            .map_err(|e| ApiError::internal(e.to_string()))?
            .map_err(|e| match e {
                raybeat_core::Error::OverLimit { reason, code, .. } => ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, code, format!("{file_name}: {reason}")),
                raybeat_core::Error::BadInput { reason, .. } => ApiError::new(StatusCode::UNSUPPORTED_MEDIA_TYPE, "unsupported_media", format!("{file_name}: {reason}")),
                other => ApiError::internal(other.to_string()),
            })?;
        let info = st.library.add_upload(&stem, &probe, &tmp_path).map_err(internal)?;
        tmp.keep();
        return Ok((StatusCode::CREATED, Json(info)).into_response());
    }
    Err(ApiError::bad_request("no multipart field named 'file'"))
}
