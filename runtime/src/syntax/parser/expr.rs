//! Expressions by precedence climbing (lm.md §6): unary `-` `NON` bind
//! tightest, then `* /`, `+ -`, comparisons, `ET`, `OU`; all binary
//! operators associate to the left.

use super::{describe, Parser};
use crate::syntax::ast::*;
use crate::syntax::keywords::Role;
use crate::syntax::token::{Kw, Sym, TokenKind};

impl Parser<'_> {
    pub(crate) fn expr(&mut self) -> Expr {
        self.expr_bp(1)
    }

    /// The binary operator at the current token with its precedence
    /// (1 OU, 2 ET, 3 comparisons, 4 `+ -`, 5 `* /`).
    fn peek_binop(&self) -> Option<(BinOp, u8)> {
        Some(match self.peek().kind {
            TokenKind::Kw(Kw::Ou) => (BinOp::Or, 1),
            TokenKind::Kw(Kw::Et) => (BinOp::And, 2),
            TokenKind::Sym(Sym::Eq) => (BinOp::Eq, 3),
            TokenKind::Sym(Sym::Ne) => (BinOp::Ne, 3),
            TokenKind::Sym(Sym::Lt) => (BinOp::Lt, 3),
            TokenKind::Sym(Sym::Le) => (BinOp::Le, 3),
            TokenKind::Sym(Sym::Gt) => (BinOp::Gt, 3),
            TokenKind::Sym(Sym::Ge) => (BinOp::Ge, 3),
            TokenKind::Sym(Sym::Plus) => (BinOp::Add, 4),
            TokenKind::Sym(Sym::Minus) => (BinOp::Sub, 4),
            TokenKind::Sym(Sym::Star) => (BinOp::Mul, 5),
            TokenKind::Sym(Sym::Slash) => (BinOp::Div, 5),
            _ => return None,
        })
    }

    /// Precedence climbing: every operator is left-associative, and an
    /// operand is parsed once (no descent through one function per level,
    /// which moved each node up through all of them).
    fn expr_bp(&mut self, min_prec: u8) -> Expr {
        let mut lhs = self.unary_expr();
        while let Some((op, prec)) = self.peek_binop() {
            if prec < min_prec {
                break;
            }
            match op {
                BinOp::Or => {
                    self.eat_kw(Kw::Ou, Role::Ou);
                }
                BinOp::And => {
                    self.eat_kw(Kw::Et, Role::Et);
                }
                _ => {
                    self.bump();
                }
            }
            let rhs = self.expr_bp(prec + 1);
            lhs = self.binary(op, lhs, rhs);
        }
        lhs
    }

    fn unary_expr(&mut self) -> Expr {
        if !self.enter() {
            return self.error_expr();
        }
        let e = self.unary_inner();
        self.leave();
        e
    }

    fn unary_inner(&mut self) -> Expr {
        let start = self.peek().span;
        let op = if self.eat_sym(Sym::Minus) {
            UnOp::Neg
        } else if self.eat_kw(Kw::Non, Role::Non).is_some() {
            UnOp::Not
        } else {
            return self.primary();
        };
        let operand = self.unary_expr();
        let span = start.to(operand.span);
        self.mk_expr(
            ExprKind::Unary {
                op,
                operand: Box::new(operand),
            },
            span,
        )
    }

    fn binary(&mut self, op: BinOp, lhs: Expr, rhs: Expr) -> Expr {
        let span = lhs.span.to(rhs.span);
        self.mk_expr(
            ExprKind::Binary {
                op,
                lhs: Box::new(lhs),
                rhs: Box::new(rhs),
            },
            span,
        )
    }

    /// `( args )` after a name; the `(` is the current token.
    pub(crate) fn call_args(&mut self) -> Vec<Expr> {
        self.bump();
        if self.eat_sym(Sym::RParen) {
            return Vec::new();
        }
        // On the parser's stack of expressions (see `stmts`): the list
        // leaves it at its exact size.
        let mark = self.expr_stack.len();
        loop {
            let e = self.expr();
            self.expr_stack.push(e);
            if !self.eat_sym(Sym::Comma) {
                break;
            }
        }
        let args: Vec<Expr> = self.expr_stack.drain(mark..).collect();
        if !self.expect_sym(Sym::RParen) {
            // Resynchronise on the parenthesis if it comes soon on this line.
            let mut depth = 0;
            while !self.at_eof() && !self.at_sym(Sym::Semi) && !self.at_recovery() {
                if self.at_sym(Sym::LParen) {
                    depth += 1;
                } else if self.at_sym(Sym::RParen) {
                    self.bump();
                    if depth == 0 {
                        break;
                    }
                    depth -= 1;
                    continue;
                }
                self.bump();
            }
        }
        args
    }

    fn primary(&mut self) -> Expr {
        let t = self.peek();
        let span = t.span;
        match t.kind {
            TokenKind::Int => {
                self.bump();
                // Out-of-range literals were reported by the lexer.
                let v = t.text.parse::<i64>().unwrap_or(i64::MAX);
                self.mk_expr(ExprKind::Int(v), span)
            }
            TokenKind::Real => {
                self.bump();
                let v = t.text.parse::<f64>().unwrap_or(f64::INFINITY);
                self.mk_expr(ExprKind::Real(v), span)
            }
            TokenKind::Str => {
                self.bump();
                self.mk_expr(ExprKind::Str(t.text.clone()), span)
            }
            TokenKind::Kw(Kw::Vrai) => {
                self.eat_kw(Kw::Vrai, Role::Vrai);
                self.mk_expr(ExprKind::Bool(true), span)
            }
            TokenKind::Kw(Kw::Faux) => {
                self.eat_kw(Kw::Faux, Role::Faux);
                self.mk_expr(ExprKind::Bool(false), span)
            }
            // TRSF(x,y,z,psi,theta,phi) is a built-in function with the
            // type's name; it keeps its spelling in both tables.
            TokenKind::Kw(Kw::Trsf) if self.nth(1).is_sym(Sym::LParen) => {
                self.bump();
                let name = Name {
                    text: "TRSF".to_string(),
                    span,
                };
                let args = self.call_args();
                let span = span.to(self.prev_span());
                self.mk_expr(
                    ExprKind::Call {
                        name: Box::new(name),
                        args,
                    },
                    span,
                )
            }
            TokenKind::Ident => {
                self.bump();
                let name = Name {
                    text: t.text.clone(),
                    span,
                };
                if self.at_sym(Sym::LParen) {
                    let args = self.call_args();
                    let span = span.to(self.prev_span());
                    self.mk_expr(
                        ExprKind::Call {
                            name: Box::new(name),
                            args,
                        },
                        span,
                    )
                } else {
                    self.mk_expr(ExprKind::Name(name), span)
                }
            }
            TokenKind::Sym(Sym::LParen) => {
                self.bump();
                let mut e = self.expr();
                self.expect_sym(Sym::RParen);
                // Keep the parentheses in the span, for messages.
                e.span = span.to(self.prev_span());
                e
            }
            _ => {
                let msg = format!("expected an expression, found {}", describe(t));
                self.error(span, msg);
                self.error_expr()
            }
        }
    }
}
