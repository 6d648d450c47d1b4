//! Runtime errors of the executive: what went wrong, as data, and where
//! (the source position of the LM-E instruction, through the line table).

/// What went wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ErrorKind {
    #[error("division by zero")]
    DivisionByZero,
    #[error("{op} gives a result that is not a finite number")]
    NotFinite { op: &'static str },
    #[error("integer overflow in {op}")]
    Overflow { op: &'static str },
    #[error("index {index} of {array} is outside its bounds 1..{bound}")]
    IndexOutOfBounds {
        array: String,
        index: i64,
        bound: u32,
    },
    #[error("{array} has {dims} dimension(s) but is indexed with {given}")]
    IndexCount { array: String, given: u8, dims: u8 },
    #[error("{name} is read before it is given a value")]
    Unassigned { name: String },
    #[error("LIRE past the end of {file} (line {line})")]
    EndOfFile { file: String, line: u32 },
    #[error("LIRE from {file}, line {line}: expected {expected}, found {found:?}")]
    BadInput {
        file: String,
        line: u32,
        expected: &'static str,
        found: String,
    },
    #[error("{frame} is in the solid of ROBOT({robot}): that solid moves only by DEPLACER")]
    MoveStateSolid { frame: String, robot: u32 },
    #[error("{frame} is fixed to STATION, which never moves")]
    MoveStation { frame: String },
    #[error("LIER would put {a} and {b} in one solid")]
    TwoStateFrames { a: String, b: String },
    #[error("file path {path:?} is outside the program's folder and the --files folder (lm run --allow-any-path allows it)")]
    ForbiddenPath { path: String },
    #[error("input file {path} not found")]
    MissingInput { path: String },
    #[error("{path}: {reason}")]
    FileIo { path: String, reason: String },
    #[error("{file} is declared {dir}: it cannot be {action}")]
    FileDirection {
        file: String,
        dir: &'static str,
        action: &'static str,
    },
    #[error("{what} is not available in this build (the motion executive and the cell are not part of it yet)")]
    NotAvailable { what: String },
    /// An unexpected contact between two simulated solids (the robot's
    /// first), beginning at executive time `t` [s].
    #[error("collision of {a} with {b} at t = {t:.4} s")]
    Collision { a: String, b: String, t: f64 },
    #[error("{statement}: {reason}")]
    Motion { statement: String, reason: String },
    #[error("joint {joint} of robot {robot}: position {value:.6} outside [{min:.6}, {max:.6}]")]
    JointLimit {
        robot: u32,
        joint: usize,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("joint {joint} of robot {robot}: {what} {value:.6} above its limit {limit:.6}")]
    JointRate {
        robot: u32,
        joint: usize,
        what: &'static str,
        value: f64,
        limit: f64,
    },
    #[error("AVEC DUREE {requested} s is too short: the shortest possible is {shortest:.6} s")]
    DurationTooShort { requested: f64, shortest: f64 },
    #[error("ROBOT({index}): the cell has {count} robot(s)")]
    NoRobot { index: i64, count: usize },
    #[error("the run exceeded --max-time {seconds} s of executive time")]
    MaxTime { seconds: f64 },
    #[error("POUR with PAS 0 would never end")]
    ZeroStep,
    #[error("{op} of a zero vector")]
    ZeroVector { op: &'static str },
    #[error("FONCTION {name} ended without RETOUR")]
    NoReturn { name: String },
    #[error("calls nested deeper than {depth}")]
    StackOverflow { depth: usize },
    #[error("out of memory: the variables would need {cells} cells")]
    OutOfMemory { cells: u64 },
    #[error("writing the output: {reason}")]
    Output { reason: String },
    /// An error of a motion task, which names the statement that started
    /// the motion (not the one the program had reached).
    #[error("{error}")]
    InMotion { line: u32, error: Box<ErrorKind> },
    #[error("corrupt code: {detail}")]
    Corrupt { detail: String },
    #[error("sample {sample} (t = {t:.3} s): joint {joint} of robot {robot}: position {value:.6} outside [{min:.6}, {max:.6}]")]
    PathJointLimit {
        robot: u32,
        sample: usize,
        t: f64,
        joint: usize,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("sample {sample} (t = {t:.3} s): joint {joint} of robot {robot}: {what} {value:.6} above its limit {limit:.6}")]
    PathJointRate {
        robot: u32,
        sample: usize,
        t: f64,
        joint: usize,
        what: &'static str,
        value: f64,
        limit: f64,
    },
    #[error("sample {sample} (t = {t:.3} s): cartesian {what} of robot {robot} {value:.6} above its limit {limit:.6}")]
    CartesianLimit {
        robot: u32,
        sample: usize,
        t: f64,
        what: &'static str,
        value: f64,
        limit: f64,
    },
    #[error("sample {sample} (t = {t:.3} s): robot {robot} cannot follow the path: {reason}")]
    PathUnreachable {
        robot: u32,
        sample: usize,
        t: f64,
        reason: String,
    },
    #[error(
        "sample {sample} (t = {t:.3} s): robot {robot} at a singularity (measure {measure:.3e})"
    )]
    Singular {
        robot: u32,
        sample: usize,
        t: f64,
        measure: f64,
    },
    #[error("{path}:{line}: {reason}")]
    Table {
        path: String,
        line: usize,
        reason: String,
    },
}

/// A runtime error at a source position.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}:{col}: error: {kind}")]
pub struct RuntimeError {
    pub kind: ErrorKind,
    /// source file of the unit that was running
    pub file: String,
    /// 0 when the instruction has no line-table entry
    pub line: u32,
    pub col: u32,
    pub unit: String,
    /// executive time at the error [s]
    pub time_s: f64,
}

pub(crate) fn corrupt(detail: &str) -> ErrorKind {
    ErrorKind::Corrupt {
        detail: detail.to_string(),
    }
}
