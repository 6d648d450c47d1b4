//! LM's static types and the operator rules of lm.md §6.

use crate::syntax::ast::{BaseType, BinOp, UnOp};
use std::fmt;

/// The type of an expression or a variable.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Type {
    Entier,
    Reel,
    Booleen,
    Vecteur,
    Trsf,
    /// A frame; in an expression it stands for its position (a TRSF).
    Repere,
    Fichier,
    /// A string literal (only ECRIRE prints them).
    Chaine,
    /// A whole array (passed to a TABLEAU parameter).
    Array(BaseType, Dims),
    /// A procedure call has no value.
    Void,
    /// Unknown because of an earlier error: accepted everywhere, so one
    /// mistake gives one diagnostic.
    Error,
}

/// Array bounds; `Open` for a parameter that takes any size.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Dims {
    Open,
    Fixed(Vec<i64>),
}

impl Type {
    pub fn of_base(b: BaseType) -> Type {
        match b {
            BaseType::Entier => Type::Entier,
            BaseType::Reel => Type::Reel,
            BaseType::Booleen => Type::Booleen,
            BaseType::Vecteur => Type::Vecteur,
            BaseType::Trsf => Type::Trsf,
            BaseType::Repere => Type::Repere,
            BaseType::Fichier => Type::Fichier,
        }
    }

    pub fn is_numeric(&self) -> bool {
        matches!(self, Type::Entier | Type::Reel | Type::Error)
    }

    /// TRSF or a REPERE standing for its position.
    pub fn is_transform(&self) -> bool {
        matches!(self, Type::Trsf | Type::Repere | Type::Error)
    }

    pub fn is_error(&self) -> bool {
        *self == Type::Error
    }

    /// Can a value of type `self` be given where `want` is expected?
    /// (The only implicit conversions: ENTIER→REEL, REPERE→TRSF.)
    pub fn fits(&self, want: &Type) -> bool {
        if self.is_error() || want.is_error() || self == want {
            return true;
        }
        matches!(
            (self, want),
            (Type::Entier, Type::Reel) | (Type::Repere, Type::Trsf) | (Type::Trsf, Type::Repere)
        )
    }
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Type::Entier => f.write_str("ENTIER"),
            Type::Reel => f.write_str("REEL"),
            Type::Booleen => f.write_str("BOOLEEN"),
            Type::Vecteur => f.write_str("VECTEUR"),
            Type::Trsf => f.write_str("TRSF"),
            Type::Repere => f.write_str("REPERE"),
            Type::Fichier => f.write_str("FICHIER"),
            Type::Chaine => f.write_str("a string"),
            Type::Array(b, Dims::Open) => write!(f, "TABLEAU {}", b.name()),
            Type::Array(b, Dims::Fixed(d)) => {
                let d: Vec<String> = d.iter().map(i64::to_string).collect();
                write!(f, "TABLEAU({}) {}", d.join(","), b.name())
            }
            Type::Void => f.write_str("no value (a procedure)"),
            Type::Error => f.write_str("?"),
        }
    }
}

/// The result of `op` on operands of these types, or a message.
pub fn binary(op: BinOp, l: &Type, r: &Type) -> Result<Type, String> {
    use Type::*;
    if l.is_error() || r.is_error() {
        return Ok(match op {
            BinOp::Eq
            | BinOp::Ne
            | BinOp::Lt
            | BinOp::Le
            | BinOp::Gt
            | BinOp::Ge
            | BinOp::And
            | BinOp::Or => Booleen,
            _ => Error,
        });
    }
    let num = |t: &Type| matches!(t, Entier | Reel);
    let tr = |t: &Type| matches!(t, Trsf | Repere);
    let res = match op {
        BinOp::Add | BinOp::Sub => match (l, r) {
            (Entier, Entier) => Some(Entier),
            (a, b) if num(a) && num(b) => Some(Reel),
            (Vecteur, Vecteur) => Some(Vecteur),
            _ => None,
        },
        BinOp::Mul => match (l, r) {
            (Entier, Entier) => Some(Entier),
            (a, b) if num(a) && num(b) => Some(Reel),
            (a, Vecteur) if num(a) => Some(Vecteur),
            (Vecteur, b) if num(b) => Some(Vecteur),
            (a, b) if tr(a) && tr(b) => Some(Trsf),
            (a, Vecteur) if tr(a) => Some(Vecteur),
            _ => None,
        },
        BinOp::Div => match (l, r) {
            (Entier, Entier) => Some(Entier),
            (a, b) if num(a) && num(b) => Some(Reel),
            _ => None,
        },
        BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => (num(l) && num(r)).then_some(Booleen),
        BinOp::Eq | BinOp::Ne => {
            ((num(l) && num(r)) || (*l == Booleen && *r == Booleen)).then_some(Booleen)
        }
        BinOp::And | BinOp::Or => (*l == Booleen && *r == Booleen).then_some(Booleen),
    };
    res.ok_or_else(|| format!("`{}` cannot combine {l} and {r}", op.text()))
}

pub fn unary(op: UnOp, t: &Type) -> Result<Type, String> {
    match (op, t) {
        (_, Type::Error) => Ok(Type::Error),
        (UnOp::Neg, Type::Entier | Type::Reel | Type::Vecteur) => Ok(t.clone()),
        (UnOp::Not, Type::Booleen) => Ok(Type::Booleen),
        (UnOp::Neg, _) => Err(format!("`-` cannot apply to {t}")),
        (UnOp::Not, _) => Err(format!("`NON` needs a BOOLEEN, found {t}")),
    }
}
