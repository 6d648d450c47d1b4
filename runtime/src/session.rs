//! `lm repl`'s session (cli.md): the declarations and statements accepted
//! so far, as one program, and the state of the cell that program's run
//! leaves. The binary reads lines and prints; this holds and runs.
//!
//! Each accepted item is kept as text. A new statement is run by running
//! the whole session program again from the cell's initial state, with the
//! output already shown and the input already read replayed (the run is
//! deterministic: same program, cell and seed, same bytes), so the state
//! after it is exactly the one `lm run` gives the program `:save` writes;
//! `:undo` drops the last item and runs the rest again.
//! docs/decisions-repl.md says why.

mod io;
pub mod teach;

use crate::cell::Cell;
use crate::check::CheckOptions;
use crate::diagnostic::{Diagnostic, FileId, SourceMap, Span};
use crate::executive::manual::Pendant;
use crate::executive::Executive;
use crate::frontend::{compile_sources, Depth, FsLoader};
use crate::syntax::ast::{Item as AstItem, StmtKind};
use crate::syntax::token::{Kw, TokenKind};
use crate::vm::{self, FilePolicy, GlobalValue, Program, RunConfig, RuntimeError};
use std::io::{BufRead, Write};
use std::sync::{Arc, Mutex};

/// The name of the typed text in diagnostics (`<repl>:LINE:COL`).
pub const REPL_FILE: &str = "<repl>";

/// How the session's runs go.
#[derive(Clone, Debug)]
pub struct SessionOptions {
    /// `--seed`: replaces the cell's `[executive] seed`
    pub seed: Option<u64>,
    /// the executive-time budget of one run of the session [s]
    pub max_time: f64,
    /// where relative FICHIER paths are taken
    pub files: FilePolicy,
}

impl Default for SessionOptions {
    fn default() -> SessionOptions {
        SessionOptions {
            seed: None,
            max_time: 3600.0,
            files: FilePolicy::default(),
        }
    }
}

/// What an accepted item is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// declarations (variables, procedures, functions): before `DEBUT`
    Decl,
    /// statements: between `DEBUT` and `FIN`
    Stmt,
}

/// One accepted declaration or statement (or several typed together).
#[derive(Clone, Debug)]
pub struct Item {
    pub kind: Kind,
    /// the LM text as the program holds it
    pub text: String,
    /// where it was typed: its first byte in the transcript
    pub offset: usize,
    /// `text` is the typed text itself (not a MANUEL's jogs written as
    /// DEPLACER statements, nor a `:teach`), so that offsets in it are
    /// offsets in the transcript
    pub verbatim: bool,
    /// the bytes LIRE read from standard input while it first ran
    pub input: Vec<u8>,
}

/// The state a run of the session leaves.
pub struct State {
    /// the robots, tools, objects and the clock
    pub exec: Executive,
    /// the PROGRAMME's variables
    pub globals: Vec<GlobalValue>,
    /// executive time at the end [s]
    pub time_s: f64,
    /// everything the run wrote to standard output
    output: Vec<u8>,
}

/// What a line fed to the session makes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Feed {
    /// a blank line (or comment) with nothing pending
    Blank,
    /// a block or statement is still open: the next line goes on with it
    More,
    /// a whole item: run it with [`Session::submit`]
    Complete,
}

/// Why a typed item was not accepted (the session is as it was).
#[derive(Debug)]
pub enum Failure {
    /// it does not compile; the spans are in [`Session::sources`]
    Diagnostics(Vec<Diagnostic>),
    /// it failed as it ran; the diagnostic is at its typed line
    Runtime {
        error: Box<RuntimeError>,
        diagnostic: Diagnostic,
    },
}

/// Errors of the session itself.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("the cell's initial state cannot be built: {reason}")]
    Initial { reason: String },
    #[error("nothing to undo")]
    NothingToUndo,
    #[error("the session no longer replays after the undo: {reason}")]
    Replay { reason: String },
}

/// What a run of the session's program gives.
struct Outcome {
    state: State,
    result: Result<(), Box<RuntimeError>>,
    /// the input bytes read beyond those replayed
    read: Vec<u8>,
}

/// A REPL session on a cell.
pub struct Session {
    cell: Cell,
    opts: SessionOptions,
    items: Vec<Item>,
    /// every line typed (commands too), so that LINE counts them all
    transcript: String,
    /// where the item being typed starts in the transcript
    pending: Option<usize>,
    state: State,
}

impl Session {
    /// The session on `cell`, in its initial state (the empty program run).
    pub fn new(mut cell: Cell, opts: SessionOptions) -> Result<Session, SessionError> {
        if let Some(seed) = opts.seed {
            cell.executive.seed = seed;
        }
        let out = run_items(&cell, &opts, &[], None, &mut std::io::empty(), None).map_err(|f| {
            SessionError::Initial {
                reason: failure_text(&f),
            }
        })?;
        if let Err(e) = out.result {
            return Err(SessionError::Initial {
                reason: e.kind.to_string(),
            });
        }
        Ok(Session {
            cell,
            opts,
            items: Vec::new(),
            transcript: String::new(),
            pending: None,
            state: out.state,
        })
    }

    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    /// The items kept (less those undone), in order.
    pub fn items(&self) -> &[Item] {
        &self.items
    }

    /// The state the session's program leaves.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The typed text as a source map (one file, [`REPL_FILE`]): what the
    /// diagnostics of [`Failure`] point into.
    pub fn sources(&self) -> SourceMap {
        let mut m = SourceMap::new();
        m.add(REPL_FILE, self.transcript.clone());
        m
    }

    /// The number the next typed line will have (from 1).
    pub fn next_line(&self) -> u32 {
        self.transcript.matches('\n').count() as u32 + 1
    }

    /// A line that is no LM (a `:` command): counted, never compiled.
    pub fn note_line(&mut self, line: &str) {
        self.transcript
            .push_str(line.trim_end_matches(['\n', '\r']));
        self.transcript.push('\n');
    }

    /// Whether an item is being typed (a block is open).
    pub fn is_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// Forgets the item being typed (Ctrl-C at the prompt).
    pub fn cancel(&mut self) {
        self.pending = None;
    }

    /// Adds a line of LM to the item being typed.
    pub fn feed(&mut self, line: &str) -> Feed {
        let start = *self.pending.get_or_insert(self.transcript.len());
        self.note_line(line);
        let text = &self.transcript[start..];
        let parsed = crate::syntax::parse(text, FileId(0));
        let has_code = parsed.lexed.tokens.iter().any(|t| t.kind != TokenKind::Eof);
        if !has_code {
            self.pending = None;
            return Feed::Blank;
        }
        if open_at_end(text, &parsed.diagnostics) {
            return Feed::More;
        }
        Feed::Complete
    }

    /// The text of the item being typed.
    pub fn pending_text(&self) -> &str {
        self.pending.map_or("", |p| &self.transcript[p..])
    }

    /// Compiles and runs the item typed (fed up to [`Feed::Complete`], or
    /// cut short at the end of the input). What it writes to standard
    /// output goes to `out`; LIRE reads `input`; MANUEL's jog moves come
    /// from `pendant`. Accepted, it is kept; else the session is as it was.
    pub fn submit(
        &mut self,
        input: &mut dyn BufRead,
        out: &mut dyn Write,
        pendant: Option<Box<dyn Pendant>>,
    ) -> Result<Kind, Failure> {
        let Some(start) = self.pending.take() else {
            return Ok(Kind::Stmt);
        };
        let text = self.transcript[start..].to_string();
        let items = self.classify(&text, start)?;
        let kind = items.last().map_or(Kind::Stmt, |i| i.kind);
        self.accept(items, input, out, pendant)?;
        Ok(kind)
    }

    /// `:teach [N]`: ROBOT(N)'s pose as a `DEPLACER ROBOT A TRSF(…)`
    /// statement of the session (returned). `at_line`: the command's line.
    pub fn teach(&mut self, robot: usize, out: &mut dyn Write) -> Result<String, Failure> {
        let Some(rs) = self.state.exec.robots.get(robot) else {
            let span = self.line_span(self.next_line().saturating_sub(1));
            return Err(Failure::Diagnostics(vec![Diagnostic::error(
                span,
                format!(
                    "the cell has no robot {} (it has {})",
                    robot + 1,
                    self.state.exec.robots.len()
                ),
            )]));
        };
        let pose = rs.arm.robot_in_station(&rs.q);
        let text = teach::deplacer_a(robot + 1, &pose);
        let offset = self.line_offset(self.next_line().saturating_sub(1));
        let item = Item {
            kind: Kind::Stmt,
            text: format!("{text}\n"),
            offset,
            verbatim: false,
            input: Vec::new(),
        };
        self.accept(vec![item], &mut std::io::empty(), out, None)?;
        Ok(text)
    }

    /// `:show EXPR`: the printed value of an expression (what `ECRIRE`
    /// writes) in the session's state, the session unchanged.
    pub fn probe(&self, expr: &str) -> Result<String, Failure> {
        let line = self.next_line().saturating_sub(1);
        let mut all = self.items.clone();
        all.push(Item {
            kind: Kind::Stmt,
            text: format!("ECRIRE {expr};\n"),
            offset: self.line_offset(line),
            verbatim: false,
            input: Vec::new(),
        });
        let new = Some(all.len() - 1);
        let outcome = run_items(
            &self.cell,
            &self.opts,
            &all,
            new,
            &mut std::io::empty(),
            None,
        )?;
        if let Err(e) = outcome.result {
            let diagnostic = self.runtime_diagnostic(&e, &all);
            return Err(Failure::Runtime {
                error: e,
                diagnostic,
            });
        }
        let shown = self.state.output.len().min(outcome.state.output.len());
        let text = String::from_utf8_lossy(&outcome.state.output[shown..]);
        Ok(text.trim_end().to_string())
    }

    /// `:undo`: drops the last item and rebuilds the state without it.
    pub fn undo(&mut self) -> Result<Item, SessionError> {
        let last = self.items.pop().ok_or(SessionError::NothingToUndo)?;
        match self.replay() {
            Ok(state) => {
                self.state = state;
                Ok(last)
            }
            Err(reason) => {
                self.items.push(last);
                Err(SessionError::Replay { reason })
            }
        }
    }

    /// The session as a program (`:save`): what `lm run` replays to the
    /// session's state.
    pub fn program(&self) -> String {
        assemble(&self.items).0
    }

    /// The kept items run again from the start, silently.
    fn replay(&self) -> Result<State, String> {
        let out = run_items(
            &self.cell,
            &self.opts,
            &self.items,
            None,
            &mut std::io::empty(),
            None,
        )
        .map_err(|f| failure_text(&f))?;
        match out.result {
            Ok(()) => Ok(out.state),
            Err(e) => Err(e.kind.to_string()),
        }
    }

    /// Runs the session with `new` added (declarations, then statements
    /// typed with them); kept if it runs.
    fn accept(
        &mut self,
        new: Vec<Item>,
        input: &mut dyn BufRead,
        out: &mut dyn Write,
        pendant: Option<Box<dyn Pendant>>,
    ) -> Result<(), Failure> {
        let jogs = Arc::new(Mutex::new(Vec::new()));
        let pendant = pendant.map(|p| {
            Box::new(teach::Recorder {
                inner: p,
                jogs: Arc::clone(&jogs),
            }) as Box<dyn Pendant>
        });
        let mut all = self.items.clone();
        let first_new = all.len();
        all.extend(new);
        let outcome = run_items(
            &self.cell,
            &self.opts,
            &all,
            Some(first_new),
            input,
            pendant,
        )?;
        // the lines LIRE read are lines of the session too
        for l in String::from_utf8_lossy(&outcome.read).lines() {
            self.note_line(l);
        }
        // what this run wrote past what earlier runs showed
        let shown = self.state.output.len().min(outcome.state.output.len());
        let _ = out.write_all(&outcome.state.output[shown..]);
        let _ = out.flush();
        if let Err(e) = outcome.result {
            let diagnostic = self.runtime_diagnostic(&e, &all);
            return Err(Failure::Runtime {
                error: e,
                diagnostic,
            });
        }
        let mut new = all.split_off(first_new);
        if let Some(last) = new.last_mut() {
            last.input = outcome.read;
        }
        let jogs = std::mem::take(&mut *jogs.lock().unwrap_or_else(|p| p.into_inner()));
        if jogs.is_empty() {
            self.items.extend(new);
            self.state = outcome.state;
            return Ok(());
        }
        // MANUEL's jog moves become the DEPLACER statements they were, and
        // the session runs again with them, so that the state is the one
        // the saved program gives (only statements hold a MANUEL)
        let kept = self.items.len();
        for it in &mut new {
            if it.kind == Kind::Stmt {
                it.text = teach::jogs_as_statements(&it.text, &jogs);
                it.verbatim = false;
            }
        }
        let at = new.last().map_or(0, |i| i.offset);
        self.items.extend(new);
        match self.replay() {
            Ok(state) => {
                self.state = State {
                    output: outcome.state.output,
                    ..state
                };
                Ok(())
            }
            Err(reason) => {
                self.items.truncate(kept);
                Err(Failure::Diagnostics(vec![Diagnostic::error(
                    Span::new(FileId(0), at, at),
                    format!("MANUEL's jog moves, written as DEPLACER statements, do not run again: {reason}"),
                )]))
            }
        }
    }

    /// The typed text `text` (from transcript offset `start`) as an item,
    /// or its syntax errors.
    fn classify(&self, text: &str, start: usize) -> Result<Vec<Item>, Failure> {
        let parsed = crate::syntax::parse(text, FileId(0));
        let shift = |d: &Diagnostic| shift_diag(d, start);
        let errors: Vec<Diagnostic> = parsed
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(shift)
            .collect();
        if !errors.is_empty() {
            return Err(Failure::Diagnostics(errors));
        }
        let mut decls = false;
        let mut stmt_start = None;
        let mut top_manuel = Vec::new();
        for it in &parsed.file.items {
            match it {
                AstItem::Unit(u) => {
                    return Err(Failure::Diagnostics(vec![Diagnostic::error(
                        shift_span(u.span, start),
                        "a PROGRAMME cannot be typed in the REPL: the session is one",
                    )
                    .with_note(
                        "help: type its declarations and statements, or `:load FILE`",
                    )]))
                }
                AstItem::Fragment(f) => {
                    decls |= !f.decls.is_empty();
                    if let Some(s) = f.body.first() {
                        stmt_start.get_or_insert(s.span.start as usize);
                    }
                    for s in &f.body {
                        if matches!(s.kind, StmtKind::Manuel(_)) {
                            top_manuel.push(s.span);
                        }
                    }
                }
            }
        }
        // a MANUEL's jog moves are written back as statements in its
        // place: only one standing as a statement of its own can be
        if let Some(t) = parsed.lexed.tokens.iter().find(|t| {
            t.kind == TokenKind::Kw(Kw::Manuel)
                && !top_manuel
                    .iter()
                    .any(|s| s.start <= t.span.start && t.span.start < s.end)
        }) {
            return Err(Failure::Diagnostics(vec![Diagnostic::error(
                shift_span(t.span, start),
                "in the REPL, MANUEL stands as a statement of its own (not in a block or a procedure)",
            )
            .with_note(
                "help: its jog moves are kept as DEPLACER statements in its place; type MANUEL alone",
            )]));
        }
        let item = |kind, from: usize, to: usize| Item {
            kind,
            text: text[from..to].to_string(),
            offset: start + from,
            verbatim: true,
            input: Vec::new(),
        };
        Ok(match (decls, stmt_start) {
            // declarations typed with statements: the declarations go
            // before DEBUT, the statements after
            (true, Some(s)) if !text[..s].trim().is_empty() => {
                vec![item(Kind::Decl, 0, s), item(Kind::Stmt, s, text.len())]
            }
            (true, None) => vec![item(Kind::Decl, 0, text.len())],
            _ => vec![item(Kind::Stmt, 0, text.len())],
        })
    }

    /// A runtime error of the session's program at the typed line of its
    /// item (the generated program's lines are not the typed ones).
    fn runtime_diagnostic(&self, e: &RuntimeError, items: &[Item]) -> Diagnostic {
        let (_, map) = assemble(items);
        let (offset, delta) = map.line(e.line, items);
        let first = self.line_of(offset);
        let line = first + delta;
        let start = self.line_offset(line);
        let rest = &self.transcript[start..];
        let off: usize = rest
            .chars()
            .take(e.col.saturating_sub(1) as usize)
            .map(char::len_utf8)
            .sum();
        let begin = (start + off).min(self.transcript.len());
        let end = begin + self.transcript[begin..].find([';', '\n']).unwrap_or(0);
        let mut d = Diagnostic::error(Span::new(FileId(0), begin, end), e.kind.to_string());
        if let Some(h) = e.kind.help() {
            d = d.with_note(format!("help: {h}"));
        }
        d
    }

    /// The line (from 1) of transcript offset `offset`.
    fn line_of(&self, offset: usize) -> u32 {
        self.transcript[..offset.min(self.transcript.len())]
            .matches('\n')
            .count() as u32
            + 1
    }

    /// The transcript offset where line `line` (from 1) starts.
    fn line_offset(&self, line: u32) -> usize {
        if line <= 1 {
            return 0;
        }
        self.transcript
            .match_indices('\n')
            .nth(line as usize - 2)
            .map_or(self.transcript.len(), |(i, _)| i + 1)
    }

    /// An empty span at the start of line `line`.
    fn line_span(&self, line: u32) -> Span {
        let o = self.line_offset(line);
        Span::new(FileId(0), o, o)
    }
}

/// Runs the program of `items` from the cell's initial state; `new` is
/// the index of the item run for the first time (the others' input is
/// replayed; it reads `input`).
fn run_items(
    cell: &Cell,
    opts: &SessionOptions,
    items: &[Item],
    new: Option<usize>,
    input: &mut dyn BufRead,
    pendant: Option<Box<dyn Pendant>>,
) -> Result<Outcome, Failure> {
    let (text, map) = assemble(items);
    let check: CheckOptions = cell.check_options();
    let c = compile_sources(
        &[(REPL_FILE.to_string(), text)],
        Depth::Check,
        &check,
        &mut FsLoader,
    );
    let remap = |d: &Diagnostic| map.diagnostic(d, items, new);
    if c.has_errors() {
        let ds = c
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(remap)
            .collect();
        return Err(Failure::Diagnostics(ds));
    }
    let objects = c
        .checked()
        .and_then(|checked| crate::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .map_err(|d| Failure::Diagnostics(vec![remap(&d)]))?;
    let at_new = || {
        let o = new.and_then(|i| items.get(i)).map_or(0, |i| i.offset);
        Span::new(FileId(0), o, o)
    };
    let exe = crate::link::link(&objects, &[])
        .map_err(|e| Failure::Diagnostics(vec![Diagnostic::error(at_new(), e.kind.to_string())]))?;
    let program = Program::load(&exe)
        .map_err(|e| Failure::Diagnostics(vec![Diagnostic::error(at_new(), e.to_string())]))?;
    let mut exec = Executive::for_cell(cell);
    exec.record_trace = false;
    exec.max_time = opts.max_time;
    exec.pendant = pendant;
    let config = RunConfig {
        max_time: opts.max_time,
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        cycles: None,
        files: opts.files.clone(),
    };
    let replayed: Vec<u8> = items
        .iter()
        .enumerate()
        .filter(|(i, _)| new.is_none_or(|n| *i < n))
        .flat_map(|(_, it)| it.input.iter().copied())
        .collect();
    let mut stdin = io::Replay::new(replayed, input);
    let mut output = Vec::new();
    let (result, globals) =
        vm::run_reading_globals(&program, &config, &mut stdin, &mut output, &mut exec);
    let read = stdin.into_read();
    let (time_s, result) = match result {
        Ok(s) => (s.time_s, Ok(())),
        Err(e) => (exec.time_reached(e.time_s), Err(Box::new(e))),
    };
    Ok(Outcome {
        state: State {
            exec,
            globals,
            time_s,
            output,
        },
        result,
        read,
    })
}

/// Whether `text` stops inside a statement or block: an error of the
/// parser at its very end (`expected …, found the end of the file`).
fn open_at_end(text: &str, diagnostics: &[Diagnostic]) -> bool {
    let end = text.trim_end().len();
    diagnostics
        .iter()
        .any(|d| d.is_error() && d.span.start as usize >= end)
}

fn shift_span(s: Span, by: usize) -> Span {
    Span::new(FileId(0), s.start as usize + by, s.end as usize + by)
}

fn shift_diag(d: &Diagnostic, by: usize) -> Diagnostic {
    let mut d = d.clone();
    d.span = shift_span(d.span, by);
    for l in &mut d.labels {
        l.0 = shift_span(l.0, by);
    }
    d
}

fn failure_text(f: &Failure) -> String {
    match f {
        Failure::Diagnostics(ds) => ds
            .iter()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
            .join("; "),
        Failure::Runtime { error, .. } => error.kind.to_string(),
    }
}

/// Where each item stands in the generated program.
struct ProgramMap {
    /// (byte offset, first line, item index), in text order
    places: Vec<(usize, u32, usize)>,
    len: usize,
}

/// The program of `items`: the declarations, then the statements between
/// DEBUT and FIN, each item's text as typed.
fn assemble(items: &[Item]) -> (String, ProgramMap) {
    let mut text = String::from("CO written by lm repl;\nPROGRAMME SESSION;\n");
    let mut places = Vec::new();
    let mut put = |text: &mut String, i: usize, it: &Item| {
        places.push((text.len(), text.matches('\n').count() as u32 + 1, i));
        text.push_str(&it.text);
        if !it.text.ends_with('\n') {
            text.push('\n');
        }
    };
    for (i, it) in items.iter().enumerate() {
        if it.kind == Kind::Decl {
            put(&mut text, i, it);
        }
    }
    text.push_str("DEBUT\n");
    for (i, it) in items.iter().enumerate() {
        if it.kind == Kind::Stmt {
            put(&mut text, i, it);
        }
    }
    text.push_str("FIN;\n");
    let len = text.len();
    (text, ProgramMap { places, len })
}

impl ProgramMap {
    /// The item holding generated offset `o`.
    fn at(&self, o: usize) -> Option<(usize, usize)> {
        let k = self.places.partition_point(|p| p.0 <= o).checked_sub(1)?;
        let (start, _, item) = self.places[k];
        let end = self.places.get(k + 1).map_or(self.len, |p| p.0);
        (o < end).then_some((item, o - start))
    }

    /// A transcript span for generated span `s`: inside a typed item, the
    /// same text; else where the new item (or the item) starts.
    fn span(&self, s: Span, items: &[Item], new: Option<usize>) -> Span {
        let fallback = new.and_then(|i| items.get(i)).map_or(0, |i| i.offset);
        match self.at(s.start as usize) {
            Some((i, off)) if items[i].verbatim => {
                let len = s.end.saturating_sub(s.start) as usize;
                let o = items[i].offset + off;
                Span::new(FileId(0), o, o + len.min(items[i].text.len() - off))
            }
            Some((i, _)) => Span::new(FileId(0), items[i].offset, items[i].offset),
            None => Span::new(FileId(0), fallback, fallback),
        }
    }

    fn diagnostic(&self, d: &Diagnostic, items: &[Item], new: Option<usize>) -> Diagnostic {
        let mut d = d.clone();
        d.span = self.span(d.span, items, new);
        d.labels = d
            .labels
            .into_iter()
            .map(|(s, l)| (self.span(s, items, new), l))
            .collect();
        d
    }

    /// For generated line `line`: the transcript offset of its item and the
    /// line within the item (0 when the item is not verbatim).
    fn line(&self, line: u32, items: &[Item]) -> (usize, u32) {
        let k = self.places.partition_point(|p| p.1 <= line);
        let Some(&(_, first, i)) = k.checked_sub(1).and_then(|k| self.places.get(k)) else {
            return (items.last().map_or(0, |i| i.offset), 0);
        };
        let it = &items[i];
        let delta = line - first;
        if it.verbatim && delta < it.text.matches('\n').count().max(1) as u32 {
            (it.offset, delta)
        } else {
            (it.offset, 0)
        }
    }
}
