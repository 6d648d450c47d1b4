//! `lm plan FILE.lm [--cell CELL] -o OUT.lm` (cli.md): every `DEPLACER …
//! EN EVITANT` whose start and goal are known off line rewritten as a plain
//! `DEPLACER … VIA …` with the planned via points as TRSF literals, so that
//! the program runs on an executive with no planner (the thesis' rule:
//! tools generate LM). The text is edited at the statements' spans only, so
//! comments and layout stay, and every line keeps its number.
//!
//! How a start is known off line: the program is run in the executive (the
//! cell, its seed; no standard input), which keeps each EN EVITANT as it is
//! planned (`Executive::avoid_log`), and run again with another seed. A
//! statement reached with different starts, goals or plans (a loop, a
//! procedure called from two places, a goal drawn from the seed's noise),
//! reached after the program read a sensor or a channel, or not reached at
//! all (a LIRE with no input ends the run) is left as it is, with a warning
//! at its line. The rewritten program is run once more and a statement
//! whose VIA form does not keep its margin is put back. See
//! docs/decisions-collision.md.

use clap::Args;
use lm::cell::{Cell, CellOptions};
use lm::diagnostic::{Diagnostic, FileId, SourceMap, Span};
use lm::executive::avoid::{AvoidLog, AvoidRecord};
use lm::executive::Executive;
use lm::math::{trsf_params, Iso3, Real};
use lm::render;
use lm::syntax::ast::{self, DeclItem, Item, MoveMode, MovePath, MoveTarget, Stmt, StmtKind};
use lm::syntax::token::Lang;
use lm::validate::BatchProgram;
use lm::vm::{self, FilePolicy, Program, RunConfig};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct PlanArgs {
    /// the program (one source file holding the PROGRAMME)
    file: PathBuf,
    /// the cell file the motions are planned in; default
    /// models/cells/default.toml
    #[arg(long, value_name = "CELL")]
    cell: Option<PathBuf>,
    /// where the rewritten program goes
    #[arg(short = 'o', value_name = "OUT.lm", required = true)]
    out: PathBuf,
}

/// What the second run's seed is made from (any other seed would do: it
/// only has to differ).
const OTHER_SEED: u64 = 0x9E37_79B9_7F4A_7C15;

/// How far two records' joints or poses may differ and still be the same
/// statement's one plan [rad | mm].
const SAME: Real = 1e-9;

/// How much a VIA form's clearance may fall short of the margin (the
/// planner's resolution) [mm].
const RESOLUTION: Real = 0.01;

/// An EN EVITANT statement of the program text.
struct Found {
    /// the statement's first line (the line table's)
    line: u32,
    /// the `DEPLACER … ;` span, and the mode clause's
    span: Span,
    mode: Span,
    lang: Lang,
    /// where the frame moved ends
    target_end: usize,
    /// `DE t`, not `A e`
    relative: bool,
    /// the goal (or displacement) expression
    goal: Span,
    /// the AVEC VITESSE expression of the statement's options
    speed: Option<Span>,
    /// a VIA point's mode (run time says "not implemented")
    via_mode: bool,
}

/// What becomes of a statement.
enum Fate {
    Rewrite(AvoidRecord),
    Leave(String),
}

/// One off-line run: what the planner did, and where the run stopped.
struct Logged {
    log: AvoidLog,
    /// the line of the error that ended the run, and its message
    error: Option<(u32, String)>,
    exec: Executive,
}

pub fn run(args: PlanArgs) -> ExitCode {
    let cell_file = crate::default_cell::cell_or_default(args.cell.as_ref());
    let cell = match Cell::load(&cell_file, &CellOptions::from_env()) {
        Ok(c) => c,
        Err(e) => {
            eprint!("{}", render::cell_error(&e));
            return ExitCode::from(1);
        }
    };
    let files = [args.file.clone()];
    let (program, compiled) = BatchProgram::compile_for(&files, &[&cell]);
    if !compiled.diagnostics.is_empty() {
        eprint!(
            "{}",
            render::human(&compiled.sources, &compiled.diagnostics)
        );
    }
    let exe = match program.build(0) {
        Some(Ok(p)) if !compiled.has_errors() => p.clone(),
        _ => return ExitCode::from(1),
    };
    let Some((root, tree)) = compiled.root_files().into_iter().next() else {
        return ExitCode::from(1);
    };
    let text = compiled.sources.get(root).text.clone();
    let mut found = find_avoiding(tree, root);
    for f in &mut found {
        f.line = compiled.sources.get(root).line_col(f.span.start).0;
    }
    let folders = match tempfile::Builder::new().prefix("lm-plan-").tempdir() {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: cannot make a scratch folder for the runs: {e}");
            return ExitCode::from(1);
        }
    };
    let seed = cell.executive.seed;
    let first = run_logged(&exe, &cell, seed, &program.dir, &folders);
    let second = run_logged(&exe, &cell, seed ^ OTHER_SEED, &program.dir, &folders);
    let mut fates: Vec<Fate> = found
        .iter()
        .map(|f| fate(f, &found, &first, &second))
        .collect();
    let mut status = ExitCode::SUCCESS;
    let mut notes = Vec::new();
    if let Some((line, message)) = &first.error {
        let at = found.iter().find(|f| f.line == *line);
        let d = match at {
            // a plan that fails in the cell fails every run of it
            Some(f) => {
                status = ExitCode::from(1);
                Diagnostic::error(f.span, format!("EN EVITANT cannot be planned: {message}"))
            }
            None => Diagnostic::warning(
                line_span(&compiled.sources, root, *line),
                format!("the off-line run stopped here: {message}"),
            ),
        };
        notes.push(d);
    }
    // written, run again, and what does not keep its margin put back
    let mut out = rewrite(&text, &found, &fates);
    for _ in 0..=found.len() {
        if let Err(e) = std::fs::write(&args.out, &out) {
            eprintln!("{}: error: cannot write: {e}", args.out.display());
            return ExitCode::from(1);
        }
        let failed = verify(
            &args.out,
            &cell,
            seed,
            &program.dir,
            &folders,
            &found,
            &fates,
        );
        if failed.is_empty() {
            break;
        }
        for (i, why) in failed {
            fates[i] = Fate::Leave(why);
        }
        out = rewrite(&text, &found, &fates);
    }
    for (f, fate) in found.iter().zip(&fates) {
        if let Fate::Leave(why) = fate {
            if why.is_empty() {
                continue;
            }
            notes.push(Diagnostic::warning(
                f.mode,
                format!("EN EVITANT left as it is: {why}"),
            ));
        }
    }
    if !notes.is_empty() {
        eprint!("{}", render::human(&compiled.sources, &notes));
    }
    status
}

/// The span of line `line` of file `file` (for a note at a line).
fn line_span(sources: &SourceMap, file: FileId, line: u32) -> Span {
    let f = sources.get(file);
    let starts = f.line_starts();
    let start = starts
        .get(line.saturating_sub(1) as usize)
        .copied()
        .unwrap_or(0) as usize;
    let end = f.text[start..]
        .find('\n')
        .map_or(f.text.len(), |k| start + k);
    Span::new(file, start, end)
}

/// The program run in a fresh executive of the cell with `seed`, every EN
/// EVITANT kept.
fn run_logged(
    exe: &Program,
    cell: &Cell,
    seed: u64,
    dir: &Path,
    folders: &tempfile::TempDir,
) -> Logged {
    let mut exec = Executive::for_cell_seeded(cell, seed);
    exec.record_trace = false;
    // the planner draws from the cell's seed in every run
    exec.avoid_log = Some(AvoidLog {
        seed: Some(cell.executive.seed),
        ..AvoidLog::default()
    });
    // the files the program writes go to a folder of the run's own
    static RUNS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let k = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let folder = folders.path().join(format!("run-{k}"));
    let config = RunConfig {
        max_time: 3600.0,
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        cycles: None,
        files: FilePolicy {
            program_dir: dir.to_path_buf(),
            files_dir: None,
            allow_any_path: false,
            overlay: Some(folder),
        },
    };
    exec.max_time = config.max_time;
    let mut input: &[u8] = &[];
    let mut output = Vec::new();
    let result = vm::run_with(exe, &config, &mut input, &mut output, &mut exec);
    Logged {
        log: exec.avoid_log.take().unwrap_or_default(),
        error: result.err().map(|e| (e.line, e.kind.to_string())),
        exec,
    }
}

/// Whether `f` can be written as VIA, from the two runs.
fn fate(f: &Found, all: &[Found], first: &Logged, second: &Logged) -> Fate {
    if f.via_mode {
        return Fate::Leave("EN EVITANT as a VIA point's mode is not planned yet".into());
    }
    if all.iter().filter(|g| g.line == f.line).count() > 1 {
        return Fate::Leave(
            "another EN EVITANT is on the same line (the executive knows a statement by its line)"
                .into(),
        );
    }
    let at = |l: &Logged| -> Vec<AvoidRecord> {
        l.log
            .records
            .iter()
            .filter(|r| r.line == f.line)
            .cloned()
            .collect()
    };
    let (a, b) = (at(first), at(second));
    let Some(r) = a.first() else {
        return Fate::Leave(match &first.error {
            // the error itself is the statement's note
            Some((line, _)) if *line == f.line => String::new(),
            Some((line, _)) => {
                format!("the off-line run did not reach it (it stopped at line {line})")
            }
            None => "the off-line run did not reach it".into(),
        });
    };
    if a.iter().chain(&b).any(|r| r.after_input) {
        let t = first
            .log
            .first_input
            .or(second.log.first_input)
            .unwrap_or(0.0);
        return Fate::Leave(format!(
            "it runs after the program has read a sensor or a channel (first at t = {t:.3} s), so its start or goal may depend on run-time values"
        ));
    }
    if a.len() != b.len() {
        return Fate::Leave(format!(
            "it runs {} times with the cell's seed and {} times with another: it depends on run-time values",
            a.len(),
            b.len()
        ));
    }
    for o in a.iter().chain(&b).skip(1) {
        if !near(&o.start, &r.start) {
            return Fate::Leave("it is reached with different starts (a loop, or a start that depends on run-time values)".into());
        }
        if !same_pose(&o.goal, &r.goal) {
            return Fate::Leave(
                "its goal differs between passes or seeds: it depends on run-time values".into(),
            );
        }
        if o.corners.len() != r.corners.len()
            || o.corners
                .iter()
                .zip(&r.corners)
                .any(|(x, y)| !same_pose(x, y))
            || o.speeds != r.speeds
        {
            return Fate::Leave(
                "it is planned differently between passes or seeds (the world around it changes)"
                    .into(),
            );
        }
    }
    Fate::Rewrite(r.clone())
}

fn near(a: &[Real], b: &[Real]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= SAME)
}

fn same_pose(a: &Iso3, b: &Iso3) -> bool {
    near(&trsf_params(a), &trsf_params(b))
}

/// The rewritten program run once (the cell's seed): the statements whose
/// VIA form fails or comes closer than their margin, with why.
fn verify(
    out: &Path,
    cell: &Cell,
    seed: u64,
    dir: &Path,
    folders: &tempfile::TempDir,
    found: &[Found],
    fates: &[Fate],
) -> Vec<(usize, String)> {
    let rewritten: Vec<(usize, &AvoidRecord)> = fates
        .iter()
        .enumerate()
        .filter_map(|(i, f)| match f {
            Fate::Rewrite(r) => Some((i, r)),
            Fate::Leave(_) => None,
        })
        .collect();
    if rewritten.is_empty() {
        return Vec::new();
    }
    let (program, compiled) = BatchProgram::compile_for(&[out.to_path_buf()], &[cell]);
    let exe = match program.build(0) {
        Some(Ok(p)) if !compiled.has_errors() => p.clone(),
        _ => {
            let why = compiled
                .diagnostics
                .first()
                .map_or("it does not compile".to_string(), |d| d.message.clone());
            return rewritten
                .iter()
                .map(|&(i, _)| (i, format!("the rewritten program does not compile: {why}")))
                .collect();
        }
    };
    let run = run_logged(&exe, cell, seed, dir, folders);
    let mut failed = Vec::new();
    for (i, r) in rewritten {
        let line = found[i].line;
        if let Some((l, m)) = &run.error {
            if *l == line {
                failed.push((i, format!("written as VIA it fails: {m}")));
                continue;
            }
        }
        for (k, m) in run.exec.motions.iter().enumerate() {
            if m.line != line {
                continue;
            }
            if let Some(c) = run.exec.contacts.motion_clearance(k) {
                if c.distance < r.margin - RESOLUTION {
                    failed.push((
                        i,
                        format!(
                            "written as VIA it brings {} {:.3} mm from {}, closer than the margin of {} mm",
                            c.a, c.distance, c.b, r.margin
                        ),
                    ));
                    break;
                }
            }
        }
    }
    failed
}

/// A REEL literal that reads back to the same f64 (the shortest such
/// digits; a point always, so it is a REEL).
fn literal(x: Real) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    let mut s = format!("{x}");
    if !s.contains('.') {
        s.push('.');
    }
    s
}

fn trsf_literal(t: &Iso3) -> String {
    let p = trsf_params(t);
    let parts: Vec<String> = p.iter().map(|&x| literal(x)).collect();
    format!("TRSF({})", parts.join(", "))
}

/// The program text with every statement to rewrite rewritten.
fn rewrite(text: &str, found: &[Found], fates: &[Fate]) -> String {
    let mut edits: Vec<(usize, usize, String)> = Vec::new();
    for (f, fate) in found.iter().zip(fates) {
        if let Fate::Rewrite(r) = fate {
            edits.extend(edits_of(text, f, r));
        }
    }
    edits.sort_by_key(|e| (e.0, e.1));
    let mut out = String::with_capacity(text.len() + 256 * edits.len());
    let mut at = 0;
    for (start, end, new) in edits {
        out.push_str(&text[at..start]);
        out.push_str(&new);
        at = end;
    }
    out.push_str(&text[at..]);
    out
}

/// The edits that turn statement `f` into its VIA form.
fn edits_of(text: &str, f: &Found, r: &AvoidRecord) -> Vec<(usize, usize, String)> {
    let (speed_kw, to_kw) = match f.lang {
        Lang::Fr => ("AVEC VITESSE", "A"),
        Lang::En => ("WITH SPEED", "TO"),
    };
    let mut edits = Vec::new();
    let vias = &r.corners[..r.corners.len().saturating_sub(1)];
    let mut via = String::new();
    for (k, c) in vias.iter().enumerate() {
        via.push_str(if k == 0 { "VIA " } else { ", " });
        via.push_str(&trsf_literal(c));
        if let Some(v) = r.speeds.get(k).copied().flatten() {
            via.push_str(&format!(" {speed_kw} = {}", literal(v)));
        }
    }
    let (goal_start, goal_end) = (f.goal.start as usize, f.goal.end as usize);
    // the keyword A / DE: the first word after the frame moved
    let kw = f.target_end + text[f.target_end..goal_start].len()
        - text[f.target_end..goal_start].trim_start().len();
    if !vias.is_empty() {
        if f.relative {
            // VIA has no DE form: the goal the displacement gave, absolute
            edits.push((
                kw,
                goal_end,
                format!("{via} {to_kw} {}", trsf_literal(&r.goal)),
            ));
        } else {
            edits.push((kw, kw, format!("{via} ")));
        }
    }
    // the mode clause, and the blank before it
    let (m0, m1) = (f.mode.start as usize, f.mode.end as usize);
    let from = if text[goal_end..m0].trim().is_empty() {
        goal_end
    } else {
        m0
    };
    let last = r.speeds.last().copied().flatten();
    let mut mode_text = String::new();
    if last != r.asked_speed {
        // the chain was slowed as a whole: its last segment too
        if let (Some(v), Some(s)) = (last, f.speed) {
            edits.push((s.start as usize, s.end as usize, literal(v)));
        } else if let Some(v) = last {
            mode_text = format!(" {speed_kw} = {}", literal(v));
        }
    }
    edits.push((from, m1, mode_text));
    edits
}

/// Every `DEPLACER … EN EVITANT` of the file's units (nested ones too).
fn find_avoiding(tree: &ast::File, root: FileId) -> Vec<Found> {
    let mut out = Vec::new();
    for item in &tree.items {
        match item {
            Item::Unit(u) => collect_unit(u, root, &mut out),
            Item::Fragment(fr) => collect_stmts(&fr.body, Lang::Fr, root, &mut out),
        }
    }
    out.sort_by_key(|f| f.span.start);
    out
}

fn collect_unit(u: &ast::Unit, root: FileId, out: &mut Vec<Found>) {
    for d in &u.decls {
        if let DeclItem::Unit(inner) = d {
            collect_unit(inner, root, out);
        }
    }
    collect_stmts(&u.body, u.lang, root, out);
}

fn collect_stmts(body: &[Stmt], lang: Lang, root: FileId, out: &mut Vec<Found>) {
    for s in body {
        collect_stmt(s, lang, root, out);
    }
}

fn collect_stmt(s: &Stmt, lang: Lang, root: FileId, out: &mut Vec<Found>) {
    let mut inner = |body: &[Stmt]| collect_stmts(body, lang, root, out);
    match &s.kind {
        StmtKind::Move(m) => {
            if let Some(f) = found_of(m, lang, root) {
                out.push(f);
            }
            for o in &m.opts {
                if let ast::MoveOptKind::When { body, .. } = &o.kind {
                    collect_stmt(body, lang, root, out);
                }
            }
        }
        StmtKind::If {
            then_branch,
            else_branch,
            ..
        } => {
            inner(then_branch);
            if let Some(e) = else_branch {
                inner(e);
            }
        }
        StmtKind::While { body, .. }
        | StmtKind::For { body, .. }
        | StmtKind::Block(body)
        | StmtKind::Cycle(body)
        | StmtKind::Cobegin(body) => inner(body),
        StmtKind::Case { arms, otherwise } => {
            for a in arms {
                collect_stmt(&a.stmt, lang, root, out);
            }
            if let Some(o) = otherwise {
                collect_stmt(o, lang, root, out);
            }
        }
        StmtKind::Pause(arms) => {
            for a in arms {
                collect_stmt(&a.stmt, lang, root, out);
            }
        }
        StmtKind::When { body, .. } => collect_stmt(body, lang, root, out),
        StmtKind::Gripper { opts, .. } | StmtKind::Actuate { opts, .. } => {
            for o in opts {
                if let ast::MoveOptKind::When { body, .. } = &o.kind {
                    collect_stmt(body, lang, root, out);
                }
            }
        }
        _ => {}
    }
}

/// The EN EVITANT of one DEPLACER, if it is one (in the file given).
fn found_of(m: &ast::Move, lang: Lang, root: FileId) -> Option<Found> {
    let MoveTarget::Frame(target) = &m.target else {
        return None;
    };
    let avoiding = |mode: &Option<ast::ModeSpec>| {
        mode.as_ref()
            .filter(|s| matches!(s.mode, MoveMode::Evitant { .. }))
            .map(|s| s.span)
    };
    let (relative, goal, mode, via_mode) = match &m.path {
        MovePath::To { goal, mode } => (false, goal.span, avoiding(mode)?, false),
        MovePath::By { delta, mode } => (true, delta.span, avoiding(mode)?, false),
        MovePath::Via { points, goal, mode } => {
            let span = points
                .iter()
                .find_map(|p| avoiding(&p.mode))
                .or_else(|| avoiding(mode))?;
            (false, goal.span, span, true)
        }
        _ => return None,
    };
    if m.span.file != root {
        return None;
    }
    let speed = m.opts.iter().find_map(|o| match &o.kind {
        ast::MoveOptKind::Speed(e) => Some(e.span),
        _ => None,
    });
    Some(Found {
        line: 0,
        span: m.span,
        mode,
        lang,
        target_end: target.span.end as usize,
        relative,
        goal,
        speed,
        via_mode,
    })
}
