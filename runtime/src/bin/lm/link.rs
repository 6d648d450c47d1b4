//! `lm link (OBJ | LIB.lml)... -o OUT.lmx`: object files and libraries to
//! an executable.

use clap::Args;
use lm::lme::{codec, Executable, Library, ObjectFile};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct LinkArgs {
    /// object files (.lmo) and libraries (.lml)
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// the executable to write
    #[arg(short = 'o', value_name = "OUT.lmx")]
    output: PathBuf,
}

/// A compiled input, told apart by its magic number.
pub enum Input {
    Object(ObjectFile),
    Library(Library),
    Executable(Executable),
}

/// Reads an .lmo, .lml or .lmx; the message names the file.
pub fn read_input(path: &Path) -> Result<Input, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("{}: error: cannot read: {e}", path.display()))?;
    let err = |e: codec::LoadError| format!("{}: error: {e}", path.display());
    match bytes.get(..4) {
        Some(m) if m == codec::MAGIC_LIBRARY => {
            codec::read_library(&bytes).map(Input::Library).map_err(err)
        }
        Some(m) if m == codec::MAGIC_EXECUTABLE => codec::read_executable(&bytes)
            .map(Input::Executable)
            .map_err(err),
        _ => codec::read_object(&bytes).map(Input::Object).map_err(err),
    }
}

/// Links and reports a link error in the `FILE:LINE:COL: error:` form.
pub fn link_inputs(objects: &[ObjectFile], libraries: &[Library]) -> Result<Executable, ExitCode> {
    lm::link::link(objects, libraries).map_err(|e| {
        eprintln!("{}:{}:1: error: {}", e.file, e.line.max(1), e.kind);
        ExitCode::from(1)
    })
}

pub fn run(args: LinkArgs) -> ExitCode {
    let mut objects = Vec::new();
    let mut libraries = Vec::new();
    for p in &args.inputs {
        match read_input(p) {
            Ok(Input::Object(o)) => objects.push(o),
            Ok(Input::Library(l)) => libraries.push(l),
            Ok(Input::Executable(_)) => {
                eprintln!(
                    "{}: error: an executable cannot be linked again",
                    p.display()
                );
                return ExitCode::from(1);
            }
            Err(m) => {
                eprintln!("{m}");
                return ExitCode::from(1);
            }
        }
    }
    let exe = match link_inputs(&objects, &libraries) {
        Ok(x) => x,
        Err(c) => return c,
    };
    if let Err(e) = std::fs::write(&args.output, codec::write_executable(&exe)) {
        eprintln!("{}: error: cannot write: {e}", args.output.display());
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
