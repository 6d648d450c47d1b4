//! The VIA module (thesis ch. 3 §17): `DEPLACER r VIA e1 [mode] [AVEC …],
//! … A e [mode] [AVEC …]`. Each segment is planned at rest at its via point;
//! the next starts when r enters the via point's neighbourhood spheres and
//! is superposed on the braking of the current one ([`crate::path::Blend`]),
//! so the motion never stops there. Segments all CARTESIEN blend in
//! cartesian space; a chain with a LIBRE segment blends in joint space.
//! Where a blend would break a joint or cartesian limit, the two segments
//! around it are slowed down (C × 0.8) and the chain is planned again; a
//! mixed chain keeps the cartesian limits on its LIBRE segments too (a
//! segment past one alone is slowed alone).

use super::cartesian::path_error;
use super::joint_path::{segment_timing, JointPath, MovedFrame, PathSample};
use super::*;
use crate::math::Vec3;
use crate::path::{Blend, CartesianPath, JointBlend, JointTrack, Line};

/// How much a slowed-down blend lowers the speed of its two segments.
const SLOW_DOWN: Real = 0.8;

/// How many times a chain is slowed down before its error is reported.
const MAX_SLOW_DOWNS: usize = 20;

/// One segment of a VIA motion as the request gives it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Segment {
    pub(super) goal: Iso3,
    pub(super) cartesian: bool,
    pub(super) speed: Option<Real>,
    pub(super) duration: Option<Real>,
    /// the joints of a LIBRE segment's goal when they are known (a planned
    /// EN EVITANT path): no inverse kinematics then
    pub(super) joints: Option<JointVec>,
}

/// A VIA chain blended in joint space, as its joint path keeps it for an
/// IMMEDIAT change of speed: the moved frame, whether a CARTESIEN segment
/// makes it a path motion (the cartesian limits hold on it), and the speed
/// coefficient its joint path was timed for (the robot's C when it was
/// planned, as a cartesian chain's).
#[derive(Clone, Debug)]
pub(super) struct JointChain {
    pub(super) frame: MovedFrame,
    pub(super) cartesian: bool,
    pub(super) speed: Real,
}

/// A chain that broke a limit: the error, the time of its sample, the
/// blend windows (start of the blend, end of the braking segment) and the
/// chain's duration [s].
pub(super) type Failure = (MotionError, Real, Vec<(Real, Real)>, Real);

impl Executive {
    /// `DEPLACER r VIA … A …`.
    pub(super) fn via_move(&self, r: &PhysicalRequest) -> Result<JointPath, MotionError> {
        let segments = via_segments(r)?;
        let frame = self.moved_frame(r)?;
        self.run_chain(r.statement(), &frame, &segments)
    }

    /// The chain of `segments` from where `frame`'s robot is, slowed where
    /// a blend breaks a limit.
    pub(super) fn run_chain(
        &self,
        statement: &str,
        frame: &MovedFrame,
        segments: &[Segment],
    ) -> Result<JointPath, MotionError> {
        let mut factors = vec![1.0; segments.len()];
        let mut tries = 0;
        // what the chain at its own speeds broke, and its duration
        let mut first: Option<(String, Real)> = None;
        loop {
            let from = self.robots[frame.robot].q;
            let chain = self.plan_chain(statement, frame, &from, segments, &factors)?;
            let failure = match chain {
                Ok(mut path) => {
                    if let Some((limit, nominal)) = first {
                        let added =
                            path.planned - nominal + path.slowed.as_ref().map_or(0.0, |s| s.added);
                        path.slowed = Some(super::path_timing::Slowed { added, limit });
                    }
                    return Ok(path);
                }
                Err(failure) => failure,
            };
            let (error, t, windows, duration) = failure;
            if first.is_none() {
                let limit = super::path_timing::slowable(&error).unwrap_or_default();
                first = Some((limit, duration));
            }
            let within = windows
                .iter()
                .position(|&(from, until)| t >= from - 1e-9 && t <= until + 1e-9);
            // a cartesian limit outside the blends: the segment it is on
            // (segment j runs from the start of the blend into it to the end
            // of its own braking)
            let alone = || {
                matches!(error, MotionError::CartesianLimit { .. })
                    .then(|| {
                        (0..segments.len()).find(|&j| {
                            let from = j.checked_sub(1).map_or(0.0, |k| windows[k].0);
                            let until = windows.get(j).map_or(duration, |w| w.1);
                            t >= from - 1e-9 && t <= until + 1e-9
                        })
                    })
                    .flatten()
            };
            match (within, tries < MAX_SLOW_DOWNS) {
                (Some(k), true) => {
                    factors[k] *= SLOW_DOWN;
                    factors[k + 1] *= SLOW_DOWN;
                    tries += 1;
                }
                (None, true) => match alone() {
                    Some(j) => {
                        factors[j] *= SLOW_DOWN;
                        tries += 1;
                    }
                    None => return Err(error),
                },
                _ => return Err(error),
            }
        }
    }

    /// The chain with each segment's speed × `factors[j]` from the joints
    /// `from` at rest (at `frame`'s pose): the checked path, or the limit
    /// error with the time of its sample and the blend windows.
    pub(super) fn plan_chain(
        &self,
        statement: &str,
        frame: &MovedFrame,
        from: &JointVec,
        segments: &[Segment],
        factors: &[Real],
    ) -> Result<Result<JointPath, Failure>, MotionError> {
        let rs = &self.robots[frame.robot];
        let settings = self.path_settings(frame.robot)?;
        let limits = settings.virtual_limits();
        let via = settings.via;
        let period = self.config.trajectory_period;
        if segments.iter().all(|s| s.cartesian) {
            let (chain, windows) =
                self.cartesian_chain(statement, frame, segments, factors, &limits)?;
            // a blend that breaks a limit is slowed along its own geometry
            // (cartesian limits unscaled: each segment keeps its own C by
            // never running faster than planned)
            let duration = chain.duration();
            return Ok(
                match self.joints_within_limits_from(
                    frame,
                    from,
                    std::rc::Rc::new(chain),
                    "via",
                    1.0,
                ) {
                    Ok(mut path) => {
                        // the blends' starts on the path's own timing (a
                        // slowed path stretched evenly: where an operator
                        // waits changes no simulated time)
                        let stretch = match duration > 0.0 {
                            true => path.planned / duration,
                            false => 1.0,
                        };
                        path.segment_starts = windows.iter().map(|w| w.0 * stretch).collect();
                        Ok(path)
                    }
                    Err(e) => {
                        let t = sample_time(&e).unwrap_or(Real::NAN);
                        Err((e, t, windows, duration))
                    }
                },
            );
        }
        let timing = |s: &Segment, f: Real| -> Result<Timing, MotionError> {
            Ok(
                match segment_timing(statement, s.speed, s.duration, rs.speed)? {
                    Timing::Fastest { speed } => Timing::Fastest { speed: speed * f },
                    Timing::Duration(t) => Timing::Duration(t / f),
                },
            )
        };
        // a LIBRE segment: every segment as a joint track, blended in joint
        // space
        let mut from_pose = frame.frame;
        let mut from_q = *from;
        let mut tracks = Vec::with_capacity(segments.len());
        // the first limit a slowed cartesian segment named, and the time
        // the slowed segments added
        let mut slowed: Option<super::path_timing::Slowed> = None;
        for (j, s) in segments.iter().enumerate() {
            let tm = timing(s, factors[j])?;
            let track = if s.cartesian {
                let line = Line::plan(&from_pose, &s.goal, &limits, tm)
                    .map_err(|e| path_error(statement, e))?;
                let c = match tm {
                    Timing::Fastest { speed } => speed,
                    Timing::Duration(_) => 1.0,
                };
                let path = self.joints_within_limits_from(
                    frame,
                    &from_q,
                    std::rc::Rc::new(line),
                    "via",
                    c,
                )?;
                if let Some(s) = path.slowed.clone() {
                    slowed = Some(match slowed {
                        None => s,
                        Some(mut all) => {
                            all.added += s.added;
                            all
                        }
                    });
                }
                JointTrack {
                    period,
                    duration: path.planned,
                    start: from_q.to_vec(),
                    samples: path
                        .samples
                        .iter()
                        .map(|p| (p.q.to_vec(), p.qd.to_vec()))
                        .collect(),
                }
            } else {
                let robot_goal = s.goal * frame.robot_in_frame;
                let goal = match s.joints {
                    Some(q) => q,
                    None => rs
                        .arm
                        .solve_robot(&robot_goal, &from_q, &self.ik)
                        .map_err(|e| {
                            motion_err(
                                statement,
                                format!("via point {} is out of reach: {e}", j + 1),
                            )
                        })?,
                };
                let moves: Vec<AxisMove> = from_q
                    .iter()
                    .zip(goal.iter())
                    .map(|(&a, &b)| AxisMove::rest_to_rest(a, b))
                    .collect();
                let profile = SyncProfile::plan(
                    &moves,
                    &rs.limits,
                    &SyncOptions {
                        timing: tm,
                        period: None,
                    },
                )
                .map_err(|e| super::travel::sync_error(statement, e))?;
                let n = goal.len();
                let mut states = [State::default(); MAX_JOINTS];
                let samples = crate::path::sample_times(profile.duration(), period)
                    .into_iter()
                    .map(|t| {
                        profile.sample_into(t, &mut states[..n]);
                        (
                            states[..n].iter().map(|s| s.pos).collect(),
                            states[..n].iter().map(|s| s.vel).collect(),
                        )
                    })
                    .collect();
                JointTrack {
                    period,
                    duration: profile.duration(),
                    start: from_q.to_vec(),
                    samples,
                }
            };
            from_pose = s.goal;
            from_q = match track.samples.last() {
                Some((q, _)) => JointVec::from_slice(q).unwrap_or(from_q),
                None => from_q,
            };
            tracks.push(track);
        }
        let mut tracks = tracks.into_iter();
        let Some(first) = tracks.next() else {
            return Err(motion_err(statement, "a VIA motion with no segment"));
        };
        let mut last_end = first.duration;
        let mut blend = JointBlend::new(first);
        let mut windows = Vec::new();
        let mut last_start = 0.0;
        for (j, track) in tracks.enumerate() {
            let via_pose = segments[j].goal;
            let inside = |q: &[Real]| {
                let Some(q) = JointVec::from_slice(q) else {
                    return false;
                };
                let pose = rs.arm.robot_in_station(&q) * frame.robot_in_frame.inverse();
                let (d, a) = crate::path::pose_distance(&pose, &via_pose);
                d <= via.radius && a <= via.rot_radius
            };
            let start = blend.entry(last_start, inside);
            windows.push((start, last_end));
            let d = track.duration;
            blend.push(start, track);
            last_start = start;
            last_end = start + d;
        }
        let mut prev_qd = rs.arm.chain.zero();
        let mut prev_t = 0.0;
        let mut samples = Vec::new();
        for (t, q, qd) in blend.samples() {
            let (Some(q), Some(qd)) = (JointVec::from_slice(&q), JointVec::from_slice(&qd)) else {
                return Err(motion_err(statement, "too many joints"));
            };
            let mut qdd = qd;
            let dt = t - prev_t;
            for j in 0..q.len() {
                qdd[j] = if dt > 0.0 {
                    (qd[j] - prev_qd[j]) / dt
                } else {
                    0.0
                };
            }
            samples.push(PathSample {
                t,
                q,
                qd,
                qdd,
                cached: None,
            });
            (prev_qd, prev_t) = (qd, t);
        }
        let path = JointPath {
            kind: "via",
            period,
            samples,
            robot: frame.robot,
            planned: blend.duration(),
            braking: None,
            slowed,
            along: None,
            in_joints: Some(std::rc::Rc::new(JointChain {
                frame: frame.clone(),
                cartesian: segments.iter().any(|s| s.cartesian),
                speed: rs.speed,
            })),
            segment_starts: windows.iter().map(|w| w.0).collect(),
        };
        // a chain with a CARTESIEN segment is a path motion: it keeps the
        // cartesian limits everywhere, its joint-space blends and LIBRE
        // segments too (a chain of LIBRE segments only is free moves blended)
        let checked = self.check_joint_path(&path).and_then(|()| {
            match segments.iter().any(|s| s.cartesian) {
                true => self.check_chain_cartesian(frame, None, &path.samples),
                false => Ok(()),
            }
        });
        Ok(match checked {
            Ok(()) => Ok(path),
            Err(e) => {
                let t = sample_time(&e).unwrap_or(Real::NAN);
                Err((e, t, windows, blend.duration()))
            }
        })
    }

    /// The moved frame's twist at joints `q` moving at `qd`: the speed of
    /// its origin [mm/s] and its angular speed [rad/s] (the direct changer).
    pub(super) fn frame_twist(
        &self,
        frame: &MovedFrame,
        q: &JointVec,
        qd: &JointVec,
    ) -> (Vec3, Vec3) {
        let rs = &self.robots[frame.robot];
        let (cp, v_cp, w) = rs.arm.cp_state(q, qd);
        let origin = (cp * rs.arm.tool_in_flange * frame.robot_in_frame.inverse())
            .translation
            .vector;
        (v_cp + w.cross(&(origin - cp.translation.vector)), w)
    }

    /// The cartesian limits (the cell's, unscaled: a blend sums two
    /// segments' motions, and each CARTESIEN segment keeps its own C by its
    /// own timing) on every sample of a joint-space chain: the moved frame's
    /// speed and rotation speed from the joints' (q, q̇) through the direct
    /// changer, its accelerations as the change of those since the previous
    /// sample over its time (as the joints' are), the first sample's from
    /// `entry`'s joints and speeds (an IMMEDIAT change: the robot moving
    /// there), else from rest.
    pub(super) fn check_chain_cartesian(
        &self,
        frame: &MovedFrame,
        entry: Option<(&JointVec, &JointVec)>,
        samples: &[PathSample],
    ) -> Result<(), MotionError> {
        let limits = self.path_settings(frame.robot)?.cartesian;
        let twist = |q: &JointVec, qd: &JointVec| self.frame_twist(frame, q, qd);
        let mut prev = match entry {
            Some((q, qd)) => {
                let (v, w) = twist(q, qd);
                (0.0, v, w)
            }
            None => (0.0, Vec3::zeros(), Vec3::zeros()),
        };
        for (i, s) in samples.iter().enumerate() {
            let (v, w) = twist(&s.q, &s.qd);
            let dt = s.t - prev.0;
            if dt > 0.0 {
                let (a, alpha) = ((v - prev.1).norm() / dt, (w - prev.2).norm() / dt);
                for (what, value, limit, unit) in [
                    ("speed", v.norm(), limits.speed, "mm/s"),
                    ("acceleration", a, limits.acceleration, "mm/s²"),
                    ("rotation speed", w.norm(), limits.rot_speed, "rad/s"),
                    (
                        "rotation acceleration",
                        alpha,
                        limits.rot_acceleration,
                        "rad/s²",
                    ),
                ] {
                    if value > limit * (1.0 + super::joint_path::PATH_SLACK) {
                        return Err(MotionError::CartesianLimit {
                            at: SampleAt {
                                sample: i + 1,
                                t: s.t,
                            },
                            robot: frame.robot as u32 + 1,
                            what,
                            value,
                            limit,
                            unit,
                        });
                    }
                }
            }
            prev = (s.t, v, w);
        }
        Ok(())
    }
}

impl Executive {
    /// A chain of CARTESIEN segments from `frame`'s pose, each line under
    /// `limits` at its speed × `factors[j]`, blended in cartesian space:
    /// the chain and its blend windows (start of the blend, end of the
    /// braking segment) [s].
    pub(super) fn cartesian_chain(
        &self,
        statement: &str,
        frame: &MovedFrame,
        segments: &[Segment],
        factors: &[Real],
        limits: &crate::path::VirtualLimits,
    ) -> Result<(Blend, Vec<(Real, Real)>), MotionError> {
        let rs = &self.robots[frame.robot];
        let via = self.path_settings(frame.robot)?.via;
        let period = self.config.trajectory_period;
        let mut from = frame.frame;
        let mut chain: Option<Blend> = None;
        let mut windows = Vec::new();
        let mut last_start = 0.0;
        let mut last_end = 0.0;
        for (j, s) in segments.iter().enumerate() {
            let timing = match segment_timing(statement, s.speed, s.duration, rs.speed)? {
                Timing::Fastest { speed } => Timing::Fastest {
                    speed: speed * factors[j],
                },
                Timing::Duration(t) => Timing::Duration(t / factors[j]),
            };
            let line =
                Line::plan(&from, &s.goal, limits, timing).map_err(|e| path_error(statement, e))?;
            let d = line.duration();
            chain = Some(match chain {
                None => Blend::new(Box::new(line)),
                Some(mut b) => {
                    let start = b.entry(last_start, period, &from, via.radius, via.rot_radius);
                    windows.push((start, last_end));
                    b.push(start, Box::new(line));
                    last_start = start;
                    b
                }
            });
            last_end = last_start + d;
            from = s.goal;
        }
        let chain = chain.ok_or_else(|| motion_err(statement, "a VIA motion with no segment"))?;
        Ok((chain, windows))
    }
}

/// The time of the sample a path error is about.
fn sample_time(e: &MotionError) -> Option<Real> {
    e.at().map(|at| at.t)
}

/// The segments of a VIA motion: one per via point with its own options,
/// then the goal with the statement's (the goals are the transforms, in
/// source order).
pub(super) fn via_segments(r: &PhysicalRequest) -> Result<Vec<Segment>, MotionError> {
    let Statement::Move(MotionKind::Via { points, mode }) = &r.desc.kind else {
        return Err(not_implemented(r));
    };
    if r.transforms.len() != points.len() + 1 {
        return Err(motion_err(r.statement(), "unexpected operands"));
    }
    let cartesian = |mode: &Mode| match mode {
        Mode::Cartesian => Ok(true),
        Mode::Free => Ok(false),
        Mode::Avoiding { .. } => Err(MotionError::NotImplemented {
            what: "DEPLACER … VIA … EVITANT".into(),
        }),
    };
    let slot = |s: Option<Slot>| s.map(|s| operand(r, s)).transpose();
    let mut segments = Vec::with_capacity(points.len() + 1);
    for (p, goal) in points.iter().zip(r.transforms) {
        segments.push(Segment {
            goal: *goal,
            cartesian: cartesian(&p.mode)?,
            speed: slot(p.speed)?,
            duration: slot(p.duration)?,
            joints: None,
        });
    }
    let (speed, duration) = super::joint_path::segment_options(r)?;
    segments.push(Segment {
        goal: r.transforms[points.len()],
        cartesian: cartesian(mode)?,
        speed,
        duration,
        joints: None,
    });
    Ok(segments)
}
