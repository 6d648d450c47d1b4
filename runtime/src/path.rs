//! Cartesian paths of the moved frame (thesis ch. 3 §12–18): straight lines
//! on two virtual axes, circles, VIA blends and relative-table replays.
//!
//! Pure geometry and timing, like [`crate::profile`]: nothing here knows
//! about robots, LM or the executive. A path gives, at any time t [s] from
//! its start, the pose of the moved frame in STATION and its velocity and
//! acceleration (station axes): what the trajectory formatter (ch. 3 §13)
//! hands to the inverse changer n°2 (§14).
//!
//! - [`Line`]: translation along the line and rotation about one fixed
//!   axis (the shortest way), each a trapezoid, synchronised.
//! - [`Circle`]: the circle through three points, with the orientation
//!   fixed, interpolated or kept at its angle to the tangent.
//! - [`Blend`]: VIA chains of paths with velocity-continuous transitions
//!   that start when the frame enters the via point's neighbourhood.
//! - [`TableReplay`]: a `.traj` table played from the frame's pose.
//! - [`Brake`]: the frame's current twist braked at constant deceleration
//!   (the first summand of an IMMEDIAT transition).
//! - [`Stop`]: STOP CARTESIEN, the virtual axes of a line or circle braked
//!   at full deceleration along the path.

mod blend;
mod brake;
mod circle;
mod line;
mod stop;
mod table;

pub use blend::{entry_index, Blend, JointBlend, JointTrack};
pub use brake::Brake;
pub use circle::{Circle, CircleSpec};
pub use line::Line;
pub use stop::Stop;
pub use table::{TableError, TableReplay};

use crate::math::{Iso3, Real, Vec3};
use crate::profile::{AxisState, Limits, State, SyncError};

/// The moved frame at one instant: pose in STATION, and velocity and
/// acceleration of its origin and of its rotation, in STATION axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    pub pose: Iso3,
    /// [mm/s]
    pub v: Vec3,
    /// [rad/s]
    pub w: Vec3,
    /// [mm/s²]
    pub a: Vec3,
    /// [rad/s²]
    pub alpha: Vec3,
}

impl PathPoint {
    /// At rest at `pose`.
    pub fn at_rest(pose: Iso3) -> PathPoint {
        PathPoint {
            pose,
            v: Vec3::zeros(),
            w: Vec3::zeros(),
            a: Vec3::zeros(),
            alpha: Vec3::zeros(),
        }
    }
}

/// A timed path of the moved frame.
pub trait CartesianPath {
    /// [s]
    fn duration(&self) -> Real;
    /// The frame at `t` [s]; before 0 at the start, after the end at the end
    /// (the paths here all end at rest).
    fn sample(&self, t: Real) -> PathPoint;
}

/// A path driven by two virtual axes (translation-like, rotation-like),
/// which STOP CARTESIEN brakes (thesis ch. 3 §16).
pub trait VirtualPath: CartesianPath {
    /// Position and velocity of the two virtual axes at `t` [s].
    fn virtual_state(&self, t: Real) -> [AxisState; 2];
    /// The moved frame for given states of the virtual axes.
    fn point_for(&self, axes: &[State; 2]) -> PathPoint;
    /// The unscaled limits of the two axes: a stop brakes at these.
    fn braking_limits(&self) -> [Limits; 2];
}

/// Limits of the two virtual axes (unscaled; the speed coefficient C scales
/// them when a path is planned).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualLimits {
    /// the translation axis [mm/s, mm/s²]
    pub translation: Limits,
    /// the rotation axis [rad/s, rad/s²]
    pub rotation: Limits,
}

/// Why a path could not be planned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PathError {
    #[error("{0}")]
    Profile(#[from] SyncError),
    #[error("the three points of the circle are {what} (distance {distance:.6} mm)")]
    DegenerateCircle { what: &'static str, distance: Real },
    #[error("the arc angle {value} rad must be a finite positive angle")]
    BadArc { value: Real },
}

/// Sampling times of a motion of `duration` [s] at `period` [s]: every
/// period and the exact end (no sample at 0, which is the start state).
pub fn sample_times(duration: Real, period: Real) -> Vec<Real> {
    let steps = (duration / period - 1e-9).ceil().max(0.0) as usize;
    let mut out: Vec<Real> = (1..=steps)
        .map(|k| (k as Real * period).min(duration))
        .collect();
    if duration > 0.0 && out.last().is_none_or(|&t| t < duration) {
        out.push(duration);
    }
    out
}

/// Distance between two poses: translation [mm] and rotation angle [rad].
pub fn pose_distance(a: &Iso3, b: &Iso3) -> (Real, Real) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_times_end_exactly_and_skip_zero() {
        assert_eq!(sample_times(0.05, 0.02), vec![0.02, 0.04, 0.05]);
        let t = sample_times(0.06, 0.02);
        assert_eq!(t.len(), 3);
        assert!((t[2] - 0.06).abs() < 1e-15);
        assert!(sample_times(0.0, 0.02).is_empty());
    }
}
