//! `lm check [--syntax] [--format text|json] FILE...`

use clap::{Args, ValueEnum};
use lm::check::CheckOptions;
use lm::frontend::{compile_paths, Depth};
use lm::render;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, ValueEnum, Default)]
pub enum Format {
    #[default]
    Text,
    Json,
}

#[derive(Args)]
pub struct CheckArgs {
    /// Parse only; a fragment of statements is accepted.
    #[arg(long)]
    syntax: bool,
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

pub fn run(args: CheckArgs) -> ExitCode {
    let depth = if args.syntax {
        Depth::Syntax
    } else {
        Depth::Check
    };
    let c = compile_paths(&args.files, depth, &CheckOptions::default());
    match args.format {
        Format::Text => eprint!("{}", render::human(&c.sources, &c.diagnostics)),
        Format::Json => println!("{}", render::json(&c.sources, &c.diagnostics)),
    }
    let status = if c.has_errors() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    };
    // The process is about to exit: freeing every tree node one by one
    // would only add time (as rustc does, leave it to the exit).
    std::mem::forget(c);
    status
}
