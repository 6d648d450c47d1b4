//! Circular motion (lm.md §8 CERCLE): the circle through the origins of the
//! moved frame now, p1 and p2, travelled in the direction start → p1 → p2.
//!
//! Two virtual axes again: the arc length s ∈ [0, ρ·sweep] and, when the
//! orientation is interpolated, the angle of one fixed rotation. On a
//! circle the origin also has the normal acceleration ṡ²/ρ; the
//! translation axis is planned with speed ≤ √(a·ρ/√2) and tangential
//! acceleration ≤ a/√2 (a the cartesian acceleration limit), so that the
//! whole acceleration stays within a (docs/decisions-motion2.md).

use super::{CartesianPath, PathError, PathPoint, VirtualLimits, VirtualPath};
use crate::math::{Iso3, Real, Rot3, Vec3, PI};
use crate::profile::{AxisMove, AxisState, Limits, State, SyncOptions, SyncProfile, Timing};
use nalgebra as na;

/// Closer than this [mm] two points count as one, and three as collinear.
const DEGENERATE: Real = 1e-6;

/// What CERCLE asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircleSpec {
    /// p1's origin (STATION)
    pub through: Vec3,
    /// p2 (its orientation is the goal's when there is no arc and no TANGENT)
    pub to: Iso3,
    /// `(arc)` [rad]: travel this angle and keep the orientation (or its
    /// angle to the tangent)
    pub arc: Option<Real>,
    /// TANGENT: the frame keeps its angle to the tangent
    pub tangent: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Orientation {
    Fixed,
    Tangent,
    /// one rotation about a fixed STATION axis to the goal's orientation
    Interpolate {
        axis: Vec3,
    },
}

/// A timed circular arc of the moved frame.
#[derive(Clone, Debug)]
pub struct Circle {
    start: Iso3,
    center: Vec3,
    radius: Real,
    /// unit vectors of the circle's plane: e1 from the centre to the start,
    /// e2 the direction of travel at the start; normal = e1 × e2
    e1: Vec3,
    e2: Vec3,
    normal: Vec3,
    sweep: Real,
    orientation: Orientation,
    profile: SyncProfile,
    /// the unscaled limits of the two virtual axes (its braking limits)
    limits: [Limits; 2],
}

impl Circle {
    /// The arc from `start` described by `spec`, under `limits` with
    /// `timing`.
    pub fn plan(
        start: &Iso3,
        spec: &CircleSpec,
        limits: &VirtualLimits,
        timing: Timing,
    ) -> Result<Circle, PathError> {
        let p0 = start.translation.vector;
        let (p1, p2) = (spec.through, spec.to.translation.vector);
        let (a, b) = (p1 - p0, p2 - p0);
        for (what, d) in [
            ("not distinct (start and p1)", a.norm()),
            ("not distinct (start and p2)", b.norm()),
            ("not distinct (p1 and p2)", (p2 - p1).norm()),
        ] {
            if d < DEGENERATE {
                return Err(PathError::DegenerateCircle { what, distance: d });
            }
        }
        let n = a.cross(&b);
        // distance of p2 from the line start–p1
        let off = n.norm() / a.norm();
        if off < DEGENERATE {
            return Err(PathError::DegenerateCircle {
                what: "collinear",
                distance: off,
            });
        }
        // circumcentre relative to p0
        let rel = (b.cross(&n) * a.norm_squared() + n.cross(&a) * b.norm_squared())
            / (2.0 * n.norm_squared());
        let center = p0 + rel;
        let radius = rel.norm();
        let normal = n.normalize();
        let e1 = -rel / radius;
        let e2 = normal.cross(&e1);
        let angle_of = |p: &Vec3| {
            let d = p - center;
            d.dot(&e2).atan2(d.dot(&e1)).rem_euclid(2.0 * PI)
        };
        let sweep = match spec.arc {
            Some(arc) if !(arc.is_finite() && arc > 0.0) => {
                return Err(PathError::BadArc { value: arc })
            }
            Some(arc) => arc,
            None => angle_of(&p2),
        };
        let (orientation, turn) = match (spec.tangent, spec.arc) {
            (true, _) => (Orientation::Tangent, 0.0),
            (false, Some(_)) => (Orientation::Fixed, 0.0),
            (false, None) => {
                let scaled = (spec.to.rotation * start.rotation.inverse()).scaled_axis();
                let angle = scaled.norm();
                let axis = if angle > 1e-12 {
                    scaled / angle
                } else {
                    Vec3::z()
                };
                (Orientation::Interpolate { axis }, angle)
            }
        };
        let lt = limits.translation;
        let root_half = std::f64::consts::FRAC_1_SQRT_2;
        let mut velocity = lt
            .velocity
            .min((lt.acceleration * radius * root_half).sqrt());
        let mut acceleration = lt.acceleration * root_half;
        if orientation == Orientation::Tangent {
            velocity = velocity.min(limits.rotation.velocity * radius);
            acceleration = acceleration.min(limits.rotation.acceleration * radius);
        }
        let arc_limits = Limits {
            velocity,
            acceleration,
        };
        let profile = SyncProfile::plan(
            &[
                AxisMove::rest_to_rest(0.0, radius * sweep),
                AxisMove::rest_to_rest(0.0, turn),
            ],
            &[arc_limits, limits.rotation],
            &SyncOptions {
                timing,
                period: None,
            },
        )?;
        Ok(Circle {
            start: *start,
            center,
            radius,
            e1,
            e2,
            normal,
            sweep,
            orientation,
            profile,
            limits: [arc_limits, limits.rotation],
        })
    }

    /// [mm]
    pub fn center(&self) -> Vec3 {
        self.center
    }

    /// [mm]
    pub fn radius(&self) -> Real {
        self.radius
    }

    /// Unit normal of the circle's plane; travel is counter-clockwise
    /// about it.
    pub fn normal(&self) -> Vec3 {
        self.normal
    }

    /// The arc angle travelled [rad].
    pub fn sweep(&self) -> Real {
        self.sweep
    }

    fn at(&self, s: Real, sd: Real, sdd: Real, r: Option<(Real, Real, Real)>) -> PathPoint {
        let phi = s / self.radius;
        let (c, sn) = (phi.cos(), phi.sin());
        let radial = self.e1 * c + self.e2 * sn;
        let tangent = self.e2 * c - self.e1 * sn;
        let position = self.center + radial * self.radius;
        let v = tangent * sd;
        let a = tangent * sdd - radial * (sd * sd / self.radius);
        let (rotation, w, alpha) = match (self.orientation, r) {
            (Orientation::Fixed, _) => (self.start.rotation, Vec3::zeros(), Vec3::zeros()),
            (Orientation::Tangent, _) => (
                Rot3::from_axis_angle(&na::Unit::new_unchecked(self.normal), phi)
                    * self.start.rotation,
                self.normal * (sd / self.radius),
                self.normal * (sdd / self.radius),
            ),
            (Orientation::Interpolate { axis }, Some((psi, psid, psidd))) => (
                Rot3::from_axis_angle(&na::Unit::new_unchecked(axis), psi) * self.start.rotation,
                axis * psid,
                axis * psidd,
            ),
            (Orientation::Interpolate { .. }, None) => {
                (self.start.rotation, Vec3::zeros(), Vec3::zeros())
            }
        };
        PathPoint {
            pose: Iso3::from_parts(na::Translation3::from(position), rotation),
            v,
            w,
            a,
            alpha,
        }
    }
}

impl CartesianPath for Circle {
    fn duration(&self) -> Real {
        self.profile.duration()
    }

    fn sample(&self, t: Real) -> PathPoint {
        let [s, r] = self.profile.profiles() else {
            return PathPoint::at_rest(self.start);
        };
        let mut p = self.point_for(&[s.sample(t), r.sample(t)]);
        if t >= self.duration() {
            p.v = Vec3::zeros();
            p.w = Vec3::zeros();
            p.a = Vec3::zeros();
            p.alpha = Vec3::zeros();
        }
        p
    }
}

impl VirtualPath for Circle {
    fn virtual_state(&self, t: Real) -> [AxisState; 2] {
        match self.profile.profiles() {
            [s, r] => [s.sample(t), r.sample(t)].map(|s| AxisState::new(s.pos, s.vel)),
            _ => [AxisState::default(); 2],
        }
    }

    fn point_for(&self, [s, r]: &[State; 2]) -> PathPoint {
        self.at(s.pos, s.vel, s.acc, Some((r.pos, r.vel, r.acc)))
    }

    fn braking_limits(&self) -> [Limits; 2] {
        self.limits
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::trsf;

    fn limits() -> VirtualLimits {
        VirtualLimits {
            translation: Limits::new(500.0, 2000.0).unwrap(),
            rotation: Limits::new(3.0, 10.0).unwrap(),
        }
    }

    fn check_on_circle(c: &Circle, center: Vec3, radius: Real, normal: Vec3) {
        let n = 500;
        for k in 0..=n {
            let t = c.duration() * k as Real / n as Real;
            let p = c.sample(t);
            let d = p.pose.translation.vector - center;
            let off = (d.norm() - radius).abs() + d.dot(&normal).abs();
            assert!(off <= 1e-6, "t {t}: {off} mm off the circle");
            assert!(p.v.norm() <= 500.0 * (1.0 + 1e-9));
            assert!(p.a.norm() <= 2000.0 * (1.0 + 1e-9), "|a| {}", p.a.norm());
            assert!(p.w.norm() <= 3.0 * (1.0 + 1e-9));
            assert!(p.alpha.norm() <= 10.0 * (1.0 + 1e-9));
        }
    }

    #[test]
    fn through_three_points_to_the_third_with_its_orientation() {
        // circle of radius 100 about (500, 0, 300) in the z = 300 plane
        let start = trsf(600.0, 0.0, 300.0, 0.0, 0.0, 0.0);
        let spec = CircleSpec {
            through: Vec3::new(500.0, 100.0, 300.0),
            to: trsf(400.0, 0.0, 300.0, 0.5, 0.2, 0.0),
            arc: None,
            tangent: false,
        };
        let c = Circle::plan(&start, &spec, &limits(), Timing::Fastest { speed: 1.0 }).unwrap();
        assert!((c.radius() - 100.0).abs() < 1e-9);
        assert!((c.sweep() - PI).abs() < 1e-12);
        check_on_circle(&c, Vec3::new(500.0, 0.0, 300.0), 100.0, Vec3::z());
        let end = c.sample(c.duration()).pose;
        assert!((end.translation.vector - spec.to.translation.vector).norm() < 1e-9);
        assert!(end.rotation.angle_to(&spec.to.rotation) < 1e-12);
        // it passes through p1 half way along the arc
        let mid = c.sample(c.duration() / 2.0).pose.translation.vector;
        assert!((mid - spec.through).norm() < 1e-9);
    }

    #[test]
    fn an_arc_travels_its_angle_and_tangent_turns_with_it() {
        let start = trsf(600.0, 0.0, 300.0, 0.3, 0.0, 0.0);
        let spec = CircleSpec {
            through: Vec3::new(500.0, -100.0, 300.0),
            to: trsf(400.0, 0.0, 300.0, 0.0, 0.0, 0.0),
            arc: Some(PI / 2.0),
            tangent: true,
        };
        let c = Circle::plan(&start, &spec, &limits(), Timing::Fastest { speed: 1.0 }).unwrap();
        // travel is clockwise seen from +z here (start → p1 → p2)
        assert!((c.normal() + Vec3::z()).norm() < 1e-12);
        check_on_circle(&c, Vec3::new(500.0, 0.0, 300.0), 100.0, Vec3::z());
        let end = c.sample(c.duration()).pose;
        assert!((end.translation.vector - Vec3::new(500.0, -100.0, 300.0)).norm() < 1e-9);
        // the frame turned by the arc about the circle's axis
        let turned = end.rotation * start.rotation.inverse();
        assert!((turned.angle() - PI / 2.0).abs() < 1e-9);
        assert!((turned.axis().unwrap().into_inner() + Vec3::z()).norm() < 1e-9);
        // without TANGENT the orientation stays
        let fixed = Circle::plan(
            &start,
            &CircleSpec {
                tangent: false,
                ..spec
            },
            &limits(),
            Timing::Fastest { speed: 1.0 },
        )
        .unwrap();
        let end = fixed.sample(fixed.duration()).pose;
        assert!(end.rotation.angle_to(&start.rotation) < 1e-12);
    }

    #[test]
    fn a_tight_circle_is_slowed_by_its_normal_acceleration() {
        let start = trsf(510.0, 0.0, 300.0, 0.0, 0.0, 0.0);
        let spec = CircleSpec {
            through: Vec3::new(500.0, 10.0, 300.0),
            to: trsf(490.0, 0.0, 300.0, 0.0, 0.0, 0.0),
            arc: Some(6.0 * PI),
            tangent: false,
        };
        let c = Circle::plan(&start, &spec, &limits(), Timing::Fastest { speed: 1.0 }).unwrap();
        check_on_circle(&c, Vec3::new(500.0, 0.0, 300.0), 10.0, Vec3::z());
    }

    #[test]
    fn collinear_points_are_refused() {
        let start = trsf(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let spec = CircleSpec {
            through: Vec3::new(1.0, 0.0, 0.0),
            to: trsf(2.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            arc: None,
            tangent: false,
        };
        let e = Circle::plan(&start, &spec, &limits(), Timing::Fastest { speed: 1.0 });
        assert!(matches!(e, Err(PathError::DegenerateCircle { .. })));
    }
}

#[cfg(test)]
mod properties {
    use super::*;
    use crate::math::trsf;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Any circle of three random points: every sample on the circle
        /// and under the cartesian limits, the end on the stated arc.
        #[test]
        fn circles_stay_on_the_circle_under_the_limits(
            pts in prop::array::uniform9(-300.0f64..300.0),
            arc in prop::option::of(0.1f64..7.0),
            tangent in any::<bool>(),
        ) {
            let start = trsf(pts[0], pts[1], pts[2], 0.3, -0.2, 0.1);
            let spec = CircleSpec {
                through: Vec3::new(pts[3], pts[4], pts[5]),
                to: trsf(pts[6], pts[7], pts[8], -0.4, 0.5, 1.0),
                arc,
                tangent,
            };
            let lim = VirtualLimits {
                translation: Limits::new(500.0, 2000.0).unwrap(),
                rotation: Limits::new(3.0, 10.0).unwrap(),
            };
            let Ok(c) = Circle::plan(&start, &spec, &lim, Timing::Fastest { speed: 1.0 }) else {
                // degenerate triples are refused, never planned
                let a = spec.through - start.translation.vector;
                let b = spec.to.translation.vector - start.translation.vector;
                prop_assert!(a.cross(&b).norm() / a.norm() < 1e-6 || a.norm() < 1e-6 || b.norm() < 1e-6
                    || (spec.through - spec.to.translation.vector).norm() < 1e-6);
                return Ok(());
            };
            prop_assume!(c.radius() < 1e5);
            for k in 0..=60 {
                let p = c.sample(c.duration() * k as Real / 60.0);
                let d = p.pose.translation.vector - c.center();
                let tol = 1e-6 * (1.0 + c.radius() / 1000.0);
                prop_assert!((d.norm() - c.radius()).abs() <= tol);
                prop_assert!(d.dot(&c.normal()).abs() <= tol);
                prop_assert!(p.v.norm() <= 500.0 * (1.0 + 1e-9));
                prop_assert!(p.a.norm() <= 2000.0 * (1.0 + 1e-9));
                prop_assert!(p.w.norm() <= 3.0 * (1.0 + 1e-9));
                prop_assert!(p.alpha.norm() <= 10.0 * (1.0 + 1e-9));
            }
            // the end is the start turned by the sweep about the axis
            let e1 = start.translation.vector - c.center();
            let turned = Rot3::from_axis_angle(&na::Unit::new_normalize(c.normal()), c.sweep()) * e1;
            let end = c.sample(c.duration()).pose.translation.vector - c.center();
            prop_assert!((end - turned).norm() <= 1e-6 * (1.0 + c.radius() / 1000.0));
            if let Some(arc) = arc {
                prop_assert_eq!(c.sweep(), arc);
            } else {
                prop_assert!((end - (spec.to.translation.vector - c.center())).norm() < 1e-6 * (1.0 + c.radius() / 1000.0));
            }
        }
    }
}
