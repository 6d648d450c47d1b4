//! The one-axis boundary problem: from `(p0, v0)` to `(p1, v1)` under
//! `|v| <= vmax`, `|a| <= amax` (thesis ch. 3 §6 "calcul temps de parcours"
//! and §7 "calcul profil de déplacement").
//!
//! Every law has the thesis' shape: a ramp at ±amax from v0 to a cruise
//! velocity vc, a cruise at vc, a ramp at ±amax from vc to v1, each possibly of
//! zero length. The acceleration magnitude is chosen first (amax, already
//! scaled by C²) and vc then follows from a second degree equation. For a
//! duration T the distance covered is
//!
//! `f(vc) = vc·T − (vc−v0)|vc−v0|/(2a) − (vc−v1)|vc−v1|/(2a)`,
//!
//! whose slope is the cruise time, so f is non-decreasing over the admissible
//! vc and each reachable distance has one law: no choice, no oscillation
//! beyond the reversal the boundary conditions force (see
//! docs/decisions-profile.md). The reachable distances in time T form the
//! interval `[f(vlo), f(vhi)]`, whose ends are convex/concave in T; hence the
//! feasible durations are `[shortest, ∞)` minus at most one open interval.

use super::{time_slack, AxisError, Limits, Profile};
use crate::math::Real;

/// Position [unit] and velocity [unit/s] of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisState {
    pub pos: Real,
    pub vel: Real,
}

impl AxisState {
    pub const fn new(pos: Real, vel: Real) -> Self {
        Self { pos, vel }
    }

    pub const fn at_rest(pos: Real) -> Self {
        Self { pos, vel: 0.0 }
    }
}

/// One axis going from one state to another.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisMove {
    pub from: AxisState,
    pub to: AxisState,
}

/// An open interval of durations [s] an axis cannot take although they are
/// longer than its shortest. It exists only when the axis starts and ends
/// moving toward its goal, with the goal nearer than the distance it needs to
/// slow to a halt and speed up again: dipping in speed stretches the move up
/// to `from`; any longer law that still covers only that distance has to go
/// backwards for a while, which takes at least `until`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blocked {
    pub from: Real,
    pub until: Real,
}

impl Blocked {
    /// Whether `t` [s] lies strictly inside, beyond rounding.
    pub fn contains(&self, t: Real) -> bool {
        t > self.from + time_slack(t) && t < self.until - time_slack(t)
    }
}

/// The durations an axis can take: `[shortest, ∞)` minus `blocked`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Durations {
    pub shortest: Real,
    pub blocked: Option<Blocked>,
}

impl Durations {
    /// Whether the axis can take exactly `t` [s].
    pub fn admits(&self, t: Real) -> bool {
        t >= self.shortest - time_slack(t) && !self.blocked.is_some_and(|b| b.contains(t))
    }

    /// The smallest feasible duration not below `t` [s].
    pub fn next_feasible(&self, t: Real) -> Real {
        let t = t.max(self.shortest);
        match self.blocked {
            Some(b) if b.contains(t) => b.until,
            _ => t,
        }
    }
}

impl AxisMove {
    pub const fn new(from: AxisState, to: AxisState) -> Self {
        Self { from, to }
    }

    /// From rest at `p0` to rest at `p1`.
    pub const fn rest_to_rest(p0: Real, p1: Real) -> Self {
        Self {
            from: AxisState::at_rest(p0),
            to: AxisState::at_rest(p1),
        }
    }

    /// The durations this move can take under `limits`.
    pub fn durations(&self, limits: &Limits) -> Result<Durations, AxisError> {
        Ok(Reduced::new(self, limits)?.durations)
    }

    /// The shortest time of this move [s] (thesis ch. 3 §6 "temps de
    /// parcours").
    pub fn shortest_time(&self, limits: &Limits) -> Result<Real, AxisError> {
        Ok(self.durations(limits)?.shortest)
    }

    /// The shortest law (thesis ch. 3 §6).
    pub fn shortest(&self, limits: &Limits) -> Result<Profile, AxisError> {
        let r = Reduced::new(self, limits)?;
        Ok(r.profile(self, r.durations.shortest))
    }

    /// The law that takes exactly `duration` [s] (thesis ch. 3 §7), an error
    /// with the shortest possible when it is too short, or with the interval
    /// when the axis cannot take it.
    pub fn with_duration(&self, limits: &Limits, duration: Real) -> Result<Profile, AxisError> {
        let r = Reduced::new(self, limits)?;
        check_duration(&r.durations, duration)?;
        Ok(r.profile(self, duration))
    }
}

/// The error, if any, for imposing `duration` on an axis with `durations`.
pub(super) fn check_duration(durations: &Durations, duration: Real) -> Result<(), AxisError> {
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(AxisError::InvalidDuration { value: duration });
    }
    if duration < durations.shortest - time_slack(duration) {
        return Err(AxisError::DurationTooShort {
            requested: duration,
            shortest: durations.shortest,
        });
    }
    match durations.blocked {
        Some(b) if b.contains(duration) => Err(AxisError::DurationBlocked {
            requested: duration,
            from: b.from,
            until: b.until,
        }),
        _ => Ok(()),
    }
}

/// The move after validation and after the braking phase, if any, that brings
/// a too fast axis down to its velocity limit (from then on |v0|, |v1| <=
/// vmax), analysed once: its durations and its shortest law's cruise
/// velocity, so that re-profiling it costs one square root at most.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Reduced {
    /// Braking phase (duration [s], acceleration).
    brake: (Real, Real),
    /// Velocities after braking.
    v0: Real,
    v1: Real,
    /// Distance left after braking.
    d: Real,
    vmax: Real,
    a: Real,
    inv_a: Real,
    /// Distance of the single ramp from v0 to v1.
    d0: Real,
    /// Cruise velocity of the shortest law.
    vc_shortest: Real,
    pub(super) durations: Durations,
}

impl Reduced {
    pub(super) fn new(mv: &AxisMove, limits: &Limits) -> Result<Self, AxisError> {
        Self::check(mv, limits)?;
        Ok(Self::analyse(mv, limits))
    }

    /// The errors `analyse` must not be given.
    pub(super) fn check(mv: &AxisMove, limits: &Limits) -> Result<(), AxisError> {
        limits.check()?;
        // one test for the usual case: a sum of finite values is finite
        let sum = mv.from.pos + mv.from.vel + mv.to.pos + mv.to.vel;
        if !sum.is_finite() {
            for (what, value) in [
                ("start position", mv.from.pos),
                ("start velocity", mv.from.vel),
                ("goal position", mv.to.pos),
                ("goal velocity", mv.to.vel),
            ] {
                if !value.is_finite() {
                    return Err(AxisError::NotFinite { what, value });
                }
            }
        }
        let (v1, vmax) = (mv.to.vel, limits.velocity);
        if v1.abs() > vmax * (1.0 + 1e-12) {
            return Err(AxisError::FinalVelocityOverLimit {
                velocity: v1,
                limit: vmax,
            });
        }
        Ok(())
    }

    /// The analysis of a move that passed `check`: built in place by
    /// synchronisation, without a `Result` to copy out of.
    #[inline(always)]
    pub(super) fn analyse(mv: &AxisMove, limits: &Limits) -> Self {
        let (vmax, a) = (limits.velocity, limits.acceleration);
        let inv_a = 1.0 / a;
        let v1 = min(max(mv.to.vel, -vmax), vmax);
        let v0 = mv.from.vel;
        let (brake, v0, braked) = if v0.abs() > vmax {
            // Ruckig does the same: full deceleration down to the limit first
            let vb = vmax.copysign(v0);
            let tb = (v0.abs() - vmax) * inv_a;
            ((tb, -a.copysign(v0)), vb, 0.5 * (v0 + vb) * tb)
        } else {
            ((0.0, 0.0), v0, 0.0)
        };
        let d = mv.to.pos - mv.from.pos - braked;
        let d0 = 0.5 * (v0 + v1) * (v1 - v0).abs() * inv_a;
        let (vc_shortest, core) = core_durations(d, v0, v1, vmax, a, inv_a, d0);
        let tb = brake.0;
        Self {
            brake,
            v0,
            v1,
            d,
            vmax,
            a,
            inv_a,
            d0,
            vc_shortest,
            durations: Durations {
                shortest: core.shortest + tb,
                blocked: core.blocked.map(|b| Blocked {
                    from: b.from + tb,
                    until: b.until + tb,
                }),
            },
        }
    }

    /// The law of `mv` (the move this was made from) of total duration
    /// `total` [s], which must be feasible.
    #[inline(always)]
    pub(super) fn profile(&self, mv: &AxisMove, total: Real) -> Profile {
        let tb = self.brake.0;
        let t = max(total - tb, 0.0);
        let vc = if total <= self.durations.shortest + time_slack(total) {
            self.vc_shortest
        } else {
            self.cruise_velocity(t)
        };
        let (a, inv_a) = (self.a, self.inv_a);
        let ramp = |from: Real, to: Real| ((to - from).abs() * inv_a, a.copysign(to - from));
        let (t1, a1) = ramp(self.v0, vc);
        let (t3, a3) = ramp(vc, self.v1);
        let t2 = max(t - t1 - t3, 0.0);
        Profile::from_pieces(
            mv.from,
            [self.brake, (t1, a1), (t2, 0.0), (t3, a3)],
            total,
            mv.to,
        )
    }

    /// Cruise velocity vc of the law that covers the distance in exactly `t`
    /// [s]: solves f(vc) = d (module doc) on the piece of f that holds it:
    /// above both boundary velocities and below both f is quadratic, between
    /// them linear.
    fn cruise_velocity(&self, t: Real) -> Real {
        let (d, v0, v1, a, d0) = (self.d, self.v0, self.v1, self.a, self.d0);
        let sum = v0 + v1;
        let vhi = min(0.5 * (a * t + sum), self.vmax);
        let vlo = max(0.5 * (sum - a * t), -self.vmax);
        let (lo, hi) = (min(v0, v1), max(v0, v1));
        let cruise = t - (hi - lo) * self.inv_a;
        // every piece computed, one picked (see `pick`)
        let above = upper_root(d, v0, v1, t, a);
        let below = -upper_root(-d, -v0, -v1, t, a);
        let between = pick(
            cruise > 0.0,
            (d - d0) / max(cruise, Real::MIN_POSITIVE),
            0.5 * (lo + hi),
        );
        let vc = pick(
            d >= hi * cruise + d0,
            above,
            pick(d <= lo * cruise + d0, below, between),
        );
        min(max(vc, min(vlo, vhi)), vhi)
    }
}

/// Cruise velocity of the shortest law, shortest time and blocked interval of
/// a displacement `d` from `v0` to `v1` with |v0|, |v1| <= vmax.
///
/// The single ramp from v0 to v1 covers `d0`. Beyond (d >= d0) the shortest
/// law goes up first: +a to the peak vp, −a to v1, with a cruise at vmax when
/// vp would exceed it; below, the mirror image.
fn core_durations(
    d: Real,
    v0: Real,
    v1: Real,
    vmax: Real,
    a: Real,
    inv_a: Real,
    d0: Real,
) -> (Real, Durations) {
    // mirrored by a sign rather than a branch (see `pick`)
    let s = pick(d >= d0, 1.0, -1.0);
    let (d, v0, v1) = (s * d, s * v0, s * v1);
    let q = 0.5 * (v0 * v0 + v1 * v1);
    // vp² = a·d + q >= max(v0, v1)² because d >= d0
    let vp = max(a * d + q, 0.0).sqrt();
    let triangle = ((vp - v0) + (vp - v1)) * inv_a;
    let cruising = (d + 0.5 * ((vmax - v0).powi(2) + (vmax - v1).powi(2)) * inv_a) / vmax;
    let shortest = pick(vp <= vmax, triangle, cruising);
    let vc = s * min(vp, vmax);
    // The lowest law in time T (−a down to vl = (v0+v1−aT)/2, +a up to v1)
    // covers q/a − vl²/a; when both ends move forward it first rises above d
    // then falls back: no law fits while vl² < r² = q − a·d, i.e. for
    // T = (v0 + v1 − 2·vl)/a strictly between (v0+v1 ∓ 2r)/a.
    let blocked = if min(v0, v1) > 0.0 && a * d < q {
        let r = (q - a * d).sqrt();
        let sum = v0 + v1;
        let until = (sum + 2.0 * r) * inv_a;
        // (sum − 2r)/a, written without the cancellation at small d
        let from = (4.0 * d - (v0 - v1).powi(2) * inv_a) / (sum + 2.0 * r);
        let from = max(from, shortest);
        (until > from).then_some(Blocked { from, until })
    } else {
        None
    };
    (vc, Durations { shortest, blocked })
}

/// Root on the rising branch of f for vc >= max(v0, v1):
/// vc² − (a·t + v0 + v1)·vc + (v0² + v1²)/2 + a·d = 0, the smaller root.
/// Written as (b − r)/2: its rounding is absolute, ~1e-16·b, which is what a
/// velocity needs (the position error stays ~1e-16·b·t).
fn upper_root(d: Real, v0: Real, v1: Real, t: Real, a: Real) -> Real {
    let b = a * t + v0 + v1;
    let c = 0.5 * (v0 * v0 + v1 * v1) + a * d;
    let r = max(b * b - 4.0 * c, 0.0).sqrt();
    0.5 * (b - r)
}

// The helpers below work on finite values (inputs are checked first), so
// they need none of std's NaN handling, and compile to one or a few
// instructions each.

/// The larger of two finite values.
#[inline(always)]
fn max(a: Real, b: Real) -> Real {
    if a > b {
        a
    } else {
        b
    }
}

/// The smaller of two finite values.
#[inline(always)]
fn min(a: Real, b: Real) -> Real {
    if a < b {
        a
    } else {
        b
    }
}

/// `if cond { a } else { b }` by bit masks: both are computed anyway, and a
/// branch the compiler might make of a select would be mispredicted as often
/// as not, one move being unlike the next.
#[inline(always)]
fn pick(cond: bool, a: Real, b: Real) -> Real {
    let mask = (cond as u64).wrapping_neg();
    Real::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}
