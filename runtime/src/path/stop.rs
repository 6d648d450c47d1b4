//! STOP CARTESIEN (thesis ch. 3 §16): the virtual axes of the current
//! segment are given full deceleration while their geometry is kept, so
//! the frame halts on the segment's own path (on the line, on the circle).
//! Both axes stop together, in the time the slower needs at its maximum
//! deceleration (`SyncProfile::stop`), so the line's rotation still turns
//! about its one axis in step with the translation.

use super::{CartesianPath, PathError, PathPoint, VirtualPath};
use crate::math::Real;
use crate::profile::{Limits, State, SyncProfile};

/// A path braked to rest from the instant `from` [s] of its own time (it
/// owns the path, so it can be blended with what follows).
pub struct Stop<P: VirtualPath> {
    path: P,
    profile: SyncProfile,
}

impl<P: VirtualPath> Stop<P> {
    /// The braking of `path` from its state at `from` [s]; this path's time
    /// 0 is that instant.
    pub fn new(path: P, from: Real) -> Result<Stop<P>, PathError> {
        let limits = path.braking_limits();
        Self::within(path, from, &limits)
    }

    /// The braking of `path` under the given limits of its two virtual axes
    /// (a gentler braking leaves room for a motion blended onto it).
    pub fn within(path: P, from: Real, limits: &[Limits; 2]) -> Result<Stop<P>, PathError> {
        let profile = SyncProfile::stop(&path.virtual_state(from), limits)?;
        Ok(Stop { path, profile })
    }
}

impl<P: VirtualPath> CartesianPath for Stop<P> {
    fn duration(&self) -> Real {
        self.profile.duration()
    }

    fn sample(&self, t: Real) -> PathPoint {
        let mut axes = [State::default(); 2];
        self.profile.sample_into(t, &mut axes);
        let mut p = self.path.point_for(&axes);
        if t >= self.duration() {
            (p.v, p.w, p.a, p.alpha) = Default::default();
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{trsf, Vec3};
    use crate::path::{Circle, CircleSpec, Line, VirtualLimits};
    use crate::profile::{Limits, Timing};

    fn limits() -> VirtualLimits {
        VirtualLimits {
            translation: Limits::new(500.0, 2000.0).unwrap(),
            rotation: Limits::new(3.0, 10.0).unwrap(),
        }
    }

    #[test]
    fn a_stopped_line_halts_on_the_line_at_full_deceleration() {
        let a = trsf(400.0, 0.0, 300.0, 0.0, 0.0, 0.0);
        let b = trsf(700.0, 100.0, 200.0, 0.6, 0.0, 0.0);
        // planned at C = 0.5, braked at the full limits
        let line = Line::plan(&a, &b, &limits(), Timing::Fastest { speed: 0.5 }).unwrap();
        let from = 0.6;
        let state = line.sample(from);
        let stop = Stop::new(line.clone(), from).unwrap();
        // from 250 mm/s (cruising) at 2000 mm/s²: 0.125 s
        assert!((state.v.norm() - 250.0).abs() < 1e-9, "{}", state.v.norm());
        assert!(
            (stop.duration() - 0.125).abs() < 1e-9,
            "{}",
            stop.duration()
        );
        let u = (b.translation.vector - a.translation.vector).normalize();
        let s0 = stop.sample(0.0);
        assert!((s0.pose.translation.vector - state.pose.translation.vector).norm() < 1e-9);
        for k in 0..=100 {
            let p = stop.sample(stop.duration() * k as Real / 100.0);
            let d = p.pose.translation.vector - a.translation.vector;
            assert!((d - u * d.dot(&u)).norm() < 1e-6);
            assert!(p.a.norm() <= 2000.0 * (1.0 + 1e-9));
            assert!(p.alpha.norm() <= 10.0 * (1.0 + 1e-9));
        }
        let end = stop.sample(stop.duration());
        assert_eq!(end.v, Vec3::zeros());
        // 250 · 0.125 / 2 further along
        let gone = (end.pose.translation.vector - state.pose.translation.vector).norm();
        assert!((gone - 15.625).abs() < 1e-9, "{gone}");
    }

    #[test]
    fn a_stopped_circle_halts_on_the_circle() {
        let start = trsf(600.0, 0.0, 300.0, 0.0, 0.0, 0.0);
        let spec = CircleSpec {
            through: Vec3::new(500.0, 100.0, 300.0),
            to: trsf(400.0, 0.0, 300.0, 0.0, 0.0, 0.0),
            arc: None,
            tangent: true,
        };
        let c = Circle::plan(&start, &spec, &limits(), Timing::Fastest { speed: 1.0 }).unwrap();
        let stop = Stop::new(c.clone(), 0.5 * c.duration()).unwrap();
        assert!(stop.duration() > 0.0);
        for k in 0..=50 {
            let p = stop.sample(stop.duration() * k as Real / 50.0);
            let r = (p.pose.translation.vector - Vec3::new(500.0, 0.0, 300.0)).norm();
            assert!((r - 100.0).abs() < 1e-6);
            assert!(p.a.norm() <= 2000.0 * (1.0 + 1e-9));
        }
    }
}
