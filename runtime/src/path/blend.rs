//! VIA transitions (thesis ch. 3 §12 steps 3–8 and §17): the next segment
//! starts while the current one is still braking, and the two are
//! superposed, so the velocity is continuous and the via point itself is
//! not reached exactly.
//!
//! Every segment is planned at rest at its via point; from the instant s_j
//! it starts, its displacement from its own start is added to what the
//! segments before it give: `p = p_prev + (p_j(t−s_j) − p_j(0))` and
//! `R = ΔR_j(t−s_j) · R_prev`. The thesis' VTD/VRD (braking of the current
//! segment) and VTA/VRA (the new one) are exactly the two summands. The
//! instant s_j is when the moved frame enters the neighbourhood of the via
//! point (translation and rotation spheres): [`Blend::entry`] and
//! [`JointBlend::entry`] find it on the sampling grid.

use super::{pose_distance, sample_times, CartesianPath, PathPoint};
use crate::math::{Iso3, Real};

/// A chain of cartesian segments blended in cartesian space.
pub struct Blend {
    /// (start [s], segment); the first starts at 0
    parts: Vec<(Real, Box<dyn CartesianPath>)>,
}

impl Blend {
    /// A chain of one segment.
    pub fn new(first: Box<dyn CartesianPath>) -> Blend {
        Blend {
            parts: vec![(0.0, first)],
        }
    }

    /// Adds a segment, planned from the previous segment's goal at rest,
    /// that starts at `start` [s].
    pub fn push(&mut self, start: Real, part: Box<dyn CartesianPath>) {
        self.parts.push((start, part));
    }

    /// When each segment starts [s].
    pub fn starts(&self) -> Vec<Real> {
        self.parts.iter().map(|(s, _)| *s).collect()
    }

    /// The first time on the grid `k·period` at or after `from` [s] when the
    /// frame is within `radius` [mm] and `rot_radius` [rad] of `via`; the
    /// chain's end when it never is before.
    pub fn entry(
        &self,
        from: Real,
        period: Real,
        via: &Iso3,
        radius: Real,
        rot_radius: Real,
    ) -> Real {
        let end = self.duration();
        let mut k = (from / period - 1e-9).ceil().max(0.0);
        while k * period < end {
            let (d, a) = pose_distance(&self.sample(k * period).pose, via);
            if d <= radius && a <= rot_radius {
                return k * period;
            }
            k += 1.0;
        }
        end
    }
}

impl CartesianPath for Blend {
    fn duration(&self) -> Real {
        self.parts
            .iter()
            .map(|(s, p)| s + p.duration())
            .fold(0.0, Real::max)
    }

    fn sample(&self, t: Real) -> PathPoint {
        let Some((_, first)) = self.parts.first() else {
            return PathPoint::at_rest(Iso3::identity());
        };
        let mut out = first.sample(t);
        for (start, part) in &self.parts[1..] {
            if t <= *start {
                continue;
            }
            let origin = part.sample(0.0).pose;
            let p = part.sample(t - start);
            let turn = p.pose.rotation * origin.rotation.inverse();
            let w_prev = turn * out.w;
            out.pose = Iso3::from_parts(
                (out.pose.translation.vector + p.pose.translation.vector
                    - origin.translation.vector)
                    .into(),
                turn * out.pose.rotation,
            );
            out.v += p.v;
            out.a += p.a;
            out.alpha = p.alpha + turn * out.alpha + p.w.cross(&w_prev);
            out.w = p.w + w_prev;
        }
        out
    }
}

/// A joint trajectory sampled on a grid: `samples[i]` = (q, q̇) at
/// `sample_times(duration, period)[i]` [rad | mm, per s].
#[derive(Clone, Debug, PartialEq)]
pub struct JointTrack {
    /// [s]
    pub period: Real,
    /// [s]
    pub duration: Real,
    /// joints at t = 0
    pub start: Vec<Real>,
    pub samples: Vec<(Vec<Real>, Vec<Real>)>,
}

impl JointTrack {
    /// (q, q̇) at a grid time `tau` [s] (or after the end: at rest at the
    /// end).
    fn at(&self, tau: Real) -> (&[Real], Option<&[Real]>) {
        if tau <= 0.0 || self.samples.is_empty() {
            return (&self.start, None);
        }
        let k = (tau / self.period).round() as usize;
        match self.samples.get(k.saturating_sub(1)) {
            Some(s) if (k as Real) * self.period < self.duration - 1e-9 => (&s.0, Some(&s.1)),
            _ => {
                let last = &self.samples[self.samples.len() - 1];
                (&last.0, None)
            }
        }
    }
}

/// A chain of joint trajectories blended in joint space (a VIA motion with
/// a LIBRE segment: the thesis' free move with a non-zero final velocity).
#[derive(Clone, Debug, PartialEq)]
pub struct JointBlend {
    /// [s]
    pub period: Real,
    /// (start [s], on the grid; track)
    parts: Vec<(Real, JointTrack)>,
}

impl JointBlend {
    pub fn new(first: JointTrack) -> JointBlend {
        JointBlend {
            period: first.period,
            parts: vec![(0.0, first)],
        }
    }

    /// Adds a track planned from the previous goal, starting at `start`
    /// (a grid time) [s].
    pub fn push(&mut self, start: Real, track: JointTrack) {
        self.parts.push((start, track));
    }

    /// When each track starts [s].
    pub fn starts(&self) -> Vec<Real> {
        self.parts.iter().map(|(s, _)| *s).collect()
    }

    /// [s]
    pub fn duration(&self) -> Real {
        self.parts
            .iter()
            .map(|(s, p)| s + p.duration)
            .fold(0.0, Real::max)
    }

    /// (q, q̇) at grid time `t` [s] (or the end).
    pub fn at(&self, t: Real) -> (Vec<Real>, Vec<Real>) {
        let n = self.parts.first().map_or(0, |(_, p)| p.start.len());
        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
        for (i, (start, part)) in self.parts.iter().enumerate() {
            let (pq, pqd) = part.at(t - start);
            for j in 0..n {
                q[j] += if i == 0 { pq[j] } else { pq[j] - part.start[j] };
                qd[j] += pqd.map_or(0.0, |v| v[j]);
            }
        }
        (q, qd)
    }

    /// The first grid time at or after `from` [s] where `inside(q)`; else
    /// the first grid time at or after the chain's end.
    pub fn entry(&self, from: Real, inside: impl Fn(&[Real]) -> bool) -> Real {
        let end = self.duration();
        let mut k = (from / self.period - 1e-9).ceil().max(0.0);
        while k * self.period < end - 1e-9 {
            if inside(&self.at(k * self.period).0) {
                return k * self.period;
            }
            k += 1.0;
        }
        (end / self.period - 1e-9).ceil() * self.period
    }

    /// (t, q, q̇) every period and at the exact end.
    pub fn samples(&self) -> Vec<(Real, Vec<Real>, Vec<Real>)> {
        let end = self.duration();
        let times = sample_times(end, self.period);
        let last = times.len();
        times
            .into_iter()
            .enumerate()
            .map(|(i, t)| {
                let (q, mut qd) = self.at(if i + 1 == last { end + 1.0 } else { t });
                if i + 1 == last {
                    qd.iter_mut().for_each(|v| *v = 0.0);
                }
                (t, q, qd)
            })
            .collect()
    }
}

/// Index of the first of `distances` (translation [mm], rotation [rad])
/// within both radii.
pub fn entry_index(distances: &[(Real, Real)], radius: Real, rot_radius: Real) -> Option<usize> {
    distances
        .iter()
        .position(|&(d, a)| d <= radius && a <= rot_radius)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::trsf;
    use crate::path::{Line, VirtualLimits};
    use crate::profile::{Limits, Timing};

    fn limits() -> VirtualLimits {
        VirtualLimits {
            translation: Limits::new(500.0, 2000.0).unwrap(),
            rotation: Limits::new(3.0, 10.0).unwrap(),
        }
    }

    #[test]
    fn a_via_chain_never_stops_and_its_velocity_is_continuous() {
        let a = trsf(400.0, 0.0, 300.0, 0.0, 0.0, 0.0);
        let via = trsf(400.0, 0.0, 400.0, 0.3, 0.0, 0.0);
        let goal = trsf(550.0, 100.0, 400.0, 0.3, 0.0, 0.0);
        let fast = Timing::Fastest { speed: 1.0 };
        let first = Line::plan(&a, &via, &limits(), fast).unwrap();
        let second = Line::plan(&via, &goal, &limits(), fast).unwrap();
        let mut chain = Blend::new(Box::new(first));
        let period = 0.01;
        let s = chain.entry(0.0, period, &via, 10.0, 0.1);
        chain.push(s, Box::new(second));
        assert!(s > 0.0 && s < chain.starts()[1] + 1.0);
        let end = chain.duration();
        let (mut prev_v, mut t) = (None, 0.0);
        let dt = 1e-3;
        while t <= end {
            let p = chain.sample(t);
            if t > 0.05 && t < end - 0.05 {
                assert!(p.v.norm() > 1.0, "stops at t {t}");
            }
            if let Some(v) = prev_v {
                let dv: crate::math::Vec3 = p.v - v;
                assert!(dv.norm() <= 2.0 * 2000.0 * dt * (1.0 + 1e-6), "jump at {t}");
            }
            prev_v = Some(p.v);
            t += dt;
        }
        let e = chain.sample(end).pose;
        assert!((e.translation.vector - goal.translation.vector).norm() < 1e-9);
        assert!(e.rotation.angle_to(&goal.rotation) < 1e-12);
        // the via point is not reached exactly
        let closest = (0..=1000)
            .map(|k| {
                let p = chain.sample(end * k as Real / 1000.0).pose;
                (p.translation.vector - via.translation.vector).norm()
            })
            .fold(Real::INFINITY, Real::min);
        assert!(closest > 0.1 && closest < 10.0, "closest {closest}");
    }

    #[test]
    fn joint_tracks_superpose_from_their_starts() {
        let track = |from: Real, to: Real| JointTrack {
            period: 0.1,
            duration: 0.25,
            start: vec![from],
            samples: vec![
                (vec![from + 0.4 * (to - from)], vec![1.0]),
                (vec![from + 0.8 * (to - from)], vec![1.0]),
                (vec![to], vec![0.0]),
            ],
        };
        let mut b = JointBlend::new(track(0.0, 1.0));
        let s = b.entry(0.0, |q| q[0] >= 0.7);
        assert!((s - 0.2).abs() < 1e-12);
        b.push(s, track(1.0, 3.0));
        let (q, qd) = b.at(0.3);
        // first at its end (1.0) + second at 0.1 s (0.8 of the way: +0.8)
        assert!((q[0] - 1.8).abs() < 1e-12, "{q:?}");
        assert_eq!(qd[0], 1.0);
        let all = b.samples();
        let (t, q, qd) = all.last().unwrap();
        assert!((t - 0.45).abs() < 1e-12);
        assert!((q[0] - 3.0).abs() < 1e-12 && qd[0] == 0.0);
        assert_eq!(
            entry_index(&[(20.0, 0.0), (5.0, 0.2), (5.0, 0.05)], 10.0, 0.1),
            Some(2)
        );
    }
}
