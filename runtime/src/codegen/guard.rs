//! The guards of QUAND (thesis ch. 1 §9 a): "each time the interpreter
//! meets a guarded command it substitutes their current values for the
//! guard's variables (other than the state variables)". The codegen copies
//! each such variable read into a hidden local of the unit where the QUAND
//! is met, and compiles the guard's block to read the copy.

use super::{Storage, UnitCompiler};
use crate::check::Resolution;
use crate::diagnostic::{Diagnostic, Span};
use crate::lme::object::{area, Type};
use crate::lme::Opcode as O;
use crate::syntax::ast::{Expr, ExprKind};

impl UnitCompiler<'_> {
    /// Emits, at the QUAND statement, the copies of `cond`'s frozen reads
    /// (a variable or an array element that is not a state: not an ETAT
    /// parameter, not a REPERE — a frame is where the world puts it — and
    /// not a sensor) into hidden locals, and records them so that the
    /// guard's block reads the copies. Returns the spans recorded, for
    /// [`thaw`](Self::thaw).
    pub(super) fn freeze(&mut self, cond: &Expr) -> Result<Vec<Span>, Diagnostic> {
        let mut reads = Vec::new();
        self.frozen_reads(cond, &mut reads)?;
        let mut done = Vec::new();
        for e in reads {
            if self.frozen.contains_key(&e.span) {
                continue;
            }
            let t = self.expr(e)?;
            let ar = area::of(t);
            let n = self.new_local(ar, "");
            let op = match t {
                Type::Int => O::StLI,
                Type::Real => O::StLR,
                Type::Bool => O::StLB,
                Type::Vec => O::StLV,
                _ => O::StLT,
            };
            self.em.op(op, n);
            self.frozen.insert(e.span, (t, n));
            done.push(e.span);
        }
        Ok(done)
    }

    /// Forgets the copies of one guard once its block is compiled.
    pub(super) fn thaw(&mut self, spans: &[Span]) {
        for s in spans {
            self.frozen.remove(s);
        }
    }

    /// The load of `e`'s frozen copy, if the guard being compiled froze it.
    pub(super) fn frozen_load(&mut self, e: &Expr) -> Option<Type> {
        let &(t, n) = self.frozen.get(&e.span)?;
        let op = match t {
            Type::Int => O::LdLI,
            Type::Real => O::LdLR,
            Type::Bool => O::LdLB,
            Type::Vec => O::LdLV,
            _ => O::LdLT,
        };
        self.em.op(op, n);
        Some(t)
    }

    fn frozen_reads<'e>(&self, e: &'e Expr, out: &mut Vec<&'e Expr>) -> Result<(), Diagnostic> {
        let (_, res) = self.info(e)?;
        match (&e.kind, res) {
            (ExprKind::Name(_), Some(Resolution::Var(v))) if self.frozen_var(v, false) => {
                out.push(e)
            }
            (ExprKind::Call { args, .. }, Some(Resolution::Element(v))) => {
                if self.frozen_var(v, true) {
                    out.push(e);
                } else {
                    for a in args {
                        self.frozen_reads(a, out)?;
                    }
                }
            }
            (ExprKind::Call { args, .. }, _) => {
                for a in args {
                    self.frozen_reads(a, out)?;
                }
            }
            (ExprKind::Unary { operand, .. }, _) => self.frozen_reads(operand, out)?,
            (ExprKind::Binary { lhs, rhs, .. }, _) => {
                self.frozen_reads(lhs, out)?;
                self.frozen_reads(rhs, out)?;
            }
            _ => {}
        }
        Ok(())
    }

    /// Whether a read of `v` (an element of it when `element`) is a value
    /// to freeze (not a state, not a whole array).
    fn frozen_var(&self, v: crate::check::VarId, element: bool) -> bool {
        let Some(s) = self.vars.get(&v).copied().or_else(|| {
            let vi = self.checked.var(v);
            super::lme_type(&vi.ty).map(|(ty, array)| super::VarSlot {
                storage: Storage::Global(0),
                ty,
                array,
            })
        }) else {
            return false;
        };
        s.array == element
            && !matches!(s.storage, Storage::State(_))
            && matches!(
                s.ty,
                Type::Int | Type::Real | Type::Bool | Type::Vec | Type::Trsf
            )
    }
}
