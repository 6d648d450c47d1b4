//! Stop and resume (LM-EX, thesis ch. 5 §3): `lm run --checkpoint FILE`
//! writes the context of a stopped run, `lm run --resume FILE` goes on at
//! that point. See docs/decisions-executive.md, "Stop and resume".
//!
//! The context is not a snapshot of the VM and the executive: it is what
//! makes the run what it is — the program, cell, models and settings (as
//! fingerprints, checked on resume), every nondeterministic input the run
//! consumed (standard input read by LIRE, the values of channels served by
//! a process, MANUEL's jogs typed at the terminal), and the point where it
//! stopped, as counts that the deterministic simulation repeats exactly:
//! the stop flag's polls (a signal) or the units of work handed to the
//! operator (the `q` key). A resumed run simulates again from the start with
//! those inputs replayed and its outputs (trace rows, standard output)
//! muted, then, at the stop point, unmutes them and asks the operator, the
//! terminal and the processes again: the rest is the uninterrupted run's,
//! byte for byte.
//!
//! [`Session`] is the shared state of one run that checkpoints or resumes
//! (held by the executive, the trace sink, the standard streams and the
//! devices); [`Checkpoint`] the file, read by [`Checkpoint::read`] (every
//! error a [`CheckpointError`] with its line and column, never a panic).

mod inputs;

pub use inputs::{GatedOutput, JogRecord, LoggedDevice, LoggedPendant, ReplayStdin, Value};

use crate::vm::host::WorkAt;
use crate::vm::StopFlag;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

/// The `format` field of every checkpoint file.
pub const FORMAT: &str = "lm-checkpoint";
/// The version this build writes and reads.
pub const VERSION: u32 = 1;

/// A checkpoint file: what the run was, where it stopped, what it read.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// [`FORMAT`]
    pub format: String,
    /// [`VERSION`]
    pub version: u32,
    pub fingerprint: Fingerprint,
    pub stop: StopPoint,
    pub inputs: Inputs,
}

/// What the run was made of, compared on resume.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fingerprint {
    /// the program's files as given (`.lm` sources or one `.lmx`), with the
    /// FNV-1a 64 of their bytes
    pub files: Vec<FileHash>,
    /// FNV-1a 64 of the linked executable (INCLURE'd files, units)
    pub program: u64,
    /// the cell file's text
    pub cell: FileHash,
    /// each robot as loaded (URDF chain, limits, meshes), in cell order
    pub robots: Vec<NamedHash>,
    /// each object as loaded (pose, mesh)
    pub objects: Vec<NamedHash>,
    pub settings: Settings,
}

/// A file and the hash of its bytes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileHash {
    pub path: String,
    pub fnv64: u64,
}

/// A named part of the cell and the hash of what was loaded for it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NamedHash {
    pub name: String,
    pub fnv64: u64,
}

/// The options of `lm run` that shape the simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    pub seed: u64,
    pub cycles: Option<u64>,
    /// [s]
    pub max_time: f64,
    /// `error` or `warn`
    pub collisions: String,
    pub files_dir: Option<String>,
    pub allow_any_path: bool,
}

/// Who stopped the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StopBy {
    /// the `q` key at a wait of the operator
    Operator,
    /// SIGINT, SIGTERM or SIGHUP
    Signal,
}

/// Where the run stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopPoint {
    pub by: StopBy,
    /// the stop code (a signal's number, or the operator's)
    pub code: usize,
    /// a signal: the poll of the stop flag that saw it (1-based)
    pub polls: u64,
    /// the operator: the unit of work (1-based) at which `q` was typed
    pub works: u64,
    /// whether the run handed every new source line to the operator (the
    /// units of work are counted so)
    pub steps_lines: bool,
    /// executive time reached [s]
    pub t: f64,
    pub file: String,
    pub line: u32,
    pub column: u32,
    /// trace rows made up to the stop
    pub trace_rows: u64,
    /// bytes the program wrote to standard output up to the stop
    pub stdout_bytes: u64,
}

/// Every nondeterministic input the run consumed, in order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inputs {
    /// the bytes of standard input LIRE consumed, hexadecimal
    #[serde(with = "hex")]
    pub stdin: Vec<u8>,
    /// the values read from channels served by a process
    pub channels: Vec<ChannelRead>,
    /// MANUEL's jogs typed at the terminal
    pub jogs: Vec<JogRecord>,
}

/// One read of a process's channel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelRead {
    pub channel: i64,
    pub value: Value,
}

/// Why a checkpoint file cannot be used.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    /// not JSON, truncated, or not the shape of a checkpoint (1-based
    /// line and column of the text)
    #[error("not a valid checkpoint: {message}")]
    Syntax {
        line: usize,
        column: usize,
        message: String,
    },
    #[error("not a checkpoint of lm run (its format is `{found}`)")]
    Format { found: String },
    #[error("checkpoint version {found} (this lm reads version {VERSION})")]
    Version { found: u32 },
    #[error("not a valid checkpoint: {what}")]
    Value { what: String },
}

impl CheckpointError {
    /// Where in the file (1-based line and column), when known.
    pub fn position(&self) -> (usize, usize) {
        match self {
            CheckpointError::Syntax { line, column, .. } => (*line, *column),
            _ => (1, 1),
        }
    }
}

/// Why a resume does not match its checkpoint: which part changed.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum Mismatch {
    #[error("the program changed since the checkpoint: it was made from {saved}, not {now}")]
    Files { saved: String, now: String },
    #[error("the program changed since the checkpoint: {path} differs")]
    File { path: String },
    #[error("the program changed since the checkpoint: its compiled form differs (an INCLURE'd file or a unit changed)")]
    Program,
    #[error(
        "the cell changed since the checkpoint: {path} differs from the cell {saved} the run had"
    )]
    Cell { path: String, saved: String },
    #[error("the model of robot {index} ({name}) changed since the checkpoint (its URDF, limits or meshes)")]
    Robot { index: usize, name: String },
    #[error("the cell's objects changed since the checkpoint ({what})")]
    Objects { what: String },
    #[error("{option} {now} differs from the checkpoint's {saved}")]
    Setting {
        option: &'static str,
        saved: String,
        now: String,
    },
}

impl Mismatch {
    /// The fix, where there is one.
    pub fn help(&self) -> Option<String> {
        match self {
            Mismatch::Setting { option, saved, .. } => {
                Some(format!("resume with the stopped run's {option} {saved}"))
            }
            Mismatch::Robot { .. } => Some(
                "resume with the same models, from the folder the stopped run was started in"
                    .into(),
            ),
            _ => None,
        }
    }
}

impl Checkpoint {
    /// Reads a checkpoint from the bytes of its file.
    pub fn read(bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        let cp: Checkpoint =
            serde_json::from_slice(bytes).map_err(|e| CheckpointError::Syntax {
                line: e.line().max(1),
                column: e.column().max(1),
                message: e.to_string(),
            })?;
        if cp.format != FORMAT {
            return Err(CheckpointError::Format { found: cp.format });
        }
        if cp.version != VERSION {
            return Err(CheckpointError::Version { found: cp.version });
        }
        let bad = |what: &str| CheckpointError::Value { what: what.into() };
        if !cp.stop.t.is_finite() || cp.stop.t < 0.0 {
            return Err(bad("the stop time is not a time"));
        }
        if !cp.fingerprint.settings.max_time.is_finite() {
            return Err(bad("--max-time is not a number of seconds"));
        }
        match cp.stop.by {
            StopBy::Signal if cp.stop.polls == 0 => {
                return Err(bad("a signal's stop without the poll that saw it"))
            }
            StopBy::Operator if cp.stop.works == 0 => {
                return Err(bad("an operator's stop without the unit of work it was at"))
            }
            _ => {}
        }
        for c in &cp.inputs.channels {
            c.value
                .check()
                .map_err(|w| bad(&format!("channel {}'s value: {w}", c.channel)))?;
        }
        for j in &cp.inputs.jogs {
            j.check().map_err(|w| bad(&format!("a jog: {w}")))?;
        }
        Ok(cp)
    }

    /// The file's text (JSON, one key a line).
    pub fn to_text(&self) -> String {
        // every field serialises (finite reals are checked where they are
        // made); an error here is a bug, and still leaves a readable file
        let mut s = serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{e}"));
        s.push('\n');
        s
    }
}

impl Fingerprint {
    /// The first difference between the checkpoint's fingerprint (`self`)
    /// and the resumed run's (`now`): program, then cell, then models, then
    /// settings.
    pub fn compare(&self, now: &Fingerprint) -> Result<(), Mismatch> {
        let names = |f: &[FileHash]| {
            f.iter()
                .map(|h| h.path.as_str())
                .collect::<Vec<_>>()
                .join(" ")
        };
        if self.files.len() != now.files.len()
            || self
                .files
                .iter()
                .zip(&now.files)
                .any(|(a, b)| a.path != b.path)
        {
            return Err(Mismatch::Files {
                saved: names(&self.files),
                now: names(&now.files),
            });
        }
        if let Some((_, b)) = self
            .files
            .iter()
            .zip(&now.files)
            .find(|(a, b)| a.fnv64 != b.fnv64)
        {
            return Err(Mismatch::File {
                path: b.path.clone(),
            });
        }
        if self.program != now.program {
            return Err(Mismatch::Program);
        }
        if self.cell.fnv64 != now.cell.fnv64 {
            return Err(Mismatch::Cell {
                path: now.cell.path.clone(),
                saved: self.cell.path.clone(),
            });
        }
        for (i, (a, b)) in self.robots.iter().zip(&now.robots).enumerate() {
            if a != b {
                return Err(Mismatch::Robot {
                    index: i + 1,
                    name: b.name.clone(),
                });
            }
        }
        if self.robots.len() != now.robots.len() {
            return Err(Mismatch::Robot {
                index: self.robots.len().min(now.robots.len()) + 1,
                name: "?".into(),
            });
        }
        if self.objects != now.objects {
            let what = self
                .objects
                .iter()
                .zip(&now.objects)
                .find(|(a, b)| a != b)
                .map_or("their number".to_string(), |(_, b)| {
                    format!("object {}", b.name)
                });
            return Err(Mismatch::Objects { what });
        }
        let (a, b) = (&self.settings, &now.settings);
        let differs = |option: &'static str, saved: String, now: String| {
            (saved != now).then_some(Mismatch::Setting { option, saved, now })
        };
        let opt = |o: &Option<String>| o.clone().unwrap_or_else(|| "(none)".into());
        let cycles = |c: Option<u64>| c.map_or("(none)".to_string(), |n| n.to_string());
        let first = differs("--seed", a.seed.to_string(), b.seed.to_string())
            .or_else(|| differs("--cycles", cycles(a.cycles), cycles(b.cycles)))
            .or_else(|| differs("--max-time", a.max_time.to_string(), b.max_time.to_string()))
            .or_else(|| differs("--collisions", a.collisions.clone(), b.collisions.clone()))
            .or_else(|| differs("--files", opt(&a.files_dir), opt(&b.files_dir)))
            .or_else(|| {
                differs(
                    "--allow-any-path",
                    a.allow_any_path.to_string(),
                    b.allow_any_path.to_string(),
                )
            });
        first.map_or(Ok(()), Err)
    }
}

/// The FNV-1a 64 of what `value`'s `Debug` prints (a loaded robot or
/// object: every number the simulation uses), without building the text.
pub fn debug_hash(value: &dyn std::fmt::Debug) -> u64 {
    use std::fmt::Write;
    struct H(crate::hash::Fnv);
    impl Write for H {
        fn write_str(&mut self, s: &str) -> std::fmt::Result {
            std::hash::Hasher::write(&mut self.0, s.as_bytes());
            Ok(())
        }
    }
    let mut h = H(crate::hash::Fnv::default());
    let _ = write!(h, "{value:?}");
    std::hash::Hasher::finish(&h.0)
}

/// The shared state of a run that checkpoints, resumes, or both: the
/// counts that name the stop point, the resume point and whether it is
/// passed, the inputs consumed, those still to replay.
#[derive(Debug)]
pub struct Session {
    stop: StopFlag,
    /// the point the run resumes at (`None`: live from the start)
    resume: Option<StopPoint>,
    steps_lines: bool,
    works: AtomicU64,
    /// latched once the resume point is passed
    live: AtomicBool,
    rows_total: AtomicU64,
    rows_muted: AtomicU64,
    out_total: AtomicU64,
    out_muted: AtomicU64,
    /// the operator's stop, when `q` was typed
    operator: Mutex<Option<(u64, u64, WorkPlace)>>,
    log: Mutex<Inputs>,
    replay: Mutex<Replay>,
}

/// Where a unit of work was (for the stop point).
#[derive(Clone, Debug)]
struct WorkPlace {
    file: String,
    line: u32,
    column: u32,
}

/// The checkpoint's inputs not yet given back.
#[derive(Debug, Default)]
struct Replay {
    channels: VecDeque<ChannelRead>,
    jogs: VecDeque<JogRecord>,
}

/// How the resumed run met (or missed) its checkpoint's stop point.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum ResumeError {
    #[error("the run ended before the checkpoint's stop point ({file}:{line}:{column}, t = {t} s): the program's inputs or files differ from the stopped run's")]
    NotReached {
        file: String,
        line: u32,
        column: u32,
        t: f64,
    },
    #[error("at the checkpoint's stop point the run had made {found} {what} where the stopped run had made {saved}: the program's inputs or files differ from the stopped run's")]
    Differs {
        what: &'static str,
        found: u64,
        saved: u64,
    },
}

impl Session {
    /// A session for a run with stop flag `stop`, resuming at `resume`'s
    /// point with its inputs (or from the start), whose executive steps
    /// every line for its operator when `operator_steps_lines`.
    pub fn new(stop: StopFlag, resume: Option<&Checkpoint>, operator_steps_lines: bool) -> Session {
        let steps_lines = operator_steps_lines || resume.is_some_and(|c| c.stop.steps_lines);
        let replay = resume.map_or_else(Replay::default, |c| Replay {
            channels: c.inputs.channels.iter().cloned().collect(),
            jogs: c.inputs.jogs.iter().cloned().collect(),
        });
        Session {
            stop,
            resume: resume.map(|c| c.stop.clone()),
            steps_lines,
            works: AtomicU64::new(0),
            live: AtomicBool::new(resume.is_none()),
            rows_total: AtomicU64::new(0),
            rows_muted: AtomicU64::new(0),
            out_total: AtomicU64::new(0),
            out_muted: AtomicU64::new(0),
            operator: Mutex::new(None),
            log: Mutex::new(Inputs::default()),
            replay: Mutex::new(replay),
        }
    }

    /// Whether the executive hands every new line to the operator: so that
    /// the units of work are counted as the stopped run counted them.
    pub fn steps_lines(&self) -> bool {
        self.steps_lines
    }

    /// Whether the run is past its resume point (its outputs are written,
    /// the operator and the devices asked). Monotone.
    pub fn live(&self) -> bool {
        if self.live.load(Ordering::Relaxed) {
            return true;
        }
        let reached = match &self.resume {
            None => true,
            Some(p) => match p.by {
                StopBy::Operator => self.works.load(Ordering::Relaxed) >= p.works,
                StopBy::Signal => self.stop.polls() >= p.polls,
            },
        };
        if reached {
            self.live.store(true, Ordering::Relaxed);
        }
        reached
    }

    /// The VM is about to do unit of work `at`: counted; whether the
    /// operator is asked (the run is past its resume point).
    pub fn work(&self, at: &WorkAt) -> bool {
        let _ = at;
        self.works.fetch_add(1, Ordering::Relaxed);
        self.live()
    }

    /// The operator typed `q` at `at` (the last unit of work counted).
    pub fn operator_stop(&self, at: &WorkAt) {
        let place = WorkPlace {
            file: at.file.to_string(),
            line: at.line,
            column: at.col,
        };
        *lock(&self.operator) =
            Some((self.works.load(Ordering::Relaxed), self.stop.polls(), place));
    }

    /// A trace row is made: counted; whether it is written (past the
    /// resume point).
    pub fn row(&self) -> bool {
        self.rows_total.fetch_add(1, Ordering::Relaxed);
        let live = self.live();
        if !live {
            self.rows_muted.fetch_add(1, Ordering::Relaxed);
        }
        live
    }

    /// `n` bytes of standard output are written: counted; whether they go
    /// out.
    fn output(&self, n: usize) -> bool {
        self.out_total.fetch_add(n as u64, Ordering::Relaxed);
        let live = self.live();
        if !live {
            self.out_muted.fetch_add(n as u64, Ordering::Relaxed);
        }
        live
    }

    fn log_stdin(&self, bytes: &[u8]) {
        lock(&self.log).stdin.extend_from_slice(bytes);
    }

    fn log_channel(&self, read: ChannelRead) {
        lock(&self.log).channels.push(read);
    }

    fn log_jog(&self, jog: JogRecord) {
        lock(&self.log).jogs.push(jog);
    }

    fn replay_channel(&self) -> Option<ChannelRead> {
        lock(&self.replay).channels.pop_front()
    }

    fn replay_jog(&self) -> Option<JogRecord> {
        lock(&self.replay).jogs.pop_front()
    }

    /// The resumed run's check, at its end: it passed the checkpoint's stop
    /// point with the trace rows and output the stopped run had made.
    pub fn check_resumed(&self) -> Result<(), ResumeError> {
        let Some(p) = &self.resume else {
            return Ok(());
        };
        if !self.live() {
            return Err(ResumeError::NotReached {
                file: p.file.clone(),
                line: p.line,
                column: p.column,
                t: p.t,
            });
        }
        let rows = self.rows_muted.load(Ordering::Relaxed);
        if rows != p.trace_rows {
            return Err(ResumeError::Differs {
                what: "trace rows",
                found: rows,
                saved: p.trace_rows,
            });
        }
        let out = self.out_muted.load(Ordering::Relaxed);
        if out != p.stdout_bytes {
            return Err(ResumeError::Differs {
                what: "bytes of output",
                found: out,
                saved: p.stdout_bytes,
            });
        }
        Ok(())
    }

    /// The point the run resumed at, if it did.
    pub fn resumed_at(&self) -> Option<&StopPoint> {
        self.resume.as_ref()
    }

    /// The checkpoint of this run, stopped with `code` at `file:line:col`
    /// at executive time `t` [s] (the error's place; the operator's stop
    /// gives its own), with `fingerprint`.
    pub fn checkpoint(
        &self,
        fingerprint: Fingerprint,
        code: usize,
        place: (&str, u32, u32),
        t: f64,
    ) -> Checkpoint {
        let operator = lock(&self.operator).clone();
        let (by, polls, works, file, line, column) = match operator {
            Some((works, polls, w)) => (StopBy::Operator, polls, works, w.file, w.line, w.column),
            None => (
                StopBy::Signal,
                self.stop.first_seen().unwrap_or_else(|| self.stop.polls()),
                self.works.load(Ordering::Relaxed),
                place.0.to_string(),
                place.1,
                place.2,
            ),
        };
        Checkpoint {
            format: FORMAT.into(),
            version: VERSION,
            fingerprint,
            stop: StopPoint {
                by,
                code,
                polls,
                works,
                steps_lines: self.steps_lines,
                t: if t.is_finite() { t } else { 0.0 },
                file,
                line,
                column,
                trace_rows: self.rows_total.load(Ordering::Relaxed),
                stdout_bytes: self.out_total.load(Ordering::Relaxed),
            },
            inputs: lock(&self.log).clone(),
        }
    }
}

/// A lock whose poisoning (a panic elsewhere) still gives the data.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Bytes as a hexadecimal string in the file.
mod hex {
    use serde::{de::Error, Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(bytes: &[u8], s: S) -> Result<S::Ok, S::Error> {
        let mut t = String::with_capacity(bytes.len() * 2);
        for b in bytes {
            t.push_str(&format!("{b:02x}"));
        }
        s.serialize_str(&t)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
        let t = String::deserialize(d)?;
        if t.len() % 2 != 0 {
            return Err(D::Error::custom("an odd number of hexadecimal digits"));
        }
        (0..t.len())
            .step_by(2)
            .map(|i| {
                t.get(i..i + 2)
                    .and_then(|h| u8::from_str_radix(h, 16).ok())
                    .ok_or_else(|| D::Error::custom("not hexadecimal digits"))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Checkpoint {
        Checkpoint {
            format: FORMAT.into(),
            version: VERSION,
            fingerprint: Fingerprint {
                files: vec![FileHash {
                    path: "a.lm".into(),
                    fnv64: 1,
                }],
                program: 2,
                cell: FileHash {
                    path: "c.toml".into(),
                    fnv64: 3,
                },
                robots: vec![NamedHash {
                    name: "puma".into(),
                    fnv64: 4,
                }],
                objects: vec![],
                settings: Settings {
                    seed: 1,
                    cycles: None,
                    max_time: 3600.0,
                    collisions: "error".into(),
                    files_dir: None,
                    allow_any_path: false,
                },
            },
            stop: StopPoint {
                by: StopBy::Operator,
                code: 1 << 16,
                polls: 7,
                works: 3,
                steps_lines: true,
                t: 0.5,
                file: "a.lm".into(),
                line: 4,
                column: 1,
                trace_rows: 20,
                stdout_bytes: 6,
            },
            inputs: Inputs {
                stdin: b"1\n\xff".to_vec(),
                channels: vec![ChannelRead {
                    channel: 3,
                    value: Value::Real(0.1f64.to_bits()),
                }],
                jogs: vec![JogRecord::Rendre],
            },
        }
    }

    #[test]
    fn a_checkpoint_reads_back_as_written() {
        let c = sample();
        assert_eq!(Checkpoint::read(c.to_text().as_bytes()), Ok(c));
    }

    #[test]
    fn every_truncation_is_an_error_with_a_place() {
        let text = sample().to_text();
        for n in 0..text.len() - 1 {
            let e = Checkpoint::read(&text.as_bytes()[..n]).unwrap_err();
            assert!(matches!(e, CheckpointError::Syntax { .. }), "{n}: {e:?}");
        }
    }

    proptest::proptest! {
        /// The reader on a checkpoint with bytes changed: an error or a
        /// checkpoint that writes back to itself, never a panic (the fuzz
        /// target `checkpoint` does the same on any bytes).
        #[test]
        fn a_changed_checkpoint_is_read_or_refused(
            edits in proptest::collection::vec((0usize..4096, proptest::num::u8::ANY), 1..6)
        ) {
            let mut bytes = sample().to_text().into_bytes();
            for (at, b) in edits {
                let n = bytes.len();
                bytes[at % n] = b;
            }
            if let Ok(c) = Checkpoint::read(&bytes) {
                proptest::prop_assert_eq!(Checkpoint::read(c.to_text().as_bytes()), Ok(c));
            }
        }
    }

    /// A pendant that counts how often it is asked.
    struct Counting(std::sync::Arc<AtomicU64>);

    impl crate::executive::manual::Pendant for Counting {
        fn next(
            &mut self,
            _: u32,
            _: &crate::math::Iso3,
        ) -> Result<crate::executive::manual::Jog, String> {
            self.0.fetch_add(1, Ordering::Relaxed);
            Ok(crate::executive::manual::Jog::Rendre)
        }
    }

    #[test]
    fn inputs_are_replayed_before_the_resume_point_then_read_and_all_logged() {
        use crate::executive::manual::{Jog, Pendant};
        use std::io::BufRead;
        let mut c = sample();
        c.stop.by = StopBy::Signal;
        c.stop.polls = 2;
        c.inputs.stdin = b"1\n".to_vec();
        c.inputs.jogs = vec![JogRecord::of(&Jog::Axis {
            joint: 1,
            delta: 0.1,
        })];
        let stop = StopFlag::new();
        let s = std::sync::Arc::new(Session::new(stop.clone(), Some(&c), false));
        let asked = std::sync::Arc::new(AtomicU64::new(0));
        let mut p = LoggedPendant::new(
            Box::new(Counting(std::sync::Arc::clone(&asked))),
            std::sync::Arc::clone(&s),
        );
        let pose = crate::math::Iso3::identity();
        // before the resume point: the checkpoint's jog, the pendant not asked
        assert_eq!(
            p.next(1, &pose),
            Ok(Jog::Axis {
                joint: 1,
                delta: 0.1
            })
        );
        assert_eq!(asked.load(Ordering::Relaxed), 0);
        assert!(!s.live());
        // the second poll is the stop point
        stop.raised();
        stop.raised();
        assert!(s.live());
        assert_eq!(p.next(1, &pose), Ok(Jog::Rendre));
        assert_eq!(asked.load(Ordering::Relaxed), 1);
        let mut input = ReplayStdin::new(
            c.inputs.stdin.clone(),
            &b"2\n"[..],
            std::sync::Arc::clone(&s),
        );
        let mut line = String::new();
        input.read_line(&mut line).unwrap();
        input.read_line(&mut line).unwrap();
        assert_eq!(line, "1\n2\n");
        let next = s.checkpoint(sample().fingerprint, 15, ("a.lm", 1, 1), 0.0);
        assert_eq!(next.inputs.stdin, b"1\n2\n");
        assert_eq!(next.inputs.jogs.len(), 2);
    }

    #[test]
    fn a_changed_part_is_named() {
        let a = sample().fingerprint;
        let mut b = a.clone();
        b.files[0].fnv64 = 9;
        assert_eq!(
            a.compare(&b),
            Err(Mismatch::File {
                path: "a.lm".into()
            })
        );
        let mut b = a.clone();
        b.robots[0].fnv64 = 9;
        assert!(matches!(
            a.compare(&b),
            Err(Mismatch::Robot { index: 1, .. })
        ));
        let mut b = a.clone();
        b.settings.seed = 2;
        assert!(matches!(
            a.compare(&b),
            Err(Mismatch::Setting {
                option: "--seed",
                ..
            })
        ));
        assert_eq!(a.compare(&a.clone()), Ok(()));
    }
}
