//! `raybeat serve`: the live visualiser server.

use anyhow::Context;
use clap::Args;
use raybeat_api::{AppState, ServerConfig};
use std::net::SocketAddr;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ServeArgs {
    /// Address to bind (loopback by default; use 0.0.0.0:8080 to serve the LAN).
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Your music folder (scanned recursively, watched while the server runs); songs are
    /// analysed once and kept in the library store under --data.
    #[arg(long)]
    pub music: Option<PathBuf>,
    /// Where the library store (library.sqlite), uploads and saved parameters live.
    #[arg(long, default_value = "raybeat-data")]
    pub data: PathBuf,
    /// The built page.
    #[arg(long, default_value = "web/dist")]
    pub web: PathBuf,
    /// Largest accepted upload in megabytes.
    #[arg(long, default_value_t = 200)]
    pub max_upload_mb: usize,
    /// Longest song accepted (uploads and --music), in minutes.
    #[arg(long, default_value_t = 120)]
    pub max_song_minutes: u32,
    /// Most decoded audio per song, in megabytes (default: what the duration limit implies
    /// for 48 kHz stereo, 2 764 MB at 120 minutes).
    #[arg(long)]
    pub max_decoded_mb: Option<u64>,
    /// Songs analysed at once (default: one per core; they run at a lower priority than the
    /// frame streams, and the song a client plays has a lane of its own).
    #[arg(long)]
    pub analysis_workers: Option<usize>,
    /// Access token required on every request. Generated and printed with the URL when
    /// --addr is not a loopback address; give one to keep it across restarts.
    #[arg(long, env = "RAYBEAT_TOKEN")]
    pub token: Option<String>,
    /// Without the token, allow watching (the page, lists, audio, the streams); changes
    /// still need it.
    #[arg(long)]
    pub public_view: bool,
    /// Another host name the server answers to (repeatable; `*` for any), e.g. studio.lan.
    #[arg(long = "allow-host")]
    pub allow_hosts: Vec<String>,
    /// Another origin whose pages may change the server (repeatable), e.g. http://studio.lan:3000.
    #[arg(long = "allow-origin")]
    pub allow_origins: Vec<String>,
    /// Most open connections (HTTP and WebSocket), kept below the open-file limit.
    #[arg(long, default_value_t = 4096)]
    pub max_connections: usize,
    /// Seconds a client has to send its request headers.
    #[arg(long, default_value_t = 10)]
    pub header_timeout_s: u64,
    /// Seconds of silence (nothing read or written) after which a connection is closed.
    #[arg(long, default_value_t = 60)]
    pub idle_timeout_s: u64,
    /// Boards (Verilator model processes) one FPGA view keeps busy with successive frames
    /// (default: one per core beyond the first).
    #[arg(long)]
    pub fpga_boards: Option<usize>,
    /// Most FPGA model processes at once over all views (default: the larger of the boards
    /// and one per core beyond the first); a client beyond it hears `busy`.
    #[arg(long)]
    pub fpga_max_processes: Option<usize>,
}

pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    if let Some(dir) = &args.music {
        if !dir.is_dir() {
            return Err(raybeat_core::Error::bad_input(dir.display().to_string(), "--music must be a folder").into());
        }
    }
    if args.max_upload_mb == 0 {
        return Err(raybeat_core::Error::bad_input("--max-upload-mb", "must be at least 1").into());
    }
    for (flag, v) in [("--max-song-minutes", args.max_song_minutes as u64), ("--max-connections", args.max_connections as u64), ("--header-timeout-s", args.header_timeout_s), ("--idle-timeout-s", args.idle_timeout_s)] {
        if v == 0 {
            return Err(raybeat_core::Error::bad_input(flag, "must be at least 1").into());
        }
    }
    if args.token.as_deref().is_some_and(|t| t.len() < 16 || !t.bytes().all(|b| b.is_ascii_graphic() && b != b';' && b != b',')) {
        return Err(raybeat_core::Error::bad_input("--token", "must be at least 16 printable characters without ';' or ','").into());
    }
    let mut config = ServerConfig::new(args.addr, args.data.clone());
    config.music_dir = args.music;
    config.web_dir = args.web;
    config.max_upload_bytes = args.max_upload_mb * 1024 * 1024;
    config.limits = raybeat_core::audio::decode::DecodeLimits::with_duration(args.max_song_minutes as f64 * 60.0);
    if let Some(mb) = args.max_decoded_mb {
        config.limits.max_decoded_bytes = mb.saturating_mul(1_000_000);
    }
    if let Some(n) = args.analysis_workers {
        if n == 0 {
            return Err(raybeat_core::Error::bad_input("--analysis-workers", "must be at least 1").into());
        }
        config.analysis_workers = n;
    }
    for (flag, v) in [("--fpga-boards", args.fpga_boards), ("--fpga-max-processes", args.fpga_max_processes)] {
        if v == Some(0) {
            return Err(raybeat_core::Error::bad_input(flag, "must be at least 1").into());
        }
    }
    if let Some(k) = args.fpga_boards {
        config.fpga_boards = k;
    }
    config.fpga_max_processes = args.fpga_max_processes.unwrap_or(config.fpga_max_processes.max(config.fpga_boards));
    config.access = raybeat_api::security::Access::for_addr(args.addr, args.token);
    config.access.public_view = args.public_view;
    config.access.allowed_hosts = args.allow_hosts;
    config.access.allowed_origins = args.allow_origins;
    config.net = raybeat_api::net::NetLimits {
        header_read_timeout: std::time::Duration::from_secs(args.header_timeout_s),
        idle_timeout: std::time::Duration::from_secs(args.idle_timeout_s),
        max_connections: args.max_connections,
    };

    let rt = tokio::runtime::Runtime::new().context("starting the tokio runtime")?;
    let served = rt.block_on(async move {
        let state = AppState::new(config.clone())?;
        crate::library::follow(&state.library, false);
        let listener = tokio::net::TcpListener::bind(config.addr)
            .await
            .with_context(|| format!("cannot bind {}", config.addr))?;
        let addr = listener.local_addr()?;
        if !config.web_dir.join("index.html").is_file() {
            eprintln!("raybeat: note: {} has no built page; run `npm run build`", config.web_dir.display());
        }
        match &config.access.token {
            // As Jupyter does: the URL with the token is the way in; the page keeps it as a cookie.
            Some(t) => println!("raybeat serving on http://{addr}/?token={t}  (Ctrl-C to stop; the token is needed from other machines: docs/security.md)"),
            None => println!("raybeat serving on http://{addr}/  (Ctrl-C to stop)"),
        }
        use std::io::Write;
        let _ = std::io::stdout().flush();
        raybeat_api::serve(listener, state, async {
            let _ = tokio::signal::ctrl_c().await;
        })
        .await?;
        Ok::<(), anyhow::Error>(())
    });
    // Analysis workers are plain threads and end with the process; blocking tasks still
    // running (a model frame) get a moment, so Ctrl-C never waits for a song's analysis.
    rt.shutdown_timeout(std::time::Duration::from_millis(500));
    raybeat_fpga::model::kill_running_builds();
    served
}
