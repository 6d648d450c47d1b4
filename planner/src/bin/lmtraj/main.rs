//! `lmtraj`: plan a `.lmt` specification into a `.traj` table, or check a
//! table (cli.md, lmtraj.md).

use anyhow::{Context, Result};
// std's print macros panic on a closed or full stdout/stderr: `lm::cli`'s
// take their place in every module of the binary.
#[macro_use]
extern crate lm;

use clap::{CommandFactory, Parser};
use lm::cell::{Cell, CellError, CellOptions, CellRobot};
use lm::diagnostic::{Diagnostic, SourceMap};
use lm::math::Iso3;
use lm::traj::TrajTable;
use lm_planner::expr::Expr;
use lm_planner::joints::{check_table, JointCheck, JointCheckConfig, JointCheckError, Placement};
use lm_planner::{plan, Method, PlanConfig};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

// The allocator of the `lm` binary, so that lmtraj runs as its benches
// (benches/benches/planner.rs, benches/examples/planner_cpu.rs) time it.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser, Debug)]
#[command(
    name = "lmtraj",
    version,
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
    /// Solve the exact convex problem instead of the reachability pass.
    #[arg(long)]
    optimal: bool,
    /// Validate a table and print its figures.
    #[arg(long, value_name = "FILE.traj", conflicts_with = "spec")]
    check: Option<PathBuf>,
    /// Check the table in joint space on a robot of this cell (needs --from).
    #[arg(long, value_name = "CELL", requires = "from")]
    cell: Option<PathBuf>,
    /// Pose of the moved frame at sample 0, in STATION: TRSF(x, y, z, psi,
    /// theta, phi) [mm, rad; LM unit constants allowed].
    #[arg(long, value_name = "TRSF(...)", requires = "cell", value_parser = parse_trsf)]
    from: Option<Iso3>,
    /// The robot of the cell (name; default the first one, ROBOT(1)).
    #[arg(long, value_name = "NAME", requires = "cell")]
    robot: Option<String>,
    /// The moved frame in ROBOT(i)'s frame, as `LIER F A ROBOT PAR T`
    /// (default: the table moves ROBOT(i) itself).
    #[arg(long, value_name = "TRSF(...)", requires = "cell", value_parser = parse_trsf)]
    attach: Option<Iso3>,
}

/// `TRSF(x, y, z, psi, theta, phi)`, each argument an expression.
fn parse_trsf(text: &str) -> Result<Iso3, String> {
    let t = text.trim();
    let inner = t
        .get(..5)
        .filter(|h| h.eq_ignore_ascii_case("TRSF("))
        .and_then(|_| t[5..].strip_suffix(')'))
        .ok_or("expected TRSF(x, y, z, psi, theta, phi)")?;
    let mut args = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                args.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    args.push(&inner[start..]);
    if args.len() != 6 {
        return Err(format!("TRSF takes 6 values, found {}", args.len()));
    }
    let mut v = [0.0; 6];
    for (k, a) in args.iter().enumerate() {
        let e = Expr::compile(a, None).map_err(|e| format!("value {}: {e}", k + 1))?;
        v[k] = e.eval(0.0);
        if !v[k].is_finite() {
            return Err(format!(
                "value {} (`{}`) is not a finite number",
                k + 1,
                a.trim()
            ));
        }
    }
    Ok(lm::math::trsf(v[0], v[1], v[2], v[3], v[4], v[5]))
}

/// A cell error as `FILE[:LINE:COL]: error: …` with its snippet, as `lm
/// run` writes it.
fn cell_error(e: &CellError) -> String {
    lm::render::cell_error(e).trim_end().to_string()
}

/// The robot the table is checked on, from its cell.
fn load_robot(cell_path: &std::path::Path, name: Option<&str>) -> Result<CellRobot, String> {
    let cell = Cell::load(cell_path, &CellOptions::from_env()).map_err(|e| cell_error(&e))?;
    for n in &cell.notes {
        eprintln!("note: {n}");
    }
    let robot = match name {
        Some(n) => cell
            .robots
            .into_iter()
            .find(|r| r.name.eq_ignore_ascii_case(n)),
        None => cell.robots.into_iter().next(),
    };
    robot.ok_or_else(|| match name {
        Some(n) => format!("{}: error: no robot named `{n}`", cell_path.display()),
        None => format!("{}: error: the cell has no robot", cell_path.display()),
    })
}

/// The joint-space check asked for on the command line, if any.
fn joint_check(cli: &Cli, table: &TrajTable) -> Option<Result<JointCheck, JointError>> {
    let (cell, from) = (cli.cell.as_ref()?, cli.from?);
    let robot = match load_robot(cell, cli.robot.as_deref()) {
        Ok(r) => r,
        Err(e) => return Some(Err(JointError::Cell(e))),
    };
    let placement = Placement {
        start_in_station: from,
        frame_in_robot: cli.attach.unwrap_or_else(Iso3::identity),
    };
    Some(
        check_table(table, &robot, &placement, &JointCheckConfig::default())
            .map_err(JointError::Check),
    )
}

enum JointError {
    /// The cell cannot be used (its message names the file).
    Cell(String),
    Check(JointCheckError),
}

fn joint_summary(j: &JointCheck) -> String {
    format!(
        "  joints of `{}`: {} samples within the limits; speed ratio {:.4} (joint {}), acceleration ratio {:.4} (joint {})",
        j.robot,
        j.samples,
        j.max_joint_speed_ratio,
        j.speed_joint,
        j.max_joint_acc_ratio,
        j.acc_joint
    )
}

/// A diagnostic as `lm` shows it: the first line, then the source.
fn render(map: &SourceMap, d: &Diagnostic) -> String {
    lm::render::human(map, std::slice::from_ref(d))
        .trim_end()
        .to_string()
}

/// The text of an input file, or the diagnostic `lm` and `lmgeo` give for
/// a file they cannot read (printed here).
fn read_input(path: &std::path::Path) -> Option<String> {
    match std::fs::read(path).map(String::from_utf8) {
        Ok(Ok(t)) => Some(t),
        other => {
            let why = match other {
                Err(e) => e.to_string(),
                _ => "the file is not UTF-8 text".to_string(),
            };
            let name = path.display().to_string();
            let mut map = SourceMap::new();
            let id = map.add(name.clone(), String::new());
            let d = Diagnostic::error(
                lm::diagnostic::Span::new(id, 0, 0),
                format!("cannot read {name}: {why}"),
            );
            eprintln!("{}", render(&map, &d));
            None
        }
    }
}

fn check(cli: &Cli, path: &Path) -> Result<ExitCode> {
    let Some(text) = read_input(path) else {
        return Ok(ExitCode::FAILURE);
    };
    match TrajTable::parse(&text) {
        Ok(t) => {
            if let Some(fault) = lm_planner::check::row_fault(&t) {
                let lines = lm_planner::joints::row_lines(&text, t.rows.len());
                let line = lines.get(fault.row() - 1).copied().unwrap_or(1);
                eprintln!("{}:{line}:1: error: {fault}", path.display());
                return Ok(ExitCode::FAILURE);
            }
            let joints = match joint_check(cli, &t) {
                None => None,
                Some(Ok(j)) => Some(j),
                Some(Err(JointError::Cell(e))) => {
                    eprintln!("{e}");
                    return Ok(ExitCode::FAILURE);
                }
                Some(Err(JointError::Check(e))) => {
                    let lines = lm_planner::joints::row_lines(&text, t.rows.len());
                    match e.sample().checked_sub(1).and_then(|r| lines.get(r)) {
                        Some(line) => eprintln!("{}:{line}:1: error: {e}", path.display()),
                        None => eprintln!(
                            "{}: error: {e} (sample 0 is the --from pose)",
                            path.display()
                        ),
                    }
                    return Ok(ExitCode::FAILURE);
                }
            };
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
            if let Some(j) = &joints {
                println!("{}", joint_summary(j));
            }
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
        return check(&cli, t);
    }
    let Some(spec_path) = &cli.spec else {
        Cli::command()
            .error(
                clap::error::ErrorKind::MissingRequiredArgument,
                "give a specification (lmtraj SPEC.lmt) or --check FILE.traj",
            )
            .exit()
    };
    let Some(text) = read_input(spec_path) else {
        return Ok(ExitCode::FAILURE);
    };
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
    let mut plan = match plan(&text, file, &cfg) {
        Ok(p) => {
            for n in &p.spec.notes {
                eprintln!("{}", render(&map, n));
            }
            p
        }
        Err(diags) => {
            for d in &diags {
                eprintln!("{}", render(&map, d));
            }
            return Ok(ExitCode::FAILURE);
        }
    };
    // A table the robot cannot play is not written (lmtraj.md §3).
    match joint_check(&cli, plan.table()) {
        None => {}
        Some(Ok(j)) => plan.report.joints = Some(j),
        Some(Err(JointError::Cell(e))) => {
            eprintln!("{e}");
            return Ok(ExitCode::FAILURE);
        }
        Some(Err(JointError::Check(e))) => {
            eprintln!("{}", render(&map, &plan.joint_diagnostic(&e)));
            return Ok(ExitCode::FAILURE);
        }
    }
    let out = cli
        .output
        .clone()
        .unwrap_or_else(|| spec_path.with_extension("traj"));
    std::fs::write(&out, plan.table_text())
        .with_context(|| format!("writing {}", out.display()))?;
    if let Some(r) = &cli.report {
        let json = serde_json::to_string_pretty(&plan.report)?;
        std::fs::write(r, json + "\n").with_context(|| format!("writing {}", r.display()))?;
    }
    if let Some(p) = &cli.plot {
        std::fs::write(p, lm_planner::plot::svg(&plan)?)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    // through lm::cli: a closed pipe ends quietly, a full device is status 1
    print!("{}", plan.report.summary(&plan.figures));
    if let Some(j) = &plan.report.joints {
        println!("{}", joint_summary(j));
    }
    println!("  table written to {}", out.display());
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    lm::cli::main(command)
}

fn command() -> ExitCode {
    match run(Cli::parse()) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("lmtraj: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
