//! `lm fmt [--lang fr|en] [--check] FILE...`: rewrite keywords in one
//! table, in place; comments, layout and names are kept. A file with
//! syntax errors is left unchanged (status 1).

use clap::{Args, ValueEnum};
use lm::diagnostic::SourceMap;
use lm::render;
use lm::syntax::token::Lang;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum LangArg {
    Fr,
    En,
}

#[derive(Args)]
pub struct FmtArgs {
    /// The keyword table to write (default: the file's main table).
    #[arg(long, value_enum)]
    lang: Option<LangArg>,
    /// Change nothing; exit 1 if a file is not already in that form.
    #[arg(long)]
    check: bool,
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

pub fn run(args: FmtArgs) -> ExitCode {
    let mut status = ExitCode::SUCCESS;
    for path in &args.files {
        let name = path.to_string_lossy().into_owned();
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("{name}:1:1: error: cannot read {name}: {e}");
                status = ExitCode::from(1);
                continue;
            }
        };
        let mut sources = SourceMap::new();
        let id = sources.add(name.clone(), text.clone());
        let lang = args.lang.map(|l| match l {
            LangArg::Fr => Lang::Fr,
            LangArg::En => Lang::En,
        });
        let out = match lm::fmt::rewrite(&text, id, lang) {
            Ok(out) => out,
            Err(e) => {
                let lm::fmt::FmtError::Syntax { diagnostics } = &e;
                eprint!("{}", render::human(&sources, diagnostics));
                eprintln!("{name}: error: {e}");
                status = ExitCode::from(1);
                continue;
            }
        };
        if out == text {
            continue;
        }
        if args.check {
            eprintln!("{name}: would be rewritten");
            status = ExitCode::from(1);
        } else if let Err(e) = std::fs::write(path, out) {
            eprintln!("{name}:1:1: error: cannot write {name}: {e}");
            status = ExitCode::from(1);
        }
    }
    status
}
