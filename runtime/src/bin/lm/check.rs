//! `lm check [--syntax] [--format text|json] FILE...`: compile and link
//! (cli.md), run nothing.

use clap::{Args, ValueEnum};
use lm::diagnostic::{Diagnostic, SourceMap, Span};
use lm::frontend::{compile_paths, Compilation, Depth};
use lm::link::{LinkError, LinkErrorKind};
use lm::render;
use lm::syntax::ast::{Item, UnitKind};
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
    /// the cell the program will run in: its channel names are ENTIER
    /// constants (lm.md §6)
    #[arg(long, value_name = "CELL")]
    cell: Option<PathBuf>,
}

pub fn run(args: CheckArgs) -> ExitCode {
    let depth = if args.syntax {
        Depth::Syntax
    } else {
        Depth::Check
    };
    let opts = match crate::compile::options_for_cell_arg(args.cell.as_ref()) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let mut c = compile_paths(&args.files, depth, &opts);
    if depth == Depth::Check && !c.has_errors() {
        if let Some(d) = link_diagnostic(&c) {
            c.diagnostics.push(d);
        }
    }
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

/// Compiles and links a clean compilation that holds a PROGRAMME, as `lm
/// run` would, and returns the first error of either as a diagnostic. Files
/// without a PROGRAMME are units for a library: their calls are resolved
/// when a program is linked with them, so they are not linked here.
fn link_diagnostic(c: &Compilation) -> Option<Diagnostic> {
    let has_programme = c.parsed.iter().any(|p| {
        p.file
            .items
            .iter()
            .any(|i| matches!(i, Item::Unit(u) if u.kind == UnitKind::Programme))
    });
    if !has_programme {
        return None;
    }
    let objects = match c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
    {
        Ok(o) => o,
        Err(d) => return Some(d),
    };
    lm::link::link(&objects, &[])
        .err()
        .map(|e| located(&c.sources, &e))
}

/// A link error anchored at the line it names (the whole line without its
/// indentation), so it renders with its source like the checker's.
fn located(sources: &SourceMap, e: &LinkError) -> Diagnostic {
    let file = sources
        .files()
        .iter()
        .position(|f| f.name == e.file)
        .unwrap_or(0);
    let f = &sources.files()[file];
    let starts = f.line_starts();
    let line = (e.line.max(1) as usize - 1).min(starts.len() - 1);
    let start = starts[line] as usize;
    let end = starts.get(line + 1).map_or(f.text.len(), |&s| s as usize);
    let text = &f.text[start..end];
    let indent = text.len() - text.trim_start().len();
    let span = Span::new(
        lm::diagnostic::FileId(file as u32),
        start + indent,
        start + text.trim_end().len().max(indent),
    );
    let d = Diagnostic::error(span, e.kind.to_string());
    match &e.kind {
        LinkErrorKind::Undefined { name, .. } => d.with_note(format!(
            "help: give `lm check` the file that defines {name} too (`lm check main.lm other.lm`)"
        )),
        _ => d,
    }
}
