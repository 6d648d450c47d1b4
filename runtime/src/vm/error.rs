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
    #[error("{what} is not implemented yet")]
    NotAvailable { what: String },
    #[error("{what} needs a cell and the motion executive, and this run has none")]
    NoHost { what: String },
    /// An error of the host (the motion executive): joint limits and
    /// rates, unreachable goals, path errors, errors of a motion running
    /// while the program goes on.
    #[error("{0}")]
    Host(super::host::HostError),
    #[error("ROBOT({index}): the cell has {count} robot(s)")]
    NoRobot { index: i64, count: usize },
    #[error("the run exceeded --max-time {seconds} s of executive time")]
    MaxTime { seconds: f64 },
    /// The run was asked to stop from outside ([`super::StopFlag`]; `lm
    /// run`: SIGINT, SIGTERM or SIGHUP), `code` the flag's value.
    #[error("the run was stopped")]
    Stopped { code: usize },
    /// Every background task waits for another (lm.md §9), with no robot
    /// moving and no monitor: each waiting task, its line and what it
    /// waits for (the tasks that wait for their blocks are not listed).
    #[error("deadlock: every task waits for another: {}", TaskWait::list(waits))]
    Deadlock { waits: Vec<TaskWait> },
    #[error("{stmt} names {name}, which is no running CODEBUT block around this statement")]
    NoBlock { stmt: &'static str, name: String },
    #[error("ENVOYER to block {name}, which has ended: nothing would receive the message")]
    ReceiverEnded { name: String },
    #[error("RECEVOIR from block {name}, which has ended and sent nothing more")]
    SenderEnded { name: String },
    #[error("RECEVOIR {wanted} DE {from}: {from} sent {sent}")]
    MessageType {
        from: String,
        sent: &'static str,
        wanted: &'static str,
    },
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
    #[error("corrupt code: {detail}")]
    Corrupt { detail: String },
}

/// One task of a deadlock: the CODEBUT block, where it waits and what for.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskWait {
    /// the block's label, or `block K` (K from 1) for a block with none
    pub task: String,
    /// the source file of the unit it waits in
    pub file: String,
    pub line: u32,
    pub col: u32,
    pub what: WaitFor,
}

/// What a task of a deadlock waits for (lm.md §9).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WaitFor {
    /// `RECEVOIR … DE from` on an empty queue
    Message { from: String },
    /// `ENVOYER SIGNAL A to`, not yet taken
    SignalTaken { to: String },
    /// a PAUSE whose guards read nothing that can change by itself (no
    /// sensor, state variable, TEMPS or call), every other task waiting
    Pause,
}

impl std::fmt::Display for WaitFor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WaitFor::Message { from } => write!(f, "RECEVOIR waits for a message from {from}"),
            WaitFor::SignalTaken { to } => write!(f, "ENVOYER SIGNAL waits for {to} to take it"),
            WaitFor::Pause => f.write_str("PAUSE waits for a guard that nothing can change"),
        }
    }
}

impl std::fmt::Display for TaskWait {
    /// `FILE:LINE:COL: what` (the block is named in what it waits for)
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}: {}", self.file, self.line, self.col, self.what)
    }
}

impl TaskWait {
    /// The waits one after the other, `; ` between them.
    fn list(waits: &[TaskWait]) -> String {
        let mut s = String::new();
        for (k, w) in waits.iter().enumerate() {
            if k > 0 {
                s.push_str("; ");
            }
            s.push_str(&w.to_string());
        }
        s
    }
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

impl ErrorKind {
    /// A `help:` line for the error, where the fix is obvious.
    pub fn help(&self) -> Option<String> {
        match self {
            ErrorKind::Host(e) => e.help(),
            _ => None,
        }
    }
}

pub(crate) fn corrupt(detail: &str) -> ErrorKind {
    ErrorKind::Corrupt {
        detail: detail.to_string(),
    }
}
