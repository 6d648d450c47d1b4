//! Braking to rest with the goal left free (thesis ch. 3 §11 STOP LIBRE,
//! §16 STOP CARTESIEN, and the braking of the previous segment's virtual axes
//! in a cartesian move, ch. 3 §12 step 4): at full deceleration, or at the
//! constant deceleration that stops in a given time, so that several axes
//! stopped together all halt at the same instant.

use super::{time_slack, AxisError, AxisState, Limits, Profile};
use crate::math::Real;

/// Time to stop from velocity `vel` at full deceleration [s].
pub fn shortest_time(vel: Real, limits: &Limits) -> Result<Real, AxisError> {
    limits.check()?;
    if !vel.is_finite() {
        return Err(AxisError::NotFinite {
            what: "start velocity",
            value: vel,
        });
    }
    Ok(vel.abs() / limits.acceleration)
}

/// Stop as fast as the acceleration limit allows (also from above the
/// velocity limit).
pub fn at_full_deceleration(from: AxisState, limits: &Limits) -> Result<Profile, AxisError> {
    let t = shortest_time(from.vel, limits)?;
    Ok(braking(from, t))
}

/// Stop in exactly `duration` [s] at constant deceleration (thesis §11:
/// D_i = V_Ci / T), an error when even full deceleration takes longer.
pub fn within(from: AxisState, limits: &Limits, duration: Real) -> Result<Profile, AxisError> {
    let shortest = shortest_time(from.vel, limits)?;
    if !from.pos.is_finite() {
        return Err(AxisError::NotFinite {
            what: "start position",
            value: from.pos,
        });
    }
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(AxisError::InvalidDuration { value: duration });
    }
    if duration < shortest - time_slack(duration) {
        return Err(AxisError::DurationTooShort {
            requested: duration,
            shortest,
        });
    }
    Ok(braking(from, duration.max(shortest)))
}

/// Constant deceleration from `from` to rest in `t` [s].
fn braking(from: AxisState, t: Real) -> Profile {
    let acc = if t > 0.0 { -from.vel / t } else { 0.0 };
    let end = AxisState::at_rest(from.pos + 0.5 * from.vel * t);
    let none = (0.0, 0.0);
    Profile::from_pieces(from, [none, none, none, (t, acc)], t, end)
}
