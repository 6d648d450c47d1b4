//! The free move module and inverse changer n°1 (thesis Fig. III.2): a
//! DEPLACER request decoded into joint goals (IK of a frame goal, keeping the
//! configuration and nearest the current joints), and FIXER VITESSE.

use super::*;

/// A move's goal and timing, as the request decoder found them.
pub(super) struct FreeMove {
    pub(super) robot: usize,
    pub(super) goal: JointVec,
    pub(super) timing: Option<Timing>,
    pub(super) kind: &'static str,
}
impl Executive {
    /// `FIXER [IMMEDIAT] VITESSE [DU ROBOT n] = c`.
    pub(super) fn set_speed(&mut self, r: &PhysicalRequest) -> Result<Real, ErrorKind> {
        let (robot, c) = match r.scalars {
            [c] => (0, *c),
            [n, c] => (self.robot_index(r.statement, *n)?, *c),
            _ => return Err(motion_err(r.statement, "unexpected operands")),
        };
        if !(c > 0.0 && c <= 1.0) {
            return Err(motion_err(
                r.statement,
                format!("VITESSE {c} is not in (0, 1]"),
            ));
        }
        let Some(rs) = self.robots.get_mut(robot) else {
            return Err(motion_err(r.statement, "the cell has no robot"));
        };
        rs.speed = c;
        Ok(0.0)
    }

    /// Free move: decodes `DEPLACER r A|DE t LIBRE` and `DEPLACER AXE …`
    /// into joint goals (inverse changer n°1 for frame goals).
    pub(super) fn free_move(&mut self, r: &PhysicalRequest) -> Result<FreeMove, ErrorKind> {
        let words: Vec<&str> = r.form.split_whitespace().collect();
        let mut w = &words[..];
        if w.first() == Some(&"IMMEDIAT") {
            return Err(ErrorKind::NotAvailable {
                what: "DEPLACER IMMEDIAT".into(),
            });
        }
        let axes = w.first() == Some(&"AXE");
        if axes {
            w = &w[1..];
        }
        let mut goals = 0;
        let mut relative = Vec::new();
        let mut mode = None;
        while let Some(&k) = w.first() {
            match k {
                "A" | "DE" => {
                    relative.push(k == "DE");
                    goals += 1;
                    w = &w[1..];
                    if !axes {
                        mode = w.first().copied();
                        w = &w[1..];
                        break;
                    }
                }
                _ => break,
            }
        }
        if !axes && mode != Some("LIBRE") {
            return Err(ErrorKind::NotAvailable {
                what: format!("DEPLACER {}", r.form),
            });
        }
        let mut speed = None;
        let mut duration = None;
        let opt_values = w
            .iter()
            .filter(|k| matches!(**k, "VITESSE" | "DUREE" | "FREQUENCE"))
            .count();
        if r.scalars.len() < opt_values {
            return Err(motion_err(r.statement, "unexpected operands"));
        }
        let mut next = r.scalars.len() - opt_values;
        for k in w {
            match *k {
                "VITESSE" => {
                    speed = Some(r.scalars[next]);
                    next += 1;
                }
                "DUREE" => {
                    duration = Some(r.scalars[next]);
                    next += 1;
                }
                _ => {
                    return Err(ErrorKind::NotAvailable {
                        what: format!("DEPLACER … {k}"),
                    })
                }
            }
        }
        let timing = match (speed, duration) {
            (Some(_), Some(_)) => {
                return Err(motion_err(
                    r.statement,
                    "AVEC VITESSE and AVEC DUREE together",
                ))
            }
            (Some(c), None) => {
                if !(c > 0.0 && c <= 1.0) {
                    return Err(motion_err(
                        r.statement,
                        format!("VITESSE {c} is not in (0, 1]"),
                    ));
                }
                Some(Timing::Fastest { speed: c })
            }
            (None, Some(t)) => Some(Timing::Duration(t)),
            (None, None) => None,
        };
        let fixed = r.scalars.len() - opt_values;
        if axes {
            let robot = match fixed.checked_sub(2 * goals) {
                Some(0) => 0,
                Some(1) => self.robot_index(r.statement, r.scalars[2 * goals])?,
                _ => return Err(motion_err(r.statement, "unexpected operands")),
            };
            let rs = self
                .robots
                .get(robot)
                .ok_or_else(|| motion_err(r.statement, "the cell has no robot"))?;
            let mut goal = rs.q;
            for g in 0..goals {
                let j = r.scalars[2 * g];
                let v = r.scalars[2 * g + 1];
                if j.fract() != 0.0 || j < 1.0 || j as usize > goal.len() {
                    return Err(motion_err(
                        r.statement,
                        format!(
                            "AXE {j}: robot {} has joints 1 to {}",
                            robot + 1,
                            goal.len()
                        ),
                    ));
                }
                let k = j as usize - 1;
                goal[k] = if relative[g] { goal[k] + v } else { v };
            }
            return Ok(FreeMove {
                robot,
                goal,
                timing,
                kind: "axes",
            });
        }
        let (Some(robot), [target]) = (r.frames.first().copied().flatten(), r.transforms) else {
            return Err(motion_err(
                r.statement,
                "the frame is not carried by a robot (LIER it to ROBOT first)",
            ));
        };
        let robot = robot as usize - 1;
        let rs = self
            .robots
            .get(robot)
            .ok_or_else(|| motion_err(r.statement, "the cell has no robot"))?;
        let robot_now = rs.arm.robot_in_station(&rs.q);
        let frame_now = r
            .frame_poses
            .first()
            .copied()
            .flatten()
            .unwrap_or(robot_now);
        let frame_goal = if relative[0] {
            frame_now * target
        } else {
            *target
        };
        // the frame is rigidly carried: ROBOT goes where it keeps its offset
        let robot_goal = frame_goal * (frame_now.inverse() * robot_now);
        let goal = rs
            .arm
            .solve_robot(&robot_goal, &rs.q, &self.ik)
            .map_err(|e| motion_err(r.statement, format!("the goal is out of reach: {e}")))?;
        Ok(FreeMove {
            robot,
            goal,
            timing,
            kind: "libre",
        })
    }
}
