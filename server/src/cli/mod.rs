//! Command-line interface: one file per command, this file only dispatches.

use clap::{Parser, Subcommand};

pub mod bench;
pub mod fpga;

#[derive(Parser, Debug)]
#[command(name = "raybeat", version, about = "Music-driven ray-marched visuals: analysis, rendering, live server, FPGA model")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// The FPGA GPU: render on the Verilator model, write RTL test vectors.
    Fpga(fpga::FpgaArgs),
    /// Benchmarks that print tables.
    Bench(bench::Bench),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Fpga(a) => fpga::run(a),
        Command::Bench(b) => bench::run(b),
    }
}
