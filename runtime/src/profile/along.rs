//! Timing along a path (the reachability pass, TOPP-RA's, Pham & Pham
//! 2018): the fastest speed profile along a path abscissa s under limits
//! that bound, at each knot, the path acceleration s̈ allowed for a given
//! b = ṡ².
//!
//! The discrete problem: b at knots s_0 < … < s_n, s̈ = a constant on each
//! interval (so `b_{i+1} − b_i = 2·a_i·Δs_i`), each interval's a allowed at
//! **both** its knots, b under each knot's cap. Every limit that is linear
//! in (s̈, ṡ²) fits: a joint's speed (a cap), its acceleration
//! `q'·s̈ + q''·ṡ²`, its RNEA torque `m·s̈ + c·ṡ² + g`, and the norms of a
//! cartesian acceleration `|p'·s̈ + p''·ṡ²|`. At the far knot of an interval
//! ṡ² is `b + 2·Δs·s̈`, so a limit there is still linear (or a norm) in s̈
//! for a given b at the near knot: the caller's `range(i, b)` gives the s̈
//! allowed on interval i at both its knots. lmtraj's planner and the
//! executive's path motions both time their paths with [`reachable`], the
//! one pass.

use crate::math::{Real, Vec3};

/// Most rounds of the search for the top of a knot's controllable set.
const SEARCH_ROUNDS: usize = 48;

/// Where that search stops: the bracket's width relative to its top.
const SEARCH_TOLERANCE: Real = 1e-12;

/// The fastest b = ṡ² at each knot by reachability (TOPP-RA's two
/// passes): backward, the largest b at each knot from which the rest of
/// the path can still be followed (the controllable sets, intervals from
/// 0); forward, the largest s̈ allowed on each interval that stays
/// controllable. `s` the knots' abscissae (increasing, equal neighbours
/// allowed), `caps` the largest b at each, `range(i, b)` the s̈ allowed on
/// interval i (at both its knots) when ṡ² = b at knot i (`None`: no s̈
/// is; an equal neighbour's interval: the s̈ allowed at both knots with
/// the same b). `None` when no b at the first knot is controllable.
///
/// The greedy forward choice is the time-optimal solution of the discrete
/// problem (the pointwise largest b of every feasible profile); what is
/// left is the search for each controllable set's top, to a relative
/// 1e-12 (see [`largest_margin`]).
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
        // how far inside the interval's s̈ range a step from b stays
        // (negative: none stays controllable)
        let margin = |b: Real| -> Option<Real> {
            let r = range(i, b)?;
            if ds <= 0.0 {
                return Some(next - b);
            }
            let step = ((0.0 - b) / (2.0 * ds), (next - b) / (2.0 * ds));
            Some(r.1.min(step.1) - r.0.max(step.0))
        };
        // the guess: the step from the next knot's top with the largest
        // deceleration allowed there (exact under constant limits)
        let guess = || match range(i, next) {
            Some((lo, _)) if ds > 0.0 && lo < 0.0 => Some(next - 2.0 * ds * lo),
            _ => Some(next),
        };
        top[i] = largest_margin(caps[i], guess, margin)?;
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

/// The largest b ≤ `cap` whose `margin(b)` is ≥ 0 (`None` or negative:
/// infeasible), when the feasible b are an interval from 0 (the projection
/// of a convex set) and the margin is concave on it (the smallest upper
/// bound of s̈ less the largest lower one, each a boundary of a convex set
/// in (s̈, b)): `cap` itself when it is feasible, `None` when 0 is not.
///
/// A bracket [feasible, infeasible]: around `guess` when there is one
/// (asked only when the cap is not feasible; steps of 1e-6 of it, ×16
/// each), else [0, cap]; then narrowed by false
/// position (Illinois) where both ends have a margin, by halving where the
/// infeasible end has none, until its width is 1e-12 of its top (at most 48
/// rounds). Every trial is checked, so the result is always feasible
/// whatever the margin's shape; a good guess only makes it quick.
pub fn largest_margin(
    cap: Real,
    guess: impl FnOnce() -> Option<Real>,
    margin: impl Fn(Real) -> Option<Real>,
) -> Option<Real> {
    let ok = |m: Option<Real>| m.is_some_and(|m| m >= 0.0);
    let at_cap = if cap.is_finite() { margin(cap) } else { None };
    if cap.is_finite() && ok(at_cap) {
        return Some(cap);
    }
    let at_zero = margin(0.0).filter(|&m| m >= 0.0)?;
    let (mut lo, mut f_lo) = (0.0, at_zero);
    let (mut hi, mut f_hi) = (cap, at_cap);
    match guess().filter(|&g| g > 0.0 && g < cap && g.is_finite()) {
        Some(g) => {
            let f = margin(g);
            let mut step = 1e-6 * g;
            if ok(f) {
                (lo, f_lo) = (g, f.unwrap_or(0.0));
                loop {
                    let x = g + step;
                    if x >= hi {
                        break;
                    }
                    let f = margin(x);
                    if !ok(f) {
                        (hi, f_hi) = (x, f);
                        break;
                    }
                    (lo, f_lo) = (x, f.unwrap_or(0.0));
                    step *= 16.0;
                }
            } else {
                (hi, f_hi) = (g, f);
                loop {
                    let x = g - step;
                    if x <= lo {
                        break;
                    }
                    let f = margin(x);
                    if ok(f) {
                        (lo, f_lo) = (x, f.unwrap_or(0.0));
                        break;
                    }
                    (hi, f_hi) = (x, f);
                    step *= 16.0;
                }
            }
        }
        None if !cap.is_finite() => {
            // no cap: the first infeasible power of 4
            hi = 1.0;
            f_hi = margin(hi);
            while ok(f_hi) {
                (lo, f_lo) = (hi, f_hi.unwrap_or(0.0));
                if hi >= 1e300 {
                    return Some(hi);
                }
                hi *= 4.0;
                f_hi = margin(hi);
            }
        }
        None => {}
    }
    if !hi.is_finite() {
        // a guess with no cap, feasible all the way up
        return Some(lo);
    }
    // which end the last round kept: the Illinois rule halves the margin
    // of an end kept twice, so that neither end stalls
    let mut kept_hi = None;
    // the feasible end a margin of 0 was last probed just above, and
    // whether such a probe was feasible too (a plateau: probe no more)
    let (mut probed, mut plateau) = (Real::NAN, false);
    for _ in 0..SEARCH_ROUNDS {
        if hi - lo <= SEARCH_TOLERANCE * hi {
            break;
        }
        let mid = 0.5 * (lo + hi);
        // at least half the tolerance from either end: a false position
        // that lands on the top from below is then bracketed by the next
        // round instead of stalling there
        let least = 0.5 * SEARCH_TOLERANCE * hi;
        let x = match f_hi {
            // a margin of 0 at the feasible end: the top itself (probe just
            // above it), or a plateau (a knot before a rest, where the step
            // allows one s̈ only) that says nothing (halve)
            _ if f_lo == 0.0 && probed != lo && !plateau => {
                probed = lo;
                lo + least
            }
            Some(fh) if f_lo > 0.0 && f_lo.is_finite() && fh.is_finite() && f_lo > fh => {
                lo + (hi - lo) * (f_lo / (f_lo - fh))
            }
            _ => mid,
        };
        let x = if x.is_nan() { mid } else { x };
        let x = x.clamp(lo + least, (hi - least).max(lo + least));
        let f = margin(x);
        if ok(f) {
            plateau |= probed == lo;
            (lo, f_lo) = (x, f.unwrap_or(0.0));
            if kept_hi == Some(true) {
                f_hi = f_hi.map(|m| 0.5 * m);
            }
            kept_hi = Some(true);
        } else {
            (hi, f_hi) = (x, f);
            if kept_hi == Some(false) {
                f_lo *= 0.5;
            }
            kept_hi = Some(false);
        }
    }
    Some(lo)
}

/// The largest b ≤ `cap` at which `feasible(b)` holds (the feasible b of
/// a knot are an interval from 0): `cap` itself when it is feasible, 0
/// when nothing is; by halving, to 1e-12 of the top.
pub fn largest_feasible(cap: Real, feasible: impl Fn(Real) -> bool) -> Real {
    largest_margin(cap, || None, |b| feasible(b).then_some(0.0)).unwrap_or(0.0)
}

/// The pass's `range` from one knot's: `knot(j, b, h)` is the s̈ allowed
/// at knot j when ṡ² there is b + 2·h·s̈ (h = 0: at the knot itself); an
/// interval's s̈ must be allowed at both its knots, the far one reached
/// from b at the near one over Δs.
pub fn at_both_knots<'a>(
    s: &'a [Real],
    knot: impl Fn(usize, Real, Real) -> Option<(Real, Real)> + 'a,
) -> impl Fn(usize, Real) -> Option<(Real, Real)> + 'a {
    move |i, b| {
        let near = knot(i, b, 0.0);
        match i + 1 < s.len() {
            true => intersect(near, knot(i + 1, b, s[i + 1] - s[i])),
            false => near,
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    fn grid(n: usize) -> Vec<Real> {
        (0..=n).map(|i| i as Real / n as Real).collect()
    }

    /// One axis on [0, 1] under |s̈| ≤ 2: the triangle, 2·√(1/2) s, in a
    /// few trials a knot.
    #[test]
    fn a_bare_axis_is_the_triangle() {
        let n = 1000;
        let s = grid(n);
        let mut caps = vec![1e9; n + 1];
        caps[0] = 0.0;
        caps[n] = 0.0;
        let calls = Cell::new(0usize);
        let b = reachable(&s, &caps, |_, _| {
            calls.set(calls.get() + 1);
            Some((-2.0, 2.0))
        })
        .unwrap();
        let t = knot_times(&s, &b).unwrap();
        assert!((t[n] - 2.0 * 0.5f64.sqrt()).abs() < 1e-9, "{}", t[n]);
        assert!(calls.get() <= 8 * n, "{} range calls", calls.get());
        // no cap at all: the same triangle
        let mut caps = vec![Real::INFINITY; n + 1];
        caps[0] = 0.0;
        caps[n] = 0.0;
        let b = reachable(&s, &caps, |_, _| Some((-2.0, 2.0))).unwrap();
        let t = knot_times(&s, &b).unwrap();
        assert!((t[n] - 2.0 * 0.5f64.sqrt()).abs() < 1e-9, "{}", t[n]);
    }

    /// A norm limit whose allowed s̈ shrinks as ṡ² grows, at both knots of
    /// each interval (the far one at b + 2·Δs·s̈): every interval's s̈ is
    /// allowed at both its knots, and the tops match an 80-round bisection
    /// of the same sets to 1e-11.
    #[test]
    fn both_knots_hold_and_the_tops_match_a_bisection() {
        let n = 400;
        let s = grid(n);
        // |p1(s)·a + p2(s)·b| ≤ 1000 along a curve of varying curvature
        let p1 = |i: usize| Vec3::new(1.0, 0.2 * s[i], 0.0);
        let p2 = |i: usize| Vec3::new(0.0, 2.0 + 30.0 * (3.0 * s[i]).sin().powi(2), 0.0);
        let lim = 1000.0;
        let at =
            |j: usize, b: Real, h: Real| norm_range(&(p1(j) + p2(j) * (2.0 * h)), &p2(j), b, lim);
        let range = |i: usize, b: Real| intersect(at(i, b, 0.0), at(i + 1, b, s[i + 1] - s[i]));
        let mut caps: Vec<Real> = (0..=n)
            .map(|i| norm_cap(&p1(i), &p2(i), lim) * (1.0 - 1e-12))
            .collect();
        caps[0] = 0.0;
        caps[n] = 0.0;
        let b = reachable(&s, &caps, range).unwrap();
        for i in 0..n {
            let a = (b[i + 1] - b[i]) / (2.0 * (s[i + 1] - s[i]));
            for (j, bj) in [(i, b[i]), (i + 1, b[i + 1])] {
                let x = (p1(j) * a + p2(j) * bj).norm();
                assert!(x <= lim * (1.0 + 1e-9), "interval {i} knot {j}: {x}");
            }
        }
        // the same controllable tops by plain bisection
        let mut top = vec![0.0; n + 1];
        for i in (0..n).rev() {
            let ds = s[i + 1] - s[i];
            let feasible = |x: Real| {
                let step = Some((-x / (2.0 * ds), (top[i + 1] - x) / (2.0 * ds)));
                intersect(range(i, x), step).is_some()
            };
            let (mut lo, mut hi) = (0.0, caps[i]);
            if feasible(hi) {
                lo = hi;
            }
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if feasible(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            top[i] = lo;
        }
        let (mut worst, mut total) = (0, 0);
        for i in 0..=n {
            assert!(b[i] <= top[i] * (1.0 + 1e-11) + 1e-300, "knot {i}");
            let calls = Cell::new(0usize);
            let ds = if i < n { s[i + 1] - s[i] } else { 1.0 };
            if i < n {
                let next = top[i + 1];
                let got = largest_margin(
                    caps[i],
                    || range(i, next).map(|r| next - 2.0 * ds * r.0.min(0.0)),
                    |x| {
                        calls.set(calls.get() + 1);
                        let r = range(i, x)?;
                        let step = (-x / (2.0 * ds), (next - x) / (2.0 * ds));
                        Some(r.1.min(step.1) - r.0.max(step.0))
                    },
                )
                .unwrap();
                assert!(
                    (got - top[i]).abs() <= 1e-11 * top[i].max(1e-300),
                    "knot {i}: {got} vs {}",
                    top[i]
                );
                worst = worst.max(calls.get());
                total += calls.get();
            }
        }
        eprintln!("search trials: {total} for {n} knots, at most {worst}");
        assert!(
            worst <= 60 && total <= 10 * n,
            "{total} trials, at most {worst}"
        );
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
        assert!((largest_feasible(10.0, |b| b <= 3.0) - 3.0).abs() < 1e-11);
        assert_eq!(largest_feasible(10.0, |b| b > 20.0), 0.0);
    }
}
