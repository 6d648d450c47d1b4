//! `lm compile FILE -o OUT.lmo`: one source file to one object file.

use crate::render;
use clap::Args;
use lm::check::CheckOptions;
use lm::frontend::{compile_paths, Depth};
use lm::lme::codec;
use lm::lme::ObjectFile;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct CompileArgs {
    file: PathBuf,
    /// the object file to write
    #[arg(short = 'o', value_name = "OUT.lmo")]
    output: PathBuf,
}

/// Checks and compiles source files together (so units in one may call
/// units in another), one object per file; diagnostics go to stderr.
pub fn objects_of(files: &[PathBuf]) -> Result<Vec<ObjectFile>, ExitCode> {
    let c = compile_paths(files, Depth::Check, &CheckOptions::default());
    if !c.diagnostics.is_empty() {
        eprint!("{}", render::human(&c.sources, &c.diagnostics));
    }
    if c.has_errors() {
        return Err(ExitCode::from(1));
    }
    lm::codegen::compile_all(&c).map_err(|d| {
        eprint!("{}", render::human(&c.sources, &[d]));
        ExitCode::from(1)
    })
}

pub fn run(args: CompileArgs) -> ExitCode {
    let objs = match objects_of(std::slice::from_ref(&args.file)) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let Some(obj) = objs.into_iter().next() else {
        return ExitCode::from(1);
    };
    if let Err(e) = std::fs::write(&args.output, codec::write_object(&obj)) {
        eprintln!("{}: error: cannot write: {e}", args.output.display());
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
