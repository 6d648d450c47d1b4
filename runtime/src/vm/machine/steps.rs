//! The turns of a CYCLE as units of work for an operator stepping the run
//! (MODFON, lm.md §9, thesis ch. 2 §4.3: the cycle mode cuts the run where
//! the programmer's `CYCLE … FINCYCLE` does). The host is handed a turn
//! once, before it starts: the first turn when the background task enters
//! the CYCLE's body (there is no op at a CYCLE's top, so the stepping
//! dispatch loop looks for its first op), each further turn at the CYCEND
//! that jumps back; the end of the last turn is no unit of work. A program
//! with no CYCLE is one cycle: one unit of work before its first op.
//!
//! Only a stepped run (`Host::steps_lines`) looks for them: a plain run's
//! dispatch loop is not changed.

use super::*;

/// Where the CYCLEs of the image are, and the op the background task ran
/// last.
#[derive(Debug, Default)]
pub(super) struct Steps {
    /// per CYCLE: its unit, the op index of its body's first op, the op
    /// index of its CYCEND
    cycles: Vec<(u32, u32, u32)>,
    /// the background task's last op (unit, op index), in a stepped run
    prev: Option<(u32, u32)>,
}

impl Steps {
    /// The CYCLEs of `prog` (a CYCEND jumps back to its body's first op).
    pub(super) fn find(prog: &Program) -> Steps {
        let mut cycles = Vec::new();
        for (u, unit) in prog.units.iter().enumerate() {
            for (k, op) in unit.code.iter().enumerate() {
                if let Op::CycEnd(top) = *op {
                    cycles.push((u as u32, top, k as u32));
                }
            }
        }
        Steps { cycles, prev: None }
    }

    /// Whether the image has a CYCLE.
    pub(super) fn any(&self) -> bool {
        !self.cycles.is_empty()
    }
}

impl Machine<'_> {
    /// The background task is about to run op `op` of `unit` (a stepped
    /// run): when that op begins a CYCLE's body and the task comes from
    /// outside the body (the op before the CYCLE, a return, a jump from
    /// elsewhere, another task), the first turn starts: the index of its
    /// CYCEND and the turn's number. A jump from inside the body (a loop at
    /// its top, the CYCEND itself, which hands its own turns) is none.
    pub(super) fn entered_cycle(&mut self, unit: u32, op: u32) -> Option<(u32, u64)> {
        let prev = self.steps.prev.replace((unit, op));
        let &(_, top, end) = self
            .steps
            .cycles
            .iter()
            .find(|&&(u, t, _)| u == unit && t == op)?;
        if prev.is_some_and(|(pu, p)| pu == unit && (top..=end).contains(&p)) {
            return None;
        }
        Some((end, self.turns_done(unit, end + 1) + 1))
    }

    /// The turns of the CYCLE whose CYCEND is the op before `pc` of `unit`
    /// that have ended (`--cycles` counts them).
    pub(super) fn turns_done(&self, unit: u32, pc: u32) -> u64 {
        self.cycles_done
            .iter()
            .find(|(k, _)| *k == (unit, pc))
            .map_or(0, |(_, n)| *n)
    }
}
