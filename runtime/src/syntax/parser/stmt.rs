//! Statements (lm.md §5, §8 guarded commands and parallel blocks).
//!
//! Every statement is a body followed by `;`. A structured statement whose
//! closing word was missing (and reported) does not also ask for its `;`.

use super::{describe, Parser, BLOCK_CLOSERS, DECL_START, UNIT_START};
use crate::syntax::ast::*;
use crate::syntax::keywords::{word, Role};
use crate::syntax::token::{Kw, Sym, Token, TokenKind};

/// A statement body, and whether its closing word was really written.
pub(crate) struct Body {
    pub kind: StmtKind,
    pub closed: bool,
}

impl Body {
    fn simple(kind: StmtKind) -> Body {
        Body { kind, closed: true }
    }
}

impl Parser<'_> {
    /// Statements up to a closing word, a unit start or the end of the file.
    pub(crate) fn stmts(&mut self) -> Vec<Stmt> {
        // The list grows on the parser's stack of statements (nested lists
        // above it) and leaves it at its exact size: no regrowth copies
        // and no spare capacity left in the tree.
        let mark = self.stmt_stack.len();
        loop {
            if self.at_eof() || self.at_any_kw(BLOCK_CLOSERS) || self.at_any_kw(UNIT_START) {
                return self.stmt_stack.drain(mark..).collect();
            }
            if self.at_any_kw(DECL_START) {
                let t = self.peek();
                let msg = format!(
                    "declarations come before `DEBUT`: {} cannot stand among statements",
                    describe(t)
                );
                self.error(t.span, msg);
                self.bump();
                self.recover_to_semi();
                continue;
            }
            let before = self.pos;
            let s = self.stmt();
            self.stmt_stack.push(s);
            if self.pos == before {
                // Nothing consumed: skip the token so parsing always progresses.
                self.bump();
            }
        }
    }

    /// One statement with its label and its `;`.
    pub(crate) fn stmt(&mut self) -> Stmt {
        let start = self.peek().span;
        if !self.enter() {
            return Stmt {
                label: None,
                kind: StmtKind::Error,
                span: start,
            };
        }
        let s = self.stmt_inner(start);
        self.leave();
        s
    }

    fn stmt_inner(&mut self, start: crate::diagnostic::Span) -> Stmt {
        let label = self.label();
        let body = self.stmt_body();
        // The statement's span stops before its `;`, for messages.
        let span = start.to(self.prev_span());
        if matches!(body.kind, StmtKind::Error) {
            self.recover_to_semi();
        } else if body.closed {
            if !self.at_sym(Sym::Semi) {
                // A missing `;` before the next statement is reported; junk is skipped.
                self.expect_sym(Sym::Semi);
                // A new line that starts a statement: only the `;` was
                // missing. Anything else on the same line is junk.
                if !(self.at_recovery() || (self.peek().nl_before() && self.at_stmt_start())) {
                    self.recover_to_semi();
                }
            } else {
                self.bump();
            }
        } else {
            self.eat_sym(Sym::Semi);
        }
        Stmt {
            label: label.map(Box::new),
            kind: body.kind,
            span,
        }
    }

    fn at_stmt_start(&self) -> bool {
        self.peek().kind == TokenKind::Ident || self.at_any_kw(super::STMT_START)
    }

    /// `name :` before a statement (not `name :=`).
    fn label(&mut self) -> Option<Name> {
        let t = self.peek();
        if t.kind == TokenKind::Ident && self.nth(1).is_sym(Sym::Colon) {
            self.bump();
            self.bump();
            Some(Name {
                text: t.text.clone(),
                span: t.span,
            })
        } else {
            None
        }
    }

    /// A statement without its terminating `;` (also the body of a QUAND).
    pub(crate) fn stmt_body(&mut self) -> Body {
        let t = self.peek();
        match t.kind {
            TokenKind::Sym(Sym::Semi) => Body::simple(StmtKind::Empty),
            TokenKind::Ident if self.at_achieve_stmt() => Body::simple(self.achieve_stmt()),
            TokenKind::Ident => Body::simple(self.assign_or_call()),
            TokenKind::Kw(kw) => self.kw_stmt(kw, t),
            _ => {
                self.error_expected("a statement");
                Body::simple(StmtKind::Error)
            }
        }
    }

    fn assign_or_call(&mut self) -> StmtKind {
        let t = self.bump();
        let name = Name {
            text: t.text.clone(),
            span: t.span,
        };
        let args = if self.at_sym(Sym::LParen) {
            Some(self.call_args())
        } else {
            None
        };
        if self.eat_sym(Sym::Assign) {
            let target_span = name.span.to(self.prev_span());
            let target = match args {
                Some(args) => self.mk_expr(
                    ExprKind::Call {
                        name: Box::new(name),
                        args,
                    },
                    target_span,
                ),
                None => self.mk_expr(ExprKind::Name(name), target_span),
            };
            let value = self.expr();
            return StmtKind::Assign { target, value };
        }
        if self.at_sym(Sym::Eq) {
            // `X = 1;` is the classic slip for `X := 1;`.
            self.error(
                self.peek().span,
                "expected `:=` for an assignment, found `=`",
            );
            self.bump();
            self.expr();
            return StmtKind::Error;
        }
        StmtKind::Call {
            name,
            args: args.unwrap_or_default(),
        }
    }

    fn kw_stmt(&mut self, kw: Kw, t: &Token) -> Body {
        let simple = Body::simple;
        match kw {
            Kw::Si => self.if_stmt(t),
            Kw::Tantque => self.while_stmt(t),
            Kw::Pour => self.for_stmt(t),
            Kw::Cas => self.case_stmt(t),
            Kw::Debut => {
                self.eat_kw(Kw::Debut, Role::Debut);
                let body = self.stmts();
                let closed = self.expect_closer(Kw::Fin, Role::Fin, t);
                Body {
                    kind: StmtKind::Block(body),
                    closed,
                }
            }
            Kw::Pause => self.pause_stmt(t),
            Kw::Cycle => {
                self.eat_kw(Kw::Cycle, Role::Cycle);
                let body = self.stmts();
                let closed = self.expect_closer(Kw::Fincycle, Role::Fincycle, t);
                Body {
                    kind: StmtKind::Cycle(body),
                    closed,
                }
            }
            Kw::Codebut => {
                self.eat_kw(Kw::Codebut, Role::Codebut);
                let body = self.stmts();
                let closed = self.expect_closer(Kw::Cofin, Role::Cofin, t);
                Body {
                    kind: StmtKind::Cobegin(body),
                    closed,
                }
            }
            Kw::Allera => {
                self.eat_kw(Kw::Allera, Role::Allera);
                simple(StmtKind::Goto(self.expect_name("a label")))
            }
            Kw::Retour => {
                self.eat_kw(Kw::Retour, Role::Retour);
                let value = if self.at_sym(Sym::Semi) || self.at_recovery() {
                    None
                } else {
                    Some(self.expr())
                };
                simple(StmtKind::Return(value))
            }
            Kw::Ecrire => simple(self.write_stmt()),
            Kw::Lire => simple(self.read_stmt()),
            Kw::Rewind => {
                self.eat_kw(Kw::Rewind, Role::Rewind);
                simple(StmtKind::Rewind(self.expect_name("a file name")))
            }
            Kw::Lier => {
                self.eat_kw(Kw::Lier, Role::Lier);
                let frame = self.designator("the frame to link");
                if self.eat_word(word::A, Role::A).is_none()
                    && self.eat_kw(Kw::To, Role::A).is_none()
                {
                    self.error_expected("`A`");
                    return simple(StmtKind::Error);
                }
                let to = self.designator("the frame to link to");
                let by = if self.eat_word(word::PAR, Role::ParLier).is_some()
                    || self.eat_word(word::BY, Role::ParLier).is_some()
                {
                    Some(self.expr())
                } else {
                    None
                };
                simple(StmtKind::Lier {
                    frame: Box::new(frame),
                    to: Box::new(to),
                    by: by.map(Box::new),
                })
            }
            Kw::Delier => {
                self.eat_kw(Kw::Delier, Role::Delier);
                let frame = self.designator("the frame to unlink");
                let from = if self.eat_word(word::DE, Role::DeFrom).is_some()
                    || self.eat_word(word::FROM, Role::DeFrom).is_some()
                {
                    Some(self.designator("a frame"))
                } else {
                    None
                };
                simple(StmtKind::Delier {
                    frame: Box::new(frame),
                    from: from.map(Box::new),
                })
            }
            Kw::Manuel => {
                self.eat_kw(Kw::Manuel, Role::Manuel);
                simple(StmtKind::Manuel(self.robot_ref()))
            }
            Kw::Quand => {
                self.eat_kw(Kw::Quand, Role::Quand);
                let cond = self.expr();
                if !self.expect_sym(Sym::FatArrow) {
                    return simple(StmtKind::Error);
                }
                let inner_start = self.peek().span;
                let inner = self.stmt_body();
                let closed = inner.closed;
                let body = Stmt {
                    label: None,
                    kind: inner.kind,
                    span: inner_start.to(self.prev_span()),
                };
                Body {
                    kind: StmtKind::When {
                        cond,
                        body: Box::new(body),
                    },
                    closed,
                }
            }
            Kw::Activer => {
                self.eat_kw(Kw::Activer, Role::Activer);
                simple(StmtKind::Enable(self.expect_name("the label of a QUAND")))
            }
            Kw::Desactiver => {
                self.eat_kw(Kw::Desactiver, Role::Desactiver);
                simple(StmtKind::Disable(self.expect_name("the label of a QUAND")))
            }
            Kw::Envoyer => simple(self.send_stmt()),
            Kw::Recevoir => simple(self.receive_stmt()),
            Kw::Deplacer => simple(self.move_stmt()),
            Kw::Fixer | Kw::Ouvrir | Kw::Fermer | Kw::Ecarter | Kw::Actionner | Kw::Arreter => {
                simple(self.tool_stmt(kw))
            }
            _ => {
                self.error_expected("a statement");
                simple(StmtKind::Error)
            }
        }
    }

    /// A frame, variable or array element: `name` or `name(args)`.
    pub(crate) fn designator(&mut self, what: &str) -> Expr {
        let t = self.peek();
        if t.kind != TokenKind::Ident {
            self.expect_name(what);
            return self.error_expr();
        }
        self.bump();
        let name = Name {
            text: t.text.clone(),
            span: t.span,
        };
        if self.at_sym(Sym::LParen) {
            let args = self.call_args();
            let span = t.span.to(self.prev_span());
            self.mk_expr(
                ExprKind::Call {
                    name: Box::new(name),
                    args,
                },
                span,
            )
        } else {
            self.mk_expr(ExprKind::Name(name), t.span)
        }
    }

    fn if_stmt(&mut self, opener: &Token) -> Body {
        self.eat_kw(Kw::Si, Role::Si);
        let cond = self.expr();
        if self.eat_kw(Kw::Alors, Role::Alors).is_none() {
            self.error_expected("`ALORS`");
        }
        let then_branch = self.stmts();
        let else_branch = if self.eat_kw(Kw::Sinon, Role::Sinon).is_some() {
            Some(self.stmts())
        } else {
            None
        };
        let closed = self.expect_closer(Kw::Finsi, Role::Finsi, opener);
        Body {
            kind: StmtKind::If {
                cond,
                then_branch,
                else_branch,
            },
            closed,
        }
    }

    fn while_stmt(&mut self, opener: &Token) -> Body {
        self.eat_kw(Kw::Tantque, Role::Tantque);
        let cond = self.expr();
        if self.eat_kw(Kw::Faire, Role::Faire).is_none() {
            self.error_expected("`FAIRE`");
        }
        let body = self.stmts();
        let closed = self.expect_closer(Kw::Finfaire, Role::Finfaire, opener);
        Body {
            kind: StmtKind::While { cond, body },
            closed,
        }
    }

    fn for_stmt(&mut self, opener: &Token) -> Body {
        self.eat_kw(Kw::Pour, Role::Pour);
        let var = self.expect_name("the loop variable");
        self.expect_sym(Sym::Assign);
        let from = self.expr();
        if self.eat_kw(Kw::Jusqua, Role::JusquaFor).is_none()
            && self.eat_kw(Kw::To, Role::JusquaFor).is_none()
        {
            self.error_expected("`JUSQUA`");
        }
        let to = self.expr();
        let step = if self.eat_kw(Kw::Pas, Role::Pas).is_some() {
            Some(self.expr())
        } else {
            None
        };
        if self.eat_kw(Kw::Faire, Role::Faire).is_none() {
            self.error_expected("`FAIRE`");
        }
        let body = self.stmts();
        let closed = self.expect_closer(Kw::Finfaire, Role::Finfaire, opener);
        Body {
            kind: StmtKind::For {
                var,
                from: Box::new(from),
                to: Box::new(to),
                step: step.map(Box::new),
                body,
            },
            closed,
        }
    }

    /// `c -> stmt` arms until `closer` (or, for CAS, `SINON -> stmt`).
    fn guarded_arms(&mut self, allow_otherwise: bool) -> (Vec<Guarded>, Option<Box<Stmt>>) {
        let mut arms = Vec::new();
        let mut otherwise = None;
        loop {
            if self.at_eof()
                || self.at_any_kw(&[Kw::Fincas, Kw::Finpause, Kw::Fin, Kw::Finsi, Kw::Finfaire])
            {
                break;
            }
            if allow_otherwise && self.at_kw(Kw::Sinon) {
                self.eat_kw(Kw::Sinon, Role::SinonCas);
                self.expect_sym(Sym::Arrow);
                otherwise = Some(Box::new(self.stmt()));
                continue;
            }
            if self.at_any_kw(UNIT_START) {
                break;
            }
            let before = self.pos;
            let cond = self.expr();
            if !self.expect_sym(Sym::Arrow) {
                self.recover_to_semi();
                if self.pos == before {
                    self.bump();
                }
                continue;
            }
            let stmt = self.stmt();
            arms.push(Guarded { cond, stmt });
        }
        (arms, otherwise)
    }

    fn case_stmt(&mut self, opener: &Token) -> Body {
        self.eat_kw(Kw::Cas, Role::Cas);
        let (arms, otherwise) = self.guarded_arms(true);
        let closed = self.expect_closer(Kw::Fincas, Role::Fincas, opener);
        Body {
            kind: StmtKind::Case { arms, otherwise },
            closed,
        }
    }

    fn pause_stmt(&mut self, opener: &Token) -> Body {
        self.eat_kw(Kw::Pause, Role::Pause);
        let (arms, _) = self.guarded_arms(false);
        let closed = self.expect_closer(Kw::Finpause, Role::Finpause, opener);
        Body {
            kind: StmtKind::Pause(arms),
            closed,
        }
    }

    /// `[DANS f | SUR VOIE ch {, ch}]` after ECRIRE/LIRE items.
    fn io_target(&mut self) -> IoTarget {
        if self.eat_word(word::DANS, Role::Dans).is_some() {
            return IoTarget::File(self.expect_name("a file name"));
        }
        if self.at_word(word::SUR) && self.nth_is_word(1, word::VOIE) {
            let start = self.pos;
            self.bump();
            self.bump();
            self.role_from(start, Role::SurVoie);
            let mut chans = vec![self.expr()];
            while self.eat_sym(Sym::Comma) {
                chans.push(self.expr());
            }
            return IoTarget::Channels(chans);
        }
        IoTarget::Terminal
    }

    fn write_stmt(&mut self) -> StmtKind {
        self.eat_kw(Kw::Ecrire, Role::Ecrire);
        let mut items = vec![self.expr()];
        while self.eat_sym(Sym::Comma) {
            items.push(self.expr());
        }
        let target = self.io_target();
        StmtKind::Write { items, target }
    }

    fn read_stmt(&mut self) -> StmtKind {
        self.eat_kw(Kw::Lire, Role::Lire);
        let mut targets = vec![self.designator("a variable to read")];
        while self.eat_sym(Sym::Comma) {
            targets.push(self.designator("a variable to read"));
        }
        let source = self.io_target();
        StmtKind::Read { targets, source }
    }

    fn send_stmt(&mut self) -> StmtKind {
        self.eat_kw(Kw::Envoyer, Role::Envoyer);
        let value = if self.at_word(word::SIGNAL)
            && (self.nth_is_word(1, word::A) || self.nth(1).is_kw(Kw::To))
        {
            self.eat_word(word::SIGNAL, Role::Signal);
            None
        } else {
            Some(self.expr())
        };
        if self.eat_word(word::A, Role::A).is_none() && self.eat_kw(Kw::To, Role::A).is_none() {
            self.error_expected("`A` and the block to send to");
            return StmtKind::Error;
        }
        let to = self.expect_name("a block name");
        StmtKind::Send { value, to }
    }

    fn receive_stmt(&mut self) -> StmtKind {
        self.eat_kw(Kw::Recevoir, Role::Recevoir);
        let target = if self.at_word(word::SIGNAL)
            && (self.nth_is_word(1, word::DE) || self.nth_is_word(1, word::FROM))
        {
            self.eat_word(word::SIGNAL, Role::Signal);
            None
        } else {
            Some(self.designator("a variable to receive into"))
        };
        if self.eat_word(word::DE, Role::DeFrom).is_none()
            && self.eat_word(word::FROM, Role::DeFrom).is_none()
        {
            self.error_expected("`DE` and the block to receive from");
            return StmtKind::Error;
        }
        let from = self.expect_name("a block name");
        StmtKind::Receive { target, from }
    }
}
