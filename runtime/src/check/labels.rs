//! Labels: every label of a unit collected before its statements are
//! checked, so a jump may go forward.

use super::Checker;
use crate::diagnostic::{Diagnostic, Span};
use crate::syntax::ast::*;

impl Checker<'_> {
    pub(super) fn collect_labels(&mut self, stmts: &[Stmt]) {
        for s in stmts {
            if let Some(l) = &s.label {
                let frame = self.frames.last_mut().expect("a unit frame is open");
                if let Some(first) = frame.labels.get(&l.text) {
                    let d = Diagnostic::error(
                        l.span,
                        format!("the label `{}` is defined twice", l.text),
                    )
                    .with_label(*first, "first defined here");
                    self.out.diagnostics.push(d);
                } else {
                    frame.labels.insert(l.text.clone(), l.span);
                    let inner = frame.messages.block_of_collect();
                    frame.messages.label_blocks.insert(l.text.clone(), inner);
                    if matches!(s.kind, StmtKind::When { .. }) {
                        frame.when_labels.insert(l.text.clone(), l.span);
                    }
                }
            }
            if let StmtKind::Cobegin(blocks) = &s.kind {
                for b in blocks {
                    let frame = self.frames.last_mut().expect("a unit frame is open");
                    if let Some(l) = &b.label {
                        frame.blocks.insert(l.text.clone(), l.span);
                    }
                    // a block's labels (its own too) are the block's
                    frame.messages.collecting.push(b.span);
                    self.collect_labels(std::slice::from_ref(b));
                    let frame = self.frames.last_mut().expect("a unit frame is open");
                    frame.messages.collecting.pop();
                }
            } else {
                self.for_each_child_list(s, |c, list| c.collect_labels(list));
            }
        }
    }

    pub(super) fn for_each_child_list(&mut self, s: &Stmt, mut f: impl FnMut(&mut Self, &[Stmt])) {
        match &s.kind {
            StmtKind::If {
                then_branch,
                else_branch,
                ..
            } => {
                f(self, then_branch);
                if let Some(e) = else_branch {
                    f(self, e);
                }
            }
            StmtKind::While { body, .. } | StmtKind::For { body, .. } => f(self, body),
            StmtKind::Block(b) | StmtKind::Cycle(b) | StmtKind::Cobegin(b) => f(self, b),
            StmtKind::Case { arms, otherwise } => {
                for a in arms {
                    f(self, std::slice::from_ref(&a.stmt));
                }
                if let Some(o) = otherwise {
                    f(self, std::slice::from_ref(o));
                }
            }
            StmtKind::Pause(arms) => {
                for a in arms {
                    f(self, std::slice::from_ref(&a.stmt));
                }
            }
            StmtKind::When { body, .. } => f(self, std::slice::from_ref(body)),
            _ => {}
        }
    }

    pub(super) fn label_known(&self, name: &str) -> Option<Span> {
        self.frames.last().and_then(|f| f.labels.get(name).copied())
    }

    // ----- statements ----------------------------------------------------
}
