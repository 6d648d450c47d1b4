//! What the workspace's binaries (`lm`, `lmgeo`, `lmtraj`) share around
//! their `main`: cli.md's "no input, however bad, may make a command panic".
//!
//! The library itself never prints; this module is the one place the
//! binaries' text reaches standard output and error, so that a closed pipe
//! or a full device is handled once:
//! - a closed pipe (EPIPE: `lm dis x.lmo | head -1`) ends the command
//!   quietly with status 141, as a Unix tool killed by SIGPIPE would (Rust
//!   ignores SIGPIPE; restoring its default action would need `unsafe`,
//!   which the libraries forbid);
//! - a write that fails otherwise (ENOSPC: `> /dev/full`) is remembered,
//!   the command goes on, and [`main`] turns its status into 1 with the
//!   reason on standard error (a full stderr cannot be told anything);
//! - the command runs on a thread with a large stack, so that the deep
//!   trees a generator writes (a sum of 50,000 terms) are walked by the
//!   recursive passes instead of overflowing the main thread's 8 MiB.

use std::fmt;
use std::io::Write;
use std::process::ExitCode;
use std::sync::Mutex;

/// The stack of the command's thread [bytes]. Only touched pages are
/// allocated; the front end's depth limits keep well inside it.
pub const STACK_BYTES: usize = 1 << 30;

/// The first failed write to standard output, if any.
static STDOUT_ERROR: Mutex<Option<String>> = Mutex::new(None);

/// The status of a command whose reader went away (128 + SIGPIPE).
pub const BROKEN_PIPE_STATUS: i32 = 141;

/// Runs `command` as the binary's main: a large stack, status 141 when
/// standard output's reader went away, and status 1 when standard output
/// could not be written otherwise.
pub fn main(command: impl FnOnce() -> ExitCode + Send + 'static) -> ExitCode {
    let code = match std::thread::Builder::new()
        .name("main-command".into())
        .stack_size(STACK_BYTES)
        .spawn(command)
    {
        Ok(handle) => match handle.join() {
            Ok(code) => code,
            // the panic message is already on stderr
            Err(_) => ExitCode::from(101),
        },
        Err(e) => {
            err(format_args!(
                "error: cannot start the command's thread: {e}\n"
            ));
            return ExitCode::from(1);
        }
    };
    if let Err(e) = std::io::stdout().lock().flush() {
        note_stdout_error(&e);
    }
    let failed = STDOUT_ERROR.lock().map(|g| g.clone()).unwrap_or(None);
    match failed {
        Some(reason) => {
            err(format_args!(
                "error: cannot write to standard output: {reason}\n"
            ));
            ExitCode::from(1)
        }
        None => code,
    }
}

fn note_stdout_error(e: &std::io::Error) {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        // nobody reads any more: end as SIGPIPE would, quietly
        std::process::exit(BROKEN_PIPE_STATUS);
    }
    if let Ok(mut g) = STDOUT_ERROR.lock() {
        g.get_or_insert_with(|| e.to_string());
    }
}

/// Writes to standard output; a failure is remembered for [`main`].
pub fn out(args: fmt::Arguments) {
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        note_stdout_error(&e);
    }
}

/// Writes to standard error; a failure is dropped (there is nowhere left
/// to say it), the command's status still tells.
pub fn err(args: fmt::Arguments) {
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// Whether a write to standard output has failed so far.
pub fn stdout_failed() -> bool {
    STDOUT_ERROR.lock().map(|g| g.is_some()).unwrap_or(false)
}

// The binaries' `println!`, `print!`, `eprintln!` and `eprint!`: a binary
// that says `#[macro_use] extern crate lm;` gets these in place of std's
// (which panic on a closed or full stream) in every one of its modules.

#[macro_export]
macro_rules! println {
    () => { $crate::cli::out(format_args!("\n")) };
    ($($t:tt)*) => { $crate::cli::out(format_args!("{}\n", format_args!($($t)*))) };
}

#[macro_export]
macro_rules! print {
    ($($t:tt)*) => { $crate::cli::out(format_args!($($t)*)) };
}

#[macro_export]
macro_rules! eprintln {
    () => { $crate::cli::err(format_args!("\n")) };
    ($($t:tt)*) => { $crate::cli::err(format_args!("{}\n", format_args!($($t)*))) };
}

#[macro_export]
macro_rules! eprint {
    ($($t:tt)*) => { $crate::cli::err(format_args!($($t)*)) };
}
