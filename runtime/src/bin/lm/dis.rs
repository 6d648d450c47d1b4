//! `lm dis (FILE.lmo | FILE.lmx)`: readable LM-E with source lines (read
//! from the source files when they can be found).

use crate::link::{read_input, Input};
use clap::Args;
use lm::lme::dis;
use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct DisArgs {
    file: PathBuf,
}

/// The text of a source the object names, for its lines. The name is data
/// from the file, so it is never followed anywhere: only a relative path
/// without `..` (from the working directory, as `lm compile` was given
/// it) or the file of that name beside the object, and only a regular
/// `.lm` file.
fn source_text(name: &str, beside: &Path) -> Option<String> {
    let named = Path::new(name);
    if named.extension().is_none_or(|e| e != "lm") {
        return None;
    }
    let plain = !named.is_absolute()
        && named
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
    let read = |p: &Path| {
        std::fs::metadata(p)
            .ok()
            .filter(|m| m.is_file())
            .and_then(|_| std::fs::read_to_string(p).ok())
    };
    plain.then(|| read(named)).flatten().or_else(|| {
        let file = named.file_name()?;
        read(&beside.parent()?.join(file))
    })
}

pub fn run(args: DisArgs) -> ExitCode {
    let text = match read_input(&args.file) {
        Ok(Input::Object(o)) => dis::object_listing(&o, |name| source_text(name, &args.file)),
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
                out.push_str(&dis::object_listing(o, |name| {
                    source_text(name, &args.file)
                }));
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
