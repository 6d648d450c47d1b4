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
/// moving the same way, toward its goal, with the goal nearer than the distance
/// it needs to stop and restart: waiting a little longer would need a halt,
/// and a much longer wait a halt and a way back.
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
#[derive(Debug, Clone, Copy, PartialEq)]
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
        let r = Reduced::new(self, limits)?;
        Ok(r.durations())
    }

    /// The shortest law (thesis ch. 3 §6).
    pub fn shortest(&self, limits: &Limits) -> Result<Profile, AxisError> {
        let r = Reduced::new(self, limits)?;
        let durations = r.durations();
        Ok(r.profile(self, durations.shortest, durations.shortest))
    }

    /// The law that takes exactly `duration` [s] (thesis ch. 3 §7), an error
    /// with the shortest possible when it is too short, or with the interval
    /// when the axis cannot take it.
    pub fn with_duration(&self, limits: &Limits, duration: Real) -> Result<Profile, AxisError> {
        let r = Reduced::new(self, limits)?;
        let durations = r.durations();
        check_duration(&durations, duration)?;
        Ok(r.profile(self, duration, durations.shortest))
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
/// a too fast axis down to its velocity limit: from then on |v0|, |v1| <= vmax.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Reduced {
    /// Braking phase (duration [s], acceleration).
    brake: (Real, Real),
    /// Velocity after braking.
    v0: Real,
    v1: Real,
    /// Distance left after braking.
    d: Real,
    vmax: Real,
    a: Real,
}

impl Reduced {
    pub(super) fn new(mv: &AxisMove, limits: &Limits) -> Result<Self, AxisError> {
        limits.check()?;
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
        let (vmax, a) = (limits.velocity, limits.acceleration);
        let v1 = mv.to.vel;
        if v1.abs() > vmax * (1.0 + 1e-12) {
            return Err(AxisError::FinalVelocityOverLimit {
                velocity: v1,
                limit: vmax,
            });
        }
        let v1 = v1.clamp(-vmax, vmax);
        let v0 = mv.from.vel;
        let (brake, v0, braked) = if v0.abs() > vmax {
            // Ruckig does the same: full deceleration down to the limit first
            let vb = vmax.copysign(v0);
            let tb = (v0.abs() - vmax) / a;
            ((tb, -a.copysign(v0)), vb, 0.5 * (v0 + vb) * tb)
        } else {
            ((0.0, 0.0), v0, 0.0)
        };
        Ok(Self {
            brake,
            v0,
            v1,
            d: mv.to.pos - mv.from.pos - braked,
            vmax,
            a,
        })
    }

    /// Shortest time and blocked interval, braking included.
    pub(super) fn durations(&self) -> Durations {
        let core = core_durations(self.d, self.v0, self.v1, self.vmax, self.a);
        let tb = self.brake.0;
        Durations {
            shortest: core.shortest + tb,
            blocked: core.blocked.map(|b| Blocked {
                from: b.from + tb,
                until: b.until + tb,
            }),
        }
    }

    /// The law of total duration `t` (feasible; `shortest` is this move's).
    pub(super) fn profile(&self, mv: &AxisMove, total: Real, shortest: Real) -> Profile {
        let tb = self.brake.0;
        let t = (total - tb).max(0.0);
        let vc = if t <= shortest - tb + time_slack(t) {
            shortest_cruise(self.d, self.v0, self.v1, self.vmax, self.a)
        } else {
            cruise_velocity(self.d, self.v0, self.v1, t, self.vmax, self.a)
        };
        let a = self.a;
        let ramp = |from: Real, to: Real| ((to - from).abs() / a, a.copysign(to - from));
        let (t1, a1) = ramp(self.v0, vc);
        let (t3, a3) = ramp(vc, self.v1);
        let t2 = (t - t1 - t3).max(0.0);
        let start = super::AxisState {
            pos: mv.from.pos,
            vel: mv.from.vel,
        };
        Profile::from_pieces(
            start,
            [self.brake, (t1, a1), (t2, 0.0), (t3, a3)],
            total,
            mv.to,
        )
    }
}

/// Shortest time and blocked interval of a displacement `d` from `v0` to `v1`
/// with |v0|, |v1| <= vmax.
///
/// With a single ramp the axis covers `d0 = (v0+v1)/2 · |v1−v0|/a`. Beyond
/// (d >= d0) the shortest law goes up first: +a to the peak vp, −a to v1,
/// with a cruise at vmax when vp would exceed it; below, the mirror image.
fn core_durations(d: Real, v0: Real, v1: Real, vmax: Real, a: Real) -> Durations {
    let d0 = single_ramp_distance(v0, v1, a);
    let (d, v0, v1) = if d >= d0 { (d, v0, v1) } else { (-d, -v0, -v1) };
    let q = 0.5 * (v0 * v0 + v1 * v1);
    // vp² = a·d + q >= max(v0, v1)² because d >= d0
    let vp = (a * d + q).max(0.0).sqrt();
    let shortest = if vp <= vmax {
        ((vp - v0) + (vp - v1)) / a
    } else {
        d / vmax + ((vmax - v0).powi(2) + (vmax - v1).powi(2)) / (2.0 * a * vmax)
    };
    // The lowest law in time T (−a down to vl = (v0+v1−aT)/2, +a up to v1)
    // covers q/a − vl²/a; when both ends move forward it first rises above d
    // then falls back: no law fits while vl² < r² = q − a·d, i.e. for
    // T = (v0 + v1 − 2·vl)/a strictly between (v0+v1 ∓ 2r)/a.
    let blocked = if v0.min(v1) > 0.0 && a * d < q {
        let r = (q - a * d).sqrt();
        let sum = v0 + v1;
        // (sum − 2r)/a, written without the cancellation at small d
        let from = (4.0 * a * d - (v0 - v1).powi(2)) / (a * (sum + 2.0 * r));
        let from = from.max(shortest);
        let until = (sum + 2.0 * r) / a;
        (until > from).then_some(Blocked { from, until })
    } else {
        None
    };
    Durations { shortest, blocked }
}

/// Distance covered by the single ramp from `v0` to `v1` at ±a [unit].
fn single_ramp_distance(v0: Real, v1: Real, a: Real) -> Real {
    0.5 * (v0 + v1) * (v1 - v0).abs() / a
}

/// Cruise velocity of the shortest law (the peak of a triangle, or ±vmax).
fn shortest_cruise(d: Real, v0: Real, v1: Real, vmax: Real, a: Real) -> Real {
    if d >= single_ramp_distance(v0, v1, a) {
        (a * d + 0.5 * (v0 * v0 + v1 * v1))
            .max(0.0)
            .sqrt()
            .min(vmax)
    } else {
        -(-a * d + 0.5 * (v0 * v0 + v1 * v1))
            .max(0.0)
            .sqrt()
            .min(vmax)
    }
}

/// Cruise velocity vc of the law that covers `d` in exactly `t` [s]:
/// solves f(vc) = d (module doc) on the piece of f that holds it: above both
/// boundary velocities and below both, f is quadratic; between them, linear.
fn cruise_velocity(d: Real, v0: Real, v1: Real, t: Real, vmax: Real, a: Real) -> Real {
    let sum = v0 + v1;
    let vhi = (0.5 * (a * t + sum)).min(vmax);
    let vlo = (0.5 * (sum - a * t)).max(-vmax);
    let (lo, hi) = (v0.min(v1), v0.max(v1));
    let cruise = t - (hi - lo) / a;
    let d0 = single_ramp_distance(v0, v1, a);
    let vc = if d >= hi * cruise + d0 {
        upper_root(d, v0, v1, t, a)
    } else if d <= lo * cruise + d0 {
        -upper_root(-d, -v0, -v1, t, a)
    } else if cruise > 0.0 {
        (d - d0) / cruise
    } else {
        0.5 * (lo + hi)
    };
    vc.clamp(vlo.min(vhi), vhi)
}

/// Root on the rising branch of f for vc >= max(v0, v1):
/// vc² − (a·t + v0 + v1)·vc + (v0² + v1²)/2 + a·d = 0, the smaller root.
fn upper_root(d: Real, v0: Real, v1: Real, t: Real, a: Real) -> Real {
    let b = a * t + v0 + v1;
    let c = 0.5 * (v0 * v0 + v1 * v1) + a * d;
    let r = (b * b - 4.0 * c).max(0.0).sqrt();
    if b > 0.0 {
        2.0 * c / (b + r)
    } else {
        0.5 * (b - r)
    }
}
