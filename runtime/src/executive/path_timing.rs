//! Path motions timed within every limit (lm.md §8): a line, circle or
//! cartesian VIA chain whose own profile (the thesis' trapezoids under the
//! cartesian limits × C) would make a joint pass its speed, acceleration
//! or torque limit is slowed along its own geometry to the fastest timing
//! that keeps the cartesian and the joint limits, and never runs faster
//! than its own profile anywhere.
//!
//! The path abscissa is the planned path's own time σ: the geometry (and
//! with it the orientation's synchronisation with the translation) is the
//! planned path's, only the time law σ(t) changes. On a grid of σ the joint
//! path q(σ) comes from the inverse changer n°2, q'(σ) from the frame's
//! twist, q''(σ) from the change of q'; each limit is then linear in
//! (σ̈, σ̇²) and the shared reachability pass (backward, then forward)
//! ([`crate::profile::along`]) gives the fastest σ̇² under them, with
//! σ̇ ≤ 1. The result is sampled and checked like any path; a limit a
//! sample still passes between the grid's knots is lowered by its excess
//! and the path timed again.

use super::joint_path::{Along, JointPath, MovedFrame, PATH_SLACK};
use super::*;
use crate::path::{sample_times, CartesianPath, PathPoint};
use crate::profile::along::{self, intersect, linear_range, norm_range};
use std::rc::Rc;

/// How many times a path is timed again after a sample still broke a limit.
const MAX_RETIMES: usize = 8;

/// The margin under every limit the pass works to (the grid between knots
/// and the sampling take a little of it).
const MARGIN: Real = 1e-3;

/// Grid knots per trajectory period, and the grid's bounds.
const KNOTS_PER_PERIOD: Real = 8.0;
const MIN_KNOTS: usize = 64;
const MAX_KNOTS: usize = 4000;

/// Why and by how much a path motion was slowed (its warning).
#[derive(Clone, Debug, PartialEq)]
pub struct Slowed {
    /// the time added to the path's own profile [s]
    pub added: Real,
    /// what its own profile broke: `joint 3 'elbow' acceleration`
    pub limit: String,
}

impl Slowed {
    /// The warning's text: `slowed by 0.070 s: joint 3 'elbow' acceleration`.
    pub fn message(&self) -> String {
        format!("slowed by {:.3} s: {}", self.added, self.limit)
    }
}

/// The limit an error of a planned path names, when timing the path
/// slower can keep it: a joint's speed, acceleration or torque, a joint
/// stepping faster than its speed allows, a cartesian limit (a blend).
pub(super) fn slowable(e: &MotionError) -> Option<String> {
    match e {
        MotionError::PathJointRate { joint, what, .. } if *what != Quantity::Position => {
            Some(format!("joint {} '{}' {what}", joint.index, joint.name))
        }
        MotionError::LeavesWorkspace { joint, .. } => {
            Some(format!("joint {} '{}' speed", joint.index, joint.name))
        }
        MotionError::CartesianLimit { what, .. } => Some(format!("cartesian {what}")),
        _ => None,
    }
}

/// Factors (≤ 1) on the limits the pass works to, lowered where a sample
/// still broke one.
#[derive(Clone, Debug)]
struct Scales {
    /// per joint: speed, acceleration, torque
    joints: Vec<[Real; 3]>,
    /// translation speed, acceleration, rotation speed, acceleration
    cartesian: [Real; 4],
}

impl Scales {
    fn new(dof: usize) -> Scales {
        Scales {
            joints: vec![[1.0 - MARGIN; 3]; dof],
            cartesian: [1.0 - MARGIN; 4],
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
                    Quantity::Acceleration => 1,
                    Quantity::Torque => 2,
                    Quantity::Position => return false,
                };
                self.joints[joint.index - 1][k] *= by(*value, *limit);
                true
            }
            MotionError::LeavesWorkspace { joint, .. } => {
                self.joints[joint.index - 1][0] *= 0.8;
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

/// The slot of a cartesian limit a `CartesianLimit` error names, in the
/// order the scales keep them: translation speed, acceleration, rotation
/// speed, rotation acceleration.
pub(super) fn cartesian_slot(what: &str) -> usize {
    match what {
        "speed" => 0,
        "acceleration" => 1,
        "rotation speed" => 2,
        _ => 3,
    }
}

/// How a path is entered by its timing: at rest (a motion's start), or
/// moving on its own time law (an IMMEDIAT change: σ̇ = 1 at σ = 0 is kept,
/// so is the velocity), with a cap on σ̇² along σ other than 1 (a change of
/// speed, a stop along the path).
#[derive(Clone, Copy)]
pub(super) struct Entry<'a> {
    /// the joints at σ = 0
    pub(super) q: JointVec,
    /// their speeds there when the path is entered moving
    pub(super) qd: Option<JointVec>,
    /// the cap on σ̇² at σ (instead of 1: never faster than planned); the
    /// path is then always re-timed
    pub(super) cap: Option<&'a dyn Fn(Real) -> Real>,
}

impl Entry<'_> {
    /// At rest at `q`.
    pub(super) fn rest(q: JointVec) -> Entry<'static> {
        Entry {
            q,
            qd: None,
            cap: None,
        }
    }
}

/// A path of the moved frame on a new time law σ(t) along its own
/// geometry: σ̇² = `b` at the knots `sigma`, σ̈ constant in between.
pub(super) struct Retimed {
    path: Rc<dyn CartesianPath>,
    sigma: Vec<Real>,
    b: Vec<Real>,
    /// the time at each knot [s]
    t: Vec<Real>,
}

impl CartesianPath for Retimed {
    fn duration(&self) -> Real {
        self.t.last().copied().unwrap_or(0.0)
    }

    fn sample(&self, t: Real) -> PathPoint {
        let n = self.sigma.len();
        if n < 2 || t <= 0.0 {
            return self.path.sample(0.0);
        }
        if t >= self.duration() {
            // at rest: also on a path cut where σ̇ reaches 0 (a stop)
            let last = self.sigma.last().copied().unwrap_or(0.0);
            return PathPoint::at_rest(self.path.sample(last).pose);
        }
        let i = (self.t.partition_point(|&x| x <= t).max(1) - 1).min(n - 2);
        let ds = self.sigma[i + 1] - self.sigma[i];
        let acc = if ds > 0.0 {
            (self.b[i + 1] - self.b[i]) / (2.0 * ds)
        } else {
            0.0
        };
        let v0 = self.b[i].max(0.0).sqrt();
        let tau = t - self.t[i];
        let sigma = (self.sigma[i] + v0 * tau + 0.5 * acc * tau * tau)
            .clamp(self.sigma[i], self.sigma[i + 1]);
        let rate = (v0 + acc * tau).max(0.0);
        let p = self.path.sample(sigma);
        PathPoint {
            pose: p.pose,
            v: p.v * rate,
            w: p.w * rate,
            a: p.v * acc + p.a * rate * rate,
            alpha: p.w * acc + p.alpha * rate * rate,
        }
    }
}

impl Executive {
    /// The joints along `path` (planned rest to rest under the cartesian
    /// limits × `c`): on its own timing when that keeps every limit, else
    /// on the fastest timing along its geometry that does (never faster
    /// than its own), with the reason in `slowed`. An error no timing
    /// cures (reach, joint positions, singularities) is the error of the
    /// path's own timing.
    pub(super) fn joints_within_limits(
        &self,
        frame: &MovedFrame,
        path: Rc<dyn CartesianPath>,
        kind: &'static str,
        c: Real,
    ) -> Result<JointPath, MotionError> {
        let from = self.robots[frame.robot].q;
        self.joints_within_limits_from(frame, &from, path, kind, c)
    }

    /// [`joints_within_limits`](Self::joints_within_limits) from the joints
    /// `from` (at rest) rather than the robot's own (a cartesian segment of
    /// a VIA chain that blends in joint space).
    pub(super) fn joints_within_limits_from(
        &self,
        frame: &MovedFrame,
        from: &JointVec,
        path: Rc<dyn CartesianPath>,
        kind: &'static str,
        c: Real,
    ) -> Result<JointPath, MotionError> {
        self.joints_entered(frame, &Entry::rest(*from), path, kind, c)
    }

    /// The joints along `path` entered as `entry` says (at rest, or moving
    /// on its own time law), on its own timing when that keeps every limit
    /// and no cap asks otherwise, else on the fastest timing along its
    /// geometry that does, with the reason in `slowed`. An error no timing
    /// cures is the error of the path's own timing; a path entered moving
    /// that no timing can follow from its speed is `NoTiming`.
    pub(super) fn joints_entered(
        &self,
        frame: &MovedFrame,
        entry: &Entry,
        path: Rc<dyn CartesianPath>,
        kind: &'static str,
        c: Real,
    ) -> Result<JointPath, MotionError> {
        let first = if entry.cap.is_none() {
            match self.joints_on(frame, entry, &*path, kind) {
                Ok(mut out) => {
                    out.along = Some(Rc::new(Along {
                        path,
                        frame: frame.clone(),
                        speed: c,
                    }));
                    return Ok(out);
                }
                Err(e) => Some(e),
            }
        } else {
            None
        };
        let limit = match &first {
            Some(e) => match slowable(e) {
                Some(limit) => limit,
                None => return Err(first.unwrap_or(MotionError::NoTiming)),
            },
            None => String::new(),
        };
        // entered moving, a path no timing follows from its speed may be
        // entered otherwise (a gentler transition): say so
        let moving = entry.qd.is_some();
        let no_timing = |first: Option<MotionError>| match (moving, first) {
            (false, Some(e)) => e,
            _ => MotionError::NoTiming,
        };
        let dof = self.robots[frame.robot].arm.chain.dof();
        let mut scales = Scales::new(dof);
        for _ in 0..MAX_RETIMES {
            // the grid meets what no timing cures (reach, a joint's
            // position, a singularity): the error of the path's own timing
            let timed = match self.retime(frame, entry, path.clone(), c, &scales) {
                Ok(Some(timed)) => Rc::new(timed),
                Ok(None) => return Err(no_timing(first)),
                Err(e) => return Err(first.unwrap_or(e)),
            };
            match self.joints_on(frame, entry, &*timed, kind) {
                Ok(mut out) => {
                    out.planned = timed.duration();
                    if first.is_some() {
                        out.slowed = Some(Slowed {
                            added: timed.duration() - path.duration(),
                            limit,
                        });
                    }
                    out.along = Some(Rc::new(Along {
                        path: timed,
                        frame: frame.clone(),
                        speed: c,
                    }));
                    return Ok(out);
                }
                Err(e) => {
                    if slowable(&e).is_none() || !scales.lower(&e) {
                        return Err(e);
                    }
                }
            }
        }
        Err(no_timing(first))
    }

    /// The joints along `path` on its own time law from `entry`'s joints
    /// (and speeds), checked.
    fn joints_on(
        &self,
        frame: &MovedFrame,
        entry: &Entry,
        path: &dyn CartesianPath,
        kind: &'static str,
    ) -> Result<JointPath, MotionError> {
        match entry.qd {
            None => self.joints_along_from(frame, &entry.q, path, kind, Some(PATH_SLACK)),
            Some(qd) => {
                let period = self.config.trajectory_period;
                let points: Vec<_> = sample_times(path.duration(), period)
                    .into_iter()
                    .map(|t| (t, path.sample(t)))
                    .collect();
                let mut out = self.joints_moving(frame, &entry.q, &qd, &points, kind)?;
                out.planned = path.duration();
                Ok(out)
            }
        }
    }

    /// The fastest time law along `path` under the limits × `scales`
    /// (`None`: the pass found none, the motion would stall).
    fn retime(
        &self,
        frame: &MovedFrame,
        entry: &Entry,
        path: Rc<dyn CartesianPath>,
        c: Real,
        scales: &Scales,
    ) -> Result<Option<Retimed>, MotionError> {
        let from = &entry.q;
        let rs = &self.robots[frame.robot];
        let chain = &rs.arm.chain;
        let dof = chain.dof();
        let total = path.duration();
        let period = self.config.trajectory_period;
        let n = ((total / period * KNOTS_PER_PERIOD).ceil() as usize).clamp(MIN_KNOTS, MAX_KNOTS);
        let sigma: Vec<Real> = (0..=n).map(|i| total * i as Real / n as Real).collect();
        let points: Vec<PathPoint> = sigma.iter().map(|&s| path.sample(s)).collect();
        // the joint path and its first derivative along σ
        let wanted = rs.arm.ik.configuration_of(chain, from);
        let mut prev = *from;
        let mut q = Vec::with_capacity(n + 1);
        let mut q1 = Vec::with_capacity(n + 1);
        for (i, p) in points.iter().enumerate() {
            let (qi, qdi) = self.solve_point(frame, p, &prev, wanted, (i, sigma[i]), false)?;
            q.push(qi);
            q1.push(qdi);
            prev = qi;
        }
        // its second derivative: the change of q' along σ
        let h = total / n as Real;
        let q2: Vec<JointVec> = (0..=n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n));
                let mut d = q1[b];
                for j in 0..dof {
                    d[j] = (q1[b][j] - q1[a][j]) / ((b - a) as Real * h);
                }
                d
            })
            .collect();
        // the torque's parts: τ = g + m·σ̈ + k·σ̇²
        let efforts: Vec<Option<Real>> = chain.joints.iter().map(|j| j.limits.effort).collect();
        let torques = efforts.iter().any(Option::is_some).then(|| {
            let gravity = rs.arm.gravity_in_base();
            let mut ws = DynamicsWorkspace::default();
            let zero = chain.zero();
            (0..=n)
                .map(|i| {
                    let g = chain.inverse_dynamics(&q[i], &zero, &zero, &gravity, &mut ws);
                    let mut m = chain.inverse_dynamics(&q[i], &zero, &q1[i], &gravity, &mut ws);
                    let mut k = chain.inverse_dynamics(&q[i], &q1[i], &q2[i], &gravity, &mut ws);
                    for j in 0..dof {
                        m[j] -= g[j];
                        k[j] -= g[j];
                    }
                    (g, m, k)
                })
                .collect::<Vec<_>>()
        });
        let cart = self.path_settings(frame.robot)?.cartesian;
        let sc = &scales.cartesian;
        let (v_max, a_max) = (cart.speed * c * sc[0], cart.acceleration * c * c * sc[1]);
        let (w_max, al_max) = (
            cart.rot_speed * c * sc[2],
            cart.rot_acceleration * c * c * sc[3],
        );
        // The s̈ allowed at knot j when ṡ² there is b + 2·h·s̈ (h = 0: at
        // the knot itself; h = Δσ: the far knot of the interval from b).
        let knot = |j: usize, b: Real, h: Real| -> Option<(Real, Real)> {
            let p = &points[j];
            let mut r = intersect(
                norm_range(&(p.v + p.a * 2.0 * h), &p.a, b, a_max),
                norm_range(&(p.w + p.alpha * 2.0 * h), &p.alpha, b, al_max),
            );
            for k in 0..dof {
                let a = rs.limits[k].acceleration * scales.joints[k][1];
                let (c1, c2) = (q1[j][k], q2[j][k]);
                r = intersect(r, linear_range(c1 + 2.0 * h * c2, c2, 0.0, b, -a, a));
                if let (Some(e), Some(t)) = (efforts[k], &torques) {
                    let (g, m, kk) = &t[j];
                    let e = e * scales.joints[k][2];
                    let (c1, c2) = (m[k], kk[k]);
                    r = intersect(r, linear_range(c1 + 2.0 * h * c2, c2, g[k], b, -e, e));
                }
                r?;
            }
            r
        };
        // an interval's s̈ is allowed at both its knots
        let range = along::at_both_knots(&sigma, &knot);
        let caps: Vec<Real> = (0..=n)
            .map(|i| {
                let p = &points[i];
                // never faster than the path's own profile (or the cap)
                let mut cap: Real = entry.cap.map_or(1.0, |f| f(sigma[i]));
                if i == 0 && entry.qd.is_some() {
                    cap = cap.min(1.0);
                }
                let mut under = |rate: Real, limit: Real| {
                    if rate > 1e-300 {
                        cap = cap.min((limit / rate).powi(2));
                    }
                };
                under(p.v.norm(), v_max);
                under(p.w.norm(), w_max);
                for (j, (lim, sc)) in rs.limits.iter().zip(&scales.joints).enumerate() {
                    under(q1[i][j].abs(), lim.velocity * sc[0]);
                }
                along::largest_feasible(cap, |b| knot(i, b, 0.0).is_some())
            })
            .collect();
        let Some(mut b) = along::reachable(&sigma, &caps, range) else {
            return Ok(None);
        };
        // entered moving: its speed there is kept, or there is no timing
        if entry.qd.is_some() {
            match b.first_mut() {
                Some(b0) if *b0 >= 1.0 - 1e-9 => *b0 = 1.0,
                _ => return Ok(None),
            }
        }
        let Some(t) = along::knot_times(&sigma, &b) else {
            return Ok(None);
        };
        Ok(Some(Retimed { path, sigma, b, t }))
    }
}
