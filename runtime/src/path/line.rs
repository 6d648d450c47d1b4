//! The cartesian straight line (thesis ch. 3 §12–13): the origin of the
//! moved frame goes along the segment while the frame turns about one fixed
//! axis of STATION by the shortest rotation; the translation s ∈ [0, L] and
//! the rotation φ ∈ [0, Θ] are the two virtual axes, each a trapezoid under
//! its limits × C (accelerations × C²), both starting and ending together.

use super::{CartesianPath, PathError, PathPoint, VirtualLimits, VirtualPath};
use crate::math::{Iso3, Real, Rot3, Vec3};
use crate::profile::{AxisMove, AxisState, Limits, State, SyncOptions, SyncProfile, Timing};
use nalgebra as na;

/// Below this length [mm] or angle [rad] a virtual axis does not move.
const STILL: Real = 1e-12;

/// A timed straight line of the moved frame.
#[derive(Clone, Debug)]
pub struct Line {
    start: Iso3,
    goal: Iso3,
    /// unit direction of the translation (STATION)
    direction: Vec3,
    /// [mm]
    length: Real,
    /// unit axis of the rotation (STATION)
    axis: Vec3,
    /// [rad], in [0, π]
    angle: Real,
    profile: SyncProfile,
    /// the unscaled limits it was planned under (its braking limits)
    limits: VirtualLimits,
}

impl Line {
    /// From `start` to `goal` (both in STATION) under `limits` with `timing`.
    pub fn plan(
        start: &Iso3,
        goal: &Iso3,
        limits: &VirtualLimits,
        timing: Timing,
    ) -> Result<Line, PathError> {
        let d = goal.translation.vector - start.translation.vector;
        let length = d.norm();
        let direction = if length > STILL {
            d / length
        } else {
            Vec3::x()
        };
        // R_goal = Rot(axis, angle) · R_start: the rotation in STATION axes;
        // scaled_axis takes the angle in [0, π], the shortest way
        let turn = goal.rotation * start.rotation.inverse();
        let scaled = turn.scaled_axis();
        let angle = scaled.norm();
        let axis = if angle > STILL {
            scaled / angle
        } else {
            Vec3::z()
        };
        let moves = [
            AxisMove::rest_to_rest(0.0, length),
            AxisMove::rest_to_rest(0.0, angle),
        ];
        let profile = SyncProfile::plan(
            &moves,
            &[limits.translation, limits.rotation],
            &SyncOptions {
                timing,
                period: None,
            },
        )?;
        Ok(Line {
            start: *start,
            goal: *goal,
            direction,
            length,
            axis,
            angle,
            profile,
            limits: *limits,
        })
    }

    /// Length of the translation [mm].
    pub fn length(&self) -> Real {
        self.length
    }

    /// Angle of the rotation [rad] (in [0, π]).
    pub fn angle(&self) -> Real {
        self.angle
    }

    /// The fixed rotation axis, unit, in STATION.
    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    /// The two virtual axes' laws (translation, rotation).
    pub fn profile(&self) -> &SyncProfile {
        &self.profile
    }
}

impl CartesianPath for Line {
    fn duration(&self) -> Real {
        self.profile.duration()
    }

    fn sample(&self, t: Real) -> PathPoint {
        if t >= self.duration() {
            return PathPoint::at_rest(self.goal);
        }
        match self.axes_at(t) {
            Some(axes) => self.point_for(&axes),
            None => PathPoint::at_rest(self.start),
        }
    }
}

impl Line {
    fn axes_at(&self, t: Real) -> Option<[State; 2]> {
        let [s, r] = self.profile.profiles() else {
            return None;
        };
        Some([s.sample(t), r.sample(t)])
    }
}

impl VirtualPath for Line {
    fn virtual_state(&self, t: Real) -> [AxisState; 2] {
        self.axes_at(t)
            .unwrap_or_default()
            .map(|s| AxisState::new(s.pos, s.vel))
    }

    fn point_for(&self, [s, r]: &[State; 2]) -> PathPoint {
        let rot = Rot3::from_axis_angle(&na::Unit::new_unchecked(self.axis), r.pos);
        let pose = Iso3::from_parts(
            na::Translation3::from(self.start.translation.vector + self.direction * s.pos),
            rot * self.start.rotation,
        );
        PathPoint {
            pose,
            v: self.direction * s.vel,
            w: self.axis * r.vel,
            a: self.direction * s.acc,
            alpha: self.axis * r.acc,
        }
    }

    fn braking_limits(&self) -> [Limits; 2] {
        [self.limits.translation, self.limits.rotation]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{trsf, PI};
    use crate::profile::Limits;

    fn limits() -> VirtualLimits {
        VirtualLimits {
            translation: Limits::new(500.0, 2000.0).unwrap(),
            rotation: Limits::new(3.0, 10.0).unwrap(),
        }
    }

    /// Distance of `p` from the line through `a` along unit `u` [mm].
    fn off_line(p: &Vec3, a: &Vec3, u: &Vec3) -> Real {
        let d = p - a;
        (d - u * d.dot(u)).norm()
    }

    #[test]
    fn the_origin_stays_on_the_line_and_turns_about_one_axis() {
        let a = trsf(400.0, -100.0, 300.0, 0.3, -0.2, 0.1);
        let b = trsf(250.0, 180.0, 120.0, 1.2, 0.4, -0.6);
        let line = Line::plan(&a, &b, &limits(), Timing::Fastest { speed: 1.0 }).unwrap();
        let u = (b.translation.vector - a.translation.vector).normalize();
        let turn = b.rotation * a.rotation.inverse();
        let n = 400;
        for k in 0..=n {
            let t = line.duration() * k as Real / n as Real;
            let p = line.sample(t);
            let off = off_line(&p.pose.translation.vector, &a.translation.vector, &u);
            assert!(off <= 1e-6, "t {t}: {off} mm off the line");
            // the rotation done so far is about the one axis
            let done = (p.pose.rotation * a.rotation.inverse()).scaled_axis();
            if done.norm() > 1e-9 {
                let c = done.normalize().dot(&turn.scaled_axis().normalize());
                assert!((c - 1.0).abs() < 1e-9, "axis drifts: cos {c}");
            }
            assert!(p.v.norm() <= 500.0 * (1.0 + 1e-9));
            assert!(p.a.norm() <= 2000.0 * (1.0 + 1e-9));
            assert!(p.w.norm() <= 3.0 * (1.0 + 1e-9));
            assert!(p.alpha.norm() <= 10.0 * (1.0 + 1e-9));
        }
        let end = line.sample(line.duration());
        assert!((end.pose.translation.vector - b.translation.vector).norm() < 1e-9);
        assert!(end.pose.rotation.angle_to(&b.rotation) < 1e-12);
    }

    #[test]
    fn duration_is_the_trapezoid_of_the_longer_virtual_axis() {
        let lim = limits();
        // 300 mm: two 0.25 s ramps to 500 mm/s over 125 mm, 0.35 s cruise
        let a = trsf(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let b = trsf(300.0, 0.0, 0.0, 0.2, 0.0, 0.0);
        let line = Line::plan(&a, &b, &lim, Timing::Fastest { speed: 1.0 }).unwrap();
        assert!(
            (line.duration() - 0.85).abs() < 1e-12,
            "{}",
            line.duration()
        );
        // a turn of π/2 about z with little translation: θ/ω + ω/α (it
        // cruises at 3 rad/s)
        let c = trsf(1.0, 0.0, 0.0, PI / 2.0, 0.0, 0.0);
        let line = Line::plan(&a, &c, &lim, Timing::Fastest { speed: 1.0 }).unwrap();
        let want = PI / 2.0 / 3.0 + 3.0 / 10.0;
        assert!((line.duration() - want).abs() < 1e-12);
        // C = 0.5 doubles it
        let slow = Line::plan(&a, &c, &lim, Timing::Fastest { speed: 0.5 }).unwrap();
        assert!((slow.duration() - 2.0 * want).abs() < 1e-12);
    }

    #[test]
    fn rotations_take_the_shortest_way() {
        let a = trsf(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let b = a * trsf(0.0, 0.0, 0.0, 7.0 * PI / 4.0, 0.0, 0.0);
        let line = Line::plan(&a, &b, &limits(), Timing::Fastest { speed: 1.0 }).unwrap();
        assert!((line.angle() - PI / 4.0).abs() < 1e-12);
        // −π/4 about +z is +π/4 about −z
        assert!((line.axis() + Vec3::z()).norm() < 1e-12);
    }

    #[test]
    fn an_imposed_duration_is_kept_and_a_still_line_takes_none() {
        let a = trsf(10.0, 20.0, 30.0, 0.0, 0.0, 0.0);
        let b = trsf(10.0, 20.0, 80.0, 0.0, 0.0, 0.0);
        let line = Line::plan(&a, &b, &limits(), Timing::Duration(2.0)).unwrap();
        assert_eq!(line.duration(), 2.0);
        let still = Line::plan(&a, &a, &limits(), Timing::Fastest { speed: 1.0 }).unwrap();
        assert_eq!(still.duration(), 0.0);
    }
}

#[cfg(test)]
mod properties {
    use super::*;
    use crate::math::trsf;
    use crate::profile::Limits;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Any line at any C: on the line, about one axis, under the limits
        /// × C, in the longer virtual axis' shortest time.
        #[test]
        fn lines_keep_their_geometry_limits_and_time(
            a in prop::array::uniform6(-1.0f64..1.0),
            b in prop::array::uniform6(-1.0f64..1.0),
            c in 0.05f64..1.0,
        ) {
            let start = trsf(500.0 * a[0], 500.0 * a[1], 500.0 * a[2], 3.0 * a[3], 1.5 * a[4], 3.0 * a[5]);
            let goal = trsf(500.0 * b[0], 500.0 * b[1], 500.0 * b[2], 3.0 * b[3], 1.5 * b[4], 3.0 * b[5]);
            let lim = VirtualLimits {
                translation: Limits::new(500.0, 2000.0).unwrap(),
                rotation: Limits::new(3.0, 10.0).unwrap(),
            };
            let line = Line::plan(&start, &goal, &lim, Timing::Fastest { speed: c }).unwrap();
            let longer = [
                AxisMove::rest_to_rest(0.0, line.length()).shortest_time(&lim.translation.scaled(c).unwrap()).unwrap(),
                AxisMove::rest_to_rest(0.0, line.angle()).shortest_time(&lim.rotation.scaled(c).unwrap()).unwrap(),
            ];
            prop_assert!((line.duration() - longer[0].max(longer[1])).abs() < 1e-9);
            let p0 = start.translation.vector;
            let u = (goal.translation.vector - p0).normalize();
            for k in 0..=50 {
                let p = line.sample(line.duration() * k as Real / 50.0);
                let d = p.pose.translation.vector - p0;
                prop_assert!((d - u * d.dot(&u)).norm() <= 1e-6);
                let done = (p.pose.rotation * start.rotation.inverse()).scaled_axis();
                if done.norm() > 1e-6 {
                    prop_assert!((done.normalize() - line.axis()).norm() < 1e-6);
                }
                prop_assert!(p.v.norm() <= 500.0 * c * (1.0 + 1e-9));
                prop_assert!(p.a.norm() <= 2000.0 * c * c * (1.0 + 1e-9));
                prop_assert!(p.w.norm() <= 3.0 * c * (1.0 + 1e-9));
                prop_assert!(p.alpha.norm() <= 10.0 * c * c * (1.0 + 1e-9));
            }
            let end = line.sample(line.duration());
            prop_assert!((end.pose.translation.vector - goal.translation.vector).norm() < 1e-9);
            prop_assert!(end.pose.rotation.angle_to(&goal.rotation) < 1e-9);
        }
    }
}
