//! CODEBUT blocks in the checker (lm.md §8, thesis ch. 1 §9 b): an ALLERA
//! stays in its block (a block is a task of its own: a jump out of it or
//! into it would run one task's code in another), and the messages: the
//! sender of each ENVOYER and the receiver of each RECEVOIR are the blocks
//! around them, so a queue (sender → receiver) whose every ENVOYER sends
//! one type is known here, and a RECEVOIR on it whose variable cannot take
//! that type (or a value where SIGNAL is sent, or the reverse) is a compile
//! error. A queue of mixed types is left to the runtime check at RECEVOIR.

use super::types::Type;
use super::Checker;
use crate::diagnostic::Span;
use crate::syntax::ast::Stmt;

/// What a message is: a value of a type, or `None` for SIGNAL.
type Kind = Option<Type>;

#[derive(Default)]
pub(super) struct Messages {
    /// the CODEBUT blocks around the statement being checked, innermost
    /// last: each block's span, label and its CODEBUT's labels
    around: Vec<(Span, String, Vec<String>)>,
    /// while labels are collected: the blocks around, innermost last
    pub(super) collecting: Vec<Span>,
    /// each label's innermost block (`None`: in no block)
    pub(super) label_blocks: crate::hash::FnvMap<String, Option<Span>>,
    /// (sender, receiver, what)
    sends: Vec<(String, String, Kind)>,
    /// (sender, receiver, what, where)
    receives: Vec<(String, String, Kind, Span)>,
}

impl Messages {
    pub(super) fn block_of_collect(&self) -> Option<Span> {
        self.collecting.last().copied()
    }
}

fn word(k: &Kind) -> String {
    match k {
        None => "SIGNAL".into(),
        Some(t) => t.to_string(),
    }
}

impl Checker<'_> {
    fn messages(&mut self) -> Option<&mut Messages> {
        self.frames.last_mut().map(|f| &mut f.messages)
    }

    /// `CODEBUT … COFIN`: each block checked with its label around it; the
    /// queues judged once the outermost CODEBUT of the unit is checked.
    pub(super) fn cobegin(&mut self, blocks: &[Stmt]) {
        let labels: Vec<String> = blocks
            .iter()
            .map(|b| b.label.as_ref().map_or(String::new(), |l| l.text.clone()))
            .collect();
        for (b, l) in blocks.iter().zip(&labels) {
            if let Some(m) = self.messages() {
                m.around.push((b.span, l.clone(), labels.clone()));
            }
            self.stmt(b);
            if let Some(m) = self.messages() {
                m.around.pop();
            }
        }
        let outermost = self.messages().is_some_and(|m| m.around.is_empty());
        if outermost {
            self.judge_messages();
        }
    }

    /// The block that sends to (or receives from) block `other`: the block
    /// around the statement that is in `other`'s CODEBUT.
    fn this_end(&mut self, other: &str) -> Option<String> {
        let m = self.messages()?;
        m.around
            .iter()
            .rev()
            .find(|(_, _, sibs)| sibs.iter().any(|s| s == other))
            .map(|(_, me, _)| me.clone())
            .filter(|me| !me.is_empty())
    }

    /// `ALLERA label` at `span`: the label must be in the innermost block
    /// around the jump (or, outside any block, in none).
    pub(super) fn goto_stays_in_block(&mut self, label: &str, span: Span) {
        let Some(m) = self.messages() else {
            return;
        };
        let here = m.around.last().map(|(s, _, _)| *s);
        let Some(&there) = m.label_blocks.get(label) else {
            return;
        };
        if here != there {
            let what = if here.is_some() {
                "out of its CODEBUT block"
            } else {
                "into a CODEBUT block"
            };
            let what = if here.is_some() && there.is_some() {
                "from one CODEBUT block to another"
            } else {
                what
            };
            self.error(
                span,
                format!("ALLERA {label} jumps {what}: each block is a task of its own"),
            );
        }
    }

    /// An `ENVOYER` of `what` to block `to`.
    pub(super) fn note_send(&mut self, to: &str, what: Kind) {
        if what.as_ref().is_some_and(Type::is_error) {
            return;
        }
        if let Some(me) = self.this_end(to) {
            if let Some(m) = self.messages() {
                m.sends.push((me, to.to_string(), what));
            }
        }
    }

    /// A `RECEVOIR` into a variable of type `what` from block `from`.
    pub(super) fn note_receive(&mut self, from: &str, what: Kind, span: Span) {
        if what.as_ref().is_some_and(Type::is_error) {
            return;
        }
        if let Some(me) = self.this_end(from) {
            if let Some(m) = self.messages() {
                m.receives.push((from.to_string(), me, what, span));
            }
        }
    }

    fn judge_messages(&mut self) {
        let Some(m) = self.messages() else {
            return;
        };
        let sends = std::mem::take(&mut m.sends);
        let receives = std::mem::take(&mut m.receives);
        for (from, to, want, span) in receives {
            let mut kinds = sends
                .iter()
                .filter(|(f, t, _)| *f == from && *t == to)
                .map(|(_, _, k)| k);
            let Some(first) = kinds.next() else {
                continue;
            };
            if kinds.any(|k| k != first) {
                continue; // mixed: the runtime judges each message
            }
            let fits = match (first, &want) {
                (None, None) => true,
                (Some(sent), Some(var)) => sent.fits(var),
                _ => false,
            };
            if !fits {
                self.error(
                    span,
                    format!(
                        "{from} sends only {} to {to}: RECEVOIR cannot take it as {}",
                        word(first),
                        word(&want)
                    ),
                );
            }
        }
    }
}
