//! Expressions: types and resolutions recorded per expression, names,
//! function calls and constant folding of literals.

use super::{
    types, Builtin, Callee, Checker, Constant, Dims, ExprInfo, Resolution, Signature, Sym, Type,
};
use crate::diagnostic::Diagnostic;
use crate::syntax::ast::*;

impl Checker<'_> {
    pub(super) fn record(&mut self, e: &Expr, ty: Type, res: Option<Resolution>) -> Type {
        if self.opts.index_names {
            let name = match &e.kind {
                ExprKind::Name(n) => Some(n.span),
                ExprKind::Call { name, .. } => Some(name.span),
                _ => None,
            };
            if let Some(span) = name {
                let info = ExprInfo {
                    ty: ty.clone(),
                    res: res.clone(),
                };
                self.out.uses.insert(span, info);
            }
        }
        let (file, id) = (e.span.file.0 as usize, e.id.0 as usize);
        if let Some(slot) = self.out.exprs.get_mut(file).and_then(|f| f.get_mut(id)) {
            *slot = Some(ExprInfo {
                ty: ty.clone(),
                res,
            });
            return ty;
        }
        // An included file's expressions: its table grows here.
        if self.out.exprs.len() <= file {
            self.out.exprs.resize_with(file + 1, Vec::new);
        }
        let per_file = &mut self.out.exprs[file];
        if per_file.len() <= id {
            per_file.resize_with(id + 1, || None);
        }
        per_file[id] = Some(ExprInfo {
            ty: ty.clone(),
            res,
        });
        ty
    }

    pub(super) fn expr(&mut self, e: &Expr) -> Type {
        match &e.kind {
            ExprKind::Int(_) => self.record(e, Type::Entier, None),
            ExprKind::Real(_) => self.record(e, Type::Reel, None),
            ExprKind::Bool(_) => self.record(e, Type::Booleen, None),
            ExprKind::Str(_) => self.record(e, Type::Chaine, None),
            ExprKind::Error => self.record(e, Type::Error, None),
            ExprKind::Unary { op, operand } => {
                let t = self.expr(operand);
                match types::unary(*op, &t) {
                    Ok(r) => self.record(e, r, None),
                    Err(m) => {
                        self.error(e.span, m);
                        self.record(e, Type::Error, None)
                    }
                }
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let l = self.expr(lhs);
                let r = self.expr(rhs);
                match types::binary(*op, &l, &r) {
                    Ok(t) => self.record(e, t, None),
                    Err(m) => {
                        self.error(e.span, m);
                        self.record(e, Type::Error, None)
                    }
                }
            }
            ExprKind::Name(n) => self.name_expr(e, n),
            ExprKind::Call { name, args } => self.call_expr(e, name, args),
        }
    }

    pub(super) fn name_expr(&mut self, e: &Expr, n: &Name) -> Type {
        match self.lookup(&n.text).cloned() {
            Some((Sym::Var(v), _)) => {
                let t = self.out.var(v).ty.clone();
                self.record(e, t, Some(Resolution::Var(v)))
            }
            Some((Sym::Unit(u), _)) => {
                let sig = self.out.unit(u).sig.clone();
                self.fn_value(e, n, &sig, Callee::Unit(u), &[])
            }
            Some((Sym::Ext(sig), _)) => self.fn_value(e, n, &sig, Callee::Ext(n.text.clone()), &[]),
            None => {
                if let Some(c) = Constant::lookup(&n.text) {
                    return self.record(e, c.ty(), Some(Resolution::Constant(c)));
                }
                if let Some(k) = self.channel(&n.text) {
                    return self.record(e, Type::Entier, Some(Resolution::Channel(k)));
                }
                if let Some(b) = Builtin::lookup(&n.text) {
                    if b.callable_bare() {
                        let t = b.check(&[]).unwrap_or(Type::Error);
                        return self.record(e, t, Some(Resolution::Builtin(b)));
                    }
                    self.error(
                        n.span,
                        format!(
                            "`{}` is a function: it needs its arguments in parentheses",
                            n.text
                        ),
                    );
                    return self.record(e, Type::Error, None);
                }
                if !n.text.is_empty() {
                    let mut d = Diagnostic::error(n.span, format!("`{}` is not declared", n.text));
                    if let Some(s) = self.suggest(&n.text) {
                        d = d.with_note(format!("help: did you mean `{s}`?"));
                    }
                    self.out.diagnostics.push(d);
                }
                self.record(e, Type::Error, None)
            }
        }
    }

    pub(super) fn fn_value(
        &mut self,
        e: &Expr,
        n: &Name,
        sig: &Signature,
        callee: Callee,
        args: &[Expr],
    ) -> Type {
        if sig.kind != UnitKind::Fonction {
            self.error(
                n.span,
                format!("`{}` is a PROCEDURE: it has no value", n.text),
            );
            for a in args {
                self.expr(a);
            }
            return self.record(e, Type::Error, None);
        }
        self.args(n, sig, args);
        let t = sig.result.clone().unwrap_or(Type::Error);
        self.record(e, t, Some(Resolution::Call(callee)))
    }

    pub(super) fn call_expr(&mut self, e: &Expr, name: &Name, args: &[Expr]) -> Type {
        match self.lookup(&name.text).cloned() {
            Some((Sym::Var(v), _)) => {
                let vt = self.out.var(v).ty.clone();
                let Type::Array(base, dims) = vt else {
                    self.error(
                        name.span,
                        format!("`{}` is {vt}, not an array or a function", name.text),
                    );
                    for a in args {
                        self.expr(a);
                    }
                    return self.record(e, Type::Error, None);
                };
                if let Dims::Fixed(d) = &dims {
                    if d.len() != args.len() {
                        self.error(
                            e.span,
                            format!(
                                "`{}` has {} dimension{}, given {} ind{}",
                                name.text,
                                d.len(),
                                if d.len() == 1 { "" } else { "s" },
                                args.len(),
                                if args.len() == 1 { "ex" } else { "ices" }
                            ),
                        );
                    }
                    for (a, bound) in args.iter().zip(d) {
                        if let Some(k) = const_int(a) {
                            if k < 1 || k > *bound {
                                self.error(
                                    a.span,
                                    format!(
                                        "index {k} is out of the bounds 1..{bound} of `{}`",
                                        name.text
                                    ),
                                );
                            }
                        }
                    }
                }
                for a in args {
                    self.want(a, &Type::Entier, "an index");
                }
                self.record(e, Type::of_base(base), Some(Resolution::Element(v)))
            }
            Some((Sym::Unit(u), _)) => {
                let sig = self.out.unit(u).sig.clone();
                self.fn_value(e, name, &sig, Callee::Unit(u), args)
            }
            Some((Sym::Ext(sig), _)) => {
                self.fn_value(e, name, &sig, Callee::Ext(name.text.clone()), args)
            }
            None => {
                let types: Vec<Type> = args.iter().map(|a| self.expr(a)).collect();
                if let Some(b) = Builtin::lookup(&name.text) {
                    return match b.check(&types) {
                        Ok(t) => self.record(e, t, Some(Resolution::Builtin(b))),
                        Err(m) => {
                            self.error(e.span, format!("`{}` {m}", name.text));
                            self.record(e, Type::Error, Some(Resolution::Builtin(b)))
                        }
                    };
                }
                if !name.text.is_empty() {
                    let mut d = Diagnostic::error(
                        name.span,
                        format!("the function or array `{}` is not declared", name.text),
                    );
                    if let Some(s) = self.suggest(&name.text) {
                        d = d.with_note(format!("help: did you mean `{s}`?"));
                    }
                    self.out.diagnostics.push(d);
                }
                self.record(e, Type::Error, None)
            }
        }
    }
}

/// The value of a constant integer expression (literals, + - * /, unary -).
pub fn const_int(e: &Expr) -> Option<i64> {
    match &e.kind {
        ExprKind::Int(v) => Some(*v),
        ExprKind::Unary {
            op: UnOp::Neg,
            operand,
        } => const_int(operand)?.checked_neg(),
        ExprKind::Binary { op, lhs, rhs } => {
            let (a, b) = (const_int(lhs)?, const_int(rhs)?);
            match op {
                BinOp::Add => a.checked_add(b),
                BinOp::Sub => a.checked_sub(b),
                BinOp::Mul => a.checked_mul(b),
                BinOp::Div if b != 0 => a.checked_div(b),
                _ => None,
            }
        }
        _ => None,
    }
}

/// The value of a numeric literal (possibly negated).
pub(super) fn const_real(e: &Expr) -> Option<f64> {
    match &e.kind {
        ExprKind::Int(v) => Some(*v as f64),
        ExprKind::Real(v) => Some(*v),
        ExprKind::Unary {
            op: UnOp::Neg,
            operand,
        } => const_real(operand).map(|v| -v),
        _ => None,
    }
}
