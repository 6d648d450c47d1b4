//! Trapezoidal velocity laws (thesis ch. 3 §6–8, §11): one-axis profiles between
//! moving states, their shortest and imposed durations, braking, and
//! synchronised multi-axis moves with the speed coefficient C (lm.md §8).
//!
//! Pure kinematics of double integrators: nothing here knows about robots or
//! LM. A joint of a free move, and the translation and rotation "virtual axes"
//! of a cartesian move, are all driven by the same one-axis law:
//! `|v| <= velocity` and `|a| <= acceleration`, with constant-acceleration
//! phases whose length may be zero (triangular profiles), found by second
//! degree equations as the thesis prescribes. Units are the caller's (mm or
//! rad for positions, per s and per s² for the limits, s for times).
//!
//! - [`AxisMove`]: from `(p0, v0)` to `(p1, v1)`; its [`Durations`] (the
//!   shortest time and the interval of longer times it cannot take) and its
//!   [`Profile`] for the shortest or an imposed duration.
//! - [`stop`]: braking to rest, at full deceleration or in a given time.
//! - [`SyncProfile`]: up to [`MAX_AXES`] axes that start and stop together.
//! - [`along`]: the fastest timing along a path abscissa under limits on
//!   (s̈, ṡ²) (the one reachability pass, backward then forward, of path
//!   motions and lmtraj).
//!
//! See docs/decisions-profile.md for the case analysis (thesis Fig. III.3).

pub mod along;
mod axis;
mod error;
mod law;
mod limits;
pub mod stop;
mod sync;

pub use axis::{AxisMove, AxisState, Blocked, Durations};
pub use error::{AxisError, SyncError};
pub use law::{Phase, Profile, State, PHASES};
pub use limits::Limits;
pub use sync::{SyncOptions, SyncProfile, Timing, MAX_AXES};

use crate::math::Real;

/// Relative slack on times [s] when deciding whether a duration is feasible, so
/// that a duration computed by one axis (say the end of its blocked interval)
/// is accepted by the same axis despite rounding.
const TIME_TOLERANCE: Real = 1e-12;

/// The slack for a time `t` [s].
fn time_slack(t: Real) -> Real {
    let t = t.abs();
    TIME_TOLERANCE * if t > 1.0 { t } else { 1.0 }
}
