//! `raybeat bench ...`: benchmarks that print tables (speed lives here, not in tests).

use clap::{Args, Subcommand};

#[derive(Args, Debug)]
pub struct Bench {
    #[command(subcommand)]
    pub cmd: BenchCommand,
}

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Cone marching on/off per scene on the headless adapter; error against time.
    Render(super::bench_render::BenchRenderArgs),
    /// WebSocket load: N clients against a real server on loopback, plus a stalled one.
    Server(super::bench_server::BenchServerArgs),
}

pub fn run(b: Bench) -> anyhow::Result<()> {
    match b.cmd {
        BenchCommand::Render(a) => super::bench_render::run(a),
        BenchCommand::Server(a) => super::bench_server::run(a),
    }
}
