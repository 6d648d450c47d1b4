//! Batch validation (`lm validate`, cli.md): every program × every cell ×
//! seeds 1..N, in parallel, each run on its own executive, the results in
//! the batch's order whatever order the runs ended in.
//!
//! Programs are compiled once and cells loaded once by the caller; the
//! runs share them read-only (`Arc`), and nothing else: each run makes
//! its executive, its world and its own folder for the files it writes.
//! A panic inside one run is caught and becomes that run's failure; the
//! other runs go on.

pub mod html;
pub mod junit;
mod outcome;
pub mod report;
mod scratch;
pub mod shard;
pub mod summary;

pub use outcome::{Event, Failure, FailureKind, Location, RunOutcome};
pub use scratch::RunFolders;
pub use shard::Shard;

use crate::cell::Cell;
use crate::check::CheckOptions;
use crate::diagnostic::Diagnostic;
use crate::executive::trace::{Thinned, TraceSink};
use crate::executive::{Executive, TraceRow};
use crate::frontend::{compile_paths, Compilation, Depth};
use crate::replay::Start;
use crate::vm::{self, FilePolicy, Program, RunConfig};
use crate::{codegen, link};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A program of the batch, compiled once (once per set of the cells'
/// channel names, which are constants of the program).
#[derive(Clone, Debug)]
pub struct BatchProgram {
    /// the first file's name as the user gave it (the report's `file`)
    pub name: String,
    /// the folder its runs take relative file paths in
    pub dir: PathBuf,
    /// the linked program, or the compile (or link) error every one of
    /// its runs fails with: one per cell of the batch, or one for all
    pub compiled: Vec<Result<Arc<Program>, Failure>>,
}

impl BatchProgram {
    /// Compiles and links `files` (one holds the PROGRAMME) once for all
    /// the runs; the compilation is returned for its diagnostics.
    pub fn compile(files: &[PathBuf]) -> (BatchProgram, Compilation) {
        BatchProgram::compile_with(files, &CheckOptions::default())
    }

    /// Compiles `files` for each of `cells` (once per distinct set of
    /// channel names); the first compilation is returned for its
    /// diagnostics.
    pub fn compile_for(files: &[PathBuf], cells: &[&Cell]) -> (BatchProgram, Compilation) {
        let mut done: Vec<(CheckOptions, Result<Arc<Program>, Failure>)> = Vec::new();
        let mut first = None;
        let mut compiled = Vec::new();
        for cell in cells {
            let opts = cell.check_options();
            let build = match done.iter().find(|(o, _)| o.channels == opts.channels) {
                Some((_, b)) => b.clone(),
                None => {
                    let (p, c) = BatchProgram::compile_with(files, &opts);
                    let b = p.compiled.into_iter().next().unwrap_or_else(|| {
                        Err(Failure {
                            kind: FailureKind::Compile,
                            message: "nothing compiled".into(),
                            at: None,
                        })
                    });
                    first.get_or_insert(c);
                    done.push((opts, b.clone()));
                    b
                }
            };
            compiled.push(build);
        }
        match first {
            Some(c) => (
                BatchProgram {
                    name: files
                        .first()
                        .map(|f| f.display().to_string())
                        .unwrap_or_default(),
                    dir: program_dir(files),
                    compiled,
                },
                c,
            ),
            // no cell: one build with no channel names
            None => BatchProgram::compile(files),
        }
    }

    /// The build for cell `cell` of the batch.
    pub fn build(&self, cell: usize) -> Option<&Result<Arc<Program>, Failure>> {
        self.compiled.get(cell).or_else(|| self.compiled.last())
    }

    /// One build for every cell, with a cell's checker settings
    /// (`Cell::check_options`).
    pub fn compile_with(files: &[PathBuf], opts: &CheckOptions) -> (BatchProgram, Compilation) {
        let name = files
            .first()
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        let dir = program_dir(files);
        let c = compile_paths(files, Depth::Check, opts);
        let failure = |c: &Compilation, d: &Diagnostic| {
            let (file, line, col) = c.sources.locate(d.span);
            Failure {
                kind: FailureKind::Compile,
                message: d.message.clone(),
                at: Some(Location {
                    file: file.to_string(),
                    line,
                    col,
                }),
            }
        };
        let compiled = match c.diagnostics.iter().find(|d| d.is_error()) {
            Some(d) => Err(failure(&c, d)),
            None => c
                .checked()
                .and_then(|checked| codegen::compile_all(checked, &c.sources, &c.root_files()))
                .map_err(|d| failure(&c, &d))
                .and_then(|objects| {
                    link::link(&objects, &[]).map_err(|e| Failure {
                        kind: FailureKind::Compile,
                        message: e.kind.to_string(),
                        at: Some(Location {
                            file: e.file.clone(),
                            line: e.line.max(1),
                            col: 1,
                        }),
                    })
                })
                .and_then(|exe| {
                    Program::load(&exe).map(Arc::new).map_err(|e| Failure {
                        kind: FailureKind::Compile,
                        message: e.to_string(),
                        at: None,
                    })
                }),
        };
        (
            BatchProgram {
                name,
                dir,
                compiled: vec![compiled],
            },
            c,
        )
    }
}

/// The folder of a program's first file.
fn program_dir(files: &[PathBuf]) -> PathBuf {
    files
        .first()
        .and_then(|p| p.parent())
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf()
}

/// A cell of the batch, loaded once.
#[derive(Clone, Debug)]
pub struct BatchCell {
    /// the cell file's name as the user gave it (the report's `cell`)
    pub name: String,
    pub cell: Arc<Cell>,
}

/// How the batch runs.
#[derive(Clone, Debug)]
pub struct BatchConfig {
    /// seeds 1..=seeds for each (program, cell)
    pub seeds: u64,
    /// parallel runs (0: one per core)
    pub jobs: usize,
    /// each run's `--max-time` [s of executive time]
    pub max_time: f64,
    /// the part of the batch to run (`--shard K/N`); None: all
    pub shard: Option<Shard>,
}

impl Default for BatchConfig {
    fn default() -> BatchConfig {
        BatchConfig {
            seeds: 1,
            jobs: 0,
            max_time: 3600.0,
            shard: None,
        }
    }
}

/// One run of the batch: indices into the batch's programs and cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunKey {
    pub program: usize,
    pub cell: usize,
    pub seed: u64,
}

/// A run and how it ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunResult {
    pub file: String,
    pub cell: String,
    pub seed: u64,
    #[serde(flatten)]
    pub outcome: RunOutcome,
}

/// Why a batch could not run at all.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    #[error("cannot start {jobs} parallel jobs: {reason}")]
    Jobs { jobs: usize, reason: String },
    #[error("cannot make the runs' temporary folder: {reason}")]
    Folder { reason: String },
}

/// The runs of the batch, in order (program, cell, seed), less those of
/// other shards.
pub fn keys(programs: &[BatchProgram], cells: &[BatchCell], config: &BatchConfig) -> Vec<RunKey> {
    let mut keys = Vec::new();
    for (p, prog) in programs.iter().enumerate() {
        for (c, cell) in cells.iter().enumerate() {
            for seed in 1..=config.seeds {
                let mine = config
                    .shard
                    .is_none_or(|s| s.takes(&prog.name, &cell.name, seed));
                if mine {
                    keys.push(RunKey {
                        program: p,
                        cell: c,
                        seed,
                    });
                }
            }
        }
    }
    keys
}

/// Runs the batch; `progress` hears of each run as it ends (from the
/// worker threads, in no set order).
pub fn run_batch(
    programs: &[BatchProgram],
    cells: &[BatchCell],
    config: &BatchConfig,
    progress: &(dyn Fn(&RunResult) + Sync),
) -> Result<Vec<RunResult>, BatchError> {
    let keys = keys(programs, cells, config);
    let folders = RunFolders::new().map_err(|e| BatchError::Folder {
        reason: e.to_string(),
    })?;
    let folders = &folders;
    run_keys(&keys, config.jobs, progress, |&k| {
        let result = RunResult {
            file: programs[k.program].name.clone(),
            cell: cells[k.cell].name.clone(),
            seed: k.seed,
            outcome: RunOutcome::default(),
        };
        (result, move || {
            RunOf {
                program: &programs[k.program],
                build: k.cell,
                cell: &cells[k.cell].cell,
                seed: k.seed,
                config,
                folders,
            }
            .run()
        })
    })
}

/// Runs `keys` on `jobs` threads: `make` gives each run's result skeleton
/// (file, cell, seed) and the work that makes its outcome. A panic in the
/// work is the run's failure of kind `panic`; the results keep the order
/// of `keys`.
pub fn run_keys<K, W>(
    keys: &[K],
    jobs: usize,
    progress: &(dyn Fn(&RunResult) + Sync),
    make: impl Fn(&K) -> (RunResult, W) + Sync,
) -> Result<Vec<RunResult>, BatchError>
where
    K: Sync,
    W: FnOnce() -> RunOutcome,
{
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| BatchError::Jobs {
            jobs,
            reason: e.to_string(),
        })?;
    Ok(pool.install(|| {
        keys.par_iter()
            .map(|k| {
                let (mut result, work) = make(k);
                result.outcome = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(work))
                {
                    Ok(o) => o,
                    Err(payload) => RunOutcome::panicked(&*payload, result.seed),
                };
                progress(&result);
                result
            })
            .collect()
    }))
}

/// One run of a batch: the program (its build for the batch's cell
/// `build`), the cell, the seed, the batch's settings and its run folders.
#[derive(Clone, Copy)]
pub struct RunOf<'a> {
    pub program: &'a BatchProgram,
    /// the build to run (`BatchProgram::build`): the cell's index in the batch
    pub build: usize,
    pub cell: &'a Cell,
    pub seed: u64,
    pub config: &'a BatchConfig,
    pub folders: &'a RunFolders,
}

/// A run made again for its account (the same run: the simulation is
/// deterministic): its trace thinned to at most `rows` rows per robot, and
/// its 3D replay's scene.
pub struct Retraced {
    pub rows: Vec<TraceRow>,
    pub scene: crate::replay::Scene,
}

impl RunOf<'_> {
    /// The run: the program on a fresh executive of the cell, with the
    /// seed, no standard input, its output kept only for the report, its
    /// writes in a folder of its own.
    pub fn run(&self) -> RunOutcome {
        self.watched(Watchers::default())
    }

    /// The run made again for its account.
    pub fn retrace(&self, rows: usize) -> Option<Retraced> {
        let kept = Arc::new(Mutex::new(Thinned::new(rows)));
        let mut out = None;
        let cell = self.cell;
        self.watched(Watchers {
            sink: Some(Box::new(Arc::clone(&kept))),
            inspect: Some(&mut |start: &Start, exec: &Executive| {
                let t = std::mem::replace(
                    &mut *kept.lock().unwrap_or_else(|p| p.into_inner()),
                    Thinned::new(0),
                );
                let rows = t.into_rows();
                let scene = crate::replay::scene(cell, exec, start, &rows, &Default::default());
                out = Some(Retraced { rows, scene });
            }),
        });
        out
    }
}

/// What looks at a finished run: the world as it started, the executive.
type Inspect<'a> = &'a mut dyn FnMut(&Start, &Executive);

/// What watches a run besides its outcome: a sink of its trace rows, and
/// a look at the executive once it ended.
#[derive(Default)]
struct Watchers<'a> {
    sink: Option<Box<dyn TraceSink + Send>>,
    inspect: Option<Inspect<'a>>,
}

impl RunOf<'_> {
    fn watched(&self, watchers: Watchers) -> RunOutcome {
        let RunOf {
            program,
            build,
            cell,
            seed,
            config,
            folders,
        } = *self;
        let Watchers { sink, inspect } = watchers;
        let exe = match program.build(build) {
            Some(Ok(p)) => p,
            Some(Err(f)) => return RunOutcome::failed(f.clone()),
            None => {
                return RunOutcome::failed(Failure {
                    kind: FailureKind::Compile,
                    message: "the program was not compiled for this cell".into(),
                    at: None,
                })
            }
        };
        let folder = folders.take();
        let mut exec = Executive::for_cell_seeded(cell, seed);
        exec.record_trace = false;
        exec.trace_sink = sink;
        exec.max_time = config.max_time;
        let run_config = RunConfig {
            max_time: config.max_time,
            controller_ips: cell.executive.controller_ips,
            robots: exec.robot_poses(),
            cycles: None,
            files: FilePolicy {
                program_dir: program.dir.clone(),
                files_dir: None,
                allow_any_path: false,
                overlay: Some(folder.path().to_path_buf()),
            },
        };
        let start = inspect.is_some().then(|| Start::of(&exec.contacts.world));
        let mut input: &[u8] = &[];
        let mut output = outcome::Tail::default();
        let result = vm::run_with(exe, &run_config, &mut input, &mut output, &mut exec);
        if let (Some(f), Some(start)) = (inspect, &start) {
            // the sink holds the rows: drop it first, so they are all in
            drop(exec.trace_sink.take());
            f(start, &exec);
        }
        RunOutcome::of_run(&result, &exec, output)
    }
}
