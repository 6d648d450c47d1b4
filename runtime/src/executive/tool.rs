//! The tool tasks (thesis ch. 1 §7, ch. 2 §3; lm.md §8): per robot one task
//! beside its motion task that runs OUVRIR, FERMER, ECARTER and ACTIONNER.
//! The fingers move at the cell's gripper speed with no acceleration phase:
//! an action of distance d takes d / speed and ends at the first trajectory
//! sample at or after that; the tool task wakes at every trajectory period
//! of its action (the grid from the action's start), like a motion task,
//! and the sequencer runs it after the motion task of the same robot due at
//! the same instant. Fingers closing on a cell object stop at contact: the
//! object is then held (carried by the robot) and PRESSION reads the
//! cell's grip force; opening releases it where it is. An actuator
//! (`[[robot.actuator]]`) acts for its action time. See
//! docs/decisions-tools.md.

use super::*;
use crate::cell::{ActionTime, Actuator, ChannelValue, SetValue, Sets};
use crate::collision::SolidId;
use crate::lme::motion::Grip;
use crate::vm::host::WatchedTask;

/// The `kind` of a tool action in the report's motions.
pub(super) const TOOL_KIND: &str = "outil";

/// The cell's gripper, as the tool task drives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct GripperModel {
    /// [mm]
    pub(super) max_opening: Real,
    /// [mm/s]
    pub(super) speed: Real,
    /// [N]
    pub(super) grip_force: Real,
}

/// A channel and the value an action sets on it at its end.
type ChannelSet = (i64, ChannelValue);

/// What a tool action does.
#[derive(Clone, Copy, Debug, PartialEq)]
enum ActionKind {
    /// the fingers from one opening to another [mm]
    Fingers { from: Real, to: Real },
    /// an actuator acting for the action's time
    Actuator,
}

/// A tool action under way.
#[derive(Clone, Debug)]
pub(super) struct ToolAction {
    kind: ActionKind,
    /// executive time of its start [s]
    origin: Real,
    period: Real,
    /// samples sent so far
    k: u64,
    /// the sample it ends at (at or after its time)
    last: u64,
    /// [s] of the last sample
    t_prev: Real,
    line: u32,
    segment: u32,
    record: usize,
    /// what the action sets when it has run its time: a channel and its
    /// value (`[[robot.actuator]] sets`)
    sets: Option<ChannelSet>,
}

/// A robot's tool task and its tool's state.
#[derive(Clone, Debug, Default)]
pub struct ToolTask {
    /// ENDORMI until `Some(t)`; `None`: no action
    pub(super) clock: Option<Real>,
    pub(super) action: Option<ToolAction>,
    /// ECART: the gripper's opening now [mm] (0 without a gripper)
    pub opening: Real,
    /// PRESSION: the grip force now [N]
    pub pressure: Real,
    pub(super) gripper: Option<GripperModel>,
    pub(super) actuators: Vec<Actuator>,
    /// the solid the fingers hold
    pub(super) grasped: Option<SolidId>,
}

impl ToolTask {
    /// The tool task of a cell robot, fingers open.
    pub(super) fn for_robot(r: &crate::cell::CellRobot) -> ToolTask {
        let gripper = r.gripper.as_ref().map(|g| GripperModel {
            max_opening: g.max_opening,
            speed: g.speed,
            grip_force: g.grip_force,
        });
        ToolTask {
            opening: gripper.map_or(0.0, |g| g.max_opening),
            gripper,
            actuators: r.actuators.clone(),
            ..ToolTask::default()
        }
    }

    /// Whether an action is under way (`EN_ACT`).
    pub fn acting(&self) -> bool {
        self.action.is_some()
    }
}

impl Executive {
    /// The robot a tool statement names (`DU ROBOT n`, default 1).
    fn tool_robot(&self, r: &PhysicalRequest, slot: Option<Slot>) -> Result<usize, MotionError> {
        if self.robots.is_empty() {
            return Err(motion_err(r.statement(), "the cell has no robot"));
        }
        match slot {
            None => Ok(0),
            Some(s) => self.robot_index(r.statement(), operand(r, s)?),
        }
    }

    /// OUVRIR, FERMER, ECARTER and ACTIONNER: waits for the robot's tool
    /// unless IMMEDIAT (which replaces the action under way), starts the
    /// action, and waits for it unless SANS ATTENTE or JUSQUA (whose
    /// condition the VM then evaluates). Returns the time the program was
    /// held [s].
    pub(super) fn tool_action(&mut self, r: &PhysicalRequest) -> Result<Real, MotionError> {
        let robot = match r.desc.kind {
            Statement::Gripper { robot, .. } | Statement::Actuate { robot, .. } => {
                self.tool_robot(r, robot)?
            }
            _ => return Err(not_implemented(r)),
        };
        let mut t = r.now;
        if r.desc.immediate && self.robots[robot].tool.acting() {
            self.end_tool_action(robot, Some(r.line));
        } else if self.must_wait_tool(robot) {
            // the VM waits for the action under way, then hands this again
            return Ok(0.0);
        } else {
            t = self.wait_tool(robot, t)?;
        }
        let (kind, duration, sets) = self.action_of(r, robot)?;
        self.start_tool(robot, kind, duration, sets, r.line, t)?;
        if r.desc.until.is_some() {
            let period = match r.desc.frequency {
                None => self.config.trajectory_period,
                Some(s) => {
                    let f = operand(r, s)?;
                    if !(f.is_finite() && f > 0.0) {
                        return Err(motion_err(
                            r.statement(),
                            format!("AVEC FREQUENCE = {f}: a frequency must be > 0 Hz"),
                        ));
                    }
                    1.0 / f
                }
            };
            self.watch = Some(Watch {
                robot: robot as u32 + 1,
                period,
                task: WatchedTask::Tool,
            });
        } else if !r.desc.no_wait {
            if self.vm_waits {
                // the VM waits, its monitors getting their turns
                self.watch = Some(Watch {
                    robot: robot as u32 + 1,
                    period: self.config.trajectory_period,
                    task: WatchedTask::Tool,
                });
            } else {
                t = self.wait_tool(robot, t)?;
            }
        }
        Ok(t - r.now)
    }

    /// What a tool statement asks of robot `robot`'s tool, from where the
    /// tool is now: the action and its time [s].
    fn action_of(
        &self,
        r: &PhysicalRequest,
        robot: usize,
    ) -> Result<(ActionKind, Real, Option<ChannelSet>), MotionError> {
        let tool = &self.robots[robot].tool;
        match r.desc.kind {
            Statement::Gripper { action, .. } => {
                let Some(g) = tool.gripper else {
                    return Err(motion_err(
                        r.statement(),
                        format!("robot {} has no gripper in the cell", robot + 1),
                    ));
                };
                let to = match action {
                    Grip::Open => g.max_opening,
                    Grip::Close => 0.0,
                    Grip::Spread { relative, width } => {
                        let w = operand(r, width)?;
                        let to = if relative { tool.opening + w } else { w };
                        // rounding of a relative opening back to a limit
                        let slack = 1e-9 * g.max_opening;
                        if !(to.is_finite() && (-slack..=g.max_opening + slack).contains(&to)) {
                            return Err(motion_err(
                                r.statement(),
                                format!(
                                    "an opening of {to:.3} mm is outside [0, {}] mm, the gripper of robot {}",
                                    g.max_opening,
                                    robot + 1
                                ),
                            ));
                        }
                        to.clamp(0.0, g.max_opening)
                    }
                };
                let from = tool.opening;
                Ok((
                    ActionKind::Fingers { from, to },
                    (to - from).abs() / g.speed,
                    None,
                ))
            }
            Statement::Actuate {
                tool: slot, params, ..
            } => {
                let j = match slot {
                    None => 1,
                    Some(s) => {
                        let j = operand(r, s)?;
                        if j.fract() != 0.0 || j < 1.0 {
                            return Err(motion_err(
                                r.statement(),
                                format!("OUTIL {j}: a tool number is an integer ≥ 1"),
                            ));
                        }
                        j as u32
                    }
                };
                let Some(a) = tool.actuators.iter().find(|a| a.number == j) else {
                    let have: Vec<String> = tool
                        .actuators
                        .iter()
                        .map(|a| format!("{} ({})", a.number, a.name))
                        .collect();
                    return Err(motion_err(
                        r.statement(),
                        match have.is_empty() {
                            true => format!(
                                "robot {} has no tool {j}: its cell section has no [[robot.actuator]]",
                                robot + 1
                            ),
                            false => format!(
                                "robot {} has no tool {j} (its tools: {})",
                                robot + 1,
                                have.join(", ")
                            ),
                        },
                    ));
                };
                // the parameters are the scalar operands no slot names
                let named: Vec<Slot> = r.desc.slots();
                let values: Vec<Real> = (0..r.scalars.len() as Slot)
                    .filter(|k| !named.contains(k))
                    .map(|k| r.scalars[k as usize])
                    .collect();
                if values.len() != params as usize {
                    return Err(motion_err(
                        r.statement(),
                        format!("the parameters of tool {j} ({}) are numbers", a.name),
                    ));
                }
                if values.len() != a.parameters.len() {
                    return Err(motion_err(
                        r.statement(),
                        format!(
                            "tool {j} ({}) takes {} parameter(s) [{}], not {}",
                            a.name,
                            a.parameters.len(),
                            a.parameters.join(", "),
                            values.len()
                        ),
                    ));
                }
                let time = match a.time {
                    ActionTime::Fixed(t) => t,
                    ActionTime::Parameter(k) => values[k],
                };
                if !(time.is_finite() && time >= 0.0) {
                    return Err(motion_err(
                        r.statement(),
                        format!(
                            "tool {j} ({}): an action time of {time} s (parameter {}) must be ≥ 0",
                            a.name,
                            a.parameters
                                .get(match a.time {
                                    ActionTime::Parameter(k) => k,
                                    ActionTime::Fixed(_) => 0,
                                })
                                .map_or("-", |s| s.as_str())
                        ),
                    ));
                }
                let sets = a.sets.as_ref().map(|Sets { channel, value }| {
                    let v = match value {
                        SetValue::Value(v) => v.clone(),
                        SetValue::Parameter(k) => ChannelValue::Real(values[*k]),
                    };
                    (*channel as i64, v)
                });
                Ok((ActionKind::Actuator, time, sets))
            }
            _ => Err(not_implemented(r)),
        }
    }

    /// Starts an action of robot `robot`'s idle tool at `now` [s]: its
    /// task wakes at the first trajectory period (an action of no length
    /// ends at once).
    fn start_tool(
        &mut self,
        robot: usize,
        kind: ActionKind,
        duration: Real,
        sets: Option<ChannelSet>,
        line: u32,
        now: Real,
    ) -> Result<(), MotionError> {
        let period = self.config.trajectory_period;
        let segment = self.motions.len() as u32 + 1;
        let record = self.motions.len();
        self.motions.push(MotionRecord {
            robot: robot as u32 + 1,
            line,
            kind: TOOL_KIND,
            start_s: now,
            planned_s: duration,
            end_s: now,
            stopped_by: None,
        });
        // the first sample at or after the action's time
        let last = (duration / period - 1e-9).ceil().max(0.0) as u64;
        let action = ToolAction {
            kind,
            origin: now,
            period,
            k: 0,
            last,
            t_prev: now,
            line,
            segment,
            record,
            sets: None,
        };
        let tool = &mut self.robots[robot].tool;
        if last == 0 {
            // nothing to move: the tool is where it is asked to be
            if let ActionKind::Fingers { to, .. } = kind {
                tool.action = Some(action);
                let r = self.tool_step(robot, to, now);
                self.robots[robot].tool.action = None;
                return r;
            }
            // an action of no time has run it at once
            if let Some((channel, value)) = sets {
                self.channels.set(channel, &value, now)?;
            }
            return Ok(());
        }
        let action = ToolAction { sets, ..action };
        tool.action = Some(action);
        tool.clock = Some(now + period);
        Ok(())
    }

    /// Ends robot `robot`'s tool action at its last sample (ARRETER OUTIL,
    /// a JUSQUA, or an IMMEDIAT action replacing it at `by`).
    pub(super) fn end_tool_action(&mut self, robot: usize, by: Option<u32>) {
        let tool = &mut self.robots[robot].tool;
        tool.clock = None;
        if let Some(a) = tool.action.take() {
            if let Some(rec) = self.motions.get_mut(a.record) {
                rec.end_s = a.t_prev;
                rec.stopped_by = by;
            }
        }
    }

    /// `ARRETER OUTIL [j] [DU ROBOT n]`: the action under way stops where
    /// its last sample left it (the fingers have no braking phase).
    pub(super) fn arreter_outil(&mut self, r: &PhysicalRequest) -> Result<Real, MotionError> {
        let Statement::StopTool { robot, .. } = r.desc.kind else {
            return Err(not_implemented(r));
        };
        let robot = self.tool_robot(r, robot)?;
        if self.robots[robot].tool.acting() {
            self.end_tool_action(robot, Some(r.line));
        }
        Ok(0.0)
    }

    /// One activation of robot `i`'s tool task. A failing sample ends the
    /// action, and the error names the statement that started it.
    pub(super) fn activate_tool(&mut self, i: usize) -> Result<(), MotionError> {
        let tool = &self.robots[i].tool;
        let (Some(t), Some(a)) = (tool.clock, tool.action.as_ref()) else {
            self.robots[i].tool.clock = None;
            return Ok(());
        };
        if t > self.max_time {
            return Err(MotionError::MaxTime {
                seconds: self.max_time,
            });
        }
        let line = a.line;
        let k = a.k + 1;
        let finished = k >= a.last;
        let to = match a.kind {
            ActionKind::Fingers { from, to } => {
                let speed = self.robots[i].tool.gripper.map_or(1.0, |g| g.speed);
                let done = speed * (t - a.origin);
                Some(match finished || done >= (to - from).abs() {
                    true => to,
                    false => from + (to - from).signum() * done,
                })
            }
            ActionKind::Actuator => None,
        };
        let step = match to {
            Some(to) => self.tool_step(i, to, t),
            None => Ok(()),
        };
        if let Err(e) = step {
            self.end_tool_action(i, None);
            return Err(MotionError::InMotion {
                line,
                error: Box::new(e),
            });
        }
        let Some(a) = self.robots[i].tool.action.as_mut() else {
            // the fingers stopped on an object: the action ended there
            return Ok(());
        };
        a.k = k;
        a.t_prev = t;
        let (record, segment, origin, period) = (a.record, a.segment, a.origin, a.period);
        if let Some(rec) = self.motions.get_mut(record) {
            rec.end_s = t;
        }
        let tool = &mut self.robots[i].tool;
        if finished {
            // the action has run its time: what it sets is set now (an
            // action ended early by ARRETER OUTIL, JUSQUA or IMMEDIAT sets
            // nothing)
            let sets = tool.action.take().and_then(|a| a.sets);
            tool.clock = None;
            if let Some((channel, value)) = sets {
                self.channels
                    .set(channel, &value, t)
                    .map_err(|e| MotionError::InMotion {
                        line,
                        error: Box::new(e.into()),
                    })?;
            }
        } else {
            tool.clock = Some(origin + (k + 1) as Real * period);
        }
        self.tool_trace_row(i, t, line, segment);
        Ok(())
    }

    /// The fingers of robot `i` towards opening `to` [mm] at `t` [s]:
    /// closing on an object stops there and holds it (PRESSION the grip
    /// force; the action ends); opening lets go of what they hold; any
    /// other contact stops the fingers and is a collision.
    fn tool_step(&mut self, i: usize, to: Real, t: Real) -> Result<(), MotionError> {
        let tool = &self.robots[i].tool;
        let closing = to < tool.opening;
        if !closing {
            if let Some(id) = self.robots[i].tool.grasped.take() {
                self.contacts.release(id);
            }
            self.robots[i].tool.pressure = 0.0;
        }
        let m = self.contacts.move_fingers(i, to);
        let tool = &mut self.robots[i].tool;
        tool.opening = m.opening;
        let Some((finger, other)) = m.hit else {
            return Ok(());
        };
        let line = tool.action.as_ref().map_or(0, |a| a.line);
        // a cell object between the fingers: the grasp (an expected
        // contact, cell.md); a fixture (the table) is not taken: it is an
        // unexpected contact like any other
        if closing && self.contacts.graspable(other) {
            tool.pressure = tool.gripper.map_or(0.0, |g| g.grip_force);
            tool.grasped = Some(other);
            self.contacts.grasp(i, other);
            if let Some(a) = self.robots[i].tool.action.take() {
                self.robots[i].tool.clock = None;
                if let Some(rec) = self.motions.get_mut(a.record) {
                    rec.end_s = t;
                }
                self.tool_trace_row(i, t, a.line, a.segment);
            }
            return Ok(());
        }
        let e = self.contacts.contact_event((finger, other), t, line);
        if self.contacts.on_contact == contacts::OnContact::Error {
            return Err(e);
        }
        // --collisions warn: the fingers stay where they touched
        if let Some(a) = self.robots[i].tool.action.take() {
            self.robots[i].tool.clock = None;
            if let Some(rec) = self.motions.get_mut(a.record) {
                rec.end_s = t;
            }
            self.tool_trace_row(i, t, a.line, a.segment);
        }
        Ok(())
    }

    /// A trace row of a tool sample: the robot where it is, the opening.
    fn tool_trace_row(&mut self, i: usize, t: Real, line: u32, segment: u32) {
        if !self.record_trace && self.trace_sink.is_none() {
            return;
        }
        let rs = &self.robots[i];
        let n = rs.q.len();
        // the joint speeds of the robot's last motion sample when it moves
        let qd = match rs.task.moving() && rs.traced_qd.len() == n {
            true => rs.traced_qd.clone(),
            false => vec![0.0; n],
        };
        let row = TraceRow {
            t,
            robot: i as u32 + 1,
            line,
            segment,
            q: rs.q.as_slice().to_vec(),
            qd,
            pose: trsf_params(&rs.arm.robot_in_station(&rs.q)),
            opening: rs.tool.opening,
        };
        if let Some(sink) = &mut self.trace_sink {
            sink.row(&row);
        }
        if self.record_trace {
            self.trace.push(row);
        }
    }

    /// `LIER` / `DELIER` in the program (the VM's world model): a cell
    /// object whose name is the frame's is carried by `robot` (1-based), or
    /// stays where it is when no robot carries the frame any more. A grasp
    /// by the fingers is not undone by a DELIER.
    pub(super) fn carry_named(&mut self, name: &str, robot: Option<u32>) {
        let Some(id) = self.contacts.world.solid_named(name) else {
            return;
        };
        let robots = self.contacts.world.robots.len();
        let gripped = self.robots.iter().any(|r| r.tool.grasped == Some(id));
        let by = robot
            .and_then(|r| (r as usize).checked_sub(1))
            .filter(|&r| r < robots);
        match by {
            Some(r) if self.contacts.world.holder(id) != Some(r) => {
                self.contacts.release(id);
                for rs in self.robots.iter_mut() {
                    if rs.tool.grasped == Some(id) {
                        rs.tool.grasped = None;
                    }
                }
                self.contacts.grasp(r, id);
            }
            Some(_) => {}
            None if !gripped => self.contacts.release(id),
            None => {}
        }
    }
}
