//! `GET /api/openapi.json`, generated from the handlers' `#[utoipa::path]` annotations.

use axum::Json;
use utoipa::OpenApi;

#[derive(OpenApi)]
#[openapi(
    info(title = "raybeat", description = "Songs, parameters, scenes and the frame WebSockets of the raybeat server. WebSocket messages: docs/protocol.md."),
    paths(
        super::health,
        super::songs::list_songs,
        super::songs::upload_song,
        super::songs::get_song,
        super::songs::delete_song,
        super::songs::song_audio,
        super::songs::library_status,
        super::songs::rescan,
        super::scenes,
        super::params::get_params,
        super::params::put_params,
        super::params::patch_params,
        openapi_json,
        super::ws::ws_handler,
        super::fpga_scenes,
        super::fpga_socket,
    ),
    components(schemas(super::library::SongInfo, super::library::SongDetail, super::library::SongPage, raybeat_store::LibraryStatus, super::params::ParamsView, super::params::ParamsPut, super::params::ParamsPatch, super::params::SceneSettings, super::error::ErrorBody))
)]
pub struct ApiDoc;

#[utoipa::path(get, path = "/api/openapi.json", responses((status = 200, description = "this document")))]
pub async fn openapi_json() -> Json<utoipa::openapi::OpenApi> {
    Json(ApiDoc::openapi())
}
