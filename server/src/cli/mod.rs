//! Command-line interface: one file per command, this file only dispatches.

use clap::{Parser, Subcommand};

mod analyze;
mod bench;
mod bench_analysis;
mod mood;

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
    /// Benchmarks that print a table
    Bench {
        #[command(subcommand)]
        cmd: bench::BenchCommand,
    },
    /// Mood of a song (label, energy, valence, key, timeline) and the mood model's tools.
    Mood(mood::MoodArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Analyze(a) => analyze::run(a),
        Command::Bench { cmd } => bench::run(cmd),
        Command::Mood(args) => mood::run(args),
    }
}
