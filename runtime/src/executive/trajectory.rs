//! Trajectory generation, servo and direct changer (thesis Fig. III.2,
//! ch. 3 §9–11): the profile sampled every trajectory period (and at its exact
//! end), each sample checked, sent to the robot's RACORD axis level, followed by
//! the servo every servo period, and turned into ROBOT(i) for the trace.

use super::*;

impl Executive {
    /// Trajectory generation, ideal servo and direct changer: samples the
    /// profile every trajectory period (and at its end), checks every sample
    /// and moves the robot. Returns the time taken [s].
    pub(super) fn execute(
        &mut self,
        m: &FreeMove,
        profile: &SyncProfile,
        line: u32,
        now: Real,
    ) -> Result<Real, ErrorKind> {
        let period = self.config.trajectory_period;
        let duration = profile.duration();
        let segment = self.motions.len() as u32 + 1;
        let robot = m.robot;
        let n = self.robots[robot].q.len();
        self.robots[robot].moves += 1;
        self.robots[robot].last_start = now;
        self.motions.push(MotionRecord {
            robot: robot as u32 + 1,
            line,
            kind: m.kind,
            start_s: now,
            planned_s: duration,
            end_s: now,
            stopped_by: None,
        });
        let mut states = [State::default(); MAX_JOINTS];
        let steps = (duration / period).ceil().max(0.0) as u64;
        let mut prev_pose = self.robots[robot]
            .arm
            .robot_in_station(&self.robots[robot].q);
        let mut t_prev = 0.0;
        let mut t_sent = 0.0;
        for k in 1..=steps {
            let t = ((k as Real) * period).min(duration);
            if !self.robots[robot].axes.is_empty() {
                self.servo_ticks(robot, profile, now, t_prev, t);
            }
            t_prev = t;
            profile.sample_into(t, &mut states[..n]);
            self.check_sample(robot, &states[..n], line)?;
            let rs = &mut self.robots[robot];
            let mut sample = AxisSample {
                position: rs.q,
                velocity: rs.q,
                period: t - t_sent,
            };
            for (j, s) in states[..n].iter().enumerate() {
                rs.q[j] = s.pos;
                sample.position[j] = s.pos;
                sample.velocity[j] = s.vel;
            }
            t_sent = t;
            if let Some(c) = self.controllers.get_mut(robot) {
                c.send_axes(&sample).map_err(|e| {
                    motion_err(
                        "DEPLACER",
                        format!(
                            "the axis level of robot {} refused a sample: {e}",
                            robot + 1
                        ),
                    )
                })?;
            }
            let rs = &mut self.robots[robot];
            let pose = rs.arm.robot_in_station(&rs.q);
            let rs = &mut self.robots[robot];
            rs.path_mm += (pose.translation.vector - prev_pose.translation.vector).norm();
            prev_pose = pose;
            if let Some(rec) = self.motions.last_mut() {
                rec.end_s = now + t;
            }
            if self.record_trace {
                self.trace.push(TraceRow {
                    t: now + t,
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
                });
            }
        }
        // the profile's end is exact: no drift from sampling
        self.robots[robot].q = m.goal;
        if let Some(rec) = self.motions.last_mut() {
            rec.end_s = now + duration;
        }
        Ok(duration)
    }

    /// The second-order servo between two trajectory samples: one step per
    /// servo period on the set points of the profile (which trajectory
    /// generation would interpolate between its samples).
    pub(super) fn servo_ticks(
        &mut self,
        robot: usize,
        profile: &SyncProfile,
        now: Real,
        from: Real,
        to: Real,
    ) {
        let dt = self.config.servo_period;
        let anticipate = self.config.anticipation;
        let rs = &mut self.robots[robot];
        let n = rs.axes.len();
        let mut set = [State::default(); MAX_JOINTS];
        let ticks = ((to - from) / dt).round().max(1.0) as u64;
        let step = (to - from) / ticks as Real;
        let _ = now;
        profile.sample_into(from, &mut set[..n]);
        for k in 1..=ticks {
            for (a, s) in rs.axes.iter_mut().zip(&set[..n]) {
                a.step(s, step, anticipate);
            }
            profile.sample_into(from + k as Real * step, &mut set[..n]);
            for (a, s) in rs.axes.iter().zip(&set[..n]) {
                rs.max_tracking_error = rs.max_tracking_error.max((s.pos - a.pos).abs());
            }
        }
    }
}
