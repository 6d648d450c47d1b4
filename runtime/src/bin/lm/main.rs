//! `lm`: the command line of the LM compiler and executive (cli.md).
//!
//! Each subcommand lives in its own module; this file only dispatches.
//! Exit status: 0 success, 1 the program or input has an error, 2 usage.

// std's print macros panic on a closed or full stdout/stderr: `lm::cli`'s
// take their place in every module of the binary.
#[macro_use]
extern crate lm;

mod check;
mod compile;
mod default_cell;
mod dis;
mod fmt;
#[path = "lib.rs"]
mod librarian;
mod link;
mod lsp;
mod operator;
mod pace;
mod plan;
mod repl;
mod resume;
mod run;
mod validate;

use clap::{Parser, Subcommand};

// The front end allocates many small nodes; mimalloc halves its time.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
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
    /// Compile one source file to an object file (.lmo).
    Compile(compile::CompileArgs),
    /// Link object files and libraries into an executable (.lmx).
    Link(link::LinkArgs),
    /// Keep compiled units in a library (.lml).
    Lib(librarian::LibArgs),
    /// Compile, link and run a program, or run an executable.
    Run(Box<run::RunArgs>),
    /// Print LM-E readably, with source lines.
    Dis(dis::DisArgs),
    /// Run programs × cells × seeds in parallel; reports for CI and people.
    Validate(Box<validate::ValidateArgs>),
    /// The language server (LSP over standard input and output).
    Lsp(lsp::LspArgs),
    /// The interactive interpreter: statements run as they are typed.
    Repl(repl::ReplArgs),
    /// Rewrite the EN EVITANT motions known off line as VIA motions.
    Plan(plan::PlanArgs),
}

fn main() -> ExitCode {
    lm::cli::main(command)
}

fn command() -> ExitCode {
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
        Command::Compile(a) => compile::run(a),
        Command::Link(a) => link::run(a),
        Command::Lib(a) => librarian::run(a),
        Command::Run(a) => run::run(*a),
        Command::Dis(a) => dis::run(a),
        Command::Validate(a) => validate::run(*a),
        Command::Lsp(a) => lsp::run(a),
        Command::Repl(a) => repl::run(a),
        Command::Plan(a) => plan::run(a),
    }
}
