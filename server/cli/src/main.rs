//! The `raybeat` binary: `main -> run(cli) -> ExitCode`; one file per command, each of
//! which parses, calls the library crates and prints (no analysis or rendering logic here).
//! Exit codes: 0 success, 1 internal/runtime failure, 2 bad input (one-line message).

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod analyze;
mod bench;
mod library;
mod fpga;
mod mood;
mod render;
mod render_sheet;
mod scenes;
mod serve;
mod song_frames;

#[derive(Parser, Debug)]
#[command(name = "raybeat", version, about = "Music-driven ray-marched visuals: analysis, rendering, live server, FPGA model")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Analyse a song (or the built-in demo) and print a summary or JSON.
    Analyze(analyze::AnalyzeArgs),
    /// Run the live visualiser server (REST + WebSocket + the page).
    Serve(serve::ServeArgs),
    /// Render a frame, a PNG sequence or an mp4 of a scene driven by a song.
    Render(render::RenderArgs),
    /// List the scene catalog.
    Scenes(scenes::ScenesArgs),
    /// The FPGA GPU: render on the Verilator model, write RTL test vectors.
    Fpga(fpga::FpgaArgs),
    /// Mood of a song (label, energy, valence, key, timeline) and the mood model's tools.
    Mood(mood::MoodArgs),
    /// Benchmarks (print tables).
    Bench(bench::Bench),
    /// The song library store: scan a folder into it, show its counts.
    Library(library::LibraryArgs),
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Analyze(a) => analyze::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Render(a) => render::run(a),
        Command::Scenes(a) => scenes::run(a),
        Command::Fpga(a) => fpga::run(a),
        Command::Mood(a) => mood::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Library(a) => library::run(a),
    }
}

fn main() -> ExitCode {
    let args = Cli::parse();
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let code = match e.downcast_ref::<raybeat_core::Error>() {
                Some(err) if err.is_bad_input() => 2,
                _ => 1,
            };
            eprintln!("raybeat: {e:#}");
            ExitCode::from(code)
        }
    }
}
