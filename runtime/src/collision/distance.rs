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
    /// per solid, how far it moved since the last call [mm]
    shift: Vec<Real>,
    /// the pair found closest last time
    last: Option<usize>,
    /// the pairs (indices in the robot's pairs) with a solid not the robot's
    others: Vec<usize>,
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

    /// The clearance of robot `robot` now if some pair is closer than
    /// `below` [mm] (`None` otherwise), with `tracker` kept from the last
    /// call (empty at first): each pair's lower bound is lowered by how far
    /// its solid moved since (from the two poses: translation plus the
    /// chord of the rotation at the shape's radius) and raised to the
    /// distance of the pair's boxes; only pairs whose bound is below both
    /// `below` and the best distance found are measured, the closest pair
    /// of the last call first. Exact, and a pair that cannot beat `below`
    /// costs a subtraction or a box test: the executive passes the motion's
    /// smallest clearance so far, so a sample that cannot lower it measures
    /// nothing.
    pub fn clearance_tracked(
        &self,
        robot: usize,
        tracker: &mut ClearanceTracker,
        below: Real,
    ) -> Option<Clearance> {
        let pairs = self.pairs_of(robot);
        let own = &self.robots[robot].solids;
        if tracker.bounds.len() != pairs.len() {
            tracker.bounds = vec![0.0; pairs.len()];
            tracker.moved.clear();
            tracker.last = None;
            // the pairs with a solid not the robot's
            tracker.others = (0..pairs.len())
                .filter(|&k| !own.contains(&pairs[k].1))
                .collect();
        }
        // how far each solid of the robot moved since the last call
        tracker.moved.resize(self.solids.len(), None);
        tracker.shift.clear();
        tracker.shift.resize(self.solids.len(), 0.0);
        for &id in own {
            let s = &self.solids[id];
            tracker.shift[id] = match tracker.moved[id] {
                None => Real::INFINITY,
                Some(prev) if prev == s.pose => 0.0,
                Some(prev) => {
                    // a point r from the origin turned by θ moves by the
                    // chord 2·r·sin(θ/2), and sin(θ/2) is the norm of the
                    // relative rotation's quaternion vector part: no trig
                    let d = prev.rotation.inverse() * s.pose.rotation;
                    let shift = (s.pose.translation.vector - prev.translation.vector).norm();
                    shift + 2.0 * d.imag().norm() * s.shape.radius
                }
            };
            tracker.moved[id] = Some(s.pose);
        }
        // each pair's bound lowered by how far its solid moved (raised to
        // its boxes' distance below, only where that can spare a query)
        for &k in &tracker.others {
            tracker.bounds[k] -= tracker.shift[pairs[k].0];
        }
        let mut best: Option<Clearance> = None;
        let mut limit = below;
        // the closest pair of the last call is most likely the closest now:
        // measured first, its distance cuts most others to a box test
        for k in tracker
            .last
            .into_iter()
            .chain(tracker.others.iter().copied())
        {
            // (a pair measured first has its distance as bound: not again)
            if tracker.bounds[k] >= limit {
                continue;
            }
            let (a, b) = pairs[k];
            let boxes = aabb_distance(&self.solids[a].aabb, &self.solids[b].aabb);
            if boxes > tracker.bounds[k] {
                tracker.bounds[k] = boxes;
                if boxes >= limit {
                    continue;
                }
            }
            let d = self.distance(a, b);
            tracker.bounds[k] = d;
            if d < limit {
                limit = d;
                best = Some(Clearance { distance: d, a, b });
                tracker.last = Some(k);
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
