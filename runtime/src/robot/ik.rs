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

mod gantry;
mod numeric;
mod scara;
mod subproblem;
mod wrist6;

pub use numeric::dls;

use nalgebra as na;
use thiserror::Error;

use super::chain::{Chain, JointKind, JointVec, MAX_JOINTS};
use super::kinematics::{Jacobian, Lu6};
use crate::math::{Iso3, Real, Rot3, Vec3, PI};
use gantry::Gantry;
use numeric::{polish, pose_error_of};
use scara::Scara;
use wrist6::Wrist6;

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
    /// A distance of the arm's plane outside what two parallel axes reach:
    /// [mm] all four.
    #[error(
        "pose out of reach: {what} is {distance:.3} mm, and the arm reaches from {min:.3} to {max:.3} mm"
    )]
    OutOfReach {
        what: &'static str,
        distance: Real,
        min: Real,
        max: Real,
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
    OutOfReach {
        what: &'static str,
        distance: Real,
        min: Real,
        max: Real,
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
            RawFailure::OutOfReach {
                what,
                distance,
                min,
                max,
            } => IkError::OutOfReach {
                what,
                distance,
                min,
                max,
            },
            RawFailure::Orientation { angle } => IkError::UnreachableOrientation { angle },
        }
    }
}

/// An IK answer with what its own check computed at it: the flange pose
/// and the Jacobian there (a path sample's joint speeds need them).
#[derive(Clone, Debug)]
pub struct Tracked {
    pub q: JointVec,
    /// the flange in the base frame at `q`
    pub flange_in_base: Iso3,
    /// every body frame in the base frame at `q`, base first
    pub bodies: [Iso3; MAX_JOINTS + 1],
    /// each body frame in its parent body's frame at `q`
    /// (`joints[i].child_in_parent(q[i])`, for the RNEA of the same q)
    pub joints_in_parent: [Iso3; MAX_JOINTS],
    /// the geometric Jacobian at the flange at `q`
    pub jacobian: Jacobian,
    /// its LU when it is square (six axes), which gave the singularity
    /// check its determinant and solves for the joint speeds
    pub square: Option<Lu6>,
}

impl Default for Tracked {
    /// No joints, identities and zeros: a place for
    /// [`IkSolver::solve_tracking_into`] to write into.
    fn default() -> Tracked {
        Tracked {
            q: JointVec::from_array([]),
            flange_in_base: Iso3::identity(),
            bodies: [Iso3::identity(); MAX_JOINTS + 1],
            joints_in_parent: [Iso3::identity(); MAX_JOINTS],
            jacobian: Jacobian::zeros(),
            square: None,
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
        let q = self.solve_unchecked(chain, flange_in_base, current, wanted, config)?;
        if let Some(measure) = chain.singularity_below(&q, config.singularity_threshold) {
            return Err(IkError::Singular {
                measure,
                threshold: config.singularity_threshold,
            });
        }
        Ok(q)
    }

    /// [`IkSolver::solve_in`] for a point of a path, with the flange pose
    /// and the Jacobian at the answer: a six-axis wrist arm in a known
    /// configuration computes that configuration's closed form alone (not
    /// all eight) and checks it and its singularity measure with one
    /// FK-and-Jacobian pass, and its singularity test (the same bound) with
    /// the determinant of the square Jacobian's LU, which then solves for the
    /// joint speeds. The answer is [`IkSolver::solve_in`]'s bit for bit, and
    /// so are the errors but within rounding of the singularity bound.
    pub fn solve_tracking(
        &self,
        chain: &Chain,
        flange_in_base: &Iso3,
        current: &[Real],
        wanted: Option<Configuration>,
        config: &IkConfig,
    ) -> Result<Tracked, IkError> {
        let mut out = Tracked::default();
        self.solve_tracking_into(chain, flange_in_base, current, wanted, config, &mut out)?;
        Ok(out)
    }

    /// [`IkSolver::solve_tracking`] into `out` (a path's caller keeps one:
    /// the answer is 1.8 kB, and moving it cost more than computing parts
    /// of it). On an error `out` holds no answer.
    pub fn solve_tracking_into(
        &self,
        chain: &Chain,
        flange_in_base: &Iso3,
        current: &[Real],
        wanted: Option<Configuration>,
        config: &IkConfig,
        out: &mut Tracked,
    ) -> Result<(), IkError> {
        let (Family::Wrist6(wr), Some(c)) = (&self.family, wanted) else {
            out.q = self.solve_unchecked(chain, flange_in_base, current, wanted, config)?;
            (out.flange_in_base, out.jacobian) = chain.bodies_joints_flange_and_jacobian(
                &out.q,
                &mut out.bodies,
                &mut out.joints_in_parent,
            );
            out.square = None;
            return match chain.singularity_below_of(&out.jacobian, config.singularity_threshold) {
                Some(measure) => Err(IkError::Singular {
                    measure,
                    threshold: config.singularity_threshold,
                }),
                None => Ok(()),
            };
        };
        if current.len() != chain.dof() {
            return Err(IkError::WrongJointCount {
                expected: chain.dof(),
                got: current.len(),
            });
        }
        let h = |i: usize| current.get(i).copied().unwrap_or(0.0);
        let raw = self
            .solve_wrist6_one(wr, flange_in_base, &h, c.0)
            .map_err(IkError::from)?;
        out.q = fit_to_limits(chain, &raw, current, config)?;
        // polish's own test, on the pose of the FK-and-Jacobian pass
        (out.flange_in_base, out.jacobian) = chain.bodies_joints_flange_and_jacobian(
            &out.q,
            &mut out.bodies,
            &mut out.joints_in_parent,
        );
        let (pe, ae, _) = pose_error_of(chain, &out.flange_in_base, flange_in_base);
        if pe > config.position_tolerance || ae > config.angle_tolerance {
            out.q = polish(chain, flange_in_base, &out.q, config)?;
            (out.flange_in_base, out.jacobian) = chain.bodies_joints_flange_and_jacobian(
                &out.q,
                &mut out.bodies,
                &mut out.joints_in_parent,
            );
        }
        // six revolute axes: one LU of the square Jacobian for the
        // singularity bound here and the joint speeds after
        let lu = Lu6::new(&out.jacobian.fixed_view::<6, 6>(0, 0).into_owned());
        if let Some(measure) = chain.singularity_below_square(
            &out.jacobian,
            lu.determinant(),
            config.singularity_threshold,
        ) {
            return Err(IkError::Singular {
                measure,
                threshold: config.singularity_threshold,
            });
        }
        out.square = Some(lu);
        Ok(())
    }

    /// [`IkSolver::solve_in`] without its singularity check.
    fn solve_unchecked(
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
        Ok(q)
    }
}

/// `Solutions` filled with a placeholder failure.
pub fn empty_solutions() -> Solutions {
    [Err(RawFailure::Orientation { angle: Real::NAN }); 8]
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
            // already within the limits and less than half a turn from
            // `current`: no whole turn to add (k_lo ≤ 0 ≤ k_hi since lo ≤ v
            // ≤ hi, and |cur − v| / 2π < 0.48 rounds to ±0), so the general
            // case below gives v + 2π·(±0) = v, the same bits for v ≠ 0
            // (a zero may change its sign there: it takes that path)
            JointKind::Revolute | JointKind::Continuous
                if v != 0.0 && v >= lo && v <= hi && (cur - v).abs() < 3.0 =>
            {
                Some(v)
            }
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
