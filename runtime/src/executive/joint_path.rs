//! The hand-over between the cartesian modules and the motion task: a
//! motion already turned into joint samples (inverse changer n°2, thesis
//! ch. 3 §14) and checked against every limit before the robot moves; the
//! motion task plays it (executive/path_motion.rs, `Law::Path`).

use super::*;
use crate::cell::Via;
use crate::math::PI;
use crate::path::{sample_times, CartesianPath, VirtualLimits};
use crate::robot::CartesianLimits;

/// Relative slack of the cartesian limits on planned paths (rounding).
pub(super) const PATH_SLACK: Real = 1e-6;

/// Relative slack of a table's accelerations, which are velocity changes
/// over one period (lmtraj.md §3 allows the same 1 %).
pub(super) const TABLE_SLACK: Real = 0.01;

/// A motion as joint set points, every period (and at the exact end).
#[derive(Clone, Debug)]
pub struct JointPath {
    /// the report's motion kind: `cartesien`, `cercle`, `via`, `suivant`
    pub kind: &'static str,
    /// [s]
    pub period: Real,
    /// samples 1…n (the start state is the robot's own); the last at the
    /// exact end, at rest
    pub samples: Vec<PathSample>,
    /// the robot it moves (0-based)
    pub robot: usize,
    /// the duration the profiles planned [s]
    pub planned: Real,
    /// what STOP CARTESIEN brakes along, for a line or a circle on its
    /// own timing
    pub(super) braking: Option<std::rc::Rc<Braking>>,
    /// why and by how much it runs slower than its own profile (lm.md §8)
    pub slowed: Option<super::path_timing::Slowed>,
    /// the moved frame's path on the samples' own time, which an IMMEDIAT
    /// change of speed or a stop re-times (none for a table, or a VIA chain
    /// blended in joint space)
    pub(super) along: Option<std::rc::Rc<Along>>,
    /// a VIA chain blended in joint space (a LIBRE segment): what an
    /// IMMEDIAT change of speed re-times its joint path with
    /// (immediate/in_joints.rs)
    pub(super) in_joints: Option<std::rc::Rc<super::via::JointChain>>,
    /// the times (path-local) at which the segments after the first of a
    /// VIA chain begin (the blends into them): MODFON's step mode waits
    /// there (each segment a physical action, thesis ch. 2 §4.3); empty
    /// for a motion of one segment
    pub(super) segment_starts: Vec<Real>,
}

/// The cartesian path a joint path follows, in the joint path's time.
pub(super) struct Along {
    pub(super) path: std::rc::Rc<dyn CartesianPath>,
    pub(super) frame: MovedFrame,
    /// the speed coefficient C it was planned with (1 for AVEC DUREE)
    pub(super) speed: Real,
}

impl std::fmt::Debug for Along {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Along")
            .field("duration", &self.path.duration())
            .field("frame", &self.frame)
            .field("speed", &self.speed)
            .finish()
    }
}

/// A line's or circle's geometry and the moved frame, kept with its joint
/// path so that a stop (ARRETER, JUSQUA) brakes along the path itself.
#[derive(Clone, Debug)]
pub(super) struct Braking {
    pub(super) path: BrakingPath,
    pub(super) frame: MovedFrame,
}

#[derive(Clone, Debug)]
pub(super) enum BrakingPath {
    Line(crate::path::Line),
    Circle(crate::path::Circle),
}

/// One joint set point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSample {
    /// from the motion's start [s]
    pub t: Real,
    /// [rad | mm]
    pub q: JointVec,
    /// [rad/s | mm/s]
    pub qd: JointVec,
    /// the velocity change since the previous sample over its time
    /// [rad/s² | mm/s²]
    pub qdd: JointVec,
    /// what planning computed at this sample and the motion task would
    /// compute again when it plays it: ROBOT(i) in STATION at `q` (from the
    /// IK's own FK pass) and the RNEA torques of (q, q̇, q̈) (from the
    /// path's check); `None` where not computed
    pub cached: Option<SampleCache>,
}

/// The chain's body frames in its base frame, base first.
pub type Bodies = [Iso3; MAX_JOINTS + 1];

/// ROBOT(i) and the joint torques of a path sample, kept from planning so
/// that playing the sample computes neither again (bit for bit the values
/// the motion task would compute: the same functions of the same inputs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleCache {
    /// ROBOT(i) in STATION
    pub pose: Iso3,
    /// the chain's body frames in its base frame, base first (for the
    /// collision world)
    pub bodies: Bodies,
    /// [N·mm | N]; `None` until the path is checked
    pub tau: Option<JointVec>,
}

/// What the cartesian modules need of each robot of the cell.
#[derive(Clone, Debug, Default)]
pub struct PathSettings {
    pub robots: Vec<RobotPathSettings>,
}

/// Cartesian limits and VIA neighbourhood of one robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotPathSettings {
    pub cartesian: CartesianLimits,
    pub via: Via,
}

impl PathSettings {
    /// The cell's cartesian limits and VIA radii, robot by robot.
    pub fn for_cell(cell: &Cell) -> PathSettings {
        PathSettings {
            robots: cell
                .robots
                .iter()
                .map(|r| RobotPathSettings {
                    cartesian: r.cartesian,
                    via: r.via,
                })
                .collect(),
        }
    }
}

impl RobotPathSettings {
    /// The two virtual axes' limits.
    pub fn virtual_limits(&self) -> VirtualLimits {
        let c = &self.cartesian;
        VirtualLimits {
            translation: Limits {
                velocity: c.speed,
                acceleration: c.acceleration,
            },
            rotation: Limits {
                velocity: c.rot_speed,
                acceleration: c.rot_acceleration,
            },
        }
    }
}

/// The moved frame of a request: the robot that carries it, where it is and
/// where ROBOT(i) is relative to it.
#[derive(Clone, Debug)]
pub(super) struct MovedFrame {
    pub(super) robot: usize,
    /// r in STATION now
    pub(super) frame: Iso3,
    /// ROBOT(i) in r's frame (rigidly carried)
    pub(super) robot_in_frame: Iso3,
}

/// The options of one segment.
pub(super) fn segment_timing(
    statement: &str,
    speed: Option<Real>,
    duration: Option<Real>,
    c: Real,
) -> Result<Timing, MotionError> {
    match (speed, duration) {
        (Some(_), Some(_)) => Err(motion_err(
            statement,
            "AVEC VITESSE and AVEC DUREE together",
        )),
        (Some(c), None) if !(c > 0.0 && c <= 1.0) => Err(motion_err(
            statement,
            format!("VITESSE {c} is not in (0, 1]"),
        )),
        (Some(c), None) => Ok(Timing::Fastest { speed: c }),
        (None, Some(t)) if !(t.is_finite() && t >= 0.0) => Err(motion_err(
            statement,
            format!("DUREE {t} is not a duration"),
        )),
        (None, Some(t)) => Ok(Timing::Duration(t)),
        (None, None) => Ok(Timing::Fastest { speed: c }),
    }
}

/// A path motion's own `AVEC VITESSE` and `AVEC DUREE` (of its last
/// segment, for VIA).
pub(super) fn segment_options(
    r: &PhysicalRequest,
) -> Result<(Option<Real>, Option<Real>), MotionError> {
    let speed = r.desc.speed.map(|s| operand(r, s)).transpose()?;
    let duration = r.desc.duration.map(|s| operand(r, s)).transpose()?;
    Ok((speed, duration))
}

impl Executive {
    /// The moved frame of `r` (its first frame operand).
    pub(super) fn moved_frame(&self, r: &PhysicalRequest) -> Result<MovedFrame, MotionError> {
        let Some(robot) = r.frames.first().copied().flatten() else {
            return Err(motion_err(
                r.statement(),
                "the frame is not carried by a robot (LIER it to ROBOT first)",
            ));
        };
        let rs = (robot as usize)
            .checked_sub(1)
            .and_then(|i| self.robots.get(i))
            .ok_or_else(|| motion_err(r.statement(), "the cell has no such robot"))?;
        let robot = robot as usize - 1;
        let robot_now = rs.arm.robot_in_station(&rs.q);
        let frame = r
            .frame_poses
            .first()
            .copied()
            .flatten()
            .unwrap_or(robot_now);
        Ok(MovedFrame {
            robot,
            frame,
            robot_in_frame: frame.inverse() * robot_now,
        })
    }

    /// The cartesian settings of robot `robot` (0-based).
    pub(super) fn path_settings(&self, robot: usize) -> Result<RobotPathSettings, MotionError> {
        self.paths.robots.get(robot).copied().ok_or_else(|| {
            motion_err(
                "DEPLACER",
                format!("robot {} has no cartesian limits in the cell", robot + 1),
            )
        })
    }

    /// Inverse changer n°2 along a cartesian path of the moved frame from
    /// the joints `from` (at rest): every
    /// period (and at the end) the joints nearest the previous ones in the
    /// robot's configuration, and their speeds from the frame's twist; the
    /// cartesian limits (within the relative `cartesian_slack`, none: not
    /// checked) and singularities checked on every sample first.
    pub(super) fn joints_along_from(
        &self,
        frame: &MovedFrame,
        from: &JointVec,
        path: &dyn CartesianPath,
        kind: &'static str,
        cartesian_slack: Option<Real>,
    ) -> Result<JointPath, MotionError> {
        let period = self.config.trajectory_period;
        let times = sample_times(path.duration(), period);
        let points: Vec<_> = times.iter().map(|&t| (t, path.sample(t))).collect();
        let mut out = self.joints_from(frame, from, &points, kind, cartesian_slack)?;
        out.planned = path.duration();
        Ok(out)
    }

    /// [`joints_along_from`](Self::joints_along_from) for given (t, point) samples.
    pub(super) fn joints_for(
        &self,
        frame: &MovedFrame,
        points: &[(Real, crate::path::PathPoint)],
        kind: &'static str,
        cartesian_slack: Option<Real>,
    ) -> Result<JointPath, MotionError> {
        let from = self.robots[frame.robot].q;
        self.joints_from(frame, &from, points, kind, cartesian_slack)
    }

    /// [`joints_from`](Self::joints_from) from joints that move at `from_qd`
    /// (a path braked while it runs).
    pub(super) fn joints_moving(
        &self,
        frame: &MovedFrame,
        from: &JointVec,
        from_qd: &JointVec,
        points: &[(Real, crate::path::PathPoint)],
        kind: &'static str,
    ) -> Result<JointPath, MotionError> {
        self.joints_track(frame, from, from_qd, points, kind, Some(PATH_SLACK))
    }

    /// [`joints_moving`](Self::joints_moving) with the cartesian limits'
    /// relative slack `cartesian_slack` (a table's: `TABLE_SLACK`).
    pub(super) fn joints_moving_within(
        &self,
        frame: &MovedFrame,
        (from, from_qd): (&JointVec, &JointVec),
        points: &[(Real, crate::path::PathPoint)],
        kind: &'static str,
        cartesian_slack: Real,
    ) -> Result<JointPath, MotionError> {
        self.joints_track(frame, from, from_qd, points, kind, Some(cartesian_slack))
    }

    /// [`joints_for`](Self::joints_for) from the joints `from` (at rest)
    /// rather than the robot's own.
    pub(super) fn joints_from(
        &self,
        frame: &MovedFrame,
        from: &JointVec,
        points: &[(Real, crate::path::PathPoint)],
        kind: &'static str,
        cartesian_slack: Option<Real>,
    ) -> Result<JointPath, MotionError> {
        let zero = self.robots[frame.robot].arm.chain.zero();
        self.joints_track(frame, from, &zero, points, kind, cartesian_slack)
    }

    fn joints_track(
        &self,
        frame: &MovedFrame,
        from: &JointVec,
        from_qd: &JointVec,
        points: &[(Real, crate::path::PathPoint)],
        kind: &'static str,
        cartesian_slack: Option<Real>,
    ) -> Result<JointPath, MotionError> {
        let robot = frame.robot;
        let rs = &self.robots[robot];
        let rid = robot as u32 + 1;
        let limits = self.path_settings(robot)?.cartesian;
        let wanted = rs.arm.ik.configuration_of(&rs.arm.chain, from);
        // what is the same on every sample, once: the cartesian limits with
        // their slack (the same products as on each sample before) and each
        // joint's widest step (1.5 × its speed limit, per second)
        let cartesian = [
            ("speed", limits.speed, "mm/s"),
            ("acceleration", limits.acceleration, "mm/s²"),
            ("rotation speed", limits.rot_speed, "rad/s"),
            ("rotation acceleration", limits.rot_acceleration, "rad/s²"),
        ];
        let caps =
            cartesian_slack.map(|slack| cartesian.map(|(_, limit, _)| limit * (1.0 + slack)));
        let mut widest = [0.0; MAX_JOINTS];
        for (w, l) in widest.iter_mut().zip(&rs.limits) {
            *w = 1.5 * l.velocity;
        }
        // the RNEA of each sample here, from the IK's own joint transforms
        // (the same torques as the path check's, without the trigonometry)
        let gravity = rs.arm.gravity_in_base();
        let mut ws = DynamicsWorkspace::default();
        let mut joints = [Iso3::identity(); MAX_JOINTS];
        let mut prev_q = *from;
        let mut prev_qd = *from_qd;
        let mut prev_t = 0.0;
        let mut samples = Vec::with_capacity(points.len());
        // one sample's pose and body frames, filled by the inverse changer
        // in place (the 0.5 kB of frames are copied once into the sample)
        let mut cache = SampleCache {
            pose: Iso3::identity(),
            bodies: [Iso3::identity(); MAX_JOINTS + 1],
            tau: None,
        };
        let last = points.len();
        for (i, (t, p)) in points.iter().enumerate() {
            let (sample, t) = (i + 1, *t);
            if let Some(caps) = &caps {
                let values = [p.v.norm(), p.a.norm(), p.w.norm(), p.alpha.norm()];
                for (k, (&value, &cap)) in values.iter().zip(caps).enumerate() {
                    if value > cap {
                        let (what, limit, unit) = cartesian[k];
                        return Err(MotionError::CartesianLimit {
                            at: SampleAt { sample, t },
                            robot: rid,
                            what,
                            value,
                            limit,
                            unit,
                        });
                    }
                }
            }
            let rest = i + 1 == last && p.v.norm() == 0.0 && p.w.norm() == 0.0;
            let (q, qd) = self.solve_point_posed(
                frame,
                p,
                &prev_q,
                wanted,
                (sample, t),
                rest,
                Some((&mut cache, &mut joints)),
            )?;
            let dt = t - prev_t;
            let mut qdd = qd;
            // every slice cut to the joints once: no bound check per joint
            let n = q.len();
            let (now, speeds, before, speeds_before) =
                (&q[..n], &qd[..n], &prev_q[..n], &prev_qd[..n]);
            let (rates, widest) = (&mut qdd[..n], &widest[..n]);
            for j in 0..n {
                rates[j] = if dt > 0.0 {
                    (speeds[j] - speeds_before[j]) / dt
                } else {
                    0.0
                };
                // a step no speed within the limits makes: the arm changed
                // branch (a singularity on the way)
                let step = (now[j] - before[j]).abs();
                let most = widest[j] * dt + 1e-9;
                if step > most {
                    return Err(MotionError::LeavesWorkspace {
                        at: SampleAt { sample, t },
                        robot: rid,
                        joint: rs.joint_ref(rid, j),
                        jump: step,
                    });
                }
            }
            cache.tau = Some(rs.arm.chain.inverse_dynamics_of(
                &joints[..q.len()],
                &qd,
                &qdd,
                &gravity,
                &mut ws,
            ));
            samples.push(PathSample {
                t,
                q,
                qd,
                qdd,
                cached: Some(cache),
            });
            (prev_q, prev_qd, prev_t) = (q, qd, t);
        }
        let mut path = JointPath {
            kind,
            period: self.config.trajectory_period,
            samples,
            robot,
            planned: points.last().map_or(0.0, |p| p.0),
            braking: None,
            slowed: None,
            along: None,
            in_joints: None,
            segment_starts: Vec::new(),
        };
        self.check_joint_path_keeping(&mut path)?;
        Ok(path)
    }

    /// One point of the inverse changer n°2: the joints nearest `prev_q`
    /// in the configuration `wanted`, and their speeds from the frame's
    /// twist (zero when `rest`).
    pub(super) fn solve_point(
        &self,
        frame: &MovedFrame,
        p: &crate::path::PathPoint,
        prev_q: &JointVec,
        wanted: Option<crate::robot::ik::Configuration>,
        at: (usize, Real),
        rest: bool,
    ) -> Result<(JointVec, JointVec), MotionError> {
        self.solve_point_posed(frame, p, prev_q, wanted, at, rest, None)
    }

    /// [`solve_point`](Self::solve_point), with ROBOT(i) in STATION and the
    /// chain's body frames at the joints found written into `posed` (from
    /// the IK's own FK pass: one pass over the joints gives the pose that
    /// checks the answer, the Jacobian of the singularity measure and of
    /// the joint speeds, the sample's pose and the bodies the collision
    /// world places), and each body's frame in its parent's at the joints
    /// found (for the sample's RNEA); the cache's `tau` is left as it is.
    // The frames are written where the caller keeps them and the IK's
    // answer is borrowed, not moved: each move of its ~1 kB was a copy.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn solve_point_posed(
        &self,
        frame: &MovedFrame,
        p: &crate::path::PathPoint,
        prev_q: &JointVec,
        wanted: Option<crate::robot::ik::Configuration>,
        (sample, t): (usize, Real),
        rest: bool,
        posed: Option<(&mut SampleCache, &mut [Iso3; MAX_JOINTS])>,
    ) -> Result<(JointVec, JointVec), MotionError> {
        let robot = frame.robot;
        let rs = &self.robots[robot];
        let rid = robot as u32 + 1;
        let base_inv = rs.arm.base_in_station.inverse();
        let robot_pose = p.pose * frame.robot_in_frame;
        let cp = rs.arm.cp_for_robot(&robot_pose);
        let target = base_inv * cp;
        let mut tracked = crate::robot::ik::Tracked::default();
        rs.arm
            .ik
            .solve_tracking_into(
                &rs.arm.chain,
                &target,
                prev_q,
                wanted,
                &self.ik,
                &mut tracked,
            )
            .map_err(|e| self.ik_failure(robot, &target, prev_q, wanted, e, (sample, t)))?;
        let mut q = tracked.q;
        // The IK keeps revolute joints within their limits by whole
        // turns: a joint that would pass its limit comes back 2π away.
        // Turned back next to the previous joints, it names the limit.
        for j in 0..q.len() {
            // round(x) is 0 exactly when |x| < 0.5: most samples need no
            // rounding at all
            let x = (prev_q[j] - q[j]) / (2.0 * PI);
            if x.abs() < 0.5 {
                continue;
            }
            let lim = &rs.arm.chain.joints[j].limits;
            let turns = x.round();
            let near = q[j] + turns * 2.0 * PI;
            if turns != 0.0
                && rs.arm.chain.joints[j].kind != crate::robot::JointKind::Prismatic
                && (near - prev_q[j]).abs() < (q[j] - prev_q[j]).abs()
            {
                if near < lim.min || near > lim.max {
                    return Err(MotionError::PathJointLimit {
                        at: SampleAt { sample, t },
                        joint: rs.joint_ref(rid, j),
                        value: near,
                        min: lim.min,
                        max: lim.max,
                    });
                }
                q[j] = near;
            }
        }
        // the IK's FK pass is at its own answer: a joint turned back by
        // whole turns moves it by rounding, so that one is computed again
        if q != tracked.q {
            (tracked.flange_in_base, tracked.jacobian) =
                rs.arm.chain.bodies_joints_flange_and_jacobian(
                    &q,
                    &mut tracked.bodies,
                    &mut tracked.joints_in_parent,
                );
            tracked.square = None;
        }
        let (jac, square) = (&tracked.jacobian, tracked.square.as_ref());
        if let Some((posed, joints)) = posed {
            posed.pose = rs.arm.base_in_station * tracked.flange_in_base * rs.arm.tool_in_flange;
            posed.bodies = tracked.bodies;
            *joints = tracked.joints_in_parent;
        }
        // CP moves with the frame: v_cp = v + ω × (cp − origin)
        let lever = cp.translation.vector - p.pose.translation.vector;
        let v_cp = p.v + p.w.cross(&lever);
        let qd = match (rest, &square) {
            (true, _) => rs.arm.chain.zero(),
            (false, Some(lu)) => rs.arm.joint_velocity_lu(lu, jac, &v_cp, &p.w),
            (false, None) => rs.arm.joint_velocity_from(jac, &v_cp, &p.w),
        };
        Ok((q, qd))
    }

    /// Why the inverse changer n°2 found no joints at a sample: a joint
    /// limit, a singularity (also when only another configuration reaches
    /// the pose from the previous joints: the path crosses a singularity,
    /// where the arm would have to change configuration), or out of reach.
    fn ik_failure(
        &self,
        robot: usize,
        flange_in_base: &Iso3,
        prev_q: &JointVec,
        wanted: Option<crate::robot::ik::Configuration>,
        e: crate::robot::IkError,
        (sample, t): (usize, Real),
    ) -> MotionError {
        use crate::robot::IkError;
        let rs = &self.robots[robot];
        let rid = robot as u32 + 1;
        let at = SampleAt { sample, t };
        let singular = || MotionError::Singular {
            at,
            robot: rid,
            measure: rs.arm.chain.singularity_measure(prev_q),
        };
        if let IkError::Singular { .. } = e {
            return singular();
        }
        if wanted.is_some() {
            if let Ok(other) =
                rs.arm
                    .ik
                    .solve_in(&rs.arm.chain, flange_in_base, prev_q, None, &self.ik)
            {
                let config = rs.arm.ik.configuration_of(&rs.arm.chain, &other);
                let step = other
                    .iter()
                    .zip(prev_q.iter())
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, Real::max);
                if config != wanted && step < 0.5 {
                    return singular();
                }
            }
        }
        match e {
            IkError::OutOfLimit {
                index,
                value,
                min,
                max,
                ..
            } => MotionError::PathJointLimit {
                at,
                joint: rs.joint_ref(rid, index),
                value,
                min,
                max,
            },
            other => MotionError::PathUnreachable {
                at,
                robot: rid,
                reason: other.to_string(),
            },
        }
    }

    /// Joint position, speed, acceleration and torque limits on every
    /// sample, before the robot moves.
    pub(super) fn check_joint_path(&self, path: &JointPath) -> Result<(), MotionError> {
        self.check_samples(path, |_, _| {})
    }

    /// [`check_joint_path`](Self::check_joint_path), keeping each sample's
    /// torques in the sample's cache (where it has one) for the motion task;
    /// torques already in the cache (the planning's own RNEA of the same
    /// q, q̇, q̈: `joints_track`) are checked as they are.
    pub(super) fn check_joint_path_keeping(&self, path: &mut JointPath) -> Result<(), MotionError> {
        let bounds = self.sample_bounds(path.robot);
        let gravity = self.robots[path.robot].arm.gravity_in_base();
        let mut ws = DynamicsWorkspace::default();
        for i in 0..path.samples.len() {
            let known = path.samples[i].cached.as_ref().and_then(|c| c.tau);
            let tau = self.check_path_sample(path, i, known, &bounds, &gravity, &mut ws)?;
            if let Some(c) = &mut path.samples[i].cached {
                c.tau = Some(tau);
            }
        }
        Ok(())
    }

    fn check_samples(
        &self,
        path: &JointPath,
        mut keep: impl FnMut(usize, &JointVec),
    ) -> Result<(), MotionError> {
        let bounds = self.sample_bounds(path.robot);
        let gravity = self.robots[path.robot].arm.gravity_in_base();
        let mut ws = DynamicsWorkspace::default();
        for i in 0..path.samples.len() {
            let tau = self.check_path_sample(path, i, None, &bounds, &gravity, &mut ws)?;
            keep(i, &tau);
        }
        Ok(())
    }

    /// Each joint's bounds on a path sample, the same on every sample:
    /// its position limits widened by the slack, and its speed and
    /// acceleration limits times (1 + slack) — the products the check
    /// made on each sample before, made once.
    fn sample_bounds(&self, robot: usize) -> [JointBounds; MAX_JOINTS] {
        let rs = &self.robots[robot];
        let mut bounds = [JointBounds::default(); MAX_JOINTS];
        for ((b, joint), l) in bounds.iter_mut().zip(&rs.arm.chain.joints).zip(&rs.limits) {
            let lim = &joint.limits;
            let slack = LIMIT_SLACK * (1.0 + lim.max.abs().max(lim.min.abs()).min(1e12));
            *b = JointBounds {
                low: lim.min - slack,
                high: lim.max + slack,
                speed: l.velocity * (1.0 + LIMIT_SLACK),
                acceleration: l.acceleration * (1.0 + LIMIT_SLACK),
            };
        }
        bounds
    }

    /// Sample `i` of `path` within its joints' position, speed,
    /// acceleration and torque limits: its RNEA torques (`known`: already
    /// computed for the sample's very q, q̇, q̈).
    fn check_path_sample(
        &self,
        path: &JointPath,
        i: usize,
        known: Option<JointVec>,
        bounds: &[JointBounds; MAX_JOINTS],
        gravity: &crate::math::Vec3,
        ws: &mut DynamicsWorkspace,
    ) -> Result<JointVec, MotionError> {
        let rs = &self.robots[path.robot];
        let robot = path.robot as u32 + 1;
        let s = &path.samples[i];
        let (sample, t) = (i + 1, s.t);
        // every slice cut to the joints once: no bound check per joint
        let n = s.q.len();
        let (q, qd, qdd) = (&s.q[..n], &s.qd[..n], &s.qdd[..n]);
        let (bounds, rates) = (&bounds[..n], &rs.limits[..n]);
        for j in 0..n {
            let b = &bounds[j];
            if q[j] < b.low || q[j] > b.high {
                let lim = &rs.arm.chain.joints[j].limits;
                return Err(MotionError::PathJointLimit {
                    at: SampleAt { sample, t },
                    joint: rs.joint_ref(robot, j),
                    value: q[j],
                    min: lim.min,
                    max: lim.max,
                });
            }
            let (speed, acceleration) = (qd[j].abs(), qdd[j].abs());
            let over = if speed > b.speed {
                Some((Quantity::Speed, speed, rates[j].velocity))
            } else if acceleration > b.acceleration {
                Some((Quantity::Acceleration, acceleration, rates[j].acceleration))
            } else {
                None
            };
            if let Some((what, value, limit)) = over {
                return Err(MotionError::PathJointRate {
                    at: SampleAt { sample, t },
                    joint: rs.joint_ref(robot, j),
                    what,
                    value,
                    limit,
                });
            }
        }
        let tau = known.unwrap_or_else(|| {
            rs.arm
                .chain
                .inverse_dynamics(&s.q, &s.qd, &s.qdd, gravity, ws)
        });
        for (j, (joint, &effort)) in rs.arm.chain.joints.iter().zip(tau.iter()).enumerate() {
            if let Some(limit) = joint.limits.effort {
                if effort.abs() > limit {
                    return Err(MotionError::PathJointRate {
                        at: SampleAt { sample, t },
                        joint: rs.joint_ref(robot, j),
                        what: Quantity::Torque,
                        value: effort.abs(),
                        limit,
                    });
                }
            }
        }
        Ok(tau)
    }
}

/// One joint's bounds on a path sample (see `Executive::sample_bounds`).
#[derive(Clone, Copy, Debug, Default)]
struct JointBounds {
    /// [rad | mm]
    low: Real,
    high: Real,
    /// [rad/s | mm/s]
    speed: Real,
    /// [rad/s² | mm/s²]
    acceleration: Real,
}
