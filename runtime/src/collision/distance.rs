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

    /// The clearance of robot `robot` now, after a step of `dq` from its
    /// last placement, with `bounds` the lower bounds of each pair's
    /// distance kept from the last call (empty at first): a bound is
    /// lowered by how far the pair could approach during the step and raised
    /// to the distance of the pair's boxes, and only pairs whose bound is
    /// below the best distance found are measured (the pair that was nearest
    /// first). Exact, and far pairs cost a box test.
    pub fn clearance_tracked(
        &self,
        robot: usize,
        dq: &[Real],
        bounds: &mut Vec<Real>,
    ) -> Option<Clearance> {
        let pairs = self.pairs_of(robot);
        if bounds.len() != pairs.len() {
            *bounds = vec![0.0; pairs.len()];
        }
        let own = &self.robots[robot].solids;
        let mut order: Vec<(Real, usize)> = Vec::with_capacity(pairs.len());
        let mut last_a = usize::MAX;
        let mut travel = 0.0;
        for (k, &(a, b)) in pairs.iter().enumerate() {
            if own.contains(&b) {
                continue;
            }
            if a != last_a {
                travel = self.travel(a, dq);
                last_a = a;
            }
            let (sa, sb) = (&self.solids[a], &self.solids[b]);
            let lb = (bounds[k] - travel).max(aabb_distance(&sa.aabb, &sb.aabb));
            bounds[k] = lb;
            order.push((lb, k));
        }
        order.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut best: Option<Clearance> = None;
        for (lb, k) in order {
            if best.is_some_and(|c| lb >= c.distance) {
                break;
            }
            let (a, b) = pairs[k];
            let d = self.distance(a, b);
            bounds[k] = d;
            if best.is_none_or(|c| d < c.distance) {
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
