//! `raybeat bench <what>`: benchmarks that print a table (speed lives here, never in tests).

use clap::Subcommand;

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Real-time factor of the audio analysis on one thread, side by side with aubio
    Analysis(super::bench_analysis::BenchAnalysisArgs),
}

pub fn run(cmd: BenchCommand) -> anyhow::Result<()> {
    match cmd {
        BenchCommand::Analysis(a) => super::bench_analysis::run(a),
    }
}
