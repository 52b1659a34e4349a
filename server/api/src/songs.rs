//! `/api/songs`: list, upload (multipart, sniffed and decoded before it joins the library),
//! details, audio with HTTP Range (tower-http's ServeFile), delete.

use super::error::{ApiError, ApiResult};
use super::library::{valid_id, SongInfo, SongKind};
use super::AppState;
use axum::body::Body;
use axum::extract::{Multipart, Path, Request, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use tower::ServiceExt;

fn checked_id(id: &str) -> ApiResult<&str> {
    if valid_id(id) {
        Ok(id)
    } else {
        Err(ApiError::bad_request(format!("'{id}' is not a song id (lower-case letters, digits, '-' and '_')")))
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
    let path = st.library.path(id).ok_or_else(|| ApiError::not_found(format!("no song '{id}'")))?;
    let res = tower_http::services::ServeFile::new(path)
        .oneshot(req)
        .await
        .map_err(|e| ApiError::internal(e.to_string()))?;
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

/// Upload one song as the multipart field `file`. The body limit (`--max-upload`, 200 MB by
/// default) answers 413; content that does not decode answers 415 and is not kept.
#[utoipa::path(post, path = "/api/songs", request_body(content_type = "multipart/form-data", description = "field `file`: the audio file"),
    responses((status = 201, body = SongInfo), (status = 413, description = "too large"), (status = 415, description = "not decodable audio"), (status = 400)))]
pub async fn upload_song(State(st): State<AppState>, mut mp: Multipart) -> Result<Response, ApiError> {
    let too_large = |e: axum::extract::multipart::MultipartError| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, "too_large", format!("upload exceeds the limit of {} bytes", st.config.max_upload_bytes))
        } else {
            ApiError::bad_request(format!("malformed multipart body: {e}"))
        }
    };
    while let Some(field) = mp.next_field().await.map_err(too_large)? {
        if field.name() != Some("file") {
            continue;
        }
        let file_name = field.file_name().unwrap_or("upload").to_string();
        let bytes = field.bytes().await.map_err(too_large)?;
        if bytes.is_empty() {
            return Err(ApiError::new(StatusCode::UNSUPPORTED_MEDIA_TYPE, "empty_file", format!("{file_name}: the file is empty")));
        }
        let stem = std::path::Path::new(&file_name).file_stem().and_then(|s| s.to_str()).unwrap_or("upload").to_string();
        let hint = std::path::Path::new(&file_name).extension().and_then(|s| s.to_str()).map(|s| s.to_ascii_lowercase());
        let data = bytes.to_vec();
        let hint2 = hint.clone();
        let decoded = tokio::task::spawn_blocking(move || raybeat_core::audio::decode::decode_bytes(data, hint2.as_deref()))
            .await
            .map_err(|e| ApiError::internal(e.to_string()))?
            .map_err(|e| ApiError::new(StatusCode::UNSUPPORTED_MEDIA_TYPE, "unsupported_media", format!("{file_name}: {e}")))?;
        let id = st.library.unique_id(&stem);
        let ext = hint.filter(|e| e.chars().all(|c| c.is_ascii_alphanumeric()) && e.len() <= 5).unwrap_or_else(|| "bin".into());
        let path = st.library.uploads_dir.join(format!("{id}.{ext}"));
        tokio::fs::create_dir_all(&st.library.uploads_dir).await.map_err(|e| ApiError::internal(e.to_string()))?;
        tokio::fs::write(&path, &bytes).await.map_err(|e| ApiError::internal(format!("could not store the upload: {e}")))?;
        let info = st.library.add_decoded(id, stem, SongKind::Upload, path, decoded);
        return Ok((StatusCode::CREATED, Json(info)).into_response());
    }
    Err(ApiError::bad_request("no multipart field named 'file'"))
}
