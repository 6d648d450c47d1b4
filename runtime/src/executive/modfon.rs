//! MODFON (thesis ch. 2 §4.3, lm.md §9): the operating modes of a run —
//! automatic, cycle by cycle, line by line, step by step — and the
//! operator's keys that advance the run, switch mode and stop it.
//!
//! The executive decides *when* the run waits (from the mode and the unit
//! of work the VM is about to do); what the operator sees and how a key is
//! read (a key script, the terminal) is a [`Keys`] of the caller's: the
//! library shows and reads nothing itself. A wait is wall-clock only: the
//! simulated time, the trace and the report are those of an automatic run
//! stopped at the same point.

use crate::lme::motion::Statement;
use crate::vm::host::{WorkAt, WorkKind};

/// The stop code ([`crate::vm::StopFlag`]) of the operator's `q`: above
/// every signal number, so that `lm run` tells the two apart.
pub const OPERATOR_STOP: usize = 1 << 16;

/// An operating mode (`lm run --mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RunMode {
    /// straight through
    #[default]
    Auto,
    /// a wait before each turn of a CYCLE (a program with no CYCLE: once,
    /// before it starts)
    Cycle,
    /// a wait before each new source line of the background task
    Line,
    /// a wait before each physical action (a motion, each segment of a
    /// VIA motion, a tool action, MANUEL)
    Step,
}

impl RunMode {
    /// The mode's name as `--mode` spells it.
    pub fn name(self) -> &'static str {
        match self {
            RunMode::Auto => "auto",
            RunMode::Cycle => "cycle",
            RunMode::Line => "line",
            RunMode::Step => "step",
        }
    }
}

/// A key of the operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// go on in the mode (`a`, `c`, `l`, `s`: that mode)
    Mode(RunMode),
    /// go on in the current mode (Enter at a terminal)
    Next,
    /// stop the run (`q`)
    Quit,
}

impl Key {
    /// The key typed as `c` (`a c l s q`), else `None`.
    pub fn from_char(c: char) -> Option<Key> {
        Some(match c {
            'a' | 'A' => Key::Mode(RunMode::Auto),
            'c' | 'C' => Key::Mode(RunMode::Cycle),
            'l' | 'L' => Key::Mode(RunMode::Line),
            's' | 'S' => Key::Mode(RunMode::Step),
            'q' | 'Q' => Key::Quit,
            _ => return None,
        })
    }
}

/// Where the operator's keys come from (a key script, the terminal): shows
/// where the run waits and returns the next key.
pub trait Keys: Send {
    /// The run waits in `mode` before `at`; `Err` (a script that ended, an
    /// unreadable terminal) ends the run with that reason.
    fn key(&mut self, at: &WorkAt, mode: RunMode) -> Result<Key, String>;
}

/// What the operator decided at a wait.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decision {
    Go,
    Stop,
}

/// The operator of a run: its mode and its keys.
pub struct Modfon {
    pub mode: RunMode,
    keys: Box<dyn Keys>,
    /// the last physical statements handed over (file, line, column), most
    /// recent last: where a segment of their motions is shown
    actions: Vec<(String, u32, u32)>,
}

/// How many physical statements [`Modfon`] remembers the position of (one
/// per robot's motion under way is what a segment needs).
const ACTIONS_KEPT: usize = 16;

impl Modfon {
    pub fn new(mode: RunMode, keys: Box<dyn Keys>) -> Modfon {
        Modfon {
            mode,
            keys,
            actions: Vec::new(),
        }
    }

    /// Whether the run waits in the current mode before `at`.
    fn waits(&self, at: &WorkAt) -> bool {
        match (self.mode, at.kind) {
            (RunMode::Auto, _) => false,
            (RunMode::Cycle, k) => matches!(k, WorkKind::Cycle { .. } | WorkKind::Start),
            (RunMode::Line, k) => k == WorkKind::Line,
            (RunMode::Step, WorkKind::Action) => at.desc.is_some_and(|d| is_action(&d.kind)),
            (RunMode::Step, WorkKind::Segment { .. }) => true,
            (RunMode::Step, _) => false,
        }
    }

    /// The VM is about to do `at`: waits for a key when the mode says so
    /// (the key may switch the mode), and says whether the run goes on.
    pub fn before(&mut self, at: &WorkAt) -> Result<Decision, String> {
        if at.kind == WorkKind::Action {
            self.actions.retain(|(_, l, _)| *l != at.line);
            if self.actions.len() == ACTIONS_KEPT {
                self.actions.remove(0);
            }
            self.actions.push((at.file.to_string(), at.line, at.col));
        }
        if !self.waits(at) {
            return Ok(Decision::Go);
        }
        match self.keys.key(at, self.mode)? {
            Key::Mode(m) => self.mode = m,
            Key::Next => {}
            Key::Quit => return Ok(Decision::Stop),
        }
        Ok(Decision::Go)
    }
}

impl super::Executive {
    /// Before robot `i`'s next trajectory sample: when it is the first of a
    /// segment after the first of a VIA chain, the step mode waits (the
    /// thesis' "partie d'un mouvement dans le cas d'un mouvement avec
    /// plusieurs segments"). The motion goes on in simulated time as in an
    /// automatic run; `q` raises the stop flag, which the activation then
    /// sees.
    pub(super) fn segment_wait(&mut self, i: usize) -> Result<(), super::MotionError> {
        let Some(m) = self.modfon.as_mut() else {
            return Ok(());
        };
        let rs = &self.robots[i];
        let (Some(t), Some(motion)) = (rs.task.clock, rs.task.motion.as_ref()) else {
            return Ok(());
        };
        let super::path_motion::Law::Path { path, .. } = &motion.plan else {
            return Ok(());
        };
        let starts = &path.segment_starts;
        if starts.is_empty() {
            return Ok(());
        }
        // segments begun by a path-local time (a tiny segment passed
        // within one period is waited for with the next)
        let begun = |x: f64| starts.iter().filter(|&&s| s <= x + 1e-12).count();
        let (before, now) = (
            begun(motion.t_prev - motion.origin),
            begun(t - motion.origin),
        );
        if now <= before {
            return Ok(());
        }
        let line = motion.line;
        let (file, col) = m
            .actions
            .iter()
            .rev()
            .find(|(_, l, _)| *l == line)
            .map_or((String::new(), 0), |(f, _, c)| (f.clone(), *c));
        let at = WorkAt {
            kind: WorkKind::Segment {
                index: now as u32 + 1,
                of: starts.len() as u32 + 1,
            },
            file: &file,
            line,
            col,
            now: t,
            desc: None,
        };
        match m.before(&at) {
            Ok(Decision::Go) => Ok(()),
            Ok(Decision::Stop) => {
                self.stop.raise(OPERATOR_STOP);
                Ok(())
            }
            Err(reason) => Err(super::MotionError::Operator { reason }),
        }
    }
}

/// A physical action of the step-by-step mode: a physical modification of
/// the equipment (thesis: a motion, a tool action, and MANUEL's jogs);
/// FIXER VITESSE moves nothing, and the parallel statements are no action.
fn is_action(s: &Statement) -> bool {
    matches!(
        s,
        Statement::Move(_)
            | Statement::Gripper { .. }
            | Statement::Actuate { .. }
            | Statement::StopRobot { .. }
            | Statement::StopTool { .. }
            | Statement::Manual { .. }
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keys from a list, each wait noted.
    struct List(
        Vec<Key>,
        std::sync::Arc<std::sync::Mutex<Vec<(WorkKind, u32)>>>,
    );

    impl Keys for List {
        fn key(&mut self, at: &WorkAt, _: RunMode) -> Result<Key, String> {
            self.1.lock().unwrap().push((at.kind, at.line));
            if self.0.is_empty() {
                return Err("no key left".into());
            }
            Ok(self.0.remove(0))
        }
    }

    fn at(kind: WorkKind, line: u32) -> WorkAt<'static> {
        WorkAt {
            kind,
            file: "t.lm",
            line,
            col: 1,
            now: 0.0,
            desc: None,
        }
    }

    #[test]
    fn line_mode_waits_at_lines_and_a_key_switches_to_auto() {
        let seen = std::sync::Arc::default();
        let keys = List(
            vec![Key::Next, Key::Mode(RunMode::Auto)],
            std::sync::Arc::clone(&seen),
        );
        let mut m = Modfon::new(RunMode::Line, Box::new(keys));
        assert_eq!(m.before(&at(WorkKind::Line, 3)), Ok(Decision::Go));
        assert_eq!(
            m.before(&at(WorkKind::Cycle { turn: 1 }, 3)),
            Ok(Decision::Go)
        );
        assert_eq!(m.before(&at(WorkKind::Line, 4)), Ok(Decision::Go));
        assert_eq!(m.mode, RunMode::Auto);
        assert_eq!(m.before(&at(WorkKind::Line, 5)), Ok(Decision::Go));
        assert_eq!(
            *seen.lock().unwrap(),
            vec![(WorkKind::Line, 3), (WorkKind::Line, 4)]
        );
    }

    #[test]
    fn cycle_mode_waits_before_each_turn_and_q_stops() {
        let seen = std::sync::Arc::default();
        let keys = List(vec![Key::Next, Key::Quit], std::sync::Arc::clone(&seen));
        let mut m = Modfon::new(RunMode::Cycle, Box::new(keys));
        assert_eq!(m.before(&at(WorkKind::Line, 3)), Ok(Decision::Go));
        assert_eq!(
            m.before(&at(WorkKind::Cycle { turn: 1 }, 4)),
            Ok(Decision::Go)
        );
        assert_eq!(m.before(&at(WorkKind::Line, 5)), Ok(Decision::Go));
        assert_eq!(
            m.before(&at(WorkKind::Cycle { turn: 2 }, 4)),
            Ok(Decision::Stop)
        );
        assert_eq!(
            *seen.lock().unwrap(),
            vec![
                (WorkKind::Cycle { turn: 1 }, 4),
                (WorkKind::Cycle { turn: 2 }, 4)
            ]
        );
    }

    #[test]
    fn cycle_mode_waits_once_for_a_program_with_no_cycle() {
        let seen = std::sync::Arc::default();
        let keys = List(vec![Key::Next], std::sync::Arc::clone(&seen));
        let mut m = Modfon::new(RunMode::Cycle, Box::new(keys));
        assert_eq!(m.before(&at(WorkKind::Start, 3)), Ok(Decision::Go));
        assert_eq!(m.before(&at(WorkKind::Line, 3)), Ok(Decision::Go));
        assert_eq!(*seen.lock().unwrap(), vec![(WorkKind::Start, 3)]);
    }

    #[test]
    fn keys_that_end_while_the_run_waits_are_an_error() {
        let keys = List(vec![], std::sync::Arc::default());
        let mut m = Modfon::new(RunMode::Line, Box::new(keys));
        assert_eq!(
            m.before(&at(WorkKind::Line, 3)),
            Err("no key left".to_string())
        );
    }
}
