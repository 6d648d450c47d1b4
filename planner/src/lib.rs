//! `lm-planner`: the LM trajectory planner (thesis ch. 5 §6, lmtraj.md).
//!
//! A `.lmt` file describes a motion by symbolic equations in a parameter;
//! [`plan`] turns it into a `.traj` table of relative poses and velocities
//! sampled uniformly in time, as fast as V and the Cartesian limits allow.
//! Pipeline: [`spec`] (parse) → [`path`] (knots along the path) →
//! [`profile`] (caps and the reachability pass) or [`optimal`] (convex
//! solution) → [`sample`] (rows at PERIODE) → [`check`] (limits judged on
//! the table) → [`report`].

pub mod check;
pub mod expr;
pub mod joints;
pub mod optimal;
pub mod path;
/// `--plot`: plotters is a dependency of the binary only.
#[cfg(feature = "cli")]
pub mod plot;
pub mod profile;
pub mod report;
pub mod sample;
pub mod spec;

use lm::diagnostic::{Diagnostic, FileId, Span};
use lm::math::trsf_params;
use lm::traj::TrajTable;
use path::{Path, PathConfig};
use profile::{Cap, Profile};
use report::Report;
use spec::{Limits, TrajSpec};

/// How to time the path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// The reachability pass (fast), the executive's too.
    #[default]
    Pass,
    /// The convex problem solved exactly (`--optimal`).
    Optimal,
}

/// Planner settings.
#[derive(Clone, Copy, Debug)]
pub struct PlanConfig {
    pub path: PathConfig,
    pub method: Method,
    /// How many times the limits may be tightened when the table check
    /// finds an excess (sampling between knots) before giving up.
    pub max_replans: usize,
    /// Largest table written (rows).
    pub max_points: usize,
}

impl Default for PlanConfig {
    fn default() -> PlanConfig {
        PlanConfig {
            path: PathConfig::default(),
            method: Method::Pass,
            max_replans: 6,
            max_points: 5_000_000,
        }
    }
}

/// A planned motion.
#[derive(Clone, Debug)]
pub struct Plan {
    pub spec: TrajSpec,
    pub path: Path,
    pub caps: Vec<Cap>,
    pub profile: Profile,
    pub sampled: sample::Sampled,
    pub figures: check::Figures,
    pub report: Report,
}

impl Plan {
    pub fn table(&self) -> &TrajTable {
        &self.sampled.table
    }

    /// The table's `.traj` text.
    pub fn table_text(&self) -> String {
        self.sampled.table.write()
    }

    /// A joint-space failure of this plan's table as a diagnostic at the
    /// segment its sample lies on.
    pub fn joint_diagnostic(&self, e: &joints::JointCheckError) -> Diagnostic {
        let samples = &self.sampled.samples;
        let s = &samples[e.sample().min(samples.len() - 1)];
        let seg = self.path.pieces[s.piece].segment;
        let spec = self
            .spec
            .segments
            .iter()
            .find(|x| x.index == seg)
            .unwrap_or(&self.spec.segments[0]);
        let place = if self.path.is_blend(s.piece) {
            format!("on the rounded corner before segment {seg}")
        } else {
            format!(
                "on segment {seg} at {} = {}",
                spec.param,
                self.path.param(s.piece, s.u)
            )
        };
        Diagnostic::error(spec.span, e.to_string())
            .with_note(format!("sample {} lies {place}", e.sample()))
    }
}

/// Time `path` under `lim` with `method`.
pub fn time_path(
    path: &Path,
    lim: &Limits,
    method: Method,
) -> Result<(Vec<Cap>, Profile), Diagnostic> {
    let caps = profile::caps(path, lim);
    let prof = match method {
        Method::Pass => profile::pass(path, &caps, lim),
        Method::Optimal => optimal::solve(path, &caps, lim)
            .map_err(|e| Diagnostic::error(Span::default(), e.to_string()))?,
    };
    Ok((caps, prof))
}

/// Parse and plan a `.lmt` text (`file` is its id in the caller's source map,
/// used in the diagnostics' spans).
pub fn plan(text: &str, file: FileId, cfg: &PlanConfig) -> Result<Plan, Vec<Diagnostic>> {
    let spec = spec::parse(text, file)?;
    plan_spec(spec, cfg)
}

/// Plan a parsed specification.
pub fn plan_spec(spec: TrajSpec, cfg: &PlanConfig) -> Result<Plan, Vec<Diagnostic>> {
    let path = Path::build(&spec, &cfg.path)?;
    let seg_span = spec.segments[0].span;
    let mut lim = spec.limits;
    for _ in 0..=cfg.max_replans {
        let (caps, prof) = time_path(&path, &lim, cfg.method).map_err(|d| vec![d])?;
        let times = prof.times(&path).ok_or_else(|| {
            vec![Diagnostic::error(
                seg_span,
                "the motion stalls: the speed is zero over a stretch of the path",
            )]
        })?;
        // a table too long to write is refused before it is sampled (a
        // nonsensical path would otherwise ask for all of memory)
        let total = times.last().copied().unwrap_or(0.0);
        let rows = (total / spec.period).ceil();
        // a NaN row count (an undefined duration) is refused too
        if rows.is_nan() || rows > cfg.max_points as f64 {
            return Err(vec![Diagnostic::error(
                seg_span,
                format!(
                    "the table would have {rows:.3e} rows ({total:.6e} s at PERIODE {} s), more than the {} allowed: shorten the path, raise V or PERIODE",
                    spec.period, cfg.max_points
                ),
            )]);
        }
        let sampled =
            sample::resample(&path, &prof, &times, &spec.name, spec.period).map_err(|d| vec![d])?;
        let excess = check::excesses(&sampled.table, &spec.limits);
        if !excess.is_empty() {
            // Between knots the motion can exceed a limit met at the knots:
            // plan again with that limit lowered by the excess.
            for e in &excess {
                let k = (e.limit / e.value) * (1.0 - 1e-4);
                let k = if matches!(
                    e.quantity,
                    check::Quantity::Acceleration | check::Quantity::RotAcceleration
                ) {
                    k * (1.0 + check::ACCEL_ALLOWANCE)
                } else {
                    k
                };
                match e.quantity {
                    check::Quantity::Speed => lim.speed *= k,
                    check::Quantity::RotSpeed => lim.rot_speed *= k,
                    check::Quantity::Acceleration => lim.acceleration *= k,
                    check::Quantity::RotAcceleration => lim.rot_acceleration *= k,
                }
            }
            continue;
        }
        let figures = check::figures(&sampled.table);
        let end = sampled.table.end_pose();
        let report = Report {
            name: spec.name.clone(),
            method: match cfg.method {
                Method::Pass => "forward-backward pass",
                Method::Optimal => "convex optimum (clarabel)",
            },
            duration_s: figures.duration_s,
            planned_duration_s: sampled.planned_duration,
            points: figures.points,
            period_s: spec.period,
            max_speed: figures.max_speed,
            max_acceleration: figures.max_acceleration,
            max_rot_speed: figures.max_rot_speed,
            max_rot_acceleration: figures.max_rot_acceleration,
            limits: (&spec.limits).into(),
            planned_limits: (&lim).into(),
            knots: path.knots.len(),
            slowdowns: report::slowdowns(&path, &caps, &prof),
            corners: report::corners(&path, &sampled.samples),
            end_relative: trsf_params(&end),
            joints: None,
        };
        return Ok(Plan {
            spec,
            path,
            caps,
            profile: prof,
            sampled,
            figures,
            report,
        });
    }
    Err(vec![Diagnostic::error(
        seg_span,
        format!(
            "no table within the limits after {} replans; refusing to write one",
            cfg.max_replans
        ),
    )])
}
