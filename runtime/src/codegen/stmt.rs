//! Statements: assignment, control flow through the branch table, calls,
//! ECRIRE/LIRE/REWIND, LIER/DELIER, PAUSE and CYCLE, and the physical and
//! parallel statements, which compile to their family's instruction with a
//! descriptor of their operands and condition blocks.

use super::{internal, UnitCompiler};
use crate::check::Resolution;
use crate::diagnostic::Diagnostic;
use crate::lme::object::{Const, MotionDesc, Type};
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
            _ => Err(internal(n.span, &format!("the name {}", n.text))),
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
                    _ => return Err(internal(name.span, &format!("the call of {}", name.text))),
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
                    IoTarget::Channels(chs) => {
                        for c in chs {
                            self.want(c, Type::Int)?;
                        }
                        self.em.op(O::WrChan, chs.len() as u32);
                    }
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
                    for t in targets {
                        self.addr(t)?;
                    }
                    for c in chs {
                        self.want(c, Type::Int)?;
                    }
                    self.em.op(O::RdChan, chs.len() as u32);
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
                let values: Vec<&Expr> = r.iter().filter_map(|r| r.number.as_ref()).collect();
                self.physical(O::Manuel, "MANUEL", String::new(), &values, &[], &[])?;
            }
            StmtKind::Move(m) => self.motion(m)?,
            StmtKind::SetSpeed {
                immediate,
                robot,
                value,
            } => {
                let mut values: Vec<&Expr> =
                    robot.iter().filter_map(|r| r.number.as_ref()).collect();
                values.push(value);
                let form = if *immediate {
                    "IMMEDIAT VITESSE"
                } else {
                    "VITESSE"
                };
                self.physical(O::Fixer, "FIXER", form.into(), &values, &[], &[])?;
            }
            StmtKind::Gripper {
                immediate,
                action,
                robot,
                opts,
            } => {
                let mut values: Vec<&Expr> =
                    robot.iter().filter_map(|r| r.number.as_ref()).collect();
                let stmt = match action {
                    GripperAction::Open => "OUVRIR",
                    GripperAction::Close => "FERMER",
                    GripperAction::Spread { relative, value } => {
                        values.push(value);
                        if *relative {
                            "ECARTER DE"
                        } else {
                            "ECARTER A"
                        }
                    }
                };
                let form = if *immediate {
                    "IMMEDIAT PINCE"
                } else {
                    "PINCE"
                };
                self.physical_opts(O::Pince, stmt, form.into(), values, vec![], opts)?;
            }
            StmtKind::Actuate {
                immediate,
                tool,
                robot,
                params,
                opts,
            } => {
                let mut values: Vec<&Expr> = tool.iter().collect();
                values.extend(robot.iter().filter_map(|r| r.number.as_ref()));
                values.extend(params.iter());
                let form = if *immediate {
                    "IMMEDIAT OUTIL"
                } else {
                    "OUTIL"
                };
                self.physical_opts(O::Actionner, "ACTIONNER", form.into(), values, vec![], opts)?;
            }
            StmtKind::StopRobot(n) => {
                let values: Vec<&Expr> = n.iter().collect();
                self.physical(O::Arreter, "ARRETER", "ROBOT".into(), &values, &[], &[])?;
            }
            StmtKind::StopTool { tool, robot } => {
                let mut values: Vec<&Expr> = tool.iter().collect();
                values.extend(robot.iter().filter_map(|r| r.number.as_ref()));
                self.physical(O::Arreter, "ARRETER", "OUTIL".into(), &values, &[], &[])?;
            }
            StmtKind::When { cond, body } => {
                let blocks = vec![(cond, Some(&**body))];
                self.physical(O::Parallel, "QUAND", String::new(), &[], &[], &blocks)?;
            }
            StmtKind::Enable(n) => {
                self.physical(O::Parallel, "ACTIVER", n.text.clone(), &[], &[], &[])?
            }
            StmtKind::Disable(n) => {
                self.physical(O::Parallel, "DESACTIVER", n.text.clone(), &[], &[], &[])?
            }
            StmtKind::Cobegin(blocks) => {
                // Each block is compiled as a code block for its own task.
                let skip = self.em.new_label();
                self.em.op(O::Br, skip);
                let mut starts = Vec::new();
                for b in blocks {
                    starts.push(self.em.label_here());
                    self.stmt(b)?;
                    self.em.op(O::StopTest, 0);
                }
                self.em.place(skip);
                self.mark(s.span);
                let d = self.em.motion(MotionDesc {
                    statement: "CODEBUT".into(),
                    form: format!("{} blocks", blocks.len()),
                    pops: [0; 4],
                    blocks: starts,
                });
                self.em.op(O::Parallel, d);
            }
            StmtKind::Send { value, to } => {
                let values: Vec<&Expr> = value.iter().collect();
                let form = format!("A {}", to.text);
                self.physical(O::Parallel, "ENVOYER", form, &values, &[], &[])?;
            }
            StmtKind::Receive { target, from } => {
                let addrs: Vec<&Expr> = target.iter().collect();
                let form = format!("DE {}", from.text);
                self.physical(O::Parallel, "RECEVOIR", form, &[], &addrs, &[])?;
            }
            StmtKind::Empty => {}
            StmtKind::Error => return Err(internal(s.span, "a statement that did not parse")),
            StmtKind::Achieve(_) => {
                return Err(internal(s.span, "an LM-GEO statement (lmgeo rewrites it)"))
            }
        }
        Ok(())
    }

    /// A physical or parallel statement: its operands are pushed (values,
    /// then addresses), each condition (with its QUAND statement) becomes a
    /// code block jumped over here and run by a monitor task, and the
    /// instruction names a descriptor.
    fn physical(
        &mut self,
        op: O,
        statement: &str,
        form: String,
        values: &[&Expr],
        addrs: &[&Expr],
        blocks: &[(&Expr, Option<&Stmt>)],
    ) -> Result<(), Diagnostic> {
        let mut starts = Vec::new();
        if !blocks.is_empty() {
            let skip = self.em.new_label();
            self.em.op(O::Br, skip);
            for (c, body) in blocks {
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
            self.em.place(skip);
        }
        let mut pops = [0u32; 4];
        for v in values {
            let t = self.expr(v)?;
            let k = match t {
                Type::Int | Type::Real | Type::Bool => 0,
                Type::Vec => 1,
                _ => 2,
            };
            pops[k] += 1;
        }
        for a in addrs {
            self.addr(a)?;
            pops[3] += 1;
        }
        let d = self.em.motion(MotionDesc {
            statement: statement.to_string(),
            form: form.trim().to_string(),
            pops,
            blocks: starts,
        });
        self.em.op(op, d);
        Ok(())
    }

    fn physical_opts<'e>(
        &mut self,
        op: O,
        statement: &str,
        mut form: String,
        mut values: Vec<&'e Expr>,
        addrs: Vec<&'e Expr>,
        opts: &'e [MoveOpt],
    ) -> Result<(), Diagnostic> {
        let mut blocks: Vec<(&'e Expr, Option<&'e Stmt>)> = Vec::new();
        for o in opts {
            match &o.kind {
                MoveOptKind::Speed(e) => {
                    form.push_str(" VITESSE");
                    values.push(e)
                }
                MoveOptKind::Duration(e) => {
                    form.push_str(" DUREE");
                    values.push(e)
                }
                MoveOptKind::Frequency(e) => {
                    form.push_str(" FREQUENCE");
                    values.push(e)
                }
                MoveOptKind::Until(c) => {
                    form.push_str(" JUSQUA");
                    blocks.push((c, None))
                }
                MoveOptKind::NoWait => form.push_str(" SANS ATTENTE"),
                MoveOptKind::When { cond, body } => {
                    form.push_str(" QUAND");
                    blocks.push((cond, Some(&**body)))
                }
            }
        }
        self.physical(op, statement, form, &values, &addrs, &blocks)
    }

    fn motion(&mut self, m: &Move) -> Result<(), Diagnostic> {
        let mut form = String::new();
        if m.immediate {
            form.push_str("IMMEDIAT ");
        }
        let mut values: Vec<&Expr> = Vec::new();
        let mut addrs: Vec<&Expr> = Vec::new();
        let mode_word = |m: &Option<ModeSpec>| match m.as_ref().map(|m| &m.mode) {
            None | Some(MoveMode::Libre) => "LIBRE",
            Some(MoveMode::Cartesien) => "CARTESIEN",
            Some(MoveMode::Evitant { .. }) => "EVITANT",
        };
        let margin = |m: &Option<ModeSpec>| match m.as_ref().map(|m| &m.mode) {
            Some(MoveMode::Evitant { margin: Some(e) }) => Some(e.clone()),
            _ => None,
        };
        let mut margins: Vec<Expr> = Vec::new();
        match &m.target {
            MoveTarget::Frame(f) => addrs.push(f),
            MoveTarget::Axes { goals, robot } => {
                form.push_str("AXE ");
                for g in goals {
                    values.push(&g.joint);
                    values.push(&g.value);
                    form.push_str(if g.relative { "DE " } else { "A " });
                }
                values.extend(robot.iter().filter_map(|r| r.number.as_ref()));
            }
        }
        match &m.path {
            MovePath::To { goal, mode } => {
                values.push(goal);
                form.push_str(&format!("A {}", mode_word(mode)));
                margins.extend(margin(mode));
            }
            MovePath::By { delta, mode } => {
                values.push(delta);
                form.push_str(&format!("DE {}", mode_word(mode)));
                margins.extend(margin(mode));
            }
            MovePath::Via { points, goal, mode } => {
                for p in points {
                    values.push(&p.point);
                    form.push_str(&format!("VIA {} ", mode_word(&p.mode)));
                }
                values.push(goal);
                form.push_str(&format!("A {}", mode_word(mode)));
                margins.extend(margin(mode));
            }
            MovePath::Circle {
                tangent,
                arc,
                p1,
                p2,
            } => {
                form.push_str("SUIVANT CERCLE");
                if *tangent {
                    form.push_str(" TANGENT");
                }
                values.extend(arc.iter());
                values.push(p1);
                values.push(p2);
            }
            MovePath::Table(TableSource::File(f)) => form.push_str(&format!("SUIVANT {}", f.text)),
            MovePath::Table(TableSource::Path(p, _)) => form.push_str(&format!("SUIVANT \"{p}\"")),
            MovePath::Axes => {}
            MovePath::Error => return Err(internal(m.span, "a motion that did not parse")),
            MovePath::Achieve(_) => {
                return Err(internal(m.span, "an LM-GEO motion (lmgeo rewrites it)"))
            }
        }
        let margins_ref: Vec<&Expr> = margins.iter().collect();
        values.extend(margins_ref);
        self.physical_opts(O::Deplacer, "DEPLACER", form, values, addrs, &m.opts)
    }
}
