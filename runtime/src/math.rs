//! Geometry shared by every part of LM: scalars, vectors, rigid transforms and
//! the thesis' `TRSF(x,y,z,psi,theta,phi)` convention.
//!
//! Units: lengths in [mm], angles in [rad]. Names carry frames where they
//! matter: `flange_in_base` is the flange pose expressed in the base frame.

use nalgebra as na;

/// The one scalar type of the project.
pub type Real = f64;
/// A point or free vector [mm].
pub type Vec3 = na::Vector3<Real>;
/// A rigid transform (LM's TRSF) [mm, rad].
pub type Iso3 = na::Isometry3<Real>;
/// A rotation.
pub type Rot3 = na::UnitQuaternion<Real>;
/// A 3×3 matrix.
pub type Mat3 = na::Matrix3<Real>;

pub const PI: Real = std::f64::consts::PI;

/// Below this |cos θ| the ZYX decomposition is at its singularity and φ is
/// set to 0 (lm.md §5, printed forms).
pub const GIMBAL_EPS: Real = 1e-9;

/// The angle between two vectors [rad], in [0, π], by atan2 of the cross
/// and dot products (accurate near 0 and π, unlike acos). Two zero vectors
/// make 0, a zero and a non-zero one π.
pub fn angle_between(a: &Vec3, b: &Vec3) -> Real {
    let (na, nb) = (a.norm(), b.norm());
    if na == 0.0 || nb == 0.0 {
        return if na == nb { 0.0 } else { PI };
    }
    (a.cross(b).norm()).atan2(a.dot(b))
}

/// The part of `v` orthogonal to the unit vector `u`.
pub fn perp(u: &Vec3, v: &Vec3) -> Vec3 {
    v - u * u.dot(v)
}

/// Two unit vectors orthogonal to the unit vector `u` and to each other,
/// `(e1, u × e1)`. The seed axis is the first of x, y, z that is far from
/// `u`, so the pair depends only on `u` (the same bits every run).
pub fn orthonormal_pair(u: &Vec3) -> (Vec3, Vec3) {
    let seed = if u.x.abs() < 0.6 {
        Vec3::x()
    } else if u.y.abs() < 0.6 {
        Vec3::y()
    } else {
        Vec3::z()
    };
    let e1 = perp(u, &seed).normalize();
    (e1, u.cross(&e1))
}

/// `TRANSLAT(VECT(x,y,z)) * ROT(VZ,psi) * ROT(VY,theta) * ROT(VX,phi)`.
pub fn trsf(x: Real, y: Real, z: Real, psi: Real, theta: Real, phi: Real) -> Iso3 {
    let rot = Rot3::from_axis_angle(&Vec3::z_axis(), psi)
        * Rot3::from_axis_angle(&Vec3::y_axis(), theta)
        * Rot3::from_axis_angle(&Vec3::x_axis(), phi);
    Iso3::from_parts(na::Translation3::new(x, y, z), rot)
}

/// Rotation of `angle` [rad] about `axis` through the origin; a zero axis is
/// the caller's error and gives `None`.
pub fn rot(axis: &Vec3, angle: Real) -> Option<Iso3> {
    let unit = na::Unit::try_new(*axis, 1e-300)?;
    Some(Iso3::from_parts(
        na::Translation3::identity(),
        Rot3::from_axis_angle(&unit, angle),
    ))
}

/// Pure translation by `v`.
pub fn translat(v: &Vec3) -> Iso3 {
    Iso3::from_parts(na::Translation3::from(*v), Rot3::identity())
}

/// A REEL's printed form (lm.md §5): fixed notation rounded to 6 decimals,
/// trailing zeros dropped, the point kept; `0.` for anything that rounds to
/// zero, never `-0.`. Here, below both the VM (ECRIRE) and LM-E (`lm dis`).
pub fn print_real(x: Real) -> String {
    let mut s = format!("{x:.6}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
    }
    if s == "-0." {
        s = "0.".to_string();
    }
    s
}

/// Wrap an angle into (−π, π]; within [`GIMBAL_EPS`] of −π it becomes π so
/// that printed forms never show −π.
pub fn wrap_angle(a: Real) -> Real {
    let mut w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w -= 2.0 * PI;
    }
    if (w + PI).abs() < GIMBAL_EPS {
        w = PI;
    }
    w
}

/// The six numbers of `TRSF(x,y,z,psi,theta,phi)` for `t`, canonical as
/// lm.md §5 states: θ ∈ [−π/2, π/2], ψ and φ ∈ (−π, π], and at the gimbal
/// singularity φ = 0 with ψ carrying the rest.
pub fn trsf_params(t: &Iso3) -> [Real; 6] {
    let m = t.rotation.to_rotation_matrix();
    let r = m.matrix();
    let p = t.translation.vector;
    let sin_theta = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let cos_theta = (r[(0, 0)] * r[(0, 0)] + r[(1, 0)] * r[(1, 0)]).sqrt();
    let theta = sin_theta.atan2(cos_theta);
    let (psi, phi) = if cos_theta.abs() < GIMBAL_EPS {
        ((-r[(0, 1)]).atan2(r[(1, 1)]), 0.0)
    } else {
        (r[(1, 0)].atan2(r[(0, 0)]), r[(2, 1)].atan2(r[(2, 2)]))
    };
    [p.x, p.y, p.z, wrap_angle(psi), theta, wrap_angle(phi)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trsf_round_trips_through_params() {
        let cases = [
            [1.0, -2.0, 3.0, 0.3, -0.4, 1.2],
            [0.0, 0.0, 0.0, 3.0, 1.0, -3.0],
            [10.0, 0.0, -5.0, -0.1, 0.0, 0.0],
        ];
        for c in cases {
            let t = trsf(c[0], c[1], c[2], c[3], c[4], c[5]);
            let p = trsf_params(&t);
            for i in 0..6 {
                assert!((p[i] - c[i]).abs() < 1e-12, "{c:?} -> {p:?}");
            }
        }
    }

    #[test]
    fn gimbal_lock_puts_everything_in_psi() {
        let t = trsf(0.0, 0.0, 0.0, 0.5, PI / 2.0, 0.2);
        let p = trsf_params(&t);
        assert_eq!(p[5], 0.0);
        assert!((p[4] - PI / 2.0).abs() < 1e-12);
        let back = trsf(0.0, 0.0, 0.0, p[3], p[4], p[5]);
        assert!((back.rotation.angle_to(&t.rotation)).abs() < 1e-9);
    }

    #[test]
    fn minus_pi_wraps_to_pi() {
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
    }
}
