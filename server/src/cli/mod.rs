//! Command-line interface: one file per command, this file only dispatches.

use clap::{Parser, Subcommand};

mod analyze;
mod bench;
mod bench_analysis;
mod bench_render;
mod render;
mod scenes;

#[derive(Parser, Debug)]
#[command(name = "raybeat", version, about = "Music-driven ray-marched visuals: analysis, rendering, live server, FPGA model")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Analyse a song (or the built-in demo) and print a summary or JSON
    Analyze(analyze::AnalyzeArgs),
    /// Render a frame, a PNG sequence or an mp4 of a scene driven by a song
    Render(render::RenderArgs),
    /// List the scene catalog
    Scenes(scenes::ScenesArgs),
    /// Benchmarks that print a table
    Bench {
        #[command(subcommand)]
        cmd: bench::BenchCommand,
    },
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Analyze(a) => analyze::run(a),
        Command::Render(a) => render::run(a),
        Command::Scenes(a) => scenes::run(a),
        Command::Bench { cmd } => bench::run(cmd),
    }
}
