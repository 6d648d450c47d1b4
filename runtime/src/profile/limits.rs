//! Velocity and acceleration limits of one axis, and the speed coefficient C
//! that scales them (lm.md §8: velocities × C, accelerations × C², so every
//! rest-to-rest time is divided by C).

use super::AxisError;
use crate::math::Real;

/// Symmetric limits of one axis: `|v| <= velocity`, `|a| <= acceleration`
/// [unit/s, unit/s²].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub velocity: Real,
    pub acceleration: Real,
}

impl Limits {
    /// Checked limits: both finite and positive.
    pub fn new(velocity: Real, acceleration: Real) -> Result<Self, AxisError> {
        let limits = Self {
            velocity,
            acceleration,
        };
        limits.check()?;
        Ok(limits)
    }

    /// The fields are public, so every law checks them again.
    pub fn check(&self) -> Result<(), AxisError> {
        // false for NaN too
        let ok = |x: Real| x > 0.0 && x < Real::INFINITY;
        if ok(self.velocity) && ok(self.acceleration) {
            Ok(())
        } else {
            Err(AxisError::InvalidLimits {
                velocity: self.velocity,
                acceleration: self.acceleration,
            })
        }
    }

    /// The limits under speed coefficient `speed` in (0, 1]: the thesis chooses
    /// the acceleration from the coefficient first (ch. 3 §6), as C², so
    /// that the whole law is the C = 1 law played 1/C times slower.
    pub fn scaled(&self, speed: Real) -> Result<Self, AxisError> {
        check_speed(speed)?;
        self.check()?;
        Ok(Self {
            velocity: self.velocity * speed,
            acceleration: self.acceleration * speed * speed,
        })
    }
}

/// C must lie in (0, 1] (lm.md §8).
pub(super) fn check_speed(speed: Real) -> Result<(), AxisError> {
    if speed > 0.0 && speed <= 1.0 {
        Ok(())
    } else {
        Err(AxisError::InvalidSpeed { value: speed })
    }
}
