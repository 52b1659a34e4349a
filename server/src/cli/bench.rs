//! `raybeat bench ...`: benchmarks that print tables (one subcommand per subsystem).

use clap::{Args, Subcommand};

#[derive(Args, Debug)]
pub struct Bench {
    #[command(subcommand)]
    pub cmd: BenchCommand,
}

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// The FPGA GPU: Verilator speed, cycles against cores, fidelity against f32.
    Fpga(super::fpga::BenchArgs),
}

pub fn run(b: Bench) -> anyhow::Result<()> {
    match b.cmd {
        BenchCommand::Fpga(a) => super::fpga::bench(a),
    }
}
