//! Clearance: the smallest distance from a robot's solids to every solid
//! that is not its own (objects, other robots) at their present poses.

use super::adapter;
use super::broad::aabb_distance;
use super::sweep::skip_above;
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

/// What [`World::clearance_tracked`] keeps between calls for one robot.
#[derive(Clone, Debug, Default)]
pub struct ClearanceTracker {
    /// the number of the robot's pairs it was made for
    pairs: usize,
    /// the world's layout the bounds hold for (anything but a placement
    /// forgets them)
    layout: u64,
    /// the pair found closest last time (its place in `others`)
    last: Option<usize>,
    /// the pairs with a solid not the robot's, in the robot's order
    others: Vec<Tracked>,
    /// per odometer, the bound a pair of its body with a fixed solid must
    /// keep to be skipped (this call's)
    thresholds: Vec<Real>,
}

/// A pair [`World::clearance_tracked`] follows.
#[derive(Clone, Copy, Debug)]
struct Tracked {
    /// a lower bound of its distance when last found, plus the odometers
    /// of its two solids' bodies then [mm]: its distance now is at least
    /// this less their odometers now
    bound: Real,
    /// its two solids' bodies in the world's odometers
    odometers: (usize, usize),
    /// its solids
    a: SolidId,
    b: SolidId,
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
            if aabb_distance(&self.aabb(a), &self.aabb(b)) >= limit {
                continue;
            }
            let d = self.distance(a, b);
            if d < limit {
                limit = d;
                best = Some(Clearance { distance: d, a, b });
            }
        }
        best
    }

    /// The clearance of robot `robot` now if some pair is closer than
    /// `below` [mm] (`None` otherwise), with `tracker` kept from the last
    /// call (empty at first): each pair keeps a lower bound of its distance
    /// less how far its two solids can have moved since (the world's
    /// odometers of their bodies: one subtraction), raised to the distance
    /// of the pair's boxes where that can spare a query; only pairs whose
    /// bound is below both `below` and the best distance found are
    /// measured, the closest pair of the last call first. Exact: the answer
    /// is the first pair in that order with the smallest distance below
    /// `below`, whatever the bounds skip (a pair skipped is at least as far
    /// as the best found before it). A pair that cannot beat `below` costs
    /// a subtraction or a box test: the executive passes the motion's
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
        if tracker.pairs != pairs.len() {
            tracker.pairs = pairs.len();
            tracker.last = None;
            // (forgets the rest below)
            tracker.layout = self.layout.wrapping_sub(1);
        }
        if tracker.layout != self.layout {
            // a solid added, moved, taken or released, a gripper opened:
            // every pair is measured again (its bound unknown)
            tracker.layout = self.layout;
            tracker.others = pairs
                .iter()
                .filter(|(_, b)| !own.contains(b))
                .map(|&(a, b)| Tracked {
                    bound: Real::NEG_INFINITY,
                    odometers: (self.odometer_of(a), self.odometer_of(b)),
                    a,
                    b,
                })
                .collect();
        }
        let odometer = &self.odometer;
        let mut best: Option<Clearance> = None;
        let mut limit = below;
        // per body, the bound a pair of it with a fixed solid must keep to
        // be skipped (the sweep's rounding argument, `skip_above`)
        tracker.thresholds.clear();
        tracker
            .thresholds
            .extend(odometer.iter().map(|&o| skip_above(limit, o)));
        // the closest pair of the last call is most likely the closest now:
        // measured first, its distance cuts most others to a box test
        let first = tracker.last.unwrap_or(usize::MAX);
        let order = (first < tracker.others.len())
            .then_some(first)
            .into_iter()
            .chain((0..tracker.others.len()).filter(|&k| k != first));
        for k in order {
            // the pair's bound now: its bound then less how far its two
            // solids can have moved since (no point of a body moves
            // farther than the body's odometer grew; a fixed solid moves
            // only with a change of layout, which forgets the bounds)
            let p = &mut tracker.others[k];
            let (ia, ib) = p.odometers;
            let skip = if ib == 0 {
                p.bound >= tracker.thresholds[ia]
            } else {
                p.bound >= skip_above(limit, odometer[ia] + odometer[ib])
            };
            if skip {
                continue;
            }
            let (oa, ob) = (odometer[ia], odometer[ib]);
            let bound = p.bound - oa - ob;
            let (a, b) = (p.a, p.b);
            let boxes = aabb_distance(&self.aabb(a), &self.aabb(b));
            if boxes > bound {
                p.bound = boxes + oa + ob;
                if boxes >= limit {
                    continue;
                }
            }
            let d = self.distance(a, b);
            p.bound = d + oa + ob;
            if d < limit {
                limit = d;
                best = Some(Clearance { distance: d, a, b });
                tracker.last = Some(k);
                for (t, &o) in tracker.thresholds.iter_mut().zip(odometer) {
                    *t = skip_above(limit, o);
                }
            }
        }
        best
    }

    /// The distance between two solids at their present poses [mm].
    pub fn distance(&self, a: SolidId, b: SolidId) -> Real {
        let (sa, sb) = (&self.solids[a].shape, &self.solids[b].shape);
        adapter::distance(sa, &self.pose(a), sb, &self.pose(b))
    }
}
