//! The background task of the executive (thesis ch. 2 §3.3): the dispatch
//! loop over a unit's ops, the stacks, the per-type memory areas with their
//! base registers, calls and returns, and the cost model (every LM-E word
//! costs 1/`controller_ips` s of executive time).

use super::error::{corrupt, ErrorKind, RuntimeError};
use super::files::{FilePolicy, FileSlot, InputError, Scanner};
use super::host::{Host, PhysicalRequest, SensorValue, Watch};
use super::print;
use super::program::{IntOp, LoadedUnit, Op, ParamPlan, Program, Src};
use super::world::{World, WorldError, STATION};
use super::RunConfig;
use crate::lme::object::{area, Type};
use crate::lme::opcode::Sensor;
use crate::lme::Opcode;
use crate::math::{self, Iso3, Vec3};
use std::io::{BufRead, Write};
use std::rc::Rc;

/// The ENTIER that marks an unassigned variable (so ENTIER values range
/// over ±(2⁶³−1); a result equal to it is an overflow).
pub const UNSET_I: i64 = i64::MIN;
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
    ints: Vec<i64>,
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
    /// the stop condition being monitored (JUSQUA of a running motion)
    watching: Option<Watching>,
}

/// A motion's stop condition under evaluation (thesis ch. 2 §3.4): the VM
/// runs the condition's block every period while the robot moves, and goes
/// on after the statement once the condition is true (and the robot braked)
/// or the motion has ended.
#[derive(Clone, Copy, Debug)]
struct Watching {
    watch: Watch,
    /// when the next evaluation is due [s]
    next: f64,
    /// op index of the condition's block, and of the op after the statement
    block: u32,
    resume: u32,
    line: u32,
    /// the statement's unit
    unit: u32,
    /// the watchdog has already warned
    late: bool,
}

macro_rules! tri {
    ($e:expr, $l:lifetime) => {
        match $e {
            Ok(v) => v,
            Err(k) => break $l Err(k.into()),
        }
    };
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
        Some(v) if v != UNSET_I => Ok(v),
        _ => Err(IntFault::Overflow(name)),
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
}

/// Whose value a load reads, for the unassigned-variable message.
#[derive(Clone, Copy)]
enum Who {
    Local(usize, u32),
    Elem,
}

/// A value read by LIRE.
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
            ints: vec![UNSET_I; gs[area::INT] as usize],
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
            limit,
            max_count: limit,
            watching: None,
        }
    }

    /// The word count at which the VM next calls the host: when its clock
    /// reaches the host's next event, or at the time budget.
    fn event_limit(&self) -> u64 {
        let next = self.host.next_event();
        if !next.is_finite() {
            return self.max_count;
        }
        let at = ((next - self.waited) * self.config.controller_ips).ceil();
        if at <= self.count as f64 {
            return self.count;
        }
        (at.min(self.max_count as f64) as u64).min(self.max_count)
    }

    /// Gives the host's tasks their turn up to the background task's clock
    /// and brings the robots' state frames up to date.
    fn sync_host(&mut self) -> Result<(), ErrorKind> {
        self.host.advance(self.time())?;
        self.refresh_robots();
        self.limit = self.event_limit();
        Ok(())
    }

    fn refresh_robots(&mut self) {
        for r in 1..=self.config.robots.len() as u32 {
            if let Some(p) = self.host.robot_pose(r) {
                self.world.move_robot(r, p);
            }
        }
    }

    /// The word counter has passed `limit`: the time budget is spent, or
    /// a task of the host is due.
    #[cold]
    fn checkpoint(&mut self) -> Result<(), ErrorKind> {
        if self.count > self.max_count {
            return Err(ErrorKind::MaxTime {
                seconds: self.config.max_time,
            });
        }
        self.sync_host()
    }

    fn time(&self) -> f64 {
        self.count as f64 / self.config.controller_ips + self.waited
    }

    /// The table file a `SUIVANT` form names (`SUIVANT "path"` or the
    /// FICHIER variable of `SUIVANT f`), resolved by the file policy; `None`
    /// for any other form.
    fn table_path(&self, form: &str) -> Result<Option<std::path::PathBuf>, ErrorKind> {
        let Some((_, rest)) = form.split_once("SUIVANT ") else {
            return Ok(None);
        };
        if rest.starts_with("CERCLE") {
            return Ok(None);
        }
        let path = match rest.strip_prefix('"') {
            Some(quoted) => quoted.split('"').next().unwrap_or("").to_string(),
            None => {
                let name = rest.split_whitespace().next().unwrap_or("");
                match self
                    .files
                    .iter()
                    .rev()
                    .find(|f| f.decl.name.eq_ignore_ascii_case(name))
                {
                    Some(f) => f.decl.path.clone(),
                    None => name.to_ascii_lowercase(),
                }
            }
        };
        self.policy.resolve(&path).map(Some)
    }

    /// Pops a physical statement's operands, hands it to the host, and
    /// brings the robots' state frames up to date.
    fn physical(&mut self, unit: u32, pc: u32, d: u32) -> Result<Option<u32>, ErrorKind> {
        // the motions already under way have reached now: the operands'
        // frames are read where the robots are
        self.sync_host()?;
        let u = &self.prog.units[unit as usize];
        let m = &u.motions[d as usize];
        let [ns, nv, nt, na] = m.pops.map(|n| n as usize);
        let take = |len: usize, n: usize| len.checked_sub(n).ok_or_else(underflow);
        let s0 = take(self.s.len(), ns)?;
        let v0 = take(self.vs.len(), nv)?;
        let t0 = take(self.ts.len(), nt)?;
        let a0 = take(self.adr.len(), na)?;
        let scalars: Vec<f64> = self.s[s0..].iter().map(|&b| f64::from_bits(b)).collect();
        let n = self.world.len();
        let mut frames = Vec::with_capacity(na);
        let mut frame_poses = Vec::with_capacity(na);
        for &a in &self.adr[a0..] {
            if a >= n {
                return Err(corrupt("address outside memory"));
            }
            frames.push(self.world.robot_of(a));
            frame_poses.push(self.world.pose(a).ok());
        }
        let (line, _) = u.position(pc.saturating_sub(1) as usize);
        let table = self.table_path(&m.form)?;
        let request = PhysicalRequest {
            statement: &m.statement,
            form: &m.form,
            scalars: &scalars,
            vectors: &self.vs[v0..],
            transforms: &self.ts[t0..],
            frames: &frames,
            frame_poses: &frame_poses,
            table,
            line,
            now: self.time(),
        };
        let took = self.host.physical(&request)?;
        self.s.truncate(s0);
        self.vs.truncate(v0);
        self.ts.truncate(t0);
        self.adr.truncate(a0);
        self.waited += took;
        self.refresh_robots();
        self.limit = self.event_limit();
        if self.time() > self.config.max_time {
            return Err(ErrorKind::MaxTime {
                seconds: self.config.max_time,
            });
        }
        let Some(watch) = self.host.watch() else {
            return Ok(None);
        };
        // the JUSQUA block among the statement's condition blocks, which
        // come in the order of their options
        let u = &self.prog.units[unit as usize];
        let m = &u.motions[d as usize];
        let k = m
            .form
            .split_whitespace()
            .filter(|w| matches!(*w, "JUSQUA" | "QUAND"))
            .position(|w| w == "JUSQUA");
        let block = k
            .and_then(|k| u.blocks.get(d as usize)?.get(k).copied())
            .ok_or_else(|| corrupt("a JUSQUA without its condition block"))?;
        self.watching = Some(Watching {
            watch,
            next: self.time(),
            block,
            resume: pc,
            line,
            unit,
            late: false,
        });
        Ok(Some(block))
    }

    /// The end of a stop condition's evaluation (STOPTEST) with its value:
    /// brakes the robot when true; otherwise lets the motion run to the
    /// next evaluation. Returns where the background task goes on: the
    /// block again, or the op after the statement.
    fn stop_test(&mut self, value: bool) -> Result<u32, ErrorKind> {
        let Some(mut w) = self.watching.take() else {
            return Err(corrupt("STOPTEST outside a stop condition"));
        };
        let now = self.time();
        let robot = w.watch.robot;
        if value {
            let took = self.host.stop(robot, w.line, now)?;
            self.waited += took;
            self.refresh_robots();
            self.limit = self.event_limit();
            return Ok(w.resume);
        }
        w.next += w.watch.period;
        if now > w.next {
            // the watchdog (thesis ch. 2 §3.5)
            if !w.late {
                let source = self.prog.units[w.unit as usize].source as usize;
                let file = self.prog.sources.get(source).cloned().unwrap_or_default();
                self.host.warning(
                    &file,
                    w.line,
                    format!(
                        "the stop condition is evaluated every {:.6} s, not every {:.6} s: one evaluation takes longer",
                        now - (w.next - w.watch.period),
                        w.watch.period
                    ),
                );
                w.late = true;
            }
            w.next = now;
        }
        let reached = self.host.wait_until(robot, w.next)?;
        if reached > now {
            self.waited += reached - now;
        }
        self.refresh_robots();
        self.limit = self.event_limit();
        if self.time() > self.config.max_time {
            return Err(ErrorKind::MaxTime {
                seconds: self.config.max_time,
            });
        }
        if !self.host.moving(robot) {
            return Ok(w.resume);
        }
        let block = w.block;
        self.watching = Some(w);
        Ok(block)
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
        self.ints
            .resize(b[area::INT] as usize + n(area::INT), UNSET_I);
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

    fn global_name(&self, ar: usize, slot: u32) -> String {
        self.prog
            .globals
            .iter()
            .find(|g| g.dims.is_empty() && area::of(g.ty) == ar && g.slot == slot)
            .map(|g| g.name.clone())
            .unwrap_or_else(|| "a variable".into())
    }

    fn local_name(&self, unit: u32, ar: usize, n: u32) -> String {
        self.prog.units[unit as usize]
            .local_name(ar, n)
            .map(str::to_string)
            .unwrap_or_else(|| "a variable".into())
    }

    fn frame_name(&self, unit: u32, bases: &[u32; area::COUNT], f: u32) -> String {
        if f == STATION {
            return "STATION".into();
        }
        if f < self.g0 {
            return format!("ROBOT({f})");
        }
        let gslot = f - self.g0;
        if let Some(g) = self
            .prog
            .globals
            .iter()
            .find(|g| g.ty == Type::Frame && g.dims.is_empty() && g.slot == gslot)
        {
            return g.name.clone();
        }
        if f >= bases[area::FRAME] {
            return self.local_name(unit, area::FRAME, f - bases[area::FRAME]);
        }
        "a REPERE".into()
    }

    fn world_err(
        &self,
        unit: u32,
        bases: &[u32; area::COUNT],
        frame: u32,
        e: WorldError,
    ) -> ErrorKind {
        let who = |r: u32| {
            if r == 0 {
                "STATION".to_string()
            } else {
                format!("ROBOT({r})")
            }
        };
        match e {
            WorldError::Unassigned(f) => ErrorKind::Unassigned {
                name: self.frame_name(unit, bases, f),
            },
            WorldError::StateSolid(0) => ErrorKind::MoveStation {
                frame: self.frame_name(unit, bases, frame),
            },
            WorldError::StateSolid(r) => ErrorKind::MoveStateSolid {
                frame: self.frame_name(unit, bases, frame),
                robot: r,
            },
            WorldError::TwoStateFrames(a, b) => ErrorKind::TwoStateFrames {
                a: who(a),
                b: who(b),
            },
        }
    }

    fn elem_name(&self) -> String {
        match &self.last_elem {
            Some((name, idx, nd)) => {
                let parts: Vec<String> =
                    idx[..*nd as usize].iter().map(|i| i.to_string()).collect();
                format!("{name}({})", parts.join(","))
            }
            None => "an array element".into(),
        }
    }

    fn robot_frame(&self, i: i64) -> Result<u32, ErrorKind> {
        let n = self.config.robots.len();
        if n == 0 {
            return Err(ErrorKind::NotAvailable {
                what: format!("ROBOT({i})"),
            });
        }
        if i < 1 || i as usize > n {
            return Err(ErrorKind::NoRobot { index: i, count: n });
        }
        Ok(i as u32)
    }

    fn sensor(&mut self, s: Sensor, args: [i64; 2]) -> Result<(), ErrorKind> {
        // The clock and STATION are the VM's own, passed ETAT like sensors.
        match s {
            Sensor::Temps => {
                let t = self.time();
                self.s.push(t.to_bits());
                return Ok(());
            }
            Sensor::Station => {
                let p = self.world.pose(STATION).map_err(|_| corrupt("STATION"))?;
                self.ts.push(p);
                return Ok(());
            }
            _ => {}
        }
        self.sync_host()?;
        if let Some(v) = self.host.sensor(s, args, self.time()) {
            match v? {
                SensorValue::Real(x) => self.s.push(fin(x, s.name())?.to_bits()),
                SensorValue::Bool(b) => self.s.push(b as u64),
                SensorValue::Trsf(t) => self.ts.push(t),
            }
            return Ok(());
        }
        if s == Sensor::Robot {
            let f = self.robot_frame(args[0])?;
            let p = self.world.pose(f).map_err(|_| corrupt("robot frame"))?;
            self.ts.push(p);
            return Ok(());
        }
        Err(ErrorKind::NotAvailable {
            what: format!("the sensor {}", s.name()),
        })
    }

    fn pop_sensor_args(&mut self, s: Sensor) -> Result<[i64; 2], ErrorKind> {
        let mut a = [0i64; 2];
        for k in (0..s.int_args()).rev() {
            a[k] = self.s.pop().ok_or_else(underflow)? as i64;
        }
        if s == Sensor::Force {
            self.vs.pop().ok_or_else(underflow)?;
            self.ts.pop().ok_or_else(underflow)?;
        }
        Ok(a)
    }

    fn read_value(&mut self, ty: Type) -> Result<Read, ErrorKind> {
        let policy = &self.policy;
        let (scan, name, mut more): (
            &mut Scanner,
            String,
            Box<dyn FnMut() -> Option<String> + '_>,
        ) = match self.in_file {
            Some(f) => {
                let slot = self
                    .files
                    .get_mut(f as usize)
                    .ok_or_else(|| corrupt("file slot"))?;
                let name = slot.decl.path.clone();
                (slot.reader(policy)?, name, Box::new(|| None))
            }
            None => {
                let stdin = &mut *self.stdin;
                (
                    &mut self.stdin_scan,
                    "standard input".to_string(),
                    Box::new(move || {
                        let mut l = String::new();
                        match stdin.read_line(&mut l) {
                            Ok(0) | Err(_) => None,
                            Ok(_) => Some(l),
                        }
                    }),
                )
            }
        };
        let r = match ty {
            Type::Int => scan.read_int(&mut more).map(Read::I),
            Type::Real => scan.read_real(&mut more).map(Read::R),
            Type::Bool => scan.read_bool(&mut more).map(Read::B),
            Type::Vec => scan
                .read_vect(&mut more)
                .map(|v| Read::V(Vec3::new(v[0], v[1], v[2]))),
            _ => scan
                .read_trsf(&mut more)
                .map(|p| Read::T(math::trsf(p[0], p[1], p[2], p[3], p[4], p[5]))),
        };
        r.map_err(|e| input_err(&name, e))
    }

    /// Runs the PROGRAMME to its end.
    pub fn run(mut self) -> Result<RunSummary, RuntimeError> {
        let main = self.prog.main;
        let (result, unit, pc) = match self.enter(&self.prog.units[main as usize]) {
            Ok(bases) => self.exec(main, bases),
            Err(e) => (Err(e), main, 0),
        };
        let result = result.and_then(|()| {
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
                instructions: self.count,
                time_s: self.time(),
            }),
            Err(kind) => {
                for f in self.files.iter_mut() {
                    let _ = f.close();
                }
                let _ = self.stdout.flush();
                let u = &self.prog.units[unit as usize];
                let (mut line, mut col) = u.position(pc.saturating_sub(1) as usize);
                // a motion's error is reported at the statement that started it
                let mut kind = kind;
                while let ErrorKind::InMotion { line: at, error } = kind {
                    if at != line && at != 0 {
                        line = at;
                        col = 1;
                    }
                    kind = *error;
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
        let v = match s {
            Src::G(g) => self.ints[g as usize],
            Src::L(n) => self.ints[(ib + n) as usize],
            Src::K(k) => return Some(k as i64),
        };
        if v == UNSET_I {
            None
        } else {
            Some(v)
        }
    }

    fn src_name(&self, s: Src, unit: u32) -> ErrorKind {
        ErrorKind::Unassigned {
            name: match s {
                Src::G(g) => self.global_name(area::INT, g),
                Src::L(n) => self.local_name(unit, area::INT, n),
                Src::K(_) => "a constant".into(),
            },
        }
    }

    /// The dispatch loop; returns the outcome with the unit and op index
    /// (one past the failing op) where it ended.
    fn exec(
        &mut self,
        start: u32,
        start_bases: [u32; area::COUNT],
    ) -> (Result<(), ErrorKind>, u32, u32) {
        let prog = self.prog;
        let mut unit = start;
        let mut code: &[Op] = &prog.units[unit as usize].code;
        let mut pc: u32 = 0;
        let mut b = start_bases;
        // The word counter lives in a register; `self.count` is brought up to
        // date wherever something reads the time, and at the end.
        let mut count = self.count;
        let result: Result<(), ErrorKind> = 'run: loop {
            macro_rules! pop {
            () => {
                tri!(self.s.pop().ok_or_else(underflow), 'run)
            };
        }
            macro_rules! popi {
                () => {
                    pop!() as i64
                };
            }
            macro_rules! popr {
                () => {
                    f64::from_bits(pop!())
                };
            }
            macro_rules! budget {
                () => {
                    if count > self.limit {
                        self.count = count;
                        tri!(self.checkpoint(), 'run);
                    }
                };
            }
            macro_rules! unassigned {
                ($name:expr) => {
                    break 'run Err(ErrorKind::Unassigned { name: $name })
                };
            }
            let op = &code[pc as usize];
            pc += 1;
            count += 1;
            match *op {
                Op::PushK(k) => self.s.push(k),
                Op::LdLI(n) => {
                    let v = self.ints[(b[area::INT] + n) as usize];
                    if v == UNSET_I {
                        unassigned!(self.local_name(unit, area::INT, n));
                    }
                    self.s.push(v as u64)
                }
                Op::LdLR(n) => {
                    let v = self.reals[(b[area::REAL] + n) as usize];
                    if v.is_nan() {
                        unassigned!(self.local_name(unit, area::REAL, n));
                    }
                    self.s.push(v.to_bits())
                }
                Op::LdLB(n) => {
                    let v = self.bools[(b[area::BOOL] + n) as usize];
                    if v == UNSET_B {
                        unassigned!(self.local_name(unit, area::BOOL, n));
                    }
                    self.s.push(v as u64)
                }
                Op::LdGI(g) => {
                    let v = self.ints[g as usize];
                    if v == UNSET_I {
                        unassigned!(self.global_name(area::INT, g));
                    }
                    self.s.push(v as u64)
                }
                Op::LdGR(g) => {
                    let v = self.reals[g as usize];
                    if v.is_nan() {
                        unassigned!(self.global_name(area::REAL, g));
                    }
                    self.s.push(v.to_bits())
                }
                Op::LdGB(g) => {
                    let v = self.bools[g as usize];
                    if v == UNSET_B {
                        unassigned!(self.global_name(area::BOOL, g));
                    }
                    self.s.push(v as u64)
                }
                Op::StLI(n) => {
                    let v = popi!();
                    self.ints[(b[area::INT] + n) as usize] = v
                }
                Op::StLR(n) => {
                    let v = popr!();
                    self.reals[(b[area::REAL] + n) as usize] = v
                }
                Op::StLB(n) => {
                    let v = pop!();
                    self.bools[(b[area::BOOL] + n) as usize] = (v != 0) as u8
                }
                Op::StGI(g) => {
                    let v = popi!();
                    self.ints[g as usize] = v
                }
                Op::StGR(g) => {
                    let v = popr!();
                    self.reals[g as usize] = v
                }
                Op::StGB(g) => {
                    let v = pop!();
                    self.bools[g as usize] = (v != 0) as u8
                }
                Op::Br(t) => {
                    budget!();
                    pc = t
                }
                Op::Brf(t) => {
                    budget!();
                    if pop!() == 0 {
                        pc = t
                    }
                }
                Op::Brt(t) => {
                    budget!();
                    if pop!() != 0 {
                        pc = t
                    }
                }
                Op::IntBin(o) => {
                    let y = popi!();
                    let x = popi!();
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
                    let a = popi!();
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    let v = tri!(int_op(o, a, c), 'run);
                    self.s.push(v as u64)
                }
                Op::BinStG(o, g) => {
                    count += 1;
                    let c = popi!();
                    let a = popi!();
                    self.ints[g as usize] = tri!(int_op(o, a, c), 'run)
                }
                Op::TopBinStG(o, y, g) => {
                    count += 2;
                    let a = popi!();
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    self.ints[g as usize] = tri!(int_op(o, a, c), 'run)
                }
                Op::SetG(o, x, y, g) => {
                    count += 3;
                    let Some(a) = self.src(x, b[area::INT]) else {
                        break 'run Err(self.src_name(x, unit));
                    };
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    self.ints[g as usize] = tri!(int_op(o, a, c), 'run)
                }
                Op::SetL(o, x, y, l) => {
                    count += 3;
                    let Some(a) = self.src(x, b[area::INT]) else {
                        break 'run Err(self.src_name(x, unit));
                    };
                    let Some(c) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    self.ints[(b[area::INT] + l) as usize] = tri!(int_op(o, a, c), 'run)
                }
                Op::ForI {
                    var,
                    limit,
                    step,
                    exit,
                } => {
                    count += 4;
                    budget!();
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
                    budget!();
                    let ib = b[area::INT];
                    let Some(v) = self.src(var, ib) else {
                        break 'run Err(self.src_name(var, unit));
                    };
                    let Some(s) = self.src(step, ib) else {
                        break 'run Err(self.src_name(step, unit));
                    };
                    let n = tri!(int_op(IntOp::Add, v, s), 'run);
                    match var {
                        Src::G(g) => self.ints[g as usize] = n,
                        Src::L(l) => self.ints[(ib + l) as usize] = n,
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
                    budget!();
                    let ib = b[area::INT];
                    let Some(v) = self.src(var, ib) else {
                        break 'run Err(self.src_name(var, unit));
                    };
                    let Some(s) = self.src(step, ib) else {
                        break 'run Err(self.src_name(step, unit));
                    };
                    let n = tri!(int_op(IntOp::Add, v, s), 'run);
                    match var {
                        Src::G(g) => self.ints[g as usize] = n,
                        Src::L(l) => self.ints[(ib + l) as usize] = n,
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
                    budget!();
                    let Some(a) = self.src(x, b[area::INT]) else {
                        break 'run Err(self.src_name(x, unit));
                    };
                    let Some(d) = self.src(y, b[area::INT]) else {
                        break 'run Err(self.src_name(y, unit));
                    };
                    let r = match c {
                        Opcode::EqI => a == d,
                        Opcode::NeI => a != d,
                        Opcode::LtI => a < d,
                        Opcode::LeI => a <= d,
                        Opcode::GtI => a > d,
                        _ => a >= d,
                    };
                    if !r {
                        pc = t
                    }
                }
                Op::Plain(o @ (Opcode::AddR | Opcode::SubR | Opcode::MulR | Opcode::DivR)) => {
                    let y = popr!();
                    let x = popr!();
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
                    let x = popi!();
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
                    let y = popi!();
                    let x = popi!();
                    let r = match o {
                        Opcode::EqI => x == y,
                        Opcode::NeI => x != y,
                        Opcode::LtI => x < y,
                        Opcode::LeI => x <= y,
                        Opcode::GtI => x > y,
                        _ => x >= y,
                    };
                    self.s.push(r as u64)
                }
                Op::Plain(
                    o @ (Opcode::EqR
                    | Opcode::NeR
                    | Opcode::LtR
                    | Opcode::LeR
                    | Opcode::GtR
                    | Opcode::GeR),
                ) => {
                    let y = popr!();
                    let x = popr!();
                    let r = match o {
                        Opcode::EqR => x == y,
                        Opcode::NeR => x != y,
                        Opcode::LtR => x < y,
                        Opcode::LeR => x <= y,
                        Opcode::GtR => x > y,
                        _ => x >= y,
                    };
                    self.s.push(r as u64)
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
                    Ok(Flow::End) => break 'run Ok(()),
                    Err(e) => break 'run Err(e),
                },
            }
        };
        self.count = count;
        (result, unit, pc)
    }

    /// The operations that are not on the hot path, out of line: they may
    /// switch units (calls, returns) or jump (CYCLE), which `Flow` says.
    #[inline(never)]
    fn slow(
        &mut self,
        op: Op,
        unit: u32,
        pc: u32,
        b: &[u32; area::COUNT],
        count: u64,
    ) -> Result<Flow, ErrorKind> {
        let prog = self.prog;
        let b = *b;
        macro_rules! tri {
            ($e:expr, $l:lifetime) => {
                $e?
            };
        }
        macro_rules! pop {
            () => {
                self.s.pop().ok_or_else(underflow)?
            };
        }
        macro_rules! popi {
            () => {
                pop!() as i64
            };
        }
        macro_rules! popr {
            () => {
                f64::from_bits(pop!())
            };
        }
        macro_rules! popv {
            () => {
                self.vs.pop().ok_or_else(underflow)?
            };
        }
        macro_rules! popt {
            () => {
                self.ts.pop().ok_or_else(underflow)?
            };
        }
        macro_rules! popa {
            () => {
                self.adr.pop().ok_or_else(underflow)?
            };
        }
        macro_rules! pushr {
            ($x:expr, $op:expr) => {{
                let x = fin($x, $op)?;
                self.s.push(x.to_bits())
            }};
        }
        macro_rules! unassigned {
            ($name:expr) => {
                return Err(ErrorKind::Unassigned { name: $name })
            };
        }
        macro_rules! budget {
            () => {
                if count > self.limit {
                    self.count = count;
                    self.checkpoint()?;
                }
            };
        }
        macro_rules! cell {
            ($v:expr, $len:expr) => {{
                let i = $v as usize;
                if i >= $len {
                    return Err(corrupt("address outside memory"));
                }
                i
            }};
        }
        match op {
            Op::LdLV(n) => {
                let v = self.vecs[(b[area::VEC] + n) as usize];
                if v.x.is_nan() {
                    unassigned!(self.local_name(unit, area::VEC, n));
                }
                self.vs.push(v)
            }
            Op::LdLT(n) => {
                let v = self.trsfs[(b[area::TRSF] + n) as usize];
                if v.translation.x.is_nan() {
                    unassigned!(self.local_name(unit, area::TRSF, n));
                }
                self.ts.push(v)
            }
            Op::LdLF(n) => {
                let f = b[area::FRAME] + n;
                match self.world.pose(f) {
                    Ok(p) => self.ts.push(p),
                    Err(e) => return Err(self.world_err(unit, &b, f, e)),
                }
            }
            Op::LdGV(g) => {
                let v = self.vecs[g as usize];
                if v.x.is_nan() {
                    unassigned!(self.global_name(area::VEC, g));
                }
                self.vs.push(v)
            }
            Op::LdGT(g) => {
                let v = self.trsfs[g as usize];
                if v.translation.x.is_nan() {
                    unassigned!(self.global_name(area::TRSF, g));
                }
                self.ts.push(v)
            }
            Op::LdGF(g) => {
                let f = self.g0 + g;
                match self.world.pose(f) {
                    Ok(p) => self.ts.push(p),
                    Err(e) => return Err(self.world_err(unit, &b, f, e)),
                }
            }
            Op::AdGF(g) => self.adr.push(self.g0 + g),
            Op::LdA(ty, n) => {
                let at = self.refs[(b[area::REF] + n) as usize];
                tri!(self.load(ty, at, &b, unit, Who::Local(area::REF, n)), 'run);
            }
            Op::LdE(ty, n) => {
                let st = self.states[(b[area::STATE] + n) as usize].clone();
                match st {
                    StateArg::Var(at) => {
                        tri!(self.load(ty, at, &b, unit, Who::Local(area::STATE, n)), 'run);
                    }
                    StateArg::Sensor(s, args) => {
                        // the sensor (and the clock) read at this word's time
                        self.count = count;
                        tri!(self.sensor(s, args), 'run)
                    }
                }
            }
            Op::LdInd(ty) => {
                let at = popa!();
                tri!(self.load(ty, at, &b, unit, Who::Elem), 'run);
            }
            Op::AdL(ar, n) => self.adr.push(b[ar as usize] + n),
            Op::AdG(s) => self.adr.push(s),
            Op::AdA(n) => self.adr.push(self.refs[(b[area::REF] + n) as usize]),
            Op::AdE(n) => {
                let st = self.states[(b[area::STATE] + n) as usize].clone();
                self.sts.push(st)
            }
            Op::AdX(nd) => {
                let mut idx = [1i64; 3];
                for k in (0..nd as usize).rev() {
                    idx[k] = popi!();
                }
                let d = popa!();
                let d = cell!(d, self.arrays.len());
                let desc = &self.arrays[d];
                if desc.nd != nd {
                    return Err(ErrorKind::IndexCount {
                        array: desc.name.to_string(),
                        given: nd,
                        dims: desc.nd,
                    });
                }
                let mut off: u64 = 0;
                for k in 0..nd as usize {
                    let bound = desc.dims[k];
                    if idx[k] < 1 || idx[k] > bound as i64 {
                        return Err(ErrorKind::IndexOutOfBounds {
                            array: desc.name.to_string(),
                            index: idx[k],
                            bound,
                        });
                    }
                    off = off * bound as u64 + (idx[k] - 1) as u64;
                }
                let at = desc.base as u64 + off;
                self.last_elem = Some((desc.name.clone(), idx, nd));
                self.adr.push(at as u32)
            }
            Op::AdRobot => {
                let i = popi!();
                let f = tri!(self.robot_frame(i), 'run);
                self.adr.push(f)
            }
            Op::AdStation => self.adr.push(STATION),
            Op::AdState(s) => {
                let args = tri!(self.pop_sensor_args(s), 'run);
                self.sts.push(StateArg::Sensor(s, args))
            }
            Op::AdToState => {
                let a = popa!();
                self.sts.push(StateArg::Var(a))
            }
            Op::StLV(n) => {
                let v = popv!();
                self.vecs[(b[area::VEC] + n) as usize] = v
            }
            Op::StLT(n) => {
                let v = popt!();
                self.trsfs[(b[area::TRSF] + n) as usize] = v
            }
            Op::StGV(g) => {
                let v = popv!();
                self.vecs[g as usize] = v
            }
            Op::StGT(g) => {
                let v = popt!();
                self.trsfs[g as usize] = v
            }
            Op::StInd(ty) => {
                let at = popa!();
                match ty {
                    Type::Int => {
                        let v = popi!();
                        let i = cell!(at, self.ints.len());
                        self.ints[i] = v
                    }
                    Type::Real => {
                        let v = popr!();
                        let i = cell!(at, self.reals.len());
                        self.reals[i] = v
                    }
                    Type::Bool => {
                        let v = pop!();
                        let i = cell!(at, self.bools.len());
                        self.bools[i] = (v != 0) as u8
                    }
                    Type::Vec => {
                        let v = popv!();
                        let i = cell!(at, self.vecs.len());
                        self.vecs[i] = v
                    }
                    Type::Trsf => {
                        let v = popt!();
                        let i = cell!(at, self.trsfs.len());
                        self.trsfs[i] = v
                    }
                    Type::Frame => {
                        let v = popt!();
                        let f = cell!(at, self.world.len() as usize) as u32;
                        if let Err(e) = self.world.assign(f, v) {
                            return Err(self.world_err(unit, &b, f, e));
                        }
                    }
                    Type::File => return Err(corrupt("assignment to a file")),
                }
            }
            Op::Call(target) => {
                budget!();
                if self.calls.len() >= MAX_DEPTH {
                    return Err(ErrorKind::StackOverflow { depth: MAX_DEPTH });
                }
                let callee = &prog.units[target as usize];
                let nb = tri!(self.enter(callee), 'run);
                for p in callee.params.iter().rev() {
                    match *p {
                        ParamPlan::Val(ar, slot) => {
                            let at = (nb[ar] + slot) as usize;
                            match ar {
                                area::INT => self.ints[at] = popi!(),
                                area::REAL => self.reals[at] = popr!(),
                                area::BOOL => self.bools[at] = (pop!() != 0) as u8,
                                area::VEC => self.vecs[at] = popv!(),
                                _ => self.trsfs[at] = popt!(),
                            }
                        }
                        ParamPlan::ValFrame(slot) => {
                            let p = popt!();
                            self.world.frames[(nb[area::FRAME] + slot) as usize].pose = Some(p)
                        }
                        ParamPlan::Ref(slot) => {
                            self.refs[(nb[area::REF] + slot) as usize] = popa!()
                        }
                        ParamPlan::Array(slot) => {
                            let d = popa!();
                            let d = cell!(d, self.arrays.len());
                            let desc = self.arrays[d].clone();
                            self.arrays[(nb[area::ARRAY] + slot) as usize] = desc
                        }
                        ParamPlan::State(slot) => {
                            let st = tri!(self.sts.pop().ok_or_else(underflow), 'run);
                            self.states[(nb[area::STATE] + slot) as usize] = st
                        }
                    }
                }
                self.calls.push(Activation {
                    unit,
                    ret_pc: pc,
                    bases: b,
                });
                return Ok(Flow::Switch {
                    unit: target,
                    pc: 0,
                    bases: nb,
                });
            }
            Op::CycEnd(t) => {
                budget!();
                let key = (unit, pc);
                let done = match self.cycles_done.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, n)) => {
                        *n += 1;
                        *n
                    }
                    None => {
                        self.cycles_done.push((key, 1));
                        1
                    }
                };
                let again = match self.config.cycles {
                    None => false,
                    Some(0) => true,
                    Some(n) => done < n,
                };
                if again {
                    return Ok(Flow::Jump(t));
                }
            }
            Op::Physical(d) => {
                self.count = count;
                if let Some(block) = self.physical(unit, pc, d)? {
                    return Ok(Flow::Jump(block));
                }
            }
            Op::WrS(k) => self
                .line
                .extend_from_slice(prog.units[unit as usize].strings[k as usize].as_bytes()),
            Op::Lier(par) => {
                let t = if par { Some(popt!()) } else { None };
                let r2 = popa!();
                let r1 = popa!();
                let n = self.world.len() as usize;
                let (r1, r2) = (cell!(r1, n) as u32, cell!(r2, n) as u32);
                if let Err(e) = self.world.lier(r1, r2, t) {
                    return Err(self.world_err(unit, &b, r1, e));
                }
            }
            Op::Delier(de) => {
                let r2 = if de { Some(popa!()) } else { None };
                let r1 = popa!();
                let n = self.world.len() as usize;
                let r1 = cell!(r1, n) as u32;
                let r2 = match r2 {
                    Some(r) => Some(cell!(r, n) as u32),
                    None => None,
                };
                self.world.delier(r1, r2)
            }
            Op::Sensor(s) => {
                self.count = count;
                let args = tri!(self.pop_sensor_args(s), 'run);
                tri!(self.sensor(s, args), 'run)
            }
            Op::Plain(o) => {
                use Opcode as O;
                match o {
                    O::AddI | O::SubI | O::MulI | O::DivI => {
                        let y = popi!();
                        let x = popi!();
                        let op = match o {
                            O::AddI => IntOp::Add,
                            O::SubI => IntOp::Sub,
                            O::MulI => IntOp::Mul,
                            _ => IntOp::Div,
                        };
                        let v = tri!(int_op(op, x, y), 'run);
                        self.s.push(v as u64)
                    }
                    O::NegI => {
                        let x = popi!();
                        let v = tri!(int_op(IntOp::Sub, 0, x), 'run);
                        self.s.push(v as u64)
                    }
                    O::NegR => {
                        let x = popr!();
                        self.s.push((-x).to_bits())
                    }
                    O::EqB | O::NeB | O::And | O::Or => {
                        let y = pop!() != 0;
                        let x = pop!() != 0;
                        let r = match o {
                            O::EqB => x == y,
                            O::NeB => x != y,
                            O::And => x && y,
                            _ => x || y,
                        };
                        self.s.push(r as u64)
                    }
                    O::Not => {
                        let x = pop!();
                        self.s.push((x == 0) as u64)
                    }
                    O::AddV | O::SubV => {
                        let y = popv!();
                        let x = popv!();
                        let v = if o == O::AddV { x + y } else { x - y };
                        let v = tri!(fin_v(v, if o == O::AddV { "+" } else { "-" }), 'run);
                        self.vs.push(v)
                    }
                    O::NegV => {
                        let x = popv!();
                        self.vs.push(-x)
                    }
                    O::MulRV => {
                        let k = popr!();
                        let v = popv!();
                        let r = tri!(fin_v(v * k, "*"), 'run);
                        self.vs.push(r)
                    }
                    O::DivVR => {
                        let k = popr!();
                        let v = popv!();
                        if k == 0.0 {
                            return Err(ErrorKind::DivisionByZero);
                        }
                        let r = tri!(fin_v(v / k, "/"), 'run);
                        self.vs.push(r)
                    }
                    O::EqV | O::NeV => {
                        let y = popv!();
                        let x = popv!();
                        self.s.push(((x == y) == (o == O::EqV)) as u64)
                    }
                    O::MulTT => {
                        let y = popt!();
                        let x = popt!();
                        let r = tri!(fin_t(x * y, "*"), 'run);
                        self.ts.push(r)
                    }
                    O::MulTV => {
                        let v = popv!();
                        let t = popt!();
                        let r = tri!(fin_v(t.transform_point(&v.into()).coords, "*"), 'run);
                        self.vs.push(r)
                    }
                    O::Ent => {
                        let x = popr!();
                        let t = x.trunc();
                        if !(-9.2e18..=9.2e18).contains(&t) {
                            return Err(ErrorKind::Overflow { op: "ENT" });
                        }
                        self.s.push((t as i64) as u64)
                    }
                    O::AbsI => {
                        let x = popi!();
                        self.s.push(x.abs() as u64)
                    }
                    O::AbsR => {
                        let x = popr!();
                        self.s.push(x.abs().to_bits())
                    }
                    O::Sqrt
                    | O::Sin
                    | O::Cos
                    | O::Tan
                    | O::Asin
                    | O::Acos
                    | O::Atan
                    | O::Exp
                    | O::Ln => {
                        let x = popr!();
                        let (v, name) = match o {
                            O::Sqrt => (x.sqrt(), "SQRT"),
                            O::Sin => (x.sin(), "SIN"),
                            O::Cos => (x.cos(), "COS"),
                            O::Tan => (x.tan(), "TAN"),
                            O::Asin => (x.asin(), "ASIN"),
                            O::Acos => (x.acos(), "ACOS"),
                            O::Atan => (x.atan(), "ATAN"),
                            O::Exp => (x.exp(), "EXP"),
                            _ => (x.ln(), "LN"),
                        };
                        pushr!(v, name)
                    }
                    O::Atan2 => {
                        let x = popr!();
                        let y = popr!();
                        pushr!(y.atan2(x), "ATAN2")
                    }
                    O::MinI | O::MaxI => {
                        let y = popi!();
                        let x = popi!();
                        self.s
                            .push(if o == O::MinI { x.min(y) } else { x.max(y) } as u64)
                    }
                    O::MinR | O::MaxR => {
                        let y = popr!();
                        let x = popr!();
                        self.s
                            .push(if o == O::MinR { x.min(y) } else { x.max(y) }.to_bits())
                    }
                    O::Vect => {
                        let z = popr!();
                        let y = popr!();
                        let x = popr!();
                        self.vs.push(Vec3::new(x, y, z))
                    }
                    O::Ps => {
                        let y = popv!();
                        let x = popv!();
                        pushr!(x.dot(&y), "PS")
                    }
                    O::Pv => {
                        let y = popv!();
                        let x = popv!();
                        let r = tri!(fin_v(x.cross(&y), "PV"), 'run);
                        self.vs.push(r)
                    }
                    O::Long => {
                        let x = popv!();
                        pushr!(x.norm(), "LONG")
                    }
                    O::UnitV => {
                        let x = popv!();
                        let n = x.norm();
                        if n == 0.0 {
                            return Err(ErrorKind::ZeroVector { op: "UNIT" });
                        }
                        self.vs.push(x / n)
                    }
                    O::CompX | O::CompY | O::CompZ => {
                        let x = popv!();
                        let c = match o {
                            O::CompX => x.x,
                            O::CompY => x.y,
                            _ => x.z,
                        };
                        self.s.push(c.to_bits())
                    }
                    O::TranslatVD => {
                        let d = popr!();
                        let v = popv!();
                        let n = v.norm();
                        if n == 0.0 {
                            return Err(ErrorKind::ZeroVector { op: "TRANSLAT" });
                        }
                        let t = tri!(fin_t(math::translat(&(v * (d / n))), "TRANSLAT"), 'run);
                        self.ts.push(t)
                    }
                    O::TranslatV => {
                        let v = popv!();
                        self.ts.push(math::translat(&v))
                    }
                    O::Rot => {
                        let a = popr!();
                        let v = popv!();
                        match math::rot(&v, a) {
                            Some(t) if v.norm() > 0.0 => self.ts.push(t),
                            _ => return Err(ErrorKind::ZeroVector { op: "ROT" }),
                        }
                    }
                    O::Trsf6 => {
                        let mut p = [0.0; 6];
                        for k in (0..6).rev() {
                            p[k] = popr!();
                        }
                        let t = tri!(fin_t(math::trsf(p[0], p[1], p[2], p[3], p[4], p[5]), "TRSF"), 'run);
                        self.ts.push(t)
                    }
                    O::Inv => {
                        let t = popt!();
                        self.ts.push(t.inverse())
                    }
                    O::VectTrsl => {
                        let t = popt!();
                        self.vs.push(t.translation.vector)
                    }
                    O::Distance => {
                        let y = popt!();
                        let x = popt!();
                        pushr!(
                            (x.translation.vector - y.translation.vector).norm(),
                            "DISTANCE"
                        )
                    }
                    O::Angle => {
                        let y = popt!();
                        let x = popt!();
                        pushr!(x.rotation.angle_to(&y.rotation), "ANGLE")
                    }
                    O::PushVX => self.vs.push(Vec3::x()),
                    O::PushVY => self.vs.push(Vec3::y()),
                    O::PushVZ => self.vs.push(Vec3::z()),
                    O::PushId => self.ts.push(Iso3::identity()),
                    O::Ret | O::RetF => match self.calls.pop() {
                        Some(a) => {
                            self.leave(&b)?;
                            return Ok(Flow::Switch {
                                unit: a.unit,
                                pc: a.ret_pc,
                                bases: a.bases,
                            });
                        }
                        None => return Ok(Flow::End),
                    },
                    O::Halt => return Ok(Flow::End),
                    O::NoReturn => {
                        let u = &prog.units[unit as usize];
                        if u.is_function {
                            return Err(ErrorKind::NoReturn {
                                name: u.name.clone(),
                            });
                        }
                        return Err(corrupt("execution ran past the end of the code"));
                    }
                    O::ForTestI => {
                        let s = popi!();
                        let l = popi!();
                        let v = popi!();
                        if s == 0 {
                            return Err(ErrorKind::ZeroStep);
                        }
                        self.s.push((if s > 0 { v <= l } else { v >= l }) as u64)
                    }
                    O::ForTestR => {
                        let s = popr!();
                        let l = popr!();
                        let v = popr!();
                        if s == 0.0 {
                            return Err(ErrorKind::ZeroStep);
                        }
                        self.s.push((if s > 0.0 { v <= l } else { v >= l }) as u64)
                    }
                    O::Yield => budget!(),
                    O::WrI => {
                        let x = popi!();
                        let _ = write!(self.line, "{x}");
                    }
                    O::WrR => {
                        let x = popr!();
                        self.line.extend_from_slice(print::real(x).as_bytes())
                    }
                    O::WrB => {
                        let x = pop!() != 0;
                        let en = prog.units[unit as usize].english;
                        self.line
                            .extend_from_slice(print::boolean(x, en).as_bytes())
                    }
                    O::WrV => {
                        let v = popv!();
                        self.line.extend_from_slice(print::vect(&v).as_bytes())
                    }
                    O::WrT => {
                        let t = popt!();
                        self.line.extend_from_slice(print::trsf(&t).as_bytes())
                    }
                    O::WrFile => {
                        let f = popa!();
                        self.out_file = Some(cell!(f, self.files.len()) as u32)
                    }
                    O::WrEnd => {
                        let r = match self.out_file.take() {
                            Some(f) => self.files[f as usize].write_line(&self.policy, &self.line),
                            None => self
                                .stdout
                                .write_all(&self.line)
                                .and_then(|_| self.stdout.write_all(b"\n"))
                                .map_err(|e| ErrorKind::Output {
                                    reason: e.to_string(),
                                }),
                        };
                        self.line.clear();
                        tri!(r, 'run)
                    }
                    O::WrChan | O::RdChan => {
                        return Err(ErrorKind::NotAvailable {
                            what: "ESVOIE channels (SUR VOIE)".into(),
                        })
                    }
                    O::WrSimul => {
                        return Err(ErrorKind::NotAvailable {
                            what: "ECRIRE DANS SIMUL".into(),
                        })
                    }
                    O::RdFile => {
                        let f = popa!();
                        self.in_file = Some(cell!(f, self.files.len()) as u32)
                    }
                    O::RdEnd => self.in_file = None,
                    O::RdI | O::RdR | O::RdB | O::RdV | O::RdT | O::RdF => {
                        let at = popa!();
                        let ty = match o {
                            O::RdI => Type::Int,
                            O::RdR => Type::Real,
                            O::RdB => Type::Bool,
                            O::RdV => Type::Vec,
                            O::RdT => Type::Trsf,
                            _ => Type::Frame,
                        };
                        let v = tri!(self.read_value(ty), 'run);
                        match v {
                            Read::I(x) => {
                                let i = cell!(at, self.ints.len());
                                self.ints[i] = x
                            }
                            Read::R(x) => {
                                let i = cell!(at, self.reals.len());
                                self.reals[i] = x
                            }
                            Read::B(x) => {
                                let i = cell!(at, self.bools.len());
                                self.bools[i] = x as u8
                            }
                            Read::V(x) => {
                                let i = cell!(at, self.vecs.len());
                                self.vecs[i] = x
                            }
                            Read::T(x) if ty == Type::Trsf => {
                                let i = cell!(at, self.trsfs.len());
                                self.trsfs[i] = x
                            }
                            Read::T(x) => {
                                let f = cell!(at, self.world.len() as usize) as u32;
                                if let Err(e) = self.world.assign(f, x) {
                                    return Err(self.world_err(unit, &b, f, e));
                                }
                            }
                        }
                    }
                    O::Rewind => {
                        let f = popa!();
                        let f = cell!(f, self.files.len());
                        tri!(self.files[f].rewind(), 'run)
                    }
                    O::Fdf => {
                        let f = popa!();
                        let f = cell!(f, self.files.len());
                        let policy = &self.policy;
                        let scan = tri!(self.files[f].reader(policy), 'run);
                        let end = scan.at_end(&mut || None);
                        self.s.push(end as u64)
                    }
                    O::Temps => {
                        self.count = count;
                        let t = self.time();
                        self.s.push(t.to_bits())
                    }
                    O::StopTest => {
                        self.count = count;
                        let value = pop!() != 0;
                        return self.stop_test(value).map(Flow::Jump);
                    }
                    O::WhenTest => {
                        return Err(ErrorKind::NotAvailable {
                            what: "QUAND monitors".into(),
                        })
                    }
                    _ => return Err(corrupt("unexpected operation")),
                }
            }
            _ => return Err(corrupt("unexpected operation")),
        }
        Ok(Flow::Next)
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
                let v = *self.ints.get(i).ok_or_else(bad)?;
                if v == UNSET_I {
                    return Err(unassigned());
                }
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
