//! The operations off the hot path (calls and returns, frames and solids,
//! I/O, physical statements, sensors), out of line.

use super::*;

impl Machine<'_> {
    /// The operations that are not on the hot path, out of line: they may
    /// switch units (calls, returns) or jump (CYCLE), which `Flow` says.
    #[inline(never)]
    pub(super) fn slow(
        &mut self,
        op: Op,
        unit: u32,
        pc: u32,
        b: &[u32; area::COUNT],
        count: u64,
    ) -> Result<Flow, ErrorKind> {
        let prog = self.prog;
        let b = *b;
        macro_rules! pushr {
            ($x:expr, $op:expr) => {{
                let x = fin($x, $op)?;
                self.s.push(x.to_bits())
            }};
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
                tri!(self.load(ty, at, &b, unit, Who::Local(area::REF, n)));
            }
            Op::LdE(ty, n) => {
                let st = self.states[(b[area::STATE] + n) as usize].clone();
                match st {
                    StateArg::Var(at) => {
                        tri!(self.load(ty, at, &b, unit, Who::Local(area::STATE, n)));
                    }
                    arg @ (StateArg::Sensor(..) | StateArg::Force(..)) => {
                        // the sensor (and the clock) read at this word's time
                        self.count = count;
                        tri!(self.sensor_arg(arg))
                    }
                }
            }
            Op::LdInd(ty) => {
                let at = popa!(self);
                tri!(self.load(ty, at, &b, unit, Who::Elem));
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
                    idx[k] = popi!(self);
                }
                let d = popa!(self);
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
                for (k, &i) in idx.iter().enumerate().take(nd as usize) {
                    let bound = desc.dims[k];
                    if i < 1 || i > bound as i64 {
                        return Err(ErrorKind::IndexOutOfBounds {
                            array: desc.name.to_string(),
                            index: i,
                            bound,
                        });
                    }
                    off = off * bound as u64 + (i - 1) as u64;
                }
                let at = desc.base as u64 + off;
                self.last_elem = Some((desc.name.clone(), idx, nd));
                self.adr.push(at as u32)
            }
            Op::AdRobot => {
                let i = popi!(self);
                let f = tri!(self.robot_frame(i));
                self.adr.push(f)
            }
            Op::AdStation => self.adr.push(STATION),
            Op::AdState(s) => {
                let arg = tri!(self.pop_sensor_args(s));
                self.sts.push(arg)
            }
            Op::AdToState => {
                let a = popa!(self);
                self.sts.push(StateArg::Var(a))
            }
            Op::StLV(n) => {
                let v = popv!(self);
                self.vecs[(b[area::VEC] + n) as usize] = v
            }
            Op::StLT(n) => {
                let v = popt!(self);
                self.trsfs[(b[area::TRSF] + n) as usize] = v
            }
            Op::StGV(g) => {
                let v = popv!(self);
                self.vecs[g as usize] = v
            }
            Op::StGT(g) => {
                let v = popt!(self);
                self.trsfs[g as usize] = v
            }
            Op::StInd(ty) => {
                let at = popa!(self);
                match ty {
                    Type::Int => {
                        let v = popi!(self);
                        let i = cell!(at, self.ints.len());
                        self.ints[i] = Some(v)
                    }
                    Type::Real => {
                        let v = popr!(self);
                        let i = cell!(at, self.reals.len());
                        self.reals[i] = v
                    }
                    Type::Bool => {
                        let v = pop!(self);
                        let i = cell!(at, self.bools.len());
                        self.bools[i] = (v != 0) as u8
                    }
                    Type::Vec => {
                        let v = popv!(self);
                        let i = cell!(at, self.vecs.len());
                        self.vecs[i] = v
                    }
                    Type::Trsf => {
                        let v = popt!(self);
                        let i = cell!(at, self.trsfs.len());
                        self.trsfs[i] = v
                    }
                    Type::Frame => {
                        let v = popt!(self);
                        let f = cell!(at, self.world.len() as usize) as u32;
                        if let Err(e) = self.world.assign(f, v) {
                            return Err(self.world_err(unit, &b, f, e));
                        }
                    }
                    Type::File => return Err(corrupt("assignment to a file")),
                }
            }
            Op::Call(target) => {
                // a called FONCTION may change what a PAUSE guard reads
                self.sched.noisy = true;
                budget!(self, count);
                if self.calls.len() >= MAX_DEPTH {
                    return Err(ErrorKind::StackOverflow { depth: MAX_DEPTH });
                }
                let callee = &prog.units[target as usize];
                let nb = tri!(self.enter(callee));
                for p in callee.params.iter().rev() {
                    match *p {
                        ParamPlan::Val(ar, slot) => {
                            let at = (nb[ar] + slot) as usize;
                            match ar {
                                area::INT => self.ints[at] = Some(popi!(self)),
                                area::REAL => self.reals[at] = popr!(self),
                                area::BOOL => self.bools[at] = (pop!(self) != 0) as u8,
                                area::VEC => self.vecs[at] = popv!(self),
                                _ => self.trsfs[at] = popt!(self),
                            }
                        }
                        ParamPlan::ValFrame(slot) => {
                            let p = popt!(self);
                            self.world.frames[(nb[area::FRAME] + slot) as usize].pose = Some(p)
                        }
                        ParamPlan::Ref(slot) => {
                            self.refs[(nb[area::REF] + slot) as usize] = popa!(self)
                        }
                        ParamPlan::Array(slot) => {
                            let d = popa!(self);
                            let d = cell!(d, self.arrays.len());
                            let desc = self.arrays[d].clone();
                            self.arrays[(nb[area::ARRAY] + slot) as usize] = desc
                        }
                        ParamPlan::State(slot) => {
                            let st = tri!(self.sts.pop().ok_or_else(underflow));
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
                budget!(self, count);
                self.count = count;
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
                    // the next turn is a unit of work (MODFON); the end of
                    // the last one is none
                    self.before_work(WorkKind::Cycle { turn: done + 1 }, unit, pc, None)?;
                    return Ok(Flow::Jump(t));
                }
            }
            Op::Physical(d) => {
                self.count = count;
                self.physical(unit, pc, d, &b)?;
                if self.suspend.is_some() {
                    // a QUAND's statement waits: its monitor gives the
                    // processor back and goes on from here later
                    return Ok(Flow::End);
                }
                if self.sched.parking.is_some() {
                    return Ok(Flow::Park);
                }
            }
            Op::WrChan(t) => {
                self.count = count;
                self.write_channel(t)?
            }
            Op::RdChan(t) => {
                self.count = count;
                self.read_channel(t, unit, &b)?
            }
            Op::WrS(k) => self
                .line
                .extend_from_slice(prog.units[unit as usize].strings[k as usize].as_bytes()),
            Op::Lier(par) => {
                let t = if par { Some(popt!(self)) } else { None };
                let r2 = popa!(self);
                let r1 = popa!(self);
                let n = self.world.len() as usize;
                let (r1, r2) = (cell!(r1, n) as u32, cell!(r2, n) as u32);
                if let Err(e) = self.world.lier(r1, r2, t) {
                    return Err(self.world_err(unit, &b, r1, e));
                }
                self.tell_carried(unit, &b, &[r1]);
            }
            Op::Delier(de) => {
                let r2 = if de { Some(popa!(self)) } else { None };
                let r1 = popa!(self);
                let n = self.world.len() as usize;
                let r1 = cell!(r1, n) as u32;
                let r2 = match r2 {
                    Some(r) => Some(cell!(r, n) as u32),
                    None => None,
                };
                // the frames r1 was linked to: their solids may have split
                let mut was = self.world.frames[r1 as usize].links.clone();
                self.world.delier(r1, r2);
                was.push(r1);
                self.tell_carried(unit, &b, &was);
            }
            Op::Sensor(s) => {
                self.count = count;
                let arg = tri!(self.pop_sensor_args(s));
                tri!(self.sensor_arg(arg))
            }
            Op::Plain(o) => {
                use Opcode as O;
                match o {
                    O::AddI | O::SubI | O::MulI | O::DivI => {
                        let y = popi!(self);
                        let x = popi!(self);
                        let op = match o {
                            O::AddI => IntOp::Add,
                            O::SubI => IntOp::Sub,
                            O::MulI => IntOp::Mul,
                            _ => IntOp::Div,
                        };
                        let v = tri!(int_op(op, x, y));
                        self.s.push(v as u64)
                    }
                    O::NegI => {
                        let x = popi!(self);
                        let v = tri!(int_op(IntOp::Sub, 0, x));
                        self.s.push(v as u64)
                    }
                    O::NegR => {
                        let x = popr!(self);
                        self.s.push((-x).to_bits())
                    }
                    O::EqB | O::NeB | O::And | O::Or => {
                        let y = pop!(self) != 0;
                        let x = pop!(self) != 0;
                        let r = match o {
                            O::EqB => x == y,
                            O::NeB => x != y,
                            O::And => x && y,
                            _ => x || y,
                        };
                        self.s.push(r as u64)
                    }
                    O::Not => {
                        let x = pop!(self);
                        self.s.push((x == 0) as u64)
                    }
                    O::AddV | O::SubV => {
                        let y = popv!(self);
                        let x = popv!(self);
                        let v = if o == O::AddV { x + y } else { x - y };
                        let v = tri!(fin_v(v, if o == O::AddV { "+" } else { "-" }));
                        self.vs.push(v)
                    }
                    O::NegV => {
                        let x = popv!(self);
                        self.vs.push(-x)
                    }
                    O::MulRV => {
                        let k = popr!(self);
                        let v = popv!(self);
                        let r = tri!(fin_v(v * k, "*"));
                        self.vs.push(r)
                    }
                    O::DivVR => {
                        let k = popr!(self);
                        let v = popv!(self);
                        if k == 0.0 {
                            return Err(ErrorKind::DivisionByZero);
                        }
                        let r = tri!(fin_v(v / k, "/"));
                        self.vs.push(r)
                    }
                    O::EqV | O::NeV => {
                        let y = popv!(self);
                        let x = popv!(self);
                        self.s.push(((x == y) == (o == O::EqV)) as u64)
                    }
                    O::MulTT => {
                        let y = popt!(self);
                        let x = popt!(self);
                        let r = tri!(fin_t(x * y, "*"));
                        self.ts.push(r)
                    }
                    O::MulTV => {
                        let v = popv!(self);
                        let t = popt!(self);
                        let r = tri!(fin_v(t.transform_point(&v.into()).coords, "*"));
                        self.vs.push(r)
                    }
                    O::Ent => {
                        let x = popr!(self);
                        let t = x.trunc();
                        if !(-9.2e18..=9.2e18).contains(&t) {
                            return Err(ErrorKind::Overflow { op: "ENT" });
                        }
                        self.s.push((t as i64) as u64)
                    }
                    O::AbsI => {
                        let x = popi!(self);
                        // |i64::MIN| is not an ENTIER
                        let a = x.checked_abs().ok_or(ErrorKind::Overflow { op: "ABS" })?;
                        self.s.push(a as u64)
                    }
                    O::AbsR => {
                        let x = popr!(self);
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
                        let x = popr!(self);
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
                        let x = popr!(self);
                        let y = popr!(self);
                        pushr!(y.atan2(x), "ATAN2")
                    }
                    O::MinI | O::MaxI => {
                        let y = popi!(self);
                        let x = popi!(self);
                        self.s
                            .push(if o == O::MinI { x.min(y) } else { x.max(y) } as u64)
                    }
                    O::MinR | O::MaxR => {
                        let y = popr!(self);
                        let x = popr!(self);
                        self.s
                            .push(if o == O::MinR { x.min(y) } else { x.max(y) }.to_bits())
                    }
                    O::Vect => {
                        let z = popr!(self);
                        let y = popr!(self);
                        let x = popr!(self);
                        self.vs.push(Vec3::new(x, y, z))
                    }
                    O::Ps => {
                        let y = popv!(self);
                        let x = popv!(self);
                        pushr!(x.dot(&y), "PS")
                    }
                    O::Pv => {
                        let y = popv!(self);
                        let x = popv!(self);
                        let r = tri!(fin_v(x.cross(&y), "PV"));
                        self.vs.push(r)
                    }
                    O::Long => {
                        let x = popv!(self);
                        pushr!(x.norm(), "LONG")
                    }
                    O::UnitV => {
                        let x = popv!(self);
                        let n = x.norm();
                        if n == 0.0 {
                            return Err(ErrorKind::ZeroVector { op: "UNIT" });
                        }
                        self.vs.push(x / n)
                    }
                    O::CompX | O::CompY | O::CompZ => {
                        let x = popv!(self);
                        let c = match o {
                            O::CompX => x.x,
                            O::CompY => x.y,
                            _ => x.z,
                        };
                        self.s.push(c.to_bits())
                    }
                    O::TranslatVD => {
                        let d = popr!(self);
                        let v = popv!(self);
                        let n = v.norm();
                        if n == 0.0 {
                            return Err(ErrorKind::ZeroVector { op: "TRANSLAT" });
                        }
                        let t = tri!(fin_t(math::translat(&(v * (d / n))), "TRANSLAT"));
                        self.ts.push(t)
                    }
                    O::TranslatV => {
                        let v = popv!(self);
                        self.ts.push(math::translat(&v))
                    }
                    O::Rot => {
                        let a = popr!(self);
                        let v = popv!(self);
                        match math::rot(&v, a) {
                            Some(t) if v.norm() > 0.0 => self.ts.push(t),
                            _ => return Err(ErrorKind::ZeroVector { op: "ROT" }),
                        }
                    }
                    O::Trsf6 => {
                        let mut p = [0.0; 6];
                        for k in (0..6).rev() {
                            p[k] = popr!(self);
                        }
                        let t = tri!(fin_t(
                            math::trsf(p[0], p[1], p[2], p[3], p[4], p[5]),
                            "TRSF"
                        ));
                        self.ts.push(t)
                    }
                    O::Inv => {
                        let t = popt!(self);
                        self.ts.push(t.inverse())
                    }
                    O::VectTrsl => {
                        let t = popt!(self);
                        self.vs.push(t.translation.vector)
                    }
                    O::Distance => {
                        let y = popt!(self);
                        let x = popt!(self);
                        pushr!(
                            (x.translation.vector - y.translation.vector).norm(),
                            "DISTANCE"
                        )
                    }
                    O::Angle => {
                        let y = popt!(self);
                        let x = popt!(self);
                        pushr!(x.rotation.angle_to(&y.rotation), "ANGLE")
                    }
                    O::PushVX => self.vs.push(Vec3::x()),
                    O::PushVY => self.vs.push(Vec3::y()),
                    O::PushVZ => self.vs.push(Vec3::z()),
                    O::PushId => self.ts.push(Iso3::identity()),
                    O::Ret | O::RetF => match self.calls.pop() {
                        Some(a) => {
                            let mut b = b;
                            if !self.monitors.is_empty() || self.in_monitor {
                                // first: a monitor ending with this unit
                                // holds no memory above it
                                self.end_unit_monitors(self.calls.len());
                                self.floor_of_monitors(unit, &mut b);
                            }
                            self.leave(&b)?;
                            return Ok(Flow::Switch {
                                unit: a.unit,
                                pc: a.ret_pc,
                                bases: a.bases,
                            });
                        }
                        None if self.in_monitor => {
                            return Err(ErrorKind::NotAvailable {
                                what: "RETOUR from a QUAND's statement".into(),
                            })
                        }
                        None if self.sched.in_block() => {
                            return Err(ErrorKind::NotAvailable {
                                what: "RETOUR from a CODEBUT block".into(),
                            })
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
                        let s = popi!(self);
                        let l = popi!(self);
                        let v = popi!(self);
                        if s == 0 {
                            return Err(ErrorKind::ZeroStep);
                        }
                        self.s.push((if s > 0 { v <= l } else { v >= l }) as u64)
                    }
                    O::ForTestR => {
                        let s = popr!(self);
                        let l = popr!(self);
                        let v = popr!(self);
                        if s == 0.0 {
                            return Err(ErrorKind::ZeroStep);
                        }
                        self.s.push((if s > 0.0 { v <= l } else { v >= l }) as u64)
                    }
                    O::Yield if self.may_suspend() => {
                        // a PAUSE round of a QUAND's statement found no true
                        // guard: the next round at the monitor's next period
                        let now = count as f64 / self.config.controller_ips + self.waited;
                        self.suspend = Some(monitor::Suspend::until(now + self.monitor_period));
                        return Ok(Flow::End);
                    }
                    O::Yield => {
                        budget!(self, count);
                        // one round of a CODEBUT block's PAUSE: the other
                        // tasks run (lm.md §5)
                        if self.sched.on() && !self.in_monitor {
                            self.count = count;
                            self.sched.parking = Some(tasks::Park::after(tasks::Wait::Pause));
                            return Ok(Flow::Park);
                        }
                    }
                    O::WrI => {
                        let x = popi!(self);
                        let _ = write!(self.line, "{x}");
                    }
                    O::WrR => {
                        let x = popr!(self);
                        self.line.extend_from_slice(print::real(x).as_bytes())
                    }
                    O::WrB => {
                        let x = pop!(self) != 0;
                        let en = prog.units[unit as usize].english;
                        self.line
                            .extend_from_slice(print::boolean(x, en).as_bytes())
                    }
                    O::WrV => {
                        let v = popv!(self);
                        self.line.extend_from_slice(print::vect(&v).as_bytes())
                    }
                    O::WrT => {
                        let t = popt!(self);
                        self.line.extend_from_slice(print::trsf(&t).as_bytes())
                    }
                    O::WrFile => {
                        let f = popa!(self);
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
                        tri!(r)
                    }
                    O::WrSimul => {
                        // the written line is the command (cell.md)
                        let text = String::from_utf8_lossy(&self.line).into_owned();
                        self.line.clear();
                        tri!(self.sync_host());
                        let now = self.time();
                        tri!(self.host.simul(&text, now))
                    }
                    O::RdFile => {
                        let f = popa!(self);
                        self.in_file = Some(cell!(f, self.files.len()) as u32)
                    }
                    O::RdEnd => self.in_file = None,
                    O::RdI | O::RdR | O::RdB | O::RdV | O::RdT | O::RdF => {
                        let at = popa!(self);
                        let ty = match o {
                            O::RdI => Type::Int,
                            O::RdR => Type::Real,
                            O::RdB => Type::Bool,
                            O::RdV => Type::Vec,
                            O::RdT => Type::Trsf,
                            _ => Type::Frame,
                        };
                        let v = tri!(self.read_value(ty));
                        match v {
                            Read::I(x) => {
                                let i = cell!(at, self.ints.len());
                                self.ints[i] = Some(x)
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
                        let f = popa!(self);
                        let f = cell!(f, self.files.len());
                        tri!(self.files[f].rewind())
                    }
                    O::Fdf => {
                        let f = popa!(self);
                        let f = cell!(f, self.files.len());
                        let policy = &self.policy;
                        let scan = tri!(self.files[f].reader(policy));
                        let end = scan.at_end(&mut || None);
                        self.s.push(end as u64)
                    }
                    O::Temps => {
                        self.sched.noisy = true;
                        self.count = count;
                        let t = self.time();
                        self.s.push(t.to_bits())
                    }
                    O::StopTest => return self.stop_test(),
                    O::WhenTest => return self.when_test(),
                    _ => return Err(corrupt("unexpected operation")),
                }
            }
            _ => return Err(corrupt("unexpected operation")),
        }
        Ok(Flow::Next)
    }
}
