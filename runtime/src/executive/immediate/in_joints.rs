//! `FIXER IMMEDIAT VITESSE` during a VIA chain blended in joint space (a
//! chain with a LIBRE segment, or its IMMEDIAT transition): the rest of the
//! chain's joint path, kept as it is, re-timed from where the robot is by
//! the same moving-entry pass as a cartesian path's (path_timing.rs,
//! [`crate::profile::along`]), one space down.
//!
//! The path is the chain's own samples on its own time τ from the change
//! (cubic Hermite between them, from their positions and speeds, so q'(τ)
//! is the chain's q̇ at each sample); the time law σ(t) along it keeps
//! σ̇ = 1 at the change (the velocity is the robot's), then σ̇² ≤ 1 until
//! the nearest point from which every limit lets it reach k = c / C, and
//! σ̇² ≤ k² after (C the coefficient the chain was planned with). Each
//! joint's speed (|q'|·σ̇) and acceleration (q'·σ̈ + q''·σ̇²) bound the pass;
//! the samples are then checked like any path — the joint limits and
//! torques, and the cartesian limits on a chain with a CARTESIEN segment —
//! and a limit a sample still breaks is lowered by its excess and the path
//! timed again. The last pose is the chain's own: σ ends at the last
//! sample, at rest.

use super::super::joint_path::{JointPath, PathSample};
use super::super::path_timing::cartesian_slot;
use super::super::via::JointChain;
use super::super::*;
use crate::math::Vec3;
use crate::path::sample_times;
use crate::profile::along::{self, intersect, linear_range, norm_range};
use std::rc::Rc;

/// Grid knots per trajectory period, and the grid's bounds (as
/// path_timing.rs).
const KNOTS_PER_PERIOD: Real = 8.0;
const MIN_KNOTS: usize = 64;
const MAX_KNOTS: usize = 4000;

/// The margin under a limit a sample broke, once lowered.
const MARGIN: Real = 1e-3;

/// How many times the path is timed again after a sample broke a limit.
const MAX_RETIMES: usize = 8;

/// A chain's joint path from the change: nodes (τ [s], q, q̇) from τ = 0
/// (the robot's joints and speeds) to the chain's last sample.
struct Geometry {
    t: Vec<Real>,
    q: Vec<JointVec>,
    qd: Vec<JointVec>,
}

impl Geometry {
    /// The part of `path` after its time `at`, entered at `q` moving at `qd`.
    fn after(path: &JointPath, at: Real, q: &JointVec, qd: &JointVec) -> Geometry {
        let eps = 1e-9 * path.period;
        let mut g = Geometry {
            t: vec![0.0],
            q: vec![*q],
            qd: vec![*qd],
        };
        for s in path.samples.iter().filter(|s| s.t > at + eps) {
            g.t.push(s.t - at);
            g.q.push(s.q);
            g.qd.push(s.qd);
        }
        g
    }

    /// [s of the chain's own time]
    fn duration(&self) -> Real {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// q at τ (the cubic Hermite of the node interval: the nodes' joints
    /// and speeds), q' and q'' (the speeds linear between the nodes, as the
    /// servo interpolates them and as the chain's accelerations were
    /// checked: q'' the change of speed over the interval).
    fn at(&self, tau: Real) -> (JointVec, JointVec, JointVec) {
        let n = self.t.len();
        let (mut q, mut d1, mut d2) = (self.q[0], self.q[0], self.q[0]);
        d1.as_mut_slice().fill(0.0);
        d2.as_mut_slice().fill(0.0);
        if n < 2 {
            return (q, d1, d2);
        }
        let i = (self.t.partition_point(|&x| x <= tau).max(1) - 1).min(n - 2);
        let h = self.t[i + 1] - self.t[i];
        if h <= 0.0 {
            return (self.q[i + 1], self.qd[i + 1], d2);
        }
        let u = ((tau - self.t[i]) / h).clamp(0.0, 1.0);
        let (u2, u3) = (u * u, u * u * u);
        let (h00, h10, h01, h11) = (
            2.0 * u3 - 3.0 * u2 + 1.0,
            u3 - 2.0 * u2 + u,
            -2.0 * u3 + 3.0 * u2,
            u3 - u2,
        );
        let (p0, m0, p1, m1) = (&self.q[i], &self.qd[i], &self.q[i + 1], &self.qd[i + 1]);
        for j in 0..q.len() {
            let (a, b, c, d) = (p0[j], h * m0[j], p1[j], h * m1[j]);
            q[j] = h00 * a + h10 * b + h01 * c + h11 * d;
            d1[j] = m0[j] + u * (m1[j] - m0[j]);
            d2[j] = (m1[j] - m0[j]) / h;
        }
        (q, d1, d2)
    }
}

/// Factors (≤ 1) on the limits the pass works to, lowered where a sample
/// still broke one.
struct Scales {
    /// per joint: speed, acceleration
    joints: Vec<[Real; 2]>,
    /// translation speed, acceleration, rotation speed, acceleration
    cartesian: [Real; 4],
}

impl Scales {
    fn new(dof: usize) -> Scales {
        Scales {
            // the chain's own timing is within the limits: the pass works
            // to them (its σ̇ = 1 keeps them), lowered only where a sample
            // breaks one
            joints: vec![[1.0; 2]; dof],
            cartesian: [1.0; 4],
        }
    }

    /// Lower the limit `e` names by its excess; false when `e` names none.
    fn lower(&mut self, e: &MotionError) -> bool {
        let by = |value: Real, limit: Real| (limit / value).min(1.0) * (1.0 - MARGIN);
        match e {
            MotionError::PathJointRate {
                joint,
                what,
                value,
                limit,
                ..
            } => {
                let k = match what {
                    Quantity::Speed => 0,
                    // a torque is lowered with the accelerations it needs
                    Quantity::Acceleration | Quantity::Torque => 1,
                    Quantity::Position => return false,
                };
                self.joints[joint.index - 1][k] *= by(*value, *limit);
                true
            }
            MotionError::CartesianLimit {
                what, value, limit, ..
            } => {
                self.cartesian[cartesian_slot(what)] *= by(*value, *limit);
                true
            }
            _ => false,
        }
    }
}

impl Executive {
    /// `FIXER IMMEDIAT VITESSE A c` on the joint-space chain `path` at its
    /// time `at` [s], the joints there `q` moving at `qd`: the rest of its
    /// joint path at c / C of its own timing.
    pub(in crate::executive) fn speed_in_joints(
        &self,
        path: &JointPath,
        chain: &JointChain,
        at: Real,
        q: &JointVec,
        qd: &JointVec,
        c: Real,
    ) -> Result<JointPath, MotionError> {
        let k = c / chain.speed;
        let geo = Geometry::after(path, at, q, qd);
        let left = geo.duration();
        // σ̇ from 1 to k at each joint's full acceleration (σ̈ = −a/|q̇|)
        // covers (1 − k²)·|q̇|/(2a) of σ: where the search starts
        let limits = &self.robots[path.robot].limits;
        let first = qd
            .iter()
            .zip(limits)
            .map(|(v, l)| (1.0 - (k * k).min(1.0)) * v.abs() / (2.0 * l.acceleration))
            .fold(self.config.trajectory_period, Real::max);
        // the blends' starts still ahead, on the chain's time from the
        // change (MODFON's steps wait there)
        let starts: Vec<Real> = path
            .segment_starts
            .iter()
            .filter(|&&s| s > at)
            .map(|&s| s - at)
            .collect();
        let mut out = super::along::nearest(first, left, |reach| {
            let cap = move |sigma: Real| match k < 1.0 {
                // slower: its own speed until it must brake to reach k
                true if sigma < reach => 1.0,
                _ => k * k,
            };
            self.retime_in_joints(path, chain, &geo, (q, qd), &starts, &cap)
        })?;
        out.in_joints = Some(Rc::new(JointChain {
            speed: c,
            ..chain.clone()
        }));
        Ok(out)
    }

    /// `geo` timed under σ̇² ≤ `cap(σ)` (σ̇ = 1 at 0), sampled and checked;
    /// `NoTiming` when no timing within the limits follows it from there.
    fn retime_in_joints(
        &self,
        path: &JointPath,
        chain: &JointChain,
        geo: &Geometry,
        (q0, qd0): (&JointVec, &JointVec),
        starts: &[Real],
        cap: &dyn Fn(Real) -> Real,
    ) -> Result<JointPath, MotionError> {
        let rs = &self.robots[path.robot];
        let dof = q0.len();
        let period = self.config.trajectory_period;
        let total = geo.duration();
        let n = ((total / period * KNOTS_PER_PERIOD).ceil() as usize).clamp(MIN_KNOTS, MAX_KNOTS);
        let sigma: Vec<Real> = (0..=n).map(|i| total * i as Real / n as Real).collect();
        let d: Vec<(JointVec, JointVec)> = sigma
            .iter()
            .map(|&s| {
                let (_, d1, d2) = geo.at(s);
                (d1, d2)
            })
            .collect();
        // a chain with a CARTESIEN segment keeps the cartesian limits: the
        // frame's twist along σ (p', ω' from the joints' q') and its change
        // (p'', ω''), so that they bound the pass as a cartesian path's do
        let cart = self.path_settings(path.robot)?.cartesian;
        let frame_d: Option<Vec<(Vec3, Vec3, Vec3, Vec3)>> = chain.cartesian.then(|| {
            let d1: Vec<(Vec3, Vec3)> = sigma
                .iter()
                .zip(&d)
                .map(|(&s, (q1, _))| self.frame_twist(&chain.frame, &geo.at(s).0, q1))
                .collect();
            let h = total / n as Real;
            (0..=n)
                .map(|i| {
                    let (a, b) = (i.saturating_sub(1), (i + 1).min(n));
                    let span = (b - a) as Real * h;
                    (
                        d1[i].0,
                        (d1[b].0 - d1[a].0) / span,
                        d1[i].1,
                        (d1[b].1 - d1[a].1) / span,
                    )
                })
                .collect()
        });
        let mut scales = Scales::new(dof);
        for _ in 0..MAX_RETIMES {
            let sc = scales.cartesian;
            let (a_max, al_max) = (cart.acceleration * sc[1], cart.rot_acceleration * sc[3]);
            // the limits at knot j (the change's own unscaled: its speed and
            // its acceleration there are the robot's)
            let scale = |j: usize, k: usize, which: usize| match j {
                0 => 1.0,
                _ => scales.joints[k][which],
            };
            // the s̈ allowed at knot j when σ̇² there is b + 2·h·s̈
            let knot = |j: usize, b: Real, h: Real| -> Option<(Real, Real)> {
                let (q1, q2) = &d[j];
                let mut r = Some((Real::NEG_INFINITY, Real::INFINITY));
                if let Some(f) = &frame_d {
                    let (v1, v2, w1, w2) = &f[j];
                    r = intersect(
                        norm_range(&(v1 + v2 * 2.0 * h), v2, b, a_max),
                        norm_range(&(w1 + w2 * 2.0 * h), w2, b, al_max),
                    );
                }
                for k in 0..dof {
                    let a = rs.limits[k].acceleration * scale(j, k, 1);
                    r = intersect(
                        r,
                        linear_range(q1[k] + 2.0 * h * q2[k], q2[k], 0.0, b, -a, a),
                    );
                    r?;
                }
                r
            };
            let range = along::at_both_knots(&sigma, &knot);
            let caps: Vec<Real> = (0..=n)
                .map(|i| {
                    let mut b = match i {
                        0 => cap(0.0).min(1.0),
                        _ => cap(sigma[i]),
                    };
                    let mut under = |rate: Real, limit: Real| {
                        if rate > 1e-300 {
                            b = b.min((limit / rate).powi(2));
                        }
                    };
                    if let (Some(f), true) = (&frame_d, i > 0) {
                        under(f[i].0.norm(), cart.speed * sc[0]);
                        under(f[i].2.norm(), cart.rot_speed * sc[2]);
                    }
                    for k in 0..dof {
                        let rate = d[i].0[k].abs();
                        if rate > 1e-300 {
                            let v = rs.limits[k].velocity * scale(i, k, 0);
                            b = b.min((v / rate).powi(2));
                        }
                    }
                    along::largest_feasible(b, |b| knot(i, b, 0.0).is_some())
                })
                .collect();
            let Some(mut b) = along::reachable(&sigma, &caps, range) else {
                return Err(MotionError::NoTiming);
            };
            match b.first_mut() {
                Some(b0) if *b0 >= 1.0 - 1e-9 => *b0 = 1.0,
                _ => return Err(MotionError::NoTiming),
            }
            let Some(t) = along::knot_times(&sigma, &b) else {
                return Err(MotionError::NoTiming);
            };
            let mut out = self.sampled(path, chain, geo, qd0, (&sigma, &b, &t));
            // the blends' starts on the new time law (t linear between knots)
            out.segment_starts = starts
                .iter()
                .map(|&s| {
                    let i = (sigma.partition_point(|&x| x <= s).max(1) - 1).min(n - 1);
                    let u = (s - sigma[i]) / (sigma[i + 1] - sigma[i]);
                    t[i] + u.clamp(0.0, 1.0) * (t[i + 1] - t[i])
                })
                .collect();
            let checked = self
                .check_joint_path(&out)
                .and_then(|()| match chain.cartesian {
                    true => self.check_chain_cartesian(&chain.frame, Some((q0, qd0)), &out.samples),
                    false => Ok(()),
                });
            match checked {
                Ok(()) => return Ok(out),
                Err(e) => {
                    if super::super::path_timing::slowable(&e).is_none() || !scales.lower(&e) {
                        return Err(e);
                    }
                }
            }
        }
        Err(MotionError::NoTiming)
    }

    /// The joint path of `geo` on the time law σ̇² = `b` at the knots
    /// `sigma` (times `t`), every trajectory period and at its end (at rest
    /// at the chain's last joints).
    fn sampled(
        &self,
        path: &JointPath,
        chain: &JointChain,
        geo: &Geometry,
        qd0: &JointVec,
        (sigma, b, t): (&[Real], &[Real], &[Real]),
    ) -> JointPath {
        let period = self.config.trajectory_period;
        let duration = t.last().copied().unwrap_or(0.0);
        let n = sigma.len();
        let end = geo.q.last().copied().unwrap_or(geo.q[0]);
        let (mut prev_qd, mut prev_t) = (*qd0, 0.0);
        let mut samples = Vec::new();
        for ts in sample_times(duration, period) {
            let (q, qd) = if ts >= duration || n < 2 {
                let mut z = end;
                z.as_mut_slice().fill(0.0);
                (end, z)
            } else {
                let i = (t.partition_point(|&x| x <= ts).max(1) - 1).min(n - 2);
                let ds = sigma[i + 1] - sigma[i];
                let acc = match ds > 0.0 {
                    true => (b[i + 1] - b[i]) / (2.0 * ds),
                    false => 0.0,
                };
                let v0 = b[i].max(0.0).sqrt();
                let tau = ts - t[i];
                let s = (sigma[i] + v0 * tau + 0.5 * acc * tau * tau).clamp(sigma[i], sigma[i + 1]);
                let rate = (v0 + acc * tau).max(0.0);
                let (q, mut qd, _) = geo.at(s);
                qd.as_mut_slice().iter_mut().for_each(|v| *v *= rate);
                (q, qd)
            };
            let mut qdd = qd;
            for j in 0..qd.len() {
                qdd[j] = (qd[j] - prev_qd[j]) / (ts - prev_t);
            }
            samples.push(PathSample {
                t: ts,
                q,
                qd,
                qdd,
                // played from its joints (nothing kept from planning)
                cached: None,
            });
            (prev_qd, prev_t) = (qd, ts);
        }
        JointPath {
            kind: path.kind,
            period,
            samples,
            robot: path.robot,
            planned: duration,
            braking: None,
            slowed: None,
            along: None,
            in_joints: Some(Rc::new(chain.clone())),
            segment_starts: Vec::new(),
        }
    }
}
