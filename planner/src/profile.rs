//! Speed along the path: the caps at each knot and the forward–backward
//! pass that gives the fastest profile under them.
//!
//! The profile is `b = ṡ²` at the knots, with `s̈ = a` constant on each
//! interval (so `b` is linear in `s` there: `b_{i+1} − b_i = 2·a_i·Δs_i`).
//! The acceleration of interval i must be feasible at both of its knots:
//! this is the discrete problem [`crate::optimal`] solves exactly, and the
//! pass is a feasible point of it.

use crate::path::{Knot, Path};
use crate::spec::Limits;
use lm::math::Vec3;

/// What bounds the speed at a knot (the smallest of the caps).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CapReason {
    /// V itself: nothing lowers the speed.
    Wanted,
    /// |v| ≤ VITESSE.
    Speed,
    /// |ω| ≤ VITESSE_ANGULAIRE.
    AngularSpeed,
    /// The normal (centripetal) part of |a| or |α| alone reaches the limit.
    Curvature,
    /// The motion is at rest here (start, end, corner).
    Stop,
}

/// The largest b at a knot, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cap {
    pub b: f64,
    pub reason: CapReason,
}

/// Interval of s̈ allowed by `|q1·a + q2·b| ≤ lim`, or None.
fn norm_range(q1: &Vec3, q2: &Vec3, b: f64, lim: f64) -> Option<(f64, f64)> {
    if lim.is_infinite() {
        return Some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let aa = q1.norm_squared();
    let bb = q1.dot(q2) * b;
    let cc = q2.norm_squared() * b * b - lim * lim;
    if aa <= 1e-300 {
        return (cc <= 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let disc = bb * bb - aa * cc;
    if disc < 0.0 {
        return None;
    }
    let r = disc.sqrt();
    Some(((-bb - r) / aa, (-bb + r) / aa))
}

/// s̈ allowed at knot `k` when ṡ² = b: both the linear and the angular
/// acceleration limits.
pub fn accel_range(k: &Knot, b: f64, lim: &Limits) -> Option<(f64, f64)> {
    let (l1, h1) = norm_range(&k.p1, &k.p2, b, lim.acceleration)?;
    let (l2, h2) = norm_range(&k.w1, &k.w2, b, lim.rot_acceleration)?;
    let (lo, hi) = (l1.max(l2), h1.min(h2));
    (lo <= hi).then_some((lo, hi))
}

/// Largest b for which `|q1·a + q2·b| ≤ lim` has a solution.
fn norm_cap(q1: &Vec3, q2: &Vec3, lim: f64) -> f64 {
    let aa = q1.norm_squared();
    let perp = if aa > 1e-300 {
        *q2 - *q1 * (q1.dot(q2) / aa)
    } else {
        *q2
    };
    let n = perp.norm();
    if n <= 1e-300 {
        f64::INFINITY
    } else {
        lim / n
    }
}

/// The caps on b at every knot.
pub fn caps(path: &Path, lim: &Limits) -> Vec<Cap> {
    path.knots
        .iter()
        .map(|k| {
            if k.stop {
                return Cap {
                    b: 0.0,
                    reason: CapReason::Stop,
                };
            }
            let mut cap = Cap {
                b: k.v_wanted * k.v_wanted,
                reason: CapReason::Wanted,
            };
            let mut lower = |b: f64, reason| {
                if b < cap.b * (1.0 - 1e-9) {
                    cap = Cap { b, reason };
                }
            };
            let (pn, wn) = (k.p1.norm_squared(), k.w1.norm_squared());
            if pn > 1e-300 {
                lower(lim.speed * lim.speed / pn, CapReason::Speed);
            }
            if wn > 1e-300 && lim.rot_speed.is_finite() {
                lower(lim.rot_speed * lim.rot_speed / wn, CapReason::AngularSpeed);
            }
            let ca = norm_cap(&k.p1, &k.p2, lim.acceleration);
            let cr = if lim.rot_acceleration.is_finite() {
                norm_cap(&k.w1, &k.w2, lim.rot_acceleration)
            } else {
                f64::INFINITY
            };
            // Just inside, so that the range at the cap is never empty by
            // rounding.
            let mut c = ca.min(cr) * (1.0 - 1e-12);
            if c.is_finite() && accel_range(k, c, lim).is_none() {
                // Both limits bind with different optimal s̈: bisect.
                let (mut lo, mut hi) = (0.0, c);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if accel_range(k, mid, lim).is_some() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                c = lo;
            }
            lower(c, CapReason::Curvature);
            cap
        })
        .collect()
}

/// A time parameterisation on the knots.
#[derive(Clone, Debug)]
pub struct Profile {
    /// ṡ² at each knot.
    pub b: Vec<f64>,
}

impl Profile {
    /// Time at each knot [s]; `None` when the motion would stall (two
    /// consecutive knots at rest with distance between them).
    pub fn times(&self, path: &Path) -> Option<Vec<f64>> {
        let mut t = Vec::with_capacity(self.b.len());
        t.push(0.0);
        let mut now = 0.0;
        for i in 0..self.b.len() - 1 {
            let ds = path.knots[i + 1].s - path.knots[i].s;
            if ds > 0.0 {
                let v = self.b[i].max(0.0).sqrt() + self.b[i + 1].max(0.0).sqrt();
                if v <= 0.0 {
                    return None;
                }
                now += 2.0 * ds / v;
            }
            t.push(now);
        }
        Some(t)
    }
}

/// The fastest profile under the caps by one forward and one backward
/// sweep (each the limiting acceleration from rest, kept under the caps),
/// then their minimum.
pub fn forward_backward(path: &Path, caps: &[Cap], lim: &Limits) -> Profile {
    let k = &path.knots;
    let n = k.len();
    let hi = |i: usize, b: f64| accel_range(&k[i], b, lim).map_or(0.0, |r| r.1);
    let lo = |i: usize, b: f64| accel_range(&k[i], b, lim).map_or(0.0, |r| r.0);
    let mut fwd = vec![0.0; n];
    fwd[0] = caps[0].b;
    for i in 0..n - 1 {
        let ds = k[i + 1].s - k[i].s;
        if ds <= 0.0 {
            fwd[i + 1] = fwd[i].min(caps[i + 1].b);
            continue;
        }
        let mut a = hi(i, fwd[i]).max(0.0);
        let mut next = (fwd[i] + 2.0 * ds * a).min(caps[i + 1].b);
        // The same s̈ must be allowed at the far knot too; the allowed
        // maximum falls as b grows, so a few rounds settle it from above.
        for _ in 0..4 {
            let a_far = hi(i + 1, next);
            if a_far >= a {
                break;
            }
            a = a_far.max(0.0);
            next = (fwd[i] + 2.0 * ds * a).min(caps[i + 1].b);
        }
        fwd[i + 1] = next;
    }
    let mut b = vec![0.0; n];
    b[n - 1] = caps[n - 1].b.min(fwd[n - 1]);
    let mut bwd = caps[n - 1].b;
    for i in (0..n - 1).rev() {
        let ds = k[i + 1].s - k[i].s;
        let prev = if ds <= 0.0 {
            bwd.min(caps[i].b)
        } else {
            let mut a = lo(i + 1, bwd).min(0.0);
            let mut prev = (bwd - 2.0 * ds * a).min(caps[i].b);
            for _ in 0..4 {
                let a_near = lo(i, prev);
                if a_near <= a {
                    break;
                }
                a = a_near.min(0.0);
                prev = (bwd - 2.0 * ds * a).min(caps[i].b);
            }
            prev
        };
        bwd = prev;
        b[i] = bwd.min(fwd[i]);
    }
    Profile { b }
}
