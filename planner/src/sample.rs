//! Uniform resampling of a planned profile at the table period, into the
//! relative rows of a `.traj` table (lmtraj.md §2).

use crate::path::Path;
use crate::profile::Profile;
use lm::diagnostic::Diagnostic;
use lm::math::{Iso3, Vec3};
use lm::traj::{TrajRow, TrajTable};

/// One sample of the motion, in the specification's frame.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Time [s] (after stretching to whole periods).
    pub t: f64,
    /// Path coordinate.
    pub s: f64,
    /// ṡ.
    pub s_dot: f64,
    pub pose: Iso3,
    /// [mm/s], world frame.
    pub linear_velocity: Vec3,
    /// [rad/s], world frame.
    pub angular_velocity: Vec3,
    /// Piece and its parameter (to report where a sample lies).
    pub piece: usize,
    pub u: f64,
}

/// The motion sampled every `period`: samples 0…POINTS, and the table.
#[derive(Clone, Debug)]
pub struct Sampled {
    pub samples: Vec<Sample>,
    pub table: TrajTable,
    /// Planned duration before stretching [s].
    pub planned_duration: f64,
}

/// Sample `profile` (with knot `times`) every `period` [s]; the motion is
/// stretched in time to the next whole period.
pub fn resample(
    path: &Path,
    profile: &Profile,
    times: &[f64],
    name: &str,
    period: f64,
) -> Result<Sampled, Diagnostic> {
    let k = &path.knots;
    let n = k.len();
    let total = times[n - 1];
    let points = ((total / period) - 1e-9).ceil().max(1.0) as usize;
    let stretch = points as f64 * period / total.max(1e-300);
    let at = |s: f64, s_dot: f64, t: f64| -> Result<Sample, Diagnostic> {
        let (piece, u) = path.locate(s);
        let pose = path.pose(piece, u)?;
        let (p1, w1) = path.rates(piece, u)?;
        Ok(Sample {
            t,
            s,
            s_dot,
            pose,
            linear_velocity: p1 * s_dot,
            angular_velocity: w1 * s_dot,
            piece,
            u,
        })
    };
    let mut samples = Vec::with_capacity(points + 1);
    samples.push(at(0.0, 0.0, 0.0)?);
    let mut i = 0;
    for j in 1..=points {
        let t = j as f64 * period;
        if j == points {
            let last = &k[n - 1];
            let pose = path.pose(last.piece, last.u)?;
            samples.push(Sample {
                t,
                s: last.s,
                s_dot: 0.0,
                pose,
                linear_velocity: Vec3::zeros(),
                angular_velocity: Vec3::zeros(),
                piece: last.piece,
                u: last.u,
            });
            break;
        }
        let tau = t / stretch;
        while i + 2 < n && times[i + 1] <= tau {
            i += 1;
        }
        let ds = k[i + 1].s - k[i].s;
        let (s, s_dot) = if ds <= 0.0 {
            (k[i].s, profile.b[i].max(0.0).sqrt())
        } else {
            let a = (profile.b[i + 1] - profile.b[i]) / (2.0 * ds);
            let v0 = profile.b[i].max(0.0).sqrt();
            let dt = tau - times[i];
            let s = (k[i].s + v0 * dt + 0.5 * a * dt * dt).clamp(k[i].s, k[i + 1].s);
            // From b(s) rather than v0 + a·dt: exact on the interval and
            // never negative.
            let b = profile.b[i] + 2.0 * a * (s - k[i].s);
            (s, b.max(0.0).sqrt())
        };
        samples.push(at(s, s_dot / stretch, t)?);
    }
    let rows = samples
        .windows(2)
        .map(|w| {
            let inv = w[1].pose.rotation.inverse();
            TrajRow::between(
                &w[0].pose,
                &w[1].pose,
                inv * w[1].linear_velocity,
                inv * w[1].angular_velocity,
            )
        })
        .collect();
    Ok(Sampled {
        samples,
        table: TrajTable {
            name: name.to_string(),
            period,
            rows,
        },
        planned_duration: total,
    })
}
