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
//! path's, whatever the timing) is made gentler, both halved.

use super::super::cartesian::path_error;
use super::super::joint_path::{Along, JointPath, MovedFrame};
use super::super::path_timing::Entry;
use super::super::via::Segment;
use super::super::*;
use crate::path::{Blend, Brake, CartesianPath, Circle, CircleSpec, Line};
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
}

impl NewPath {
    /// The report's motion kind.
    fn kind(&self) -> &'static str {
        match self {
            NewPath::Line { .. } => "cartesien",
            NewPath::Circle { .. } => "cercle",
            NewPath::Via { .. } => "via",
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
        let robot = frame.robot;
        let rs = &self.robots[robot];
        let settings = self.path_settings(robot)?;
        let cart = settings.cartesian;
        // the moved frame now and its twist (the direct changer): CP's
        // twist carried to r's origin
        let (cp, v_cp, w) = rs.arm.cp_state(q, qd);
        let pose = rs.arm.robot_in_station(q) * frame.robot_in_frame.inverse();
        let v = v_cp + w.cross(&(pose.translation.vector - cp.translation.vector));
        let here = MovedFrame {
            frame: pose,
            ..frame.clone()
        };
        let brake = Brake::within(
            pose,
            v,
            w,
            BRAKE_SHARE * cart.acceleration,
            BRAKE_SHARE * cart.rot_acceleration,
        );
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
            NewPath::Via { segments } => {
                let factors = vec![1.0; segments.len()];
                let (chain, _) =
                    self.cartesian_chain("DEPLACER", start, segments, &factors, limits)?;
                (Box::new(chain), self.robots[start.robot].speed)
            }
        })
    }
}
