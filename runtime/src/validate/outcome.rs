//! How one run of a batch ended: passed, or failed with a kind kept apart
//! from the others, and the figures the reports show.

use crate::executive::contacts::OnContact;
use crate::executive::{Executive, MotionError};
use crate::vm::{ErrorKind, RunSummary, RuntimeError};
use serde::{Deserialize, Serialize};

/// Why a run failed; each kind is counted apart in the summary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// the program did not compile or link (each of its runs fails so)
    Compile,
    /// a runtime error: a limit, a singularity, an unreachable goal, …
    Runtime,
    /// an unexpected contact, or an expected one deeper than allowed
    Collision,
    /// a monitor could not keep its period (thesis ch. 2 §3.5)
    Watchdog,
    /// every task waits for another, and nothing can change
    Deadlock,
    /// the run reached its time budget (`--max-time`)
    Time,
    /// a bug of LM itself: the run panicked (its seed replays it)
    Panic,
}

impl FailureKind {
    pub const ALL: [FailureKind; 7] = [
        FailureKind::Compile,
        FailureKind::Runtime,
        FailureKind::Collision,
        FailureKind::Watchdog,
        FailureKind::Deadlock,
        FailureKind::Time,
        FailureKind::Panic,
    ];

    /// The kind's name in the reports.
    pub fn name(self) -> &'static str {
        match self {
            FailureKind::Compile => "compile",
            FailureKind::Runtime => "runtime",
            FailureKind::Collision => "collision",
            FailureKind::Watchdog => "watchdog",
            FailureKind::Deadlock => "deadlock",
            FailureKind::Time => "time",
            FailureKind::Panic => "panic",
        }
    }
}

impl std::fmt::Display for FailureKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A place in a source file (1-based line and column).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Location {
    pub file: String,
    pub line: u32,
    pub col: u32,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.col)
    }
}

/// A run's failure: its kind, the message, where.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    pub kind: FailureKind,
    pub message: String,
    pub at: Option<Location>,
}

impl std::fmt::Display for Failure {
    /// `kind: FILE:LINE:COL: message` (the JUnit message's form, cli.md).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.at {
            Some(at) => write!(f, "{}: {at}: {}", self.kind, self.message),
            None => write!(f, "{}: {}", self.kind, self.message),
        }
    }
}

/// How a run ended, with its figures.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// None: the run passed (status ok, no collision, no overrun)
    pub failure: Option<Failure>,
    /// executive time at the end [s] (the cycle time of a one-cycle run)
    pub duration_s: f64,
    /// the smallest clearance measured between a robot and anything [mm]
    pub clearance_mm: Option<f64>,
    /// highest |joint speed| / limit over the run and the joints
    pub max_joint_speed_ratio: f64,
    /// highest |joint acceleration| / limit
    pub max_joint_acc_ratio: f64,
    /// highest |joint torque| / URDF effort, where the URDF gives efforts
    pub max_joint_torque_ratio: Option<f64>,
    /// the run's warnings
    pub warnings: u32,
    /// the end of what a failing run printed (the last few kB)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output: Option<String>,
    /// what happened just before a failing run's failure: its last motions
    /// and tool actions, contacts and warnings, in time order
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<Event>,
}

/// A thing that happened in a run, for the account of a failure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// executive time [s]
    pub t: f64,
    /// the statement's line (0 when unknown)
    pub line: u32,
    pub what: String,
}

/// Events kept before a failure.
const EVENTS: usize = 12;

impl RunOutcome {
    pub fn passed(&self) -> bool {
        self.failure.is_none()
    }

    /// A run that did not start (its program did not compile).
    pub fn failed(f: Failure) -> RunOutcome {
        RunOutcome {
            failure: Some(f),
            ..RunOutcome::default()
        }
    }

    /// A run that panicked: a bug of LM, reported with what replays it.
    pub fn panicked(payload: &(dyn std::any::Any + Send), seed: u64) -> RunOutcome {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic with no message".to_string());
        RunOutcome::failed(Failure {
            kind: FailureKind::Panic,
            message: format!(
                "LM panicked ({what}); this is a bug of LM: `lm run … --seed {seed}` replays it"
            ),
            at: None,
        })
    }

    /// The outcome of a finished (or failed) run on `exec`.
    pub fn of_run(
        result: &Result<RunSummary, RuntimeError>,
        exec: &Executive,
        output: Tail,
    ) -> RunOutcome {
        let robots = &exec.robots;
        let clearance_mm = (0..robots.len())
            .filter_map(|i| exec.contacts.robot_clearance(i).map(|c| c.distance))
            .reduce(f64::min);
        let torque = robots
            .iter()
            .flat_map(|r| {
                r.arm
                    .chain
                    .joints
                    .iter()
                    .zip(&r.peak_torque)
                    .filter_map(|(j, &t)| j.limits.effort.filter(|&e| e > 0.0).map(|e| t / e))
            })
            .reduce(f64::max);
        let mut failure = match result {
            Ok(_) => None,
            Err(e) => Some(Failure {
                kind: kind_of(&e.kind),
                message: e.kind.to_string(),
                at: Some(Location {
                    file: e.file.clone(),
                    line: e.line,
                    col: e.col,
                }),
            }),
        };
        // a contact only reported (--collisions warn) still fails the run
        if failure.is_none() && exec.contacts.on_contact == OnContact::Warn {
            if let Some(c) = exec.contacts.events.first() {
                failure = Some(Failure {
                    kind: FailureKind::Collision,
                    message: format!("collision of {} with {} at t = {:.4} s", c.a, c.b, c.t),
                    at: None,
                });
            }
        }
        if failure.is_none() {
            if let Some(w) = exec.overruns.first() {
                failure = Some(Failure {
                    kind: FailureKind::Watchdog,
                    message: w.message.clone(),
                    at: Some(Location {
                        file: w.file.clone(),
                        line: w.line,
                        col: 1,
                    }),
                });
            }
        }
        let duration_s = match result {
            Ok(s) => s.time_s,
            // a motion cut short ends later than the VM's clock
            Err(e) => exec.time_reached(e.time_s),
        };
        RunOutcome {
            output: failure.is_some().then(|| output.text()),
            events: match failure {
                Some(_) => events(exec),
                None => Vec::new(),
            },
            failure,
            duration_s,
            clearance_mm,
            max_joint_speed_ratio: robots.iter().map(|r| r.max_speed_ratio).fold(0.0, f64::max),
            max_joint_acc_ratio: robots.iter().map(|r| r.max_acc_ratio).fold(0.0, f64::max),
            max_joint_torque_ratio: torque,
            warnings: exec.warnings.len() as u32,
        }
    }
}

/// The last events of a run: motions (at their start and end), contacts
/// and warnings.
fn events(exec: &Executive) -> Vec<Event> {
    let mut v: Vec<Event> = Vec::new();
    for m in &exec.motions {
        v.push(Event {
            t: m.start_s,
            line: m.line,
            what: format!(
                "robot {}: {} motion starts (planned {:.3} s)",
                m.robot, m.kind, m.planned_s
            ),
        });
        let end = match m.stopped_by {
            Some(l) => format!("robot {}: {} motion stopped by line {l}", m.robot, m.kind),
            None => format!("robot {}: {} motion ends", m.robot, m.kind),
        };
        v.push(Event {
            t: m.end_s,
            line: m.line,
            what: end,
        });
    }
    for c in &exec.contacts.events {
        v.push(Event {
            t: c.t,
            line: c.line,
            what: format!("collision of {} with {}", c.a, c.b),
        });
    }
    // warnings have no time: they are put after what came before them
    // in the list, at the time of the motion of their line if any
    for w in &exec.warnings {
        let t = exec
            .motions
            .iter()
            .find(|m| m.line == w.line)
            .map_or(0.0, |m| m.start_s);
        v.push(Event {
            t,
            line: w.line,
            what: format!("warning: {}", w.message),
        });
    }
    v.sort_by(|a, b| a.t.total_cmp(&b.t));
    let skip = v.len().saturating_sub(EVENTS);
    v.drain(..skip);
    v
}

/// The failure kind of a runtime error.
fn kind_of(e: &ErrorKind) -> FailureKind {
    match e {
        ErrorKind::MaxTime { .. } => FailureKind::Time,
        ErrorKind::Deadlock { .. } => FailureKind::Deadlock,
        ErrorKind::Host(h) => match h.downcast_ref::<MotionError>() {
            Some(m) => motion_kind(m),
            None => FailureKind::Runtime,
        },
        _ => FailureKind::Runtime,
    }
}

fn motion_kind(e: &MotionError) -> FailureKind {
    match e {
        MotionError::Collision { .. } | MotionError::Penetration { .. } => FailureKind::Collision,
        MotionError::MaxTime { .. } => FailureKind::Time,
        MotionError::InMotion { error, .. } => motion_kind(error),
        _ => FailureKind::Runtime,
    }
}

/// The program's standard output of a run, of which only the end is kept
/// (a batch of long runs must not hold all they print).
#[derive(Default)]
pub struct Tail {
    bytes: std::collections::VecDeque<u8>,
}

impl Tail {
    /// bytes kept
    const KEEP: usize = 4096;

    pub fn text(&self) -> String {
        let (a, b) = self.bytes.as_slices();
        let mut v = a.to_vec();
        v.extend_from_slice(b);
        String::from_utf8_lossy(&v).into_owned()
    }
}

impl std::io::Write for Tail {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let take = &buf[buf.len().saturating_sub(Tail::KEEP)..];
        self.bytes.extend(take);
        let extra = self.bytes.len().saturating_sub(Tail::KEEP);
        self.bytes.drain(..extra);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
