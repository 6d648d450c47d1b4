//! `lm lib add LIB.lml OBJ...`: keep compiled units in a library (the
//! thesis' bibliothécaire). An object of the same source replaces the old.

use crate::link::{read_input, Input};
use clap::{Args, Subcommand};
use lm::lme::{codec, Library};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct LibArgs {
    #[command(subcommand)]
    action: LibAction,
}

#[derive(Subcommand)]
enum LibAction {
    /// Add object files to a library (created if missing).
    Add {
        library: PathBuf,
        #[arg(required = true)]
        objects: Vec<PathBuf>,
    },
}

pub fn run(args: LibArgs) -> ExitCode {
    let LibAction::Add { library, objects } = args.action;
    let mut lib = if library.exists() {
        match read_input(&library) {
            Ok(Input::Library(l)) => l,
            Ok(_) => {
                eprintln!("{}: error: not a library (.lml)", library.display());
                return ExitCode::from(1);
            }
            Err(m) => {
                eprintln!("{m}");
                return ExitCode::from(1);
            }
        }
    } else {
        Library::default()
    };
    for p in &objects {
        match read_input(p) {
            Ok(Input::Object(o)) => {
                if o.units.iter().any(|u| u.kind == lm::lme::UnitKind::Program) {
                    eprintln!(
                        "{}: error: a library keeps procedures and functions, not a PROGRAMME",
                        p.display()
                    );
                    return ExitCode::from(1);
                }
                lib.objects.retain(|old| old.source != o.source);
                lib.objects.push(o);
            }
            Ok(_) => {
                eprintln!("{}: error: not an object file (.lmo)", p.display());
                return ExitCode::from(1);
            }
            Err(m) => {
                eprintln!("{m}");
                return ExitCode::from(1);
            }
        }
    }
    if let Err(e) = std::fs::write(&library, codec::write_library(&lib)) {
        eprintln!("{}: error: cannot write: {e}", library.display());
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
