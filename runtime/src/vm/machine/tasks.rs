//! The background tasks of `CODEBUT … COFIN` (lm.md §8–9, thesis ch. 1 §9 b)
//! and the messages between them (ENVOYER / RECEVOIR, SIGNAL). Each block is
//! a task with its own context (operand and call stacks, ECRIRE line, file
//! selections), its own pc and the bases of the unit it is in, run by the
//! same dispatch loop in the same linked image. The running task's context
//! is in the machine's fields; the others are parked here. Background tasks
//! share the processor in round-robin, in block order (a nested CODEBUT's
//! blocks come right after the block that started them), each for
//! `[executive] quantum` instructions or until it waits; a waiting task of
//! any kind (a motion to end, a message, its blocks) is parked and the next
//! runnable one gets the processor. When none can run, time passes to the
//! host's next event or the next monitor instant; when nothing can change
//! any more, the run ends as a deadlock naming every waiting line.
//!
//! With no CODEBUT running the program's task is the only background task
//! and none of this is used: its waits are the monitors' `hold`.

use super::monitor::Context;
use super::*;
use crate::vm::error::{TaskWait, WaitFor};
use std::collections::VecDeque;

pub(super) type TaskId = u32;

/// A message queue: the CODEBUT it belongs to, the sending block's index
/// and the receiving block's index (first in, first out per sender and
/// receiver).
type Key = (u32, u32, u32);

/// Why a parked task does not run.
#[derive(Clone, Debug)]
pub(super) enum Wait {
    /// nothing: its quantum ran out
    Ready,
    /// one round of its PAUSE ended with every guard false
    Pause,
    /// the end of a robot's motion or tool action
    Watch(Watch),
    /// the end of the blocks of its CODEBUT (the group's id)
    Blocks(u32),
    /// a message on that queue (RECEVOIR, run again when one is there)
    Receive(Key),
    /// its SIGNAL `token` on that queue to be taken (ENVOYER SIGNAL)
    Taken(Key, u64),
}

/// A task gives up the processor: why, and whether its last instruction
/// runs again when it resumes (its words not spent: a jump that found the
/// quantum spent, a RECEVOIR on an empty queue, a motion of a busy robot).
#[derive(Clone, Debug)]
pub(super) struct Park {
    pub(super) wait: Wait,
    pub(super) again: bool,
}

impl Park {
    pub(super) fn again(wait: Wait) -> Park {
        Park { wait, again: true }
    }

    pub(super) fn after(wait: Wait) -> Park {
        Park { wait, again: false }
    }
}

/// A message: a value (its type kept: an ENTIER is received as an ENTIER,
/// or as a REEL by a REEL variable), or a SIGNAL.
#[derive(Clone, Debug)]
enum Msg {
    Value(Read),
    Signal(u64),
}

/// One background task that does not run now.
#[derive(Debug)]
pub(super) struct Task {
    id: TaskId,
    /// its stacks while it is parked (while it runs: spare empty ones)
    ctx: Context,
    unit: u32,
    pc: u32,
    bases: [u32; area::COUNT],
    wait: Wait,
    /// the op it waits at (for the deadlock message)
    at: u32,
    /// the CODEBUT it is a block of and its index there; `None`: the
    /// program's task
    block: Option<(u32, u32)>,
}

/// A running `CODEBUT`.
#[derive(Debug)]
struct Group {
    id: u32,
    /// the task that met the CODEBUT and waits for its blocks
    parent: TaskId,
    labels: Vec<String>,
    ended: Vec<bool>,
}

/// The scheduler's state.
#[derive(Debug, Default)]
pub(super) struct Sched {
    /// every background task, the running one too, in round-robin order;
    /// empty while no CODEBUT runs
    tasks: Vec<Task>,
    groups: Vec<Group>,
    queues: Vec<(Key, VecDeque<Msg>)>,
    /// the running task
    pub(super) cur: TaskId,
    /// ids of tasks, groups and signals
    next_id: u32,
    /// the running task gives up the processor (set by the instruction
    /// that parks it; the dispatch loop then returns)
    pub(super) parking: Option<Park>,
    /// the word count at which the running task's quantum is spent
    pub(super) quantum_end: u64,
    /// the running task has read a sensor or the clock, or called a unit,
    /// since its turn began (its PAUSE guards may change)
    pub(super) noisy: bool,
    /// the running task's turn began in a PAUSE
    from_pause: bool,
    /// turns in a row that were PAUSE rounds which changed nothing and
    /// could not see a change (every guard false, no sensor, clock or call)
    quiet: usize,
}

impl Sched {
    /// Whether several background tasks share the processor.
    #[inline]
    pub(super) fn on(&self) -> bool {
        !self.tasks.is_empty()
    }

    /// Whether the running task is a CODEBUT block.
    pub(super) fn in_block(&self) -> bool {
        self.tasks
            .iter()
            .any(|t| t.id == self.cur && t.block.is_some())
    }

    fn pos(&self, id: TaskId) -> Option<usize> {
        self.tasks.iter().position(|t| t.id == id)
    }

    fn group(&self, g: u32) -> Option<&Group> {
        self.groups.iter().find(|x| x.id == g)
    }

    fn queue(&mut self, key: Key) -> &mut VecDeque<Msg> {
        let i = match self.queues.iter().position(|(k, _)| *k == key) {
            Some(i) => i,
            None => {
                self.queues.push((key, VecDeque::new()));
                self.queues.len() - 1
            }
        };
        &mut self.queues[i].1
    }

    fn fresh(&mut self) -> u32 {
        self.next_id += 1;
        self.next_id
    }
}

/// The words of the op at which a task gave up the processor before it
/// took effect (the jumps that check the quantum): given back when it runs
/// again. The counts are the dispatch loop's (`count += …` in its arms).
fn words(op: &Op) -> u64 {
    match op {
        Op::ForI { .. } | Op::NextI { .. } => 5,
        Op::ForNext { .. } => 10,
        Op::CmpBrf(..) => 4,
        _ => 1,
    }
}

fn type_word(r: &Read) -> &'static str {
    match r {
        Read::I(_) => "an ENTIER",
        Read::R(_) => "a REEL",
        Read::B(_) => "a BOOLEEN",
        Read::V(_) => "a VECTEUR",
        Read::T(_) => "a TRSF",
    }
}

fn wanted_word(t: Option<Type>) -> &'static str {
    match t {
        None => "SIGNAL",
        Some(Type::Int) => "ENTIER",
        Some(Type::Real) => "REEL",
        Some(Type::Bool) => "BOOLEEN",
        Some(Type::Vec) => "VECTEUR",
        Some(Type::Trsf) => "TRSF",
        Some(Type::Frame) => "REPERE",
        Some(Type::File) => "FICHIER",
    }
}

impl Machine<'_> {
    /// Runs the program's task from `unit`, `pc` with `bases`, and every
    /// background task its CODEBUTs start, to the program's end; returns
    /// the outcome with the unit and op index (one past it) where it ended.
    pub(super) fn exec_all<const LINES: bool>(
        &mut self,
        unit: u32,
        pc: u32,
        bases: [u32; area::COUNT],
    ) -> (Result<(), ErrorKind>, u32, u32) {
        let (mut unit, mut pc, mut b) = (unit, pc, bases);
        loop {
            let (result, u, p, nb) = self.exec::<LINES>(unit, pc, b);
            if let Err(e) = result {
                self.sched.parking = None;
                return (Err(e), u, p);
            }
            let park = self.sched.parking.take();
            if park.is_none() && !self.sched.in_block() {
                // the program's task ended
                return (Ok(()), u, p);
            }
            match self.switch(park, u, p, nb) {
                Ok((u2, p2, b2)) => (unit, pc, b) = (u2, p2, b2),
                Err(e) => return (Err(e), u, p),
            }
        }
    }

    /// The running task parks (`park`) or, with none, its block ended; the
    /// next task by round-robin gets the processor (time passing until one
    /// can run). Returns where that task goes on.
    fn switch(
        &mut self,
        park: Option<Park>,
        unit: u32,
        pc: u32,
        bases: [u32; area::COUNT],
    ) -> Result<(u32, u32, [u32; area::COUNT]), ErrorKind> {
        let i = self
            .sched
            .pos(self.sched.cur)
            .ok_or_else(|| corrupt("the running task is not scheduled"))?;
        // a PAUSE round that began and ended in its PAUSE, reading nothing
        // that can change by itself: if every task does that, or waits for
        // another, nothing will ever change
        let quiet_round = self.sched.from_pause
            && !self.sched.noisy
            && matches!(
                park,
                Some(Park {
                    wait: Wait::Pause,
                    ..
                })
            );
        self.sched.quiet = if quiet_round { self.sched.quiet + 1 } else { 0 };
        let start = match park {
            Some(Park { wait, again }) => {
                let mut pc = pc;
                if again {
                    pc = pc.saturating_sub(1);
                    if let Some(op) = self.prog.units[unit as usize].code.get(pc as usize) {
                        self.count = self.count.saturating_sub(words(op));
                    }
                }
                let mut ctx = std::mem::take(&mut self.sched.tasks[i].ctx);
                self.swap_context(&mut ctx);
                let t = &mut self.sched.tasks[i];
                t.ctx = ctx;
                (t.unit, t.pc, t.bases, t.wait, t.at) = (unit, pc, bases, wait, pc_at(pc, again));
                i + 1
            }
            None => {
                let t = self.sched.tasks.remove(i);
                if let Some((g, k)) = t.block {
                    if let Some(gr) = self.sched.groups.iter_mut().find(|x| x.id == g) {
                        gr.ended[k as usize] = true;
                    }
                }
                // its statement-level QUANDs end with it
                self.monitors
                    .retain(|m| !(m.owner == t.id && m.motion.is_none()));
                // the ended block's stacks, empty but for what an error
                // left, become the spare context of the next task
                self.clear_context();
                i
            }
        };
        let spinning = self
            .sched
            .tasks
            .iter()
            .filter(|t| matches!(t.wait, Wait::Pause))
            .count();
        if quiet_round
            && self.sched.quiet >= spinning
            && self
                .sched
                .tasks
                .iter()
                .enumerate()
                .all(|(k, t)| matches!(t.wait, Wait::Pause) || !self.runnable(k))
            && !self.host.next_event().is_finite()
            && !self.next_monitor().is_finite()
        {
            return Err(self.deadlock());
        }
        let j = self.pick(start)?;
        let mut ctx = std::mem::take(&mut self.sched.tasks[j].ctx);
        self.swap_context(&mut ctx);
        let t = &mut self.sched.tasks[j];
        t.ctx = ctx;
        let (id, unit, pc, b) = (t.id, t.unit, t.pc, t.bases);
        let wait = std::mem::replace(&mut t.wait, Wait::Ready);
        self.sched.cur = id;
        self.sched.from_pause = matches!(wait, Wait::Pause);
        self.sched.noisy = false;
        if let Wait::Blocks(g) = wait {
            // its CODEBUT has ended: the statement after COFIN runs
            self.sched.groups.retain(|x| x.id != g);
            self.sched.queues.retain(|(k, _)| k.0 != g);
            if self.sched.tasks.len() == 1 {
                // the program's task alone again
                self.sched.tasks.clear();
                self.sched.cur = 0;
            }
        }
        self.sched.quantum_end = self.count.saturating_add(self.host.quantum());
        self.limit = self.event_limit();
        Ok((unit, pc, b))
    }

    /// The first task, by round-robin from position `start`, that can run;
    /// with none, time passes (the host's tasks and the monitors running)
    /// until one can. Nothing left to wait for is a deadlock.
    fn pick(&mut self, start: usize) -> Result<usize, ErrorKind> {
        let mut stalled = false;
        loop {
            self.sync_host()?;
            let n = self.sched.tasks.len();
            if n == 0 {
                return Err(corrupt("no background task to run"));
            }
            for k in 0..n {
                let j = (start + k) % n;
                if self.runnable(j) {
                    return Ok(j);
                }
            }
            let now = self.time();
            let next = self.host.next_event().min(self.next_monitor());
            if !next.is_finite() {
                return Err(self.deadlock());
            }
            if next > now {
                self.waited += next - now;
                stalled = false;
            } else if stalled {
                // an event due now that changed nothing: one word of time
                // passes, so the wait cannot spin at one instant
                self.waited += 1.0 / self.config.controller_ips;
            } else {
                stalled = true;
            }
            if self.time() > self.config.max_time {
                return Err(ErrorKind::MaxTime {
                    seconds: self.config.max_time,
                });
            }
            if let Some(code) = self.host.stop_requested() {
                return Err(ErrorKind::Stopped { code });
            }
        }
    }

    fn runnable(&self, j: usize) -> bool {
        let t = &self.sched.tasks[j];
        match &t.wait {
            Wait::Ready | Wait::Pause => true,
            Wait::Watch(w) => !self.host.watch_running(w),
            Wait::Blocks(g) => self
                .sched
                .group(*g)
                .is_none_or(|gr| gr.ended.iter().all(|&e| e)),
            Wait::Receive(key) => {
                let sender_ended = self
                    .sched
                    .group(key.0)
                    .is_none_or(|gr| gr.ended.get(key.1 as usize).copied().unwrap_or(true));
                sender_ended
                    || self
                        .sched
                        .queues
                        .iter()
                        .any(|(k, q)| k == key && !q.is_empty())
            }
            Wait::Taken(key, token) => !self.sched.queues.iter().any(|(k, q)| {
                k == key && q.iter().any(|m| matches!(m, Msg::Signal(s) if s == token))
            }),
        }
    }

    /// The deadlock error: every waiting task's line and what it waits for.
    fn deadlock(&mut self) -> ErrorKind {
        let mut waits = Vec::new();
        let mut first = None;
        for t in &self.sched.tasks {
            let u = &self.prog.units[t.unit as usize];
            let what = match &t.wait {
                Wait::Receive(k) => WaitFor::Message {
                    from: self.label(k.0, k.1),
                },
                Wait::Taken(k, _) => WaitFor::SignalTaken {
                    to: self.label(k.0, k.2),
                },
                Wait::Pause => WaitFor::Pause,
                Wait::Blocks(_) | Wait::Ready | Wait::Watch(_) => continue,
            };
            let task = match t.block {
                Some((g, k)) => self.label(g, k),
                None => "the program".to_string(),
            };
            let (line, col) = u.position(t.at as usize);
            let file = self
                .prog
                .sources
                .get(u.source as usize)
                .cloned()
                .unwrap_or_default();
            first.get_or_insert((t.unit, t.at + 1));
            waits.push(TaskWait {
                task,
                file,
                line,
                col,
                what,
            });
        }
        if let Some(f) = first {
            self.fault = Some(f);
        }
        ErrorKind::Deadlock { waits }
    }

    fn label(&self, g: u32, k: u32) -> String {
        self.sched
            .group(g)
            .and_then(|gr| gr.labels.get(k as usize))
            .filter(|l| !l.is_empty())
            .cloned()
            .unwrap_or_else(|| format!("block {}", k + 1))
    }

    /// `CODEBUT … COFIN` met by the running task: one task per block
    /// (branch `starts[k]` of `unit`, with the unit's bases `b`), placed
    /// right after it in the round-robin; it waits for them.
    pub(super) fn cobegin(
        &mut self,
        unit: u32,
        starts: &[u32],
        labels: &[String],
        b: &[u32; area::COUNT],
    ) -> Result<(), ErrorKind> {
        if self.in_monitor {
            return Err(ErrorKind::NotAvailable {
                what: "a CODEBUT inside a QUAND's statement".into(),
            });
        }
        if starts.is_empty() {
            return Ok(());
        }
        if !self.sched.on() {
            // the program's task becomes one of several
            self.sched.cur = 0;
            self.sched.tasks.push(Task {
                id: 0,
                ctx: Context::default(),
                unit,
                pc: 0,
                bases: *b,
                wait: Wait::Ready,
                at: 0,
                block: None,
            });
        }
        let g = self.sched.fresh();
        self.sched.groups.push(Group {
            id: g,
            parent: self.sched.cur,
            labels: labels.to_vec(),
            ended: vec![false; starts.len()],
        });
        let i = self.sched.pos(self.sched.cur).unwrap_or(0);
        let mut children = Vec::with_capacity(starts.len());
        for (k, &start) in starts.iter().enumerate() {
            let id = self.sched.fresh();
            children.push(Task {
                id,
                ctx: Context::default(),
                unit,
                pc: start,
                bases: *b,
                wait: Wait::Ready,
                at: start,
                block: Some((g, k as u32)),
            });
        }
        self.sched.tasks.splice(i + 1..i + 1, children);
        self.sched.parking = Some(Park::after(Wait::Blocks(g)));
        Ok(())
    }

    /// The CODEBUT and block indices a block name means for the running
    /// task: the running block's own CODEBUT first, then those around it
    /// (the sender is then the enclosing block the running task is in).
    fn resolve(&self, stmt: &'static str, name: &str) -> Result<(u32, u32, u32), ErrorKind> {
        let none = || ErrorKind::NoBlock {
            stmt,
            name: name.to_string(),
        };
        let mut id = self.sched.cur;
        loop {
            let t = self
                .sched
                .tasks
                .iter()
                .find(|t| t.id == id)
                .ok_or_else(none)?;
            let (g, me) = t.block.ok_or_else(none)?;
            let gr = self.sched.group(g).ok_or_else(none)?;
            if let Some(k) = gr
                .labels
                .iter()
                .position(|l| !l.is_empty() && l.eq_ignore_ascii_case(name))
            {
                return Ok((g, me, k as u32));
            }
            id = gr.parent;
        }
    }

    /// `ENVOYER e A name` (the value of type `ty` on its stack) or `ENVOYER
    /// SIGNAL A name` (`ty` `None`: the task waits until it is taken).
    pub(super) fn send(&mut self, name: &str, ty: Option<Type>) -> Result<(), ErrorKind> {
        let (g, me, to) = self.resolve("ENVOYER", name)?;
        let ended = self
            .sched
            .group(g)
            .is_none_or(|gr| gr.ended.get(to as usize).copied().unwrap_or(true));
        if ended {
            return Err(ErrorKind::ReceiverEnded {
                name: name.to_string(),
            });
        }
        let msg = match ty {
            None => Msg::Signal(self.sched.fresh() as u64),
            Some(Type::Int) => Msg::Value(Read::I(self.s.pop().ok_or_else(underflow)? as i64)),
            Some(Type::Real) => {
                Msg::Value(Read::R(f64::from_bits(self.s.pop().ok_or_else(underflow)?)))
            }
            Some(Type::Bool) => Msg::Value(Read::B(self.s.pop().ok_or_else(underflow)? != 0)),
            Some(Type::Vec) => Msg::Value(Read::V(self.vs.pop().ok_or_else(underflow)?)),
            Some(Type::Trsf | Type::Frame) => {
                Msg::Value(Read::T(self.ts.pop().ok_or_else(underflow)?))
            }
            Some(Type::File) => return Err(corrupt("a file sent as a message")),
        };
        let key = (g, me, to);
        if let Msg::Signal(token) = msg {
            if self.in_monitor {
                return Err(self.wait_in_monitor());
            }
            self.sched.parking = Some(Park::after(Wait::Taken(key, token)));
        }
        self.sched.queue(key).push_back(msg);
        Ok(())
    }

    /// `RECEVOIR v DE name` (the address of v, of type `ty`, on the address
    /// stack) or `RECEVOIR SIGNAL DE name`: takes the oldest message from
    /// that block, or waits for one (the statement runs again then).
    pub(super) fn receive(
        &mut self,
        name: &str,
        ty: Option<Type>,
        unit: u32,
        pc: u32,
        b: &[u32; area::COUNT],
    ) -> Result<(), ErrorKind> {
        let (g, me, from) = self.resolve("RECEVOIR", name)?;
        let key = (g, from, me);
        let Some(msg) = self.sched.queue(key).pop_front() else {
            let ended = self
                .sched
                .group(g)
                .is_none_or(|gr| gr.ended.get(from as usize).copied().unwrap_or(true));
            if ended {
                return Err(ErrorKind::SenderEnded {
                    name: name.to_string(),
                });
            }
            if self.in_monitor {
                return Err(self.wait_in_monitor());
            }
            self.sched.parking = Some(Park::again(Wait::Receive(key)));
            return Ok(());
        };
        let mismatch = |sent| ErrorKind::MessageType {
            from: name.to_string(),
            sent,
            wanted: wanted_word(ty),
        };
        let (v, t) = match (msg, ty) {
            (Msg::Signal(_), None) => return Ok(()),
            (Msg::Signal(_), Some(_)) => return Err(mismatch("SIGNAL")),
            (Msg::Value(v), None) => return Err(mismatch(type_word(&v))),
            (Msg::Value(v), Some(t)) => (v, t),
        };
        // only ENTIER → REEL and TRSF ↔ REPERE are implicit (lm.md §3)
        match (v, t) {
            (Read::I(x), Type::Int) => self.s.push(x as u64),
            (Read::I(x), Type::Real) => self.s.push((x as f64).to_bits()),
            (Read::R(x), Type::Real) => self.s.push(x.to_bits()),
            (Read::B(x), Type::Bool) => self.s.push(x as u64),
            (Read::V(x), Type::Vec) => self.vs.push(x),
            (Read::T(x), Type::Trsf | Type::Frame) => self.ts.push(x),
            (v, _) => return Err(mismatch(type_word(&v))),
        }
        let count = self.count;
        self.slow(Op::StInd(t), unit, pc, b, count)?;
        Ok(())
    }

    /// A QUAND's statement keeps the processor until it ends (lm.md §9): it
    /// cannot wait for another task.
    fn wait_in_monitor(&self) -> ErrorKind {
        ErrorKind::NotAvailable {
            what: "a wait for a message (RECEVOIR on an empty queue, ENVOYER SIGNAL) in a QUAND's statement".into(),
        }
    }

    /// The top of the innermost activation of every parked task, per area:
    /// a returning call of the running task frees its locals only down to
    /// there (the tasks' activations interleave in the memory areas; a
    /// frame freed under another task's is freed with that one's).
    pub(super) fn floor_of_others(&self, b: &mut [u32; area::COUNT]) {
        for t in self.sched.tasks.iter().filter(|t| t.id != self.sched.cur) {
            let u = &self.prog.units[t.unit as usize];
            for (a, x) in b.iter_mut().enumerate() {
                let mut top = t.bases[a] + u.locals[a] + u.elems[a];
                if a == area::FILE {
                    top += u.files.len() as u32;
                }
                *x = (*x).max(top);
            }
        }
    }
}

/// The op index a task waits at: `pc` is that op when it runs again, one
/// past it otherwise.
fn pc_at(pc: u32, again: bool) -> u32 {
    if again {
        pc
    } else {
        pc.saturating_sub(1)
    }
}
