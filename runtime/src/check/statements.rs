//! Statements (lm.md §5, §8): conditions, RETOUR, input and output,
//! assignments and the places a value may be stored.

use super::{
    const_int, const_real, unit_word, Builtin, Checker, Constant, Resolution, Sym, Type, VarKind,
};
use crate::diagnostic::{Diagnostic, Span};
use crate::syntax::ast::*;

impl Checker<'_> {
    pub(super) fn stmts(&mut self, list: &[Stmt]) {
        for s in list {
            self.stmt(s);
        }
    }

    pub(super) fn cond(&mut self, e: &Expr, what: &str) {
        let t = self.expr(e);
        if !t.fits(&Type::Booleen) {
            self.error(e.span, format!("{what} must be a BOOLEEN, found {t}"));
        }
    }

    pub(super) fn want(&mut self, e: &Expr, want: &Type, what: &str) -> Type {
        let t = self.expr(e);
        if !t.fits(want) {
            self.error(e.span, format!("{what} must be {want}, found {t}"));
        }
        t
    }

    pub(super) fn want_num(&mut self, e: &Expr, what: &str) {
        let t = self.expr(e);
        if !t.is_numeric() {
            self.error(e.span, format!("{what} must be a number, found {t}"));
        }
    }

    pub(super) fn cur_kind(&self) -> UnitKind {
        self.cur_unit
            .map_or(UnitKind::Programme, |u| self.out.unit(u).kind)
    }

    pub(super) fn stmt(&mut self, s: &Stmt) {
        match &s.kind {
            StmtKind::Assign { target, value } => self.assign(target, value),
            StmtKind::Call { name, args } => self.call_stmt(name, args),
            StmtKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                self.cond(cond, "the condition of SI");
                self.stmts(then_branch);
                if let Some(e) = else_branch {
                    self.stmts(e);
                }
            }
            StmtKind::While { cond, body } => {
                self.cond(cond, "the condition of TANTQUE");
                self.stmts(body);
            }
            StmtKind::For {
                var,
                from,
                to,
                step,
                body,
            } => {
                match self.lookup(&var.text).cloned() {
                    Some((Sym::Var(v), _)) => {
                        let vi = self.out.var(v).clone();
                        if vi.ty != Type::Entier {
                            self.error(
                                var.span,
                                format!(
                                    "the loop variable `{}` must be an ENTIER, found {}",
                                    var.text, vi.ty
                                ),
                            );
                        }
                        self.out.names.insert(var.span, Resolution::Var(v));
                    }
                    _ if !var.text.is_empty() => self.error(
                        var.span,
                        format!("the loop variable `{}` is not declared", var.text),
                    ),
                    _ => {}
                }
                self.want(from, &Type::Entier, "the start of POUR");
                self.want(to, &Type::Entier, "the end of POUR");
                if let Some(st) = step {
                    self.want(st, &Type::Entier, "the step of POUR");
                    if const_int(st) == Some(0) {
                        self.error(st.span, "the step of POUR cannot be 0");
                    }
                }
                self.stmts(body);
            }
            StmtKind::Case { arms, otherwise } => {
                for a in arms {
                    self.cond(&a.cond, "a guard of CAS");
                    self.stmt(&a.stmt);
                }
                if let Some(o) = otherwise {
                    self.stmt(o);
                }
            }
            StmtKind::Pause(arms) => {
                for a in arms {
                    self.cond(&a.cond, "a guard of PAUSE");
                    self.stmt(&a.stmt);
                }
            }
            StmtKind::Block(b) | StmtKind::Cycle(b) => self.stmts(b),
            StmtKind::Cobegin(b) => self.cobegin(b),
            StmtKind::Goto(l) => {
                if !l.text.is_empty() && self.label_known(&l.text).is_none() {
                    self.error(
                        l.span,
                        format!("the label `{}` is not defined in this unit", l.text),
                    );
                } else if !l.text.is_empty() {
                    self.jump_within_when(l);
                }
                self.goto_stays_in_block(&l.text, l.span);
            }
            StmtKind::Return(v) => {
                if let Some(q) = self.when_stmt {
                    let d = Diagnostic::error(s.span, "RETOUR inside the statement of a QUAND")
                        .with_label(q, "this QUAND's statement runs as a task of its own")
                        .with_note(
                            "help: the statement ends by itself; to leave the unit, test a \
                             variable the QUAND sets after its statement",
                        );
                    self.out.diagnostics.push(d);
                }
                self.ret(s.span, v.as_ref())
            }
            StmtKind::Write { items, target } => {
                for it in items {
                    let t = self.expr(it);
                    if matches!(t, Type::Array(..) | Type::Fichier | Type::Void) {
                        self.error(it.span, format!("ECRIRE cannot print {t}"));
                    }
                }
                self.io_target(target, true);
                if let IoTarget::Channels(chs) = target {
                    for it in items {
                        if matches!(it.kind, ExprKind::Str(_)) {
                            self.error(
                                it.span,
                                "a channel carries values: a string cannot be written SUR VOIE",
                            );
                        }
                    }
                    self.channel_pairs(s.span, "ECRIRE", "values", items.len(), chs.len(), true);
                }
            }
            StmtKind::Read { targets, source } => {
                for t in targets {
                    let ty = self.lvalue(t, "LIRE");
                    if matches!(ty, Type::Array(..) | Type::Fichier) {
                        self.error(t.span, format!("LIRE cannot read {ty}"));
                    }
                }
                self.io_target(source, false);
                if let IoTarget::Channels(chs) = source {
                    self.channel_pairs(
                        s.span,
                        "LIRE",
                        "variables",
                        targets.len(),
                        chs.len(),
                        false,
                    );
                }
            }
            StmtKind::Rewind(f) => {
                self.file_name(f);
            }
            StmtKind::Lier { frame, to, by } => {
                self.frame_var(frame, "LIER");
                self.want(to, &Type::Repere, "the frame linked to");
                if !matches!(to.kind, ExprKind::Name(_) | ExprKind::Call { .. }) {
                    self.error(to.span, "LIER links two frames (REPERE)");
                }
                if let Some(b) = by {
                    self.want(b, &Type::Trsf, "the transform after PAR");
                }
            }
            StmtKind::Delier { frame, from } => {
                self.want(frame, &Type::Repere, "the frame of DELIER");
                if let Some(f) = from {
                    self.want(f, &Type::Repere, "the frame after DE");
                }
            }
            StmtKind::Manuel(r) => self.robot(r.as_ref()),
            StmtKind::Move(m) => self.motion(m),
            StmtKind::SetSpeed { robot, value, .. } => {
                self.robot(robot.as_deref());
                self.want_num(value, "the speed coefficient");
                if let Some(v) = const_real(value) {
                    if !(v > 0.0 && v <= 1.0) {
                        self.error(
                            value.span,
                            format!("the speed coefficient must be in (0, 1], found {v}"),
                        );
                    }
                }
            }
            StmtKind::Gripper {
                action,
                robot,
                opts,
                ..
            } => {
                self.robot(robot.as_deref());
                if let GripperAction::Spread { value, .. } = action {
                    self.want_num(value, "the opening");
                }
                self.opts(opts);
            }
            StmtKind::Actuate {
                tool,
                robot,
                params,
                opts,
                ..
            } => {
                if let Some(t) = tool {
                    self.want(t, &Type::Entier, "the tool number");
                }
                self.robot(robot.as_deref());
                for p in params {
                    self.want_num(p, "a tool parameter");
                }
                self.opts(opts);
            }
            StmtKind::StopRobot(n) => {
                if let Some(n) = n {
                    self.want(n, &Type::Entier, "the robot number");
                }
            }
            StmtKind::StopTool { tool, robot } => {
                if let Some(t) = tool {
                    self.want(t, &Type::Entier, "the tool number");
                }
                self.robot(robot.as_deref());
            }
            StmtKind::When { cond, body } => {
                self.cond(cond, "the condition of QUAND");
                self.when_body(s.span, body);
            }
            StmtKind::Enable(l) | StmtKind::Disable(l) => {
                let known = self
                    .frames
                    .last()
                    .and_then(|f| f.when_labels.get(&l.text))
                    .is_some();
                if !known && !l.text.is_empty() {
                    self.error(
                        l.span,
                        format!("`{}` is not the label of a QUAND in this unit", l.text),
                    );
                }
            }
            StmtKind::Send { value, to } => {
                let mut what = None;
                if let Some(v) = value {
                    let t = self.expr(v);
                    if matches!(t, Type::Array(..) | Type::Fichier | Type::Chaine) {
                        self.error(v.span, format!("ENVOYER cannot send {t}"));
                    }
                    what = Some(t);
                }
                self.block_name(to);
                self.note_send(&to.text, what);
            }
            StmtKind::Receive { target, from } => {
                let what = target.as_ref().map(|t| self.lvalue(t, "RECEVOIR"));
                self.block_name(from);
                self.note_receive(&from.text, what, s.span);
            }
            StmtKind::Achieve(_) => self.geo_refused(s.span),
            StmtKind::Empty | StmtKind::Error => {}
        }
    }

    pub(super) fn geo_refused(&mut self, span: Span) {
        let d = Diagnostic::error(span, "this is LM-GEO, not plain LM")
            .with_note("translate the program with `lmgeo FILE.lmg -o FILE.lm`, then check or run the LM it writes");
        self.out.diagnostics.push(d);
    }

    pub(super) fn block_name(&mut self, b: &Name) {
        let known = self
            .frames
            .last()
            .and_then(|f| f.blocks.get(&b.text))
            .is_some();
        if !known && !b.text.is_empty() {
            self.error(
                b.span,
                format!(
                    "`{}` is not the name of a CODEBUT block in this unit",
                    b.text
                ),
            );
        }
    }

    pub(super) fn ret(&mut self, span: Span, v: Option<&Expr>) {
        let kind = self.cur_kind();
        match (kind, v) {
            (UnitKind::Fonction, None) => self.error(
                span,
                "a FONCTION returns a value: write `RETOUR expression;`",
            ),
            (UnitKind::Fonction, Some(e)) => {
                let want = self
                    .cur_unit
                    .and_then(|u| self.out.unit(u).sig.result.clone())
                    .unwrap_or(Type::Error);
                let t = self.expr(e);
                if !t.fits(&want) {
                    self.error(e.span, format!("this FONCTION returns {want}, found {t}"));
                }
            }
            (_, Some(e)) => {
                self.expr(e);
                let unit = unit_word(kind);
                self.error(
                    span,
                    format!("a {unit} returns no value: `RETOUR` takes no expression here"),
                );
            }
            (_, None) => {}
        }
    }

    /// `ECRIRE items SUR VOIE chs` / `LIRE vars SUR VOIE chs`: one value
    /// per channel (paired in order), or every value on one channel in turn,
    /// or (ECRIRE) one value on every channel (docs/decisions-tools.md).
    fn channel_pairs(
        &mut self,
        span: Span,
        what: &str,
        things: &str,
        n: usize,
        chans: usize,
        writing: bool,
    ) {
        if n == chans || chans == 1 || (writing && n == 1) {
            return;
        }
        let d = Diagnostic::error(
            span,
            format!("{what} of {n} {things} SUR VOIE {chans} channels: they are taken in pairs"),
        )
        .with_note(if writing {
            "help: give one value per channel, one channel for all the values, or one value for all the channels"
        } else {
            "help: give one variable per channel, or one channel for all the variables"
        });
        self.out.diagnostics.push(d);
    }

    pub(super) fn io_target(&mut self, t: &IoTarget, writing: bool) {
        match t {
            IoTarget::Terminal => {}
            IoTarget::File(f) => {
                if f.text == "SIMUL" && self.lookup("SIMUL").is_none() {
                    if !writing {
                        self.error(f.span, "SIMUL takes commands: it can be written, not read");
                    }
                    self.out.names.insert(f.span, Resolution::Simul);
                } else {
                    self.file_name(f);
                }
            }
            IoTarget::Channels(chs) => {
                for c in chs {
                    self.want(c, &Type::Entier, "a channel number");
                }
            }
        }
    }

    pub(super) fn file_name(&mut self, f: &Name) {
        match self.lookup(&f.text).cloned() {
            Some((Sym::Var(v), _)) => {
                let ty = self.out.var(v).ty.clone();
                if ty != Type::Fichier {
                    self.error(f.span, format!("`{}` is {ty}, not a FICHIER", f.text));
                }
                self.out.names.insert(f.span, Resolution::Var(v));
            }
            _ if !f.text.is_empty() => {
                self.error(f.span, format!("the file `{}` is not declared", f.text))
            }
            _ => {}
        }
    }

    pub(super) fn assign(&mut self, target: &Expr, value: &Expr) {
        let tt = self.lvalue(target, "an assignment");
        let vt = self.expr(value);
        if matches!(tt, Type::Array(..)) {
            self.error(
                target.span,
                "a whole array cannot be assigned; assign its elements",
            );
        } else if tt == Type::Fichier {
            self.error(target.span, "a FICHIER cannot be assigned");
        } else if !vt.fits(&tt) {
            let hint = if tt == Type::Entier && vt == Type::Reel {
                " (use ENT(x) to truncate)"
            } else {
                ""
            };
            self.error(value.span, format!("cannot assign {vt} to {tt}{hint}"));
        }
    }

    /// A designator that may be assigned; returns its type.
    pub(super) fn lvalue(&mut self, e: &Expr, what: &str) -> Type {
        let (name, args) = match &e.kind {
            ExprKind::Name(n) => (n, None),
            ExprKind::Call { name, args } => (&**name, Some(args)),
            ExprKind::Error => return Type::Error,
            _ => {
                self.expr(e);
                self.error(e.span, format!("{what} needs a variable here"));
                return Type::Error;
            }
        };
        match self.lookup(&name.text).cloned() {
            Some((Sym::Var(v), _)) => {
                let t = self.expr(e);
                let vi = self.out.var(v);
                if let VarKind::Param(ParamMode::Etat) = vi.kind {
                    self.error(
                        e.span,
                        format!("`{}` is an ETAT parameter: it is read-only", name.text),
                    );
                }
                t
            }
            Some((Sym::Unit(_) | Sym::Ext(_), _)) => {
                self.error(
                    name.span,
                    format!("`{}` is a procedure or function, not a variable", name.text),
                );
                Type::Error
            }
            None => {
                if let Some(b) = Builtin::lookup(&name.text) {
                    if b.is_state() {
                        let msg = if matches!(b, Builtin::Robot | Builtin::Station) {
                            format!(
                                "`{}` is a state frame: it cannot be assigned; move it with DEPLACER",
                                name.text
                            )
                        } else {
                            format!("`{}` is a state variable: it is read-only", name.text)
                        };
                        self.error(name.span, msg);
                    } else {
                        self.error(
                            name.span,
                            format!("`{}` is a built-in function, not a variable", name.text),
                        );
                    }
                    return Type::Error;
                }
                if Constant::lookup(&name.text).is_some() || self.channel(&name.text).is_some() {
                    self.error(
                        name.span,
                        format!(
                            "`{}` is a predeclared constant: it cannot be assigned",
                            name.text
                        ),
                    );
                    return Type::Error;
                }
                if let Some(args) = args {
                    for a in args {
                        self.expr(a);
                    }
                }
                self.error(name.span, format!("`{}` is not declared", name.text));
                Type::Error
            }
        }
    }
}
