//! A recursive-descent parser (LL(1), with one token of look-ahead more for
//! contextual words) that never fails.
//!
//! Error recovery: a statement that does not parse is skipped up to the next
//! `;` or to a token of [`STMT_RECOVERY`]; a missing closing word (FINSI,
//! FIN, …) is reported once, at the token found in its place, and taken as
//! inserted. At most one error is reported per token position, so one slip
//! gives one diagnostic.

mod decl;
mod expr;
mod geo;
mod motion;
mod stmt;

use super::ast::{self, Expr, ExprId, ExprKind, Name, Stmt};
use super::keywords::Role;
use super::token::{Kw, Sym, Token, TokenKind};
use super::RoleUse;
use crate::diagnostic::{Diagnostic, Span};

/// Keywords that open a statement.
pub const STMT_START: &[Kw] = &[
    Kw::Si,
    Kw::Tantque,
    Kw::Pour,
    Kw::Cas,
    Kw::Debut,
    Kw::Allera,
    Kw::Retour,
    Kw::Ecrire,
    Kw::Lire,
    Kw::Rewind,
    Kw::Lier,
    Kw::Delier,
    Kw::Pause,
    Kw::Cycle,
    Kw::Manuel,
    Kw::Deplacer,
    Kw::Fixer,
    Kw::Ouvrir,
    Kw::Fermer,
    Kw::Ecarter,
    Kw::Actionner,
    Kw::Arreter,
    Kw::Quand,
    Kw::Activer,
    Kw::Desactiver,
    Kw::Codebut,
    Kw::Envoyer,
    Kw::Recevoir,
];

/// Keywords that close a statement list.
pub const BLOCK_CLOSERS: &[Kw] = &[
    Kw::Fin,
    Kw::Finsi,
    Kw::Sinon,
    Kw::Finfaire,
    Kw::Fincas,
    Kw::Finpause,
    Kw::Fincycle,
    Kw::Cofin,
];

/// Keywords that open a declaration.
pub const DECL_START: &[Kw] = &[
    Kw::Entier,
    Kw::Reel,
    Kw::Booleen,
    Kw::Vecteur,
    Kw::Trsf,
    Kw::Transformation,
    Kw::Repere,
    Kw::Fichier,
    Kw::Tableau,
    Kw::Ext,
    Kw::Inclure,
];

/// Keywords that open a compilation unit.
pub const UNIT_START: &[Kw] = &[Kw::Programme, Kw::Procedure, Kw::Fonction];

/// Where a broken statement's recovery stops (before the token): any
/// keyword that opens or closes something.
pub const STMT_RECOVERY: &[&[Kw]] = &[STMT_START, BLOCK_CLOSERS, DECL_START, UNIT_START];

/// How deep statements, expressions and units may nest. Far beyond any
/// written program, and shallow enough that the recursive passes after the
/// parser (checker, codegen, formatter, the tree's drop) stay within a
/// thread's stack.
pub const MAX_NESTING: u32 = 256;

pub fn parse_tokens(tokens: &[Token]) -> (ast::File, Vec<RoleUse>, Vec<Diagnostic>) {
    let mut p = Parser {
        tokens,
        pos: 0,
        diags: Vec::new(),
        // About one keyword in eight tokens; room for one in four, so the
        // vector does not regrow.
        roles: Vec::with_capacity(tokens.len() / 4),
        next_expr: 0,
        error_starts: Default::default(),
        stmt_stack: Vec::with_capacity(64),
        expr_stack: Vec::with_capacity(16),
        depth: 0,
        too_deep: false,
    };
    let file = p.file();
    (file, p.roles, p.diags)
}

pub(crate) struct Parser<'t> {
    tokens: &'t [Token],
    pos: usize,
    diags: Vec<Diagnostic>,
    roles: Vec<RoleUse>,
    next_expr: u32,
    /// Where errors were reported: one per place (a recovery that reports
    /// again at a place already reported, even after an error elsewhere,
    /// such as a `;` expected at the previous token's end, is silent).
    error_starts: std::collections::HashSet<u32, std::hash::BuildHasherDefault<crate::hash::Fnv>>,
    /// Statements of the lists being parsed, innermost list on top.
    stmt_stack: Vec<Stmt>,
    /// Arguments of the calls being parsed, innermost call on top.
    expr_stack: Vec<Expr>,
    /// Statements, expressions and units open around the current token.
    depth: u32,
    /// [`MAX_NESTING`] was passed: the rest of the file is skipped and
    /// nothing more is reported.
    too_deep: bool,
}

/// How a token reads in a message.
pub(crate) fn describe(t: &Token) -> String {
    match t.kind {
        TokenKind::Eof => "the end of the file".to_string(),
        TokenKind::Kw(_) => format!("`{}`", t.text),
        TokenKind::Ident => format!("`{}`", t.text),
        TokenKind::Int | TokenKind::Real => format!("the number `{}`", t.text),
        TokenKind::Str => "a string".to_string(),
        TokenKind::Sym(s) => format!("`{}`", s.text()),
        TokenKind::Error => format!("`{}`", t.text),
    }
}

impl<'t> Parser<'t> {
    // ----- looking at tokens -------------------------------------------

    pub(crate) fn peek(&self) -> &'t Token {
        &self.tokens[self.pos.min(self.tokens.len() - 1)]
    }

    pub(crate) fn nth(&self, n: usize) -> &'t Token {
        &self.tokens[(self.pos + n).min(self.tokens.len() - 1)]
    }

    pub(crate) fn at_eof(&self) -> bool {
        self.peek().kind == TokenKind::Eof
    }

    pub(crate) fn at_kw(&self, kw: Kw) -> bool {
        self.peek().is_kw(kw)
    }

    pub(crate) fn at_any_kw(&self, set: &[Kw]) -> bool {
        matches!(self.peek().kind, TokenKind::Kw(k) if set.contains(&k))
    }

    pub(crate) fn at_sym(&self, sym: Sym) -> bool {
        self.peek().is_sym(sym)
    }

    pub(crate) fn at_word(&self, words: &[&str]) -> bool {
        let t = self.peek();
        t.kind == TokenKind::Ident && words.contains(&t.text.as_str())
    }

    pub(crate) fn nth_is_word(&self, n: usize, words: &[&str]) -> bool {
        let t = self.nth(n);
        t.kind == TokenKind::Ident && words.contains(&t.text.as_str())
    }

    pub(crate) fn at_recovery(&self) -> bool {
        self.at_eof() || STMT_RECOVERY.iter().any(|set| self.at_any_kw(set))
    }

    /// The end of the previous token: where a missing `;` belongs.
    pub(crate) fn prev_end(&self) -> Span {
        if self.pos == 0 {
            self.peek().span.after()
        } else {
            self.tokens[self.pos - 1].span.after()
        }
    }

    pub(crate) fn prev_span(&self) -> Span {
        if self.pos == 0 {
            self.peek().span
        } else {
            self.tokens[self.pos - 1].span
        }
    }

    // ----- consuming tokens --------------------------------------------

    pub(crate) fn bump(&mut self) -> &'t Token {
        let t = self.peek();
        if t.kind != TokenKind::Eof {
            self.pos += 1;
        }
        t
    }

    /// Record that tokens `first..` up to the previous token play `role`.
    pub(crate) fn role_from(&mut self, first: usize, role: Role) {
        let last = self.pos.saturating_sub(1).max(first);
        self.roles.push(RoleUse {
            first: first as u32,
            last: last as u32,
            role,
        });
    }

    /// Consume a keyword playing `role`.
    pub(crate) fn eat_kw(&mut self, kw: Kw, role: Role) -> Option<&'t Token> {
        if self.at_kw(kw) {
            let start = self.pos;
            let t = self.bump();
            self.role_from(start, role);
            Some(t)
        } else {
            None
        }
    }

    /// Consume a contextual word playing `role`.
    pub(crate) fn eat_word(&mut self, words: &[&str], role: Role) -> Option<&'t Token> {
        if self.at_word(words) {
            let start = self.pos;
            let t = self.bump();
            self.role_from(start, role);
            Some(t)
        } else {
            None
        }
    }

    pub(crate) fn eat_sym(&mut self, sym: Sym) -> bool {
        if self.at_sym(sym) {
            self.bump();
            true
        } else {
            false
        }
    }

    // ----- reporting ---------------------------------------------------

    pub(crate) fn error(&mut self, span: Span, msg: impl Into<String>) {
        self.push_diag(Diagnostic::error(span, msg));
    }

    pub(crate) fn push_diag(&mut self, d: Diagnostic) {
        if self.too_deep {
            return;
        }
        // One error per place: a slip must not cascade.
        if self.error_starts.contains(&d.span.start) {
            return;
        }
        // The lexer has already spoken about a malformed token.
        if self.peek().bad() || (self.pos > 0 && self.tokens[self.pos - 1].bad()) {
            return;
        }
        self.error_starts.insert(d.span.start);
        self.diags.push(d);
    }

    /// "expected X, found Y" at the current token.
    pub(crate) fn error_expected(&mut self, what: &str) {
        let t = self.peek();
        let msg = format!("expected {what}, found {}", describe(t));
        self.error(t.span, msg);
    }

    /// Expect a symbol; a missing `;` or `)` is reported where it belongs
    /// (after the previous token) and taken as inserted.
    pub(crate) fn expect_sym(&mut self, sym: Sym) -> bool {
        if self.eat_sym(sym) {
            return true;
        }
        let found = describe(self.peek());
        let span = match sym {
            Sym::Semi | Sym::RParen | Sym::RBracket => self.prev_end(),
            _ => self.peek().span,
        };
        self.error(span, format!("expected `{}`, found {found}", sym.text()));
        false
    }

    /// Expect a name. On failure returns an empty name at the current token.
    pub(crate) fn expect_name(&mut self, what: &str) -> Name {
        let t = self.peek();
        if t.kind == TokenKind::Ident {
            self.bump();
            return Name {
                text: t.text.clone(),
                span: t.span,
            };
        }
        if let TokenKind::Kw(_) = t.kind {
            let msg = format!(
                "expected {what}, found the reserved word {}: a reserved word cannot be a name",
                describe(t)
            );
            self.error(t.span, msg);
            // followed by what follows a name, the word stands for the name:
            // taking it keeps one mistake from cascading into others
            if let TokenKind::Sym(
                Sym::Semi | Sym::LParen | Sym::Colon | Sym::Comma | Sym::Assign | Sym::RParen,
            ) = self.nth(1).kind
            {
                self.bump();
                return Name {
                    text: t.text.clone(),
                    span: t.span,
                };
            }
        } else {
            self.error_expected(what);
        }
        Name {
            text: String::new(),
            span: t.span.to(t.span),
        }
    }

    /// Expect the keyword that closes `opener`; if it is missing, report it
    /// once at the token found and take it as inserted. Returns whether it
    /// was really there.
    pub(crate) fn expect_closer(&mut self, kw: Kw, role: Role, opener: &Token) -> bool {
        if self.eat_kw(kw, role).is_some() {
            return true;
        }
        let lang = opener.lang();
        let closer = role.spelling(lang);
        let t = self.peek();
        let d = Diagnostic::error(
            t.span,
            format!(
                "expected `{closer}` to close `{}`, found {}",
                opener.text,
                describe(t)
            ),
        )
        .with_label(opener.span, format!("this `{}` is not closed", opener.text));
        self.push_diag(d);
        false
    }

    /// Skip tokens up to and including the next `;`, or up to (excluding) a
    /// recovery keyword.
    pub(crate) fn recover_to_semi(&mut self) {
        loop {
            if self.at_recovery() {
                return;
            }
            if self.eat_sym(Sym::Semi) {
                return;
            }
            self.bump();
        }
    }

    /// Opens one level of nesting. Past [`MAX_NESTING`] it reports one
    /// error, skips to the end of the file (every open construct then
    /// closes there, silently) and returns false; the caller returns an
    /// `Error` node without calling [`Parser::leave`].
    pub(crate) fn enter(&mut self) -> bool {
        if self.depth < MAX_NESTING {
            self.depth += 1;
            return true;
        }
        if !self.too_deep {
            let d = Diagnostic::error(
                self.peek().span,
                format!("nested deeper than {MAX_NESTING} levels"),
            )
            .with_note("help: split the construct, e.g. into procedures or intermediate variables");
            self.diags.push(d);
            self.too_deep = true;
        }
        self.pos = self.tokens.len() - 1;
        false
    }

    pub(crate) fn leave(&mut self) {
        self.depth -= 1;
    }

    // ----- expressions ids ----------------------------------------------

    pub(crate) fn mk_expr(&mut self, kind: ExprKind, span: Span) -> Expr {
        let id = ExprId(self.next_expr);
        self.next_expr += 1;
        Expr { id, kind, span }
    }

    pub(crate) fn error_expr(&mut self) -> Expr {
        let span = self.peek().span;
        self.mk_expr(ExprKind::Error, span)
    }
}
