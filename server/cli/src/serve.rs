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
    /// A folder of songs (wav, flac, mp3, ogg) added to the library at start-up.
    #[arg(long)]
    pub music: Option<PathBuf>,
    /// Where uploads and saved parameters live.
    #[arg(long, default_value = "raybeat-data")]
    pub data: PathBuf,
    /// The built page.
    #[arg(long, default_value = "web/dist")]
    pub web: PathBuf,
    /// Largest accepted upload in megabytes.
    #[arg(long, default_value_t = 200)]
    pub max_upload_mb: usize,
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
    let mut config = ServerConfig::new(args.addr, args.data.clone());
    config.music_dir = args.music;
    config.web_dir = args.web;
    config.max_upload_bytes = args.max_upload_mb * 1024 * 1024;

    let rt = tokio::runtime::Runtime::new().context("starting the tokio runtime")?;
    rt.block_on(async move {
        let state = AppState::new(config.clone())?;
        let listener = tokio::net::TcpListener::bind(config.addr)
            .await
            .with_context(|| format!("cannot bind {}", config.addr))?;
        let addr = listener.local_addr()?;
        if !config.web_dir.join("index.html").is_file() {
            eprintln!("raybeat: note: {} has no built page; run `npm run build`", config.web_dir.display());
        }
        println!("raybeat serving on http://{addr}/  (Ctrl-C to stop)");
        raybeat_api::serve(listener, state, async {
            let _ = tokio::signal::ctrl_c().await;
        })
        .await?;
        Ok(())
    })
}
