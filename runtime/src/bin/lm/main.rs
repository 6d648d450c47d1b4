//! `lm`: the command line of the LM compiler and executive (cli.md).
//!
//! Each subcommand lives in its own module; this file only dispatches.
//! Exit status: 0 success, 1 the program or input has an error, 2 usage.

mod check;
mod fmt;
mod render;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "lm",
    version,
    about = "LM robot language: check, format, compile, link, run"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Compile and link, report diagnostics, run nothing.
    Check(check::CheckArgs),
    /// Rewrite files in one keyword table (in place).
    Fmt(fmt::FmtArgs),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match cli.command {
        Command::Check(a) => check::run(a),
        Command::Fmt(a) => fmt::run(a),
    }
}
