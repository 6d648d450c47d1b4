//! Inverse kinematics: closed forms for the arm families LM drives (six
//! axes with a spherical wrist, SCARA RRPR, gantry PPPR) and a damped
//! least-squares solver with joint limits for any other chain, which also
//! polishes the closed-form answers.
//!
//! The closed forms work on the product-of-exponentials form of the chain
//! (joint screws at q = 0 in the base frame) and Paden–Kahan subproblems,
//! so they need no DH parameters: the family is recognised from the axes.
//! A six-axis arm has 8 configurations (shoulder × elbow × wrist), a SCARA
//! 2 (elbow), a gantry 1.

use nalgebra as na;
use thiserror::Error;

use super::chain::{Chain, JointKind, JointVec, MAX_JOINTS};
use crate::math::{Iso3, Real, Rot3, Vec3, PI};

/// Tolerances of the structure tests (parallel axes, intersecting lines).
const STRUCTURE_EPS: Real = 1e-9;
/// Below this, a subproblem's two solutions merge (a singularity).
const DEGENERATE_EPS: Real = 1e-12;

/// Which solution family to pick among the closed-form configurations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ConfigurationPolicy {
    /// The configuration the arm is in now (thesis: a move never changes
    /// the arm's configuration by itself).
    #[default]
    Keep,
    /// Whatever configuration is nearest to the current joints.
    Nearest,
}

/// Settings of the solvers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkConfig {
    pub policy: ConfigurationPolicy,
    /// Largest accepted position error of the result [mm].
    pub position_tolerance: Real,
    /// Largest accepted orientation error of the result [rad].
    pub angle_tolerance: Real,
    /// Results with a [`Chain::singularity_measure`] below this are errors.
    pub singularity_threshold: Real,
    /// Iterations of the damped least-squares solver.
    pub max_iterations: usize,
    /// How far past a joint limit a value still counts as inside [rad | mm].
    pub limit_tolerance: Real,
}

impl Default for IkConfig {
    fn default() -> Self {
        IkConfig {
            policy: ConfigurationPolicy::Keep,
            position_tolerance: 1e-10,
            angle_tolerance: 1e-12,
            singularity_threshold: 1e-6,
            max_iterations: 200,
            limit_tolerance: 1e-9,
        }
    }
}

/// A closed-form configuration: bit 0 shoulder, bit 1 elbow, bit 2 wrist
/// (for a six-axis arm; a SCARA uses bit 0 for its elbow).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Configuration(pub u8);

/// Why no joint vector reaches a pose.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum IkError {
    #[error(
        "pose out of reach: {what} needs {needed:.6} but the arm gives at most {available:.6}"
    )]
    Unreachable {
        what: &'static str,
        needed: Real,
        available: Real,
    },
    #[error("orientation out of reach: {angle:.6} rad from what the axes can give")]
    UnreachableOrientation { angle: Real },
    #[error("joint `{joint}` would be {value:.6}, outside its limits [{min:.6}, {max:.6}]")]
    OutOfLimit {
        joint: String,
        /// the joint's index in the chain, from 0
        index: usize,
        value: Real,
        min: Real,
        max: Real,
    },
    #[error("pose at a singularity: measure {measure:.3e} below {threshold:.3e}")]
    Singular { measure: Real, threshold: Real },
    #[error("no convergence after {iterations} iterations: position error {position_error:.3e} mm, angle error {angle_error:.3e} rad")]
    NoConvergence {
        iterations: usize,
        position_error: Real,
        angle_error: Real,
    },
    #[error("expected {expected} joint values, got {got}")]
    WrongJointCount { expected: usize, got: usize },
}

/// A closed-form failure without allocation (the all-solutions path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RawFailure {
    Unreachable {
        what: &'static str,
        needed: Real,
        available: Real,
    },
    Orientation {
        angle: Real,
    },
}

impl From<RawFailure> for IkError {
    fn from(f: RawFailure) -> IkError {
        match f {
            RawFailure::Unreachable {
                what,
                needed,
                available,
            } => IkError::Unreachable {
                what,
                needed,
                available,
            },
            RawFailure::Orientation { angle } => IkError::UnreachableOrientation { angle },
        }
    }
}

/// The raw closed-form answers, one per configuration (angles not yet
/// fitted to the limits).
pub type Solutions = [Result<JointVec, RawFailure>; 8];

/// Joint screws at q = 0, in the base frame.
#[derive(Clone, Debug)]
struct Screws {
    /// Axis directions (unit).
    w: [Vec3; MAX_JOINTS],
    /// A point on each axis [mm].
    p: [Vec3; MAX_JOINTS],
    /// The flange at q = 0.
    m0: Iso3,
}

impl Screws {
    fn of(chain: &Chain) -> Screws {
        let mut w = [Vec3::zeros(); MAX_JOINTS];
        let mut p = [Vec3::zeros(); MAX_JOINTS];
        let mut t = Iso3::identity();
        for (i, j) in chain.joints.iter().enumerate() {
            let frame = t * j.origin;
            w[i] = frame.rotation * j.axis.into_inner();
            p[i] = frame.translation.vector;
            t = frame;
        }
        Screws {
            w,
            p,
            m0: t * chain.flange_in_body,
        }
    }

    #[inline]
    fn rot(&self, i: usize, q: Real) -> Rot3 {
        Rot3::from_axis_angle(&na::Unit::new_unchecked(self.w[i]), q)
    }
}

#[derive(Clone, Debug)]
struct Wrist6 {
    /// The wrist centre at q = 0 (base frame) and in the flange frame.
    c0: Vec3,
    c_in_flange: na::Point3<Real>,
    /// A unit vector normal to axis 5, for its angle.
    x5: Vec3,
}

#[derive(Clone, Debug)]
struct Scara {
    /// A point of axis 3 in the flange frame.
    p3_in_flange: na::Point3<Real>,
    x_normal: Vec3,
}

#[derive(Clone, Debug)]
struct Gantry {
    /// Inverse of [d0 d1 d2].
    d_inv: na::Matrix3<Real>,
    x_normal: Vec3,
}

#[derive(Clone, Debug)]
enum Family {
    Wrist6(Wrist6),
    Scara(Scara),
    Gantry(Gantry),
    Numeric,
}

/// An inverse-kinematics solver for one chain.
#[derive(Clone, Debug)]
pub struct IkSolver {
    screws: Screws,
    family: Family,
}

fn parallel(a: &Vec3, b: &Vec3) -> bool {
    a.cross(b).norm() < STRUCTURE_EPS
}

/// A unit vector normal to `w`.
fn normal_to(w: &Vec3) -> Vec3 {
    let t = if w.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    (t - w * w.dot(&t)).normalize()
}

/// Distance from point `c` to the line (p, w).
fn line_distance(c: &Vec3, p: &Vec3, w: &Vec3) -> Real {
    let d = c - p;
    (d - w * w.dot(&d)).norm()
}

/// The point nearest to three lines (least squares).
fn nearest_point(p: &[Vec3], w: &[Vec3]) -> Option<Vec3> {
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
struct Angle {
    q: Real,
    c: Real,
    s: Real,
}

impl Angle {
    fn of(q: Real) -> Angle {
        let (s, c) = q.sin_cos();
        Angle { q, c, s }
    }

    fn neg(self) -> Angle {
        Angle {
            q: -self.q,
            c: self.c,
            s: -self.s,
        }
    }
}

/// The rotation by `a` about unit `w`, from the half-angle formulas.
#[inline]
fn rot_cs(w: &Vec3, a: Angle) -> Rot3 {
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
fn trig_roots(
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
fn angle_about(w: &Vec3, x: &Vec3, y: &Vec3) -> Real {
    w.dot(&x.cross(y)).atan2(x.dot(y))
}

/// [`angle_about`] with its cosine and sine.
#[inline]
fn angle_about_cs(w: &Vec3, x: &Vec3, y: &Vec3) -> Angle {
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
/// onto `target`: the (qa, qb) pairs for the two elbow branches.
#[allow(clippy::too_many_arguments)]
#[inline]
fn planar_2r(
    wa: &Vec3,
    pa: &Vec3,
    wb: &Vec3,
    pb: &Vec3,
    c0: &Vec3,
    target: &Vec3,
    hint_b: Real,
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
    )?
    .unwrap_or([Angle::of(hint_b); 2]);
    let mut out = [(Angle::of(0.0), Angle::of(0.0)); 2];
    for (o, qb) in out.iter_mut().zip(roots) {
        let x = b + a * qb.c + ua * qb.s;
        *o = (angle_about_cs(wa, &x, &y), qb);
    }
    Ok(out)
}

impl IkSolver {
    /// Recognise the chain's family and precompute what its closed form
    /// needs; any other chain gets the numeric solver.
    pub fn for_chain(chain: &Chain) -> IkSolver {
        let screws = Screws::of(chain);
        let family = Self::wrist6(chain, &screws)
            .map(Family::Wrist6)
            .or_else(|| Self::scara(chain, &screws).map(Family::Scara))
            .or_else(|| Self::gantry(chain, &screws).map(Family::Gantry))
            .unwrap_or(Family::Numeric);
        IkSolver { screws, family }
    }

    fn wrist6(chain: &Chain, s: &Screws) -> Option<Wrist6> {
        let kinds: Vec<JointKind> = chain.joints.iter().map(|j| j.kind).collect();
        if kinds.len() != 6 || kinds.iter().any(|k| k.is_prismatic()) {
            return None;
        }
        let w = &s.w;
        let p = &s.p;
        if !parallel(&w[1], &w[2]) || parallel(&w[0], &w[1]) {
            return None;
        }
        if parallel(&w[3], &w[4]) || parallel(&w[4], &w[5]) {
            return None;
        }
        let c0 = nearest_point(&p[3..6], &w[3..6])?;
        let tol = STRUCTURE_EPS * chain.reach.max(1.0);
        if (3..6).any(|i| line_distance(&c0, &p[i], &w[i]) > tol) {
            return None;
        }
        // Parallel axes 1 and 2 must be distinct, and the centre off axis 2.
        if line_distance(&p[2], &p[1], &w[1]) < tol || line_distance(&c0, &p[2], &w[2]) < tol {
            return None;
        }
        Some(Wrist6 {
            c0,
            c_in_flange: s.m0.inverse_transform_point(&na::Point3::from(c0)),
            x5: normal_to(&w[5]),
        })
    }

    fn scara(chain: &Chain, s: &Screws) -> Option<Scara> {
        let kinds: Vec<JointKind> = chain.joints.iter().map(|j| j.kind).collect();
        if kinds.len() != 4
            || !kinds[2].is_prismatic()
            || [0, 1, 3].iter().any(|&i| kinds[i].is_prismatic())
        {
            return None;
        }
        let w = &s.w;
        if !(1..4).all(|i| parallel(&w[0], &w[i])) {
            return None;
        }
        let tol = STRUCTURE_EPS * chain.reach.max(1.0);
        if line_distance(&s.p[1], &s.p[0], &w[0]) < tol
            || line_distance(&s.p[3], &s.p[1], &w[1]) < tol
        {
            return None;
        }
        Some(Scara {
            p3_in_flange: s.m0.inverse_transform_point(&na::Point3::from(s.p[3])),
            x_normal: normal_to(&w[0]),
        })
    }

    fn gantry(chain: &Chain, s: &Screws) -> Option<Gantry> {
        let kinds: Vec<JointKind> = chain.joints.iter().map(|j| j.kind).collect();
        if kinds.len() != 4 || !(0..3).all(|i| kinds[i].is_prismatic()) || kinds[3].is_prismatic() {
            return None;
        }
        let d = na::Matrix3::from_columns(&[s.w[0], s.w[1], s.w[2]]);
        if d.determinant().abs() < 1e-6 {
            return None;
        }
        Some(Gantry {
            d_inv: d.try_inverse()?,
            x_normal: normal_to(&s.w[3]),
        })
    }

    /// Number of closed-form configurations (0: numeric solver only).
    pub fn configurations(&self) -> usize {
        match self.family {
            Family::Wrist6(_) => 8,
            Family::Scara(_) => 2,
            Family::Gantry(_) => 1,
            Family::Numeric => 0,
        }
    }

    /// Every closed-form solution for `flange_in_base`, written into
    /// `out[..configurations()]`. `hint` (the current joints) fills in the
    /// free joint at a singularity. Angles are not fitted to the limits.
    pub fn solve_all(&self, flange_in_base: &Iso3, hint: &[Real], out: &mut Solutions) -> usize {
        let h = |i: usize| hint.get(i).copied().unwrap_or(0.0);
        match &self.family {
            Family::Wrist6(wr) => {
                self.solve_wrist6(wr, flange_in_base, &h, out);
                8
            }
            Family::Scara(sc) => {
                self.solve_scara(sc, flange_in_base, &h, out);
                2
            }
            Family::Gantry(g) => {
                out[0] = self.solve_gantry(g, flange_in_base);
                1
            }
            Family::Numeric => 0,
        }
    }

    fn solve_wrist6(
        &self,
        wr: &Wrist6,
        target: &Iso3,
        h: &dyn Fn(usize) -> Real,
        out: &mut Solutions,
    ) {
        let s = &self.screws;
        let (w, p) = (&s.w, &s.p);
        let u = w[1];
        let ct = (target * wr.c_in_flange).coords;
        // Joint 0: the wrist centre's height along the parallel axes is
        // fixed, u·(e^{-ξ0 q0} c_t) = u·c0.
        let v = ct - p[0];
        let wv = w[0].dot(&v);
        let uw = u.dot(&w[0]);
        let a = u.dot(&v) - wv * uw;
        let b = -u.dot(&w[0].cross(&v));
        let c = u.dot(&wr.c0) - u.dot(&p[0]) - wv * uw;
        let q0s = match trig_roots(a, b, c, "the wrist centre's offset from the first axis") {
            Ok(Some(r)) => r,
            Ok(None) => [Angle::of(h(0)); 2],
            Err(f) => {
                out.iter_mut().for_each(|o| *o = Err(f));
                return;
            }
        };
        let rt = target.rotation * s.m0.rotation.inverse();
        // Axes 1 and 2 are parallel: their two turns are one about w1.
        let sigma = w[1].dot(&w[2]).signum();
        for (si, &q0) in q0s.iter().enumerate() {
            let r0 = rot_cs(&w[0], q0.neg());
            let c1 = p[0] + r0 * v;
            let arm = match planar_2r(&w[1], &p[1], &w[2], &p[2], &wr.c0, &c1, h(2)) {
                Ok(a) => a,
                Err(f) => {
                    for e in 0..2 {
                        for wb in 0..2 {
                            out[si | e << 1 | wb << 2] = Err(f);
                        }
                    }
                    continue;
                }
            };
            for (ei, &(q1, q2)) in arm.iter().enumerate() {
                let q12 = Angle {
                    q: q1.q + sigma * q2.q,
                    c: q1.c * q2.c - sigma * q1.s * q2.s,
                    s: q1.s * q2.c + sigma * q1.c * q2.s,
                };
                let r_arm = r0.inverse() * rot_cs(&w[1], q12);
                let rw = r_arm.inverse() * rt;
                let wrists = wrist_solve(&w[3], &w[4], &w[5], &wr.x5, &rw, h(3));
                for (wi, sol) in wrists.iter().enumerate() {
                    out[si | ei << 1 | wi << 2] = match sol {
                        Ok((q3, q4, q5)) => {
                            let q = JointVec::from_array([q0.q, q1.q, q2.q, *q3, *q4, *q5]);
                            Ok(q)
                        }
                        Err(f) => Err(*f),
                    };
                }
            }
        }
    }

    fn solve_scara(
        &self,
        sc: &Scara,
        target: &Iso3,
        h: &dyn Fn(usize) -> Real,
        out: &mut Solutions,
    ) {
        let s = &self.screws;
        let (w, p) = (&s.w, &s.p);
        let u = w[0];
        let r_err = target.rotation * s.m0.rotation.inverse();
        let tilt = (r_err * u).dot(&u).clamp(-1.0, 1.0).acos();
        if tilt > 1e-9 {
            out[0] = Err(RawFailure::Orientation { angle: tilt });
            out[1] = out[0];
            return;
        }
        let theta = angle_about(&u, &sc.x_normal, &(r_err * sc.x_normal));
        let ct = (target * sc.p3_in_flange).coords;
        let q2 = u.dot(&(ct - p[3])) / u.dot(&w[2]);
        let c0 = p[3] + w[2] * q2;
        match planar_2r(&w[0], &p[0], &w[1], &p[1], &c0, &ct, h(1)) {
            Ok(arm) => {
                for (ei, &(a0, a1)) in arm.iter().enumerate() {
                    let (q0, q1) = (a0.q, a1.q);
                    let (s0, s1, s3) = (u.dot(&w[0]), u.dot(&w[1]), u.dot(&w[3]));
                    let q3 = s3 * (theta - s0 * q0 - s1 * q1);
                    let q = JointVec::from_array([q0, q1, q2, q3]);
                    out[ei] = Ok(q);
                }
            }
            Err(f) => {
                out[0] = Err(f);
                out[1] = Err(f);
            }
        }
    }

    fn solve_gantry(&self, g: &Gantry, target: &Iso3) -> Result<JointVec, RawFailure> {
        let s = &self.screws;
        let w3 = s.w[3];
        let r_err = target.rotation * s.m0.rotation.inverse();
        let tilt = (r_err * w3).dot(&w3).clamp(-1.0, 1.0).acos();
        if tilt > 1e-9 {
            return Err(RawFailure::Orientation { angle: tilt });
        }
        let q3 = angle_about(&w3, &g.x_normal, &(r_err * g.x_normal));
        let wrist = s.p[3] + s.rot(3, q3) * (s.m0.translation.vector - s.p[3]);
        let d = g.d_inv * (target.translation.vector - wrist);
        let q = JointVec::from_array([d.x, d.y, d.z, q3]);
        Ok(q)
    }

    /// The closed-form configuration `q` is in (the one whose solution for
    /// q's own flange pose is q); `None` for a numeric-only chain.
    pub fn configuration_of(&self, chain: &Chain, q: &[Real]) -> Option<Configuration> {
        let n = self.configurations();
        if n == 0 {
            return None;
        }
        let mut sols = empty_solutions();
        self.solve_all(&chain.flange_in_base(q), q, &mut sols);
        let mut best = None;
        let mut best_d = Real::INFINITY;
        for (i, s) in sols.iter().take(n).enumerate() {
            if let Ok(sq) = s {
                let d: Real = chain
                    .joints
                    .iter()
                    .zip(sq.iter().zip(q))
                    .map(|(j, (a, b))| {
                        let diff = a - b;
                        if j.kind.is_prismatic() {
                            diff.abs()
                        } else {
                            crate::math::wrap_angle(diff).abs()
                        }
                    })
                    .sum();
                if d < best_d {
                    best_d = d;
                    best = Some(Configuration(i as u8));
                }
            }
        }
        best
    }

    /// The joint vector reaching `flange_in_base`, within the limits, from
    /// the `current` joints: closed form where the chain has one (in the
    /// configuration the policy asks for, angles turned by whole turns to be
    /// nearest to `current`, then polished), else damped least squares.
    pub fn solve(
        &self,
        chain: &Chain,
        flange_in_base: &Iso3,
        current: &[Real],
        config: &IkConfig,
    ) -> Result<JointVec, IkError> {
        let wanted = match config.policy {
            ConfigurationPolicy::Keep => self.configuration_of(chain, current),
            ConfigurationPolicy::Nearest => None,
        };
        self.solve_in(chain, flange_in_base, current, wanted, config)
    }

    /// [`IkSolver::solve`] in a given closed-form configuration (`None`:
    /// any, nearest to `current`), for callers that know it already, e.g.
    /// along a path, and so skip finding the current one.
    pub fn solve_in(
        &self,
        chain: &Chain,
        flange_in_base: &Iso3,
        current: &[Real],
        wanted: Option<Configuration>,
        config: &IkConfig,
    ) -> Result<JointVec, IkError> {
        if current.len() != chain.dof() {
            return Err(IkError::WrongJointCount {
                expected: chain.dof(),
                got: current.len(),
            });
        }
        let n = self.configurations();
        let q = if n == 0 {
            dls(chain, flange_in_base, current, config)?
        } else {
            let mut sols = empty_solutions();
            self.solve_all(flange_in_base, current, &mut sols);
            let mut best: Option<(Real, JointVec)> = None;
            let mut first_error: Option<IkError> = None;
            for (i, s) in sols.iter().take(n).enumerate() {
                if wanted.is_some_and(|c| c.0 as usize != i) {
                    continue;
                }
                let attempt = s
                    .map_err(IkError::from)
                    .and_then(|raw| fit_to_limits(chain, &raw, current, config))
                    .and_then(|fitted| polish(chain, flange_in_base, &fitted, config));
                match attempt {
                    Ok(q) => {
                        let d = distance(&q, current);
                        if best.as_ref().is_none_or(|(bd, _)| d < *bd) {
                            best = Some((d, q));
                        }
                    }
                    Err(e) => {
                        first_error.get_or_insert(e);
                    }
                }
            }
            match best {
                Some((_, q)) => q,
                None => {
                    return Err(first_error.unwrap_or(IkError::NoConvergence {
                        iterations: 0,
                        position_error: Real::NAN,
                        angle_error: Real::NAN,
                    }))
                }
            }
        };
        if let Some(measure) = chain.singularity_below(&q, config.singularity_threshold) {
            return Err(IkError::Singular {
                measure,
                threshold: config.singularity_threshold,
            });
        }
        Ok(q)
    }
}

/// `Solutions` filled with a placeholder failure.
pub fn empty_solutions() -> Solutions {
    [Err(RawFailure::Orientation { angle: Real::NAN }); 8]
}

/// Spherical wrist: Rot(w3,q3) Rot(w4,q4) Rot(w5,q5) = `rw`, two branches.
#[inline]
fn wrist_solve(
    w3: &Vec3,
    w4: &Vec3,
    w5: &Vec3,
    x5: &Vec3,
    rw: &Rot3,
    hint3: Real,
) -> [Result<(Real, Real, Real), RawFailure>; 2] {
    let t = rw * w5;
    let k = w3.dot(&t);
    let w45 = w4.dot(w5);
    let w34 = w3.dot(w4);
    let a = w3.dot(w5) - w45 * w34;
    let b = w3.dot(&w4.cross(w5));
    let c = k - w34 * w45;
    let roots = match trig_roots(a, b, c, "the wrist's reach in orientation") {
        Ok(Some(r)) => r,
        Ok(None) => [Angle::of(0.0); 2],
        Err(f) => return [Err(f), Err(f)],
    };
    let tp = t - w3 * w3.dot(&t);
    let t5 = rw.inverse() * w3;
    let t5p = t5 - w5 * w5.dot(&t5);
    let mut out = [Ok((0.0, 0.0, 0.0)); 2];
    for (o, a4) in out.iter_mut().zip(roots) {
        let q4 = a4.q;
        let r4 = rot_cs(w4, a4);
        let v = r4 * w5;
        let vp = v - w3 * w3.dot(&v);
        let q3 = if vp.norm() < 1e-9 || tp.norm() < 1e-9 {
            // Axes 3 and 5 aligned: only q3 + q5 matters; keep q3.
            hint3
        } else {
            angle_about(w3, &vp, &tp)
        };
        // q5 the same way from the other end: rwᵀ w3 = R5ᵀ R4ᵀ w3.
        let v5 = r4.inverse() * w3;
        let v5p = v5 - w5 * w5.dot(&v5);
        let q5 = if vp.norm() < 1e-9 || tp.norm() < 1e-9 || v5p.norm() < 1e-9 || t5p.norm() < 1e-9 {
            let r3 = Rot3::from_axis_angle(&na::Unit::new_unchecked(*w3), q3);
            let r5 = (r3 * r4).inverse() * rw;
            angle_about(w5, x5, &(r5 * x5))
        } else {
            -angle_about(w5, &v5p, &t5p)
        };
        *o = Ok((q3, q4, q5));
    }
    out
}

/// Distance between joint vectors (sum of absolute differences).
fn distance(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
}

/// Turn each revolute angle by whole turns to lie within its limits and
/// nearest to `current`; errors name the first joint that cannot.
pub fn fit_to_limits(
    chain: &Chain,
    raw: &[Real],
    current: &[Real],
    config: &IkConfig,
) -> Result<JointVec, IkError> {
    let mut q = JointVec::from_slice(raw).ok_or(IkError::WrongJointCount {
        expected: chain.dof(),
        got: raw.len(),
    })?;
    let tol = config.limit_tolerance;
    for (i, j) in chain.joints.iter().enumerate() {
        let v = q[i];
        let cur = current.get(i).copied().unwrap_or(0.0);
        let (lo, hi) = (j.limits.min - tol, j.limits.max + tol);
        let fitted = match j.kind {
            JointKind::Prismatic => (v >= lo && v <= hi).then_some(v),
            JointKind::Continuous => Some(v + 2.0 * PI * ((cur - v) / (2.0 * PI)).round()),
            JointKind::Revolute => {
                let k_lo = ((lo - v) / (2.0 * PI)).ceil();
                let k_hi = ((hi - v) / (2.0 * PI)).floor();
                (k_lo <= k_hi)
                    .then(|| v + 2.0 * PI * ((cur - v) / (2.0 * PI)).round().clamp(k_lo, k_hi))
            }
        };
        match fitted {
            Some(f) => q[i] = f.clamp(j.limits.min, j.limits.max),
            None => {
                let shown = if j.kind.is_prismatic() {
                    v
                } else {
                    crate::math::wrap_angle(v)
                };
                return Err(IkError::OutOfLimit {
                    joint: j.name.clone(),
                    index: i,
                    value: shown,
                    min: j.limits.min,
                    max: j.limits.max,
                });
            }
        }
    }
    Ok(q)
}

/// Position error [mm], angle error [rad] and the scaled error twist of
/// `q` against `target`.
#[inline]
fn pose_error(chain: &Chain, q: &[Real], target: &Iso3) -> (Real, Real, na::Vector6<Real>) {
    let t = chain.flange_in_base(q);
    let dp = target.translation.vector - t.translation.vector;
    let dr = (target.rotation * t.rotation.inverse()).scaled_axis();
    let l = chain.reach;
    let e = na::Vector6::new(dp.x / l, dp.y / l, dp.z / l, dr.x, dr.y, dr.z);
    (dp.norm(), dr.norm(), e)
}

/// Newton steps from a closed-form answer down to the tolerances.
fn polish(
    chain: &Chain,
    target: &Iso3,
    q: &JointVec,
    config: &IkConfig,
) -> Result<JointVec, IkError> {
    let (pe, ae, _) = pose_error(chain, q, target);
    if pe <= config.position_tolerance && ae <= config.angle_tolerance {
        return Ok(*q);
    }
    let polish_config = IkConfig {
        max_iterations: config.max_iterations.min(20),
        ..*config
    };
    dls(chain, target, q, &polish_config)
}

/// Damped least squares (Levenberg–Marquardt) from `start`, keeping every
/// joint within its limits: a joint at a limit whose step would push it
/// further is frozen for that step.
pub fn dls(
    chain: &Chain,
    target: &Iso3,
    start: &[Real],
    config: &IkConfig,
) -> Result<JointVec, IkError> {
    let n = chain.dof();
    let mut q = JointVec::from_slice(start).ok_or(IkError::WrongJointCount {
        expected: n,
        got: start.len(),
    })?;
    if start.len() != n {
        return Err(IkError::WrongJointCount {
            expected: n,
            got: start.len(),
        });
    }
    for (v, j) in q.iter_mut().zip(&chain.joints) {
        *v = v.clamp(j.limits.min, j.limits.max);
    }
    let l = chain.reach;
    let (mut pe, mut ae, mut e) = pose_error(chain, &q, target);
    let mut cost = e.norm_squared();
    let mut lambda: Real = 1e-3;
    const LAMBDA_MIN: Real = 1e-9;
    let mut iterations = 0;
    while iterations < config.max_iterations {
        if pe <= config.position_tolerance && ae <= config.angle_tolerance {
            return Ok(q);
        }
        iterations += 1;
        let jac = chain.scaled_jacobian(&chain.jacobian(&q));
        let jtj = jac.transpose() * jac;
        let jte = jac.transpose() * e;
        let mut frozen = [false; MAX_JOINTS];
        let mut step = na::SVector::<Real, MAX_JOINTS>::zeros();
        for _ in 0..=n {
            let mut a = jtj;
            let mut b = jte;
            for i in 0..MAX_JOINTS {
                if i >= n || frozen[i] {
                    a.row_mut(i).fill(0.0);
                    a.column_mut(i).fill(0.0);
                    b[i] = 0.0;
                }
                a[(i, i)] += lambda * lambda;
            }
            step = match a.cholesky() {
                Some(ch) => ch.solve(&b),
                None => break,
            };
            let mut changed = false;
            for (i, j) in chain.joints.iter().enumerate() {
                if frozen[i] {
                    continue;
                }
                let d = if j.kind.is_prismatic() {
                    step[i] * l
                } else {
                    step[i]
                };
                let at_min = q[i] <= j.limits.min + config.limit_tolerance && d < 0.0;
                let at_max = q[i] >= j.limits.max - config.limit_tolerance && d > 0.0;
                if at_min || at_max {
                    frozen[i] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let mut trial = q;
        for (i, j) in chain.joints.iter().enumerate() {
            if frozen[i] {
                continue;
            }
            let d = if j.kind.is_prismatic() {
                step[i] * l
            } else {
                step[i]
            };
            trial[i] = (q[i] + d).clamp(j.limits.min, j.limits.max);
        }
        let (tpe, tae, te) = pose_error(chain, &trial, target);
        let tcost = te.norm_squared();
        if tcost < cost {
            q = trial;
            (pe, ae, e, cost) = (tpe, tae, te, tcost);
            lambda = (lambda * 0.1).max(LAMBDA_MIN);
        } else {
            lambda *= 10.0;
            if lambda > 1e3 {
                break;
            }
        }
    }
    if pe <= config.position_tolerance && ae <= config.angle_tolerance {
        return Ok(q);
    }
    Err(IkError::NoConvergence {
        iterations,
        position_error: pe,
        angle_error: ae,
    })
}
