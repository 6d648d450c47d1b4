//! The numeric solver: damped least squares with joint limits for any
//! chain, and the Newton polish of the closed-form answers.

use nalgebra as na;

use super::{IkConfig, IkError};
use crate::math::{Iso3, Real};
use crate::robot::chain::{Chain, JointVec, MAX_JOINTS};

/// Position error [mm], angle error [rad] and the scaled error twist of
/// `q` against `target`.
#[inline]
fn pose_error(chain: &Chain, q: &[Real], target: &Iso3) -> (Real, Real, na::Vector6<Real>) {
    pose_error_of(chain, &chain.flange_in_base(q), target)
}

/// [`pose_error`] of the flange pose `t` (already computed).
#[inline]
pub(super) fn pose_error_of(
    chain: &Chain,
    t: &Iso3,
    target: &Iso3,
) -> (Real, Real, na::Vector6<Real>) {
    let dp = target.translation.vector - t.translation.vector;
    let dr = (target.rotation * t.rotation.inverse()).scaled_axis();
    let l = chain.reach;
    let e = na::Vector6::new(dp.x / l, dp.y / l, dp.z / l, dr.x, dr.y, dr.z);
    (dp.norm(), dr.norm(), e)
}

/// Newton steps from a closed-form answer down to the tolerances.
pub(super) fn polish(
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
