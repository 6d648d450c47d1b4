//! Clearance: the smallest distance from a robot's solids to every solid
//! that is not its own (objects, other robots) at their present poses.

use super::adapter;
use super::broad::aabb_distance;
use super::world::{SolidId, World};
use crate::math::{Iso3, Real};

/// The closest pair found and its distance [mm].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    pub distance: Real,
    /// a solid of the robot
    pub a: SolidId,
    /// the other solid
    pub b: SolidId,
}

/// What [`World::clearance_tracked`] keeps between calls for one robot.
#[derive(Clone, Debug, Default)]
pub struct ClearanceTracker {
    /// per pair of the robot, a lower bound of its distance [mm]
    bounds: Vec<Real>,
    /// per solid, its pose at the last call
    moved: Vec<Option<Iso3>>,
    order: Vec<(Real, usize)>,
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

    /// The clearance of robot `robot` now, with `tracker` kept from the
    /// last call (empty at first): each pair's lower bound is lowered by how
    /// far its solid moved since (from the two poses: translation plus
    /// rotation angle × radius) and raised to the distance of the pair's
    /// boxes; only pairs whose bound is below the best distance found are
    /// measured (the nearest bound first). Exact, and far pairs cost a box
    /// test.
    pub fn clearance_tracked(
        &self,
        robot: usize,
        tracker: &mut ClearanceTracker,
    ) -> Option<Clearance> {
        let pairs = self.pairs_of(robot);
        if tracker.bounds.len() != pairs.len() {
            tracker.bounds = vec![0.0; pairs.len()];
            tracker.moved.clear();
        }
        let own = &self.robots[robot].solids;
        // how far each solid of the robot moved since the last call
        tracker.moved.resize(self.solids.len(), None);
        let mut moved = vec![0.0; self.solids.len()];
        for &id in own {
            let s = &self.solids[id];
            moved[id] = match tracker.moved[id] {
                None => Real::INFINITY,
                Some(prev) => {
                    let d = prev.inv_mul(&s.pose);
                    let shift = (s.pose.translation.vector - prev.translation.vector).norm();
                    shift + d.rotation.angle() * s.shape.radius
                }
            };
            tracker.moved[id] = Some(s.pose);
        }
        tracker.order.clear();
        for (k, &(a, b)) in pairs.iter().enumerate() {
            if own.contains(&b) {
                continue;
            }
            let (sa, sb) = (&self.solids[a], &self.solids[b]);
            let lb = (tracker.bounds[k] - moved[a]).max(aabb_distance(&sa.aabb, &sb.aabb));
            tracker.bounds[k] = lb;
            tracker.order.push((lb, k));
        }
        tracker.order.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut best: Option<Clearance> = None;
        for &(lb, k) in &tracker.order {
            if best.is_some_and(|c| lb >= c.distance) {
                break;
            }
            let (a, b) = pairs[k];
            let d = self.distance(a, b);
            tracker.bounds[k] = d;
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
