//! A running path re-timed along its own geometry from where it is, its
//! speed there kept: `FIXER IMMEDIAT VITESSE` (its speed changes to the
//! new coefficient's as fast as every limit allows) and the stop along the
//! path of a path with no virtual axes of its own (a re-timed line or
//! circle, a VIA chain: STOP CARTESIEN, thesis ch. 3 §16, within the joint
//! limits). Both are the re-timing pass of path_timing.rs entered moving
//! (σ̇ = 1 at the change) under a cap on σ̇²: k² beyond the point where
//! the new speed is reached, 0 where the path stops. That point is the
//! nearest one from which the current speed can still be brought there
//! within every limit, found by growing it from the cartesian braking
//! distance.

use super::super::joint_path::{Along, JointPath};
use super::super::path_timing::Entry;
use super::super::*;
use crate::path::{CartesianPath, PathPoint};
use std::rc::Rc;

/// How many times the point where the speed is reached is moved further.
const FURTHER: usize = 24;

/// How much further each time.
const GROWTH: Real = 1.5;

/// Bisection steps between the last point too near and the first one far
/// enough (the speed change is then within ~3 % of the shortest).
const REFINE: usize = 5;

/// The part of a path between its times `from` and `until` [s], on its own
/// time from 0 (a cut path ends moving: its re-timing brings it to rest).
struct Part {
    path: Rc<dyn CartesianPath>,
    from: Real,
    until: Real,
}

impl CartesianPath for Part {
    fn duration(&self) -> Real {
        self.until - self.from
    }

    fn sample(&self, t: Real) -> PathPoint {
        self.path.sample((self.from + t.max(0.0)).min(self.until))
    }
}

/// The first `reach` [s of the path's time, at most `left`] from `first`
/// on, growing, for which `timed(reach)` finds a timing, then refined
/// towards the nearest (`NoTiming`: too near).
pub(super) fn nearest(
    first: Real,
    left: Real,
    timed: impl Fn(Real) -> Result<JointPath, MotionError>,
) -> Result<JointPath, MotionError> {
    let mut reach = first.min(left);
    let mut near = 0.0;
    let mut found = None;
    for _ in 0..=FURTHER {
        match timed(reach) {
            Ok(path) => {
                found = Some((reach, path));
                break;
            }
            Err(MotionError::NoTiming) if reach < left => {
                near = reach;
                reach = (reach * GROWTH).min(left);
            }
            Err(e) => return Err(e),
        }
    }
    let Some((mut far, mut best)) = found else {
        return Err(MotionError::NoTiming);
    };
    for _ in 0..REFINE {
        let mid = 0.5 * (near + far);
        match timed(mid) {
            Ok(path) => (far, best) = (mid, path),
            Err(MotionError::NoTiming) => near = mid,
            Err(e) => return Err(e),
        }
    }
    Ok(best)
}

impl Executive {
    /// `FIXER IMMEDIAT VITESSE A c` on the path `along` at its time `at`
    /// [s], the joints there `q` moving at `qd`: the rest of the path at
    /// c / C of its own timing (C the coefficient it was planned with).
    pub(in crate::executive) fn speed_along(
        &self,
        along: &Along,
        at: Real,
        q: &JointVec,
        qd: &JointVec,
        c: Real,
    ) -> Result<JointPath, MotionError> {
        let k = c / along.speed;
        let end = along.path.duration();
        let change = |reach: Real| {
            move |sigma: Real| match k < 1.0 {
                // slower: its own speed until it must brake to reach k
                true if sigma < reach => 1.0,
                _ => k * k,
            }
        };
        let mut path = self.nearest_along(along, at, |reach| {
            let cap = change(reach);
            self.retime_part(along, at, end, q, qd, &cap)
        })?;
        path.along = path.along.take().map(|a| {
            Rc::new(Along {
                path: a.path.clone(),
                frame: a.frame.clone(),
                speed: c,
            })
        });
        Ok(path)
    }

    /// The stop along the path `along` from its time `at` [s], the joints
    /// there `q` moving at `qd`: the shortest within every limit.
    pub(in crate::executive) fn stop_along(
        &self,
        along: &Along,
        at: Real,
        q: &JointVec,
        qd: &JointVec,
    ) -> Result<JointPath, MotionError> {
        let end = along.path.duration();
        self.nearest_along(along, at, |reach| {
            let until = (at + reach).min(end);
            let len = until - at;
            // at rest at the cut; never faster than its own timing before
            let cap = move |sigma: Real| {
                if sigma >= len * (1.0 - 1e-12) {
                    0.0
                } else {
                    1.0
                }
            };
            self.retime_part(along, at, until, q, qd, &cap)
        })
    }

    /// The first `reach` [s of the path's time] from the cartesian braking
    /// distance on, growing, for which `timed(reach)` finds a timing, then
    /// refined towards the nearest.
    fn nearest_along(
        &self,
        along: &Along,
        at: Real,
        timed: impl Fn(Real) -> Result<JointPath, MotionError>,
    ) -> Result<JointPath, MotionError> {
        let end = along.path.duration();
        let left = (end - at).max(0.0);
        nearest(self.braking_reach(along, at), left, timed)
    }

    /// How much of the path's own time [s] the frame's speed at `at` needs
    /// to come to rest at the unscaled cartesian decelerations (σ̈ = −D with
    /// D = a/|v|: the path's speed along its own time law is |v|·σ̇).
    fn braking_reach(&self, along: &Along, at: Real) -> Real {
        let p = along.path.sample(at);
        let Ok(settings) = self.path_settings(along.frame.robot) else {
            return 0.0;
        };
        let c = settings.cartesian;
        let rate = (p.v.norm() / c.acceleration).max(p.w.norm() / c.rot_acceleration);
        // σ̇ from 1 to 0 at σ̈ = −1/rate covers rate/2 of σ
        (0.5 * rate).max(self.config.trajectory_period)
    }

    /// The part of `along` between its times `from` and `until` [s]
    /// re-timed under `cap`, entered at `q` moving at `qd`.
    fn retime_part(
        &self,
        along: &Along,
        from: Real,
        until: Real,
        q: &JointVec,
        qd: &JointVec,
        cap: &dyn Fn(Real) -> Real,
    ) -> Result<JointPath, MotionError> {
        let part = Part {
            path: along.path.clone(),
            from,
            until,
        };
        let entry = Entry {
            q: *q,
            qd: Some(*qd),
            cap: Some(cap),
        };
        let kind = "cartesien";
        let mut path = self.joints_entered(&along.frame, &entry, Rc::new(part), kind, 1.0)?;
        path.braking = None;
        Ok(path)
    }
}
