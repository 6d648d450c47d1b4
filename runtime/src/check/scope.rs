//! Scopes: declaring names in the innermost frame, looking them up, and
//! the "did you mean" suggestions over every visible name.

use super::{Builtin, Checker, Sym, Type, UnitId, VarId, VarInfo, VarKind};
use crate::diagnostic::{Diagnostic, Span};
use crate::syntax::ast::*;

impl Checker<'_> {
    /// Declare a name in the innermost frame; a second declaration is an
    /// error at the second.
    pub(super) fn declare(&mut self, name: &Name, sym: Sym) -> bool {
        if name.text.is_empty() {
            return false;
        }
        let frame = self
            .frames
            .last_mut()
            .expect("a frame is open while declaring");
        if let Some((_, first)) = frame.names.get(&name.text) {
            let first = *first;
            let d = Diagnostic::error(name.span, format!("`{}` is declared twice", name.text))
                .with_label(first, "first declared here");
            self.out.diagnostics.push(d);
            return false;
        }
        if Builtin::lookup(&name.text).is_some_and(Builtin::is_state) {
            self.error(
                name.span,
                format!(
                    "`{}` is a state variable of the executive and cannot be declared",
                    name.text
                ),
            );
            return false;
        }
        frame.names.insert(name.text.clone(), (sym, name.span));
        true
    }

    pub(super) fn new_var(
        &mut self,
        name: &Name,
        ty: Type,
        kind: VarKind,
        file: Option<(Option<FileDir>, Option<String>)>,
    ) -> VarId {
        let id = VarId(self.out.vars.len() as u32);
        self.out.vars.push(VarInfo {
            name: name.text.clone(),
            ty,
            kind,
            unit: self.cur_unit.unwrap_or(UnitId(0)),
            span: name.span,
            file,
        });
        self.declare(name, Sym::Var(id));
        id
    }

    pub(super) fn lookup(&self, name: &str) -> Option<&(Sym, Span)> {
        self.frames.iter().rev().find_map(|f| f.names.get(name))
    }

    /// A visible name close to `name` (a slip of one or two letters, or
    /// `_` for `-` forgotten), for "did you mean".
    pub(super) fn suggest(&self, name: &str) -> Option<String> {
        let strip = |s: &str| s.replace('_', "");
        let mut best: Option<(usize, String)> = None;
        for f in &self.frames {
            for cand in f.names.keys() {
                let d = if strip(cand) == strip(name) {
                    0
                } else {
                    strsim::levenshtein(cand, name)
                };
                if d <= 2 && d < name.len() / 2 + 1 && best.as_ref().is_none_or(|(bd, _)| d < *bd) {
                    best = Some((d, cand.clone()));
                }
            }
        }
        best.map(|(_, s)| s)
    }
}
