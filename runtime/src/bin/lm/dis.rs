//! `lm dis (FILE.lmo | FILE.lmx)`: readable LM-E with source lines (read
//! from the source files when they can be found).

use crate::link::{read_input, Input};
use clap::Args;
use lm::lme::dis;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct DisArgs {
    file: PathBuf,
}

fn source_text(name: &str, beside: &Path) -> Option<String> {
    std::fs::read_to_string(name).ok().or_else(|| {
        let file = Path::new(name).file_name()?;
        std::fs::read_to_string(beside.parent()?.join(file)).ok()
    })
}

pub fn run(args: DisArgs) -> ExitCode {
    let text = match read_input(&args.file) {
        Ok(Input::Object(o)) => {
            let src = source_text(&o.source, &args.file);
            dis::object_listing(&o, src.as_deref())
        }
        Ok(Input::Executable(x)) => {
            let texts: Vec<Option<String>> = x
                .sources
                .iter()
                .map(|s| source_text(s, &args.file))
                .collect();
            dis::executable_listing(&x, |i| texts.get(i).and_then(|t| t.as_deref()))
        }
        Ok(Input::Library(l)) => {
            let mut out = String::new();
            for o in &l.objects {
                let src = source_text(&o.source, &args.file);
                out.push_str(&dis::object_listing(&o, src.as_deref()));
            }
            out
        }
        Err(m) => {
            eprintln!("{m}");
            return ExitCode::from(1);
        }
    };
    print!("{text}");
    ExitCode::SUCCESS
}
