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
            if let StmtKind::When { body, .. } = &s.kind {
                let mut inner = Vec::new();
                labels_within(std::slice::from_ref(body), &mut inner);
                let frame = self.frames.last_mut().expect("a unit frame is open");
                for l in inner {
                    // the innermost QUAND was recorded first
                    frame.in_when.entry(l).or_insert(s.span);
                }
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

    /// `ALLERA label` at `span`: a QUAND's statement runs as a monitor task
    /// of its own (lm.md §8–9), so a jump may neither leave it nor enter it.
    pub(super) fn jump_within_when(&mut self, label: &Name) {
        let target = self
            .frames
            .last()
            .and_then(|f| f.in_when.get(&label.text).copied());
        if target == self.when_stmt {
            return;
        }
        let d = match self.when_stmt {
            Some(q) => Diagnostic::error(
                label.span,
                format!("ALLERA {} leaves the statement of a QUAND", label.text),
            )
            .with_label(q, "this QUAND's statement runs as a task of its own"),
            None => Diagnostic::error(
                label.span,
                format!("ALLERA {} enters the statement of a QUAND", label.text),
            )
            .with_label(
                target.unwrap_or(label.span),
                "this QUAND's statement runs as a task of its own",
            ),
        };
        self.out.diagnostics.push(d.with_note(
            "help: a QUAND's statement is run by its monitor when the condition holds; \
             jump to a label inside the same statement, or call a PROCEDURE",
        ));
    }

    /// The check of a QUAND's statement (statement-level or inside
    /// DEPLACER): RETOUR and jumps out are refused there.
    pub(super) fn when_body(&mut self, quand: Span, body: &Stmt) {
        let outer = self.when_stmt.replace(quand);
        self.stmt(body);
        self.when_stmt = outer;
    }

    // ----- statements ----------------------------------------------------
}

/// Every label defined in `stmts` and the statements nested in them.
fn labels_within(stmts: &[Stmt], out: &mut Vec<String>) {
    for s in stmts {
        if let Some(l) = &s.label {
            out.push(l.text.clone());
        }
        match &s.kind {
            StmtKind::If {
                then_branch,
                else_branch,
                ..
            } => {
                labels_within(then_branch, out);
                if let Some(e) = else_branch {
                    labels_within(e, out);
                }
            }
            StmtKind::While { body, .. } | StmtKind::For { body, .. } => labels_within(body, out),
            StmtKind::Block(b) | StmtKind::Cycle(b) | StmtKind::Cobegin(b) => labels_within(b, out),
            StmtKind::Case { arms, otherwise } => {
                for a in arms {
                    labels_within(std::slice::from_ref(&a.stmt), out);
                }
                if let Some(o) = otherwise {
                    labels_within(std::slice::from_ref(o), out);
                }
            }
            StmtKind::Pause(arms) => {
                for a in arms {
                    labels_within(std::slice::from_ref(&a.stmt), out);
                }
            }
            StmtKind::When { body, .. } => labels_within(std::slice::from_ref(body), out),
            _ => {}
        }
    }
}
