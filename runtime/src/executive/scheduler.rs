//! The sequencer (thesis ch. 2 §3.2) for the motion tasks: each robot's
//! motion task sleeps (ENDORMI) until its own clock reaches its next
//! trajectory period, is then ready (PRET) and runs one activation (ACTIF):
//! one trajectory sample. Motion tasks have priority over the background task
//! (the LM-E program), which gives them their turn through
//! [`Host::advance`](crate::vm::Host::advance) whenever its clock passes
//! [`Host::next_event`](crate::vm::Host::next_event), and waits for them while
//! a DEPLACER without SANS ATTENTE runs. Simulated time only: ties between
//! tasks due at the same instant go to the lower robot number, so a run is
//! the same every time.

use super::*;

/// What the background task asked of a moving robot's motion task. The task
/// takes it at its next activation (no task is interrupted mid-sample), and
/// the new law starts from the last sample sent, so the next set point
/// already follows it.
#[derive(Clone, Debug)]
pub(super) enum Pending {
    /// `ARRETER ROBOT`: the free stop, at this line.
    Stop { line: u32 },
    /// `DEPLACER IMMEDIAT`: a new goal from the current state.
    Replace {
        goal: JointVec,
        timing: Option<Timing>,
        kind: &'static str,
        line: u32,
    },
    /// `DEPLACER IMMEDIAT` of a line, circle or VIA chain onto any running
    /// motion: the new path superposed on the braking of the current
    /// velocity (executive/immediate/transition.rs).
    ReplacePath {
        frame: super::joint_path::MovedFrame,
        new: super::immediate::NewPath,
        line: u32,
    },
    /// `FIXER IMMEDIAT VITESSE`: the same goal at a new coefficient C (a
    /// path: the same path), at this line.
    Speed { c: Real, line: u32 },
}

impl Pending {
    /// The line of the statement that asked for it (0: not known).
    pub(super) fn line(&self) -> u32 {
        match self {
            Pending::Stop { line }
            | Pending::Replace { line, .. }
            | Pending::ReplacePath { line, .. }
            | Pending::Speed { line, .. } => *line,
        }
    }
}

/// The two tasks of a robot the sequencer runs (its monitors are the VM's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum TaskKind {
    Motion,
    Tool,
}

/// The motion under way on one robot.
#[derive(Clone, Debug)]
pub(super) struct Motion {
    /// the law being played (law-local time from 0)
    pub(super) plan: Law,
    /// its sampling period [s]: the trajectory period, or a table's own
    pub(super) period: Real,
    /// executive time of the plan's t = 0 [s]
    pub(super) origin: Real,
    /// the goal joints (kept for a change of speed)
    pub(super) goal: JointVec,
    /// executive time of the first trajectory period, the grid of samples [s]
    pub(super) grid0: Real,
    /// samples sent so far on the grid
    pub(super) k: u64,
    /// executive time of the last sample [s]
    pub(super) t_prev: Real,
    /// line of the statement that started it
    pub(super) line: u32,
    /// its number in the report (from 1)
    pub(super) segment: u32,
    /// its entry in `Executive::motions`
    pub(super) record: usize,
    pub(super) prev_pose: Iso3,
}

/// A robot's motion task.
#[derive(Clone, Debug, Default)]
pub struct MotionTask {
    /// ENDORMI with its clock running until `Some(t)`, then PRET; `None`:
    /// its clock is blocked (no motion)
    pub(super) clock: Option<Real>,
    pub(super) motion: Option<Motion>,
    pub(super) pending: Option<Pending>,
}

impl MotionTask {
    /// Whether a motion is under way (`EN_DEPL`).
    pub fn moving(&self) -> bool {
        self.motion.is_some()
    }
}

impl Executive {
    /// The earliest clock of a motion or tool task [s] (∞ when none runs).
    pub(super) fn next_wake(&self) -> Real {
        self.robots
            .iter()
            .flat_map(|r| [r.task.clock, r.tool.clock])
            .flatten()
            .fold(Real::INFINITY, Real::min)
    }

    /// The ready task of highest priority at or before `until`: the earliest
    /// clock, ties to the lower robot number, and a robot's motion task
    /// before its tool task (docs/decisions-executive.md).
    fn due(&self, until: Real) -> Option<(usize, TaskKind)> {
        let mut best: Option<(usize, TaskKind, Real)> = None;
        for (i, r) in self.robots.iter().enumerate() {
            for (kind, clock) in [
                (TaskKind::Motion, r.task.clock),
                (TaskKind::Tool, r.tool.clock),
            ] {
                if let Some(c) = clock {
                    if c <= until && best.is_none_or(|(_, _, b)| c < b) {
                        best = Some((i, kind, c));
                    }
                }
            }
        }
        best.map(|(i, k, _)| (i, k))
    }

    /// The clock of a task [s].
    fn clock_of(&self, (i, kind): (usize, TaskKind)) -> Option<Real> {
        match kind {
            TaskKind::Motion => self.robots[i].task.clock,
            TaskKind::Tool => self.robots[i].tool.clock,
        }
    }

    /// One activation of a task.
    fn activate_task(&mut self, (i, kind): (usize, TaskKind)) -> Result<(), MotionError> {
        match kind {
            TaskKind::Motion => self.activate(i),
            TaskKind::Tool => self.activate_tool(i),
        }
    }

    /// Runs every motion and tool task activation due by `until` [s].
    pub(super) fn run_tasks(&mut self, until: Real) -> Result<(), MotionError> {
        while let Some(task) = self.due(until) {
            self.activate_task(task)?;
        }
        Ok(())
    }

    /// Whether robot `robot`'s (from 0) `task` is still running.
    fn running(&self, robot: usize, task: WatchedTask) -> bool {
        let r = &self.robots[robot];
        match task {
            WatchedTask::Motion => r.task.motion.is_some(),
            WatchedTask::Tool => r.tool.acting(),
            WatchedTask::Request => r.task.motion.is_some() && r.task.pending.is_some(),
        }
    }

    /// Runs the tasks until robot `robot`'s `task` is at rest; returns when
    /// that happened [s] (`now` if it was not running).
    pub(super) fn wait_task(
        &mut self,
        robot: usize,
        task: WatchedTask,
        now: Real,
    ) -> Result<Real, MotionError> {
        let mut end = now;
        while self.running(robot, task) {
            let Some(next) = self.due(Real::INFINITY) else {
                break;
            };
            let at = self.clock_of(next).unwrap_or(now);
            self.activate_task(next)?;
            end = end.max(at);
        }
        Ok(end)
    }

    /// Runs the tasks until robot `robot`'s `task` is at rest or the clock
    /// reaches `until`; returns the time reached [s].
    pub(super) fn wait_task_until(
        &mut self,
        robot: usize,
        task: WatchedTask,
        until: Real,
    ) -> Result<Real, MotionError> {
        // at rest already (a sensor read may have run its last sample):
        // when its last action ended
        let tool = task == WatchedTask::Tool;
        let mut at = self
            .motions
            .iter()
            .rev()
            .find(|m| m.robot as usize == robot + 1 && (m.kind == TOOL_KIND) == tool)
            .map_or(until, |m| m.end_s);
        // a sample due at `until` itself belongs before it, whatever the
        // rounding of the two clocks
        let due_by = until + 1e-9 * self.config.trajectory_period;
        while self.running(robot, task) {
            let Some(next) = self.due(due_by) else {
                return Ok(until);
            };
            at = self.clock_of(next).unwrap_or(until);
            self.activate_task(next)?;
        }
        Ok(at.min(until))
    }

    /// Runs the tasks until robot `robot`'s tool is at rest; returns when
    /// that happened [s] (`now` if it was not acting).
    pub(super) fn wait_tool(&mut self, robot: usize, now: Real) -> Result<Real, MotionError> {
        self.wait_task(robot, WatchedTask::Tool, now)
    }

    /// Runs the tasks until robot `robot`'s tool is at rest or the clock
    /// reaches `until`; returns the time reached [s].
    pub(super) fn wait_tool_until(
        &mut self,
        robot: usize,
        until: Real,
    ) -> Result<Real, MotionError> {
        self.wait_task_until(robot, WatchedTask::Tool, until)
    }

    /// Runs the motion tasks until robot `robot` is at rest; returns when
    /// that happened [s] (`now` if it was not moving).
    pub(super) fn wait_for(&mut self, robot: usize, now: Real) -> Result<Real, MotionError> {
        self.wait_task(robot, WatchedTask::Motion, now)
    }

    /// Runs the motion tasks until robot `robot` is at rest or the clock
    /// reaches `until`; returns the time reached [s].
    pub(super) fn wait_for_until(
        &mut self,
        robot: usize,
        until: Real,
    ) -> Result<Real, MotionError> {
        self.wait_task_until(robot, WatchedTask::Motion, until)
    }

    /// Runs the motion tasks until no robot moves; returns when [s].
    pub(super) fn wait_all(&mut self, now: Real) -> Result<Real, MotionError> {
        let mut end = now;
        while let Some(task) = self.due(Real::INFINITY) {
            let at = self.clock_of(task).unwrap_or(now);
            self.activate_task(task)?;
            end = end.max(at);
        }
        Ok(end)
    }

    /// One activation of robot `i`'s motion task: one trajectory sample. A
    /// failing sample stops the robot where it is, and the error names the
    /// statement that started the motion.
    fn activate(&mut self, i: usize) -> Result<(), MotionError> {
        // --max-time bounds the motions as well as the program: past it the
        // run ends (the trace and report keep what was done until then)
        if self.robots[i].task.clock.is_some_and(|c| c > self.max_time) {
            return Err(MotionError::MaxTime {
                seconds: self.max_time,
            });
        }
        // a stop asked from outside: the run ends before this sample (the
        // trace keeps every sample made)
        if let Some(code) = self.stop.raised() {
            return Err(MotionError::Stopped { code });
        }
        // MODFON's step mode: a VIA chain's next segment (an operator's q
        // raises the flag)
        self.segment_wait(i)?;
        if let Some(code) = self.stop.raised() {
            return Err(MotionError::Stopped { code });
        }
        let line = self.robots[i].task.motion.as_ref().map_or(0, |m| m.line);
        self.sample(i).map_err(|e| {
            let rs = &mut self.robots[i];
            rs.task.clock = None;
            if let Some(m) = rs.task.motion.take() {
                if let Some(rec) = self.motions.get_mut(m.record) {
                    rec.end_s = m.t_prev;
                }
            }
            rs.task.pending = None;
            MotionError::InMotion {
                line,
                error: Box::new(e),
            }
        })
    }
}
