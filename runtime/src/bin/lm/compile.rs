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
    /// the cell the program will run in: its channel names are ENTIER
    /// constants (lm.md §6)
    #[arg(long, value_name = "CELL")]
    cell: Option<PathBuf>,
}

/// The checker's settings for programs run in `cell`: its channel names
/// as predeclared ENTIER constants (lm.md §6), the front end knowing
/// nothing of cells.
pub fn options_for_cell(cell: &lm::cell::Cell) -> CheckOptions {
    cell.check_options()
}

/// The checker's settings of `--cell` (none: the defaults), or the cell's
/// errors written to stderr and exit status 1.
pub fn options_for_cell_arg(cell: Option<&PathBuf>) -> Result<CheckOptions, ExitCode> {
    match cell {
        None => Ok(CheckOptions::default()),
        Some(path) => match lm::cell::Cell::load(path, &lm::cell::CellOptions::from_env()) {
            Ok(cell) => Ok(options_for_cell(&cell)),
            Err(e) => {
                eprint!("{}", render::cell_error(&e));
                Err(ExitCode::from(1))
            }
        },
    }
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
    let opts = match options_for_cell_arg(args.cell.as_ref()) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let objs = match objects_or_errors(std::slice::from_ref(&args.file), &opts) {
        Ok(o) => o,
        Err(_) => return ExitCode::from(1),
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
