//! The background task of the executive (thesis ch. 2 §3.3): the dispatch
//! loop over a unit's ops, the stacks, the per-type memory areas with their
//! base registers, calls and returns, and the cost model (every LM-E word
//! costs 1/`controller_ips` s of executive time). The hot dispatch loop,
//! the memory areas and loads are here; the cold operations are in
//! `machine/cold.rs`, physical statements and sensors in
//! `machine/physical.rs`, names for messages in `machine/names.rs`, LIRE in
//! `machine/input.rs`.

use super::error::{corrupt, ErrorKind, RuntimeError};
use super::files::{FilePolicy, FileSlot, InputError, Scanner};
use super::host::{Host, PhysicalRequest, SensorValue, Watch, WatchedTask, WorkAt, WorkKind};
use super::print;
use super::program::{IntOp, LoadedUnit, Op, ParamPlan, Program, Src};
use super::world::{World, WorldError, STATION};
use super::RunConfig;
use crate::lme::motion::{Motion, MotionDesc, Statement, Table};
use crate::lme::object::{area, Type};
use crate::lme::opcode::Sensor;
use crate::lme::Opcode;
use crate::math::{self, Iso3, Vec3};
use std::io::{BufRead, Write};
use std::rc::Rc;

const UNSET_B: u8 = 2;
const MAX_DEPTH: usize = 10_000;
/// Cells of all areas together (variables and array elements of every
/// activation); past it a call is refused rather than exhausting memory.
const MAX_CELLS: u64 = 1 << 25;

fn unset_r() -> f64 {
    f64::NAN
}

fn unset_v() -> Vec3 {
    Vec3::new(f64::NAN, 0.0, 0.0)
}

fn unset_t() -> Iso3 {
    math::translat(&Vec3::new(f64::NAN, 0.0, 0.0))
}

#[derive(Clone, Debug)]
struct ArrayDesc {
    base: u32,
    dims: [u32; 3],
    nd: u8,
    name: Rc<str>,
}

#[derive(Clone, Debug)]
enum StateArg {
    /// a variable, re-read at each use: its absolute slot
    Var(u32),
    Sensor(Sensor, [i64; 2]),
    /// FORCE(i, v, r): the robot, the vector and the frame's pose
    Force(i64, Vec3, Iso3),
}

#[derive(Clone, Copy, Debug)]
struct Activation {
    unit: u32,
    ret_pc: u32,
    bases: [u32; area::COUNT],
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// LM-E words executed
    pub instructions: u64,
    /// executive time at the end [s]
    pub time_s: f64,
}

pub struct Machine<'a> {
    prog: &'a Program,
    config: &'a RunConfig,
    policy: FilePolicy,
    stdin: &'a mut dyn BufRead,
    stdout: &'a mut dyn Write,
    host: &'a mut dyn Host,
    /// executive time spent in physical statements [s]
    waited: f64,
    /// `None`: unassigned (every ENTIER value, i64::MIN included, is a value)
    ints: Vec<Option<i64>>,
    reals: Vec<f64>,
    bools: Vec<u8>,
    vecs: Vec<Vec3>,
    trsfs: Vec<Iso3>,
    files: Vec<FileSlot>,
    arrays: Vec<ArrayDesc>,
    refs: Vec<u32>,
    states: Vec<StateArg>,
    world: World,
    /// index of the first global frame in the world
    g0: u32,
    s: Vec<u64>,
    vs: Vec<Vec3>,
    ts: Vec<Iso3>,
    adr: Vec<u32>,
    sts: Vec<StateArg>,
    calls: Vec<Activation>,
    line: Vec<u8>,
    out_file: Option<u32>,
    in_file: Option<u32>,
    stdin_scan: Scanner,
    last_elem: Option<(Rc<str>, [i64; 3], u8)>,
    cycles_done: Vec<((u32, u32), u64)>,
    count: u64,
    /// word count at which the background task must give the host its
    /// turn: the next host event or the `--max-time` budget, whichever is
    /// first
    limit: u64,
    /// word count of the `--max-time` budget
    max_count: u64,
    /// the monitor tasks (JUSQUA, QUAND) in the order they started
    monitors: Vec<monitor::Monitor>,
    /// a monitor is evaluating (its stacks are in the fields above)
    in_monitor: bool,
    /// the value of the condition the running monitor evaluated, and
    /// whether its QUAND fired
    outcome: Option<bool>,
    fired: bool,
    /// the stacks not in use, kept for the next evaluation's context
    spare: monitor::Context,
    /// LM-E words the monitors executed: their time is in `waited`, so that
    /// the background task's word counter (a register of the dispatch loop)
    /// is not changed under it
    monitor_words: u64,
    /// where a monitor's evaluation failed (unit, one past the op): the
    /// error is reported there, not where the background task was
    fault: Option<(u32, u32)>,
    /// the fired QUAND running its statement has to wait: it gives the
    /// processor back (`machine/monitor.rs`)
    suspend: Option<monitor::Suspend>,
    /// the running monitor's unit depth and period
    monitor_depth: usize,
    monitor_period: f64,
    /// the (unit, line) of the background task last handed to
    /// `Host::before_work` as a new line (an operator stepping the run)
    stepped: Option<(u32, u32)>,
    /// the CYCLEs' turns a stepped run hands the host (`machine/steps.rs`)
    steps: steps::Steps,
    /// the background tasks of the running CODEBUTs (none: the program's
    /// task alone) and their messages
    sched: tasks::Sched,
}

// The stack macros, one set for the dispatch loop and for `cold::slow`
// (defined before the `mod` lines so the child modules see them). Each
// takes the machine (`self` is not visible to a macro defined outside a
// method) and how an error leaves: with a loop label, `break 'label
// Err(..)` (the dispatch loop keeps its registers and has one exit); without,
// `?` / `return` (the out-of-line handler returns a `Result`).
macro_rules! tri {
    ($e:expr, $l:lifetime) => {
        match $e {
            Ok(v) => v,
            Err(k) => break $l Err(k.into()),
        }
    };
    ($e:expr) => {
        $e?
    };
}

/// Pops the operand stack (a `u64` word); the other pops name the type.
macro_rules! pop {
    ($m:ident $(, $l:lifetime)?) => {
        tri!($m.s.pop().ok_or_else(underflow) $(, $l)?)
    };
}

macro_rules! popi {
    ($($t:tt)*) => {
        pop!($($t)*) as i64
    };
}

macro_rules! popr {
    ($($t:tt)*) => {
        f64::from_bits(pop!($($t)*))
    };
}

macro_rules! popv {
    ($m:ident $(, $l:lifetime)?) => {
        tri!($m.vs.pop().ok_or_else(underflow) $(, $l)?)
    };
}

macro_rules! popt {
    ($m:ident $(, $l:lifetime)?) => {
        tri!($m.ts.pop().ok_or_else(underflow) $(, $l)?)
    };
}

macro_rules! popa {
    ($m:ident $(, $l:lifetime)?) => {
        tri!($m.adr.pop().ok_or_else(underflow) $(, $l)?)
    };
}

/// Leaves with `ErrorKind::Unassigned` for the variable `$name`.
macro_rules! unassigned {
    ($name:expr, $l:lifetime) => {
        break $l Err(ErrorKind::Unassigned { name: $name })
    };
    ($name:expr) => {
        return Err(ErrorKind::Unassigned { name: $name })
    };
}

/// Brings the machine's word counter up to `$count` and checks the time
/// and word budget once `$count` passes the next checkpoint.
/// When the running CODEBUT block's quantum is spent, the task gives up the
/// processor there (the op runs again, uncounted, at its next turn).
macro_rules! budget {
    ($m:ident, $count:expr, $l:lifetime) => {
        if $count > $m.limit {
            $m.count = $count;
            if tri!($m.checkpoint(), $l) {
                $m.sched.parking = Some(tasks::Park::again(tasks::Wait::Ready));
                break $l Ok(());
            }
        }
    };
    ($m:ident, $count:expr) => {
        if $count > $m.limit {
            $m.count = $count;
            if $m.checkpoint()? {
                $m.sched.parking = Some(tasks::Park::again(tasks::Wait::Ready));
                return Ok(Flow::Park);
            }
        }
    };
}

/// The comparison op `o` (EQ, NE, LT, LE, GT, GE of either type) on `x`
/// and `y`: one body for the integer, real and fused compare-and-branch
/// ops. Inlined, so each typed arm keeps its own compare instructions.
#[inline(always)]
fn compare<T: PartialOrd>(o: Opcode, x: T, y: T) -> bool {
    match o {
        Opcode::EqI | Opcode::EqR => x == y,
        Opcode::NeI | Opcode::NeR => x != y,
        Opcode::LtI | Opcode::LtR => x < y,
        Opcode::LeI | Opcode::LeR => x <= y,
        Opcode::GtI | Opcode::GtR => x > y,
        _ => x >= y,
    }
}

fn underflow() -> ErrorKind {
    corrupt("stack underflow")
}

/// An ENTIER operator's failure, small so the hot path moves little.
#[derive(Clone, Copy, Debug)]
enum IntFault {
    DivisionByZero,
    Overflow(&'static str),
}

impl From<IntFault> for ErrorKind {
    fn from(f: IntFault) -> ErrorKind {
        match f {
            IntFault::DivisionByZero => ErrorKind::DivisionByZero,
            IntFault::Overflow(op) => ErrorKind::Overflow { op },
        }
    }
}

#[inline(always)]
fn int_op(op: IntOp, a: i64, b: i64) -> Result<i64, IntFault> {
    let (r, name) = match op {
        IntOp::Add => (a.checked_add(b), "+"),
        IntOp::Sub => (a.checked_sub(b), "-"),
        IntOp::Mul => (a.checked_mul(b), "*"),
        IntOp::Div => {
            if b == 0 {
                return Err(IntFault::DivisionByZero);
            }
            // A 32-bit division is several times faster than a 64-bit one
            // on common processors, and gives the same quotient when both
            // operands fit (−1 excluded: i32::MIN / −1 overflows in 32 bits).
            if a as i32 as i64 == a && b as i32 as i64 == b && b != -1 {
                return Ok((a as i32 / b as i32) as i64);
            }
            (a.checked_div(b), "/")
        }
    };
    match r {
        Some(v) => Ok(v),
        None => Err(IntFault::Overflow(name)),
    }
}

fn fin(x: f64, op: &'static str) -> Result<f64, ErrorKind> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ErrorKind::NotFinite { op })
    }
}

fn fin_v(v: Vec3, op: &'static str) -> Result<Vec3, ErrorKind> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(v)
    } else {
        Err(ErrorKind::NotFinite { op })
    }
}

fn fin_t(t: Iso3, op: &'static str) -> Result<Iso3, ErrorKind> {
    let ok = t.translation.vector.iter().all(|c| c.is_finite())
        && t.rotation.coords.iter().all(|c| c.is_finite());
    if ok {
        Ok(t)
    } else {
        Err(ErrorKind::NotFinite { op })
    }
}

fn input_err(file: &str, e: InputError) -> ErrorKind {
    match e {
        InputError::End { line } => ErrorKind::EndOfFile {
            file: file.to_string(),
            line,
        },
        InputError::Bad {
            line,
            expected,
            found,
        } => ErrorKind::BadInput {
            file: file.to_string(),
            line,
            expected,
            found,
        },
    }
}

/// What the out-of-line operations tell the dispatch loop.
enum Flow {
    Next,
    Jump(u32),
    Switch {
        unit: u32,
        pc: u32,
        bases: [u32; area::COUNT],
    },
    End,
    /// the running task gives up the processor (`Sched::parking` says why)
    Park,
}

/// Whose value a load reads, for the unassigned-variable message.
#[derive(Clone, Copy)]
enum Who {
    Local(usize, u32),
    Elem,
}

/// A value read by LIRE (or sent by ENVOYER).
#[derive(Clone, Copy, Debug)]
enum Read {
    I(i64),
    R(f64),
    B(bool),
    V(Vec3),
    T(Iso3),
}

impl<'a> Machine<'a> {
    pub fn new(
        prog: &'a Program,
        config: &'a RunConfig,
        stdin: &'a mut dyn BufRead,
        stdout: &'a mut dyn Write,
        host: &'a mut dyn Host,
    ) -> Machine<'a> {
        let gs = prog.global_sizes;
        // validate_executable bounds the global sizes, so this allocation is
        // bounded too
        let mut world = World::new(&config.robots);
        let g0 = world.len();
        world.push_frames(gs[area::FRAME]);
        let mut files = Vec::new();
        let mut arrays = vec![
            ArrayDesc {
                base: 0,
                dims: [1; 3],
                nd: 1,
                name: Rc::from(""),
            };
            gs[area::ARRAY] as usize
        ];
        let mut file_slots: Vec<Option<FileSlot>> = (0..gs[area::FILE]).map(|_| None).collect();
        for g in &prog.globals {
            if !g.dims.is_empty() {
                let mut dims = [1u32; 3];
                dims[..g.dims.len()].copy_from_slice(&g.dims);
                let base = if g.ty == Type::Frame {
                    g0 + g.base
                } else {
                    g.base
                };
                arrays[g.slot as usize] = ArrayDesc {
                    base,
                    dims,
                    nd: g.dims.len() as u8,
                    name: Rc::from(g.name.as_str()),
                };
            } else if let Some(f) = &g.file {
                file_slots[g.slot as usize] = Some(FileSlot::new(f.clone()));
            }
        }
        for (i, f) in file_slots.into_iter().enumerate() {
            files.push(f.unwrap_or_else(|| {
                FileSlot::new(crate::lme::object::FileDecl {
                    name: format!("file{i}"),
                    dir: crate::lme::object::FileDir::Any,
                    path: format!("file{i}"),
                })
            }));
        }
        let limit = (config.max_time * config.controller_ips).min(u64::MAX as f64 / 2.0) as u64;
        Machine {
            prog,
            config,
            policy: config.files.clone(),
            stdin,
            stdout,
            host,
            waited: 0.0,
            ints: vec![None; gs[area::INT] as usize],
            reals: vec![unset_r(); gs[area::REAL] as usize],
            bools: vec![UNSET_B; gs[area::BOOL] as usize],
            vecs: vec![unset_v(); gs[area::VEC] as usize],
            trsfs: vec![unset_t(); gs[area::TRSF] as usize],
            files,
            arrays,
            refs: Vec::new(),
            states: Vec::new(),
            world,
            g0,
            s: Vec::with_capacity(256),
            vs: Vec::new(),
            ts: Vec::new(),
            adr: Vec::new(),
            sts: Vec::new(),
            calls: Vec::new(),
            line: Vec::new(),
            out_file: None,
            in_file: None,
            stdin_scan: Scanner::new(String::new()),
            last_elem: None,
            cycles_done: Vec::new(),
            count: 0,
            // the first poll of a stop request comes early too
            limit: limit.min(super::stop::POLL_WORDS),
            max_count: limit,
            monitors: Vec::new(),
            in_monitor: false,
            outcome: None,
            fired: false,
            spare: monitor::Context::default(),
            monitor_words: 0,
            fault: None,
            suspend: None,
            monitor_depth: 0,
            monitor_period: 0.0,
            stepped: None,
            steps: steps::Steps::default(),
            sched: tasks::Sched::default(),
        }
    }

    /// The word count at which the VM next calls the host: when its clock
    /// reaches the host's next event, or at the time budget.
    /// At most [`super::stop::POLL_WORDS`] ahead, so that a stop request is seen
    /// in a loop with no host event.
    fn event_limit(&self) -> u64 {
        let poll = self.count.saturating_add(super::stop::POLL_WORDS);
        let mut next = self.host.next_event();
        if !self.in_monitor && !self.monitors.is_empty() {
            next = next.min(self.next_monitor());
        }
        // a CODEBUT block's turn ends with its quantum
        let poll = if self.sched.on() && !self.in_monitor {
            poll.min(self.sched.quantum_end)
        } else {
            poll
        };
        if !next.is_finite() {
            return self.max_count.min(poll);
        }
        let at = ((next - self.waited) * self.config.controller_ips).ceil();
        if at <= self.count as f64 {
            return self.count;
        }
        (at.min(self.max_count as f64) as u64)
            .min(self.max_count)
            .min(poll)
    }

    /// The word counter has passed `limit`: a stop was asked, the time
    /// budget is spent, or a task of the host is due (or it is time to
    /// look for a stop again: the host then has nothing to run). Returns
    /// whether the running CODEBUT block's quantum is spent.
    #[cold]
    fn checkpoint(&mut self) -> Result<bool, ErrorKind> {
        if let Some(code) = self.host.stop_requested() {
            return Err(ErrorKind::Stopped { code });
        }
        if self.count > self.max_count {
            return Err(ErrorKind::MaxTime {
                seconds: self.config.max_time,
            });
        }
        self.sync_host()?;
        Ok(self.sched.on() && !self.in_monitor && self.count >= self.sched.quantum_end)
    }

    fn time(&self) -> f64 {
        self.count as f64 / self.config.controller_ips + self.waited
    }

    /// Hands the host the unit of work `kind` that the op before `pc` of
    /// `unit` starts (MODFON: an operator may hold the run there).
    #[cold]
    #[inline(never)]
    fn before_work(
        &mut self,
        kind: WorkKind,
        unit: u32,
        pc: u32,
        desc: Option<&crate::lme::MotionDesc>,
    ) -> Result<(), ErrorKind> {
        if kind == WorkKind::Line {
            if self.in_monitor {
                return Ok(());
            }
            if let Some((end, turn)) = self.entered_cycle(unit, pc.saturating_sub(1)) {
                // shown at the CYCLE's line (its CYCEND's)
                self.before_work(WorkKind::Cycle { turn }, unit, end + 1, None)?;
            }
        }
        let u = &self.prog.units[unit as usize];
        let (line, col) = u.position(pc.saturating_sub(1) as usize);
        if kind == WorkKind::Line {
            if self.stepped == Some((unit, line)) {
                return Ok(());
            }
            self.stepped = Some((unit, line));
        }
        let file = self
            .prog
            .sources
            .get(u.source as usize)
            .map_or("", String::as_str);
        let at = WorkAt {
            kind,
            file,
            line,
            col,
            now: self.time(),
            desc,
        };
        self.host.before_work(&at)
    }

    fn bases_now(&self) -> [u32; area::COUNT] {
        [
            self.ints.len() as u32,
            self.reals.len() as u32,
            self.bools.len() as u32,
            self.vecs.len() as u32,
            self.trsfs.len() as u32,
            self.world.len(),
            self.files.len() as u32,
            self.arrays.len() as u32,
            self.refs.len() as u32,
            self.states.len() as u32,
        ]
    }

    /// Allocates a unit's locals above the current tops; returns its bases.
    fn enter(&mut self, u: &LoadedUnit) -> Result<[u32; area::COUNT], ErrorKind> {
        let b = self.bases_now();
        let used: u64 = b.iter().map(|&n| n as u64).sum();
        let wanted: u64 = (0..area::COUNT)
            .map(|a| (u.locals[a] + u.elems[a]) as u64)
            .sum();
        if used + wanted > MAX_CELLS {
            return Err(ErrorKind::OutOfMemory {
                cells: used + wanted,
            });
        }
        let n = |a: usize| (u.locals[a] + u.elems[a]) as usize;
        self.ints.resize(b[area::INT] as usize + n(area::INT), None);
        self.reals
            .resize(b[area::REAL] as usize + n(area::REAL), unset_r());
        self.bools
            .resize(b[area::BOOL] as usize + n(area::BOOL), UNSET_B);
        self.vecs
            .resize(b[area::VEC] as usize + n(area::VEC), unset_v());
        self.trsfs
            .resize(b[area::TRSF] as usize + n(area::TRSF), unset_t());
        self.world.push_frames(n(area::FRAME) as u32);
        for f in &u.files {
            self.files.push(FileSlot::new(f.clone()));
        }
        self.refs
            .resize(b[area::REF] as usize + u.locals[area::REF] as usize, 0);
        self.states.resize(
            b[area::STATE] as usize + u.locals[area::STATE] as usize,
            StateArg::Var(0),
        );
        let n_param_arrays = u.locals[area::ARRAY] as usize - u.arrays.len();
        let mut next_elem = [0u32; area::COUNT];
        for a in 0..area::COUNT {
            next_elem[a] = b[a] + u.locals[a];
        }
        for _ in 0..n_param_arrays {
            self.arrays.push(ArrayDesc {
                base: 0,
                dims: [1; 3],
                nd: 1,
                name: Rc::from(""),
            });
        }
        for (k, d) in u.arrays.iter().enumerate() {
            let ar = area::of(d.ty);
            let mut dims = [1u32; 3];
            dims[..d.dims.len()].copy_from_slice(&d.dims);
            let name = u
                .local_name(area::ARRAY, (n_param_arrays + k) as u32)
                .unwrap_or("an array");
            self.arrays.push(ArrayDesc {
                base: next_elem[ar],
                dims,
                nd: d.dims.len() as u8,
                name: Rc::from(name),
            });
            next_elem[ar] += d.dims.iter().product::<u32>();
        }
        Ok(b)
    }

    /// Frees the locals of the activation whose bases are `b`.
    fn leave(&mut self, b: &[u32; area::COUNT]) -> Result<(), ErrorKind> {
        let mut b = *b;
        if self.sched.on() {
            self.floor_of_others(&mut b);
            b[area::FILE] = b[area::FILE].min(self.files.len() as u32);
        }
        self.ints.truncate(b[area::INT] as usize);
        self.reals.truncate(b[area::REAL] as usize);
        self.bools.truncate(b[area::BOOL] as usize);
        self.vecs.truncate(b[area::VEC] as usize);
        self.trsfs.truncate(b[area::TRSF] as usize);
        self.world.truncate(b[area::FRAME]);
        let mut first_err = Ok(());
        for mut f in self.files.drain(b[area::FILE] as usize..) {
            if let Err(e) = f.close() {
                if first_err.is_ok() {
                    first_err = Err(e);
                }
            }
        }
        self.arrays.truncate(b[area::ARRAY] as usize);
        self.refs.truncate(b[area::REF] as usize);
        self.states.truncate(b[area::STATE] as usize);
        first_err
    }

    /// Runs the PROGRAMME to its end.
    // A run's error is built once, at its end: its size costs nothing.
    #[allow(clippy::result_large_err)]
    pub fn run(mut self) -> Result<RunSummary, RuntimeError> {
        self.run_to_end()
    }

    /// Runs the PROGRAMME to its end, then reads its variables where the
    /// run left them (`lm repl`'s `:vars`, `machine/globals.rs`).
    #[allow(clippy::result_large_err)]
    pub fn run_reading_globals(
        mut self,
    ) -> (Result<RunSummary, RuntimeError>, Vec<globals::GlobalValue>) {
        let result = self.run_to_end();
        let values = self.globals();
        (result, values)
    }

    #[allow(clippy::result_large_err)]
    fn run_to_end(&mut self) -> Result<RunSummary, RuntimeError> {
        let main = self.prog.main;
        self.host.leave_waits_to_vm();
        let (result, unit, pc) = match self.enter(&self.prog.units[main as usize]) {
            // an operator stepping line by line gets the loop that looks
            // for new lines; a plain run keeps the one that does not
            Ok(bases) if self.host.steps_lines() => {
                self.steps = steps::Steps::find(self.prog);
                // a program with no CYCLE is one cycle (MODFON)
                match self.steps.any() {
                    false => match self.before_work(WorkKind::Start, main, 1, None) {
                        Ok(()) => self.exec_all::<true>(main, 0, bases),
                        Err(e) => (Err(e), main, 1),
                    },
                    true => self.exec_all::<true>(main, 0, bases),
                }
            }
            Ok(bases) => self.exec_all::<false>(main, 0, bases),
            Err(e) => (Err(e), main, 0),
        };
        let result = result.and_then(|()| {
            // the monitors of the motions left running go on with them
            self.finish_monitors()?;
            // the program's end waits for the motions it left running
            let took = self.host.finish(self.time())?;
            self.waited += took;
            self.refresh_robots();
            for f in self.files.iter_mut() {
                f.close()?;
            }
            self.stdout.flush().map_err(|e| ErrorKind::Output {
                reason: e.to_string(),
            })
        });
        match result {
            Ok(()) => Ok(RunSummary {
                instructions: self.count + self.monitor_words,
                time_s: self.time(),
            }),
            Err(kind) => {
                for f in self.files.iter_mut() {
                    let _ = f.close();
                }
                let _ = self.stdout.flush();
                let (unit, pc) = self.fault.take().unwrap_or((unit, pc));
                let u = &self.prog.units[unit as usize];
                let (mut line, mut col) = u.position(pc.saturating_sub(1) as usize);
                // a motion's error is reported at the statement that started it
                if let ErrorKind::Host(e) = &kind {
                    if let Some(at) = e.started_at().filter(|&at| at != line && at != 0) {
                        line = at;
                        col = 1;
                    }
                }
                Err(RuntimeError {
                    kind,
                    file: self
                        .prog
                        .sources
                        .get(u.source as usize)
                        .cloned()
                        .unwrap_or_default(),
                    line,
                    col,
                    unit: u.name.clone(),
                    time_s: self.time(),
                })
            }
        }
    }

    #[inline(always)]
    fn src(&self, s: Src, ib: u32) -> Option<i64> {
        match s {
            Src::G(g) => self.ints[g as usize],
            Src::L(n) => self.ints[(ib + n) as usize],
            Src::K(k) => Some(k as i64),
        }
    }

    /// The dispatch loop, from op `start_pc` of unit `start` (the program,
    /// or a monitor's block) until its task ends (the program's end, a
    /// monitor's test); returns the outcome with the unit and op index (one
    /// past the failing op) where it ended. Out of line, so that its code
    /// does not depend on what `run` does with the outcome.
    /// `LINES`: hand the host every new source line first (MODFON).
    #[inline(never)]
    fn exec<const LINES: bool>(
        &mut self,
        start: u32,
        start_pc: u32,
        start_bases: [u32; area::COUNT],
    ) -> (Result<(), ErrorKind>, u32, u32, [u32; area::COUNT]) {
        let prog = self.prog;
        let mut unit = start;
        let mut code: &[Op] = &prog.units[unit as usize].code;
        let mut pc: u32 = start_pc;
        let mut b = start_bases;
        // The word counter lives in a register; `self.count` is brought up to
        // date wherever something reads the time, and at the end.
        let mut count = self.count;
        let result: Result<(), ErrorKind> = 'run: loop {
            if LINES {
                self.count = count;
                if let Err(e) = self.before_work(WorkKind::Line, unit, pc + 1, None) {
                    // an error or a stop is reported at the line that waited
                    pc += 1;
                    break 'run Err(e);
                }
            }
            let op = &code[pc as usize];
            pc += 1;
            count += 1;
            match *op {
                Op::PushK(k) => self.s.push(k),
                Op::LdLI(n) => {
                    let Some(v) = self.ints[(b[area::INT] + n) as usize] else {
                        unassigned!(self.local_name(unit, area::INT, n), 'run);
                    };
                    self.s.push(v as u64)
                }
                Op::LdLR(n) => {
                    let v = self.reals[(b[area::REAL] + n) as usize];
                    if v.is_nan() {
                        unassigned!(self.local_name(unit, area::REAL, n), 'run);
                    }
                    self.s.push(v.to_bits())
                }
                Op::LdLB(n) => {
                    let v = self.bools[(b[area::BOOL] + n) as usize];
                    if v == UNSET_B {
                        unassigned!(self.local_name(unit, area::BOOL, n), 'run);
                    }
                    self.s.push(v as u64)
                }
                Op::LdGI(g) => {
                    let Some(v) = self.ints[g as usize] else {
                        unassigned!(self.global_name(area::INT, g), 'run);
                    };
                    self.s.push(v as u64)
                }
                Op::LdGR(g) => {
                    let v = self.reals[g as usize];
                    if v.is_nan() {
                        unassigned!(self.global_name(area::REAL, g), 'run);
                    }
                    self.s.push(v.to_bits())
                }
                Op::LdGB(g) => {
                    let v = self.bools[g as usize];
                    if v == UNSET_B {
                        unassigned!(self.global_name(area::BOOL, g), 'run);
                    }
                    self.s.push(v as u64)
                }
                Op::StLI(n) => {
                    let v = popi!(self, 'run);
                    self.ints[(b[area::INT] + n) as usize] = Some(v)
                }
                Op::StLR(n) => {
                    let v = popr!(self, 'run);
                    self.reals[(b[area::REAL] + n) as usize] = v
                }
                Op::StLB(n) => {
                    let v = pop!(self, 'run);
                    self.bools[(b[area::BOOL] + n) as usize] = (v != 0) as u8
                }
                Op::StGI(g) => {
                    let v = popi!(self, 'run);
                    self.ints[g as usize] = Some(v)
                }
                Op::StGR(g) => {
                    let v = popr!(self, 'run);
                    self.reals[g as usize] = v
                }
                Op::StGB(g) => {
                    let v = pop!(self, 'run);
                    self.bools[g as usize] = (v != 0) as u8
                }
                Op::Br(t) => {
                    budget!(self, count, 'run);
                    pc = t
                }
                Op::Brf(t) => {
                    budget!(self, count, 'run);
                    if pop!(self, 'run) == 0 {
                        pc = t
                    }
                }
                Op::Brt(t) => {
                    budget!(self, count, 'run);
                    if pop!(self, 'run) != 0 {
                        pc = t
                    }
                }
                Op::IntBin(o) => {
                    let y = popi!(self, 'run);
                    let x = popi!(self, 'run);
                    let v = tri!(int_op(o, x, y), 'run);
                    self.s.push(v as u64)
                }
                Op::PushTri(o1, x, o2, y, z) => {
                    count += 4;
                    let ib = b[area::INT];
                    let Some(a) = self.src(x, ib) else {
                        break 'run Err(self.src_name(x, unit));
                    };
                    let Some(c) = self.src(y, ib) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    let Some(d) = self.src(z, ib) else {
                        break 'run Err(self.src_name(z, unit));
                    };
                    let inner = tri!(int_op(o2, c, d), 'run);
                    let v = tri!(int_op(o1, a, inner), 'run);
                    self.s.push(v as u64)
                }
                Op::PushBin(o, x, y) => {
                    count += 2;
                    let Some(a) = self.src(x, b[area::INT]) else {
                        break 'run Err(self.src_name(x, unit));
                    };
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    let v = tri!(int_op(o, a, c), 'run);
                    self.s.push(v as u64)
                }
                Op::TopBin(o, y) => {
                    count += 1;
                    let a = popi!(self, 'run);
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    let v = tri!(int_op(o, a, c), 'run);
                    self.s.push(v as u64)
                }
                Op::BinStG(o, g) => {
                    count += 1;
                    let c = popi!(self, 'run);
                    let a = popi!(self, 'run);
                    self.ints[g as usize] = Some(tri!(int_op(o, a, c), 'run))
                }
                Op::TopBinStG(o, y, g) => {
                    count += 2;
                    let a = popi!(self, 'run);
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    self.ints[g as usize] = Some(tri!(int_op(o, a, c), 'run))
                }
                Op::SetG(o, x, y, g) => {
                    count += 3;
                    let Some(a) = self.src(x, b[area::INT]) else {
                        break 'run Err(self.src_name(x, unit));
                    };
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    self.ints[g as usize] = Some(tri!(int_op(o, a, c), 'run))
                }
                Op::SetL(o, x, y, l) => {
                    count += 3;
                    let Some(a) = self.src(x, b[area::INT]) else {
                        break 'run Err(self.src_name(x, unit));
                    };
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    self.ints[(b[area::INT] + l) as usize] = Some(tri!(int_op(o, a, c), 'run))
                }
                Op::ForI {
                    var,
                    limit,
                    step,
                    exit,
                } => {
                    count += 4;
                    budget!(self, count, 'run);
                    let ib = b[area::INT];
                    let Some(v) = self.src(var, ib) else {
                        break 'run Err(self.src_name(var, unit));
                    };
                    let Some(l) = self.src(limit, ib) else {
                        break 'run Err(self.src_name(limit, unit));
                    };
                    let Some(s) = self.src(step, ib) else {
                        break 'run Err(self.src_name(step, unit));
                    };
                    let go = if s > 0 {
                        v <= l
                    } else if s < 0 {
                        v >= l
                    } else {
                        break 'run Err(ErrorKind::ZeroStep);
                    };
                    if !go {
                        pc = exit
                    }
                }
                Op::NextI { var, step, top } => {
                    count += 4;
                    budget!(self, count, 'run);
                    let ib = b[area::INT];
                    let Some(v) = self.src(var, ib) else {
                        break 'run Err(self.src_name(var, unit));
                    };
                    let Some(s) = self.src(step, ib) else {
                        break 'run Err(self.src_name(step, unit));
                    };
                    // A step past i64's range is past any limit: the loop
                    // ends with the variable at its last value (a POUR up to
                    // 2⁶³−1 ends, it does not overflow).
                    let Some(n) = v.checked_add(s) else {
                        match code.get(top as usize) {
                            Some(&Op::ForI { exit, .. }) => pc = exit,
                            _ => break 'run Err(ErrorKind::Overflow { op: "+" }),
                        }
                        continue;
                    };
                    match var {
                        Src::G(g) => self.ints[g as usize] = Some(n),
                        Src::L(l) => self.ints[(ib + l) as usize] = Some(n),
                        Src::K(_) => {}
                    }
                    pc = top
                }
                Op::ForNext {
                    var,
                    limit,
                    step,
                    body,
                } => {
                    count += 9;
                    budget!(self, count, 'run);
                    let ib = b[area::INT];
                    let Some(v) = self.src(var, ib) else {
                        break 'run Err(self.src_name(var, unit));
                    };
                    let Some(s) = self.src(step, ib) else {
                        break 'run Err(self.src_name(step, unit));
                    };
                    // past i64's range is past the limit: the loop ends
                    let Some(n) = v.checked_add(s) else {
                        continue;
                    };
                    match var {
                        Src::G(g) => self.ints[g as usize] = Some(n),
                        Src::L(l) => self.ints[(ib + l) as usize] = Some(n),
                        Src::K(_) => {}
                    }
                    let Some(l) = self.src(limit, ib) else {
                        break 'run Err(self.src_name(limit, unit));
                    };
                    let go = if s > 0 { n <= l } else { n >= l };
                    if go {
                        pc = body
                    }
                }
                Op::CmpBrf(c, x, y, t) => {
                    count += 3;
                    budget!(self, count, 'run);
                    let Some(a) = self.src(x, b[area::INT]) else {
                        break 'run Err(self.src_name(x, unit));
                    };
                    let Some(d) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    if !compare(c, a, d) {
                        pc = t
                    }
                }
                Op::Plain(o @ (Opcode::AddR | Opcode::SubR | Opcode::MulR | Opcode::DivR)) => {
                    let y = popr!(self, 'run);
                    let x = popr!(self, 'run);
                    let (v, name) = match o {
                        Opcode::AddR => (x + y, "+"),
                        Opcode::SubR => (x - y, "-"),
                        Opcode::MulR => (x * y, "*"),
                        _ => {
                            if y == 0.0 {
                                break 'run Err(ErrorKind::DivisionByZero);
                            }
                            (x / y, "/")
                        }
                    };
                    if !v.is_finite() {
                        break 'run Err(ErrorKind::NotFinite { op: name });
                    }
                    self.s.push(v.to_bits())
                }
                Op::Plain(Opcode::I2R) => {
                    let x = popi!(self, 'run);
                    self.s.push((x as f64).to_bits())
                }
                Op::Plain(
                    o @ (Opcode::EqI
                    | Opcode::NeI
                    | Opcode::LtI
                    | Opcode::LeI
                    | Opcode::GtI
                    | Opcode::GeI),
                ) => {
                    let y = popi!(self, 'run);
                    let x = popi!(self, 'run);
                    self.s.push(compare(o, x, y) as u64)
                }
                Op::Plain(
                    o @ (Opcode::EqR
                    | Opcode::NeR
                    | Opcode::LtR
                    | Opcode::LeR
                    | Opcode::GtR
                    | Opcode::GeR),
                ) => {
                    let y = popr!(self, 'run);
                    let x = popr!(self, 'run);
                    self.s.push(compare(o, x, y) as u64)
                }
                // Everything else runs out of line, so the hot arms above keep
                // their registers.
                other => match self.slow(other, unit, pc, &b, count) {
                    Ok(Flow::Next) => {}
                    Ok(Flow::Jump(t)) => pc = t,
                    Ok(Flow::Switch {
                        unit: u,
                        pc: p,
                        bases,
                    }) => {
                        unit = u;
                        code = &prog.units[unit as usize].code;
                        pc = p;
                        b = bases;
                    }
                    Ok(Flow::End | Flow::Park) => break 'run Ok(()),
                    Err(e) => break 'run Err(e),
                },
            }
        };
        self.count = count;
        (result, unit, pc, b)
    }

    /// Pushes the value at absolute slot `at` of type `ty`.
    fn load(
        &mut self,
        ty: Type,
        at: u32,
        b: &[u32; area::COUNT],
        unit: u32,
        who: Who,
    ) -> Result<(), ErrorKind> {
        let i = at as usize;
        let bad = || corrupt("address outside memory");
        let name = match who {
            Who::Local(ar, n) => self.local_name(unit, ar, n),
            Who::Elem => self.elem_name(),
        };
        let unassigned = || ErrorKind::Unassigned { name: name.clone() };
        match ty {
            Type::Int => {
                let Some(v) = *self.ints.get(i).ok_or_else(bad)? else {
                    return Err(unassigned());
                };
                self.s.push(v as u64)
            }
            Type::Real => {
                let v = *self.reals.get(i).ok_or_else(bad)?;
                if v.is_nan() {
                    return Err(unassigned());
                }
                self.s.push(v.to_bits())
            }
            Type::Bool => {
                let v = *self.bools.get(i).ok_or_else(bad)?;
                if v == UNSET_B {
                    return Err(unassigned());
                }
                self.s.push(v as u64)
            }
            Type::Vec => {
                let v = *self.vecs.get(i).ok_or_else(bad)?;
                if v.x.is_nan() {
                    return Err(unassigned());
                }
                self.vs.push(v)
            }
            Type::Trsf => {
                let v = *self.trsfs.get(i).ok_or_else(bad)?;
                if v.translation.x.is_nan() {
                    return Err(unassigned());
                }
                self.ts.push(v)
            }
            Type::Frame => {
                if i >= self.world.len() as usize {
                    return Err(bad());
                }
                match self.world.pose(at) {
                    Ok(p) => self.ts.push(p),
                    Err(e) => return Err(self.world_err(unit, b, at, e)),
                }
            }
            Type::File => return Err(corrupt("a file read as a value")),
        }
        Ok(())
    }
}

// The machine's other parts, each an `impl Machine` of its own; declared
// here, after the macros above, which they use.
mod channel;
mod cold;
pub mod globals;
mod input;
mod monitor;
mod names;
mod physical;
mod steps;
mod tasks;
