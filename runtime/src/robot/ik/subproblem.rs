//! The Paden–Kahan subproblems and small geometric tests the closed forms
//! are built from: angles with their cosine and sine, `a cos x + b sin x =
//! c`, two parallel revolute axes, and the structure tests on joint axes.

use nalgebra as na;

use super::{RawFailure, DEGENERATE_EPS, STRUCTURE_EPS};
use crate::math::{Real, Rot3, Vec3};

pub(super) fn parallel(a: &Vec3, b: &Vec3) -> bool {
    a.cross(b).norm() < STRUCTURE_EPS
}

/// A unit vector normal to `w`.
pub(super) fn normal_to(w: &Vec3) -> Vec3 {
    let t = if w.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    (t - w * w.dot(&t)).normalize()
}

/// Distance from point `c` to the line (p, w).
pub(super) fn line_distance(c: &Vec3, p: &Vec3, w: &Vec3) -> Real {
    let d = c - p;
    (d - w * w.dot(&d)).norm()
}

/// The point nearest to three lines (least squares).
pub(super) fn nearest_point(p: &[Vec3], w: &[Vec3]) -> Option<Vec3> {
    let mut a = na::Matrix3::zeros();
    let mut b = Vec3::zeros();
    for (pi, wi) in p.iter().zip(w) {
        let m = na::Matrix3::identity() - wi * wi.transpose();
        a += m;
        b += m * pi;
    }
    a.lu().solve(&b)
}

/// An angle with its cosine and sine, so that rotations by it need no
/// further trigonometry.
#[derive(Clone, Copy, Debug)]
pub(super) struct Angle {
    pub(super) q: Real,
    pub(super) c: Real,
    pub(super) s: Real,
}

/// The angle 0 (what `Angle::of(0.0)` gives).
pub(super) const ZERO: Angle = Angle {
    q: 0.0,
    c: 1.0,
    s: 0.0,
};

impl Angle {
    pub(super) fn of(q: Real) -> Angle {
        let (s, c) = q.sin_cos();
        Angle { q, c, s }
    }

    pub(super) fn neg(self) -> Angle {
        Angle {
            q: -self.q,
            c: self.c,
            s: -self.s,
        }
    }
}

/// The rotation by `a` about unit `w`, from the half-angle formulas.
#[inline]
pub(super) fn rot_cs(w: &Vec3, a: Angle) -> Rot3 {
    // θ ∈ (−π, π] so cos θ/2 ≥ 0 and sin θ/2 has the sign of sin θ; each
    // branch divides by the larger half-angle term, for precision.
    let (ch, sh) = if a.c > -0.5 {
        let ch = ((1.0 + a.c) * 0.5).sqrt();
        (ch, a.s / (2.0 * ch))
    } else {
        let sh = ((1.0 - a.c) * 0.5).sqrt().copysign(a.s);
        (a.s / (2.0 * sh), sh)
    };
    na::UnitQuaternion::new_unchecked(na::Quaternion::new(ch, sh * w.x, sh * w.y, sh * w.z))
}

/// `a cos x + b sin x = c`: the two roots, or why there is none; `None`
/// when every x is a root (a = b = c = 0).
#[inline]
pub(super) fn trig_roots(
    a: Real,
    b: Real,
    c: Real,
    what: &'static str,
) -> Result<Option<[Angle; 2]>, RawFailure> {
    let rho = (a * a + b * b).sqrt();
    if rho < DEGENERATE_EPS {
        return if c.abs() < 1e-9 {
            Ok(None)
        } else {
            Err(RawFailure::Unreachable {
                what,
                needed: c.abs(),
                available: rho,
            })
        };
    }
    let ratio = c / rho;
    if ratio.abs() > 1.0 + 1e-12 {
        return Err(RawFailure::Unreachable {
            what,
            needed: c.abs(),
            available: rho,
        });
    }
    let r = ratio.clamp(-1.0, 1.0);
    let phi = b.atan2(a);
    let delta = r.acos();
    // cos, sin of φ ± δ from cos φ = a/ρ, sin φ = b/ρ, cos δ = r.
    let (cp, sp) = (a / rho, b / rho);
    let sd = (1.0 - r * r).max(0.0).sqrt();
    Ok(Some([
        Angle {
            q: phi + delta,
            c: cp * r - sp * sd,
            s: sp * r + cp * sd,
        },
        Angle {
            q: phi - delta,
            c: cp * r + sp * sd,
            s: sp * r - cp * sd,
        },
    ]))
}

/// The angle about unit `w` turning `x` onto `y` (both normal to `w`).
#[inline]
pub(super) fn angle_about(w: &Vec3, x: &Vec3, y: &Vec3) -> Real {
    w.dot(&x.cross(y)).atan2(x.dot(y))
}

/// [`angle_about`] with its cosine and sine.
#[inline]
pub(super) fn angle_about_cs(w: &Vec3, x: &Vec3, y: &Vec3) -> Angle {
    let sv = w.dot(&x.cross(y));
    let cv = x.dot(y);
    let h = (sv * sv + cv * cv).sqrt();
    if h == 0.0 {
        return Angle::of(0.0);
    }
    Angle {
        q: sv.atan2(cv),
        c: cv / h,
        s: sv / h,
    }
}

/// Two parallel revolute axes (a then b, both ∥ `wb`) moving point `c0`
/// onto `target`: the (qa, qb) pairs for the two elbow branches; with
/// `only`, that branch alone (the other is left a placeholder: a path
/// keeps its configuration and needs one).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn planar_2r(
    wa: &Vec3,
    pa: &Vec3,
    wb: &Vec3,
    pb: &Vec3,
    c0: &Vec3,
    target: &Vec3,
    hint_b: Real,
    only: Option<usize>,
) -> Result<[(Angle, Angle); 2], RawFailure> {
    let proj = |v: Vec3| v - wb * wb.dot(&v);
    let b = proj(pb - pa);
    let a = proj(c0 - pb);
    let y = proj(target - pa);
    let ua = wb.cross(&a);
    let c = 0.5 * (y.norm_squared() - b.norm_squared() - a.norm_squared());
    let roots = trig_roots(
        b.dot(&a),
        b.dot(&ua),
        c,
        "the distance between the first two parallel axes and the target",
    )
    .map_err(|e| match e {
        // in lengths a user can read: by the law of cosines the two axes
        // reach the distances between |b| − |a| and |b| + |a| (trig_roots
        // fails exactly outside them; its figures are areas)
        RawFailure::Unreachable { .. } => RawFailure::OutOfReach {
            what: "the wrist centre's distance from the first of two parallel axes",
            distance: y.norm(),
            min: (b.norm() - a.norm()).abs(),
            max: b.norm() + a.norm(),
        },
        other => other,
    })?
    .unwrap_or([Angle::of(hint_b); 2]);
    let mut out = [(ZERO, ZERO); 2];
    for (e, (o, qb)) in out.iter_mut().zip(roots).enumerate() {
        if only.is_some_and(|k| k != e) {
            continue;
        }
        let x = b + a * qb.c + ua * qb.s;
        *o = (angle_about_cs(wa, &x, &y), qb);
    }
    Ok(out)
}
