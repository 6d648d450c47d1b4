//! Procedure calls: arguments against parameter modes and types, and
//! calls of names the checker could not resolve.

use super::{unit_word, Builtin, Callee, Checker, Dims, Resolution, Signature, Sym, Type};
use crate::diagnostic::Diagnostic;
use crate::syntax::ast::*;

impl Checker<'_> {
    pub(super) fn channel(&self, name: &str) -> Option<i64> {
        self.opts
            .channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, k)| *k)
    }

    pub(super) fn call_stmt(&mut self, name: &Name, args: &[Expr]) {
        let found = match self.lookup(&name.text).cloned() {
            Some((Sym::Unit(u), _)) => Some((self.out.unit(u).sig.clone(), Callee::Unit(u))),
            Some((Sym::Ext(sig), _)) => Some((sig, Callee::Ext(name.text.clone()))),
            other => {
                self.call_stmt_unresolved(name, args, other.is_some());
                None
            }
        };
        if let Some((sig, callee)) = found {
            if sig.kind == UnitKind::Fonction {
                self.error(
                    name.span,
                    format!(
                        "`{}` is a FONCTION: use its value in an expression",
                        name.text
                    ),
                );
            }
            self.out.names.insert(name.span, Resolution::Call(callee));
            self.args(name, &sig, args);
        }
    }

    /// A called name that is a variable (`is_var`) or is not declared.
    pub(super) fn call_stmt_unresolved(&mut self, name: &Name, args: &[Expr], is_var: bool) {
        if is_var {
            self.error(
                name.span,
                format!("`{}` is a variable, not a procedure", name.text),
            );
            return;
        }
        for a in args {
            self.expr(a);
        }
        let note = match self.top_units.get(&name.text) {
            Some(u) => format!(
                "a unit `{}` is compiled beside this one: declare it with `EXT {} {}(…);`",
                name.text,
                unit_word(self.out.unit(*u).kind),
                name.text
            ),
            None => format!(
                "declare it with `EXT PROCEDURE {}(…);` if it is compiled elsewhere",
                name.text
            ),
        };
        let d = Diagnostic::error(
            name.span,
            format!("the procedure `{}` is not declared", name.text),
        )
        .with_note(note);
        let d = match self.suggest(&name.text) {
            Some(s) => d.with_note(format!("help: did you mean `{s}`?")),
            None => d,
        };
        self.out.diagnostics.push(d);
    }

    /// Arguments against a signature: count, types and modes.
    pub(super) fn args(&mut self, name: &Name, sig: &Signature, args: &[Expr]) {
        if args.len() != sig.params.len() {
            self.error(
                name.span,
                format!(
                    "`{}` takes {} argument{}, given {}",
                    name.text,
                    sig.params.len(),
                    if sig.params.len() == 1 { "" } else { "s" },
                    args.len()
                ),
            );
        }
        for (i, (a, (mode, want))) in args.iter().zip(&sig.params).enumerate() {
            let n = i + 1;
            let is_array = matches!(want, Type::Array(..));
            if is_array || *mode == ParamMode::Adr {
                // By address: a variable of exactly the parameter's type.
                let t = if matches!(a.kind, ExprKind::Name(_) | ExprKind::Call { .. }) {
                    self.lvalue_or_state(a)
                } else {
                    self.expr(a);
                    self.error(
                        a.span,
                        format!("argument {n} is passed by address (ADR): it must be a variable"),
                    );
                    continue;
                };
                let ok = match (want, &t) {
                    (_, Type::Error) => true,
                    (Type::Array(b, Dims::Open), Type::Array(b2, _)) => b == b2,
                    (Type::Array(b, d), Type::Array(b2, d2)) => b == b2 && d == d2,
                    (w, t) => w == t,
                };
                if !ok {
                    self.error(
                        a.span,
                        format!("argument {n} must be a variable of type {want}, found {t}"),
                    );
                }
            } else if *mode == ParamMode::Etat {
                let t = self.expr(a);
                let is_state_or_var = matches!(
                    self.out.expr(a).and_then(|i| i.res.clone()),
                    Some(Resolution::Builtin(b)) if b.is_state()
                ) || matches!(
                    self.out.expr(a).and_then(|i| i.res.clone()),
                    Some(Resolution::Var(_) | Resolution::Element(_))
                );
                if !is_state_or_var {
                    self.error(a.span, format!("argument {n} is an ETAT parameter: pass a state variable or a variable"));
                }
                if !t.fits(want) {
                    self.error(a.span, format!("argument {n} must be {want}, found {t}"));
                }
            } else {
                let t = self.expr(a);
                if !t.fits(want) {
                    self.error(a.span, format!("argument {n} must be {want}, found {t}"));
                }
            }
        }
    }

    pub(super) fn lvalue_or_state(&mut self, a: &Expr) -> Type {
        let name = match &a.kind {
            ExprKind::Name(n) => n,
            ExprKind::Call { name, .. } => &**name,
            _ => return self.expr(a),
        };
        if self.lookup(&name.text).is_none()
            && Builtin::lookup(&name.text).is_some_and(Builtin::is_state)
        {
            let t = self.expr(a);
            self.error(
                a.span,
                "a state variable cannot be passed by address (ADR); pass it ETAT or VAL",
            );
            return t;
        }
        self.lvalue(a, "an ADR argument")
    }

    // ----- expressions ---------------------------------------------------
}
