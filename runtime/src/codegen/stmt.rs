//! Statements: assignment, control flow through the branch table, calls,
//! ECRIRE/LIRE/REWIND, LIER/DELIER, PAUSE and CYCLE, and the physical and
//! parallel statements, which compile to their family's instruction with a
//! descriptor of their operands and condition blocks.

use super::{unresolved, UnitCompiler};
use crate::check::Resolution;
use crate::diagnostic::Diagnostic;
use crate::lme::motion::{Grip, Mode, Motion, MotionDesc, Slot, Statement, Table, ViaPoint};
use crate::lme::object::{Const, Type};
use crate::lme::Opcode as O;
use crate::syntax::ast::*;

impl UnitCompiler<'_> {
    fn stmts(&mut self, ss: &[Stmt]) -> Result<(), Diagnostic> {
        for s in ss {
            self.stmt(s)?;
        }
        Ok(())
    }

    fn label(&mut self, name: &str) -> u32 {
        if let Some(&l) = self.labels.get(name) {
            return l;
        }
        let l = self.em.new_label();
        self.labels.insert(name.to_string(), l);
        l
    }

    fn var_of_name(&mut self, n: &Name) -> Result<super::VarSlot, Diagnostic> {
        match self.checked.names.get(&n.span) {
            Some(Resolution::Var(v)) => self.slot(*v, n.span),
            _ => Err(unresolved(n.span, &format!("the name {}", n.text))),
        }
    }

    fn file_addr(&mut self, n: &Name) -> Result<(), Diagnostic> {
        let s = self.var_of_name(n)?;
        self.addr_of_slot(s, n.span)
    }

    pub(super) fn stmt(&mut self, s: &Stmt) -> Result<(), Diagnostic> {
        if let Some(l) = &s.label {
            let b = self.label(&l.text);
            self.em.place(b);
        }
        self.mark(s.span);
        match &s.kind {
            StmtKind::Assign { target, value } => {
                let (_, res) = self.info(target)?;
                match res {
                    Some(Resolution::Var(v)) => {
                        let slot = self.slot(v, target.span)?;
                        self.want(value, slot.ty)?;
                        self.store(slot, target.span)?;
                    }
                    Some(Resolution::Element(_)) => {
                        let t = self.addr(target)?;
                        self.want(value, t)?;
                        self.em.op(O::StInd, t.code() as u32);
                    }
                    _ => return Err(Diagnostic::error(target.span, "this cannot be assigned")),
                }
            }
            StmtKind::Call { name, args } => {
                let callee = match self.checked.names.get(&name.span) {
                    Some(Resolution::Call(c)) => c.clone(),
                    _ => return Err(unresolved(name.span, &format!("the call of {}", name.text))),
                };
                let (k, _) = self.call_index(&callee, name.span)?;
                let params = self.em.unit.calls[k as usize].params.clone();
                self.args(&params, args)?;
                self.em.op(O::Call, k);
            }
            StmtKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                self.expr(cond)?;
                let l_else = self.em.new_label();
                self.em.op(O::Brf, l_else);
                self.stmts(then_branch)?;
                match else_branch {
                    Some(e) => {
                        let l_end = self.em.new_label();
                        self.em.op(O::Br, l_end);
                        self.em.place(l_else);
                        self.stmts(e)?;
                        self.em.place(l_end);
                    }
                    None => self.em.place(l_else),
                }
            }
            StmtKind::While { cond, body } => {
                let top = self.em.label_here();
                self.expr(cond)?;
                let end = self.em.new_label();
                self.em.op(O::Brf, end);
                self.stmts(body)?;
                self.em.op(O::Br, top);
                self.em.place(end);
            }
            StmtKind::For {
                var,
                from,
                to,
                step,
                body,
            } => {
                let v = self.var_of_name(var)?;
                let lim = self.new_local(crate::lme::object::area::INT, "");
                let stp = self.new_local(crate::lme::object::area::INT, "");
                let lim = super::VarSlot {
                    storage: super::Storage::Local(0, lim),
                    ty: Type::Int,
                    array: false,
                };
                let stp = super::VarSlot {
                    storage: super::Storage::Local(0, stp),
                    ty: Type::Int,
                    array: false,
                };
                self.want(from, Type::Int)?;
                self.store(v, var.span)?;
                self.want(to, Type::Int)?;
                self.store(lim, var.span)?;
                match step {
                    Some(st) => self.want(st, Type::Int)?,
                    None => self.em.push_const(Const::Int(1)),
                }
                self.store(stp, var.span)?;
                let top = self.em.label_here();
                let end = self.em.new_label();
                self.load(v, var.clone())?;
                self.load(lim, var.clone())?;
                self.load(stp, var.clone())?;
                self.em.op(O::ForTestI, 0);
                self.em.op(O::Brf, end);
                self.stmts(body)?;
                self.mark(s.span);
                self.load(v, var.clone())?;
                self.load(stp, var.clone())?;
                self.em.op(O::AddI, 0);
                self.store(v, var.span)?;
                self.em.op(O::Br, top);
                self.em.place(end);
            }
            StmtKind::Case { arms, otherwise } => {
                let end = self.em.new_label();
                for a in arms {
                    self.mark(a.cond.span);
                    self.expr(&a.cond)?;
                    let next = self.em.new_label();
                    self.em.op(O::Brf, next);
                    self.stmt(&a.stmt)?;
                    self.em.op(O::Br, end);
                    self.em.place(next);
                }
                if let Some(o) = otherwise {
                    self.stmt(o)?;
                }
                self.em.place(end);
            }
            StmtKind::Block(b) => self.stmts(b)?,
            StmtKind::Goto(l) => {
                let b = self.label(&l.text);
                self.em.op(O::Br, b);
            }
            StmtKind::Return(e) => match (e, self.em.unit.kind) {
                (Some(e), crate::lme::object::UnitKind::Function(t)) => {
                    self.want(e, if t == Type::Frame { Type::Trsf } else { t })?;
                    self.em.op(O::RetF, 0);
                }
                (_, crate::lme::object::UnitKind::Program) => self.em.op(O::Halt, 0),
                _ => self.em.op(O::Ret, 0),
            },
            StmtKind::Write {
                items,
                target: IoTarget::Channels(chs),
            } => {
                // one write per (value, channel) pair: the channel number,
                // the value, WRCHAN with the value's type (lm.md §6, ESVOIE)
                let pairs = items.len().max(chs.len());
                for k in 0..pairs {
                    let it = &items[k.min(items.len() - 1)];
                    let c = &chs[k.min(chs.len() - 1)];
                    self.want(c, Type::Int)?;
                    let t = self.expr(it)?;
                    let t = if t == Type::Frame { Type::Trsf } else { t };
                    self.em.op(O::WrChan, t.code() as u32);
                }
            }
            StmtKind::Write { items, target } => {
                match target {
                    IoTarget::File(f)
                        if matches!(self.checked.names.get(&f.span), Some(Resolution::Simul)) => {}
                    IoTarget::File(f) => {
                        self.file_addr(f)?;
                        self.em.op(O::WrFile, 0);
                    }
                    _ => {}
                }
                for it in items {
                    if let ExprKind::Str(text) = &it.kind {
                        let k = self.em.constant(Const::Str(text.clone()));
                        self.em.op(O::WrS, k);
                        continue;
                    }
                    let t = self.expr(it)?;
                    let op = match t {
                        Type::Int => O::WrI,
                        Type::Real => O::WrR,
                        Type::Bool => O::WrB,
                        Type::Vec => O::WrV,
                        Type::Trsf | Type::Frame => O::WrT,
                        Type::File => {
                            return Err(Diagnostic::error(it.span, "a FICHIER cannot be written"))
                        }
                    };
                    self.em.op(op, 0);
                }
                match target {
                    IoTarget::File(f)
                        if matches!(self.checked.names.get(&f.span), Some(Resolution::Simul)) =>
                    {
                        self.em.op(O::WrSimul, 0)
                    }
                    _ => self.em.op(O::WrEnd, 0),
                }
            }
            StmtKind::Read { targets, source } => {
                if let IoTarget::File(f) = source {
                    self.file_addr(f)?;
                    self.em.op(O::RdFile, 0);
                }
                if let IoTarget::Channels(chs) = source {
                    // one read per (variable, channel) pair: the variable's
                    // address, the channel number, RDCHAN with its type
                    let pairs = targets.len().max(chs.len());
                    for k in 0..pairs {
                        let t = &targets[k.min(targets.len() - 1)];
                        let c = &chs[k.min(chs.len() - 1)];
                        let ty = self.addr(t)?;
                        self.want(c, Type::Int)?;
                        self.em.op(O::RdChan, ty.code() as u32);
                    }
                    return Ok(());
                }
                for t in targets {
                    let ty = self.addr(t)?;
                    let op = match ty {
                        Type::Int => O::RdI,
                        Type::Real => O::RdR,
                        Type::Bool => O::RdB,
                        Type::Vec => O::RdV,
                        Type::Trsf => O::RdT,
                        Type::Frame => O::RdF,
                        Type::File => {
                            return Err(Diagnostic::error(t.span, "a FICHIER cannot be read into"))
                        }
                    };
                    self.em.op(op, 0);
                }
                self.em.op(O::RdEnd, 0);
            }
            StmtKind::Rewind(f) => {
                self.file_addr(f)?;
                self.em.op(O::Rewind, 0);
            }
            StmtKind::Lier { frame, to, by } => {
                self.addr(frame)?;
                self.addr(to)?;
                if let Some(t) = by {
                    self.expr(t)?;
                }
                self.em.op(O::Lier, by.is_some() as u32);
            }
            StmtKind::Delier { frame, from } => {
                self.addr(frame)?;
                if let Some(f) = from {
                    self.addr(f)?;
                }
                self.em.op(O::Delier, from.is_some() as u32);
            }
            StmtKind::Pause(arms) => {
                let top = self.em.label_here();
                let end = self.em.new_label();
                let mut bodies = Vec::new();
                for a in arms {
                    self.mark(a.cond.span);
                    self.expr(&a.cond)?;
                    let l = self.em.new_label();
                    self.em.op(O::Brt, l);
                    bodies.push((l, &a.stmt));
                }
                self.mark(s.span);
                self.em.op(O::Yield, 0);
                self.em.op(O::Br, top);
                for (l, st) in bodies {
                    self.em.place(l);
                    self.stmt(st)?;
                    self.em.op(O::Br, end);
                }
                self.em.place(end);
            }
            StmtKind::Cycle(body) => {
                let top = self.em.label_here();
                self.stmts(body)?;
                self.mark(s.span);
                self.em.op(O::CycEnd, top);
            }
            StmtKind::Manuel(r) => {
                let mut ops = Operands::default();
                let robot = ops.robot(r.as_ref());
                self.physical(O::Manuel, MotionDesc::new(Statement::Manual { robot }), ops)?;
            }
            StmtKind::Move(m) => self.motion(m)?,
            StmtKind::SetSpeed {
                immediate,
                robot,
                value,
            } => {
                let mut ops = Operands::default();
                let robot = ops.robot(robot.as_deref());
                let value = ops.scalar(value);
                let mut d = MotionDesc::new(Statement::Speed { robot, value });
                d.immediate = *immediate;
                self.physical(O::Fixer, d, ops)?;
            }
            StmtKind::Gripper {
                immediate,
                action,
                robot,
                opts,
            } => {
                let mut ops = Operands::default();
                let robot = ops.robot(robot.as_deref());
                let action = match action {
                    GripperAction::Open => Grip::Open,
                    GripperAction::Close => Grip::Close,
                    GripperAction::Spread { relative, value } => Grip::Spread {
                        relative: *relative,
                        width: ops.scalar(value),
                    },
                };
                let mut d = MotionDesc::new(Statement::Gripper { action, robot });
                d.immediate = *immediate;
                ops.options(&mut d, opts);
                self.physical(O::Pince, d, ops)?;
            }
            StmtKind::Actuate {
                immediate,
                tool,
                robot,
                params,
                opts,
            } => {
                let mut ops = Operands::default();
                let tool = tool.as_ref().map(|t| ops.scalar(t));
                let robot = ops.robot(robot.as_deref());
                let mut d = MotionDesc::new(Statement::Actuate {
                    tool,
                    robot,
                    params: params.len() as u32,
                });
                d.immediate = *immediate;
                ops.options(&mut d, opts);
                // last, so that the slots before them do not depend on
                // their types
                ops.values.extend(params.iter());
                self.physical(O::Actionner, d, ops)?;
            }
            StmtKind::StopRobot(n) => {
                let mut ops = Operands::default();
                let robot = n.as_ref().map(|n| ops.scalar(n));
                self.physical(
                    O::Arreter,
                    MotionDesc::new(Statement::StopRobot { robot }),
                    ops,
                )?;
            }
            StmtKind::StopTool { tool, robot } => {
                let mut ops = Operands::default();
                let tool = tool.as_ref().map(|t| ops.scalar(t));
                let robot = ops.robot(robot.as_deref());
                let d = MotionDesc::new(Statement::StopTool { tool, robot });
                self.physical(O::Arreter, d, ops)?;
            }
            StmtKind::When { cond, body } => {
                let ops = Operands {
                    blocks: vec![(cond, Some(&**body))],
                    ..Operands::default()
                };
                let label = s.label.as_ref().map_or(String::new(), |l| l.text.clone());
                self.physical(O::Parallel, MotionDesc::new(Statement::When { label }), ops)?;
            }
            StmtKind::Enable(n) => {
                let d = MotionDesc::new(Statement::Enable {
                    name: n.text.clone(),
                });
                self.physical(O::Parallel, d, Operands::default())?
            }
            StmtKind::Disable(n) => {
                let d = MotionDesc::new(Statement::Disable {
                    name: n.text.clone(),
                });
                self.physical(O::Parallel, d, Operands::default())?
            }
            StmtKind::Cobegin(blocks) => {
                // Each block is compiled as a code block for its own task,
                // ended by STOPTEST (the task's end).
                let skip = self.em.new_label();
                self.em.op(O::Br, skip);
                let mut starts = Vec::new();
                let mut labels = Vec::new();
                for b in blocks {
                    starts.push(self.em.label_here());
                    labels.push(b.label.as_ref().map_or(String::new(), |l| l.text.clone()));
                    self.stmt(b)?;
                    self.em.op(O::StopTest, 0);
                }
                self.em.place(skip);
                self.mark(s.span);
                let mut d = MotionDesc::new(Statement::Cobegin { labels });
                d.blocks = starts;
                let d = self.em.motion(d);
                self.em.op(O::Parallel, d);
            }
            StmtKind::Send { value, to } => {
                // the value keeps its own type (an ENTIER is not made a
                // REEL as a physical statement's scalars are)
                let ty = match value {
                    Some(v) => Some(self.expr(v)?),
                    None => None,
                };
                let mut d = MotionDesc::new(Statement::Send {
                    to: to.text.clone(),
                    ty,
                });
                d.pops = match ty {
                    None => [0; 4],
                    Some(Type::Vec) => [0, 1, 0, 0],
                    Some(Type::Trsf | Type::Frame) => [0, 0, 1, 0],
                    Some(_) => [1, 0, 0, 0],
                };
                self.mark(s.span);
                let d = self.em.motion(d);
                self.em.op(O::Parallel, d);
            }
            StmtKind::Receive { target, from } => {
                let ty = match target {
                    Some(t) => Some(self.addr(t)?),
                    None => None,
                };
                let mut d = MotionDesc::new(Statement::Receive {
                    from: from.text.clone(),
                    ty,
                });
                d.pops = [0, 0, 0, ty.is_some() as u32];
                self.mark(s.span);
                let d = self.em.motion(d);
                self.em.op(O::Parallel, d);
            }
            StmtKind::Empty => {}
            StmtKind::Error => return Err(unresolved(s.span, "a statement that did not parse")),
            StmtKind::Achieve(_) => {
                return Err(unresolved(
                    s.span,
                    "an LM-GEO statement (lmgeo rewrites it)",
                ))
            }
        }
        Ok(())
    }

    /// A physical or parallel statement: its operands are pushed (values,
    /// then addresses), each condition (with its QUAND statement) becomes a
    /// code block jumped over here and run by a monitor task, and the
    /// instruction names the descriptor `d`, whose slots `ops` counted.
    fn physical(&mut self, op: O, mut d: MotionDesc, ops: Operands) -> Result<(), Diagnostic> {
        let mut starts = Vec::new();
        if !ops.blocks.is_empty() {
            // a QUAND's guard reads the values its variables have now
            let mut frozen = Vec::new();
            for (c, body) in &ops.blocks {
                if body.is_some() {
                    frozen.extend(self.freeze(c)?);
                }
            }
            let skip = self.em.new_label();
            self.em.op(O::Br, skip);
            for (c, body) in &ops.blocks {
                starts.push(self.em.label_here());
                self.expr(c)?;
                match body {
                    Some(b) => {
                        self.em.op(O::WhenTest, 0);
                        self.stmt(b)?;
                        self.em.op(O::StopTest, 0);
                    }
                    None => self.em.op(O::StopTest, 0),
                }
            }
            self.thaw(&frozen);
            self.em.place(skip);
        }
        let mut pops = [0u32; 4];
        let mut span = None;
        for v in &ops.values {
            span.get_or_insert(v.span);
            let mut t = self.expr(v)?;
            if t == Type::Int {
                // the executive reads every scalar operand as a REEL
                self.em.op(O::I2R, 0);
                t = Type::Real;
            }
            let k = match t {
                Type::Int | Type::Real | Type::Bool => 0,
                Type::Vec => 1,
                _ => 2,
            };
            pops[k] += 1;
        }
        for a in &ops.addrs {
            span.get_or_insert(a.span);
            self.addr(a)?;
            pops[3] += 1;
        }
        d.pops = pops;
        d.blocks = starts;
        // the slots were counted from the grammar: a scalar operand the
        // checker typed otherwise would shift them
        if let (Some(span), true) = (span, pops[0] < ops.scalars) {
            return Err(unresolved(span, &format!("the scalar operands of {d}")));
        }
        let d = self.em.motion(d);
        self.em.op(op, d);
        Ok(())
    }

    fn motion(&mut self, m: &Move) -> Result<(), Diagnostic> {
        let mut ops = Operands::default();
        let kind = match (&m.target, &m.path) {
            (MoveTarget::Axes { goals, robot }, MovePath::Axes) => {
                for g in goals {
                    ops.scalar(&g.joint);
                    ops.scalar(&g.value);
                }
                Motion::Axes {
                    relative: goals.iter().map(|g| g.relative).collect(),
                    robot: ops.robot(robot.as_ref()),
                }
            }
            (MoveTarget::Frame(f), path) => {
                ops.addrs.push(f);
                match path {
                    MovePath::To { goal, mode } | MovePath::By { delta: goal, mode } => {
                        ops.values.push(goal);
                        Motion::Frame {
                            relative: matches!(path, MovePath::By { .. }),
                            mode: ops.mode(mode.as_ref()),
                        }
                    }
                    MovePath::Via { points, goal, mode } => {
                        let mut via = Vec::with_capacity(points.len());
                        for p in points {
                            ops.values.push(&p.point);
                            let mut v = ViaPoint {
                                mode: ops.mode(p.mode.as_ref()),
                                speed: None,
                                duration: None,
                            };
                            for o in &p.opts {
                                match &o.kind {
                                    MoveOptKind::Speed(e) => v.speed = Some(ops.scalar(e)),
                                    MoveOptKind::Duration(e) => v.duration = Some(ops.scalar(e)),
                                    _ => {}
                                }
                            }
                            via.push(v);
                        }
                        ops.values.push(goal);
                        Motion::Via {
                            points: via,
                            mode: ops.mode(mode.as_ref()),
                        }
                    }
                    MovePath::Circle {
                        tangent,
                        arc,
                        p1,
                        p2,
                    } => {
                        let arc = arc.as_ref().map(|a| ops.scalar(a));
                        ops.values.push(p1);
                        ops.values.push(p2);
                        Motion::Circle {
                            tangent: *tangent,
                            arc,
                        }
                    }
                    MovePath::Table(TableSource::File(f)) => {
                        Motion::Follow(Table::File(f.text.clone()))
                    }
                    MovePath::Table(TableSource::Path(p, _)) => {
                        Motion::Follow(Table::Path(p.clone()))
                    }
                    MovePath::Axes | MovePath::Error => {
                        return Err(unresolved(m.span, "a motion that did not parse"))
                    }
                    MovePath::Achieve(_) => {
                        return Err(unresolved(m.span, "an LM-GEO motion (lmgeo rewrites it)"))
                    }
                }
            }
            (MoveTarget::Axes { .. }, _) => {
                return Err(unresolved(m.span, "a joint motion with a path"))
            }
        };
        let mut d = MotionDesc::new(Statement::Move(kind));
        d.immediate = m.immediate;
        ops.options(&mut d, &m.opts);
        self.physical(O::Deplacer, d, ops)
    }
}

/// The operands of a physical statement as codegen gathers them: values in
/// source order (counting the scalar ones, whose positions are the
/// descriptor's slots), addresses, and condition blocks.
#[derive(Default)]
struct Operands<'e> {
    values: Vec<&'e Expr>,
    addrs: Vec<&'e Expr>,
    blocks: Vec<(&'e Expr, Option<&'e Stmt>)>,
    /// scalar values so far
    scalars: u32,
}

impl<'e> Operands<'e> {
    /// Pushes a scalar operand; returns its slot.
    fn scalar(&mut self, e: &'e Expr) -> Slot {
        self.values.push(e);
        self.scalars += 1;
        self.scalars - 1
    }

    /// `[DU] ROBOT n`: the slot of n, if given.
    fn robot(&mut self, r: Option<&'e RobotRef>) -> Option<Slot> {
        r.and_then(|r| r.number.as_ref()).map(|n| self.scalar(n))
    }

    /// `EN mode` (LIBRE when absent), with the slot of EVITANT's MARGE.
    fn mode(&mut self, m: Option<&'e ModeSpec>) -> Mode {
        match m.map(|m| &m.mode) {
            None | Some(MoveMode::Libre) => Mode::Free,
            Some(MoveMode::Cartesien) => Mode::Cartesian,
            Some(MoveMode::Evitant { margin }) => Mode::Avoiding {
                margin: margin.as_ref().map(|e| self.scalar(e)),
            },
        }
    }

    /// The AVEC options, JUSQUA, QUAND and SANS ATTENTE of a statement.
    fn options(&mut self, d: &mut MotionDesc, opts: &'e [MoveOpt]) {
        for o in opts {
            match &o.kind {
                MoveOptKind::Speed(e) => d.speed = Some(self.scalar(e)),
                MoveOptKind::Duration(e) => d.duration = Some(self.scalar(e)),
                MoveOptKind::Frequency(e) => d.frequency = Some(self.scalar(e)),
                MoveOptKind::Until(c) => {
                    d.until = Some(self.blocks.len() as u32);
                    self.blocks.push((c, None))
                }
                MoveOptKind::NoWait => d.no_wait = true,
                MoveOptKind::When { cond, body } => {
                    d.when.push(self.blocks.len() as u32);
                    self.blocks.push((cond, Some(&**body)))
                }
            }
        }
    }
}
