//! The IMMEDIAT transition onto a new path (thesis ch. 1 §8, ch. 3 §12
//! steps 3–8), one construction whatever runs and whatever comes: the
//! moved frame's current velocity — from the joints, so any running motion
//! (line, circle, VIA chain, table, free move) — braked at constant
//! deceleration ([`crate::path::Brake`], VTD/VRD), and the new line, circle
//! or cartesian VIA chain planned at rest from the brake's end (VTA/VRA) and
//! superposed on it ([`crate::path::Blend`]). The velocity at the change is
//! the robot's own, the last pose is the new goal's, and the brake and the
//! new path share the cartesian accelerations (the brake `BRAKE_SHARE` of
//! them, the new path the rest), so their sum keeps them. The joints come
//! from the inverse changer n°2 from the current joints and speeds; where
//! a joint limit (or a speed the sum passes) needs it, the whole is
//! re-timed along its own geometry with its speed at the change kept
//! (path_timing.rs); a transition that no timing can follow from that
//! speed (the accelerations at its start are the brake's and the new
//! path's, whatever the timing) is made gentler, both halved. A VIA chain
//! with a LIBRE segment, itself blended in joint space, gets the same
//! construction in joint space (the joint speeds braked, the chain
//! superposed).

use super::super::cartesian::path_error;
use super::super::joint_path::{Along, JointPath, MovedFrame, PathSample};
use super::super::path_timing::Entry;
use super::super::via::{JointChain, Segment};
use super::super::*;
use crate::math::Vec3;
use crate::path::{
    sample_times, Blend, Brake, CartesianPath, Circle, CircleSpec, JointBlend, JointTrack, Line,
};
use crate::robot::CartesianLimits;
use std::rc::Rc;

/// The part of the cartesian accelerations (translation and rotation) the
/// brake takes; the new path is planned with the rest.
const BRAKE_SHARE: Real = 0.5;

/// How many times the transition is made twice as gentle when no timing
/// within the limits can follow it from the current speed.
const GENTLER: usize = 6;

/// The path a `DEPLACER IMMEDIAT` asks for, before it is planned.
#[derive(Clone, Debug)]
pub(in crate::executive) enum NewPath {
    /// `EN CARTESIEN`: r's goal in STATION
    Line { goal: Iso3, timing: Timing },
    /// `SUIVANT CERCLE`
    Circle { spec: CircleSpec, timing: Timing },
    /// `VIA …` of CARTESIEN segments
    Via { segments: Vec<Segment> },
    /// `VIA …` with a LIBRE segment: blended in joint space, and so is its
    /// transition
    JointVia { segments: Vec<Segment> },
    /// `SUIVANT table`: relative, played at its own PERIODE from the
    /// brake's end (`shown`: its file as errors name it)
    Table {
        table: crate::traj::TrajTable,
        shown: String,
    },
}

impl NewPath {
    /// The report's motion kind.
    fn kind(&self) -> &'static str {
        match self {
            NewPath::Line { .. } => "cartesien",
            NewPath::Circle { .. } => "cercle",
            NewPath::Via { .. } | NewPath::JointVia { .. } => "via",
            NewPath::Table { .. } => "suivant",
        }
    }
}

/// The speed coefficient a timing plans with (1 for AVEC DUREE).
fn coefficient(timing: Timing) -> Real {
    match timing {
        Timing::Fastest { speed } => speed,
        Timing::Duration(_) => 1.0,
    }
}

/// The speed coefficient `new` is planned with; `robot_speed` for a VIA
/// chain (its segments' own).
fn new_coefficient(new: &NewPath, robot_speed: Real) -> Real {
    match new {
        NewPath::Line { timing, .. } | NewPath::Circle { timing, .. } => coefficient(*timing),
        NewPath::Via { .. } | NewPath::JointVia { .. } => robot_speed,
        NewPath::Table { .. } => 1.0,
    }
}

/// The time [s] a path at coefficient `c` (not above 1) takes to reach its
/// cruise speed from rest with the accelerations the transition leaves it
/// (`1 − BRAKE_SHARE` of the cell's × c²): of its translation, or of its
/// rotation when the twist (`v` [mm/s], `w` [rad/s]) being braked is more
/// a rotation than a translation (relative to their speed limits).
///
/// Why the brake lasts at least this: over the brake the robot's velocity
/// is v₀·(1 − t/T_b) plus the new path's, which grows at most at
/// `cruise / ramp_time`. With T_b at the cell's braking time only (½a), a
/// retarget at coefficient c takes off v₀ at ½a while the new path, planned
/// from rest, puts on ½a·c²: a stream of retargets (one a trajectory period,
/// a seam followed by vision) all but stops the robot. With T_b = the new
/// path's ramp time the velocity during the brake is a weighted mean of v₀
/// and the new path's, so a stream at the speed the robot runs at keeps it,
/// and the speed never passes the larger of the two (a longer brake would
/// add the two speeds); T_b is never shorter than before, so the brake's
/// deceleration stays within ½ of the limits.
fn ramp_time(c: Real, v: &Vec3, w: &Vec3, cart: &CartesianLimits) -> Real {
    let c = c.min(1.0);
    let share = 1.0 - BRAKE_SHARE;
    let time = |speed: Real, a: Real| match a * c > 0.0 {
        true => speed / (share * a * c),
        false => 0.0,
    };
    let ratio = |x: Real, limit: Real| if limit > 0.0 { x / limit } else { 0.0 };
    if ratio(w.norm(), cart.rot_speed) > ratio(v.norm(), cart.speed) {
        time(cart.rot_speed, cart.rot_acceleration)
    } else {
        time(cart.speed, cart.acceleration)
    }
}

impl Executive {
    /// The new path of `frame`'s robot from its joints `q` moving at `qd`
    /// (an IMMEDIAT change), checked: the joint path the motion task plays
    /// from the change on.
    pub(in crate::executive) fn transition(
        &self,
        frame: &MovedFrame,
        new: &NewPath,
        q: &JointVec,
        qd: &JointVec,
    ) -> Result<JointPath, MotionError> {
        if let NewPath::JointVia { segments } = new {
            return self.joint_transition(frame, segments, q, qd);
        }
        if let NewPath::Table { table, shown } = new {
            return self.table_transition(frame, table, shown, q, qd);
        }
        let robot = frame.robot;
        let rs = &self.robots[robot];
        let settings = self.path_settings(robot)?;
        let cart = settings.cartesian;
        let (pose, v, w, here) = frame_now(rs, frame, q, qd);
        let brake = Brake::within(
            pose,
            v,
            w,
            BRAKE_SHARE * cart.acceleration,
            BRAKE_SHARE * cart.rot_acceleration,
        );
        // the brake lasts at least the new path's own speeding up to its
        // cruise speed: a stream of retargets then keeps the frame's speed
        // (see `ramp_time`)
        let brake = brake.lasting(brake.duration().max(ramp_time(
            new_coefficient(new, rs.speed),
            &v,
            &w,
            &cart,
        )));
        let full = settings.virtual_limits();
        let entry = Entry {
            q: *q,
            qd: Some(*qd),
            cap: None,
        };
        let mut gentle = 1.0;
        for attempt in 0..=GENTLER {
            // a gentler transition: the brake and the new path's
            // accelerations (at its start, which no timing can lower while
            // the speed at the change is kept) both halved
            let brake = brake.lasting(brake.duration() / gentle);
            let mut limits = full;
            limits.translation.acceleration *= (1.0 - BRAKE_SHARE) * gentle;
            limits.rotation.acceleration *= (1.0 - BRAKE_SHARE) * gentle;
            let start = MovedFrame {
                frame: brake.end(),
                ..frame.clone()
            };
            let (path, c) = self.plan_new(new, &start, &limits)?;
            let mut chain = Blend::new(Box::new(brake));
            chain.push(0.0, path);
            // the cartesian limits unscaled: the new path keeps its own C
            // by never running faster than planned (as a VIA chain)
            match self.joints_entered(&here, &entry, Rc::new(chain), new.kind(), 1.0) {
                Ok(mut out) => {
                    out.kind = new.kind();
                    if let Some(a) = out.along.take() {
                        out.along = Some(Rc::new(Along {
                            path: a.path.clone(),
                            frame: a.frame.clone(),
                            speed: c,
                        }));
                    }
                    return Ok(out);
                }
                Err(MotionError::NoTiming) if attempt < GENTLER => gentle *= 0.5,
                Err(e) => return Err(e),
            }
        }
        Err(MotionError::NoTiming)
    }

    /// The new path planned at rest from `start` under `limits`, and its
    /// speed coefficient.
    fn plan_new(
        &self,
        new: &NewPath,
        start: &MovedFrame,
        limits: &crate::path::VirtualLimits,
    ) -> Result<(Box<dyn CartesianPath>, Real), MotionError> {
        Ok(match new {
            NewPath::Line { goal, timing } => {
                let line = Line::plan(&start.frame, goal, limits, *timing)
                    .map_err(|e| path_error("DEPLACER", e))?;
                (Box::new(line), coefficient(*timing))
            }
            NewPath::Circle { spec, timing } => {
                let circle = Circle::plan(&start.frame, spec, limits, *timing)
                    .map_err(|e| path_error("DEPLACER", e))?;
                (Box::new(circle), coefficient(*timing))
            }
            NewPath::JointVia { .. } => {
                return Err(motion_err("DEPLACER", "a VIA chain with a LIBRE segment"))
            }
            NewPath::Table { .. } => return Err(motion_err("DEPLACER", "a SUIVANT table")),
            NewPath::Via { segments } => {
                let factors = vec![1.0; segments.len()];
                let (chain, _) =
                    self.cartesian_chain("DEPLACER", start, segments, &factors, limits)?;
                (Box::new(chain), self.robots[start.robot].speed)
            }
        })
    }
}

impl Executive {
    /// The transition in joint space, onto a VIA chain with a LIBRE segment
    /// (blended in joint space itself): the joint speeds `qd` braked at
    /// constant deceleration (`BRAKE_SHARE` of each joint's acceleration,
    /// the longest time, on the trajectory grid), and the chain planned at
    /// rest from the brake's end superposed ([`JointBlend`]). A sum that
    /// breaks a joint limit is made gentler: the brake's deceleration and
    /// the chain's accelerations halved (its speed coefficient × √½).
    fn joint_transition(
        &self,
        frame: &MovedFrame,
        segments: &[Segment],
        q: &JointVec,
        qd: &JointVec,
    ) -> Result<JointPath, MotionError> {
        let robot = frame.robot;
        let rs = &self.robots[robot];
        let period = self.config.trajectory_period;
        let n = q.len();
        let cartesian = segments.iter().any(|s| s.cartesian);
        let mut gentle: Real = 1.0;
        let mut last = MotionError::NoTiming;
        for attempt in 0..=GENTLER {
            let raw = (0..n)
                .map(|j| qd[j].abs() / (BRAKE_SHARE * gentle * rs.limits[j].acceleration))
                .fold(0.0, Real::max);
            let tb = (raw / period - 1e-9).ceil().max(0.0) * period;
            let at = |t: Real| -> (Vec<Real>, Vec<Real>) {
                let t = t.min(tb);
                let (s, rate) = match tb > 0.0 {
                    true => (t - t * t / (2.0 * tb), 1.0 - t / tb),
                    false => (0.0, 0.0),
                };
                (
                    (0..n).map(|j| q[j] + qd[j] * s).collect(),
                    (0..n).map(|j| qd[j] * rate).collect(),
                )
            };
            let brake = JointTrack {
                period,
                duration: tb,
                start: q.to_vec(),
                samples: sample_times(tb, period).into_iter().map(at).collect(),
            };
            let end = JointVec::from_slice(&at(tb).0).unwrap_or(*q);
            let start = MovedFrame {
                frame: rs.arm.robot_in_station(&end) * frame.robot_in_frame.inverse(),
                ..frame.clone()
            };
            let factors = vec![gentle.sqrt(); segments.len()];
            let chain = match self.plan_chain("DEPLACER", &start, &end, segments, &factors)? {
                Ok(chain) => chain,
                Err((e, ..)) => {
                    last = e;
                    gentle *= 0.5;
                    if attempt < GENTLER {
                        continue;
                    }
                    break;
                }
            };
            let track = JointTrack {
                period,
                duration: chain.planned,
                start: end.to_vec(),
                samples: chain
                    .samples
                    .iter()
                    .map(|p| (p.q.to_vec(), p.qd.to_vec()))
                    .collect(),
            };
            let mut blend = JointBlend::new(brake);
            blend.push(0.0, track);
            let mut samples = Vec::new();
            let (mut prev_qd, mut prev_t) = (*qd, 0.0);
            for (t, bq, bqd) in blend.samples() {
                let (Some(sq), Some(sqd)) = (JointVec::from_slice(&bq), JointVec::from_slice(&bqd))
                else {
                    return Err(motion_err("DEPLACER", "too many joints"));
                };
                let mut qdd = sqd;
                for j in 0..n {
                    qdd[j] = (sqd[j] - prev_qd[j]) / (t - prev_t);
                }
                samples.push(PathSample {
                    t,
                    q: sq,
                    qd: sqd,
                    qdd,
                    // a joint blend's samples are checked and played from
                    // their joints (nothing kept from planning)
                    cached: None,
                });
                (prev_qd, prev_t) = (sqd, t);
            }
            let path = JointPath {
                kind: "via",
                period,
                samples,
                robot,
                planned: blend.duration(),
                braking: None,
                slowed: None,
                along: None,
                in_joints: Some(Rc::new(JointChain {
                    frame: frame.clone(),
                    cartesian,
                    speed: rs.speed * gentle.sqrt(),
                })),
                // an IMMEDIAT chain is one unit of work (docs/decisions-executive.md)
                segment_starts: Vec::new(),
            };
            // a chain with a CARTESIEN segment keeps the cartesian limits
            // over its transition too, from the frame's twist at the change
            let checked = self.check_joint_path(&path).and_then(|()| match cartesian {
                true => self.check_chain_cartesian(frame, Some((q, qd)), &path.samples),
                false => Ok(()),
            });
            match checked {
                Ok(()) => return Ok(path),
                Err(e) if super::super::path_timing::slowable(&e).is_some() => {
                    last = e;
                    gentle *= 0.5;
                }
                Err(e) => return Err(e),
            }
        }
        Err(last)
    }
}

/// A table's samples on the time from the change: exact at its rows (k ×
/// PERIODE), at rest at its start before the first and at its last row's
/// pose after the last (a table played from the brake's end).
struct TableTrack {
    start: Iso3,
    period: Real,
    points: Vec<crate::path::PathPoint>,
}

impl CartesianPath for TableTrack {
    fn duration(&self) -> Real {
        self.points.len() as Real * self.period
    }

    fn sample(&self, t: Real) -> crate::path::PathPoint {
        let k = (t / self.period).round();
        match (k as usize).checked_sub(1) {
            _ if k < 1.0 => crate::path::PathPoint::at_rest(self.start),
            Some(i) if i < self.points.len() => self.points[i],
            _ => match self.points.last() {
                Some(p) => crate::path::PathPoint::at_rest(p.pose),
                None => crate::path::PathPoint::at_rest(self.start),
            },
        }
    }
}

impl Executive {
    /// The transition onto a `SUIVANT` table (relative: lmtraj.md §2): the
    /// moved frame's twist braked within `BRAKE_SHARE` of the cartesian
    /// accelerations, the table played at its own PERIODE from the change,
    /// its sample 0 on the brake's end pose, the two superposed; checked
    /// against every joint limit and the table's own tolerance on the
    /// cartesian ones (`TABLE_SLACK`, as a table played from rest), its
    /// last row stopping within them. A sum that breaks a limit is made
    /// gentler: the brake's deceleration halved (the table keeps its
    /// timing); the table's own errors (reach, a joint's position) stay.
    fn table_transition(
        &self,
        frame: &MovedFrame,
        table: &crate::traj::TrajTable,
        shown: &str,
        q: &JointVec,
        qd: &JointVec,
    ) -> Result<JointPath, MotionError> {
        let robot = frame.robot;
        let rs = &self.robots[robot];
        let cart = self.path_settings(robot)?.cartesian;
        let (pose, v, w, here) = frame_now(rs, frame, q, qd);
        let brake = Brake::within(
            pose,
            v,
            w,
            BRAKE_SHARE * cart.acceleration,
            BRAKE_SHARE * cart.rot_acceleration,
        );
        let mut gentle = 1.0;
        let mut last = MotionError::NoTiming;
        for _ in 0..=GENTLER {
            let brake = brake.lasting(brake.duration() / gentle);
            let replay =
                crate::path::TableReplay::new(table, &brake.end(), self.config.servo_period)
                    .map_err(|e| motion_err("DEPLACER", format!("{shown}: {e}")))?;
            let period = replay.period;
            let track = TableTrack {
                start: brake.end(),
                period,
                points: replay.points,
            };
            // on the table's rows, as long as the longer of the two
            let rows = (track.points.len() as Real)
                .max((brake.duration() / period - 1e-9).ceil())
                .max(1.0) as usize;
            let mut chain = Blend::new(Box::new(brake));
            chain.push(0.0, Box::new(track));
            let points: Vec<_> = (1..=rows)
                .map(|k| {
                    let t = k as Real * period;
                    (t, chain.sample(t))
                })
                .collect();
            let checked = self
                .joints_moving_within(
                    &here,
                    (q, qd),
                    &points,
                    "suivant",
                    super::super::joint_path::TABLE_SLACK,
                )
                .and_then(|path| {
                    let (t, p) = points
                        .last()
                        .map_or((0.0, crate::path::PathPoint::at_rest(pose)), |x| *x);
                    self.check_table_end(robot, points.len(), t, &p, period)?;
                    Ok(path)
                });
            match checked {
                Ok(mut path) => {
                    path.period = period;
                    path.planned = rows as Real * period;
                    return Ok(path);
                }
                Err(e) if super::super::path_timing::slowable(&e).is_some() => {
                    last = e;
                    gentle *= 0.5;
                }
                Err(e) => return Err(e),
            }
        }
        Err(last)
    }
}

/// The moved frame now and its twist from the joints `q` moving at `qd`
/// (the direct changer): its pose in STATION, CP's twist carried to r's
/// origin (v [mm/s], ω [rad/s]), and `frame` moved there.
fn frame_now(
    rs: &RobotState,
    frame: &MovedFrame,
    q: &JointVec,
    qd: &JointVec,
) -> (Iso3, Vec3, Vec3, MovedFrame) {
    let (cp, v_cp, w) = rs.arm.cp_state(q, qd);
    let pose = rs.arm.robot_in_station(q) * frame.robot_in_frame.inverse();
    let v = v_cp + w.cross(&(pose.translation.vector - cp.translation.vector));
    let here = MovedFrame {
        frame: pose,
        ..frame.clone()
    };
    (pose, v, w, here)
}
