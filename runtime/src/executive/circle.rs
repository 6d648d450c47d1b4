//! Circular moves (lm.md §8): `DEPLACER r SUIVANT CERCLE [TANGENT] [(arc)]
//! PAR [p1, p2]` as a [`crate::path::Circle`] of r, turned into checked joint
//! set points by the inverse changer n°2.

use super::cartesian::path_error;
use super::joint_path::{
    segment_options, segment_timing, Braking, BrakingPath, JointPath, MovedFrame,
};
use super::*;
use crate::path::{Circle, CircleSpec};

impl Executive {
    /// `DEPLACER r SUIVANT CERCLE [TANGENT] [(arc)] PAR [p1, p2] [opts]`.
    pub(super) fn circle_move(&self, r: &PhysicalRequest) -> Result<JointPath, MotionError> {
        let (frame, spec, timing) = self.circle_goal(r)?;
        let limits = self.path_settings(frame.robot)?.virtual_limits();
        let circle = Circle::plan(&frame.frame, &spec, &limits, timing)
            .map_err(|e| path_error(r.statement(), e))?;
        let c = match timing {
            Timing::Fastest { speed } => speed,
            Timing::Duration(_) => 1.0,
        };
        let mut path =
            self.joints_within_limits(&frame, std::rc::Rc::new(circle.clone()), "cercle", c)?;
        // a stop brakes the line's or circle's own virtual axes: only on
        // its own timing (a slowed one stops by the free stop)
        if path.slowed.is_none() {
            path.braking = Some(std::rc::Rc::new(Braking {
                path: BrakingPath::Circle(circle),
                frame,
            }));
        }
        Ok(path)
    }

    /// The moved frame, the circle asked for and its timing, before it is
    /// planned.
    pub(super) fn circle_goal(
        &self,
        r: &PhysicalRequest,
    ) -> Result<(MovedFrame, CircleSpec, Timing), MotionError> {
        let Statement::Move(MotionKind::Circle { tangent, arc }) = r.desc.kind else {
            return Err(not_implemented(r));
        };
        let (speed, duration) = segment_options(r)?;
        let arc = arc.map(|s| operand(r, s)).transpose()?;
        let [p1, p2] = r.transforms else {
            return Err(motion_err(r.statement(), "unexpected operands"));
        };
        let frame = self.moved_frame(r)?;
        let c = self.robots[frame.robot].speed;
        let timing = segment_timing(r.statement(), speed, duration, c)?;
        let spec = CircleSpec {
            through: p1.translation.vector,
            to: *p2,
            arc,
            tangent,
        };
        Ok((frame, spec, timing))
    }
}
