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

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// `JUSQUA c`: stops the motion when c is true
    Until,
    /// `QUAND c => s`: runs s once when c is true
    When,
}

/// One monitor task: ENDORMI until its clock reaches `next`, then PRET.
#[derive(Clone, Debug)]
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
    fn swap_context(&mut self, ctx: &mut Context) {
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

    /// A new monitor, first evaluated at once. A statement-level QUAND met
    /// again while it still runs is restarted (with the values its guard's
    /// variables have now).
    pub(super) fn start_monitor(&mut self, m: Monitor) -> Result<(), ErrorKind> {
        if self.in_monitor {
            return Err(ErrorKind::NotAvailable {
                what: "a JUSQUA or QUAND inside a QUAND's statement".into(),
            });
        }
        self.monitors
            .retain(|o| !(o.block == m.block && o.unit == m.unit && o.depth == m.depth));
        self.monitors.push(m);
        Ok(())
    }

    /// Whether a monitor's clock is at `now` (a sample of simulated time
    /// reached by the sum of two clocks may be an ulp short).
    fn is_due(m: &Monitor, now: f64) -> bool {
        m.active && m.next <= now + 1e-9 * m.period
    }

    /// The ready monitor of highest priority now.
    fn due_monitor(&self) -> Option<usize> {
        let now = self.time();
        let first = |k: Kind| {
            self.monitors
                .iter()
                .position(|m| m.kind == k && Self::is_due(m, now))
        };
        first(Kind::Until).or_else(|| first(Kind::When))
    }

    /// When the next monitor is due [s] (∞: none).
    pub(super) fn next_monitor(&self) -> f64 {
        self.monitors
            .iter()
            .filter(|m| m.active)
            .map(|m| m.next)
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
        let mut ctx = std::mem::take(&mut self.spare);
        self.swap_context(&mut ctx);
        self.in_monitor = true;
        self.outcome = None;
        self.fired = false;
        // the monitor's words are the processor's time, but not the
        // background task's counter: they go to `waited`
        let count = self.count;
        let (result, unit, pc) = self.exec(m.unit, m.block, m.bases);
        let words = self.count - count;
        self.count = count;
        self.monitor_words += words;
        self.waited += words as f64 / self.config.controller_ips;
        self.in_monitor = false;
        self.swap_context(&mut ctx);
        ctx.clear();
        self.spare = ctx;
        if let Err(e) = result {
            self.fault = Some((unit, pc));
            return Err(e);
        }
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
            self.monitors.retain(|m| m.depth <= depth);
        }
    }

    /// The program has ended: its statement-level QUANDs end with it; the
    /// monitors of the motions it left running go on until those end.
    pub(super) fn finish_monitors(&mut self) -> Result<(), ErrorKind> {
        self.monitors.retain(|m| m.motion.is_some());
        self.reap();
        while let Some(watch) = self.monitors.first().and_then(Monitor::watch) {
            self.hold(watch)?;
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
