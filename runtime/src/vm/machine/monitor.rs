//! The monitor tasks (thesis ch. 2 §3.4, lm.md §9): each JUSQUA and QUAND
//! runs its condition's block — in the same linked image, with the bases of
//! the unit that started it — in a context of its own (operand stacks and
//! call stack), swapped into the machine's fields for one evaluation and
//! out again, so that the dispatch loop never indexes a context. Monitors
//! outrank the motion tasks and the background task: JUSQUA monitors first,
//! then QUAND monitors, each in the order they started. An evaluation runs
//! to its end (monitors do not pre-empt each other); the background task is
//! interrupted only between instructions, at its checkpoints.

use super::*;

/// A task's own stacks, the ECRIRE line it is building and its ECRIRE /
/// LIRE file selections: the background task's are in the machine's fields
/// while it runs, a monitor's while it evaluates.
#[derive(Debug, Default)]
pub(super) struct Context {
    s: Vec<u64>,
    vs: Vec<Vec3>,
    ts: Vec<Iso3>,
    adr: Vec<u32>,
    sts: Vec<StateArg>,
    calls: Vec<Activation>,
    line: Vec<u8>,
    out_file: Option<u32>,
    in_file: Option<u32>,
}

impl Context {
    fn clear(&mut self) {
        self.s.clear();
        self.vs.clear();
        self.ts.clear();
        self.adr.clear();
        self.sts.clear();
        self.calls.clear();
        self.line.clear();
        self.out_file = None;
        self.in_file = None;
    }
}

/// Why a fired QUAND's statement gave the processor back, and how it
/// goes on.
#[derive(Debug)]
pub(super) struct Suspend {
    wake: Wake,
    /// the physical statement found its robot busy: it is handed again
    redo: bool,
}

#[derive(Clone, Copy, Debug)]
enum Wake {
    /// the task (a robot's motion, its tool action, a request) is at rest
    Task(Watch),
    /// the clock reaches this instant [s] (the next round of a PAUSE)
    At(f64),
}

impl Suspend {
    /// Waits for the task `watch` names, then goes on after the statement.
    pub(super) fn after(watch: Watch) -> Suspend {
        Suspend {
            wake: Wake::Task(watch),
            redo: false,
        }
    }

    /// Waits for the task `watch` names, then hands the statement again.
    pub(super) fn redo(watch: Watch) -> Suspend {
        Suspend {
            wake: Wake::Task(watch),
            redo: true,
        }
    }

    /// Goes on at instant `t` [s].
    pub(super) fn until(t: f64) -> Suspend {
        Suspend {
            wake: Wake::At(t),
            redo: false,
        }
    }
}

/// A fired QUAND's statement that waits: its stacks (its call stack too,
/// when it waits inside a procedure the statement called) and where it
/// goes on: the unit, op and bases of its innermost activation.
#[derive(Debug)]
pub(super) struct Resume {
    ctx: Context,
    unit: u32,
    pc: u32,
    bases: [u32; area::COUNT],
    wake: Wake,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// `JUSQUA c`: stops the motion when c is true
    Until,
    /// `QUAND c => s`: runs s once when c is true
    When,
}

/// One monitor task: ENDORMI until its clock reaches `next`, then PRET.
#[derive(Debug)]
pub(super) struct Monitor {
    pub(super) kind: Kind,
    /// the motion it belongs to: the robot (1-based) and the motion's number
    /// ([`Host::motion_of`]); `None` for a statement-level QUAND
    pub(super) motion: Option<(u32, Option<u64>)>,
    /// which of that robot's tasks it watches: its motion, or its tool
    /// action (a tool action has no motion number: it lives while the
    /// tool acts)
    pub(super) task: WatchedTask,
    /// a statement-level QUAND's label (ACTIVER / DESACTIVER)
    pub(super) label: String,
    /// the background task's call depth when it started: it ends with that
    /// unit's activation
    pub(super) depth: usize,
    /// the background task that started it (a CODEBUT block's
    /// statement-level QUANDs end with the block)
    pub(super) owner: super::tasks::TaskId,
    /// the unit, op index and bases of its block
    pub(super) unit: u32,
    pub(super) block: u32,
    pub(super) bases: [u32; area::COUNT],
    /// the statement's line (watchdog, `stopped_by`)
    pub(super) line: u32,
    /// [s]
    pub(super) period: f64,
    /// when the next evaluation is due [s]
    pub(super) next: f64,
    /// the watchdog has already warned
    pub(super) late: bool,
    /// DESACTIVER'd: its evaluations are skipped
    pub(super) active: bool,
    /// fired, its statement waiting (a blocking motion or tool action, a
    /// PAUSE): it goes on from there when it wakes
    pub(super) resume: Option<Box<Resume>>,
}

impl Monitor {
    /// The watch of the task it belongs to (`None` for a statement-level
    /// QUAND).
    pub(super) fn watch(&self) -> Option<Watch> {
        self.motion.map(|(robot, _)| Watch {
            robot,
            period: self.period,
            task: self.task,
        })
    }
}

impl Machine<'_> {
    /// Swaps the running task's stacks with `ctx`.
    pub(super) fn swap_context(&mut self, ctx: &mut Context) {
        std::mem::swap(&mut self.s, &mut ctx.s);
        std::mem::swap(&mut self.vs, &mut ctx.vs);
        std::mem::swap(&mut self.ts, &mut ctx.ts);
        std::mem::swap(&mut self.adr, &mut ctx.adr);
        std::mem::swap(&mut self.sts, &mut ctx.sts);
        std::mem::swap(&mut self.calls, &mut ctx.calls);
        std::mem::swap(&mut self.line, &mut ctx.line);
        std::mem::swap(&mut self.out_file, &mut ctx.out_file);
        std::mem::swap(&mut self.in_file, &mut ctx.in_file);
    }

    /// Empties the running task's stacks, keeping their storage (the
    /// fields `Context` holds, as `Context::clear` does for a kept one).
    pub(super) fn clear_context(&mut self) {
        self.s.clear();
        self.vs.clear();
        self.ts.clear();
        self.adr.clear();
        self.sts.clear();
        self.calls.clear();
        self.line.clear();
        self.out_file = None;
        self.in_file = None;
    }

    /// A new monitor, first evaluated at once. A statement-level QUAND met
    /// again while it still runs is restarted (with the values its guard's
    /// variables have now).
    pub(super) fn start_monitor(&mut self, m: Monitor) -> Result<(), ErrorKind> {
        // a QUAND's statement may start monitors (they end with the unit
        // the QUAND belongs to), not a condition or a procedure it calls
        if self.in_monitor && !(self.may_suspend() && self.calls.is_empty()) {
            return Err(ErrorKind::NotAvailable {
                what: "a JUSQUA or QUAND in a condition, or in a procedure called from a QUAND's statement"
                    .into(),
            });
        }
        self.monitors.retain(|o| {
            !(o.block == m.block && o.unit == m.unit && o.depth == m.depth && o.owner == m.owner)
        });
        self.monitors.push(m);
        Ok(())
    }

    /// Whether the running task may give the processor back to wait: a
    /// fired QUAND's statement, or a procedure or function it called (the
    /// call frames of the tasks then interleave in the memory areas:
    /// [`Machine::floor_of_monitors`]).
    pub(super) fn may_suspend(&self) -> bool {
        self.in_monitor && self.fired
    }

    /// A call of `unit` whose activation has the bases `b` returns: it frees
    /// its locals only down to the top of the innermost activation of every
    /// QUAND waiting inside a procedure, and, returning in a monitor, not at
    /// all in an area where something lies above its own frame (the
    /// background task may have called a unit since the monitor's call
    /// began). A frame not freed is freed with the first one under it that
    /// is (as the CODEBUT blocks' frames, `Machine::floor_of_others`).
    pub(super) fn floor_of_monitors(&self, unit: u32, b: &mut [u32; area::COUNT]) {
        let top = |u: u32, bases: &[u32; area::COUNT], a: usize| {
            let u = &self.prog.units[u as usize];
            let mut top = bases[a] + u.locals[a] + u.elems[a];
            if a == area::FILE {
                top += u.files.len() as u32;
            }
            top
        };
        let own = *b;
        for r in self.monitors.iter().filter_map(|m| m.resume.as_deref()) {
            if r.ctx.calls.is_empty() {
                // waiting in the statement itself: its frame is its unit's
                continue;
            }
            for (a, x) in b.iter_mut().enumerate() {
                *x = (*x).max(top(r.unit, &r.bases, a));
            }
        }
        if self.in_monitor {
            let tops = self.bases_now();
            for (a, x) in b.iter_mut().enumerate() {
                if tops[a] > top(unit, &own, a) {
                    *x = tops[a];
                }
            }
        }
    }

    /// The unit depth the monitors a statement starts end with: the
    /// background task's call depth, or the depth of the QUAND whose
    /// statement starts them.
    pub(super) fn task_depth(&self) -> usize {
        if self.in_monitor {
            self.monitor_depth
        } else {
            self.calls.len()
        }
    }

    /// Whether a monitor's clock is at `now` (a sample of simulated time
    /// reached by the sum of two clocks may be an ulp short), or, for a
    /// waiting statement, whether what it waits for has come.
    fn is_due(&self, m: &Monitor, now: f64) -> bool {
        match m.resume.as_deref().map(|r| r.wake) {
            Some(Wake::At(t)) => t <= now + 1e-9 * m.period,
            Some(Wake::Task(w)) => !self.host.watch_running(&w),
            None => m.active && m.next <= now + 1e-9 * m.period,
        }
    }

    /// The ready monitor of highest priority now.
    fn due_monitor(&self) -> Option<usize> {
        let now = self.time();
        let first = |k: Kind| {
            self.monitors
                .iter()
                .position(|m| m.kind == k && self.is_due(m, now))
        };
        first(Kind::Until).or_else(|| first(Kind::When))
    }

    /// When the next monitor is due [s] (∞: none). A statement waiting for
    /// a task is looked at after each of the host's activations.
    pub(super) fn next_monitor(&self) -> f64 {
        self.monitors
            .iter()
            .filter_map(|m| match m.resume.as_deref().map(|r| r.wake) {
                Some(Wake::At(t)) => Some(t),
                Some(Wake::Task(w)) if self.host.watch_running(&w) => Some(self.host.next_event()),
                Some(Wake::Task(_)) => Some(self.time()),
                None => m.active.then_some(m.next),
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Ends the monitors of motions that have ended.
    pub(super) fn reap(&mut self) {
        let host = &*self.host;
        self.monitors.retain(|m| match (m.motion, m.watch()) {
            (Some(_), Some(w)) if m.task == WatchedTask::Tool => host.watch_running(&w),
            (Some((r, seg)), _) => seg.is_some() && host.motion_of(r) == seg,
            _ => true,
        });
    }

    /// Runs every monitor due by now, by priority, each evaluation to its
    /// end, the motion tasks brought up to each evaluation's end.
    pub(super) fn run_monitors(&mut self) -> Result<(), ErrorKind> {
        if self.in_monitor || self.monitors.is_empty() {
            return Ok(());
        }
        self.reap();
        while let Some(i) = self.due_monitor() {
            let mut m = self.monitors.remove(i);
            if self.evaluate(&mut m)? {
                self.monitors.insert(i, m);
            }
            self.host.advance(self.time())?;
            self.refresh_robots();
            if self.time() > self.config.max_time {
                return Err(ErrorKind::MaxTime {
                    seconds: self.config.max_time,
                });
            }
            self.reap();
        }
        self.limit = self.event_limit();
        Ok(())
    }

    /// One evaluation of monitor `m` (thesis ch. 2 §3.4: its clock reset,
    /// its block interpreted, the action stopped when the condition holds);
    /// returns whether it lives on.
    fn evaluate(&mut self, m: &mut Monitor) -> Result<bool, ErrorKind> {
        let due = m.next;
        // a fired QUAND whose statement waited goes on where it was
        let resumed = m.resume.take();
        let again = resumed.is_some();
        let (mut ctx, start_unit, start, start_bases) = match resumed {
            Some(r) => (r.ctx, r.unit, r.pc, r.bases),
            None => (std::mem::take(&mut self.spare), m.unit, m.block, m.bases),
        };
        self.swap_context(&mut ctx);
        self.in_monitor = true;
        self.outcome = again.then_some(true);
        self.fired = again;
        self.monitor_depth = m.depth;
        self.monitor_period = m.period;
        // the monitor's words are the processor's time, but not the
        // background task's counter: they go to `waited`
        let count = self.count;
        // it runs for the task that started it (the block its ENVOYER and
        // RECEVOIR speak for), whichever task the processor was with
        let task = std::mem::replace(&mut self.sched.cur, m.owner);
        let (result, unit, pc, bases) = self.exec::<false>(start_unit, start, start_bases);
        self.sched.cur = task;
        let words = self.count - count;
        self.count = count;
        self.monitor_words += words;
        self.waited += words as f64 / self.config.controller_ips;
        self.in_monitor = false;
        self.swap_context(&mut ctx);
        let suspend = self.suspend.take();
        if let Err(e) = result {
            self.fault = Some((unit, pc));
            return Err(e);
        }
        if let Some(s) = suspend {
            // its statement waits: the monitor keeps its stacks and goes
            // on from the op after the wait (or from the physical statement
            // again when its robot was busy); other tasks run meanwhile
            let pc = if s.redo { pc - 1 } else { pc };
            m.resume = Some(Box::new(Resume {
                ctx,
                unit,
                pc,
                bases,
                wake: s.wake,
            }));
            return Ok(true);
        }
        ctx.clear();
        self.spare = ctx;
        let value = self
            .outcome
            .take()
            .ok_or_else(|| corrupt("a monitor's block ended without its test"))?;
        let now = self.time();
        match m.kind {
            Kind::Until if value => {
                let took = match m.watch() {
                    Some(w) => self.host.watch_stop(&w, m.line, now)?,
                    None => 0.0,
                };
                self.waited += took;
                self.refresh_robots();
                return Ok(false);
            }
            // fires once
            Kind::When if self.fired => return Ok(false),
            _ => {}
        }
        m.next = due + m.period;
        if now > m.next {
            // the watchdog (thesis ch. 2 §3.5): one warning per monitor
            if !m.late {
                let source = self.prog.units[m.unit as usize].source as usize;
                let file = self.prog.sources.get(source).cloned().unwrap_or_default();
                let what = match m.kind {
                    Kind::Until => "the stop condition",
                    Kind::When => "the QUAND condition",
                };
                self.host.watchdog(
                    &file,
                    m.line,
                    format!(
                        "{what} is evaluated every {:.6} s, not every {:.6} s: one evaluation takes longer",
                        now - due,
                        m.period
                    ),
                );
                m.late = true;
            }
            m.next = now;
        }
        Ok(true)
    }

    /// The end of a condition's evaluation (STOPTEST) with its value, or the
    /// end of a fired QUAND's statement.
    pub(super) fn stop_test(&mut self) -> Result<Flow, ErrorKind> {
        if !self.in_monitor {
            // the end of a CODEBUT block
            if self.sched.in_block() {
                return Ok(Flow::End);
            }
            return Err(corrupt("STOPTEST outside a monitor"));
        }
        if !self.fired {
            self.outcome = Some(self.s.pop().ok_or_else(underflow)? != 0);
        }
        Ok(Flow::End)
    }

    /// A QUAND's guard evaluated (WHENTEST): false ends the evaluation; true
    /// fires the monitor, whose statement runs next.
    pub(super) fn when_test(&mut self) -> Result<Flow, ErrorKind> {
        if !self.in_monitor {
            return Err(corrupt("WHENTEST outside a monitor"));
        }
        let value = self.s.pop().ok_or_else(underflow)? != 0;
        self.outcome = Some(value);
        if value {
            self.fired = true;
            Ok(Flow::Next)
        } else {
            Ok(Flow::End)
        }
    }

    /// The background task waits until the task `watch` names (a robot's
    /// motion or its tool action) is at rest; the monitors get their turns
    /// meanwhile (not inside a monitor, which keeps the processor until its
    /// statement ends).
    pub(super) fn hold(&mut self, watch: Watch) -> Result<(), ErrorKind> {
        loop {
            self.run_monitors()?;
            if !self.host.watch_running(&watch) {
                break;
            }
            let next = if self.in_monitor {
                f64::INFINITY
            } else {
                self.next_monitor()
            };
            let now = self.time();
            let reached = self.host.watch_wait_until(&watch, next)?;
            if reached > now {
                self.waited += reached - now;
            }
            self.refresh_robots();
            if self.time() > self.config.max_time {
                return Err(ErrorKind::MaxTime {
                    seconds: self.config.max_time,
                });
            }
        }
        if !self.in_monitor {
            self.reap();
        }
        self.limit = self.event_limit();
        Ok(())
    }

    /// A unit's activation has ended (the call depth is now `depth`): its
    /// monitors end with it (their blocks read its variables).
    pub(super) fn end_unit_monitors(&mut self, depth: usize) {
        if !self.in_monitor {
            let owner = self.sched.cur;
            self.monitors
                .retain(|m| m.owner != owner || m.depth <= depth);
        }
    }

    /// The program has ended: its statement-level QUANDs end with it; the
    /// monitors of the motions it left running go on until those end.
    pub(super) fn finish_monitors(&mut self) -> Result<(), ErrorKind> {
        // a QUAND whose statement is under way finishes it, as the motions
        // the program left running do
        self.monitors
            .retain(|m| m.motion.is_some() || m.resume.is_some());
        self.reap();
        while let Some(m) = self.monitors.first() {
            let wake = m.resume.as_deref().map(|r| r.wake);
            match (m.watch(), wake) {
                (_, Some(Wake::Task(w))) | (Some(w), None) => self.hold(w)?,
                (_, Some(Wake::At(t))) => {
                    // nothing else runs: the clock goes to its next round
                    let now = self.time();
                    if t > now {
                        self.waited += t - now;
                    }
                    self.host.advance(self.time())?;
                    self.refresh_robots();
                    self.run_monitors()?;
                    if self.time() > self.config.max_time {
                        return Err(ErrorKind::MaxTime {
                            seconds: self.config.max_time,
                        });
                    }
                }
                (None, None) => break,
            }
            self.monitors
                .retain(|m| m.motion.is_some() || m.resume.is_some());
            self.reap();
        }
        Ok(())
    }

    /// `ACTIVER lbl` / `DESACTIVER lbl`: the running QUAND of that label in
    /// this unit; none (not met yet, fired or ended): nothing to do.
    pub(super) fn enable(&mut self, unit: u32, name: &str, on: bool) {
        let now = self.time();
        for m in self
            .monitors
            .iter_mut()
            .filter(|m| m.motion.is_none() && m.unit == unit && m.label.eq_ignore_ascii_case(name))
        {
            if on && !m.active && m.next < now {
                // its clock kept running: the next instant of its grid
                m.next += ((now - m.next) / m.period).ceil() * m.period;
            }
            m.active = on;
        }
        self.limit = self.event_limit();
    }
}
