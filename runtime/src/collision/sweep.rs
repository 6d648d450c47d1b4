//! The swept check of one step: a robot going in a straight joint line from
//! where it is placed to new joints, checked against every pair by
//! conservative advancement. Each pair's distance d, with the bound v of how
//! fast its two solids can approach (per unit of the step, from the motion
//! rates of the world), is safe until the step's parameter has moved by
//! d / v; the pair is measured again only there. However thin the solids
//! and fast the motion, no contact is jumped over, and a contact is found
//! within [`CONTACT_TOLERANCE`] of where it begins.
//!
//! Between steps each pair keeps a lower bound of its distance (the last
//! distance measured or box distance, less every approach bound since,
//! kept as the bound plus its channel's odometer — how far one body can
//! have moved in the other's frame, or in STATION for a solid not the
//! robot's): while that bound stays above the tolerance the pair cannot
//! touch during the step and costs one comparison — no box test and no
//! query. The bounds hold only while nothing but the
//! robot's own free steps moved (the world's `stamp`): any other placement
//! forgets them, so the hits, their place and the robot's placement are
//! the same as with every pair tested on every step.

use super::adapter;
use super::broad::{aabb_distance, may_meet};
use super::world::{Carrier, SolidId, World};
use super::CONTACT_TOLERANCE;
use crate::math::{Iso3, Real};
use crate::robot::MAX_JOINTS;

/// A pair under advancement.
#[derive(Clone, Copy, Debug)]
pub(super) struct Active {
    a: SolidId,
    b: SolidId,
    /// the bound of how fast they approach per unit of the step [mm]
    rate: Real,
    /// the step parameter up to which it is known safe
    horizon: Real,
    /// how deep it may overlap [mm]
    allow: Real,
    /// its index in the robot's pairs
    pair: usize,
    /// a lower bound of its signed distance at the step's end [mm], from
    /// its last measure
    end: Real,
}

/// The channels of relative travel of a robot's bodies: body `hi` in body
/// `lo`'s frame (`lo` < `hi`) at `hi * CHANNELS_ROW + lo`; body `hi` in
/// STATION is channel `(hi, 0)`, as the base stands still.
pub(super) const CHANNELS_ROW: usize = MAX_JOINTS + 1;

/// Past this odometer [mm] the bounds are forgotten and the odometers
/// start again from 0, so that the rounding of the sums stays far below
/// the tolerance.
const ODOMETER_RESET: Real = 1e6;

/// `1 + 8ε`: a sum of up to eight non-negative products times this is at
/// least the exact sum.
pub(super) const ROUND_UP: Real = 1.0 + 8.0 * Real::EPSILON;

/// The bound [mm] (a lower bound of a pair's signed distance plus the
/// odometer of its bodies when found, the sum rounded to nearest) above
/// which a pair whose odometer is now `odometer` is certainly more than
/// `limit` apart: the exact bound exceeds the rounded one over 1 + ε at
/// most, and `(limit + odometer)·(1 + 4ε)` over that is still above
/// `limit + odometer`. The sweep's limit is [`CONTACT_TOLERANCE`], the
/// clearance's the smallest distance found so far.
#[inline]
pub(super) fn skip_above(limit: Real, odometer: Real) -> Real {
    (limit + odometer) * (1.0 + 4.0 * Real::EPSILON)
}

/// What a robot's last free sweep left (see the module's text).
#[derive(Clone, Debug, Default)]
pub(super) struct SweepBounds {
    /// the world's stamp just after it
    stamp: u64,
    /// per pair of `pairs_of`, a lower bound of its signed distance at
    /// that placement plus its channel's odometer then [mm] (−∞ where
    /// unknown), and its channel
    bounds: Vec<(Real, usize)>,
    /// per channel, a bound of how far any point of body `hi` has moved in
    /// body `lo`'s frame over the steps since the bounds were found [mm]
    /// (the last entry, for a pair with no channel, stays +∞)
    odometer: Vec<Real>,
    /// at least the largest odometer [mm]
    spent: Real,
}

/// A checked pair's bodies: the one carrying its first solid (the moving
/// robot's), and for a pair within the robot the second's; the channel of
/// their relative travel.
#[derive(Clone, Copy, Debug)]
pub(super) struct PairBodies {
    pub(super) a: Option<usize>,
    pub(super) own: Option<usize>,
    pub(super) channel: usize,
}

/// The first contact of a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepHit {
    /// where along the step it begins, from 0 (the start) to 1 (the end)
    pub s: Real,
    pub a: SolidId,
    pub b: SolidId,
    /// the distance measured there [mm] (at most the tolerance)
    pub distance: Real,
    /// how deep the pair overlaps there [mm]: 0 for a pair allowed no
    /// penetration, beyond its allowance for one allowed some
    pub depth: Real,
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
        self.sweep_with(robot, q_end, &|a, b| (!skip(a, b)).then_some(0.0))
    }

    /// [`World::sweep`] with a rule per pair: `None` skips it, `Some(p)`
    /// lets it overlap up to `p` [mm] (an expected contact, cell.md's
    /// `max_penetration`) and stops only where it goes deeper; `Some(0)` is
    /// the ordinary check, stopping at the first touch. The penetration is
    /// advanced like the distance: the signed distance (−depth when they
    /// overlap) changes no faster than the pair's approach bound, so a
    /// pair at signed distance σ is safe for (σ + p) / bound.
    pub fn sweep_with(
        &mut self,
        robot: usize,
        q_end: &[Real],
        rule: &dyn Fn(SolidId, SolidId) -> Option<Real>,
    ) -> Sweep {
        self.sweep_with_bodies(robot, q_end, None, rule)
    }

    /// [`World::sweep_with`] given the body frames at `q_end` (base frame,
    /// `Chain::body_poses`) when the caller has them: the robot is placed
    /// there by them, without its own FK, when the step is free.
    pub fn sweep_with_bodies(
        &mut self,
        robot: usize,
        q_end: &[Real],
        bodies_end: Option<&[Iso3; MAX_JOINTS + 1]>,
        rule: &dyn Fn(SolidId, SolidId) -> Option<Real>,
    ) -> Sweep {
        let n = q_end.len().min(MAX_JOINTS);
        // the pairs' distance bounds from the last free step, if nothing
        // else moved since
        let npairs = self.pairs_of(robot).len();
        if self.sweep_bounds.len() < self.robots.len() {
            self.sweep_bounds
                .resize(self.robots.len(), SweepBounds::default());
        }
        let mut memory = std::mem::take(&mut self.sweep_bounds[robot]);
        let pair_bodies = self
            .pair_bodies
            .get(robot)
            .map_or(&[][..], |p| p.as_slice());
        if memory.stamp != self.stamp
            || memory.bounds.len() != npairs
            || memory.spent > ODOMETER_RESET
        {
            memory.bounds.clear();
            memory
                .bounds
                .extend(pair_bodies.iter().map(|p| (Real::NEG_INFINITY, p.channel)));
            memory.odometer.clear();
            memory.odometer.resize(CHANNELS_ROW * CHANNELS_ROW + 1, 0.0);
            memory.odometer[CHANNELS_ROW * CHANNELS_ROW] = Real::INFINITY;
            memory.spent = 0.0;
        }
        let mut q0 = [0.0; MAX_JOINTS];
        let mut dq = [0.0; MAX_JOINTS];
        let placed = &self.robots[robot].q;
        for (j, (a, d)) in q0.iter_mut().zip(dq.iter_mut()).take(n).enumerate() {
            *a = placed.get(j).copied().unwrap_or(q_end[j]);
            *d = q_end[j] - *a;
        }
        let dq = &dq[..n];
        let r = &self.robots[robot];
        // each channel's odometer on by the step: how far body `hi` moves
        // in body `lo`'s frame, the joints from `lo` to `hi` summed from
        // `hi` down (a pair within the robot moves only by these: the
        // distance of two rigid solids depends on their relative pose).
        // Each sum is rounded up (× (1 + 8ε) covers the rounding of its
        // eight products and sums), so the odometers never fall short.
        // With them, the bound a pair must pass to be skipped: above its
        // channel's odometer plus the tolerance, raised by 4ε for the
        // rounding of the pair's own sum (see `skip_above`).
        let mut limits = [Real::INFINITY; CHANNELS_ROW * CHANNELS_ROW + 1];
        let mut moved = [0.0; MAX_JOINTS + 1];
        let mut most: Real = 0.0;
        for (hi, row) in r.rate.iter().enumerate().take(CHANNELS_ROW) {
            let mut v = 0.0;
            let odometer = &mut memory.odometer[hi * CHANNELS_ROW..][..CHANNELS_ROW];
            let limits = &mut limits[hi * CHANNELS_ROW..][..CHANNELS_ROW];
            for lo in (0..hi).rev() {
                if lo < n {
                    v += row[lo] * dq[lo].abs();
                    odometer[lo] = (odometer[lo] + v) * ROUND_UP;
                }
                limits[lo] = skip_above(CONTACT_TOLERANCE, odometer[lo]);
            }
            // (the channel from the base has every joint below `hi`)
            moved[hi] = v;
            most = most.max(v);
        }
        memory.spent += most;
        let odometer = &memory.odometer;
        // the broad phase on the start boxes grown by how far the pair can
        // approach during the step (each grown box holds what its solid
        // sweeps)
        let mut active = std::mem::take(&mut self.active);
        active.clear();
        let mut bounds = std::mem::take(&mut memory.bounds);
        for (k, bound) in bounds.iter_mut().enumerate() {
            // the pair's bound at the step's end: its bound at the last
            // step's end less how far its channel moved in this step (how
            // far the robot's solid moves, for a solid not the robot's; how
            // far one body moves in the other's frame within the robot). A
            // pair whose bound stays above the tolerance (less the sums'
            // rounding) cannot touch during the step: one subtraction.
            let (then, channel) = *bound;
            if then > limits[channel] {
                continue;
            }
            let c = odometer[channel];
            let (a, b) = self.pairs_of(robot)[k];
            let bodies = pair_bodies[k];
            let Some(ba) = bodies.a else {
                bound.0 = Real::NEG_INFINITY;
                continue;
            };
            // the bound of how fast the pair approaches during the step,
            // exactly as the advancement has always used it
            let rate = match bodies.own {
                Some(bb) => {
                    // within one robot only the joints between the two
                    // bodies move one relative to the other
                    let (lo, hi) = (ba.min(bb), ba.max(bb).min(n));
                    let row = &r.rate[ba.max(bb)];
                    let mut v = 0.0;
                    for j in lo..hi {
                        v += row[j] * dq[j].abs();
                    }
                    v
                }
                // how far the body's points can move during the step
                None => r.rate[ba].iter().zip(dq).map(|(r, d)| r * d.abs()).sum(),
            };
            let (sa, sb) = (self.aabb(a), self.aabb(b));
            bound.0 = Real::NEG_INFINITY;
            if may_meet(&sa, rate, &sb, 0.0) {
                if let Some(allow) = rule(a, b) {
                    // horizon 0: measured at the start
                    active.push(Active {
                        a,
                        b,
                        rate,
                        horizon: 0.0,
                        allow,
                        pair: k,
                        end: Real::NEG_INFINITY,
                    });
                }
            } else {
                // the boxes bound the distance at the start
                bound.0 = aabb_distance(&sa, &sb) - rate + c;
            }
        }
        let out = self.advance(robot, &q0[..n], dq, &mut active);
        match out.hit {
            Some(h) => {
                let q: Vec<Real> = (0..n).map(|j| q0[j] + h.s * dq[j]).collect();
                self.place(robot, &q);
                // placed at the contact: the bounds are not kept
                memory.stamp = self.stamp.wrapping_sub(1);
            }
            None => {
                for p in &active {
                    let b = &mut bounds[p.pair];
                    b.0 = p.end + memory.odometer[b.1];
                }
                match bodies_end {
                    Some(bodies) => self.place_moved(robot, q_end, bodies, Some(&moved)),
                    None => self.place(robot, q_end),
                }
                memory.stamp = self.stamp;
            }
        }
        memory.bounds = bounds;
        self.sweep_bounds[robot] = memory;
        self.active = active;
        out
    }

    /// The conservative advancement of the pairs `active` over the step
    /// from `q0` (where the robot is placed) by `dq`; returns at the first
    /// contact.
    fn advance(&self, robot: usize, q0: &[Real], dq: &[Real], active: &mut [Active]) -> Sweep {
        let n = q0.len();
        let mut out = Sweep::default();
        if active.is_empty() {
            return out;
        }
        let mut q = [0.0; MAX_JOINTS];
        let mut s: Real = 0.0;
        loop {
            // the body frames once per instant (at the start the solids are
            // placed already); only the pairs due are placed
            let bodies = (s > 0.0).then(|| {
                for ((q, a), d) in q.iter_mut().zip(q0).zip(dq) {
                    *q = a + s * d;
                }
                self.robots[robot].chain.body_poses(&q[..n])
            });
            let mut next = Real::INFINITY;
            for p in active.iter_mut() {
                let Active {
                    a,
                    b,
                    rate,
                    horizon,
                    allow,
                    ..
                } = *p;
                if horizon <= s {
                    let (pa, pb) = match &bodies {
                        None => (self.pose(a), self.pose(b)),
                        Some(bodies) => (
                            self.pose_at(a, robot, bodies),
                            self.pose_at(b, robot, bodies),
                        ),
                    };
                    let (sa, sb) = (&self.solids[a].shape, &self.solids[b].shape);
                    let d = adapter::distance(sa, &pa, sb, &pb);
                    out.queries += 1;
                    // the signed distance, and whether the pair went too far
                    let (signed, depth, hit) = if d > CONTACT_TOLERANCE {
                        (d, 0.0, false)
                    } else if allow <= 0.0 {
                        (d, 0.0, true)
                    } else {
                        // (the advancement aims just past the allowance, so
                        // that a hit is at least `allow` deep)
                        let depth = adapter::penetration(sa, &pa, sb, &pb);
                        (-depth, depth, depth >= allow)
                    };
                    if hit {
                        out.hit = Some(SweepHit {
                            s,
                            a,
                            b,
                            distance: d,
                            depth,
                        });
                        return out;
                    }
                    // safe until the signed distance can reach −allow
                    // (−tolerance for an ordinary pair, as d ≤ tol stops)
                    let reach = if allow > 0.0 {
                        allow + CONTACT_TOLERANCE
                    } else {
                        0.0
                    };
                    p.horizon = if rate > 0.0 {
                        s + (signed + reach) / rate
                    } else {
                        Real::INFINITY
                    };
                    // what this measure says of the step's end
                    p.end = signed - rate * (1.0 - s);
                }
                next = next.min(p.horizon);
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
            _ => self.pose(id),
        }
    }
}
