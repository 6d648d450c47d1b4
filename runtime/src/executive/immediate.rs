//! Changes to a running motion, taken by its motion task at its next
//! activation: the free stop (thesis ch. 3 §11 STOP LIBRE, for `ARRETER`),
//! a new goal from the current state (`DEPLACER IMMEDIAT`, ch. 1 §8), and a
//! new speed coefficient (`FIXER IMMEDIAT VITESSE`). Each new law starts from
//! the current positions and velocities, so the set points stay continuous
//! and within the acceleration limits.

use super::cartesian::path_error;
use super::joint_path::{Braking, BrakingPath, JointPath, MovedFrame};
use super::*;
use crate::path::{sample_times, Blend, CartesianPath, Line, PathPoint, Stop, VirtualPath};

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
                let along = braking.and_then(|b| self.cartesian_stop(&b, t - m.origin, &q, &qd));
                m.plan = match along {
                    Some(path) => Law::path(path, q),
                    None => Law::Profile(self.free_stop(robot, &from)?),
                };
                m.plan.end_into(&mut m.goal);
                if let Some(rec) = self.motions.get_mut(m.record) {
                    rec.stopped_by = Some(line);
                }
            }
            Pending::ReplaceLine {
                frame,
                goal,
                timing,
                line,
            } => {
                let Some(braking) = m.plan.braking() else {
                    return Err(MotionError::NotImplemented {
                        what: "DEPLACER IMMEDIAT … EN CARTESIEN once the motion is no line".into(),
                    });
                };
                let path =
                    self.blend_onto(&braking, t - m.origin, &frame, &goal, timing, &q, &qd)?;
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
                    kind: "cartesien",
                    start_s: t,
                    planned_s: path.planned,
                    end_s: t,
                    stopped_by: None,
                });
                m.plan = Law::path(path, q);
                m.period = self.config.trajectory_period;
                m.plan.end_into(&mut m.goal);
                let rs = &mut self.robots[robot];
                rs.moves += 1;
                rs.last_start = t;
            }
            Pending::Speed { c } => {
                m.plan = Law::Profile(self.slow_down(robot, &from, &m.goal, c)?);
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

    /// A new line to `goal` blended with the braking of the running path
    /// from its time `at` (thesis ch. 3 §12 steps 3–8: VTD/VRD of the
    /// current motion plus VTA/VRA of the new one), from the joints
    /// (`q`, `qd`) there. The current path brakes at half its deceleration;
    /// the new line is slowed down by 0.8 up to ten times when the blend
    /// would break a limit.
    #[allow(clippy::too_many_arguments)]
    fn blend_onto(
        &self,
        braking: &Braking,
        at: Real,
        frame: &MovedFrame,
        goal: &Iso3,
        timing: Timing,
        q: &JointVec,
        qd: &JointVec,
    ) -> Result<JointPath, MotionError> {
        let limits = self.path_settings(frame.robot)?.virtual_limits();
        let period = self.config.trajectory_period;
        let mut factor = 1.0;
        let mut attempt = 0;
        loop {
            attempt += 1;
            // the current path brakes at half its full deceleration, so the
            // new line has room to speed up beside it
            let gentle = |mut l: [Limits; 2]| {
                for x in l.iter_mut() {
                    x.acceleration *= 0.5;
                }
                l
            };
            let stop: Box<dyn CartesianPath> = match &braking.path {
                BrakingPath::Line(l) => Box::new(
                    Stop::within(l.clone(), at, &gentle(l.braking_limits()))
                        .map_err(|e| path_error("DEPLACER", e))?,
                ),
                BrakingPath::Circle(c) => Box::new(
                    Stop::within(c.clone(), at, &gentle(c.braking_limits()))
                        .map_err(|e| path_error("DEPLACER", e))?,
                ),
            };
            let from = stop.sample(stop.duration()).pose;
            let tm = match timing {
                Timing::Fastest { speed } => Timing::Fastest {
                    speed: speed * factor,
                },
                Timing::Duration(d) => Timing::Duration(d / factor),
            };
            let line =
                Line::plan(&from, goal, &limits, tm).map_err(|e| path_error("DEPLACER", e))?;
            let mut chain = Blend::new(stop);
            chain.push(0.0, Box::new(line));
            let points: Vec<_> = sample_times(chain.duration(), period)
                .into_iter()
                .map(|t| (t, chain.sample(t)))
                .collect();
            match self.joints_moving(frame, q, qd, &points, "cartesien") {
                Ok(mut path) => {
                    path.planned = chain.duration();
                    return Ok(path);
                }
                Err(MotionError::CartesianLimit { .. } | MotionError::PathJointRate { .. })
                    if attempt <= 10 =>
                {
                    factor *= 0.8
                }
                Err(e) => return Err(e),
            }
        }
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
