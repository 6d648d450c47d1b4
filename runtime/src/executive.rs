//! The motion executive (thesis ch. 3): runs the physical statements of the
//! background task on the cell's robots in deterministic simulated time.
//!
//! A blocking free or joint move goes through the modules of thesis
//! Fig. III.2 in order: free move (the request), inverse changer n°1 (IK of
//! the goal, keeping the configuration and nearest the current joints),
//! speed-position and travel time (the synchronised trapezoidal profile of
//! [`crate::profile`] under the joint limits scaled by C), trajectory
//! generation (one sample every trajectory period, the last one at the exact
//! end), the ideal servo (each set point reached), and the direct changer
//! (ROBOT(i) from the joints, for the trace and the world model). Every
//! sample is checked against the joint position, speed, acceleration and
//! torque limits (RNEA); a violation stops the robot with an error at the
//! statement's line, and the trace is kept up to it.

pub mod recorder;
pub mod servo;

use crate::cell::{Cell, Servo};
use crate::lme::opcode::Sensor;
use crate::math::{trsf_params, Iso3, Real};
use crate::profile::{
    AxisMove, AxisState, Limits, State, SyncError, SyncOptions, SyncProfile, Timing,
};
use crate::robot::arm::Arm;
use crate::robot::racord::{AxisError, IdealAxes};
use crate::robot::{
    AxisLevel, AxisSample, DynamicsError, DynamicsWorkspace, IkConfig, JointVec, MAX_JOINTS,
};
use crate::vm::{ErrorKind, Host, PhysicalRequest, SensorValue};
use servo::SecondOrderAxis;

/// Relative slack when checking samples against the limits (rounding).
const LIMIT_SLACK: Real = 1e-9;

/// One trajectory sample of one robot (a `--trace` row).
#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    /// [s]
    pub t: Real,
    /// 1-based
    pub robot: u32,
    pub line: u32,
    /// the motion's number, from 1
    pub segment: u32,
    /// [rad | mm]
    pub q: Vec<Real>,
    /// [rad/s | mm/s]
    pub qd: Vec<Real>,
    /// ROBOT(i) in STATION: x, y, z [mm], ψ, θ, φ [rad]
    pub pose: [Real; 6],
}

/// One motion for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionRecord {
    pub robot: u32,
    pub line: u32,
    /// `libre` or `axes`
    pub kind: &'static str,
    pub start_s: Real,
    pub planned_s: Real,
    pub end_s: Real,
    /// the line that cut it short (none yet: no JUSQUA, ARRETER, IMMEDIAT)
    pub stopped_by: Option<u32>,
}

/// A robot as the executive drives it.
#[derive(Clone, Debug)]
pub struct RobotState {
    pub name: String,
    pub arm: Arm,
    /// joints now [rad | mm]
    pub q: JointVec,
    /// per-joint speed and acceleration limits
    pub limits: Vec<Limits>,
    /// FIXER VITESSE: the speed coefficient C ∈ (0, 1]
    pub speed: Real,
    pub moves: u32,
    /// length of ROBOT(i)'s path over the run [mm]
    pub path_mm: Real,
    pub max_speed_ratio: Real,
    pub max_acc_ratio: Real,
    /// largest |torque| per joint over the run [N·mm | N]
    pub peak_torque: Vec<Real>,
    /// executive time when its last motion started [s]
    pub last_start: Real,
    pub servo: Servo,
    /// the second-order servo's axes (empty for the ideal servo)
    pub axes: Vec<SecondOrderAxis>,
    /// largest |set point − axis| over the run [rad | mm]
    pub max_tracking_error: Real,
}

/// Settings of the executive (the cell's `[executive]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExecutiveConfig {
    /// [s]
    pub trajectory_period: Real,
    /// [s]
    pub servo_period: Real,
    /// dynamic anticipation: the second-order servo gets the set points'
    /// accelerations fed forward
    pub anticipation: bool,
}

impl Default for ExecutiveConfig {
    fn default() -> Self {
        ExecutiveConfig {
            trajectory_period: 0.02,
            servo_period: 0.001,
            anticipation: true,
        }
    }
}

/// The RACORD axis level the executive sends every trajectory sample to.
pub type AxisController = Box<dyn AxisLevel<Error = AxisError>>;

/// The executive's state: robots, trace, motions.
pub struct Executive {
    pub config: ExecutiveConfig,
    pub robots: Vec<RobotState>,
    pub trace: Vec<TraceRow>,
    pub motions: Vec<MotionRecord>,
    /// keep trace rows (a bench may not want them)
    pub record_trace: bool,
    /// one RACORD axis level per robot (ideal simulated axes by default)
    pub controllers: Vec<AxisController>,
    ik: IkConfig,
    ws: DynamicsWorkspace,
}

/// A move's goal and timing, as the request decoder found them.
struct FreeMove {
    robot: usize,
    goal: JointVec,
    timing: Option<Timing>,
    kind: &'static str,
}

fn motion_err(statement: &str, reason: impl Into<String>) -> ErrorKind {
    ErrorKind::Motion {
        statement: statement.to_string(),
        reason: reason.into(),
    }
}

impl Executive {
    /// The executive for the cell's robots, each at its home joints.
    pub fn for_cell(cell: &Cell) -> Executive {
        let robots = cell
            .robots
            .iter()
            .map(|r| {
                let limits = r
                    .arm
                    .chain
                    .joints
                    .iter()
                    .zip(r.joint_acceleration.iter())
                    .map(|(j, &a)| Limits {
                        velocity: j.limits.velocity,
                        acceleration: a,
                    })
                    .collect();
                RobotState {
                    name: r.name.clone(),
                    arm: r.arm.clone(),
                    q: r.home,
                    limits,
                    speed: 1.0,
                    moves: 0,
                    path_mm: 0.0,
                    max_speed_ratio: 0.0,
                    max_acc_ratio: 0.0,
                    peak_torque: vec![0.0; r.home.len()],
                    last_start: 0.0,
                    servo: r.servo,
                    axes: match r.servo {
                        Servo::Ideal => Vec::new(),
                        Servo::SecondOrder { bandwidth, damping } => r
                            .home
                            .iter()
                            .map(|&q| SecondOrderAxis::at_rest(bandwidth, damping, q))
                            .collect(),
                    },
                    max_tracking_error: 0.0,
                }
            })
            .collect();
        let controllers = cell
            .robots
            .iter()
            .map(|r| {
                let limits = IdealAxes::limits_of(&r.arm, &r.joint_acceleration);
                Box::new(IdealAxes::new(limits, r.home)) as AxisController
            })
            .collect();
        Executive {
            controllers,
            config: ExecutiveConfig {
                trajectory_period: cell.executive.trajectory_period,
                servo_period: cell.executive.servo_period,
                anticipation: true,
            },
            robots,
            trace: Vec::new(),
            motions: Vec::new(),
            record_trace: true,
            ik: IkConfig::default(),
            ws: DynamicsWorkspace::default(),
        }
    }

    /// ROBOT(1..n) in STATION now, for the VM's world model.
    pub fn robot_poses(&self) -> Vec<Iso3> {
        self.robots
            .iter()
            .map(|r| r.arm.robot_in_station(&r.q))
            .collect()
    }

    fn robot_index(&self, statement: &str, n: Real) -> Result<usize, ErrorKind> {
        let i = n.round();
        if i < 1.0 || i as usize > self.robots.len() || i != n {
            return Err(ErrorKind::NoRobot {
                index: i as i64,
                count: self.robots.len(),
            })
            .map_err(|e| match self.robots.len() {
                0 => motion_err(statement, "the cell has no robot"),
                _ => e,
            });
        }
        Ok(i as usize - 1)
    }

    /// `FIXER [IMMEDIAT] VITESSE [DU ROBOT n] = c`.
    fn set_speed(&mut self, r: &PhysicalRequest) -> Result<Real, ErrorKind> {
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
    fn free_move(&mut self, r: &PhysicalRequest) -> Result<FreeMove, ErrorKind> {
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

    /// Speed-position, travel time and displacement profile: the
    /// synchronised trapezoidal move to the goal.
    fn plan(&self, m: &FreeMove, statement: &str) -> Result<SyncProfile, ErrorKind> {
        let rs = &self.robots[m.robot];
        let (min, max): (Vec<Real>, Vec<Real>) = rs
            .arm
            .chain
            .joints
            .iter()
            .map(|j| (j.limits.min, j.limits.max))
            .unzip();
        for (k, &g) in m.goal.iter().enumerate() {
            if g < min[k] - LIMIT_SLACK || g > max[k] + LIMIT_SLACK {
                return Err(ErrorKind::JointLimit {
                    robot: m.robot as u32 + 1,
                    joint: k + 1,
                    value: g,
                    min: min[k],
                    max: max[k],
                });
            }
        }
        let moves: Vec<AxisMove> =
            rs.q.iter()
                .zip(m.goal.iter())
                .map(|(&a, &b)| AxisMove {
                    from: AxisState { pos: a, vel: 0.0 },
                    to: AxisState { pos: b, vel: 0.0 },
                })
                .collect();
        let options = SyncOptions {
            timing: m.timing.unwrap_or(Timing::Fastest { speed: rs.speed }),
            period: None,
        };
        SyncProfile::plan(&moves, &rs.limits, &options).map_err(|e| match e {
            SyncError::DurationTooShort {
                requested,
                shortest,
            } => ErrorKind::DurationTooShort {
                requested,
                shortest,
            },
            other => motion_err(statement, other.to_string()),
        })
    }

    /// Trajectory generation, ideal servo and direct changer: samples the
    /// profile every trajectory period (and at its end), checks every sample
    /// and moves the robot. Returns the time taken [s].
    fn execute(
        &mut self,
        m: &FreeMove,
        profile: &SyncProfile,
        line: u32,
        now: Real,
    ) -> Result<Real, ErrorKind> {
        let period = self.config.trajectory_period;
        let duration = profile.duration();
        let segment = self.motions.len() as u32 + 1;
        let robot = m.robot;
        let n = self.robots[robot].q.len();
        self.robots[robot].moves += 1;
        self.robots[robot].last_start = now;
        self.motions.push(MotionRecord {
            robot: robot as u32 + 1,
            line,
            kind: m.kind,
            start_s: now,
            planned_s: duration,
            end_s: now,
            stopped_by: None,
        });
        let mut states = [State::default(); MAX_JOINTS];
        let steps = (duration / period).ceil().max(0.0) as u64;
        let mut prev_pose = self.robots[robot]
            .arm
            .robot_in_station(&self.robots[robot].q);
        let mut t_prev = 0.0;
        let mut t_sent = 0.0;
        for k in 1..=steps {
            let t = ((k as Real) * period).min(duration);
            if !self.robots[robot].axes.is_empty() {
                self.servo_ticks(robot, profile, now, t_prev, t);
            }
            t_prev = t;
            profile.sample_into(t, &mut states[..n]);
            self.check_sample(robot, &states[..n], line)?;
            let rs = &mut self.robots[robot];
            let mut sample = AxisSample {
                position: rs.q,
                velocity: rs.q,
                period: t - t_sent,
            };
            for (j, s) in states[..n].iter().enumerate() {
                rs.q[j] = s.pos;
                sample.position[j] = s.pos;
                sample.velocity[j] = s.vel;
            }
            t_sent = t;
            if let Some(c) = self.controllers.get_mut(robot) {
                c.send_axes(&sample).map_err(|e| {
                    motion_err(
                        "DEPLACER",
                        format!(
                            "the axis level of robot {} refused a sample: {e}",
                            robot + 1
                        ),
                    )
                })?;
            }
            let rs = &mut self.robots[robot];
            let pose = rs.arm.robot_in_station(&rs.q);
            let rs = &mut self.robots[robot];
            rs.path_mm += (pose.translation.vector - prev_pose.translation.vector).norm();
            prev_pose = pose;
            if let Some(rec) = self.motions.last_mut() {
                rec.end_s = now + t;
            }
            if self.record_trace {
                self.trace.push(TraceRow {
                    t: now + t,
                    robot: robot as u32 + 1,
                    line,
                    segment,
                    q: match rs.axes.is_empty() {
                        true => states[..n].iter().map(|s| s.pos).collect(),
                        false => rs.axes.iter().map(|a| a.pos).collect(),
                    },
                    qd: match rs.axes.is_empty() {
                        true => states[..n].iter().map(|s| s.vel).collect(),
                        false => rs.axes.iter().map(|a| a.vel).collect(),
                    },
                    pose: trsf_params(&pose),
                });
            }
        }
        // the profile's end is exact: no drift from sampling
        self.robots[robot].q = m.goal;
        if let Some(rec) = self.motions.last_mut() {
            rec.end_s = now + duration;
        }
        Ok(duration)
    }

    /// The second-order servo between two trajectory samples: one step per
    /// servo period on the set points of the profile (which trajectory
    /// generation would interpolate between its samples).
    fn servo_ticks(
        &mut self,
        robot: usize,
        profile: &SyncProfile,
        now: Real,
        from: Real,
        to: Real,
    ) {
        let dt = self.config.servo_period;
        let anticipate = self.config.anticipation;
        let rs = &mut self.robots[robot];
        let n = rs.axes.len();
        let mut set = [State::default(); MAX_JOINTS];
        let ticks = ((to - from) / dt).round().max(1.0) as u64;
        let step = (to - from) / ticks as Real;
        let _ = now;
        profile.sample_into(from, &mut set[..n]);
        for k in 1..=ticks {
            for (a, s) in rs.axes.iter_mut().zip(&set[..n]) {
                a.step(s, step, anticipate);
            }
            profile.sample_into(from + k as Real * step, &mut set[..n]);
            for (a, s) in rs.axes.iter().zip(&set[..n]) {
                rs.max_tracking_error = rs.max_tracking_error.max((s.pos - a.pos).abs());
            }
        }
    }

    /// Joint position, speed, acceleration and torque limits of one sample.
    fn check_sample(&mut self, robot: usize, states: &[State], line: u32) -> Result<(), ErrorKind> {
        let _ = line;
        let rs = &mut self.robots[robot];
        let rid = robot as u32 + 1;
        let mut q = [0.0; MAX_JOINTS];
        let mut qd = [0.0; MAX_JOINTS];
        let mut qdd = [0.0; MAX_JOINTS];
        for (j, s) in states.iter().enumerate() {
            let lim = &rs.arm.chain.joints[j].limits;
            let slack = LIMIT_SLACK * (1.0 + lim.max.abs().max(lim.min.abs()).min(1e12));
            if s.pos < lim.min - slack || s.pos > lim.max + slack {
                return Err(ErrorKind::JointLimit {
                    robot: rid,
                    joint: j + 1,
                    value: s.pos,
                    min: lim.min,
                    max: lim.max,
                });
            }
            let l = rs.limits[j];
            let vr = s.vel.abs() / l.velocity;
            let ar = s.acc.abs() / l.acceleration;
            if vr > 1.0 + LIMIT_SLACK {
                return Err(ErrorKind::JointRate {
                    robot: rid,
                    joint: j + 1,
                    what: "speed",
                    value: s.vel.abs(),
                    limit: l.velocity,
                });
            }
            if ar > 1.0 + LIMIT_SLACK {
                return Err(ErrorKind::JointRate {
                    robot: rid,
                    joint: j + 1,
                    what: "acceleration",
                    value: s.acc.abs(),
                    limit: l.acceleration,
                });
            }
            rs.max_speed_ratio = rs.max_speed_ratio.max(vr);
            rs.max_acc_ratio = rs.max_acc_ratio.max(ar);
            q[j] = s.pos;
            qd[j] = s.vel;
            qdd[j] = s.acc;
        }
        let n = states.len();
        let tau = rs.arm.chain.inverse_dynamics(
            &q[..n],
            &qd[..n],
            &qdd[..n],
            &rs.arm.gravity_in_base(),
            &mut self.ws,
        );
        for (j, &t) in tau.iter().enumerate() {
            rs.peak_torque[j] = rs.peak_torque[j].max(t.abs());
        }
        rs.arm.chain.check_efforts(&tau).map_err(|e| match e {
            DynamicsError::EffortLimit {
                joint,
                effort,
                limit,
                ..
            } => {
                let k = rs
                    .arm
                    .chain
                    .joints
                    .iter()
                    .position(|j| j.name == joint)
                    .unwrap_or(0);
                ErrorKind::JointRate {
                    robot: rid,
                    joint: k + 1,
                    what: "torque",
                    value: effort.abs(),
                    limit,
                }
            }
            other => motion_err("DEPLACER", other.to_string()),
        })
    }
}

impl Host for Executive {
    fn physical(&mut self, r: &PhysicalRequest) -> Result<Real, ErrorKind> {
        match (r.statement, r.form) {
            ("FIXER", "VITESSE") | ("FIXER", "IMMEDIAT VITESSE") => self.set_speed(r),
            ("DEPLACER", _) if !self.robots.is_empty() => {
                let m = self.free_move(r)?;
                let profile = self.plan(&m, r.statement)?;
                self.execute(&m, &profile, r.line, r.now)
            }
            _ => Err(ErrorKind::NotAvailable {
                what: format!("{} {}", r.statement, r.form).trim().to_string(),
            }),
        }
    }

    fn sensor(
        &mut self,
        s: Sensor,
        args: [i64; 2],
        now: Real,
    ) -> Option<Result<SensorValue, ErrorKind>> {
        let robot = |i: i64| -> Result<&RobotState, ErrorKind> {
            if i < 1 || i as usize > self.robots.len() {
                return Err(ErrorKind::NoRobot {
                    index: i,
                    count: self.robots.len(),
                });
            }
            Ok(&self.robots[i as usize - 1])
        };
        Some(match s {
            Sensor::Robot => {
                robot(args[0]).map(|r| SensorValue::Trsf(r.arm.robot_in_station(&r.q)))
            }
            Sensor::Axe => robot(args[1]).and_then(|r| {
                let j = args[0];
                if j < 1 || j as usize > r.q.len() {
                    Err(motion_err(
                        "AXE",
                        format!("joint {j}: the robot has joints 1 to {}", r.q.len()),
                    ))
                } else {
                    Ok(SensorValue::Real(r.q[j as usize - 1]))
                }
            }),
            // moves block the background task: none is under way when it reads
            Sensor::EnDepl => robot(args[0]).map(|_| SensorValue::Bool(false)),
            Sensor::TempsDepl => robot(args[0]).map(|r| SensorValue::Real(now - r.last_start)),
            _ => return None,
        })
    }

    fn robot_pose(&self, robot: u32) -> Option<Iso3> {
        let r = self.robots.get((robot as usize).checked_sub(1)?)?;
        Some(r.arm.robot_in_station(&r.q))
    }
}
