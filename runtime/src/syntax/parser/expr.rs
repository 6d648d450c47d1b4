//! Expressions by precedence climbing (lm.md §6): unary `-` `NON` bind
//! tightest, then `* /`, `+ -`, comparisons, `ET`, `OU`.

use super::{describe, Parser};
use crate::syntax::ast::*;
use crate::syntax::keywords::Role;
use crate::syntax::token::{Kw, Sym, TokenKind};

impl Parser<'_> {
    pub(crate) fn expr(&mut self) -> Expr {
        self.or_expr()
    }

    fn or_expr(&mut self) -> Expr {
        let mut lhs = self.and_expr();
        while self.eat_kw(Kw::Ou, Role::Ou).is_some() {
            let rhs = self.and_expr();
            lhs = self.binary(BinOp::Or, lhs, rhs);
        }
        lhs
    }

    fn and_expr(&mut self) -> Expr {
        let mut lhs = self.cmp_expr();
        while self.eat_kw(Kw::Et, Role::Et).is_some() {
            let rhs = self.cmp_expr();
            lhs = self.binary(BinOp::And, lhs, rhs);
        }
        lhs
    }

    fn cmp_expr(&mut self) -> Expr {
        let mut lhs = self.add_expr();
        loop {
            let op = match self.peek().kind {
                TokenKind::Sym(Sym::Eq) => BinOp::Eq,
                TokenKind::Sym(Sym::Ne) => BinOp::Ne,
                TokenKind::Sym(Sym::Lt) => BinOp::Lt,
                TokenKind::Sym(Sym::Le) => BinOp::Le,
                TokenKind::Sym(Sym::Gt) => BinOp::Gt,
                TokenKind::Sym(Sym::Ge) => BinOp::Ge,
                _ => return lhs,
            };
            self.bump();
            let rhs = self.add_expr();
            lhs = self.binary(op, lhs, rhs);
        }
    }

    fn add_expr(&mut self) -> Expr {
        let mut lhs = self.mul_expr();
        loop {
            let op = match self.peek().kind {
                TokenKind::Sym(Sym::Plus) => BinOp::Add,
                TokenKind::Sym(Sym::Minus) => BinOp::Sub,
                _ => return lhs,
            };
            self.bump();
            let rhs = self.mul_expr();
            lhs = self.binary(op, lhs, rhs);
        }
    }

    fn mul_expr(&mut self) -> Expr {
        let mut lhs = self.unary_expr();
        loop {
            let op = match self.peek().kind {
                TokenKind::Sym(Sym::Star) => BinOp::Mul,
                TokenKind::Sym(Sym::Slash) => BinOp::Div,
                _ => return lhs,
            };
            self.bump();
            let rhs = self.unary_expr();
            lhs = self.binary(op, lhs, rhs);
        }
    }

    fn unary_expr(&mut self) -> Expr {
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
        let mut args = Vec::new();
        if self.eat_sym(Sym::RParen) {
            return args;
        }
        loop {
            args.push(self.expr());
            if !self.eat_sym(Sym::Comma) {
                break;
            }
        }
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
                self.mk_expr(ExprKind::Call { name, args }, span)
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
                    self.mk_expr(ExprKind::Call { name, args }, span)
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
