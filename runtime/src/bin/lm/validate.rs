//! `lm validate FILE... [--cell CELL]... [--seeds N]`: every program in
//! every cell with seeds 1..N, in parallel, with a progress bar on a
//! terminal, one line per (program, cell), a summary, and the JUnit, JSON
//! and HTML reports; `lm validate merge PART.json...` joins the JSON of
//! shards (cli.md).

use clap::{Args, Subcommand};
use lm::cell::{Cell, CellOptions};
use lm::render;
use lm::validate::html::Accounts;
use lm::validate::report::{BatchInfo, BatchReport};
use lm::validate::{self, BatchCell, BatchConfig, BatchProgram, RunResult, Shard};
use lm::vm::files::create_no_follow;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct ValidateArgs {
    #[command(subcommand)]
    merge: Option<MergeCommand>,
    /// the programs: a source file holding a PROGRAMME, or a folder whose
    /// .lm files make one program (main.lm and its units)
    files: Vec<PathBuf>,
    /// a cell to run every program in (repeat for several); default
    /// models/cells/default.toml
    #[arg(long = "cell", value_name = "CELL")]
    cells: Vec<PathBuf>,
    /// run each program in each cell with the seeds 1..N
    #[arg(long, value_name = "N", default_value_t = 1)]
    seeds: u64,
    /// parallel runs (default: one per core)
    #[arg(long, value_name = "J")]
    jobs: Option<usize>,
    /// each run's budget of executive time [s]
    #[arg(long, value_name = "S", default_value_t = 3600.0)]
    max_time: f64,
    /// run only the K-th of N stable parts of the batch
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    #[command(flatten)]
    out: Outputs,
}

#[derive(Args)]
struct Outputs {
    /// write a JUnit XML report (one testcase per run)
    #[arg(long, value_name = "OUT.xml")]
    junit: Option<PathBuf>,
    /// write the JSON report (every run; what `lm validate merge` reads)
    #[arg(long, value_name = "OUT.json")]
    json: Option<PathBuf>,
    /// write one self-contained HTML report
    #[arg(long, value_name = "OUT.html")]
    html: Option<PathBuf>,
}

#[derive(Subcommand)]
enum MergeCommand {
    /// Join the JSON reports of a batch's shards into the whole batch's.
    Merge(MergeArgs),
}

#[derive(Args)]
struct MergeArgs {
    /// the shards' JSON reports (`lm validate --shard K/N --json PART.json`)
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    #[command(flatten)]
    out: Outputs,
}

pub fn run(args: ValidateArgs) -> ExitCode {
    if let Some(MergeCommand::Merge(m)) = args.merge {
        return merge(m);
    }
    if args.files.is_empty() {
        eprintln!("error: no program to validate");
        eprintln!("help: lm validate PROGRAM.lm... [--cell CELL]... [--seeds N]");
        return ExitCode::from(2);
    }
    if args.seeds == 0 {
        eprintln!("error: --seeds must be at least 1");
        return ExitCode::from(2);
    }
    if args.max_time.is_nan() || args.max_time <= 0.0 {
        eprintln!("error: --max-time must be a positive number of seconds");
        return ExitCode::from(2);
    }
    if args.jobs == Some(0) {
        eprintln!("error: --jobs must be at least 1");
        return ExitCode::from(2);
    }
    let shard = match args.shard.as_deref().map(Shard::parse).transpose() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: --shard: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(code) = check_outputs(&args.out) {
        return code;
    }
    // the cells, loaded once and shared by every run
    let cell_files = if args.cells.is_empty() {
        vec![crate::default_cell::cell_or_default(None)]
    } else {
        args.cells.clone()
    };
    let mut cells = Vec::new();
    for f in &cell_files {
        match Cell::load(f, &CellOptions::from_env()) {
            Ok(c) => {
                for n in &c.notes {
                    eprintln!("note: {}: {n}", f.display());
                }
                cells.push(BatchCell {
                    name: f.display().to_string(),
                    cell: Arc::new(c),
                });
            }
            Err(e) => {
                eprint!("{}", render::cell_error(&e));
                return ExitCode::from(1);
            }
        }
    }
    // the programs, compiled once: one that does not compile fails each
    // of its runs with its error
    let mut programs = Vec::new();
    for f in &args.files {
        let files = match program_files(f) {
            Ok(files) => files,
            Err(m) => {
                eprintln!("{}: error: {m}", f.display());
                return ExitCode::from(1);
            }
        };
        let cell_refs: Vec<&Cell> = cells.iter().map(|c| &*c.cell).collect();
        let (mut p, c) = BatchProgram::compile_for(&files, &cell_refs);
        if !c.diagnostics.is_empty() {
            eprint!("{}", render::human(&c.sources, &c.diagnostics));
        }
        p.name = f.display().to_string();
        programs.push(p);
    }
    let config = BatchConfig {
        seeds: args.seeds,
        jobs: args.jobs.unwrap_or(0),
        max_time: args.max_time,
        shard,
    };
    let total = validate::keys(&programs, &cells, &config).len();
    let started = Instant::now();
    let progress = Progress::new(total);
    // a panic is a run's failure, caught and reported; the default hook
    // would also print it over the progress bar
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let runs = validate::run_batch(&programs, &cells, &config, &|r| progress.ran(r));
    std::panic::set_hook(hook);
    progress.finish();
    let runs = match runs {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let report = BatchReport::new(
        BatchInfo {
            files: programs.iter().map(|p| p.name.clone()).collect(),
            cells: cells.iter().map(|c| c.name.clone()).collect(),
            seeds: args.seeds,
            shard,
        },
        runs,
    );
    let accounts = match &args.out.html {
        Some(html) => failure_accounts(&report, &programs, &cells, &config, html),
        None => Accounts::default(),
    };
    finish(
        &report,
        &args.out,
        &accounts,
        Some(started.elapsed().as_secs_f64()),
    )
}

/// Failing runs drawn and replayed for the HTML report, at most this many.
const PLOTTED: usize = 20;

/// The plots and 3D replays of the first failing runs, each run made again
/// (the same run: the simulation is deterministic); the replays go to
/// `OUT-replays/run-K.html` beside the report `OUT.html`.
fn failure_accounts(
    report: &BatchReport,
    programs: &[BatchProgram],
    cells: &[BatchCell],
    config: &BatchConfig,
    html: &Path,
) -> Accounts {
    let mut accounts = Accounts::default();
    let failing: Vec<(usize, &RunResult)> = report
        .runs
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            r.outcome.failure.as_ref().is_some_and(|f| {
                !matches!(
                    f.kind,
                    validate::FailureKind::Compile | validate::FailureKind::Panic
                )
            })
        })
        .take(PLOTTED)
        .collect();
    let Ok(folders) = validate::RunFolders::new() else {
        return accounts;
    };
    let stem = html
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "report".into());
    let dir_name = format!("{stem}-replays");
    let dir = html.with_file_name(&dir_name);
    for (i, r) in failing {
        let (Some(p), Some(k)) = (
            programs.iter().find(|p| p.name == r.file),
            cells.iter().position(|c| c.name == r.cell),
        ) else {
            continue;
        };
        let run = validate::RunOf {
            program: p,
            build: k,
            cell: &cells[k].cell,
            seed: r.seed,
            config,
            folders: &folders,
        };
        let Some(again) = run.retrace(lm::executive::trace::PLOT_ROWS) else {
            continue;
        };
        let options = lm::plot::PlotOptions::of_cell(&cells[k].cell);
        if let Ok(svg) = lm::plot::svg(&again.rows, &options) {
            accounts.plots.insert(i, svg);
        }
        let file = format!("run-{i}.html");
        let title = format!("{} in {}, seed {}", r.file, r.cell, r.seed);
        let page = lm::replay::html(&again.scene, &title);
        let written = std::fs::create_dir_all(&dir)
            .and_then(|()| write_output(&dir.join(&file), page.as_bytes()));
        match written {
            Ok(()) => {
                accounts.replays.insert(i, format!("{dir_name}/{file}"));
            }
            Err(e) => eprintln!("{}: error: cannot write a replay: {e}", dir.display()),
        }
    }
    accounts
}

fn merge(args: MergeArgs) -> ExitCode {
    if let Err(code) = check_outputs(&args.out) {
        return code;
    }
    let mut parts = Vec::new();
    for p in &args.parts {
        let name = p.display().to_string();
        let text = match read_regular(p) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("{name}: error: cannot read: {e}");
                return ExitCode::from(1);
            }
        };
        match BatchReport::from_json(&name, &text) {
            Ok(r) => parts.push((name, r)),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        }
    }
    match BatchReport::merge(parts) {
        // the merge has no programs to run again: no plots
        Ok(report) => finish(&report, &args.out, &Accounts::default(), None),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// Prints the lines and the summary, writes the reports; exit 1 if a run
/// failed.
fn finish(
    report: &BatchReport,
    out: &Outputs,
    accounts: &Accounts,
    wall_s: Option<f64>,
) -> ExitCode {
    for g in &report.groups {
        println!("{}", group_line(g));
    }
    println!("{}", summary_line(report, wall_s));
    let mut code = if report.summary.failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    };
    let wrote = [
        write_report(&out.json, "JSON report", || report.to_json()),
        write_report(&out.junit, "JUnit report", || {
            validate::junit::junit(report)
        }),
        write_report(&out.html, "HTML report", || {
            validate::html::html(report, accounts)
        }),
    ];
    if wrote.contains(&false) {
        code = ExitCode::from(1);
    }
    code
}

/// Writes one report where `path` asks; false when it could not be written
/// (said on stderr).
fn write_report(path: &Option<PathBuf>, what: &str, text: impl FnOnce() -> String) -> bool {
    let Some(p) = path else {
        return true;
    };
    match write_output(p, text().as_bytes()) {
        Ok(()) => true,
        Err(e) => {
            eprintln!("{}: error: cannot write the {what}: {e}", p.display());
            false
        }
    }
}

/// `FILE  CELL  passed P/N  clearance C mm  cycle MIN/MEDIAN/MAX s  first failure`
fn group_line(g: &validate::summary::Group) -> String {
    let mut l = format!(
        "{}  {}  {} {}/{}",
        g.file,
        g.cell,
        if g.failed == 0 { "ok" } else { "FAILED" },
        g.passed,
        g.passed + g.failed
    );
    if let Some(c) = g.worst_clearance_mm {
        l.push_str(&format!("  clearance {c:.3} mm"));
    }
    if let Some(s) = g.cycle_s {
        l.push_str(&format!(
            "  cycle {:.3}/{:.3}/{:.3} s",
            s.min, s.median, s.max
        ));
    }
    l.push_str(&format!(
        "  speed {:.2} acc {:.2}",
        g.max_joint_speed_ratio, g.max_joint_acc_ratio
    ));
    if let Some(t) = g.max_joint_torque_ratio {
        l.push_str(&format!(" torque {t:.2}"));
    }
    if let Some(f) = &g.first_failure {
        l.push_str(&format!("  first failure (seed {}): {}", f.seed, f.reason));
    }
    l
}

fn summary_line(report: &BatchReport, wall_s: Option<f64>) -> String {
    let s = &report.summary;
    let mut l = format!("{} runs: {} passed, {} failed", s.runs, s.passed, s.failed);
    let kinds: Vec<String> = s
        .by_kind
        .iter()
        .filter(|(_, &n)| n > 0)
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    if !kinds.is_empty() {
        l.push_str(&format!(" ({})", kinds.join(", ")));
    }
    if let Some(w) = wall_s {
        l.push_str(&format!(" in {w:.2} s"));
    }
    l
}

/// The source files of a program: the file itself, or the .lm files of a
/// folder, main.lm first.
fn program_files(p: &Path) -> Result<Vec<PathBuf>, String> {
    let meta = std::fs::metadata(p).map_err(|e| format!("cannot read: {e}"))?;
    if !meta.is_dir() {
        return Ok(vec![p.to_path_buf()]);
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(p)
        .map_err(|e| format!("cannot read the folder: {e}"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|f| f.extension().is_some_and(|x| x == "lm") && f.is_file())
        .collect();
    files.sort();
    if let Some(i) = files
        .iter()
        .position(|f| f.file_name().is_some_and(|n| n == "main.lm"))
    {
        let main = files.remove(i);
        files.insert(0, main);
    }
    if files.is_empty() {
        return Err("the folder holds no .lm file".to_string());
    }
    Ok(files)
}

/// Every report can be written (before any run: a batch is long).
fn check_outputs(out: &Outputs) -> Result<(), ExitCode> {
    for p in [&out.json, &out.junit, &out.html].into_iter().flatten() {
        let bad = match std::fs::symlink_metadata(p) {
            Ok(m) if m.file_type().is_symlink() => Some("it is a symbolic link"),
            Ok(m) if m.is_dir() => Some("it is a directory"),
            Ok(m) if !m.is_file() => Some("it is not a regular file"),
            _ => None,
        };
        if let Some(why) = bad {
            eprintln!("{}: error: cannot write a report there: {why}", p.display());
            return Err(ExitCode::from(1));
        }
    }
    Ok(())
}

fn write_output(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = create_no_follow(path)?;
    f.write_all(bytes)?;
    f.flush()
}

/// A part to merge: only a regular file (a FIFO would block the merge).
fn read_regular(p: &Path) -> std::io::Result<String> {
    if !std::fs::metadata(p)?.is_file() {
        return Err(std::io::Error::other("not a regular file"));
    }
    std::fs::read_to_string(p)
}

/// The progress of the batch: a bar on a terminal, else a line at each
/// tenth of the runs (a CI log stays short).
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    done: AtomicUsize,
    failed: AtomicUsize,
}

impl Progress {
    fn new(total: usize) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {pos}/{len} runs {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b
        });
        Progress {
            bar,
            total,
            done: AtomicUsize::new(0),
            failed: AtomicUsize::new(0),
        }
    }

    fn ran(&self, r: &RunResult) {
        let failed = if r.outcome.passed() {
            self.failed.load(Ordering::Relaxed)
        } else {
            self.failed.fetch_add(1, Ordering::Relaxed) + 1
        };
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(b) => {
                b.set_message(format!("{failed} failed"));
                b.inc(1);
            }
            None => {
                let step = self.total.div_ceil(10).max(1);
                if done.is_multiple_of(step) || done == self.total {
                    eprintln!("validate: {done}/{} runs, {failed} failed", self.total);
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
