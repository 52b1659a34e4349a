//! The `raybeat` binary: `main -> run(cli) -> ExitCode`.
//! Exit codes: 0 success, 1 internal/runtime failure, 2 bad input (one-line message).

use clap::Parser;
use std::process::ExitCode;

mod cli;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let code = match e.downcast_ref::<raybeat::Error>() {
                Some(err) if err.is_bad_input() => 2,
                _ => 1,
            };
            eprintln!("raybeat: {e:#}");
            ExitCode::from(code)
        }
    }
}
