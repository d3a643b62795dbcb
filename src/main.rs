//! `asep-oracle`: the command-line face of the library. Every subcommand is a thin
//! layer over library calls; tables go to stdout (CSV, or JSON with `--format json`),
//! summaries to stderr. Exit status: 0 success, 1 when what was checked does not hold,
//! 2 on bad input.
#![forbid(unsafe_code)]

mod cli;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::main()
}
