//! Physical statements and sensors: the operands popped and handed to the
//! host, the monitors of a motion started, the robots' state frames brought
//! up to date.

use super::monitor::{Kind, Monitor};
use super::tasks::{Park, Wait};
use super::*;

impl Machine<'_> {
    /// Gives the host's tasks and the due monitors their turn up to the
    /// running task's clock and brings the robots' state frames up to date.
    pub(super) fn sync_host(&mut self) -> Result<(), ErrorKind> {
        self.host.advance(self.time())?;
        self.refresh_robots();
        self.run_monitors()?;
        self.limit = self.event_limit();
        Ok(())
    }

    pub(super) fn refresh_robots(&mut self) {
        for r in 1..=self.config.robots.len() as u32 {
            if let Some(p) = self.host.robot_pose(r) {
                self.world.move_robot(r, p);
            }
        }
    }

    /// The table file of a `SUIVANT` motion (`SUIVANT "path"` or the
    /// FICHIER variable of `SUIVANT f`), resolved by the file policy; `None`
    /// for any other statement.
    pub(super) fn table_path(
        &self,
        d: &MotionDesc,
    ) -> Result<Option<std::path::PathBuf>, ErrorKind> {
        let Statement::Move(Motion::Follow(table)) = &d.kind else {
            return Ok(None);
        };
        let path = match table {
            Table::Path(p) => p.clone(),
            Table::File(name) => match self
                .files
                .iter()
                .rev()
                .find(|f| f.decl.name.eq_ignore_ascii_case(name))
            {
                Some(f) => f.decl.path.clone(),
                None => name.to_ascii_lowercase(),
            },
        };
        self.policy.resolve(&path).map(Some)
    }

    /// Pops a physical statement's operands, hands it to the host, starts
    /// the monitors of the motion it left running (JUSQUA, QUAND) and waits
    /// for that motion unless SANS ATTENTE; the parallel statements QUAND,
    /// ACTIVER and DESACTIVER are the VM's own.
    pub(super) fn physical(
        &mut self,
        unit: u32,
        pc: u32,
        d: u32,
        b: &[u32; area::COUNT],
    ) -> Result<(), ErrorKind> {
        // the motions already under way have reached now: the operands'
        // frames are read where the robots are
        self.sync_host()?;
        let prog = self.prog;
        let u = &prog.units[unit as usize];
        let m = &u.motions[d as usize];
        let (line, _) = u.position(pc.saturating_sub(1) as usize);
        let block = |k: u32| {
            u.blocks
                .get(d as usize)
                .and_then(|bs| bs.get(k as usize))
                .copied()
                .ok_or_else(|| corrupt("a condition without its block"))
        };
        match &m.kind {
            Statement::When { label } => {
                let m = Monitor {
                    kind: Kind::When,
                    motion: None,
                    task: WatchedTask::Motion,
                    label: label.clone(),
                    depth: self.task_depth(),
                    owner: self.sched.cur,
                    unit,
                    block: block(0)?,
                    bases: *b,
                    line,
                    period: self.host.monitor_period(),
                    next: self.time(),
                    late: false,
                    active: true,
                    resume: None,
                };
                self.start_monitor(m)?;
                self.run_monitors()?;
                self.limit = self.event_limit();
                return Ok(());
            }
            Statement::Enable { name } | Statement::Disable { name } => {
                let on = matches!(m.kind, Statement::Enable { .. });
                self.enable(unit, name, on);
                self.run_monitors()?;
                return Ok(());
            }
            Statement::Cobegin { labels } => {
                let starts = u.blocks.get(d as usize).map_or(&[][..], |v| &v[..]);
                return self.cobegin(unit, starts, labels, b);
            }
            Statement::Send { to, ty } => return self.send(to, *ty),
            Statement::Receive { from, ty } => return self.receive(from, *ty, unit, pc, b),
            _ => {}
        }
        self.before_work(WorkKind::Action, unit, pc, Some(m))?;
        let [ns, nv, nt, na] = m.pops.map(|n| n as usize);
        let take = |len: usize, n: usize| len.checked_sub(n).ok_or_else(underflow);
        let s0 = take(self.s.len(), ns)?;
        let v0 = take(self.vs.len(), nv)?;
        let t0 = take(self.ts.len(), nt)?;
        let a0 = take(self.adr.len(), na)?;
        let scalars: Vec<f64> = self.s[s0..].iter().map(|&b| f64::from_bits(b)).collect();
        let n = self.world.len();
        let table = self.table_path(m)?;
        let took = loop {
            let mut frames = Vec::with_capacity(na);
            let mut frame_poses = Vec::with_capacity(na);
            for &a in &self.adr[a0..] {
                if a >= n {
                    return Err(corrupt("address outside memory"));
                }
                frames.push(self.world.robot_of(a));
                frame_poses.push(self.world.pose(a).ok());
            }
            let request = PhysicalRequest {
                desc: m,
                scalars: &scalars,
                vectors: &self.vs[v0..],
                transforms: &self.ts[t0..],
                frames: &frames,
                frame_poses: &frame_poses,
                table: table.clone(),
                line,
                now: self.time(),
            };
            let took = self.host.physical(&request)?;
            // the robot still runs its last motion: wait for it here, the
            // monitors getting their turns, then hand the statement again
            match self.host.busy() {
                Some(watch) if self.may_suspend() => {
                    // in a QUAND's statement: its monitor waits, the
                    // statement handed again when it goes on
                    self.suspend = Some(super::monitor::Suspend::redo(watch));
                    return Ok(());
                }
                // a CODEBUT block gives up the processor and hands the
                // statement again when it resumes
                Some(watch) if self.sched.on() && !self.in_monitor => {
                    self.sched.parking = Some(Park::again(Wait::Watch(watch)));
                    return Ok(());
                }
                Some(watch) => self.hold(watch)?,
                None => break took,
            }
        };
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
            return Ok(());
        };
        // a new motion of the robot ends the monitors of its last one
        self.reap();
        let motion = Some((watch.robot, self.host.motion_of(watch.robot)));
        let (depth, now, owner) = (self.task_depth(), self.time(), self.sched.cur);
        let monitor = |kind, block| Monitor {
            kind,
            motion,
            task: watch.task,
            label: String::new(),
            depth,
            owner,
            unit,
            block,
            bases: *b,
            line,
            period: watch.period,
            next: now,
            late: false,
            active: true,
            resume: None,
        };
        let mut started = Vec::new();
        if let Some(k) = m.until {
            started.push(monitor(Kind::Until, block(k)?));
        }
        for &k in &m.when {
            started.push(monitor(Kind::When, block(k)?));
        }
        for mon in started {
            self.start_monitor(mon)?;
        }
        if m.no_wait {
            self.run_monitors()?;
            self.limit = self.event_limit();
            Ok(())
        } else if self.may_suspend() {
            self.suspend = Some(super::monitor::Suspend::after(watch));
            Ok(())
        } else if self.sched.on() && !self.in_monitor {
            // a CODEBUT block waits parked: the other blocks run meanwhile
            self.run_monitors()?;
            self.sched.parking = Some(Park::after(Wait::Watch(watch)));
            Ok(())
        } else {
            self.hold(watch)
        }
    }

    /// After a LIER or DELIER: tells the host which robot now carries each
    /// named frame of the solids of `frames` (it attaches or releases the
    /// simulated objects of those names).
    pub(super) fn tell_carried(&mut self, unit: u32, bases: &[u32; area::COUNT], frames: &[u32]) {
        let mut seen: Vec<u32> = Vec::new();
        for &f in frames {
            if seen.contains(&f) {
                continue;
            }
            let solid = self.world.solid(f);
            let robot = self.world.robot_of(f);
            for g in solid {
                if seen.contains(&g) {
                    continue;
                }
                seen.push(g);
                if g >= self.g0 {
                    let name = self.frame_name(unit, bases, g);
                    self.host.frame_carried(&name, robot);
                }
            }
        }
    }

    pub(super) fn robot_frame(&self, i: i64) -> Result<u32, ErrorKind> {
        let n = self.config.robots.len();
        if i < 1 || i as usize > n {
            return Err(ErrorKind::NoRobot { index: i, count: n });
        }
        Ok(i as u32)
    }

    pub(super) fn sensor(&mut self, s: Sensor, args: [i64; 2]) -> Result<(), ErrorKind> {
        // a PAUSE guard that reads the world or the clock can change
        self.sched.noisy = true;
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
            Sensor::SignBoo
            | Sensor::SignEnt
            | Sensor::SignRee
            | Sensor::SignVec
            | Sensor::SignTrsf => return self.sign(s, args[0]),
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

    pub(super) fn pop_sensor_args(&mut self, s: Sensor) -> Result<StateArg, ErrorKind> {
        if s == Sensor::Force {
            // pushed robot, vector, frame: popped the other way
            let r = self.ts.pop().ok_or_else(underflow)?;
            let v = self.vs.pop().ok_or_else(underflow)?;
            let i = self.s.pop().ok_or_else(underflow)? as i64;
            return Ok(StateArg::Force(i, v, r));
        }
        let mut a = [0i64; 2];
        for k in (0..s.int_args()).rev() {
            a[k] = self.s.pop().ok_or_else(underflow)? as i64;
        }
        Ok(StateArg::Sensor(s, a))
    }

    /// Reads the sensor `arg` names (from [`Self::pop_sensor_args`]).
    pub(super) fn sensor_arg(&mut self, arg: StateArg) -> Result<(), ErrorKind> {
        match arg {
            StateArg::Sensor(s, a) => self.sensor(s, a),
            StateArg::Force(i, v, r) => {
                self.sync_host()?;
                match self.host.force_along(i, v, r, self.time()) {
                    Some(x) => {
                        let x = fin(x?, "FORCE")?;
                        self.s.push(x.to_bits());
                        Ok(())
                    }
                    None => Err(ErrorKind::NotAvailable {
                        what: "the sensor FORCE".into(),
                    }),
                }
            }
            StateArg::Var(_) => Err(corrupt("sensor argument")),
        }
    }
}
