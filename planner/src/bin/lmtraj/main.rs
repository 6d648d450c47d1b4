//! `lmtraj`: plan a `.lmt` specification into a `.traj` table, or check a
//! table (cli.md, lmtraj.md).

use anyhow::{bail, Context, Result};
use clap::Parser;
use lm::diagnostic::{Diagnostic, SourceMap};
use lm::traj::TrajTable;
use lm_planner::{plan, Method, PlanConfig};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "lmtraj",
    about = "LM trajectory planner: equations to time-sampled tables"
)]
struct Cli {
    /// The specification (.lmt).
    spec: Option<PathBuf>,
    /// Where to write the table (default: SPEC with extension .traj).
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
    /// Write the report as JSON.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Draw the path and the speed profile (SVG).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Solve the exact convex problem instead of the forward–backward pass.
    #[arg(long)]
    optimal: bool,
    /// Validate a table and print its figures.
    #[arg(long, value_name = "FILE.traj", conflicts_with = "spec")]
    check: Option<PathBuf>,
}

fn render(map: &SourceMap, d: &Diagnostic) -> String {
    let (file, line, col) = map.locate(d.span);
    let mut s = format!("{file}:{line}:{col}: {}: {}", d.severity, d.message);
    for (span, label) in &d.labels {
        let (f, l, c) = map.locate(*span);
        s.push_str(&format!("\n{f}:{l}:{c}: note: {label}"));
    }
    for n in &d.notes {
        s.push_str(&format!("\n  note: {n}"));
    }
    s
}

fn check(path: &PathBuf) -> Result<ExitCode> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    match TrajTable::parse(&text) {
        Ok(t) => {
            let f = lm_planner::check::figures(&t);
            let end = lm::math::trsf_params(&t.end_pose());
            println!(
                "{}: table `{}` is valid: {} points of {} s, duration {} s",
                path.display(),
                t.name,
                f.points,
                f.period_s,
                f.duration_s
            );
            println!(
                "  max speed {:.4} mm/s, acceleration {:.4} mm/s2, rot. speed {:.6} rad/s, rot. acceleration {:.6} rad/s2",
                f.max_speed, f.max_acceleration, f.max_rot_speed, f.max_rot_acceleration
            );
            println!(
                "  end relative to start: TRSF({:.6}, {:.6}, {:.6}, {:.6}, {:.6}, {:.6})",
                end[0], end[1], end[2], end[3], end[4], end[5]
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            let msg = e.to_string();
            let msg = msg
                .strip_prefix(&format!("line {}: ", e.line()))
                .unwrap_or(&msg);
            eprintln!("{}:{}:1: error: {msg}", path.display(), e.line());
            Ok(ExitCode::FAILURE)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    if let Some(t) = &cli.check {
        return check(t);
    }
    let Some(spec_path) = &cli.spec else {
        bail!("give a specification (lmtraj SPEC.lmt) or --check FILE.traj");
    };
    let text = std::fs::read_to_string(spec_path)
        .with_context(|| format!("reading {}", spec_path.display()))?;
    let mut map = SourceMap::new();
    let file = map.add(spec_path.display().to_string(), text.clone());
    let cfg = PlanConfig {
        method: if cli.optimal {
            Method::Optimal
        } else {
            Method::Pass
        },
        ..PlanConfig::default()
    };
    let plan = match plan(&text, file, &cfg) {
        Ok(p) => p,
        Err(diags) => {
            for d in &diags {
                eprintln!("{}", render(&map, d));
            }
            return Ok(ExitCode::FAILURE);
        }
    };
    let out = cli
        .output
        .clone()
        .unwrap_or_else(|| spec_path.with_extension("traj"));
    std::fs::write(&out, plan.table().write())
        .with_context(|| format!("writing {}", out.display()))?;
    if let Some(r) = &cli.report {
        let json = serde_json::to_string_pretty(&plan.report)?;
        std::fs::write(r, json + "\n").with_context(|| format!("writing {}", r.display()))?;
    }
    if let Some(p) = &cli.plot {
        std::fs::write(p, lm_planner::plot::svg(&plan))
            .with_context(|| format!("writing {}", p.display()))?;
    }
    // A closed pipe (`lmtraj … | head`) is not an error of the planning.
    let mut so = std::io::stdout().lock();
    let _ = write!(so, "{}", plan.report.summary(&plan.figures));
    let _ = writeln!(so, "  table written to {}", out.display());
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("lmtraj: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
