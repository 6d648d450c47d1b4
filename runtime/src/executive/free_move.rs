//! The free move module and inverse changer n°1 (thesis Fig. III.2): a
//! DEPLACER request decoded into joint goals (IK of a frame goal, keeping the
//! configuration and nearest the current joints), and FIXER VITESSE.

use super::*;

/// Where a move goes, as the request states it: resolved to joint goals
/// only when the motion starts (after the previous one has ended).
#[derive(Clone, Debug)]
pub(super) enum Goal {
    /// `AXE j A|DE v`: (joint index from 0, value, relative)
    Axes(Vec<(usize, Real, bool)>),
    /// a frame carried by the robot to a pose (or by a relative transform)
    Frame {
        /// ROBOT(i) seen from the moved frame (the rigid offset)
        robot_in_frame: Iso3,
        target: Iso3,
        relative: bool,
    },
}

/// A decoded DEPLACER: the robot, its goal and timing, and how the program
/// waits for it.
#[derive(Clone, Debug)]
pub(super) struct FreeMove {
    pub(super) robot: usize,
    pub(super) goal: Goal,
    pub(super) timing: Option<Timing>,
    pub(super) kind: &'static str,
    /// IMMEDIAT: replaces the running motion instead of waiting for its end
    pub(super) immediate: bool,
    /// SANS ATTENTE: the program goes on while it runs
    pub(super) nowait: bool,
    /// JUSQUA: the VM's monitor watches it every this period [s]
    pub(super) watch: Option<Real>,
}

impl Executive {
    /// `FIXER [IMMEDIAT] VITESSE [DU ROBOT n] = c`: the robot's coefficient C
    /// for its next motions.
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
        // FIXER IMMEDIAT VITESSE also changes the motion under way
        if r.form.starts_with("IMMEDIAT") {
            if let Some(m) = &rs.task.motion {
                if m.plan.is_path() {
                    return Err(ErrorKind::NotAvailable {
                        what: "FIXER IMMEDIAT VITESSE during a CARTESIEN, CERCLE, VIA or SUIVANT motion"
                            .into(),
                    });
                }
                rs.task.pending = Some(Pending::Speed { c });
            }
        }
        Ok(0.0)
    }

    /// Free move: decodes `DEPLACER r A|DE t LIBRE` and `DEPLACER AXE …`
    /// into joint goals (inverse changer n°1 for frame goals).
    pub(super) fn free_move(&mut self, r: &PhysicalRequest) -> Result<FreeMove, ErrorKind> {
        let words: Vec<&str> = r.form.split_whitespace().collect();
        let mut w = &words[..];
        let immediate = w.first() == Some(&"IMMEDIAT");
        if immediate {
            w = &w[1..];
        }
        let mut nowait = false;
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
        let mut frequency = None;
        let mut until = false;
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
                "SANS" => {}
                "ATTENTE" => nowait = true,
                "VITESSE" => {
                    speed = Some(r.scalars[next]);
                    next += 1;
                }
                "DUREE" => {
                    duration = Some(r.scalars[next]);
                    next += 1;
                }
                "FREQUENCE" => {
                    frequency = Some(r.scalars[next]);
                    next += 1;
                }
                "JUSQUA" => until = true,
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
        let watch = watch_period(
            r.statement,
            until,
            frequency,
            nowait,
            self.config.trajectory_period,
        )?;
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
            let mut goals = Vec::with_capacity(goals);
            for (g, &relative) in relative.iter().enumerate() {
                let j = r.scalars[2 * g];
                let v = r.scalars[2 * g + 1];
                if j.fract() != 0.0 || j < 1.0 || j as usize > rs.q.len() {
                    return Err(motion_err(
                        r.statement,
                        format!(
                            "AXE {j}: robot {} has joints 1 to {}",
                            robot + 1,
                            rs.q.len()
                        ),
                    ));
                }
                goals.push((j as usize - 1, v, relative));
            }
            return Ok(FreeMove {
                robot,
                goal: Goal::Axes(goals),
                timing,
                kind: "axes",
                immediate,
                nowait,
                watch,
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
        Ok(FreeMove {
            robot,
            goal: Goal::Frame {
                // the frame is rigidly carried: ROBOT goes where it keeps
                // this offset
                robot_in_frame: frame_now.inverse() * robot_now,
                target: *target,
                relative: relative[0],
            },
            timing,
            kind: "libre",
            immediate,
            nowait,
            watch,
        })
    }

    /// Inverse changer n°1: the joint goals of `mv` from the robot's joints
    /// now (IK keeping the configuration, nearest the current joints).
    pub(super) fn resolve(&self, mv: &FreeMove, statement: &str) -> Result<JointVec, ErrorKind> {
        let rs = &self.robots[mv.robot];
        match &mv.goal {
            Goal::Axes(goals) => {
                let mut goal = rs.q;
                for &(k, v, relative) in goals {
                    goal[k] = if relative { goal[k] + v } else { v };
                }
                Ok(goal)
            }
            Goal::Frame {
                robot_in_frame,
                target,
                relative,
            } => {
                let robot_now = rs.arm.robot_in_station(&rs.q);
                let frame_goal = if *relative {
                    robot_now * robot_in_frame.inverse() * target
                } else {
                    *target
                };
                let robot_goal = frame_goal * robot_in_frame;
                rs.arm
                    .solve_robot(&robot_goal, &rs.q, &self.ik)
                    .map_err(|e| motion_err(statement, format!("the goal is out of reach: {e}")))
            }
        }
    }
}

/// How often a JUSQUA condition is evaluated [s] (`None`: no JUSQUA): every
/// trajectory period, or 1 / AVEC FREQUENCE.
pub(super) fn watch_period(
    statement: &str,
    until: bool,
    frequency: Option<Real>,
    nowait: bool,
    trajectory_period: Real,
) -> Result<Option<Real>, ErrorKind> {
    Ok(match (until, frequency) {
        (false, Some(_)) => return Err(motion_err(
            statement,
            "AVEC FREQUENCE sets how often a JUSQUA condition is evaluated: this motion has none",
        )),
        (false, None) => None,
        (true, _) if nowait => {
            return Err(ErrorKind::NotAvailable {
                what: "JUSQUA with SANS ATTENTE (a monitor running beside the program)".into(),
            })
        }
        (true, None) => Some(trajectory_period),
        (true, Some(f)) if f.is_finite() && f > 0.0 => Some(1.0 / f),
        (true, Some(f)) => {
            return Err(motion_err(
                statement,
                format!("AVEC FREQUENCE {f} is not a positive number of Hz"),
            ))
        }
    })
}
