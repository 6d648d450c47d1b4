//! The LM front end's syntax half: lexer, parser and tree (lm.md §1, §3–8).
//!
//! [`parse`] never fails: it returns the whole tree (with `Error` nodes where
//! the text did not parse) and every diagnostic. Nothing here knows of LM-E,
//! the executive or any robot.

pub mod ast;
pub mod include;
pub mod keywords;
pub mod lexer;
pub mod parser;
pub mod token;

use crate::diagnostic::{Diagnostic, FileId};

/// A keyword occurrence with its grammatical role: tokens
/// `first..=last` of the file (several for `SANS ATTENTE`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RoleUse {
    pub first: u32,
    pub last: u32,
    pub role: keywords::Role,
}

/// Everything the parser learnt from one file.
#[derive(Clone, Debug, Default)]
pub struct Parsed {
    pub file: ast::File,
    pub lexed: lexer::Lexed,
    /// Every keyword the parser consumed, in token order.
    pub roles: Vec<RoleUse>,
    pub diagnostics: Vec<Diagnostic>,
}

/// Lex and parse one source text.
pub fn parse(text: &str, file: FileId) -> Parsed {
    let lexed = lexer::lex(text, file);
    let (tree, roles, mut diagnostics) = parser::parse_tokens(&lexed.tokens);
    // One error per place, the lexer's first: where it reported a comment
    // or string left open (which swallows the rest of the file), the
    // parser's "expected …, found the end of the file" placed after the
    // token before it is the same slip said again.
    diagnostics.retain(|d| {
        !lexed
            .diagnostics
            .iter()
            .any(|l| l.is_error() && l.span.start == d.span.start)
    });
    let mut all = lexed.diagnostics.clone();
    all.append(&mut diagnostics);
    all.sort_by_key(|d| (d.span.file, d.span.start));
    Parsed {
        file: tree,
        lexed,
        roles,
        diagnostics: all,
    }
}
