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

pub mod avoid;
mod cartesian;
pub mod channel;
pub mod checkpoint;
mod circle;
pub mod contacts;
mod dynamics;
pub mod error;
mod follow;
pub mod force;
mod free_move;
mod immediate;
pub mod joint_path;
pub mod manual;
pub mod modfon;
mod path_motion;
pub mod path_timing;
pub mod random;
pub mod recorder;
mod scheduler;
pub mod servo;
pub mod simul;
mod tool;
pub mod trace;
mod trajectory;
mod travel;
mod via;
pub mod vision;

use crate::cell::{Cell, Servo};
use crate::lme::motion::{Mode, Motion as MotionKind, Slot, Statement};
use crate::lme::opcode::Sensor;
use crate::math::{trsf_params, Iso3, Real};
use crate::profile::{
    AxisMove, AxisState, Limits, State, SyncError, SyncOptions, SyncProfile, Timing,
};
use crate::robot::arm::Arm;
use crate::robot::racord::{AxisError, IdealAxes};
use crate::robot::{AxisLevel, AxisSample, DynamicsWorkspace, IkConfig, JointVec, MAX_JOINTS};
use crate::vm::host::{Watch, WatchedTask};
use crate::vm::{
    ChannelData, ChannelType, ErrorKind, Host, PhysicalRequest, SensorValue, StopFlag,
};
pub use error::{JointRef, MotionError, Quantity, SampleAt};
use path_motion::{Law, PathKind};
pub use scheduler::MotionTask;
use scheduler::{Motion, Pending};
use servo::SecondOrderAxis;
pub use tool::ToolTask;
use tool::TOOL_KIND;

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
    /// the gripper's opening [mm] (0 without a gripper)
    pub opening: Real,
}

/// One motion for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionRecord {
    pub robot: u32,
    pub line: u32,
    /// `libre`, `axes`, … or `outil` for a tool action
    pub kind: &'static str,
    pub start_s: Real,
    pub planned_s: Real,
    pub end_s: Real,
    /// the line that cut it short (ARRETER, or a DEPLACER IMMEDIAT that
    /// replaced it)
    pub stopped_by: Option<u32>,
}

/// A warning of the run (the report's `warnings`).
#[derive(Clone, Debug, PartialEq)]
pub struct RunWarning {
    pub file: String,
    pub line: u32,
    pub message: String,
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
    /// the robot's motion task
    pub task: MotionTask,
    /// the robot's tool task (its gripper or actuators)
    pub tool: ToolTask,
    /// the joint speeds of its last traced motion sample [rad/s | mm/s]
    /// (a tool sample's row shows them while the robot moves; the trace
    /// itself is streamed, not kept)
    pub traced_qd: Vec<Real>,
}

impl RobotState {
    /// Joint `j` (from 0) of robot `rid` (from 1), as messages name it.
    pub fn joint_ref(&self, rid: u32, j: usize) -> JointRef {
        let joint = &self.arm.chain.joints[j];
        JointRef {
            robot: rid,
            index: j + 1,
            name: joint.name.clone(),
            prismatic: joint.kind.is_prismatic(),
        }
    }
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
    /// instructions per turn of a CODEBUT block's background task
    pub quantum: u64,
}

impl Default for ExecutiveConfig {
    fn default() -> Self {
        ExecutiveConfig {
            trajectory_period: 0.02,
            servo_period: 0.001,
            anticipation: true,
            quantum: 100,
        }
    }
}

/// The RACORD axis level the executive sends every trajectory sample to.
pub type AxisController = Box<dyn AxisLevel<Error = AxisError>>;

/// The executive's state: robots, trace, motions.
pub struct Executive {
    pub config: ExecutiveConfig,
    pub robots: Vec<RobotState>,
    /// the trace kept in memory, when `record_trace`
    pub trace: Vec<TraceRow>,
    pub motions: Vec<MotionRecord>,
    /// keep trace rows in `trace` (a bench may not want them; a long run
    /// streams them to `trace_sink` instead)
    pub record_trace: bool,
    /// where each trace row goes as it is made (`lm run --trace`, `--plot`)
    pub trace_sink: Option<Box<dyn trace::TraceSink + Send>>,
    /// a stop asked from outside the run (`lm run`'s signals): the motion
    /// tasks and the VM end the run at their next step
    pub stop: StopFlag,
    /// one RACORD axis level per robot (ideal simulated axes by default)
    pub controllers: Vec<AxisController>,
    /// warnings of the run
    pub warnings: Vec<RunWarning>,
    /// the watchdog's warnings (also in `warnings`)
    pub overruns: Vec<RunWarning>,
    /// `lm run --max-time` [s of executive time]: no motion task
    /// activation runs past it (a DUREE = 1E7 motion ends the run there);
    /// infinite by default
    pub max_time: Real,
    /// the JUSQUA watch the last DEPLACER asks of the VM
    watch: Option<Watch>,
    /// the VM waits for the robots itself (`Host::leave_waits_to_vm`): a
    /// statement hands it a watch of the robot it would wait for
    vm_waits: bool,
    /// the robot (1-based) whose running motion the last statement must
    /// wait for before it can start (`Host::busy`), when the VM waits
    busy: Option<Watch>,
    /// the collision world, what a contact does, contacts and clearances
    pub contacts: contacts::Contacts,
    /// the ESVOIE channels and their devices (`ECRIRE/LIRE … SUR VOIE`,
    /// `SIGN_…`)
    pub channels: channel::Channels,
    /// cartesian limits and VIA radii of the robots (Motion II)
    pub paths: joint_path::PathSettings,
    /// the force sensors and their noise
    pub force: force::ForceSensing,
    /// the objects' drawn uncertainty and the cameras
    pub vision: vision::Vision,
    /// what the simulator's commands set (TOUCHER, DILATATION)
    pub simulator: simul::Simulator,
    ik: IkConfig,
    ws: DynamicsWorkspace,
    /// the run's seed (the EN EVITANT planner draws from it)
    seed: u64,
    /// what each EN EVITANT planned, kept when asked (`lm plan`); `None`:
    /// nothing is kept
    pub avoid_log: Option<avoid::AvoidLog>,
    /// the operator stepping the run (MODFON: `lm run --mode`, `--keys`);
    /// `None`: the automatic mode, nobody asked
    pub modfon: Option<modfon::Modfon>,
    /// where MANUEL's jog moves come from (the cell's `[manual]` jog
    /// script; the terminal's is given by `lm run`); `None`: MANUEL is an
    /// error
    pub pendant: Option<Box<dyn manual::Pendant>>,
    /// `lm run --checkpoint` / `--resume`: where the run stops and resumes
    /// (`checkpoint::Session` counts the units of work; before the resume
    /// point the operator is not asked)
    pub checkpoint: Option<std::sync::Arc<checkpoint::Session>>,
}

/// The statement of `r` is not run by this executive yet.
pub(crate) fn not_implemented(r: &PhysicalRequest) -> MotionError {
    MotionError::NotImplemented {
        what: r.desc.to_string(),
    }
}

/// The scalar operand in `slot` (the loader has checked that every slot of
/// a descriptor is among its operands).
pub(crate) fn operand(r: &PhysicalRequest, slot: Slot) -> Result<Real, MotionError> {
    r.scalar(Some(slot))
        .ok_or_else(|| motion_err(r.statement(), "unexpected operands"))
}

pub(crate) fn motion_err(statement: &str, reason: impl Into<String>) -> MotionError {
    MotionError::Statement {
        statement: statement.to_string(),
        reason: reason.into(),
    }
}

impl Executive {
    /// The executive for the cell's robots, each at its home joints.
    pub fn for_cell(cell: &Cell) -> Executive {
        Executive::for_cell_seeded(cell, cell.executive.seed)
    }

    /// The executive of `cell` whose random draws (the objects'
    /// uncertainty, the sensors' noise) come from `seed` instead of the
    /// cell's (`lm validate`: one shared cell, a seed per run).
    pub fn for_cell_seeded(cell: &Cell, seed: u64) -> Executive {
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
                    task: MotionTask::default(),
                    tool: ToolTask::for_robot(r),
                    traced_qd: Vec::new(),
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
        let mut contacts = contacts::Contacts::for_cell(cell);
        // each object's offset, drawn once per run from the seed
        let mut vision = vision::Vision::for_cell(cell, &contacts.world, seed);
        vision.draw(&mut contacts.world);
        Executive {
            controllers,
            config: ExecutiveConfig {
                trajectory_period: cell.executive.trajectory_period,
                servo_period: cell.executive.servo_period,
                anticipation: true,
                quantum: cell.executive.quantum,
            },
            robots,
            warnings: Vec::new(),
            overruns: Vec::new(),
            max_time: Real::INFINITY,
            watch: None,
            vm_waits: false,
            busy: None,
            trace: Vec::new(),
            motions: Vec::new(),
            record_trace: true,
            trace_sink: None,
            stop: StopFlag::new(),
            paths: joint_path::PathSettings::for_cell(cell),
            contacts,
            channels: channel::Channels::for_cell(cell),
            force: force::ForceSensing::for_cell(cell, seed),
            vision,
            simulator: simul::Simulator::for_cell(cell),
            ik: IkConfig::default(),
            ws: DynamicsWorkspace::default(),
            seed,
            avoid_log: None,
            modfon: None,
            pendant: match &cell.manual.jog {
                crate::cell::Jog::Script(p) => {
                    Some(Box::new(manual::ScriptPendant::new(p.clone())) as Box<dyn manual::Pendant>)
                }
                crate::cell::Jog::Terminal | crate::cell::Jog::None => None,
            },
            checkpoint: None,
        }
    }

    /// ROBOT(1..n) in STATION now, for the VM's world model.
    /// The executive time a run that ended with an error at VM time
    /// `vm_time` reached [s]: the VM's clock, or the last sample of a
    /// motion the error cut short (a blocking DEPLACER's time is added to
    /// the VM's clock only at its end).
    pub fn time_reached(&self, vm_time: Real) -> Real {
        self.motions
            .iter()
            .map(|m| m.end_s)
            .fold(vm_time, Real::max)
    }

    pub fn robot_poses(&self) -> Vec<Iso3> {
        self.robots
            .iter()
            .map(|r| r.arm.robot_in_station(&r.q))
            .collect()
    }

    fn robot_index(&self, statement: &str, n: Real) -> Result<usize, MotionError> {
        let i = n.round();
        if i < 1.0 || i as usize > self.robots.len() || i != n {
            return Err(MotionError::NoRobot {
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
}

impl Executive {
    /// `DEPLACER`: waits for the robot's running motion unless IMMEDIAT,
    /// starts the new one, and waits for it unless SANS ATTENTE. Returns the
    /// executive time the background task was held [s].
    fn deplacer(&mut self, r: &PhysicalRequest) -> Result<Real, MotionError> {
        let mv = self.free_move(r)?;
        let robot = mv.robot;
        let mut t = r.now;
        if mv.immediate && self.must_wait_request(robot, &mut t)? {
            return Ok(0.0);
        }
        let replace = mv.immediate && self.robots[robot].task.moving();
        if !replace {
            if self.must_wait(robot) {
                return Ok(0.0);
            }
            t = self.wait_for(robot, t)?;
        }
        let goal = self.resolve(&mv, r.statement())?;
        if replace {
            self.robots[robot].task.pending = Some(Pending::Replace {
                goal,
                timing: mv.timing,
                kind: mv.kind,
                line: r.line,
            });
        } else {
            let plan = self.plan(robot, &goal, mv.timing, r.statement())?;
            let planned = plan.duration();
            self.start(robot, mv.kind, Law::Profile(plan), planned, r.line, t);
        }
        t = self.hand_over(robot, mv.watch, mv.nowait, t)?;
        Ok(t - r.now)
    }

    /// What the program does once a motion of `robot` has started at `t`:
    /// hand the VM its watch (JUSQUA, QUAND: the VM's monitors evaluate the
    /// conditions while it runs), go on at once (SANS ATTENTE), or wait for
    /// the end (the VM waits, when it asked to). Returns the time the
    /// program goes on [s].
    fn hand_over(
        &mut self,
        robot: usize,
        watch: Option<Real>,
        nowait: bool,
        t: Real,
    ) -> Result<Real, MotionError> {
        if let Some(period) = watch {
            if let Some(m) = &self.robots[robot].task.motion {
                self.contacts.watching(robot, m.record);
            }
            self.watch = Some(Watch {
                robot: robot as u32 + 1,
                period,
                task: WatchedTask::Motion,
            });
            Ok(t)
        } else if nowait {
            Ok(t)
        } else {
            self.hold(robot, t)
        }
    }

    /// Whether a statement for `robot` (0-based), still moving, goes back to
    /// the VM to wait for its running motion (`Host::busy`) rather than
    /// waiting here.
    pub(super) fn must_wait(&mut self, robot: usize) -> bool {
        if self.vm_waits && self.robots[robot].task.moving() {
            self.busy = Some(Watch {
                robot: robot as u32 + 1,
                period: self.config.trajectory_period,
                task: WatchedTask::Motion,
            });
            return true;
        }
        false
    }

    /// A new request to `robot`'s (0-based) running motion while its motion
    /// task has not taken the last one yet (one request is pending at a
    /// time, lm.md §9: the motion task takes it at its next activation):
    /// the statement waits for that activation — by the VM (`Host::busy`,
    /// returns `true`: the statement did nothing and is handed again), or
    /// here, `t` moved to the activation.
    pub(super) fn must_wait_request(
        &mut self,
        robot: usize,
        t: &mut Real,
    ) -> Result<bool, MotionError> {
        let rs = &self.robots[robot];
        if rs.task.motion.is_none() || rs.task.pending.is_none() {
            return Ok(false);
        }
        if self.vm_waits {
            self.busy = Some(Watch {
                robot: robot as u32 + 1,
                period: self.config.trajectory_period,
                task: WatchedTask::Request,
            });
            return Ok(true);
        }
        *t = self.wait_task(robot, WatchedTask::Request, *t)?;
        Ok(false)
    }

    /// The same for a tool action of `robot` (0-based) while its tool acts.
    pub(super) fn must_wait_tool(&mut self, robot: usize) -> bool {
        if self.vm_waits && self.robots[robot].tool.acting() {
            self.busy = Some(Watch {
                robot: robot as u32 + 1,
                period: self.config.trajectory_period,
                task: WatchedTask::Tool,
            });
            return true;
        }
        false
    }

    /// The program waits until `robot` (0-based) is at rest: here, or, when
    /// the VM waits itself, by a watch handed to it. Returns the time the
    /// program goes on [s].
    fn hold(&mut self, robot: usize, t: Real) -> Result<Real, MotionError> {
        if self.vm_waits {
            self.watch = Some(Watch {
                robot: robot as u32 + 1,
                period: self.config.trajectory_period,
                task: WatchedTask::Motion,
            });
            Ok(t)
        } else {
            self.wait_for(robot, t)
        }
    }

    /// `ARRETER ROBOT [n]`: the free stop of its motion; the program goes on
    /// once the robot is at rest.
    fn arreter(&mut self, r: &PhysicalRequest) -> Result<Real, MotionError> {
        let Statement::StopRobot { robot } = r.desc.kind else {
            return Err(not_implemented(r));
        };
        let robot = match robot {
            None => 0,
            Some(s) => self.robot_index(r.statement(), operand(r, s)?)?,
        };
        if self.robots.get(robot).is_none() {
            return Err(motion_err(r.statement(), "the cell has no robot"));
        }
        let mut t = r.now;
        if self.must_wait_request(robot, &mut t)? {
            return Ok(0.0);
        }
        if !self.robots[robot].task.moving() {
            return Ok(t - r.now);
        }
        self.robots[robot].task.pending = Some(Pending::Stop { line: r.line });
        Ok(self.hold(robot, t)? - r.now)
    }
}

impl Executive {
    /// Runs a physical statement (the VM's [`Host::physical`]).
    fn dispatch(&mut self, r: &PhysicalRequest) -> Result<Real, MotionError> {
        match &r.desc.kind {
            Statement::Speed { .. } => self.set_speed(r),
            Statement::Move(m) if !self.robots.is_empty() => match m {
                MotionKind::Axes { .. }
                | MotionKind::Frame {
                    mode: Mode::Free, ..
                } => self.deplacer(r),
                MotionKind::Frame {
                    mode: Mode::Cartesian,
                    ..
                } => self.path_motion(r, PathKind::Cartesian),
                MotionKind::Circle { .. } => self.path_motion(r, PathKind::Circle),
                MotionKind::Follow(_) => self.path_motion(r, PathKind::Table),
                MotionKind::Via { .. } => self.path_motion(r, PathKind::Via),
                // collision-free motions come with the collision checker
                MotionKind::Frame {
                    mode: Mode::Avoiding { .. },
                    ..
                } => self.path_motion(r, PathKind::Avoiding),
            },
            Statement::StopRobot { .. } if !self.robots.is_empty() => self.arreter(r),
            Statement::Gripper { .. } | Statement::Actuate { .. } => self.tool_action(r),
            Statement::StopTool { .. } => self.arreter_outil(r),
            Statement::Manual { .. } => self.manuel(r),
            // QUAND, CODEBUT and the messages between tasks have no
            // executive yet
            _ => Err(not_implemented(r)),
        }
    }

    /// Reads a sensor (the VM's [`Host::sensor`]).
    fn read_sensor(
        &mut self,
        s: Sensor,
        args: [i64; 2],
        now: Real,
    ) -> Option<Result<SensorValue, MotionError>> {
        // a stop condition reading the moving robot's force or contact
        // makes its tool's contacts expected (cell.md)
        if matches!(
            s,
            Sensor::Fx
                | Sensor::Fy
                | Sensor::Fz
                | Sensor::Mx
                | Sensor::My
                | Sensor::Mz
                | Sensor::Force
                | Sensor::Contact
                | Sensor::Pression
        ) {
            if let Some(r) = (args[0] as usize)
                .checked_sub(1)
                .filter(|&i| i < self.robots.len())
            {
                let record = self.robots[r].task.motion.as_ref().map(|m| m.record);
                self.contacts.sensed(r, record);
            }
        }
        // the sensors that take the world where the robot is (and the noise)
        let index = (args[0] >= 1 && args[0] as usize <= self.robots.len())
            .then(|| args[0] as usize - 1)
            .ok_or(MotionError::NoRobot {
                index: args[0],
                count: self.robots.len(),
            });
        match s {
            Sensor::Contact => {
                return Some(index.map(|i| SensorValue::Bool(self.contact_sensed(i))))
            }
            Sensor::Fx | Sensor::Fy | Sensor::Fz | Sensor::Mx | Sensor::My | Sensor::Mz => {
                let k = s as usize - Sensor::Fx as usize;
                return Some(
                    index
                        .and_then(|i| self.read_wrench(i, k))
                        .map(SensorValue::Real),
                );
            }
            Sensor::Pression => {
                return Some(index.map(|i| SensorValue::Real(self.read_pression(i))))
            }
            _ => {}
        }
        let robot = |i: i64| -> Result<&RobotState, MotionError> {
            if i < 1 || i as usize > self.robots.len() {
                return Err(MotionError::NoRobot {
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
            Sensor::VisionObj => {
                let w = &self.contacts.world;
                self.vision
                    .locate(w, args[0], args[1])
                    .map(SensorValue::Trsf)
            }
            Sensor::Vision => {
                let w = &self.contacts.world;
                self.vision.track(w, args[0], now).map(SensorValue::Trsf)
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
            Sensor::EnDepl => robot(args[0]).map(|r| SensorValue::Bool(r.task.moving())),
            Sensor::TempsDepl => robot(args[0]).map(|r| SensorValue::Real(now - r.last_start)),
            Sensor::EnAct => robot(args[0]).map(|r| SensorValue::Bool(r.tool.acting())),
            Sensor::Ecart => robot(args[0]).map(|r| SensorValue::Real(r.tool.opening)),

            _ => return None,
        })
    }
}

// The executive's errors cross into the VM as `ErrorKind::Host` (`?` converts them).
impl Host for Executive {
    fn physical(&mut self, r: &PhysicalRequest) -> Result<Real, ErrorKind> {
        Ok(self.dispatch(r)?)
    }

    fn steps_lines(&self) -> bool {
        self.modfon.is_some() || self.checkpoint.as_ref().is_some_and(|c| c.steps_lines())
    }

    fn before_work(&mut self, at: &crate::vm::host::WorkAt) -> Result<(), ErrorKind> {
        // re-simulating up to a resume point: nobody is asked yet
        if self.checkpoint.as_ref().is_some_and(|c| !c.work(at)) {
            return Ok(());
        }
        let Some(m) = self.modfon.as_mut() else {
            return Ok(());
        };
        match m.before(at) {
            Ok(modfon::Decision::Go) => Ok(()),
            Ok(modfon::Decision::Stop) => {
                if let Some(c) = &self.checkpoint {
                    c.operator_stop(at);
                }
                self.stop.raise(modfon::OPERATOR_STOP);
                Err(ErrorKind::Stopped {
                    code: modfon::OPERATOR_STOP,
                })
            }
            Err(reason) => Err(MotionError::Operator { reason }.into()),
        }
    }

    fn stop_requested(&self) -> Option<usize> {
        self.stop.raised()
    }

    fn next_event(&self) -> Real {
        self.next_wake()
    }

    fn advance(&mut self, now: Real) -> Result<(), ErrorKind> {
        Ok(self.run_tasks(now)?)
    }

    fn watch(&mut self) -> Option<Watch> {
        self.watch.take()
    }

    fn leave_waits_to_vm(&mut self) {
        self.vm_waits = true;
    }

    fn busy(&mut self) -> Option<Watch> {
        self.busy.take()
    }

    fn motion_of(&self, robot: u32) -> Option<u64> {
        let i = (robot as usize).checked_sub(1)?;
        let m = self.robots.get(i)?.task.motion.as_ref()?;
        Some(m.segment as u64)
    }

    fn monitor_period(&self) -> Real {
        self.config.trajectory_period
    }

    fn quantum(&self) -> u64 {
        self.config.quantum
    }

    fn moving(&self, robot: u32) -> bool {
        let i = (robot as usize).wrapping_sub(1);
        self.robots.get(i).is_some_and(|r| r.task.moving())
    }

    fn wait_until(&mut self, robot: u32, until: Real) -> Result<Real, ErrorKind> {
        match (robot as usize).checked_sub(1) {
            Some(i) if i < self.robots.len() => Ok(self.wait_for_until(i, until)?),
            _ => Ok(until),
        }
    }

    fn stop(&mut self, robot: u32, line: u32, now: Real) -> Result<Real, ErrorKind> {
        let Some(i) = (robot as usize)
            .checked_sub(1)
            .filter(|&i| i < self.robots.len())
        else {
            return Ok(0.0);
        };
        if !self.robots[i].task.moving() {
            return Ok(0.0);
        }
        self.robots[i].task.pending = Some(Pending::Stop { line });
        if self.vm_waits {
            return Ok(0.0);
        }
        Ok(self.wait_for(i, now)? - now)
    }

    fn watch_running(&self, watch: &Watch) -> bool {
        let i = (watch.robot as usize).wrapping_sub(1);
        self.robots.get(i).is_some_and(|r| match watch.task {
            WatchedTask::Motion => r.task.moving(),
            WatchedTask::Tool => r.tool.acting(),
            WatchedTask::Request => r.task.motion.is_some() && r.task.pending.is_some(),
        })
    }

    fn watch_wait_until(&mut self, watch: &Watch, until: Real) -> Result<Real, ErrorKind> {
        match (watch.task, (watch.robot as usize).checked_sub(1)) {
            (WatchedTask::Tool, Some(i)) if i < self.robots.len() => {
                Ok(self.wait_tool_until(i, until)?)
            }
            (WatchedTask::Request, Some(i)) if i < self.robots.len() => {
                Ok(self.wait_task_until(i, WatchedTask::Request, until)?)
            }
            (WatchedTask::Request, _) => Ok(until),
            _ => self.wait_until(watch.robot, until),
        }
    }

    fn watch_stop(&mut self, watch: &Watch, line: u32, now: Real) -> Result<Real, ErrorKind> {
        match (watch.task, (watch.robot as usize).checked_sub(1)) {
            (WatchedTask::Tool, Some(i)) if i < self.robots.len() => {
                // the fingers stay at the sample the condition held at
                self.end_tool_action(i, Some(line));
                Ok(0.0)
            }
            (WatchedTask::Tool | WatchedTask::Request, _) => Ok(0.0),
            _ => self.stop(watch.robot, line, now),
        }
    }

    fn frame_carried(&mut self, name: &str, robot: Option<u32>) {
        self.carry_named(name, robot);
    }

    fn warning(&mut self, file: &str, line: u32, message: String) {
        self.warnings.push(RunWarning {
            file: file.to_string(),
            line,
            message,
        });
    }

    fn watchdog(&mut self, file: &str, line: u32, message: String) {
        let w = RunWarning {
            file: file.to_string(),
            line,
            message,
        };
        self.overruns.push(w.clone());
        self.warnings.push(w);
    }

    fn finish(&mut self, now: Real) -> Result<Real, ErrorKind> {
        Ok(self.wait_all(now)? - now)
    }

    fn sensor(
        &mut self,
        s: Sensor,
        args: [i64; 2],
        now: Real,
    ) -> Option<Result<SensorValue, ErrorKind>> {
        self.note_input(now);
        self.read_sensor(s, args, now)
            .map(|r| r.map_err(ErrorKind::from))
    }

    fn channel_read(
        &mut self,
        channel: i64,
        want: ChannelType,
        now: Real,
    ) -> Result<ChannelData, ErrorKind> {
        self.note_input(now);
        // the force sensors' channels of lm.md §6 (a device of the cell on
        // that number serves it instead: a real sensor, say)
        if let Some((i, k)) = channel::force_channel(channel, self.robots.len())
            .filter(|_| !self.channels.knows(channel))
        {
            return Ok(self.read_force_channel(channel, i, k, want)?);
        }
        self.channels
            .read(channel, want, now)
            .map_err(|e| MotionError::Channel(e).into())
    }

    fn channel_write(
        &mut self,
        channel: i64,
        value: ChannelData,
        now: Real,
    ) -> Result<(), ErrorKind> {
        if let Some((i, k)) = channel::force_channel(channel, self.robots.len())
            .filter(|_| !self.channels.knows(channel))
        {
            let name = channel::force_channel_name(i, k);
            return Err(
                MotionError::Channel(channel::ChannelError::ReadOnly { channel, name }).into(),
            );
        }
        self.channels
            .write(channel, value, now)
            .map_err(|e| MotionError::Channel(e).into())
    }

    fn force_along(
        &mut self,
        robot: i64,
        v: crate::math::Vec3,
        frame: Iso3,
        now: Real,
    ) -> Option<Result<Real, ErrorKind>> {
        self.note_input(now);
        let Some(i) = (robot as usize)
            .checked_sub(1)
            .filter(|&i| robot >= 1 && i < self.robots.len())
        else {
            return Some(Err(MotionError::NoRobot {
                index: robot,
                count: self.robots.len(),
            }
            .into()));
        };
        // FORCE guards the motion like FX..MZ (cell.md, expected contacts)
        let record = self.robots[i].task.motion.as_ref().map(|m| m.record);
        self.contacts.sensed(i, record);
        Some(
            self.read_force_along(i, &v, &frame)
                .map_err(ErrorKind::from),
        )
    }

    fn simul(&mut self, command: &str, now: Real) -> Result<(), ErrorKind> {
        Ok(self.simul_command(command, now)?)
    }

    fn robot_pose(&self, robot: u32) -> Option<Iso3> {
        let r = self.robots.get((robot as usize).checked_sub(1)?)?;
        Some(r.arm.robot_in_station(&r.q))
    }
}
