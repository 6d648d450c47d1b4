//! The broad phase: axis-aligned boxes, recomputed at every placement, so
//! that pairs far apart cost one box test and no distance query.

use super::adapter::Aabb;
use crate::math::Real;

/// The distance between two boxes [mm] (0 when they overlap): a lower bound
/// of the distance between what they hold.
pub fn aabb_distance(a: &Aabb, b: &Aabb) -> Real {
    let mut d2 = 0.0;
    for k in 0..3 {
        let gap = (a.mins[k] - b.maxs[k]).max(b.mins[k] - a.maxs[k]).max(0.0);
        d2 += gap * gap;
    }
    d2.sqrt()
}

/// Whether two solids whose boxes at the end of a step are `a` and `b`, and
/// whose points move by at most `travel_a` and `travel_b` [mm] during it,
/// can touch during the step (each box grown by its travel holds all the
/// solid swept).
#[inline]
pub fn may_meet(a: &Aabb, travel_a: Real, b: &Aabb, travel_b: Real) -> bool {
    // written out: it runs for every pair of every step
    let m = travel_a + travel_b;
    (0..3).all(|k| a.mins[k] - m <= b.maxs[k] && b.mins[k] <= a.maxs[k] + m)
}
