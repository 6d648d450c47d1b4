//! The cartesian move module (thesis ch. 3 §12): `DEPLACER r A|DE e EN
//! CARTESIEN` as a straight line of r on the two virtual axes, turned into
//! checked joint set points by the inverse changer n°2.

use super::joint_path::{
    segment_options, segment_timing, Braking, BrakingPath, JointPath, MovedFrame,
};
use super::*;
use crate::path::Line;

impl Executive {
    /// `DEPLACER r (A | DE) e EN CARTESIEN [AVEC VITESSE | DUREE]`.
    pub(super) fn cartesian_move(&self, r: &PhysicalRequest) -> Result<JointPath, MotionError> {
        let (frame, goal, timing) = self.line_goal(r)?;
        let limits = self.path_settings(frame.robot)?.virtual_limits();
        let line = Line::plan(&frame.frame, &goal, &limits, timing)
            .map_err(|e| path_error(r.statement(), e))?;
        let c = match timing {
            Timing::Fastest { speed } => speed,
            Timing::Duration(_) => 1.0,
        };
        let mut path =
            self.joints_within_limits(&frame, std::rc::Rc::new(line.clone()), "cartesien", c)?;
        // a stop brakes the line's or circle's own virtual axes: only on
        // its own timing (a slowed one stops by the free stop)
        if path.slowed.is_none() {
            path.braking = Some(std::rc::Rc::new(Braking {
                path: BrakingPath::Line(line),
                frame,
            }));
        }
        Ok(path)
    }

    /// The moved frame, the goal of r in STATION and the timing of a
    /// cartesian move, before it is planned.
    pub(super) fn line_goal(
        &self,
        r: &PhysicalRequest,
    ) -> Result<(MovedFrame, Iso3, Timing), MotionError> {
        let Statement::Move(MotionKind::Frame {
            relative,
            mode: Mode::Cartesian,
        }) = r.desc.kind
        else {
            return Err(not_implemented(r));
        };
        let (speed, duration) = segment_options(r)?;
        let [target] = r.transforms else {
            return Err(motion_err(r.statement(), "unexpected operands"));
        };
        let frame = self.moved_frame(r)?;
        let goal = if relative {
            frame.frame * target
        } else {
            *target
        };
        let c = self.robots[frame.robot].speed;
        let timing = segment_timing(r.statement(), speed, duration, c)?;
        Ok((frame, goal, timing))
    }
}

/// A planning error as the executive reports it (an imposed duration that
/// is too short keeps its own kind).
pub(super) fn path_error(statement: &str, e: crate::path::PathError) -> MotionError {
    match e {
        crate::path::PathError::Profile(e) => super::travel::sync_error(statement, e),
        other => motion_err(statement, other.to_string()),
    }
}
