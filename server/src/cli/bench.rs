//! `raybeat bench <what>`: benchmarks that print tables (speed lives here, never in tests).

use clap::{Args, Subcommand};

#[derive(Args, Debug)]
pub struct Bench {
    #[command(subcommand)]
    pub cmd: BenchCommand,
}

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Real-time factor of the audio analysis on one thread, side by side with aubio.
    Analysis(super::bench_analysis::BenchAnalysisArgs),
    /// Cone marching on/off per scene on the headless adapter; error against time.
    Render(super::bench_render::BenchRenderArgs),
    /// The FPGA model: cycles per frame vs cores, fidelity vs fraction width, simulated fps.
    Fpga(super::fpga::BenchArgs),
    /// WebSocket load: N clients against a real server on loopback, plus a stalled one.
    Server(super::bench_server::BenchServerArgs),
}

pub fn run(b: Bench) -> anyhow::Result<()> {
    match b.cmd {
        BenchCommand::Analysis(a) => super::bench_analysis::run(a),
        BenchCommand::Render(a) => super::bench_render::run(a),
        BenchCommand::Fpga(a) => super::fpga::bench(a),
        BenchCommand::Server(a) => super::bench_server::run(a),
    }
}
