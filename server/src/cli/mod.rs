//! Command-line interface: one file per command, this file only dispatches.

use clap::{Parser, Subcommand};

mod analyze;
mod bench;
mod bench_analysis;
mod bench_render;
mod bench_render_diagnose;
mod bench_server;
mod fpga;
mod mood;
mod render;
mod scenes;
mod serve;
mod song_frames;
mod svg_chart;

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
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Analyze(a) => analyze::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Render(a) => render::run(a),
        Command::Scenes(a) => scenes::run(a),
        Command::Fpga(a) => fpga::run(a),
        Command::Mood(a) => mood::run(a),
        Command::Bench(a) => bench::run(a),
    }
}
