//! Speed along the path: the caps at each knot, the s̈ allowed on each
//! interval, and the reachability pass that gives the fastest profile
//! under them.
//!
//! The profile is `b = ṡ²` at the knots, with `s̈ = a` constant on each
//! interval (so `b` is linear in `s` there: `b_{i+1} − b_i = 2·a_i·Δs_i`).
//! The acceleration of interval i must be feasible at both of its knots:
//! this is the discrete problem [`crate::optimal`] solves exactly, and the
//! pass solves by reachability (to the search's 1e-12 relative at each knot).

use crate::path::{Knot, Path};
use crate::spec::Limits;
use lm::profile::along::{self, norm_cap, norm_range};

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

/// s̈ allowed at knot `k` when ṡ² = b: both the linear and the angular
/// acceleration limits.
pub fn accel_range(k: &Knot, b: f64, lim: &Limits) -> Option<(f64, f64)> {
    far_accel_range(k, b, 0.0, lim)
}

/// s̈ allowed at knot `k` when ṡ² there is `b + 2·h·s̈` (the far knot of
/// an interval of length h from ṡ² = b): `|p1·s̈ + p2·(b + 2h·s̈)|` is
/// `|(p1 + 2h·p2)·s̈ + p2·b|`, still a norm in s̈.
pub fn far_accel_range(k: &Knot, b: f64, h: f64, lim: &Limits) -> Option<(f64, f64)> {
    let (l1, h1) = norm_range(&(k.p1 + k.p2 * (2.0 * h)), &k.p2, b, lim.acceleration)?;
    let (l2, h2) = norm_range(&(k.w1 + k.w2 * (2.0 * h)), &k.w2, b, lim.rot_acceleration)?;
    let (lo, hi) = (l1.max(l2), h1.min(h2));
    (lo <= hi).then_some((lo, hi))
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
        let s: Vec<f64> = path.knots.iter().map(|k| k.s).collect();
        along::knot_times(&s, &self.b)
    }
}

/// The fastest profile under the caps and the acceleration limits: the
/// runtime's reachability pass ([`lm::profile::along::reachable`]), the one
/// the executive's path motions use, with each interval's s̈ allowed at
/// both its knots (the far one at ṡ² = b + 2·Δs·s̈), as in [`crate::optimal`].
/// A path no profile can follow (no limit allows leaving a knot) gets the
/// profile at rest, which stalls.
pub fn pass(path: &Path, caps: &[Cap], lim: &Limits) -> Profile {
    let k = &path.knots;
    let s: Vec<f64> = k.iter().map(|k| k.s).collect();
    let caps: Vec<f64> = caps.iter().map(|c| c.b).collect();
    let range = along::at_both_knots(&s, |j, b, h| far_accel_range(&k[j], b, h, lim));
    let b = along::reachable(&s, &caps, range).unwrap_or_else(|| vec![0.0; k.len()]);
    Profile { b }
}
