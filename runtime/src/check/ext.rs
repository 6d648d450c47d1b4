//! EXT headers (lm.md §11): a header matched against the definition
//! found among the files of the compilation.

use super::{unit_word, Checker, Signature, Type, VarInfo, VarKind};
use crate::diagnostic::Diagnostic;
use crate::syntax::ast::*;
use std::collections::HashMap;

impl Checker<'_> {
    /// Every EXT header must agree with the definition, where the
    /// definition is among the checked files.
    pub(super) fn check_ext_headers(&mut self) {
        let mut problems = Vec::new();
        for u in &self.out.units {
            for (name, sig, span) in &u.ext_units {
                if let Some(def) = self.top_units.get(name) {
                    let def = &self.out.units[def.0 as usize];
                    if let Some(msg) = sig_mismatch(sig, &def.sig) {
                        problems.push(
                            Diagnostic::error(
                                *span,
                                format!(
                                    "`EXT {} {name}` does not match its definition: {msg}",
                                    unit_word(sig.kind)
                                ),
                            )
                            .with_label(def.name_span, "defined here"),
                        );
                    }
                }
            }
        }
        // EXT globals against the PROGRAMME's declarations.
        let prog = self
            .out
            .units
            .iter()
            .position(|u| u.kind == UnitKind::Programme && u.parent.is_none());
        if let Some(p) = prog {
            let globals: HashMap<&str, &VarInfo> = self.out.units[p]
                .locals
                .iter()
                .map(|v| &self.out.vars[v.0 as usize])
                .map(|v| (v.name.as_str(), v))
                .collect();
            for v in self
                .out
                .vars
                .iter()
                .filter(|v| v.kind == VarKind::ExtGlobal)
            {
                match globals.get(v.name.as_str()) {
                    None => problems.push(Diagnostic::error(
                        v.span,
                        format!(
                            "`EXT {}` names no global of the PROGRAMME `{}`",
                            v.name, self.out.units[p].name
                        ),
                    )),
                    Some(g) if g.ty != v.ty => problems.push(
                        Diagnostic::error(
                            v.span,
                            format!(
                                "`EXT {} {}` does not match the global, declared {}",
                                v.ty, v.name, g.ty
                            ),
                        )
                        .with_label(g.span, "declared here"),
                    ),
                    Some(_) => {}
                }
            }
        }
        self.out.diagnostics.extend(problems);
    }

    // ----- labels --------------------------------------------------------
}

pub(super) fn sig_mismatch(ext: &Signature, def: &Signature) -> Option<String> {
    if ext.kind != def.kind {
        return Some(format!("it is a {}", unit_word(def.kind)));
    }
    if ext.params.len() != def.params.len() {
        return Some(format!(
            "it takes {} parameters, the header says {}",
            def.params.len(),
            ext.params.len()
        ));
    }
    for (i, ((m1, t1), (m2, t2))) in ext.params.iter().zip(&def.params).enumerate() {
        let arrays_match = matches!((t1, t2), (Type::Array(b1, _), Type::Array(b2, _)) if b1 == b2);
        if m1 != m2 && !arrays_match {
            return Some(format!(
                "parameter {} is {} there, {} here",
                i + 1,
                m2.name(),
                m1.name()
            ));
        }
        if t1 != t2 && !arrays_match {
            return Some(format!("parameter {} is {t2} there, {t1} here", i + 1));
        }
    }
    if ext.result != def.result {
        let show = |t: &Option<Type>| t.as_ref().map_or("nothing".to_string(), |t| t.to_string());
        return Some(format!(
            "it returns {}, the header says {}",
            show(&def.result),
            show(&ext.result)
        ));
    }
    None
}
