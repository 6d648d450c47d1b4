//! Timing along a path (the forward–backward pass): the fastest speed
//! profile along a path abscissa s under limits that bound, at each knot,
//! the path acceleration s̈ allowed for a given b = ṡ².
//!
//! The discrete problem: b at knots s_0 < … < s_n, s̈ = a constant on each
//! interval (so `b_{i+1} − b_i = 2·a_i·Δs_i`), each interval's a allowed at
//! **both** its knots, b under each knot's cap. Every limit that is linear
//! in (s̈, ṡ²) fits: a joint's speed (a cap), its acceleration
//! `q'·s̈ + q''·ṡ²`, its RNEA torque `m·s̈ + c·ṡ² + g`, and the norms of a
//! cartesian acceleration `|p'·s̈ + p''·ṡ²|`. The pass is a feasible point:
//! forward from the first knot with the largest a, backward from the last
//! with the most negative, then their minimum. lmtraj's planner and the
//! executive's path motions both time their paths with it.

use crate::math::{Real, Vec3};

/// How the pass settles each interval's acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassOptions {
    /// Rounds of the fixed point that lowers an interval's a until it is
    /// also allowed at the far knot (the allowed maximum falls as b grows).
    pub rounds: usize,
}

impl Default for PassOptions {
    /// Four rounds: what lmtraj's tables were planned with.
    fn default() -> Self {
        PassOptions { rounds: 4 }
    }
}

/// The fastest b = ṡ² at each knot: `s` the knots' abscissae (increasing,
/// equal neighbours allowed), `caps` the largest b at each, `range(i, b)`
/// the s̈ allowed at knot i when ṡ² = b (`None`: no s̈ is).
pub fn forward_backward(
    s: &[Real],
    caps: &[Real],
    range: impl Fn(usize, Real) -> Option<(Real, Real)>,
    options: &PassOptions,
) -> Vec<Real> {
    let n = s.len();
    if n == 0 {
        return Vec::new();
    }
    let hi = |i: usize, b: Real| range(i, b).map_or(0.0, |r| r.1);
    let lo = |i: usize, b: Real| range(i, b).map_or(0.0, |r| r.0);
    let mut fwd = vec![0.0; n];
    fwd[0] = caps[0];
    for i in 0..n - 1 {
        let ds = s[i + 1] - s[i];
        if ds <= 0.0 {
            fwd[i + 1] = fwd[i].min(caps[i + 1]);
            continue;
        }
        let mut a = hi(i, fwd[i]).max(0.0);
        let mut next = (fwd[i] + 2.0 * ds * a).min(caps[i + 1]);
        // The same s̈ must be allowed at the far knot too.
        for _ in 0..options.rounds {
            let a_far = hi(i + 1, next);
            if a_far >= a {
                break;
            }
            a = a_far.max(0.0);
            next = (fwd[i] + 2.0 * ds * a).min(caps[i + 1]);
        }
        fwd[i + 1] = next;
    }
    let mut b = vec![0.0; n];
    b[n - 1] = caps[n - 1].min(fwd[n - 1]);
    let mut bwd = caps[n - 1];
    for i in (0..n - 1).rev() {
        let ds = s[i + 1] - s[i];
        let prev = if ds <= 0.0 {
            bwd.min(caps[i])
        } else {
            let mut a = lo(i + 1, bwd).min(0.0);
            let mut prev = (bwd - 2.0 * ds * a).min(caps[i]);
            for _ in 0..options.rounds {
                let a_near = lo(i, prev);
                if a_near <= a {
                    break;
                }
                a = a_near.min(0.0);
                prev = (bwd - 2.0 * ds * a).min(caps[i]);
            }
            prev
        };
        bwd = prev;
        b[i] = bwd.min(fwd[i]);
    }
    b
}

/// The fastest b = ṡ² at each knot by reachability (TOPP-RA's two
/// passes, Pham & Pham 2018): backward, the largest b at each knot from
/// which the rest of the path can still be followed (the controllable
/// sets, intervals from 0, by bisection); forward, the largest s̈ allowed
/// at the near knot that stays controllable. Each interval's s̈ is allowed
/// at its near knot (collocation): a caller that needs the far knot too
/// checks the result and lowers its limits. `None` when no b at the first
/// knot is controllable.
pub fn reachable(
    s: &[Real],
    caps: &[Real],
    range: impl Fn(usize, Real) -> Option<(Real, Real)>,
) -> Option<Vec<Real>> {
    let n = s.len();
    if n == 0 {
        return Some(Vec::new());
    }
    let mut top = vec![0.0; n];
    top[n - 1] = caps[n - 1];
    for i in (0..n - 1).rev() {
        let ds = s[i + 1] - s[i];
        let next = top[i + 1];
        let feasible = |b: Real| {
            if ds <= 0.0 {
                return b <= next && range(i, b).is_some();
            }
            let step = Some(((0.0 - b) / (2.0 * ds), (next - b) / (2.0 * ds)));
            intersect(range(i, b), step).is_some()
        };
        if !feasible(0.0) {
            return None;
        }
        top[i] = largest_feasible(caps[i], feasible);
    }
    let mut b = vec![0.0; n];
    b[0] = top[0];
    for i in 0..n - 1 {
        let ds = s[i + 1] - s[i];
        if ds <= 0.0 {
            b[i + 1] = b[i].min(top[i + 1]);
            continue;
        }
        let step = ((0.0 - b[i]) / (2.0 * ds), (top[i + 1] - b[i]) / (2.0 * ds));
        let a = match intersect(range(i, b[i]), Some(step)) {
            Some((_, hi)) => hi,
            // only by rounding at the edge of the controllable set
            None => step.0.max(step.1.min(0.0)),
        };
        b[i + 1] = (b[i] + 2.0 * ds * a).clamp(0.0, top[i + 1]);
    }
    Some(b)
}

/// Time at each knot [s] of the profile `b` on knots `s` (from 0); `None`
/// when the motion would stall (two consecutive knots at rest with distance
/// between them).
pub fn knot_times(s: &[Real], b: &[Real]) -> Option<Vec<Real>> {
    let mut t = Vec::with_capacity(b.len());
    if b.is_empty() {
        return Some(t);
    }
    t.push(0.0);
    let mut now = 0.0;
    for i in 0..b.len() - 1 {
        let ds = s[i + 1] - s[i];
        if ds > 0.0 {
            let v = b[i].max(0.0).sqrt() + b[i + 1].max(0.0).sqrt();
            if v <= 0.0 {
                return None;
            }
            now += 2.0 * ds / v;
        }
        t.push(now);
    }
    Some(t)
}

/// Interval of s̈ allowed by `|q1·a + q2·b| ≤ lim`, or None.
pub fn norm_range(q1: &Vec3, q2: &Vec3, b: Real, lim: Real) -> Option<(Real, Real)> {
    if lim.is_infinite() {
        return Some((Real::NEG_INFINITY, Real::INFINITY));
    }
    let aa = q1.norm_squared();
    let bb = q1.dot(q2) * b;
    let cc = q2.norm_squared() * b * b - lim * lim;
    if aa <= 1e-300 {
        return (cc <= 0.0).then_some((Real::NEG_INFINITY, Real::INFINITY));
    }
    let disc = bb * bb - aa * cc;
    if disc < 0.0 {
        return None;
    }
    let r = disc.sqrt();
    Some(((-bb - r) / aa, (-bb + r) / aa))
}

/// Largest b for which `|q1·a + q2·b| ≤ lim` has a solution.
pub fn norm_cap(q1: &Vec3, q2: &Vec3, lim: Real) -> Real {
    let aa = q1.norm_squared();
    let perp = if aa > 1e-300 {
        *q2 - *q1 * (q1.dot(q2) / aa)
    } else {
        *q2
    };
    let n = perp.norm();
    if n <= 1e-300 {
        Real::INFINITY
    } else {
        lim / n
    }
}

/// Interval of s̈ allowed by `lo ≤ c1·a + c2·b + c0 ≤ hi`, or None.
pub fn linear_range(
    c1: Real,
    c2: Real,
    c0: Real,
    b: Real,
    lo: Real,
    hi: Real,
) -> Option<(Real, Real)> {
    let rest = c2 * b + c0;
    if c1.abs() <= 1e-300 {
        return (rest >= lo && rest <= hi).then_some((Real::NEG_INFINITY, Real::INFINITY));
    }
    let (x, y) = ((lo - rest) / c1, (hi - rest) / c1);
    Some(if c1 > 0.0 { (x, y) } else { (y, x) })
}

/// The intersection of two ranges of s̈.
pub fn intersect(a: Option<(Real, Real)>, b: Option<(Real, Real)>) -> Option<(Real, Real)> {
    let ((l1, h1), (l2, h2)) = (a?, b?);
    let (lo, hi) = (l1.max(l2), h1.min(h2));
    (lo <= hi).then_some((lo, hi))
}

/// The largest b ≤ `cap` at which `feasible(b)` holds, by bisection from 0
/// (the feasible b of a knot are an interval from 0: the projection of a
/// convex set); `cap` itself when it is feasible, 0 when nothing is.
pub fn largest_feasible(cap: Real, feasible: impl Fn(Real) -> bool) -> Real {
    if cap.is_finite() && feasible(cap) {
        return cap;
    }
    if !feasible(0.0) {
        return 0.0;
    }
    let mut hi = if cap.is_finite() { cap } else { 1.0 };
    if !cap.is_finite() {
        while feasible(hi) && hi < 1e300 {
            hi *= 4.0;
        }
    }
    let mut lo = 0.0;
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if feasible(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One axis on [0, 1] under |s̈| ≤ 2: the triangle, 2·√(1/2) s.
    #[test]
    fn a_bare_axis_is_the_triangle() {
        let n = 1000;
        let s: Vec<Real> = (0..=n).map(|i| i as Real / n as Real).collect();
        let mut caps = vec![Real::INFINITY; n + 1];
        caps[0] = 0.0;
        caps[n] = 0.0;
        let b = forward_backward(&s, &caps, |_, _| Some((-2.0, 2.0)), &PassOptions::default());
        let t = knot_times(&s, &b).unwrap();
        assert!((t[n] - 2.0 * 0.5f64.sqrt()).abs() < 1e-9, "{}", t[n]);
    }

    #[test]
    fn reachability_gives_the_triangle_too() {
        let n = 1000;
        let s: Vec<Real> = (0..=n).map(|i| i as Real / n as Real).collect();
        let mut caps = vec![1e9; n + 1];
        caps[0] = 0.0;
        caps[n] = 0.0;
        let b = reachable(&s, &caps, |_, _| Some((-2.0, 2.0))).unwrap();
        let t = knot_times(&s, &b).unwrap();
        assert!((t[n] - 2.0 * 0.5f64.sqrt()).abs() < 1e-6, "{}", t[n]);
    }

    #[test]
    fn linear_ranges_turn_with_the_sign_of_the_coefficient() {
        assert_eq!(
            linear_range(2.0, 0.0, 0.0, 1.0, -4.0, 4.0),
            Some((-2.0, 2.0))
        );
        assert_eq!(
            linear_range(-2.0, 1.0, 0.0, 1.0, -4.0, 4.0),
            Some((-1.5, 2.5))
        );
        assert_eq!(linear_range(0.0, 1.0, 0.0, 5.0, -4.0, 4.0), None);
        assert!((largest_feasible(Real::INFINITY, |b| b <= 3.0) - 3.0).abs() < 1e-9);
    }
}
