//! Trajectory generation, servo and direct changer (thesis Fig. III.2,
//! ch. 3 §9–11): one activation of a motion task samples its profile at the
//! next trajectory period (or at its exact end), checks the sample, sends it
//! to the robot's RACORD axis level, runs the servo every servo period in
//! between, and turns the joints into ROBOT(i) for the trace.

use super::*;

impl Executive {
    /// Starts a motion on an idle robot at `now` [s]: its task's clock is set
    /// to the first sampling period (a motion of no length ends at once).
    pub(super) fn start(
        &mut self,
        robot: usize,
        kind: &'static str,
        plan: Law,
        planned_s: Real,
        line: u32,
        now: Real,
    ) {
        let segment = self.motions.len() as u32 + 1;
        let record = self.motions.len();
        let duration = plan.duration();
        self.motions.push(MotionRecord {
            robot: robot as u32 + 1,
            line,
            kind,
            start_s: now,
            planned_s,
            end_s: now,
            stopped_by: None,
        });
        let period = plan.period().unwrap_or(self.config.trajectory_period);
        let rs = &mut self.robots[robot];
        rs.moves += 1;
        rs.last_start = now;
        let mut goal = rs.q;
        plan.end_into(&mut goal);
        if duration <= 0.0 {
            rs.q = goal;
            return;
        }
        let prev_pose = rs.arm.robot_in_station(&rs.q);
        rs.task.motion = Some(Motion {
            plan,
            period,
            origin: now,
            goal,
            grid0: now,
            k: 0,
            t_prev: now,
            line,
            segment,
            record,
            prev_pose,
        });
        rs.task.clock = Some(next_tick(now, 0, period, now + duration));
    }

    /// One activation of robot `robot`'s motion task at its clock.
    // The motion stays in its task while the sample is made (it is ~1 kB:
    // taking it out and putting it back were two copies a sample); only a
    // pending request, which replaces the law, takes it out.
    pub(super) fn sample(&mut self, robot: usize) -> Result<(), MotionError> {
        let n = self.robots[robot].q.len();
        let Some(t) = self.robots[robot].task.clock else {
            return Ok(());
        };
        if self.robots[robot].task.motion.is_none() {
            self.robots[robot].task.clock = None;
            return Ok(());
        }
        // a request that came since the last sample takes effect from it:
        // the set points after it follow the new law
        if let Some(p) = self.robots[robot].task.pending.take() {
            let Some(mut m) = self.robots[robot].task.motion.take() else {
                unreachable!("checked above");
            };
            let since = m.t_prev;
            let asked_at = p.line();
            let taken = self.take_request(robot, &mut m, p, since);
            self.robots[robot].task.motion = Some(m);
            if let Err(e) = taken {
                // the statement that asked for the change is the one to blame
                return Err(MotionError::InMotion {
                    line: asked_at,
                    error: Box::new(e),
                });
            }
        }
        let (servo_period, anticipate) = (self.config.servo_period, self.config.anticipation);
        let rs = &mut self.robots[robot];
        let Some(m) = rs.task.motion.as_ref() else {
            unreachable!("checked above");
        };
        if !rs.axes.is_empty() {
            servo_ticks(
                &m.plan,
                &mut rs.axes,
                &mut rs.max_tracking_error,
                (m.t_prev - m.origin, t - m.origin),
                (servo_period, anticipate),
            );
        }
        let duration = m.plan.duration();
        let end = m.origin + duration;
        let finished = t >= end;
        let tp = if finished { duration } else { t - m.origin };
        let mut states = [State::default(); MAX_JOINTS];
        // a checked path sample played at its own time: its pose and
        // torques as planning computed them (borrowed through the path's
        // own handle, which the task's `&mut self` calls leave alone)
        let exact = m.plan.sample_into_at(tp, &mut states[..n], m.k as usize);
        let path = exact.and_then(|_| m.plan.joint_path());
        let cached = match (exact, &path) {
            (Some(i), Some(p)) => p.samples[i].cached.as_ref(),
            _ => None,
        };
        let (t_prev, line, record) = (m.t_prev, m.line, m.record);
        self.check_sample(robot, &states[..n], cached.and_then(|c| c.tau))?;
        let mut q_new = [0.0; MAX_JOINTS];
        for (q, s) in q_new.iter_mut().zip(&states[..n]) {
            *q = s.pos;
        }
        let bodies = cached.map(|c| &c.bodies);
        if let Err((e, at)) = self.collide(robot, &q_new[..n], bodies, (t_prev, t), line, record) {
            // the robot stops where the contact begins
            if let Some(m) = self.robots[robot].task.motion.as_mut() {
                m.t_prev = at;
            }
            return Err(e);
        }
        let rs = &mut self.robots[robot];
        for (q, s) in rs.q.iter_mut().zip(&states[..n]) {
            *q = s.pos;
        }
        let mut sample = AxisSample {
            position: rs.q,
            velocity: rs.q,
            period: t - t_prev,
        };
        for (v, s) in sample.velocity.iter_mut().zip(&states[..n]) {
            *v = s.vel;
        }
        if let Some(c) = self.controllers.get_mut(robot) {
            if let Err(e) = c.send_axes(&sample) {
                return Err(motion_err(
                    "DEPLACER",
                    format!(
                        "the axis level of robot {} refused a sample: {e}",
                        robot + 1
                    ),
                ));
            }
        }
        let rs = &mut self.robots[robot];
        let pose = match cached {
            Some(c) => c.pose,
            None => rs.arm.robot_in_station(&rs.q),
        };
        let Some(m) = rs.task.motion.as_mut() else {
            unreachable!("checked above");
        };
        rs.path_mm += (pose.translation.vector - m.prev_pose.translation.vector).norm();
        m.prev_pose = pose;
        m.t_prev = t;
        m.k += 1;
        let (segment, grid0, k, period) = (m.segment, m.grid0, m.k, m.period);
        if let Some(rec) = self.motions.get_mut(record) {
            rec.end_s = t;
        }
        if self.record_trace || self.trace_sink.is_some() {
            let rs = &self.robots[robot];
            let row = TraceRow {
                t,
                robot: robot as u32 + 1,
                line,
                segment,
                q: match rs.axes.is_empty() {
                    true => states[..n].iter().map(|s| s.pos).collect(),
                    false => rs.axes.iter().map(|a| a.pos).collect(),
                },
                qd: match rs.axes.is_empty() {
                    true => states[..n].iter().map(|s| s.vel).collect(),
                    false => rs.axes.iter().map(|a| a.vel).collect(),
                },
                pose: trsf_params(&pose),
                opening: rs.tool.opening,
            };
            self.robots[robot].traced_qd.clone_from(&row.qd);
            if let Some(sink) = &mut self.trace_sink {
                sink.row(&row);
            }
            if self.record_trace {
                self.trace.push(row);
            }
        }
        let rs = &mut self.robots[robot];
        if finished {
            // the law's end is exact: no drift from sampling
            if let Some(m) = rs.task.motion.take() {
                m.plan.end_into(&mut rs.q);
            }
            rs.task.clock = None;
            rs.task.pending = None;
        } else {
            rs.task.clock = Some(next_tick(grid0, k, period, end));
        }
        Ok(())
    }
}

/// The second-order servo between two trajectory samples: one step per
/// servo period (`dt` [s], `anticipate`: the set points' accelerations fed
/// forward) on the set points of the profile (which trajectory generation
/// would interpolate between its samples); `from` and `to` are plan-local
/// times [s]; `worst` is the largest tracking error so far.
fn servo_ticks(
    profile: &Law,
    axes: &mut [SecondOrderAxis],
    worst: &mut Real,
    (from, to): (Real, Real),
    (dt, anticipate): (Real, bool),
) {
    let n = axes.len();
    let mut set = [State::default(); MAX_JOINTS];
    let ticks = ((to - from) / dt).round().max(1.0) as u64;
    let step = (to - from) / ticks as Real;
    profile.sample_into(from, &mut set[..n]);
    for k in 1..=ticks {
        for (a, s) in axes.iter_mut().zip(&set[..n]) {
            a.step(s, step, anticipate);
        }
        profile.sample_into(from + k as Real * step, &mut set[..n]);
        for (a, s) in axes.iter().zip(&set[..n]) {
            *worst = worst.max((s.pos - a.pos).abs());
        }
    }
}

/// The time of sample `k + 1` on the grid from `grid0` [s], or the motion's
/// `end` if that comes first (the last sample is at the exact end).
fn next_tick(grid0: Real, k: u64, period: Real, end: Real) -> Real {
    let t = grid0 + (k + 1) as Real * period;
    // a grid time that rounding puts a hair before the end is the end
    if t >= end - 1e-9 * period {
        end
    } else {
        t
    }
}
