//! The executive's errors: what went wrong in a motion, as data (the
//! robot, the joint by index and URDF name, the value, the limit and their
//! unit), carried to the VM through the host boundary
//! ([`crate::vm::HostError`]).

use crate::math::Real;
use crate::vm::host::{HostError, HostFailure};
use crate::vm::ErrorKind;
use std::fmt;

/// A joint as messages name it: `joint 2 'shoulder' of robot 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct JointRef {
    /// 1-based
    pub robot: u32,
    /// 1-based, in the chain's order
    pub index: usize,
    /// the URDF joint's name
    pub name: String,
    /// a prismatic joint (mm), else revolute (rad)
    pub prismatic: bool,
}

impl JointRef {
    /// The unit of the joint's `quantity`.
    pub fn unit(&self, quantity: Quantity) -> &'static str {
        match (quantity, self.prismatic) {
            (Quantity::Position, false) => "rad",
            (Quantity::Position, true) => "mm",
            (Quantity::Speed, false) => "rad/s",
            (Quantity::Speed, true) => "mm/s",
            (Quantity::Acceleration, false) => "rad/s²",
            (Quantity::Acceleration, true) => "mm/s²",
            (Quantity::Torque, false) => "N·mm",
            (Quantity::Torque, true) => "N",
        }
    }
}

impl fmt::Display for JointRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "joint {} '{}' of robot {}",
            self.index, self.name, self.robot
        )
    }
}

/// What a joint rate limit bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Position,
    Speed,
    Acceleration,
    Torque,
}

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Quantity::Position => "position",
            Quantity::Speed => "speed",
            Quantity::Acceleration => "acceleration",
            Quantity::Torque => "torque",
        })
    }
}

/// `sample 12 (t = 0.240 s): ` before an error found on a planned path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleAt {
    /// from 1
    pub sample: usize,
    /// [s] from the motion's start
    pub t: Real,
}

impl fmt::Display for SampleAt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "sample {} (t = {:.3} s)", self.sample, self.t)
    }
}

/// An error of a motion or of a physical statement.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    #[error("{what} is not implemented yet")]
    NotImplemented { what: String },
    /// an ESVOIE channel could not be read or written
    #[error(transparent)]
    Channel(#[from] super::channel::ChannelError),
    /// MANUEL in a cell with no `[manual] jog` (and no pendant given)
    #[error("MANUEL: the cell has no manual pendant to hand control to")]
    NoPendant,
    /// the operator's keys failed (a key script that ended while the run
    /// waited, an unreadable terminal)
    #[error("{reason}")]
    Operator { reason: String },
    /// what the statement asks cannot be done, and why
    #[error("{statement}: {reason}")]
    Statement { statement: String, reason: String },
    #[error("ROBOT({index}): the cell has {count} robot(s)")]
    NoRobot { index: i64, count: usize },
    #[error("{statement}: the goal of robot {robot} is out of reach: {reason}")]
    OutOfReach {
        statement: String,
        robot: u32,
        reason: String,
    },
    #[error("{joint}: {value:.3} {unit} outside [{min:.3}, {max:.3}] {unit}", unit = joint.unit(Quantity::Position))]
    JointLimit {
        joint: JointRef,
        value: Real,
        min: Real,
        max: Real,
    },
    #[error("{joint}: {what} {value:.3} {unit} above its limit {limit:.3} {unit}", unit = joint.unit(*what))]
    JointRate {
        joint: JointRef,
        what: Quantity,
        value: Real,
        limit: Real,
    },
    #[error("AVEC DUREE {requested} s is too short: the shortest possible is {shortest:.6} s")]
    DurationTooShort { requested: Real, shortest: Real },
    #[error("{at}: {joint}: {value:.3} {unit} outside [{min:.3}, {max:.3}] {unit}", unit = joint.unit(Quantity::Position))]
    PathJointLimit {
        at: SampleAt,
        joint: JointRef,
        value: Real,
        min: Real,
        max: Real,
    },
    #[error("{at}: {joint}: {what} {value:.3} {unit} above its limit {limit:.3} {unit}", unit = joint.unit(*what))]
    PathJointRate {
        at: SampleAt,
        joint: JointRef,
        what: Quantity,
        value: Real,
        limit: Real,
    },
    /// `unit` is the limit's, e.g. `mm/s`
    #[error("{at}: cartesian {what} of robot {robot} {value:.3} {unit} above its limit {limit:.3} {unit}")]
    CartesianLimit {
        at: SampleAt,
        robot: u32,
        what: &'static str,
        value: Real,
        limit: Real,
        unit: &'static str,
    },
    #[error("{at}: robot {robot} cannot follow the path: {reason}")]
    PathUnreachable {
        at: SampleAt,
        robot: u32,
        reason: String,
    },
    #[error("{at}: the path of robot {robot} leaves its workspace ({joint} would jump by {jump:.3} {unit} in one sample)", unit = joint.unit(Quantity::Position))]
    LeavesWorkspace {
        at: SampleAt,
        robot: u32,
        joint: JointRef,
        jump: Real,
    },
    #[error("{at}: robot {robot} at a singularity (measure {measure:.3e})")]
    Singular {
        at: SampleAt,
        robot: u32,
        measure: Real,
    },
    /// a path entered moving (an IMMEDIAT change, a stop along the path)
    /// that no timing within the limits can follow from the current speed
    #[error("the path cannot be followed within the limits from the current speed")]
    NoTiming,
    #[error("{path}:{line}: {reason}")]
    Table {
        path: String,
        line: usize,
        reason: String,
    },
    #[error("{path}: {reason}")]
    FileIo { path: String, reason: String },
    /// An error of a motion task, reported at the DEPLACER that started the
    /// motion (not at the statement the program had reached).
    #[error("{error}")]
    InMotion { line: u32, error: Box<MotionError> },
    /// An unexpected contact between two simulated solids (the robot's
    /// first), beginning at executive time `t` [s].
    #[error("collision of {a} with {b} at t = {t:.4} s")]
    Collision { a: String, b: String, t: Real },
    /// An expected contact (the tool during a motion whose stop condition
    /// reads force or contact) deeper than the cell's `max_penetration`,
    /// from executive time `t` [s]; depth and limit [mm].
    #[error("the tool's contact of {a} with {b} is {depth:.3} mm deep at t = {t:.4} s, beyond max_penetration = {limit} mm")]
    Penetration {
        a: String,
        b: String,
        t: Real,
        depth: Real,
        limit: Real,
    },
    /// `--max-time` reached while a motion runs
    #[error("the run exceeded --max-time {seconds} s of executive time")]
    MaxTime { seconds: Real },
    /// a stop asked from outside the run (`crate::vm::StopFlag`, its code)
    #[error("the run was stopped")]
    Stopped { code: usize },
}

impl MotionError {
    /// The path sample the error was found at, if it was found on a
    /// planned path.
    pub fn at(&self) -> Option<SampleAt> {
        match self {
            MotionError::PathJointLimit { at, .. }
            | MotionError::PathJointRate { at, .. }
            | MotionError::CartesianLimit { at, .. }
            | MotionError::PathUnreachable { at, .. }
            | MotionError::LeavesWorkspace { at, .. }
            | MotionError::Singular { at, .. } => Some(*at),
            _ => None,
        }
    }
}

impl HostFailure for MotionError {
    fn started_at(&self) -> Option<u32> {
        match self {
            MotionError::InMotion { line, error } => error.started_at().or(Some(*line)),
            _ => None,
        }
    }

    fn help(&self) -> Option<String> {
        let rate = |what: &Quantity| {
            match what {
            Quantity::Speed | Quantity::Torque => Some(
                "lower the speed coefficient (FIXER VITESSE A c, or AVEC VITESSE = c with c < 1)"
                    .to_string(),
            ),
            Quantity::Acceleration => Some(
                "lower the speed coefficient (FIXER VITESSE A c), or raise `joint_acceleration` in the cell"
                    .to_string(),
            ),
            Quantity::Position => None,
        }
        };
        match self {
            MotionError::InMotion { error, .. } => error.help(),
            MotionError::JointRate { what, .. } | MotionError::PathJointRate { what, .. } => {
                rate(what)
            }
            MotionError::CartesianLimit { .. } => Some(
                "lower the speed coefficient, or raise the robot's cartesian limits in the cell"
                    .to_string(),
            ),
            MotionError::NoPendant => Some(
                "give the cell a `[manual]` section: jog = \"jog.txt\" (a jog script ending with RENDRE) or jog = \"terminal\"".to_string(),
            ),
            MotionError::DurationTooShort { shortest, .. } => Some(format!(
                "give AVEC DUREE at least {shortest:.3} s, or leave it out for the fastest motion"
            )),
            _ => None,
        }
    }
}

impl From<MotionError> for ErrorKind {
    fn from(e: MotionError) -> ErrorKind {
        ErrorKind::Host(HostError::new(e))
    }
}
