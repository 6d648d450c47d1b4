//! Changes to a running motion, taken by its motion task at its next
//! activation: the stops (thesis ch. 3 §11 STOP LIBRE, §16 STOP CARTESIEN,
//! for `ARRETER` and JUSQUA), a new goal from the current state (`DEPLACER
//! IMMEDIAT`, ch. 1 §8), and a new speed coefficient (`FIXER IMMEDIAT
//! VITESSE`). Each new law starts from the current positions and
//! velocities, so the set points stay continuous and within the limits.
//! A new free move is the free-move profile from the current joint state; a
//! new path is [`transition`]'s superposition; a path's change of speed and
//! its stop along the path are [`along`]'s re-timings, and a VIA chain
//! blended in joint space changes speed along its joint path
//! ([`in_joints`]).

mod along;
mod in_joints;
mod transition;

pub(super) use transition::NewPath;

use super::joint_path::{Braking, BrakingPath, JointPath};
use super::*;
use crate::path::{sample_times, CartesianPath, PathPoint, Stop, VirtualPath};

/// The samples of `path` braked from its time `at`: (duration, points);
/// `None` when it is already at rest there.
fn stop_points<P: VirtualPath + Clone>(
    path: &P,
    at: Real,
    period: Real,
) -> Option<(Real, Vec<(Real, PathPoint)>)> {
    let stop = Stop::new(path.clone(), at).ok()?;
    let duration = stop.duration();
    if duration <= 0.0 {
        return None;
    }
    let points = sample_times(duration, period)
        .into_iter()
        .map(|t| (t, stop.sample(t)))
        .collect();
    Some((duration, points))
}

impl Executive {
    /// Applies `request` to the motion `m` of robot `robot` at time `t` [s].
    pub(super) fn take_request(
        &mut self,
        robot: usize,
        m: &mut Motion,
        request: Pending,
        t: Real,
    ) -> Result<(), MotionError> {
        let n = self.robots[robot].q.len();
        let mut states = [State::default(); MAX_JOINTS];
        m.plan
            .sample_into((t - m.origin).min(m.plan.duration()), &mut states[..n]);
        let from: Vec<AxisState> = states[..n]
            .iter()
            .map(|s| AxisState {
                pos: s.pos,
                vel: s.vel,
            })
            .collect();
        let (mut q, mut qd) = (self.robots[robot].q, self.robots[robot].q);
        for (j, s) in states[..n].iter().enumerate() {
            q[j] = s.pos;
            qd[j] = s.vel;
        }
        match request {
            Pending::Stop { line } => {
                let braking = m.plan.braking();
                // STOP CARTESIEN along a line or a circle; the free stop when
                // the path has none, or when braking along it at full
                // cartesian deceleration would break a joint limit
                // A path without its own virtual axes (re-timed, a VIA chain)
                // or whose cartesian stop a joint cannot follow is braked
                // along its path within every limit; the free stop is left
                // for what has no path (a free move, a table, a VIA chain
                // blended in joint space)
                let at = t - m.origin;
                let stop = braking
                    .and_then(|b| self.cartesian_stop(&b, at, &q, &qd))
                    .or_else(|| {
                        let along = m.plan.along()?;
                        self.stop_along(&along, at, &q, &qd).ok()
                    });
                m.plan = match stop {
                    Some(path) => Law::path_moving(path, q, qd),
                    None => Law::Profile(self.free_stop(robot, &from)?),
                };
                m.plan.end_into(&mut m.goal);
                if let Some(rec) = self.motions.get_mut(m.record) {
                    rec.stopped_by = Some(line);
                }
            }
            Pending::ReplacePath { frame, new, line } => {
                let path = self.transition(&frame, &new, &q, &qd)?;
                if let Some(slowed) = &path.slowed {
                    self.warnings.push(RunWarning {
                        file: String::new(),
                        line,
                        message: slowed.message(),
                    });
                }
                if let Some(rec) = self.motions.get_mut(m.record) {
                    rec.stopped_by = Some(line);
                    rec.end_s = t;
                }
                m.record = self.motions.len();
                m.segment = m.record as u32 + 1;
                m.line = line;
                self.motions.push(MotionRecord {
                    robot: robot as u32 + 1,
                    line,
                    kind: path.kind,
                    start_s: t,
                    planned_s: path.planned,
                    end_s: t,
                    stopped_by: None,
                });
                // a table keeps its own PERIODE: after the activation
                // under way (at the task's clock), its samples every PERIODE
                if path.period != m.period {
                    let now = self.robots[robot].task.clock.unwrap_or(t);
                    m.period = path.period;
                    m.grid0 = now - (m.k + 1) as Real * m.period;
                }
                m.plan = Law::path_moving(path, q, qd);
                m.plan.end_into(&mut m.goal);
                let rs = &mut self.robots[robot];
                rs.moves += 1;
                rs.last_start = t;
            }
            Pending::Speed { c, .. } => {
                let at = t - m.origin;
                m.plan = match (m.plan.along(), m.plan.in_joints()) {
                    // a path keeps its path: only its time law changes
                    (Some(along), _) => {
                        let path = self.speed_along(&along, at, &q, &qd, c)?;
                        Law::path_moving(path, q, qd)
                    }
                    // a chain blended in joint space keeps its joint path
                    (None, Some((path, chain))) => {
                        let path = self.speed_in_joints(&path, &chain, at, &q, &qd, c)?;
                        Law::path_moving(path, q, qd)
                    }
                    (None, None) => Law::Profile(self.slow_down(robot, &from, &m.goal, c)?),
                };
            }
            Pending::Replace {
                goal,
                timing,
                kind,
                line,
            } => {
                let speed = self.robots[robot].speed;
                let timing = timing.unwrap_or(Timing::Fastest { speed });
                let plan = self.plan_from(robot, &from, &goal, timing, "DEPLACER")?;
                if let Some(rec) = self.motions.get_mut(m.record) {
                    rec.stopped_by = Some(line);
                    rec.end_s = t;
                }
                m.record = self.motions.len();
                m.segment = m.record as u32 + 1;
                m.line = line;
                m.goal = goal;
                m.plan = Law::Profile(plan);
                m.period = self.config.trajectory_period;
                self.motions.push(MotionRecord {
                    robot: robot as u32 + 1,
                    line,
                    kind,
                    start_s: t,
                    planned_s: plan.duration(),
                    end_s: t,
                    stopped_by: None,
                });
                let rs = &mut self.robots[robot];
                rs.moves += 1;
                rs.last_start = t;
            }
        }
        m.origin = t;
        Ok(())
    }

    /// The running motion re-planned to its goal at coefficient `c`: speeds
    /// × c and accelerations × c², unless braking at a·c² from the current
    /// speeds would carry a joint past its goal; then the joints brake at
    /// their full accelerations (a programmer slowing a motion down does not
    /// expect it to overshoot).
    fn slow_down(
        &self,
        robot: usize,
        from: &[AxisState],
        goal: &JointVec,
        c: Real,
    ) -> Result<SyncProfile, MotionError> {
        let full = &self.robots[robot].limits;
        let mut limits = Vec::with_capacity(full.len());
        for l in full {
            limits.push(
                l.scaled(c)
                    .map_err(|e| motion_err("FIXER", e.to_string()))?,
            );
        }
        let overshoots = from
            .iter()
            .zip(goal.iter())
            .zip(&limits)
            .any(|((s, &g), l)| {
                let ahead = (g - s.pos) * s.vel.signum();
                s.vel != 0.0 && s.vel * s.vel / (2.0 * l.acceleration) > ahead
            });
        if overshoots {
            for (l, f) in limits.iter_mut().zip(full) {
                l.acceleration = f.acceleration;
            }
        }
        let timing = Timing::Fastest { speed: 1.0 };
        self.plan_within(robot, from, goal, &limits, timing, "FIXER")
    }

    /// The cartesian stop module (thesis ch. 3 §16): the path's two
    /// virtual axes braked at full deceleration from its time `at` [s],
    /// turned into checked joint set points from the joints (`q`, `qd`)
    /// there; `None` when that cannot be followed.
    fn cartesian_stop(
        &self,
        braking: &Braking,
        at: Real,
        q: &JointVec,
        qd: &JointVec,
    ) -> Option<JointPath> {
        let (duration, points) = match &braking.path {
            BrakingPath::Line(l) => stop_points(l, at, self.config.trajectory_period)?,
            BrakingPath::Circle(c) => stop_points(c, at, self.config.trajectory_period)?,
        };
        let mut path = self
            .joints_moving(&braking.frame, q, qd, &points, "cartesien")
            .ok()?;
        path.planned = duration;
        Some(path)
    }

    /// The free stop module: every axis brought to rest along the current
    /// joint-space direction (D_i = V_Ci / T, T the longest time any axis
    /// needs at its full deceleration).
    pub(super) fn free_stop(
        &self,
        robot: usize,
        from: &[AxisState],
    ) -> Result<SyncProfile, MotionError> {
        SyncProfile::stop(from, &self.robots[robot].limits)
            .map_err(|e| motion_err("ARRETER", e.to_string()))
    }
}
