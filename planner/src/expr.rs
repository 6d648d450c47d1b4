//! Right-hand sides of `.lmt` equations: parsed by meval, then compiled to a
//! small stack program bound to the segment parameter.
//!
//! meval gives the grammar and precedence; evaluating its RPN through its own
//! context costs a hash lookup per variable, and the planner evaluates each
//! equation tens of thousands of times, so the RPN is turned into a flat
//! program with names resolved once (LM unit constants folded to numbers).

use lm::check::builtins::Constant;
use meval::tokenizer::{Operation, Token};
use meval::{ParseError, RPNError};

/// Deepest operand stack an expression may need.
const MAX_DEPTH: usize = 64;

#[derive(Clone, Copy, Debug)]
enum Op {
    Num(f64),
    Param,
    Neg,
    Bin(Operation),
    F1(fn(f64) -> f64),
    F2(fn(f64, f64) -> f64),
}

/// A compiled expression in at most one parameter.
#[derive(Clone, Debug)]
pub struct Expr {
    ops: Vec<Op>,
    uses_param: bool,
    /// Deepest operand stack the program reaches.
    depth: usize,
}

/// Why an expression was refused; `offset` is a byte offset into the
/// expression text.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ExprError {
    pub offset: usize,
    pub message: String,
}

/// LM unit constants (lm.md §2): the checker's table, any letter case.
pub fn constant(name: &str) -> Option<f64> {
    Constant::lookup(&name.to_ascii_uppercase()).and_then(Constant::real_value)
}

fn function(name: &str, nargs: usize) -> Option<Op> {
    let f1: fn(f64) -> f64 = match (name.to_ascii_lowercase().as_str(), nargs) {
        ("sin", 1) => f64::sin,
        ("cos", 1) => f64::cos,
        ("tan", 1) => f64::tan,
        ("asin", 1) => f64::asin,
        ("acos", 1) => f64::acos,
        ("atan", 1) => f64::atan,
        ("sqrt", 1) => f64::sqrt,
        ("exp", 1) => f64::exp,
        ("ln", 1) => f64::ln,
        ("abs", 1) => f64::abs,
        ("floor", 1) => f64::floor,
        ("ceil", 1) => f64::ceil,
        (n, 2) => {
            let f2: fn(f64, f64) -> f64 = match n {
                "atan2" => f64::atan2,
                "min" => f64::min,
                "max" => f64::max,
                _ => return None,
            };
            return Some(Op::F2(f2));
        }
        _ => return None,
    };
    Some(Op::F1(f1))
}

const FUNCTIONS: &str = "sin cos tan asin acos atan atan2 sqrt exp ln abs min max floor ceil";

/// Byte offsets of the tokens meval sees, so that its token-index errors can
/// be put back on a column. Mirrors meval's token boundaries closely enough:
/// numbers, names, and one character for anything else.
fn token_offsets(src: &str) -> Vec<(usize, usize)> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        if c.is_ascii_digit() || c == b'.' {
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            // meval folds `name(` into one function token.
            let mut j = i;
            while j < b.len() && b[j].is_ascii_whitespace() {
                j += 1;
            }
            if j < b.len() && b[j] == b'(' {
                i = j + 1;
            }
        } else {
            i += src[i..].chars().next().map_or(1, char::len_utf8);
        }
        out.push((start, i));
    }
    out
}

/// Where the first whole-word occurrence of `word` starts in `src`.
fn find_word(src: &str, word: &str) -> usize {
    token_offsets(src)
        .into_iter()
        .find(|&(s, e)| src[s..e].trim_end_matches(['(', ' ', '\t']) == word)
        .map_or(0, |(s, _)| s)
}

impl Expr {
    /// Compile `src`; `param` is the segment parameter's name (matched
    /// without regard to case, and shadowing a unit constant of that name).
    pub fn compile(src: &str, param: Option<&str>) -> Result<Expr, ExprError> {
        let err = |offset, message: String| ExprError { offset, message };
        if src.trim().is_empty() {
            return Err(err(0, "expected an expression".into()));
        }
        let toks = meval::tokenizer::tokenize(src).map_err(|e| match e {
            ParseError::UnexpectedToken(i) => err(i, "unexpected character in expression".into()),
            ParseError::MissingRParen(n) => {
                err(src.trim_end().len(), format!("expected {n} more `)`"))
            }
            ParseError::MissingArgument => err(
                src.trim_end().len(),
                "expected an operand at the end of the expression".into(),
            ),
        })?;
        let offsets = token_offsets(src);
        let at = |i: usize| offsets.get(i).map_or(src.trim_end().len(), |o| o.0);
        let rpn = meval::shunting_yard::to_rpn(&toks).map_err(|e| match e {
            RPNError::MismatchedLParen(i) => err(at(i), "this `(` is never closed".into()),
            RPNError::MismatchedRParen(i) => err(at(i), "this `)` closes nothing".into()),
            RPNError::UnexpectedComma(i) => err(at(i), "comma outside a function call".into()),
            RPNError::NotEnoughOperands(i) => err(at(i), "operator lacks an operand".into()),
            RPNError::TooManyOperands => err(0, "expected an operator between operands".into()),
        })?;
        let mut ops = Vec::with_capacity(rpn.len());
        let mut depth: usize = 0;
        let mut max_depth: usize = 0;
        let mut uses_param = false;
        for t in rpn.iter() {
            let (op, pops) = match t {
                Token::Number(x) => (Op::Num(*x), 0),
                Token::Var(name) => {
                    if param.is_some_and(|p| p.eq_ignore_ascii_case(name)) {
                        uses_param = true;
                        (Op::Param, 0)
                    } else if let Some(v) = constant(name) {
                        (Op::Num(v), 0)
                    } else if name.eq_ignore_ascii_case("pi") {
                        (Op::Num(std::f64::consts::PI), 0)
                    } else {
                        let known = match param {
                            Some(p) => format!("the parameter `{p}` or a unit constant"),
                            None => "a unit constant (no parameter here)".into(),
                        };
                        return Err(err(
                            find_word(src, name),
                            format!("unknown name `{name}`: expected {known}"),
                        ));
                    }
                }
                Token::Unary(Operation::Minus) => (Op::Neg, 1),
                Token::Unary(Operation::Plus) => continue,
                Token::Unary(_) => return Err(err(0, "unsupported unary operator".into())),
                Token::Binary(op) => (Op::Bin(*op), 2),
                Token::Func(name, n) => {
                    let n = n.unwrap_or(0);
                    let op = function(name, n).ok_or_else(|| {
                        err(
                            find_word(src, name),
                            format!("unknown function `{name}` with {n} argument(s): expected one of {FUNCTIONS}"),
                        )
                    })?;
                    (op, n)
                }
                Token::LParen | Token::RParen | Token::Comma => {
                    return Err(err(0, "malformed expression".into()))
                }
            };
            if depth < pops {
                return Err(err(0, "operator lacks an operand".into()));
            }
            depth = depth - pops + 1;
            max_depth = max_depth.max(depth);
            if depth > MAX_DEPTH {
                return Err(err(0, format!("expression nests deeper than {MAX_DEPTH}")));
            }
            ops.push(op);
        }
        if depth != 1 {
            return Err(err(0, "expected a single value".into()));
        }
        let e = Expr {
            ops,
            uses_param,
            depth: max_depth,
        };
        // Equations such as `Z = 0` or `V = 40*MM/S` are evaluated as often
        // as the others: fold them to one number.
        Ok(if uses_param {
            e
        } else {
            Expr::constant(e.eval(0.0))
        })
    }

    /// A constant expression.
    pub fn constant(value: f64) -> Expr {
        Expr {
            ops: vec![Op::Num(value)],
            uses_param: false,
            depth: 1,
        }
    }

    /// Whether the expression depends on the parameter.
    pub fn uses_param(&self) -> bool {
        self.uses_param
    }

    /// Value at parameter `c` (NaN or ±∞ where undefined; the caller checks).
    pub fn eval(&self, c: f64) -> f64 {
        if let [Op::Num(x)] = self.ops[..] {
            return x;
        }
        // A stack just deep enough for most equations: zeroing the largest
        // one on every call cost as much as the arithmetic.
        if self.depth <= 8 {
            self.run::<8>(c)
        } else {
            self.run::<MAX_DEPTH>(c)
        }
    }

    fn run<const N: usize>(&self, c: f64) -> f64 {
        let mut stack = [0.0f64; N];
        let mut n = 0usize;
        for op in &self.ops {
            match *op {
                Op::Num(x) => {
                    stack[n] = x;
                    n += 1;
                }
                Op::Param => {
                    stack[n] = c;
                    n += 1;
                }
                Op::Neg => stack[n - 1] = -stack[n - 1],
                Op::F1(f) => stack[n - 1] = f(stack[n - 1]),
                Op::F2(f) => {
                    n -= 1;
                    stack[n - 1] = f(stack[n - 1], stack[n]);
                }
                Op::Bin(o) => {
                    n -= 1;
                    let (l, r) = (stack[n - 1], stack[n]);
                    stack[n - 1] = match o {
                        Operation::Plus => l + r,
                        Operation::Minus => l - r,
                        Operation::Times => l * r,
                        Operation::Div => l / r,
                        Operation::Rem => l % r,
                        Operation::Pow => l.powf(r),
                    };
                }
            }
        }
        stack[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_with_units_and_parameter() {
        let e = Expr::compile("80*cos(C) + 2*MM - 10*MS/S", Some("C")).unwrap();
        assert!((e.eval(0.0) - (80.0 + 2.0 - 0.01)).abs() < 1e-12);
        let e = Expr::compile("50 + 20*sin(c)^2", Some("C")).unwrap();
        assert!((e.eval(std::f64::consts::FRAC_PI_2) - 70.0).abs() < 1e-12);
        let e = Expr::compile("-2^2 + max(1, atan2(1, 1)) + 90*DG", None).unwrap();
        assert!((e.eval(0.0) - (-4.0 + 1.0 + std::f64::consts::FRAC_PI_2)).abs() < 1e-12);
    }

    #[test]
    fn errors_point_into_the_text() {
        let e = Expr::compile("1 + foo", Some("C")).unwrap_err();
        assert_eq!(e.offset, 4);
        assert!(e.message.contains("foo"));
        let e = Expr::compile("2 * sinh(C)", Some("C")).unwrap_err();
        assert_eq!(e.offset, 4);
        let e = Expr::compile("1 + $", Some("C")).unwrap_err();
        assert_eq!(e.offset, 4);
        let e = Expr::compile("(1 + C", Some("C")).unwrap_err();
        assert!(e.message.contains(')'), "{e}");
        assert!(Expr::compile("   ", None).is_err());
        assert!(Expr::compile("C", None).is_err());
    }
}
