//! The executive's background task: runs a linked LM-E executable on a
//! stack machine (thesis ch. 2 §3), with the world model of frames and
//! solids, ECRIRE/LIRE on the terminal and confined files, runtime errors
//! located through the line table, and the cost model of lm.md §9.
//!
//! Physical statements and sensors go to a [`Host`] (the motion executive);
//! with [`NoHost`] they end the run with a "needs a cell and the motion
//! executive" error at their line. The VM knows its host only through the
//! [`Host`] trait: the host's errors travel as [`ErrorKind::Host`], whose
//! [`HostError`] the VM locates (at the DEPLACER that started a failing
//! motion, through [`HostFailure::started_at`]) without knowing its type.

pub mod error;
pub mod files;
mod fuse;
pub mod host;
pub mod machine;
pub mod print;
pub mod program;
pub mod stop;
pub mod world;

pub use error::{ErrorKind, RuntimeError, TaskWait, WaitFor};
pub use files::FilePolicy;
pub use host::{
    ChannelData, ChannelType, Host, HostError, HostFailure, NoHost, PhysicalRequest, SensorValue,
};
pub use machine::globals::GlobalValue;
pub use machine::RunSummary;
pub use program::Program;
pub use stop::StopFlag;

use crate::math::Iso3;
use std::io::{BufRead, Write};

/// How a run goes (`lm run` options and the cell's `[executive]` table).
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// `--max-time` [s of executive time]
    pub max_time: f64,
    /// LM-E words per second of the simulated controller
    pub controller_ips: f64,
    /// `--cycles N`: `None` runs each CYCLE once, `Some(0)` until stopped
    pub cycles: Option<u64>,
    pub files: FilePolicy,
    /// the poses of `ROBOT(1..)` in STATION; empty: no cell
    pub robots: Vec<Iso3>,
}

impl Default for RunConfig {
    fn default() -> RunConfig {
        RunConfig {
            max_time: 3600.0,
            controller_ips: 2.0e6,
            cycles: None,
            files: FilePolicy::default(),
            robots: Vec::new(),
        }
    }
}

/// Runs a loaded program with the given terminal.
// A run's error is built once, at its end: its size costs nothing.
#[allow(clippy::result_large_err)]
pub fn run(
    program: &Program,
    config: &RunConfig,
    stdin: &mut dyn BufRead,
    stdout: &mut dyn Write,
) -> Result<RunSummary, RuntimeError> {
    run_with(program, config, stdin, stdout, &mut NoHost)
}

/// Runs a loaded program whose physical statements go to `host`.
// A run's error is built once, at its end: its size costs nothing.
#[allow(clippy::result_large_err)]
pub fn run_with(
    program: &Program,
    config: &RunConfig,
    stdin: &mut dyn BufRead,
    stdout: &mut dyn Write,
    host: &mut dyn Host,
) -> Result<RunSummary, RuntimeError> {
    machine::Machine::new(program, config, stdin, stdout, host).run()
}

/// Runs a loaded program like [`run_with`], then reads its variables where
/// the run left them (ended or failed): `lm repl`'s `:vars`.
#[allow(clippy::result_large_err)]
pub fn run_reading_globals(
    program: &Program,
    config: &RunConfig,
    stdin: &mut dyn BufRead,
    stdout: &mut dyn Write,
    host: &mut dyn Host,
) -> (Result<RunSummary, RuntimeError>, Vec<GlobalValue>) {
    machine::Machine::new(program, config, stdin, stdout, host).run_reading_globals()
}
