//! Command-line interface: one file per command, this file only dispatches.

use clap::{Parser, Subcommand};

pub mod serve;

#[derive(Parser, Debug)]
#[command(name = "raybeat", version, about = "Music-driven ray-marched visuals: analysis, rendering, live server, FPGA model")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run the live visualiser server (REST + WebSocket + the page).
    Serve(serve::ServeArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Serve(a) => serve::run(a),
    }
}
