//! The current velocity of the moved frame braked at constant deceleration
//! (thesis ch. 3 §12 steps 3–4, VTD/VRD): the first summand of an IMMEDIAT
//! transition, whatever the running motion was (a line, a circle, a VIA
//! chain, a table, a free move). The origin goes straight on along its
//! velocity and the frame turns about its angular velocity's fixed axis,
//! both slowing down linearly to rest in one duration.

use super::{CartesianPath, PathPoint};
use crate::math::{Iso3, Real, Rot3, Vec3};

/// The twist `(v, ω)` of a frame at `start` brought to rest in `duration`.
#[derive(Clone, Debug)]
pub struct Brake {
    start: Iso3,
    /// [mm/s]
    v: Vec3,
    /// [rad/s]
    w: Vec3,
    /// [s]
    duration: Real,
}

impl Brake {
    /// The braking of the twist `(v, w)` at `start` that decelerates the
    /// translation by at most `acceleration` [mm/s²] and the rotation by at
    /// most `rot_acceleration` [rad/s²]: the longer of the two times, so both
    /// stop together (the frame keeps its direction of travel).
    pub fn within(
        start: Iso3,
        v: Vec3,
        w: Vec3,
        acceleration: Real,
        rot_acceleration: Real,
    ) -> Brake {
        let time = |speed: Real, a: Real| if speed > 0.0 { speed / a } else { 0.0 };
        let duration = time(v.norm(), acceleration).max(time(w.norm(), rot_acceleration));
        Brake {
            start,
            v,
            w,
            duration,
        }
    }

    /// The same twist braked in `duration` [s] instead (a gentler braking).
    pub fn lasting(&self, duration: Real) -> Brake {
        Brake {
            duration,
            ..self.clone()
        }
    }

    /// Where it ends, at rest.
    pub fn end(&self) -> Iso3 {
        self.sample(self.duration).pose
    }
}

impl CartesianPath for Brake {
    fn duration(&self) -> Real {
        self.duration
    }

    fn sample(&self, t: Real) -> PathPoint {
        let d = self.duration;
        if d <= 0.0 {
            return PathPoint::at_rest(self.start);
        }
        let tau = t.clamp(0.0, d);
        // the distance travelled as a fraction of the initial speed's, and
        // the speed left: s(τ) = τ − τ²/2d, ṡ = 1 − τ/d
        let s = tau - tau * tau / (2.0 * d);
        let rate = 1.0 - tau / d;
        let turn = Rot3::from_scaled_axis(self.w * s);
        let pose = Iso3::from_parts(
            (self.start.translation.vector + self.v * s).into(),
            turn * self.start.rotation,
        );
        if tau >= d {
            return PathPoint::at_rest(pose);
        }
        PathPoint {
            pose,
            v: self.v * rate,
            w: self.w * rate,
            a: -self.v / d,
            alpha: -self.w / d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::trsf;

    #[test]
    fn keeps_the_twist_at_its_start_and_stops_within_its_decelerations() {
        let start = trsf(100.0, 0.0, 50.0, 0.1, 0.2, 0.3);
        let (v, w) = (Vec3::new(300.0, -400.0, 0.0), Vec3::new(0.0, 0.0, 0.5));
        let b = Brake::within(start, v, w, 1000.0, 10.0);
        // translation: 500 mm/s at 1000 mm/s² is 0.5 s, rotation 0.05 s
        assert!((b.duration() - 0.5).abs() < 1e-12);
        let p0 = b.sample(0.0);
        assert!((p0.v - v).norm() < 1e-12 && (p0.w - w).norm() < 1e-12);
        assert!(p0.a.norm() <= 1000.0 * (1.0 + 1e-12));
        assert!(p0.alpha.norm() <= 10.0);
        // the distance of a linear stop: v·d/2, straight on
        let end = b.end();
        let moved = end.translation.vector - start.translation.vector;
        assert!((moved - v * 0.25).norm() < 1e-9, "{moved}");
        assert!((end.rotation.angle_to(&start.rotation) - 0.125).abs() < 1e-9);
        // velocities are the derivative of the poses
        let h = 1e-6;
        let (a, c) = (b.sample(0.2), b.sample(0.2 + h));
        let dv = (c.pose.translation.vector - a.pose.translation.vector) / h;
        assert!((dv - a.v).norm() < 1e-3, "{dv} {}", a.v);
        let dw = (c.pose.rotation * a.pose.rotation.inverse()).scaled_axis() / h;
        assert!((dw - a.w).norm() < 1e-6);
    }

    #[test]
    fn a_frame_at_rest_needs_no_braking() {
        let b = Brake::within(Iso3::identity(), Vec3::zeros(), Vec3::zeros(), 1.0, 1.0);
        assert_eq!(b.duration(), 0.0);
        assert_eq!(b.sample(1.0).pose, Iso3::identity());
    }
}
