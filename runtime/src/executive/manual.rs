//! MANUEL (lm.md §5, cell.md `[manual]`): control passes to the manual
//! pendant until it hands back (`RENDRE`). In simulation the pendant is a
//! jog script or the terminal ([`Pendant`]); each jog move is a free motion
//! of the robot at MANUEL's line (in the trace and the report like any
//! other), and the program reads the robot where the jogs left it.
//!
//! A jog line (script or terminal; blank lines and `#` comments skipped):
//!
//! ```text
//! AXE j d              joint j (from 1) by d [rad | mm]
//! DE TRSF(x,y,z,ψ,θ,φ) ROBOT(i) moved by this transform in its own axes
//! A TRSF(x,y,z,ψ,θ,φ)  ROBOT(i) to this pose in STATION
//! RENDRE               control back to the program
//! ```

use super::*;
use std::path::PathBuf;

/// One jog move of the pendant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Jog {
    /// joint (from 0) by a delta [rad | mm]
    Axis { joint: usize, delta: Real },
    /// ROBOT(i) moved by a transform in its own axes
    By(Iso3),
    /// ROBOT(i) to a pose in STATION
    To(Iso3),
    /// control back to the program
    Rendre,
}

/// Where MANUEL's jog moves come from.
pub trait Pendant: Send {
    /// The next jog move for `robot` (1-based), whose ROBOT(i) is at `pose`
    /// now; `Err` (a script that ended without RENDRE, a bad line) ends the
    /// run with that reason.
    fn next(&mut self, robot: u32, pose: &Iso3) -> Result<Jog, String>;
}

/// A jog line as [`Jog`], `None` for a blank or comment line; `Err` says
/// what is wrong.
pub fn parse_jog(line: &str) -> Result<Option<Jog>, String> {
    let text = line.split('#').next().unwrap_or("").trim();
    if text.is_empty() {
        return Ok(None);
    }
    let (word, rest) = text
        .split_once(char::is_whitespace)
        .map_or((text, ""), |(w, r)| (w, r.trim()));
    let jog = match word.to_ascii_uppercase().as_str() {
        "RENDRE" if rest.is_empty() => Jog::Rendre,
        "AXE" => {
            let mut it = rest.split_whitespace();
            let (Some(j), Some(d), None) = (it.next(), it.next(), it.next()) else {
                return Err(format!("`{text}`: AXE takes a joint number and a delta"));
            };
            let j: usize = j
                .parse()
                .ok()
                .filter(|&j| j >= 1)
                .ok_or_else(|| format!("`{text}`: `{j}` is not a joint number (1, 2, …)"))?;
            let delta: Real = d
                .parse()
                .ok()
                .filter(|d: &Real| d.is_finite())
                .ok_or_else(|| format!("`{text}`: `{d}` is not a number"))?;
            Jog::Axis {
                joint: j - 1,
                delta,
            }
        }
        "DE" => Jog::By(parse_trsf(rest).map_err(|e| format!("`{text}`: {e}"))?),
        "A" => Jog::To(parse_trsf(rest).map_err(|e| format!("`{text}`: {e}"))?),
        _ => {
            return Err(format!(
                "`{text}` is not a jog move (AXE j d, DE TRSF(…), A TRSF(…) or RENDRE)"
            ))
        }
    };
    Ok(Some(jog))
}

/// `TRSF(x,y,z,psi,theta,phi)` (mm, rad).
fn parse_trsf(s: &str) -> Result<Iso3, String> {
    let inner = s
        .trim()
        .strip_prefix("TRSF(")
        .or_else(|| s.trim().strip_prefix("trsf("))
        .and_then(|r| r.strip_suffix(')'))
        .ok_or("expected TRSF(x,y,z,psi,theta,phi)")?;
    let v: Vec<Real> = inner
        .split(',')
        .map(|x| x.trim().parse::<Real>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .filter(|v: &Vec<Real>| v.len() == 6)
        .ok_or("expected TRSF(x,y,z,psi,theta,phi) with six numbers")?;
    Ok(crate::math::trsf(v[0], v[1], v[2], v[3], v[4], v[5]))
}

/// The jog script of the cell's `[manual] jog`, read on the first MANUEL;
/// each MANUEL takes its lines up to the next RENDRE.
pub struct ScriptPendant {
    path: PathBuf,
    lines: Option<Vec<String>>,
    next: usize,
}

impl ScriptPendant {
    pub fn new(path: PathBuf) -> ScriptPendant {
        ScriptPendant {
            path,
            lines: None,
            next: 0,
        }
    }
}

impl Pendant for ScriptPendant {
    fn next(&mut self, _: u32, _: &Iso3) -> Result<Jog, String> {
        let path = self.path.display().to_string();
        if self.lines.is_none() {
            let text = std::fs::read_to_string(&self.path)
                .map_err(|e| format!("cannot read the jog script {path}: {e}"))?;
            self.lines = Some(text.lines().map(String::from).collect());
        }
        let lines = self.lines.as_deref().unwrap_or_default();
        while let Some(l) = lines.get(self.next) {
            self.next += 1;
            match parse_jog(l) {
                Ok(Some(j)) => return Ok(j),
                Ok(None) => {}
                Err(e) => return Err(format!("{path}:{}: {e}", self.next)),
            }
        }
        Err(format!(
            "the jog script {path} ended before RENDRE (MANUEL hands back only at RENDRE)"
        ))
    }
}

impl Executive {
    /// `MANUEL [ROBOT n]`: the pendant's jog moves, each a free motion run
    /// to its end, until RENDRE. Returns the time the program was held [s].
    pub(super) fn manuel(&mut self, r: &PhysicalRequest) -> Result<Real, MotionError> {
        let Statement::Manual { robot } = r.desc.kind else {
            return Err(not_implemented(r));
        };
        let robot = match robot {
            None => 0,
            Some(s) => self.robot_index(r.statement(), operand(r, s)?)?,
        };
        if self.robots.get(robot).is_none() {
            return Err(motion_err(r.statement(), "the cell has no robot"));
        }
        if self.pendant.is_none() {
            return Err(MotionError::NoPendant);
        }
        if self.must_wait(robot) {
            return Ok(0.0);
        }
        let mut t = self.wait_for(robot, r.now)?;
        loop {
            let rs = &self.robots[robot];
            let pose = rs.arm.robot_in_station(&rs.q);
            let Some(pendant) = self.pendant.as_mut() else {
                return Err(MotionError::NoPendant);
            };
            let jog = pendant
                .next(robot as u32 + 1, &pose)
                .map_err(|reason| motion_err("MANUEL", reason))?;
            let (goal, kind) = match jog {
                Jog::Rendre => break,
                Jog::Axis { joint, delta } => {
                    let mut q = rs.q;
                    if joint >= q.len() {
                        return Err(motion_err(
                            "MANUEL",
                            format!(
                                "jog AXE {}: robot {} has joints 1 to {}",
                                joint + 1,
                                robot + 1,
                                q.len()
                            ),
                        ));
                    }
                    q[joint] += delta;
                    (q, "axes")
                }
                Jog::By(_) | Jog::To(_) => {
                    let target = match jog {
                        Jog::By(d) => pose * d,
                        Jog::To(p) => p,
                        _ => pose,
                    };
                    let q = rs
                        .arm
                        .solve_robot(&target, &rs.q, &self.ik)
                        .map_err(|e| free_move::out_of_reach("MANUEL", rs, robot, e))?;
                    (q, "libre")
                }
            };
            let plan = self.plan(robot, &goal, None, "MANUEL")?;
            let planned = plan.duration();
            self.start(robot, kind, Law::Profile(plan), planned, r.line, t);
            t = self.wait_for(robot, t)?;
        }
        Ok(t - r.now)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jog_lines_parse() {
        assert_eq!(parse_jog("  # a comment"), Ok(None));
        assert_eq!(parse_jog("RENDRE"), Ok(Some(Jog::Rendre)));
        assert_eq!(
            parse_jog("AXE 2 -0.1"),
            Ok(Some(Jog::Axis {
                joint: 1,
                delta: -0.1
            }))
        );
        assert_eq!(
            parse_jog("DE TRSF(0,0,10,0,0,0)"),
            Ok(Some(Jog::By(crate::math::trsf(0., 0., 10., 0., 0., 0.))))
        );
        assert!(parse_jog("AXE 0 1")
            .unwrap_err()
            .contains("not a joint number"));
        assert!(parse_jog("A TRSF(1,2)")
            .unwrap_err()
            .contains("six numbers"));
        assert!(parse_jog("TOURNER").unwrap_err().contains("not a jog move"));
    }
}
