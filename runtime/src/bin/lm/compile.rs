//! `lm compile FILE -o OUT.lmo`: one source file to one object file.

use clap::Args;
use lm::check::CheckOptions;
use lm::frontend::{compile_paths, Depth};
use lm::lme::codec;
use lm::lme::ObjectFile;
use lm::render;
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
    objects_or_errors(files, &CheckOptions::default()).map_err(|_| ExitCode::from(1))
}

/// The checker's settings for programs run in `cell`: its channel names
/// as predeclared ENTIER constants (lm.md §6), the front end knowing
/// nothing of cells.
pub fn options_for_cell(cell: &lm::cell::Cell) -> CheckOptions {
    cell.check_options()
}

/// The object files of `files`, or the errors that stopped them as (line,
/// column, message) of the source (diagnostics are written to stderr either
/// way).
pub fn objects_or_errors(
    files: &[PathBuf],
    opts: &CheckOptions,
) -> Result<Vec<ObjectFile>, Vec<(u32, u32, String)>> {
    let c = compile_paths(files, Depth::Check, opts);
    if !c.diagnostics.is_empty() {
        eprint!("{}", render::human(&c.sources, &c.diagnostics));
    }
    let located = |ds: &[lm::diagnostic::Diagnostic]| -> Vec<(u32, u32, String)> {
        ds.iter()
            .filter(|d| d.is_error())
            .map(|d| {
                let (_, line, col) = c.sources.locate(d.span);
                (line, col, d.message.clone())
            })
            .collect()
    };
    if c.has_errors() {
        return Err(located(&c.diagnostics));
    }
    c.checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .map_err(|d| {
            eprint!("{}", render::human(&c.sources, std::slice::from_ref(&d)));
            located(&[d])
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
