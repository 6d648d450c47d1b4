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
    pub(super) fn set_speed(&mut self, r: &PhysicalRequest) -> Result<Real, MotionError> {
        let Statement::Speed { robot, value } = r.desc.kind else {
            return Err(not_implemented(r));
        };
        let c = operand(r, value)?;
        let robot = match robot {
            None => 0,
            Some(s) => self.robot_index(r.statement(), operand(r, s)?)?,
        };
        if !(c > 0.0 && c <= 1.0) {
            return Err(motion_err(
                r.statement(),
                format!("VITESSE {c} is not in (0, 1]"),
            ));
        }
        if self.robots.get(robot).is_none() {
            return Err(motion_err(r.statement(), "the cell has no robot"));
        }
        // FIXER IMMEDIAT VITESSE also changes the motion under way: after
        // the request it may already have (FIXER VITESSE alone only sets C
        // for the next motions and does not wait, lm.md §8)
        let mut t = r.now;
        if r.desc.immediate && self.must_wait_request(robot, &mut t)? {
            return Ok(0.0);
        }
        let rs = &mut self.robots[robot];
        rs.speed = c;
        if r.desc.immediate {
            if let Some(m) = &rs.task.motion {
                // a path changes speed along its path (a VIA chain blended
                // in joint space along its joint path): a table keeps its
                // own timing
                if m.plan.is_path() && m.plan.along().is_none() && m.plan.in_joints().is_none() {
                    return Err(match m.plan.path_kind() {
                        Some("suivant") => motion_err(
                            r.statement(),
                            "a SUIVANT table is played at its own PERIODE: its speed cannot change",
                        ),
                        _ => MotionError::NotImplemented {
                            what: format!(
                                "FIXER IMMEDIAT VITESSE during this {} motion",
                                m.plan.path_kind().unwrap_or("path")
                            ),
                        },
                    });
                }
                rs.task.pending = Some(Pending::Speed { c, line: r.line });
            }
        }
        Ok(t - r.now)
    }

    /// Free move: decodes `DEPLACER r A|DE t LIBRE` and `DEPLACER AXE …`
    /// into joint goals (inverse changer n°1 for frame goals).
    pub(super) fn free_move(&mut self, r: &PhysicalRequest) -> Result<FreeMove, MotionError> {
        let d = r.desc;
        let Statement::Move(motion) = &d.kind else {
            return Err(not_implemented(r));
        };
        let (immediate, nowait) = (d.immediate, d.no_wait);
        let speed = d.speed.map(|s| operand(r, s)).transpose()?;
        let duration = d.duration.map(|s| operand(r, s)).transpose()?;
        let frequency = d.frequency.map(|s| operand(r, s)).transpose()?;
        let until = d.until.is_some() || !d.when.is_empty();
        let timing = match (speed, duration) {
            (Some(_), Some(_)) => {
                return Err(motion_err(
                    r.statement(),
                    "AVEC VITESSE and AVEC DUREE together",
                ))
            }
            (Some(c), None) => {
                if !(c > 0.0 && c <= 1.0) {
                    return Err(motion_err(
                        r.statement(),
                        format!("VITESSE {c} is not in (0, 1]"),
                    ));
                }
                Some(Timing::Fastest { speed: c })
            }
            (None, Some(t)) => Some(Timing::Duration(t)),
            (None, None) => None,
        };
        let watch = watch_period(
            r.statement(),
            until,
            frequency,
            self.config.trajectory_period,
        )?;
        let relative = match motion {
            MotionKind::Axes { relative, robot } => {
                let robot = match robot {
                    None => 0,
                    Some(s) => self.robot_index(r.statement(), operand(r, *s)?)?,
                };
                let rs = self
                    .robots
                    .get(robot)
                    .ok_or_else(|| motion_err(r.statement(), "the cell has no robot"))?;
                let mut goals = Vec::with_capacity(relative.len());
                for (g, &relative) in relative.iter().enumerate() {
                    let j = operand(r, 2 * g as Slot)?;
                    let v = operand(r, 2 * g as Slot + 1)?;
                    if j.fract() != 0.0 || j < 1.0 || j as usize > rs.q.len() {
                        return Err(motion_err(
                            r.statement(),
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
            MotionKind::Frame {
                relative,
                mode: Mode::Free,
            } => *relative,
            _ => return Err(not_implemented(r)),
        };
        let (Some(robot), [target]) = (r.frames.first().copied().flatten(), r.transforms) else {
            return Err(motion_err(
                r.statement(),
                "the frame is not carried by a robot (LIER it to ROBOT first)",
            ));
        };
        let robot = robot as usize - 1;
        let rs = self
            .robots
            .get(robot)
            .ok_or_else(|| motion_err(r.statement(), "the cell has no robot"))?;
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
                relative,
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
    pub(super) fn resolve(&self, mv: &FreeMove, statement: &str) -> Result<JointVec, MotionError> {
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
                    .map_err(|e| out_of_reach(statement, rs, mv.robot, e))
            }
        }
    }
}

/// How often the JUSQUA and QUAND conditions of a motion are evaluated [s]
/// (`None`: it has none, `watched` false): every trajectory period, or 1 /
/// AVEC FREQUENCE.
pub(super) fn watch_period(
    statement: &str,
    watched: bool,
    frequency: Option<Real>,
    trajectory_period: Real,
) -> Result<Option<Real>, MotionError> {
    Ok(match (watched, frequency) {
        (false, Some(_)) => return Err(motion_err(
            statement,
            "AVEC FREQUENCE sets how often a JUSQUA or QUAND condition is evaluated: this motion has none",
        )),
        (false, None) => None,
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

/// The goal of a free move that IK cannot reach, said once: a joint limit
/// by its joint, an arm with fewer than six joints by the orientation it
/// cannot hold, else the IK's own words without their "pose out of reach"
/// prefix.
pub(super) fn out_of_reach(
    statement: &str,
    rs: &RobotState,
    robot: usize,
    e: crate::robot::IkError,
) -> MotionError {
    use crate::robot::IkError;
    let rid = robot as u32 + 1;
    let reason = match e {
        IkError::OutOfLimit {
            index,
            value,
            min,
            max,
            ..
        } => {
            return MotionError::JointLimit {
                joint: rs.joint_ref(rid, index),
                value,
                min,
                max,
            }
        }
        IkError::Unreachable {
            what,
            needed,
            available,
        } => format!("{what} needs {needed:.3} but the arm gives at most {available:.3}"),
        IkError::OutOfReach {
            what,
            distance,
            min,
            max,
        } => {
            format!("{what} is {distance:.1} mm, and the arm reaches from {min:.1} to {max:.1} mm")
        }
        IkError::UnreachableOrientation { angle } => format!(
            "its axes cannot hold the orientation asked ({angle:.3} rad from the nearest they give)"
        ),
        IkError::NoConvergence { angle_error, .. } if rs.q.len() < 6 && angle_error > 1e-6 => {
            format!(
                "an arm of {} joints cannot hold that orientation at that position (the nearest pose it reaches is {angle_error:.3} rad off)",
                rs.q.len()
            )
        }
        other => other.to_string(),
    };
    MotionError::OutOfReach {
        statement: statement.to_string(),
        robot: rid,
        reason,
    }
}
