//! Command-line interface: one file per command, this file only dispatches.

use clap::{Parser, Subcommand};

mod mood;

#[derive(Parser, Debug)]
#[command(name = "raybeat", version, about = "Music-driven ray-marched visuals: analysis, rendering, live server, FPGA model")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Mood of a song (label, energy, valence, key, timeline) and the mood model's tools.
    Mood(mood::MoodArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Mood(args) => mood::run(args),
    }
}
