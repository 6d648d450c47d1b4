//! The swept check of one step: a robot going in a straight joint line from
//! where it is placed to new joints, checked against every pair by
//! conservative advancement. Each pair's distance d, with the bound v of how
//! fast its two solids can approach (per unit of the step, from the motion
//! rates of the world), is safe until the step's parameter has moved by
//! d / v; the pair is measured again only there. However thin the solids
//! and fast the motion, no contact is jumped over, and a contact is found
//! within [`CONTACT_TOLERANCE`] of where it begins.

use super::adapter;
use super::broad::may_meet;
use super::world::{Carrier, SolidId, World};
use super::CONTACT_TOLERANCE;
use crate::math::{Iso3, Real};
use crate::robot::MAX_JOINTS;

/// The first contact of a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepHit {
    /// where along the step it begins, from 0 (the start) to 1 (the end)
    pub s: Real,
    pub a: SolidId,
    pub b: SolidId,
    /// the distance measured there [mm] (at most the tolerance)
    pub distance: Real,
}

/// What one step found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sweep {
    pub hit: Option<SweepHit>,
    /// distance queries made (for the benches)
    pub queries: u32,
}

impl World {
    /// Moves robot `robot` from its placed joints to `q_end` along the
    /// straight joint line, stopping at the first contact of a checked pair
    /// that `skip` does not exclude. The robot is left placed at the contact
    /// (or at `q_end` when there is none).
    pub fn sweep(
        &mut self,
        robot: usize,
        q_end: &[Real],
        skip: &dyn Fn(SolidId, SolidId) -> bool,
    ) -> Sweep {
        let n = q_end.len().min(MAX_JOINTS);
        let mut q0 = [0.0; MAX_JOINTS];
        let mut dq = [0.0; MAX_JOINTS];
        let placed = &self.robots[robot].q;
        for (j, (a, d)) in q0.iter_mut().zip(dq.iter_mut()).take(n).enumerate() {
            *a = placed.get(j).copied().unwrap_or(q_end[j]);
            *d = q_end[j] - *a;
        }
        self.place(robot, q_end);
        // the broad phase on the end boxes grown by how far the pair can
        // approach during the step
        let mut active: Vec<(SolidId, SolidId, Real, Real)> = Vec::new();
        for &(a, b) in self.pairs_of(robot) {
            let rate = self.approach(a, b, &dq[..n]);
            let (sa, sb) = (&self.solids[a], &self.solids[b]);
            if may_meet(&sa.aabb, rate, &sb.aabb, 0.0) && !skip(a, b) {
                // horizon 0: measured at the start
                active.push((a, b, rate, 0.0));
            }
        }
        let mut out = Sweep::default();
        if active.is_empty() {
            return out;
        }
        let mut q = [0.0; MAX_JOINTS];
        let mut s = 0.0;
        loop {
            for ((q, a), d) in q.iter_mut().zip(&q0).zip(&dq).take(n) {
                *q = a + s * d;
            }
            // the body frames once per instant; only the pairs due are placed
            let bodies = self.robots[robot].chain.body_poses(&q[..n]);
            let mut next = Real::INFINITY;
            for p in active.iter_mut() {
                let (a, b, rate, horizon) = *p;
                if horizon <= s {
                    let (pa, pb) = (
                        self.pose_at(a, robot, &bodies),
                        self.pose_at(b, robot, &bodies),
                    );
                    let d =
                        adapter::distance(&self.solids[a].shape, &pa, &self.solids[b].shape, &pb);
                    out.queries += 1;
                    if d <= CONTACT_TOLERANCE {
                        out.hit = Some(SweepHit {
                            s,
                            a,
                            b,
                            distance: d,
                        });
                        self.place(robot, &q[..n]);
                        return out;
                    }
                    p.3 = if rate > 0.0 {
                        s + d / rate
                    } else {
                        Real::INFINITY
                    };
                }
                next = next.min(p.3);
            }
            if next >= 1.0 {
                break;
            }
            s = next;
        }
        out
    }

    /// Solid `id` in STATION with robot `robot`'s bodies at `bodies` (in
    /// its base frame); other solids where they are.
    fn pose_at(&self, id: SolidId, robot: usize, bodies: &[Iso3]) -> Iso3 {
        match self.solids[id].carrier {
            Carrier::Body { robot: r, body } if r == robot => {
                self.robots[robot].base_in_station * bodies[body] * self.solids[id].shape_in_carrier
            }
            _ => self.solids[id].pose,
        }
    }

    /// How far solids `a` (of the moving robot) and `b` can approach each
    /// other when the robot goes by `dq` [mm]: the travel of `a` against
    /// anything else; within one robot, only the joints between their two
    /// bodies move one relative to the other (distance does not depend on
    /// the frame it is measured in).
    fn approach(&self, a: SolidId, b: SolidId, dq: &[Real]) -> Real {
        match (self.solids[a].carrier, self.solids[b].carrier) {
            (
                Carrier::Body {
                    robot: ra,
                    body: ba,
                },
                Carrier::Body {
                    robot: rb,
                    body: bb,
                },
            ) if ra == rb => {
                let (lo, hi) = (ba.min(bb), ba.max(bb));
                self.robots[ra].rate[hi][lo..hi]
                    .iter()
                    .zip(&dq[lo.min(dq.len())..hi.min(dq.len())])
                    .map(|(r, d)| r * d.abs())
                    .sum()
            }
            _ => self.travel(a, dq),
        }
    }
}
