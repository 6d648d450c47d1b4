//! Does a statement list always end in RETOUR? (A FONCTION that can reach
//! its end without RETOUR is a compile error, lm.md §4.)
//!
//! Conservative and structural: loops and jumps are taken as possibly
//! falling through, which is what a reader would assume too.

use crate::syntax::ast::{Stmt, StmtKind};

pub fn always_returns(stmts: &[Stmt]) -> bool {
    stmts.iter().any(stmt_returns)
}

fn stmt_returns(s: &Stmt) -> bool {
    match &s.kind {
        StmtKind::Return(_) => true,
        StmtKind::Block(b) => always_returns(b),
        StmtKind::If {
            then_branch,
            else_branch: Some(e),
            ..
        } => always_returns(then_branch) && always_returns(e),
        StmtKind::Case {
            arms,
            otherwise: Some(o),
        } => arms.iter().all(|a| stmt_returns(&a.stmt)) && stmt_returns(o),
        StmtKind::Pause(arms) => !arms.is_empty() && arms.iter().all(|a| stmt_returns(&a.stmt)),
        _ => false,
    }
}
