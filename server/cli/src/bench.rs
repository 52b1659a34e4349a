//! `raybeat bench <what>`: the benchmarks live in the lab crate (raybeat_lab::bench); this
//! file only names the subcommands.

use clap::{Args, Subcommand};
use raybeat_lab::bench;

#[derive(Args, Debug)]
pub struct Bench {
    #[command(subcommand)]
    pub cmd: BenchCommand,
}

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Real-time factor of the audio analysis on one thread, side by side with aubio.
    Analysis(bench::analysis::BenchAnalysisArgs),
    /// Cone marching on/off per scene on the headless adapter; error against time.
    Render(bench::render::BenchRenderArgs),
    /// The FPGA model: cycles per frame vs cores, fidelity vs fraction width, simulated fps.
    Fpga(bench::fpga::BenchArgs),
    /// WebSocket load: N clients against a real server on loopback, plus a stalled one.
    Server(bench::server::BenchServerArgs),
    /// The library: N songs in --music, first scan, memory, restart, search and sort latency.
    Library(bench::library::BenchLibraryArgs),
}

pub fn run(b: Bench) -> anyhow::Result<()> {
    match b.cmd {
        BenchCommand::Analysis(a) => bench::analysis::run(a),
        BenchCommand::Render(a) => bench::render::run(a),
        BenchCommand::Fpga(a) => bench::fpga::bench(a),
        BenchCommand::Server(a) => bench::server::run(a),
        BenchCommand::Library(a) => bench::library::run(a),
    }
}
