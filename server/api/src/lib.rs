//! The axum server: `app(state) -> Router` so tests drive the router directly.
//!
//! Routes (each listed once in [`ROUTES`], which also feeds the OpenAPI test):
//! songs (`songs.rs`, library in `library.rs`), parameters (`params.rs`), the scene
//! catalog, the WebSocket (`ws.rs`, messages in `protocol.rs`), the FPGA scene table and
//! frame socket (`fpga_ws.rs`) and the built page (`web/dist`).

mod error;
pub mod fpga_clock;
pub mod fpga_ws;
mod json;
mod library;
pub mod net;
mod openapi;
mod params;
pub mod protocol;
pub mod security;
mod songs;
mod ws;

pub use error::{ApiError, ErrorBody};
pub use library::{SongDetail, SongInfo, SongKind, SongPage};
pub use raybeat_store::{Library, LibraryStatus, Status as SongStatus};

use raybeat_core::frame::ParamFrame;
use axum::extract::{DefaultBodyLimit, State};
use axum::response::{Html, IntoResponse};
use axum::{Json, Router};
use params::{ParamsStore, ParamsView};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::{Arc, RwLock};
use tokio::sync::{broadcast, watch};

/// Validated server configuration (parsed before any socket opens).
#[derive(Debug, Clone)]
pub struct ServerConfig {
    pub addr: SocketAddr,
    /// The music folder: scanned at start-up (recursively), watched while the server runs.
    pub music_dir: Option<PathBuf>,
    /// Where the library database, uploads, the demo song's WAV and `params.json` live.
    pub data_dir: PathBuf,
    /// The built page (`npm run build` writes `web/dist`).
    pub web_dir: PathBuf,
    pub max_upload_bytes: usize,
    /// Caps on every decoded song (duration, decoded size).
    pub limits: raybeat_core::audio::decode::DecodeLimits,
    /// Analysis worker threads.
    pub analysis_workers: usize,
    /// Who may use the server (origins, hosts, token): `security.rs`.
    pub access: security::Access,
    /// Connection timeouts and limits: `net.rs`.
    pub net: net::NetLimits,
    /// How far ahead of the reported playback position frames are sent (seconds).
    pub lead_s: f64,
    /// `None` keeps parameters in memory only (tests).
    pub params_file: Option<PathBuf>,
    /// Boards (model processes) one FPGA view keeps busy, frame-interleaved.
    pub fpga_boards: usize,
    /// Most FPGA model processes at once over all views; a client beyond it hears `busy`.
    pub fpga_max_processes: usize,
}

impl ServerConfig {
    pub fn new(addr: SocketAddr, data_dir: PathBuf) -> Self {
        ServerConfig {
            addr,
            music_dir: None,
            params_file: Some(data_dir.join("params.json")),
            data_dir,
            web_dir: PathBuf::from("web/dist"),
            max_upload_bytes: 200 * 1024 * 1024,
            limits: raybeat_core::audio::decode::DecodeLimits::server_default(),
            analysis_workers: raybeat_store::default_workers(),
            access: security::Access::for_addr(addr, None),
            net: net::NetLimits::default(),
            lead_s: 0.05,
            fpga_boards: raybeat_fpga::service::default_max_processes(),
            fpga_max_processes: raybeat_fpga::service::default_max_processes(),
        }
    }
}

#[derive(Clone)]
pub struct AppState {
    pub config: Arc<ServerConfig>,
    pub library: Arc<Library>,
    pub params: Arc<RwLock<ParamsStore>>,
    pub params_tx: broadcast::Sender<ParamsView>,
    /// The newest clock any session published: its frame, and for a song the frames ahead
    /// of it (drives the FPGA views, which render ahead by their latency).
    pub latest_frame: Arc<watch::Sender<raybeat_fpga::Clock>>,
    /// The Verilator GPU models (built per scene on first use, restarted when they crash).
    pub fpga: Arc<raybeat_fpga::FpgaService>,
}

impl AppState {
    /// Creates the data folder, loads persisted parameters, adds the demo song and the
    /// songs of `--music` and earlier uploads (analysed in the background).
    /// Must run inside a tokio runtime.
    pub fn new(config: ServerConfig) -> raybeat_core::Result<Self> {
        std::fs::create_dir_all(&config.data_dir).map_err(|e| raybeat_core::Error::io(&config.data_dir, e))?;
        let params = match &config.params_file {
            Some(p) => ParamsStore::load(p)?,
            None => ParamsStore::new_default(),
        };
        let mut store_cfg = raybeat_store::StoreConfig::new(config.data_dir.clone(), raybeat_core::audio::analyzer::AnalyzerConfig::default());
        store_cfg.limits = config.limits;
        store_cfg.workers = config.analysis_workers;
        let uploads = store_cfg.uploads_dir.clone();
        // An upload cut off by a crash or kill -9 leaves its temporary file: nothing refers to it.
        library::remove_stale_incoming(&uploads);
        let library = Library::open(store_cfg)?;
        let demo = raybeat_core::audio::demo::demo_song();
        library.add_demo("demo", "raybeat demo", &demo.audio, config.data_dir.join("demo.wav"))?;
        // Every stored song is served at once; the folders are compared with the store in
        // the background (a stat per unchanged file), then the music folder is watched.
        start_scans(&library, config.music_dir.clone(), uploads);
        let (params_tx, _) = broadcast::channel(64);
        let (latest, _) = watch::channel(Arc::new(ParamFrame::silent(0.0)) as raybeat_fpga::Clock);
        let fpga = Arc::new(
            raybeat_fpga::FpgaService::new(config.data_dir.join("fpga-models")).with_max_processes(config.fpga_max_processes).with_boards(config.fpga_boards),
        );
        spawn_fpga_reaper(Arc::downgrade(&fpga));
        Ok(AppState { config: Arc::new(config), library, params: Arc::new(RwLock::new(params)), params_tx, latest_frame: Arc::new(latest), fpga })
    }
}

/// Scans the uploads and music folders into the library on a thread of their own, then
/// watches the music folder.
fn start_scans(library: &Arc<Library>, music: Option<PathBuf>, uploads: PathBuf) {
    let weak = Arc::downgrade(library);
    let _ = std::thread::Builder::new().name("library-scan".into()).spawn(move || {
        if uploads.is_dir() {
            if let Some(lib) = weak.upgrade() {
                if let Err(e) = raybeat_store::scan(&lib, &uploads, SongKind::Upload) {
                    tracing::warn!("scan of {} failed: {e}", uploads.display());
                }
            }
        }
        let Some(dir) = music else { return };
        if let Some(lib) = weak.upgrade() {
            match raybeat_store::scan(&lib, &dir, SongKind::Library) {
                Ok(r) => tracing::info!("{}: {} audio files, {} new, {} changed, {} gone", dir.display(), r.files, r.added, r.changed, r.removed),
                Err(e) => tracing::warn!("scan of {} failed: {e}", dir.display()),
            }
        }
        if let Err(e) = raybeat_store::watch::watch(weak, dir.clone()) {
            tracing::warn!("cannot watch {} ({e}): changes need POST /api/library/rescan", dir.display());
        }
    });
}

/// A model nobody rendered with for this long is stopped (its process and memory freed).
pub const FPGA_IDLE_STOP: std::time::Duration = std::time::Duration::from_secs(30);

/// Stops idle FPGA models every few seconds, for as long as the service exists.
fn spawn_fpga_reaper(fpga: std::sync::Weak<raybeat_fpga::FpgaService>) {
    tokio::spawn(async move {
        loop {
            tokio::time::sleep(std::time::Duration::from_secs(5)).await;
            let Some(svc) = fpga.upgrade() else { return };
            let _ = tokio::task::spawn_blocking(move || svc.reap_idle(FPGA_IDLE_STOP)).await;
        }
    });
}

macro_rules! routes {
    ($($method:ident $path:literal => $handler:path),* $(,)?) => {
        /// Every API route as (method, path); the OpenAPI test checks each is documented.
        pub const ROUTES: &[(&str, &str)] = &[$((stringify!($method), $path)),*];
        fn api_routes() -> Router<AppState> {
            Router::new() $(.route($path, axum::routing::$method($handler)))*
        }
    };
}

routes! {
    get "/api/health" => health,
    get "/api/songs" => songs::list_songs,
    post "/api/songs" => songs::upload_song,
    get "/api/songs/{id}" => songs::get_song,
    delete "/api/songs/{id}" => songs::delete_song,
    get "/api/songs/{id}/audio" => songs::song_audio,
    get "/api/library" => songs::library_status,
    post "/api/library/rescan" => songs::rescan,
    get "/api/scenes" => scenes,
    get "/api/params" => params::get_params,
    put "/api/params" => params::put_params,
    patch "/api/params" => params::patch_params,
    get "/api/openapi.json" => openapi::openapi_json,
    get "/api/ws" => ws::ws_handler,
    get "/api/fpga/scenes" => fpga_scenes,
    get "/api/fpga/ws" => fpga_socket,
}

/// The whole application.
pub fn app(state: AppState) -> Router {
    let limit = state.config.max_upload_bytes;
    let web = state.config.web_dir.clone();
    let index = web.join("index.html");
    let has_page = index.is_file();
    let static_files = tower_http::services::ServeDir::new(&web)
        .fallback(tower_http::services::ServeFile::new(index));
    // An unknown path under /api/ is a client's mistake: it gets a JSON 404 naming it, where
    // the page's fallback below would answer 200 with index.html.
    let api = api_routes()
        .route("/api/{*rest}", axum::routing::any(unknown_api))
        .route("/api/", axum::routing::any(unknown_api))
        .route("/api", axum::routing::any(unknown_api))
        .layer(DefaultBodyLimit::max(limit));
    let routes = if has_page { api.fallback_service(static_files) } else { api.fallback(no_page) };
    // Host, Origin and token checks before everything, the page's static files included.
    routes.layer(axum::middleware::from_fn_with_state(state.clone(), security::guard)).with_state(state)
}

async fn unknown_api(method: axum::http::Method, uri: axum::http::Uri) -> error::ApiError {
    error::ApiError::not_found(format!("no API endpoint {method} {}: /api/openapi.json lists them", uri.path()))
}

async fn no_page() -> impl IntoResponse {
    (
        axum::http::StatusCode::NOT_FOUND,
        Html("<!doctype html><title>raybeat</title><h1>raybeat</h1><p>The page is not built: run <code>npm run build</code> (scripts/run.sh does) and reload. The API is at <a href=\"/api/openapi.json\">/api/openapi.json</a>.</p>"),
    )
}

#[derive(serde::Deserialize, utoipa::IntoParams)]
pub struct FpgaQuery {
    /// FPGA scene: a name, alias or webgpu_scene of `GET /api/fpga/scenes` (e.g. box, crosses, lattice).
    pub scene: Option<String>,
    /// The view's size, one of 160x120, 320x240 (the default) and 640x480.
    pub size: Option<String>,
}

/// The FPGA scene table, as `rtl/scenes/scenes.json` declares it (names, ids, levels, the
/// WebGPU scene each corresponds to): the page's FPGA view picks its scene from it.
#[utoipa::path(get, path = "/api/fpga/scenes", responses((status = 200, description = "the FPGA scene table (rtl/scenes/scenes.json)")))]
pub async fn fpga_scenes() -> Json<serde_json::Value> {
    Json(raybeat_fpga::sdf::scene_table_json().clone())
}

/// Frames of the Verilator GPU model driven by the newest live ParamFrame (docs/fpga.md).
#[utoipa::path(get, path = "/api/fpga/ws", params(FpgaQuery), responses((status = 101, description = "WebSocket upgrade: binary RBF1 frames and JSON stats")))]
pub async fn fpga_socket(
    axum::extract::Query(q): axum::extract::Query<FpgaQuery>,
    State(st): State<AppState>,
    ws: Result<axum::extract::WebSocketUpgrade, axum::extract::ws::rejection::WebSocketUpgradeRejection>,
) -> axum::response::Response {
    // The scene is checked first, so a request without one hears why in JSON.
    let Some(scene) = q.scene else {
        return error::ApiError::bad_request("the query parameter 'scene' is missing (GET /api/fpga/scenes lists them)").into_response();
    };
    let size = match raybeat_fpga::registers::parse_view_size(q.size.as_deref().unwrap_or(fpga_ws::DEFAULT_SIZE)) {
        Ok(s) => s,
        Err(e) => return error::ApiError::bad_request(&e.to_string()).into_response(),
    };
    let ws = match ws {
        Ok(ws) => ws,
        Err(e) => return e.into_response(),
    };
    let frames = st.latest_frame.subscribe();
    let service = st.fpga.clone();
    ws.on_upgrade(move |socket| fpga_ws::serve_socket(socket, scene, size, frames, service))
}

#[utoipa::path(get, path = "/api/health", responses((status = 200, description = "server is up")))]
pub async fn health() -> Json<serde_json::Value> {
    Json(serde_json::json!({"ok": true, "version": env!("CARGO_PKG_VERSION")}))
}

/// The scene catalog, as `shaders/scenes/catalog.json` declares it.
#[utoipa::path(get, path = "/api/scenes", responses((status = 200, description = "the scene catalog")))]
pub async fn scenes(State(_st): State<AppState>) -> Json<serde_json::Value> {
    Json(raybeat_core::scene::catalog_json().clone())
}

/// Serves [`app`] on `listener` until `shutdown` completes, with the timeouts and the
/// connection limit of `state.config.net` (`net.rs`).
pub async fn serve(listener: tokio::net::TcpListener, state: AppState, shutdown: impl std::future::Future<Output = ()> + Send + 'static) -> std::io::Result<()> {
    let limits = state.config.net;
    net::serve(listener, app(state), limits, shutdown).await
}
