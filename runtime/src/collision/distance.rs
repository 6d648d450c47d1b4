//! Clearance: the smallest distance from a robot's solids to every solid
//! that is not its own (objects, other robots) at their present poses.

use super::adapter;
use super::broad::aabb_distance;
use super::world::{SolidId, World};
use crate::math::Real;

/// The closest pair found and its distance [mm].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    pub distance: Real,
    /// a solid of the robot
    pub a: SolidId,
    /// the other solid
    pub b: SolidId,
}

impl World {
    /// The clearance of robot `robot` if some pair is closer than `below`
    /// [mm]; pairs whose boxes are `below` apart or more are not measured
    /// (the caller keeps the best so far, so far pairs cost one box test).
    pub fn clearance(&self, robot: usize, below: Real) -> Option<Clearance> {
        let own = &self.robots[robot].solids;
        let mut best: Option<Clearance> = None;
        let mut limit = below;
        for &(a, b) in self.pairs_of(robot) {
            if own.contains(&b) {
                continue;
            }
            let (sa, sb) = (&self.solids[a], &self.solids[b]);
            if aabb_distance(&sa.aabb, &sb.aabb) >= limit {
                continue;
            }
            let d = adapter::distance(&sa.shape, &sa.pose, &sb.shape, &sb.pose);
            if d < limit {
                limit = d;
                best = Some(Clearance { distance: d, a, b });
            }
        }
        best
    }

    /// The distance between two solids at their present poses [mm].
    pub fn distance(&self, a: SolidId, b: SolidId) -> Real {
        let (sa, sb) = (&self.solids[a], &self.solids[b]);
        adapter::distance(&sa.shape, &sa.pose, &sb.shape, &sb.pose)
    }
}
