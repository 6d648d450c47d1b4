//! What `lmtraj` tells about a plan: figures against limits, every place
//! where V was lowered and why, and the corners (lmtraj.md §3, cli.md).

use crate::check::Figures;
use crate::path::{JoinKind, Path};
use crate::profile::{Cap, CapReason, Profile};
use crate::spec::Limits;
use serde::Serialize;

/// Speeds below this fraction of V count as lowered.
const LOWERED: f64 = 0.999;

/// One stretch where the speed is below V.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Slowdown {
    /// 1-based segment.
    pub segment: usize,
    /// Segment parameter range (on a corner blend, which has no parameter
    /// of the user's, the start of the segment whose RAYON made it).
    pub from: f64,
    pub to: f64,
    pub reason: String,
    /// Lowest speed / V on the stretch.
    pub min_ratio: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Corner {
    /// The segment before the corner.
    pub after_segment: usize,
    /// "stop" or "rounded".
    pub kind: &'static str,
    /// Turn of the tangent [rad].
    pub angle: f64,
    /// The RAYON asked for [mm], when rounded.
    pub radius: Option<f64>,
    /// Largest distance of the table's samples from the corner point over
    /// the rounded stretch [mm].
    pub deviation: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct LimitsOut {
    pub speed: f64,
    pub acceleration: f64,
    pub rot_speed: Option<f64>,
    pub rot_acceleration: Option<f64>,
}

impl From<&Limits> for LimitsOut {
    fn from(l: &Limits) -> LimitsOut {
        let f = |x: f64| x.is_finite().then_some(x);
        LimitsOut {
            speed: l.speed,
            acceleration: l.acceleration,
            rot_speed: f(l.rot_speed),
            rot_acceleration: f(l.rot_acceleration),
        }
    }
}

/// The JSON report (cli.md: `--report`).
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub name: String,
    pub method: &'static str,
    pub duration_s: f64,
    /// Duration before stretching to whole periods.
    pub planned_duration_s: f64,
    pub points: usize,
    pub period_s: f64,
    pub max_speed: f64,
    pub max_acceleration: f64,
    pub max_rot_speed: f64,
    pub max_rot_acceleration: f64,
    pub limits: LimitsOut,
    /// The limits finally planned with, when the table check made the
    /// planner tighten them.
    pub planned_limits: LimitsOut,
    pub knots: usize,
    pub slowdowns: Vec<Slowdown>,
    pub corners: Vec<Corner>,
    /// `TRSF` parameters of the end pose relative to the start.
    pub end_relative: [f64; 6],
    /// The joint-space check on a robot (`--cell --from`), when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joints: Option<crate::joints::JointCheck>,
}

fn reason_text(path: &Path, caps: &[Cap], b: &[f64], i: usize) -> String {
    let k = &path.knots;
    let cap = caps[i];
    let n = k.len();
    if cap.reason == CapReason::Stop {
        // A rest belongs to the stretch it starts or ends.
        let starts_piece = i == 0 || k[i - 1].piece != k[i].piece;
        return if starts_piece && i + 1 < n {
            format!("acceleration from rest ({})", stop_text(path, i))
        } else {
            format!("deceleration to rest ({})", stop_text(path, i))
        };
    }
    let v2 = k[i].v_wanted * k[i].v_wanted;
    // at the cap within 1e-5: with each interval's s̈ required at both its
    // knots, a curve's tightest knot is reached only to ~3e-6 below its cap
    // (the ellipse of the tests), the deceleration into it being allowed
    // there too
    if cap.b < v2 * LOWERED * LOWERED && b[i] >= cap.b * (1.0 - 1e-5) {
        return match cap.reason {
            CapReason::Speed => "speed limit (VITESSE)".into(),
            CapReason::AngularSpeed => "angular speed limit (VITESSE_ANGULAIRE)".into(),
            CapReason::Curvature => "curve: the normal acceleration alone reaches the limit".into(),
            CapReason::Stop | CapReason::Wanted => "acceleration limit".into(),
        };
    }
    // Accelerating: look back for where it started; decelerating: ahead.
    let rising = i + 1 < n && b[i + 1] > b[i] || i + 1 == n;
    if rising {
        let mut j = i;
        while j > 0 && b[j - 1] < b[j] * (1.0 + 1e-12) && caps[j].reason != CapReason::Stop {
            j -= 1;
        }
        if caps[j].reason == CapReason::Stop {
            return format!("acceleration from rest ({})", stop_text(path, j));
        }
        format!(
            "acceleration limit (speeding up after {})",
            what_at(path, caps, j)
        )
    } else {
        let mut j = i;
        while j + 1 < n && b[j + 1] <= b[j] * (1.0 + 1e-12) && caps[j].reason != CapReason::Stop {
            j += 1;
        }
        if caps[j].reason == CapReason::Stop {
            return format!("deceleration to rest ({})", stop_text(path, j));
        }
        format!(
            "acceleration limit (slowing down for {})",
            what_at(path, caps, j)
        )
    }
}

/// What holds the speed down at knot j, for the reasons of the stretches
/// that lead to or from it.
fn what_at(path: &Path, caps: &[Cap], j: usize) -> String {
    let k = &path.knots[j];
    if path.is_blend(k.piece) {
        return format!(
            "the rounded corner after segment {}",
            path.pieces[k.piece].segment - 1
        );
    }
    match caps[j].reason {
        CapReason::Speed => "the speed limit".into(),
        CapReason::AngularSpeed => "the angular speed limit".into(),
        CapReason::Curvature => "a curve".into(),
        CapReason::Stop => stop_text(path, j),
        CapReason::Wanted => "a change of V".into(),
    }
}

fn stop_text(path: &Path, i: usize) -> String {
    let k = &path.knots;
    if i == 0 {
        return "start".into();
    }
    if i + 1 == k.len() {
        return "end".into();
    }
    let s = k[i].s;
    path.joins
        .iter()
        .find(|j| matches!(j.kind, JoinKind::Stop { .. }) && (j.s - s).abs() <= 1e-9 * (1.0 + s))
        .map_or_else(
            || "the tangent vanishes".into(),
            |j| format!("corner after segment {}", j.after),
        )
}

/// Stretches where the profile is below V, grouped by segment and reason.
pub fn slowdowns(path: &Path, caps: &[Cap], profile: &Profile) -> Vec<Slowdown> {
    let k = &path.knots;
    let mut out: Vec<Slowdown> = Vec::new();
    let mut open: Option<(usize, String)> = None;
    // i indexes the knots and the profile's b in step
    #[allow(clippy::needless_range_loop)]
    for i in 0..k.len() {
        let v = k[i].v_wanted;
        let ratio = profile.b[i].max(0.0).sqrt() / v;
        if ratio >= LOWERED {
            open = None;
            continue;
        }
        let piece = &path.pieces[k[i].piece];
        let reason = if path.is_blend(k[i].piece) {
            let r = path.joins.iter().find_map(|j| match j.kind {
                JoinKind::Rounded { radius, .. } if j.after + 1 == piece.segment => Some(radius),
                _ => None,
            });
            format!(
                "rounded corner after segment {} (RAYON {} mm)",
                piece.segment - 1,
                r.unwrap_or(0.0)
            )
        } else {
            reason_text(path, caps, &profile.b, i)
        };
        let c = path.param(k[i].piece, k[i].u);
        let key = (piece.segment, reason.clone());
        match (&open, out.last_mut()) {
            (Some(o), Some(last)) if *o == key => {
                last.from = last.from.min(c);
                last.to = last.to.max(c);
                last.min_ratio = last.min_ratio.min(ratio);
            }
            _ => {
                out.push(Slowdown {
                    segment: piece.segment,
                    from: c,
                    to: c,
                    reason,
                    min_ratio: ratio,
                });
                open = Some(key);
            }
        }
    }
    out
}

/// Corners, with the deviation of rounded ones measured on the samples.
pub fn corners(path: &Path, samples: &[crate::sample::Sample]) -> Vec<Corner> {
    path.joins
        .iter()
        .filter_map(|j| match j.kind {
            JoinKind::Smooth => None,
            JoinKind::Stop { angle } => Some(Corner {
                after_segment: j.after,
                kind: "stop",
                angle,
                radius: None,
                deviation: None,
            }),
            JoinKind::Rounded { angle, radius } => {
                let dev = samples
                    .iter()
                    .filter(|s| path.is_blend(s.piece))
                    .filter(|s| path.pieces[s.piece].segment == j.after + 1)
                    .map(|s| (s.pose.translation.vector - j.corner).norm())
                    .fold(0.0, f64::max);
                Some(Corner {
                    after_segment: j.after,
                    kind: "rounded",
                    angle,
                    radius: Some(radius),
                    deviation: Some(dev),
                })
            }
        })
        .collect()
}

impl Report {
    /// Human-readable summary (what `lmtraj` prints).
    pub fn summary(&self, figures: &Figures) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let lim = |x: Option<f64>| x.map_or("none".to_string(), |v| format!("{v}"));
        let _ = writeln!(
            s,
            "{}: {} points of {} s, duration {} s (planned {:.6} s, {})",
            self.name,
            self.points,
            self.period_s,
            lm::traj::short(self.duration_s),
            self.planned_duration_s,
            self.method
        );
        let _ = writeln!(
            s,
            "  speed        {:>12.4} mm/s    limit {}",
            figures.max_speed, self.limits.speed
        );
        let _ = writeln!(
            s,
            "  acceleration {:>12.4} mm/s2   limit {}",
            figures.max_acceleration, self.limits.acceleration
        );
        let _ = writeln!(
            s,
            "  rot. speed   {:>12.6} rad/s   limit {}",
            figures.max_rot_speed,
            lim(self.limits.rot_speed)
        );
        let _ = writeln!(
            s,
            "  rot. accel.  {:>12.6} rad/s2  limit {}",
            figures.max_rot_acceleration,
            lim(self.limits.rot_acceleration)
        );
        for c in &self.corners {
            match c.kind {
                "rounded" => {
                    let _ = writeln!(
                        s,
                        "  corner after segment {}: {:.4} rad, rounded, {:.4} mm from the corner (RAYON {})",
                        c.after_segment,
                        c.angle,
                        c.deviation.unwrap_or(0.0),
                        c.radius.unwrap_or(0.0)
                    );
                }
                _ => {
                    let _ = writeln!(
                        s,
                        "  corner after segment {}: {:.4} rad, stop",
                        c.after_segment, c.angle
                    );
                }
            }
        }
        for d in &self.slowdowns {
            let _ = writeln!(
                s,
                "  segment {} from {:.6} to {:.6}: V lowered to {:.1} % at least, {}",
                d.segment,
                d.from,
                d.to,
                100.0 * d.min_ratio,
                d.reason
            );
        }
        s
    }
}
