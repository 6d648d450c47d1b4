//! Expressions: postfix code that leaves a value on the stack of its type
//! (a REPERE leaves its position, a TRSF), variable loads, stores and
//! addresses, built-in functions, sensors and function calls.

use super::{unresolved, Storage, UnitCompiler, VarSlot};
use crate::check::builtins::{Builtin, Constant};
use crate::check::{self, Resolution};
use crate::diagnostic::Diagnostic;
use crate::lme::object::{Const, ParamMode, Type, UnitKind};
use crate::lme::opcode::Sensor;
use crate::lme::Opcode as O;
use crate::syntax::ast::{self, BinOp, Expr, ExprKind, UnOp};

/// The stack a value of this type lives on, as a type: REPERE → TRSF.
fn value_type(t: Type) -> Type {
    if t == Type::Frame {
        Type::Trsf
    } else {
        t
    }
}

fn load_op(s: Storage, ty: Type) -> Option<(O, u32)> {
    use Type::*;
    Some(match (s, ty) {
        (Storage::Local(_, n), t) => (
            match t {
                Int => O::LdLI,
                Real => O::LdLR,
                Bool => O::LdLB,
                Vec => O::LdLV,
                Trsf => O::LdLT,
                Frame => O::LdLF,
                File => return None,
            },
            n,
        ),
        (Storage::Global(k), t) => (
            match t {
                Int => O::LdGI,
                Real => O::LdGR,
                Bool => O::LdGB,
                Vec => O::LdGV,
                Trsf => O::LdGT,
                Frame => O::LdGF,
                File => return None,
            },
            k,
        ),
        (Storage::Ref(n), t) => (
            match t {
                Int => O::LdAI,
                Real => O::LdAR,
                Bool => O::LdAB,
                Vec => O::LdAV,
                Trsf => O::LdAT,
                Frame => O::LdAF,
                File => return None,
            },
            n,
        ),
        (Storage::State(n), t) => (
            match t {
                Int => O::LdEI,
                Real => O::LdER,
                Bool => O::LdEB,
                Vec => O::LdEV,
                Trsf => O::LdET,
                Frame => O::LdEF,
                File => return None,
            },
            n,
        ),
    })
}

fn sensor_of(b: Builtin, nargs: usize) -> Option<Sensor> {
    use Builtin as B;
    Some(match b {
        B::Robot => Sensor::Robot,
        B::Fx => Sensor::Fx,
        B::Fy => Sensor::Fy,
        B::Fz => Sensor::Fz,
        B::Mx => Sensor::Mx,
        B::My => Sensor::My,
        B::Mz => Sensor::Mz,
        B::Force => Sensor::Force,
        B::Vision if nargs >= 2 => Sensor::VisionObj,
        B::Vision => Sensor::Vision,
        B::TempsDepl => Sensor::TempsDepl,
        B::EnDepl => Sensor::EnDepl,
        B::EnAct => Sensor::EnAct,
        B::Ecart => Sensor::Ecart,
        B::Pression => Sensor::Pression,
        B::Axe => Sensor::Axe,
        B::Contact => Sensor::Contact,
        B::SignBoo => Sensor::SignBoo,
        B::SignEnt => Sensor::SignEnt,
        B::SignRee => Sensor::SignRee,
        B::SignVec => Sensor::SignVec,
        B::SignTrsf => Sensor::SignTrsf,
        B::Temps => Sensor::Temps,
        B::Station => Sensor::Station,
        _ => return None,
    })
}

impl UnitCompiler<'_> {
    pub(super) fn info(&self, e: &Expr) -> Result<(check::Type, Option<Resolution>), Diagnostic> {
        let i = self
            .checked
            .expr(e)
            .ok_or_else(|| unresolved(e.span, "this expression"))?;
        if i.ty.is_error() {
            return Err(unresolved(e.span, "this expression"));
        }
        Ok((i.ty.clone(), i.res.clone()))
    }

    /// Emits `e`, converting an ENTIER to REEL where `want` is REEL.
    pub(super) fn want(&mut self, e: &Expr, want: Type) -> Result<(), Diagnostic> {
        if let (ExprKind::Int(i), Type::Real) = (&e.kind, want) {
            // a literal converts at compile time
            self.em.push_const(Const::Real(*i as f64));
            return Ok(());
        }
        let t = self.expr(e)?;
        if t == Type::Int && want == Type::Real {
            self.em.op(O::I2R, 0);
        }
        Ok(())
    }

    fn real(&mut self, e: &Expr) -> Result<(), Diagnostic> {
        self.want(e, Type::Real)
    }

    pub(super) fn load(&mut self, s: VarSlot, span: ast::Name) -> Result<(), Diagnostic> {
        let (op, arg) =
            load_op(s.storage, s.ty).ok_or_else(|| unresolved(span.span, "this load"))?;
        self.em.op(op, arg);
        Ok(())
    }

    /// Stores the value on top of its stack into a variable.
    pub(super) fn store(
        &mut self,
        s: VarSlot,
        span: crate::diagnostic::Span,
    ) -> Result<(), Diagnostic> {
        use Type::*;
        match (s.storage, s.ty) {
            (Storage::Local(_, n), t @ (Int | Real | Bool | Vec | Trsf)) => {
                let op = match t {
                    Int => O::StLI,
                    Real => O::StLR,
                    Bool => O::StLB,
                    Vec => O::StLV,
                    _ => O::StLT,
                };
                self.em.op(op, n)
            }
            (Storage::Global(k), t @ (Int | Real | Bool | Vec | Trsf)) => {
                let op = match t {
                    Int => O::StGI,
                    Real => O::StGR,
                    Bool => O::StGB,
                    Vec => O::StGV,
                    _ => O::StGT,
                };
                self.em.op(op, k)
            }
            (Storage::State(_), _) | (_, File) => {
                return Err(Diagnostic::error(span, "this variable cannot be assigned"))
            }
            _ => {
                self.addr_of_slot(s, span)?;
                self.em.op(O::StInd, s.ty.code() as u32)
            }
        }
        Ok(())
    }

    /// Pushes the address of a whole variable (an array: its descriptor).
    pub(super) fn addr_of_slot(
        &mut self,
        s: VarSlot,
        span: crate::diagnostic::Span,
    ) -> Result<(), Diagnostic> {
        use Type::*;
        let (op, arg) = match s.storage {
            Storage::Local(ar, n) if s.array || ar == crate::lme::object::area::ARRAY => {
                (O::AdLArr, n)
            }
            Storage::Local(_, n) => (
                match s.ty {
                    Int => O::AdLI,
                    Real => O::AdLR,
                    Bool => O::AdLB,
                    Vec => O::AdLV,
                    Trsf => O::AdLT,
                    Frame => O::AdLF,
                    File => O::AdLFi,
                },
                n,
            ),
            Storage::Global(k) if s.array => (O::AdGArr, k),
            Storage::Global(k) => (
                match s.ty {
                    Int => O::AdGI,
                    Real => O::AdGR,
                    Bool => O::AdGB,
                    Vec => O::AdGV,
                    Trsf => O::AdGT,
                    Frame => O::AdGF,
                    File => O::AdGFi,
                },
                k,
            ),
            Storage::Ref(n) if s.ty == File => (O::AdAFi, n),
            Storage::Ref(n) => (O::AdA, n),
            Storage::State(_) => {
                return Err(Diagnostic::error(
                    span,
                    "an ETAT parameter has no address: it is read, not written",
                ))
            }
        };
        self.em.op(op, arg);
        Ok(())
    }

    /// Pushes the address of what `e` names: a variable, an array element,
    /// `ROBOT(i)` or STATION. Returns its type.
    pub(super) fn addr(&mut self, e: &Expr) -> Result<Type, Diagnostic> {
        let (_, res) = self.info(e)?;
        match (&e.kind, res) {
            (_, Some(Resolution::Var(v))) => {
                let s = self.slot(v, e.span)?;
                self.addr_of_slot(s, e.span)?;
                Ok(s.ty)
            }
            (ExprKind::Call { args, .. }, Some(Resolution::Element(v))) => {
                let s = self.slot(v, e.span)?;
                self.addr_of_slot(s, e.span)?;
                for a in args {
                    self.want(a, Type::Int)?;
                }
                self.em.op(O::AdX, args.len() as u32);
                Ok(s.ty)
            }
            (_, Some(Resolution::Builtin(Builtin::Station))) => {
                self.em.op(O::AdStation, 0);
                Ok(Type::Frame)
            }
            (kind, Some(Resolution::Builtin(Builtin::Robot))) => {
                match kind {
                    ExprKind::Call { args, .. } if !args.is_empty() => {
                        self.want(&args[0], Type::Int)?
                    }
                    _ => self.em.push_const(Const::Int(1)),
                }
                self.em.op(O::AdRobot, 0);
                Ok(Type::Frame)
            }
            _ => Err(Diagnostic::error(
                e.span,
                "a variable, an array element or a frame is needed here",
            )),
        }
    }

    /// Emits `e`; returns the type of the value it left (REPERE → TRSF).
    pub(super) fn expr(&mut self, e: &Expr) -> Result<Type, Diagnostic> {
        if !self.frozen.is_empty() {
            if let Some(t) = self.frozen_load(e) {
                return Ok(t);
            }
        }
        let (ty, res) = self.info(e)?;
        let out = super::lme_type(&ty).map(|(t, _)| value_type(t));
        match &e.kind {
            ExprKind::Int(i) => {
                self.em.push_const(Const::Int(*i));
                Ok(Type::Int)
            }
            ExprKind::Real(x) => {
                self.em.push_const(Const::Real(*x));
                Ok(Type::Real)
            }
            ExprKind::Bool(b) => {
                self.em.push_const(Const::Bool(*b));
                Ok(Type::Bool)
            }
            ExprKind::Str(_) => Err(Diagnostic::error(
                e.span,
                "a string can only be written by ECRIRE",
            )),
            ExprKind::Name(n) => match res {
                Some(Resolution::Var(v)) => {
                    let s = self.slot(v, e.span)?;
                    if s.array {
                        return Err(Diagnostic::error(e.span, "a whole array has no value here"));
                    }
                    self.load(s, n.clone())?;
                    Ok(value_type(s.ty))
                }
                Some(Resolution::Constant(c)) => {
                    match c {
                        Constant::Vx => self.em.op(O::PushVX, 0),
                        Constant::Vy => self.em.op(O::PushVY, 0),
                        Constant::Vz => self.em.op(O::PushVZ, 0),
                        Constant::Id => self.em.op(O::PushId, 0),
                        c => {
                            let x = c
                                .real_value()
                                .ok_or_else(|| unresolved(e.span, "this constant"))?;
                            self.em.push_const(Const::Real(x))
                        }
                    }
                    Ok(value_type(
                        super::lme_type(&c.ty()).map(|t| t.0).unwrap_or(Type::Real),
                    ))
                }
                Some(Resolution::Channel(k)) => {
                    self.em.push_const(Const::Int(k));
                    Ok(Type::Int)
                }
                Some(Resolution::Builtin(b)) => self.builtin(e, b, &[]),
                Some(Resolution::Call(c)) => self.call_value(e, &c, &[]),
                _ => Err(unresolved(e.span, "this name")),
            },
            ExprKind::Call { args, .. } => match res {
                Some(Resolution::Element(_)) => {
                    let t = self.addr(e)?;
                    self.em.op(O::LdInd, t.code() as u32);
                    Ok(value_type(t))
                }
                Some(Resolution::Builtin(b)) => self.builtin(e, b, args),
                Some(Resolution::Call(c)) => self.call_value(e, &c, args),
                _ => Err(unresolved(e.span, "this call")),
            },
            ExprKind::Unary { op, operand } => {
                let t = self.expr(operand)?;
                let o = match (op, t) {
                    (UnOp::Neg, Type::Int) => O::NegI,
                    (UnOp::Neg, Type::Real) => O::NegR,
                    (UnOp::Neg, Type::Vec) => O::NegV,
                    (UnOp::Not, Type::Bool) => O::Not,
                    _ => return Err(unresolved(e.span, "this operator")),
                };
                self.em.op(o, 0);
                Ok(t)
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let out = out.ok_or_else(|| unresolved(e.span, "this operator"))?;
                self.binary(e, *op, lhs, rhs, out)
            }
            ExprKind::Error => Err(unresolved(e.span, "this expression")),
        }
    }

    fn operand_type(&self, e: &Expr) -> Result<Type, Diagnostic> {
        let (t, _) = self.info(e)?;
        super::lme_type(&t)
            .map(|(t, _)| value_type(t))
            .ok_or_else(|| unresolved(e.span, "this operand"))
    }

    fn binary(
        &mut self,
        e: &Expr,
        op: BinOp,
        l: &Expr,
        r: &Expr,
        out: Type,
    ) -> Result<Type, Diagnostic> {
        let lt = self.operand_type(l)?;
        let rt = self.operand_type(r)?;
        let num = |t: Type| matches!(t, Type::Int | Type::Real);
        let both_int = lt == Type::Int && rt == Type::Int;
        let o = match op {
            BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div if num(lt) && num(rt) => {
                let w = if both_int { Type::Int } else { Type::Real };
                self.want(l, w)?;
                self.want(r, w)?;
                match (op, both_int) {
                    (BinOp::Add, true) => O::AddI,
                    (BinOp::Sub, true) => O::SubI,
                    (BinOp::Mul, true) => O::MulI,
                    (BinOp::Div, true) => O::DivI,
                    (BinOp::Add, false) => O::AddR,
                    (BinOp::Sub, false) => O::SubR,
                    (BinOp::Mul, false) => O::MulR,
                    _ => O::DivR,
                }
            }
            BinOp::Add | BinOp::Sub if lt == Type::Vec => {
                self.expr(l)?;
                self.expr(r)?;
                if op == BinOp::Add {
                    O::AddV
                } else {
                    O::SubV
                }
            }
            BinOp::Mul if num(lt) && rt == Type::Vec => {
                self.real(l)?;
                self.expr(r)?;
                O::MulRV
            }
            BinOp::Mul if lt == Type::Vec && num(rt) => {
                self.expr(l)?;
                self.real(r)?;
                O::MulRV
            }
            BinOp::Mul if lt == Type::Trsf && rt == Type::Trsf => {
                self.expr(l)?;
                self.expr(r)?;
                O::MulTT
            }
            BinOp::Mul if lt == Type::Trsf && rt == Type::Vec => {
                self.expr(l)?;
                self.expr(r)?;
                O::MulTV
            }
            BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge
                if num(lt) && num(rt) =>
            {
                let w = if both_int { Type::Int } else { Type::Real };
                self.want(l, w)?;
                self.want(r, w)?;
                match (op, both_int) {
                    (BinOp::Eq, true) => O::EqI,
                    (BinOp::Ne, true) => O::NeI,
                    (BinOp::Lt, true) => O::LtI,
                    (BinOp::Le, true) => O::LeI,
                    (BinOp::Gt, true) => O::GtI,
                    (BinOp::Ge, true) => O::GeI,
                    (BinOp::Eq, false) => O::EqR,
                    (BinOp::Ne, false) => O::NeR,
                    (BinOp::Lt, false) => O::LtR,
                    (BinOp::Le, false) => O::LeR,
                    (BinOp::Gt, false) => O::GtR,
                    _ => O::GeR,
                }
            }
            BinOp::Eq | BinOp::Ne | BinOp::And | BinOp::Or
                if lt == Type::Bool && rt == Type::Bool =>
            {
                self.expr(l)?;
                self.expr(r)?;
                match op {
                    BinOp::Eq => O::EqB,
                    BinOp::Ne => O::NeB,
                    BinOp::And => O::And,
                    _ => O::Or,
                }
            }
            _ => return Err(unresolved(e.span, "this operator")),
        };
        self.em.op(o, 0);
        Ok(out)
    }

    /// Pushes the robot number argument `k` of a sensor, 1 when omitted.
    fn int_arg_or_one(&mut self, args: &[Expr], k: usize) -> Result<(), Diagnostic> {
        match args.get(k) {
            Some(a) => self.want(a, Type::Int),
            None => {
                self.em.push_const(Const::Int(1));
                Ok(())
            }
        }
    }

    fn builtin(&mut self, e: &Expr, b: Builtin, args: &[Expr]) -> Result<Type, Diagnostic> {
        use Builtin as B;
        let (ty, _) = self.info(e)?;
        let result = super::lme_type(&ty).map(|t| value_type(t.0));
        let arg = |i: usize| {
            args.get(i)
                .ok_or_else(|| unresolved(e.span, "this built-in's arguments"))
        };
        let int_result = result == Some(Type::Int);
        let op = match b {
            B::Ree => {
                self.want(arg(0)?, Type::Int)?;
                O::I2R
            }
            B::Ent => {
                self.real(arg(0)?)?;
                O::Ent
            }
            B::Abs => {
                if int_result {
                    self.want(arg(0)?, Type::Int)?;
                    O::AbsI
                } else {
                    self.real(arg(0)?)?;
                    O::AbsR
                }
            }
            B::Sqrt | B::Sin | B::Cos | B::Tan | B::Asin | B::Acos | B::Atan | B::Exp | B::Ln => {
                self.real(arg(0)?)?;
                match b {
                    B::Sqrt => O::Sqrt,
                    B::Sin => O::Sin,
                    B::Cos => O::Cos,
                    B::Tan => O::Tan,
                    B::Asin => O::Asin,
                    B::Acos => O::Acos,
                    B::Atan => O::Atan,
                    B::Exp => O::Exp,
                    _ => O::Ln,
                }
            }
            B::Atan2 => {
                self.real(arg(0)?)?;
                self.real(arg(1)?)?;
                O::Atan2
            }
            B::Min | B::Max => {
                let w = if int_result { Type::Int } else { Type::Real };
                self.want(arg(0)?, w)?;
                self.want(arg(1)?, w)?;
                match (b, int_result) {
                    (B::Min, true) => O::MinI,
                    (B::Max, true) => O::MaxI,
                    (B::Min, false) => O::MinR,
                    _ => O::MaxR,
                }
            }
            B::Vect => {
                for i in 0..3 {
                    self.real(arg(i)?)?;
                }
                O::Vect
            }
            B::Ps | B::Pv => {
                self.expr(arg(0)?)?;
                self.expr(arg(1)?)?;
                if b == B::Ps {
                    O::Ps
                } else {
                    O::Pv
                }
            }
            B::Long | B::Unit | B::CompX | B::CompY | B::CompZ => {
                self.expr(arg(0)?)?;
                match b {
                    B::Long => O::Long,
                    B::Unit => O::UnitV,
                    B::CompX => O::CompX,
                    B::CompY => O::CompY,
                    _ => O::CompZ,
                }
            }
            B::Translat => {
                self.expr(arg(0)?)?;
                if args.len() >= 2 {
                    self.real(arg(1)?)?;
                    O::TranslatVD
                } else {
                    O::TranslatV
                }
            }
            B::Rot => {
                self.expr(arg(0)?)?;
                self.real(arg(1)?)?;
                O::Rot
            }
            B::Trsf => {
                for i in 0..6 {
                    self.real(arg(i)?)?;
                }
                O::Trsf6
            }
            B::Inv | B::VectTrsl => {
                self.expr(arg(0)?)?;
                if b == B::Inv {
                    O::Inv
                } else {
                    O::VectTrsl
                }
            }
            B::Distance | B::Angle => {
                self.expr(arg(0)?)?;
                self.expr(arg(1)?)?;
                if b == B::Distance {
                    O::Distance
                } else {
                    O::Angle
                }
            }
            B::Fdf => {
                let a = arg(0)?;
                self.addr(a)?;
                O::Fdf
            }
            B::Station => {
                self.em.op(O::AdStation, 0);
                self.em.op(O::LdInd, Type::Frame.code() as u32);
                return Ok(Type::Trsf);
            }
            B::Temps => O::Temps,
            B::Force => {
                self.int_arg_or_one(args, 0)?;
                self.expr(arg(1)?)?;
                self.expr(arg(2)?)?;
                self.em.op(O::Sensor, Sensor::Force as u32);
                return result.ok_or_else(|| unresolved(e.span, "FORCE"));
            }
            B::Axe => {
                self.want(arg(0)?, Type::Int)?;
                self.int_arg_or_one(args, 1)?;
                self.em.op(O::Sensor, Sensor::Axe as u32);
                return result.ok_or_else(|| unresolved(e.span, "AXE"));
            }
            B::Vision if args.len() >= 2 => {
                self.want(arg(0)?, Type::Int)?;
                self.want(arg(1)?, Type::Int)?;
                self.em.op(O::Sensor, Sensor::VisionObj as u32);
                return result.ok_or_else(|| unresolved(e.span, "VISION"));
            }
            other => {
                let s = sensor_of(other, args.len())
                    .ok_or_else(|| unresolved(e.span, "this built-in"))?;
                self.int_arg_or_one(args, 0)?;
                self.em.op(O::Sensor, s as u32);
                return result.ok_or_else(|| unresolved(e.span, "this sensor"));
            }
        };
        self.em.op(op, 0);
        result.ok_or_else(|| unresolved(e.span, "this built-in"))
    }

    /// Pushes the arguments of a call as the callee's parameters take them.
    pub(super) fn args(
        &mut self,
        params: &[crate::lme::object::ParamSig],
        args: &[Expr],
    ) -> Result<(), Diagnostic> {
        for (p, a) in params.iter().zip(args) {
            if p.array || p.ty == Type::File || p.mode == ParamMode::Adr {
                self.addr(a)?;
            } else if p.mode == ParamMode::Etat {
                let (_, res) = self.info(a)?;
                match res {
                    Some(Resolution::Var(v)) => {
                        let s = self.slot(v, a.span)?;
                        if let Storage::State(n) = s.storage {
                            self.em.op(O::AdE, n);
                        } else {
                            self.addr_of_slot(s, a.span)?;
                            self.em.op(O::AdToState, 0);
                        }
                    }
                    Some(Resolution::Element(_)) => {
                        self.addr(a)?;
                        self.em.op(O::AdToState, 0);
                    }
                    Some(Resolution::Builtin(b)) => {
                        let ExprKind::Call { args: sargs, .. } = &a.kind else {
                            let s = sensor_of(b, 0)
                                .ok_or_else(|| unresolved(a.span, "this ETAT argument"))?;
                            if s.int_args() > 0 {
                                self.int_arg_or_one(&[], 0)?;
                            }
                            if s == Sensor::Axe {
                                self.em.push_const(Const::Int(1));
                            }
                            self.em.op(O::AdState, s as u32);
                            continue;
                        };
                        let s = sensor_of(b, sargs.len())
                            .ok_or_else(|| unresolved(a.span, "this ETAT argument"))?;
                        match s {
                            Sensor::Force => {
                                self.int_arg_or_one(sargs, 0)?;
                                if let (Some(v), Some(r)) = (sargs.get(1), sargs.get(2)) {
                                    self.expr(v)?;
                                    self.expr(r)?;
                                }
                            }
                            Sensor::Axe | Sensor::VisionObj => {
                                self.int_arg_or_one(sargs, 0)?;
                                self.int_arg_or_one(sargs, 1)?;
                            }
                            _ => self.int_arg_or_one(sargs, 0)?,
                        }
                        self.em.op(O::AdState, s as u32);
                    }
                    _ => {
                        return Err(Diagnostic::error(
                            a.span,
                            "an ETAT argument is a state variable or a variable",
                        ))
                    }
                }
            } else {
                self.want(a, value_type(p.ty))?;
            }
        }
        Ok(())
    }

    fn call_value(
        &mut self,
        e: &Expr,
        c: &check::Callee,
        args: &[Expr],
    ) -> Result<Type, Diagnostic> {
        let (k, kind) = self.call_index(c, e.span)?;
        let UnitKind::Function(t) = kind else {
            return Err(unresolved(e.span, "this function call"));
        };
        let params = self.em.unit.calls[k as usize].params.clone();
        self.args(&params, args)?;
        self.em.op(O::Call, k);
        Ok(value_type(t))
    }
}
