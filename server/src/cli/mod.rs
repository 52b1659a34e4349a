//! Command-line interface: one file per command, this file only dispatches.

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(name = "raybeat", version, about = "Music-driven ray-marched visuals: analysis, rendering, live server, FPGA model")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {}
}
