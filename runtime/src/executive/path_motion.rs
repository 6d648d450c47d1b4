//! The motions planned as joint paths (CARTESIEN, CERCLE, VIA, SUIVANT) as
//! the motion task runs them: the request's flow options (IMMEDIAT, SANS
//! ATTENTE, JUSQUA with its FREQUENCE) are taken here (the path modules read
//! only their geometry and timing), the robot's running motion is waited
//! for, the path is planned from where the robot then is and checked whole,
//! and the motion task plays it like any other law.

use super::free_move::watch_period;
use super::immediate::NewPath;
use super::joint_path::{JointPath, PathSample};
use super::*;

/// Which path module plans a DEPLACER.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum PathKind {
    Cartesian,
    Circle,
    Table,
    Via,
    /// EN EVITANT: planned collision-free, run as a LIBRE VIA chain
    Avoiding,
}

impl Executive {
    /// `DEPLACER` of a path motion.
    pub(super) fn path_motion(
        &mut self,
        r: &PhysicalRequest,
        kind: PathKind,
    ) -> Result<Real, MotionError> {
        let d = r.desc;
        let immediate = d.immediate;
        let nowait = d.no_wait;
        let frequency = d.frequency.map(|s| operand(r, s)).transpose()?;
        let watch = watch_period(
            r.statement(),
            d.until.is_some() || !d.when.is_empty(),
            frequency,
            self.config.trajectory_period,
        )?;
        let moved = self.moved_frame(r)?;
        let robot = moved.robot;
        // a request already pending is taken by the motion task first
        let mut t = r.now;
        if immediate && self.must_wait_request(robot, &mut t)? {
            return Ok(0.0);
        }
        let moving = self.robots[robot].task.moving();
        // a line, circle, VIA chain or table onto any running motion is
        // superposed on the braking of its velocity (immediate/transition.rs)
        let blend = moving && immediate;
        let mut frame_poses = r.frame_poses.to_vec();
        if !blend {
            if moving {
                if self.must_wait(robot) {
                    return Ok(0.0);
                }
                t = self.wait_for(robot, t)?;
            }
            // the moved frame is where the robot has brought it by now
            let rs = &self.robots[robot];
            if let Some(first) = frame_poses.first_mut() {
                *first = Some(rs.arm.robot_in_station(&rs.q) * moved.robot_in_frame.inverse());
            }
        }
        let request = PhysicalRequest {
            desc: d,
            scalars: r.scalars,
            vectors: r.vectors,
            transforms: r.transforms,
            frames: r.frames,
            frame_poses: &frame_poses,
            table: r.table.clone(),
            line: r.line,
            now: t,
        };
        if blend {
            let (frame, new) = self.new_path(&request, kind)?;
            self.robots[robot].task.pending = Some(Pending::ReplacePath {
                frame,
                new,
                line: r.line,
            });
        } else {
            let path = match kind {
                PathKind::Cartesian => self.cartesian_move(&request),
                PathKind::Circle => self.circle_move(&request),
                PathKind::Table => self.follow_table(&request),
                PathKind::Via => self.via_move(&request),
                PathKind::Avoiding => self.avoid_move(&request),
            }?;
            if let Some(slowed) = &path.slowed {
                // the executive knows the line, not the file: the binary
                // names the program's file for an empty one
                self.warnings.push(RunWarning {
                    file: String::new(),
                    line: r.line,
                    message: slowed.message(),
                });
            }
            let (kind, planned) = (path.kind, path.planned);
            let law = Law::path(path, self.robots[robot].q);
            self.start(robot, kind, law, planned, r.line, t);
        }
        t = self.hand_over(robot, watch, nowait, t)?;
        Ok(t - r.now)
    }
}

impl Executive {
    /// What a `DEPLACER IMMEDIAT` of a path asks for, before it is planned.
    fn new_path(
        &self,
        r: &PhysicalRequest,
        kind: PathKind,
    ) -> Result<(super::joint_path::MovedFrame, NewPath), MotionError> {
        Ok(match kind {
            PathKind::Cartesian => {
                let (frame, goal, timing) = self.line_goal(r)?;
                (frame, NewPath::Line { goal, timing })
            }
            PathKind::Circle => {
                let (frame, spec, timing) = self.circle_goal(r)?;
                (frame, NewPath::Circle { spec, timing })
            }
            PathKind::Via => {
                let segments = super::via::via_segments(r)?;
                let new = match segments.iter().all(|s| s.cartesian) {
                    true => NewPath::Via { segments },
                    false => NewPath::JointVia { segments },
                };
                (self.moved_frame(r)?, new)
            }
            PathKind::Table => {
                let (table, shown) = self.read_table(r)?;
                (self.moved_frame(r)?, NewPath::Table { table, shown })
            }
            PathKind::Avoiding => {
                return Err(MotionError::NotImplemented {
                    what: "DEPLACER IMMEDIAT … EN EVITANT onto a running motion".into(),
                })
            }
        })
    }
}

/// What a motion task plays: a synchronised profile (free and joint moves,
/// stops, replacements) or a checked joint path.
// One law per robot, replaced in place: the profile's size costs nothing,
// and boxing it would put an allocation on every free move.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub(super) enum Law {
    Profile(SyncProfile),
    Path {
        path: std::rc::Rc<JointPath>,
        /// the joints at its start (the path's samples begin after it)
        from: JointVec,
        /// their speeds there (zero but for an IMMEDIAT change)
        from_qd: JointVec,
    },
}

impl Law {
    /// A path from the joints `from` at rest.
    pub(super) fn path(path: JointPath, from: JointVec) -> Law {
        Law::path_moving(path, from, path_zero(&from))
    }

    /// A path from the joints `from` moving at `from_qd` (an IMMEDIAT
    /// change: the set points between its start and its first sample are
    /// interpolated from the speeds the robot has).
    pub(super) fn path_moving(path: JointPath, from: JointVec, from_qd: JointVec) -> Law {
        Law::Path {
            path: std::rc::Rc::new(path),
            from,
            from_qd,
        }
    }

    /// The cartesian path a path law follows (to re-time it).
    pub(super) fn along(&self) -> Option<std::rc::Rc<super::joint_path::Along>> {
        match self {
            Law::Path { path, .. } => path.along.clone(),
            Law::Profile(_) => None,
        }
    }

    /// A VIA chain blended in joint space, with what re-times it.
    #[allow(clippy::type_complexity)]
    pub(super) fn in_joints(
        &self,
    ) -> Option<(std::rc::Rc<JointPath>, std::rc::Rc<super::via::JointChain>)> {
        match self {
            Law::Path { path, .. } => Some((path.clone(), path.in_joints.clone()?)),
            Law::Profile(_) => None,
        }
    }

    /// [s]
    pub(super) fn duration(&self) -> Real {
        match self {
            Law::Profile(p) => p.duration(),
            Law::Path { path, .. } => path.samples.last().map_or(0.0, |s| s.t),
        }
    }

    /// Its own sampling period, if it has one [s] (a table's PERIODE).
    pub(super) fn period(&self) -> Option<Real> {
        match self {
            Law::Profile(_) => None,
            Law::Path { path, .. } => Some(path.period),
        }
    }

    /// The geometry a stop or a blend brakes along (a line or a circle).
    pub(super) fn braking(&self) -> Option<std::rc::Rc<super::joint_path::Braking>> {
        match self {
            Law::Path { path, .. } => path.braking.clone(),
            Law::Profile(_) => None,
        }
    }

    /// A path's report kind (`cartesien`, `cercle`, `via`, `suivant`).
    pub(super) fn path_kind(&self) -> Option<&'static str> {
        match self {
            Law::Path { path, .. } => Some(path.kind),
            Law::Profile(_) => None,
        }
    }

    pub(super) fn is_path(&self) -> bool {
        matches!(self, Law::Path { .. })
    }

    /// The state of every axis at `t` [s] from the law's start: a path's
    /// own samples at their times, linear in between (the servo's
    /// interpolation of trajectory generation's set points).
    pub(super) fn sample_into(&self, t: Real, out: &mut [State]) {
        self.sample_into_at(t, out, usize::MAX);
    }

    /// [`Law::sample_into`], and which of a path's samples it gave exactly
    /// (`t` one of its samples' own times: what planning kept of it, its
    /// `cached`, is what playing it computes). `hint`: the index of the
    /// sample `t` most likely falls on (the motion task's count of samples
    /// played), tried before the binary search.
    pub(super) fn sample_into_at(&self, t: Real, out: &mut [State], hint: usize) -> Option<usize> {
        match self {
            Law::Profile(p) => {
                p.sample_into(t, out);
                None
            }
            Law::Path {
                path,
                from,
                from_qd,
            } => {
                let s = &path.samples;
                let eps = 1e-9 * path.period;
                let before = |x: &PathSample| x.t < t - eps;
                // the samples' times increase: `hint` is the partition
                // point exactly when the sample before it is before `t` and
                // it is not
                let hinted =
                    hint < s.len() && !before(&s[hint]) && (hint == 0 || before(&s[hint - 1]));
                let i = match hinted {
                    true => hint,
                    false => s.partition_point(before),
                };
                let Some(b) = s.get(i) else {
                    if let Some(last) = s.last() {
                        for (j, o) in out.iter_mut().enumerate() {
                            *o = State {
                                pos: last.q[j],
                                vel: 0.0,
                                acc: 0.0,
                            };
                        }
                    }
                    return None;
                };
                if (b.t - t).abs() <= eps {
                    let (q, qd, qdd) = (&b.q[..out.len()], &b.qd[..out.len()], &b.qdd[..out.len()]);
                    for (j, o) in out.iter_mut().enumerate() {
                        *o = State {
                            pos: q[j],
                            vel: qd[j],
                            acc: qdd[j],
                        };
                    }
                    return Some(i);
                }
                let (ta, qa, va) = match i.checked_sub(1).map(|k| &s[k]) {
                    Some(a) => (a.t, &a.q, &a.qd),
                    None => (0.0, from, from_qd),
                };
                let u = ((t - ta) / (b.t - ta)).clamp(0.0, 1.0);
                for (j, o) in out.iter_mut().enumerate() {
                    *o = State {
                        pos: qa[j] + u * (b.q[j] - qa[j]),
                        vel: va[j] + u * (b.qd[j] - va[j]),
                        acc: b.qdd[j],
                    };
                }
                None
            }
        }
    }

    /// A path law's joint path (a handle: it outlives a borrow of the law).
    pub(super) fn joint_path(&self) -> Option<std::rc::Rc<JointPath>> {
        match self {
            Law::Path { path, .. } => Some(path.clone()),
            Law::Profile(_) => None,
        }
    }

    /// The joints at its end.
    pub(super) fn end_into(&self, q: &mut JointVec) {
        match self {
            Law::Profile(p) => {
                for (j, law) in p.profiles().iter().enumerate() {
                    q[j] = law.end().pos;
                }
            }
            Law::Path { path, .. } => {
                if let Some(last) = path.samples.last() {
                    *q = last.q;
                }
            }
        }
    }
}

/// Zero joint speeds shaped like `q`.
fn path_zero(q: &JointVec) -> JointVec {
    let mut z = *q;
    z.as_mut_slice().fill(0.0);
    z
}

#[cfg(test)]
mod tests {
    use super::super::joint_path::PathSample;
    use super::*;

    /// A path law entered moving interpolates from the robot's own speeds
    /// up to its first sample: no servo tick sees them drop to zero.
    #[test]
    fn a_path_entered_moving_starts_from_the_robots_speeds() {
        let v = |x: &[Real]| JointVec::from_slice(x).unwrap();
        let path = JointPath {
            kind: "cartesien",
            period: 0.02,
            samples: vec![PathSample {
                t: 0.02,
                q: v(&[0.021, 0.0]),
                qd: v(&[1.1, 0.0]),
                qdd: v(&[5.0, 0.0]),
                cached: None,
            }],
            robot: 0,
            planned: 0.02,
            braking: None,
            slowed: None,
            along: None,
            in_joints: None,
            segment_starts: Vec::new(),
        };
        let law = Law::path_moving(path.clone(), v(&[0.0, 0.0]), v(&[1.0, 0.0]));
        let mut out = [State::default(); 2];
        let mut prev = 1.0;
        // servo ticks of 1 ms: each speed change is a·T_servo
        for k in 0..=20 {
            law.sample_into(k as Real * 0.001, &mut out);
            assert!((out[0].vel - prev).abs() <= 5.0 * 0.001 + 1e-12, "{k}");
            prev = out[0].vel;
        }
        assert!((prev - 1.1).abs() < 1e-12);
        // at rest, the same path starts from zero speeds
        let rest = Law::path(path, v(&[0.0, 0.0]));
        rest.sample_into(0.001, &mut out);
        assert!((out[0].vel - 1.1 * 0.05).abs() < 1e-12);
    }
}
