//! Errors of the profile module, with the values that caused them.

use crate::math::Real;

/// Why a one-axis law could not be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum AxisError {
    #[error("invalid limits: velocity {velocity}, acceleration {acceleration} (both must be finite and positive)")]
    InvalidLimits { velocity: Real, acceleration: Real },
    #[error("speed coefficient {value} is outside (0, 1]")]
    InvalidSpeed { value: Real },
    #[error("{what} is not finite ({value})")]
    NotFinite { what: &'static str, value: Real },
    #[error("final velocity {velocity} exceeds the velocity limit {limit}")]
    FinalVelocityOverLimit { velocity: Real, limit: Real },
    #[error("duration {value} s is not a finite non-negative time")]
    InvalidDuration { value: Real },
    #[error("duration {requested} s is shorter than the shortest possible, {shortest} s")]
    DurationTooShort { requested: Real, shortest: Real },
    #[error("duration {requested} s cannot be taken: every duration between {from} s and {until} s is out of reach")]
    DurationBlocked {
        requested: Real,
        from: Real,
        until: Real,
    },
}

/// Why a synchronised multi-axis move could not be built.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SyncError {
    #[error("axis {axis}: {error}")]
    Axis { axis: usize, error: AxisError },
    #[error("{count} axes given, at most {max} are supported")]
    TooManyAxes { count: usize, max: usize },
    #[error("{states} axis states but {limits} axis limits")]
    CountMismatch { states: usize, limits: usize },
    #[error("speed coefficient {value} is outside (0, 1]")]
    InvalidSpeed { value: Real },
    #[error("duration {value} s is not a finite non-negative time")]
    InvalidDuration { value: Real },
    #[error("sampling period {value} s is not a finite positive time")]
    InvalidPeriod { value: Real },
    #[error("duration {requested} s is shorter than the shortest possible, {shortest} s")]
    DurationTooShort { requested: Real, shortest: Real },
    #[error("duration {requested} s cannot be taken: axis {axis} cannot take any duration between {from} s and {until} s")]
    DurationBlocked {
        requested: Real,
        axis: usize,
        from: Real,
        until: Real,
    },
}
