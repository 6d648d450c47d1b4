//! What a name of the source stands for, by its span: the checker's tables
//! read back for an editor (`lm lsp`'s hover and go to definition).
//!
//! Nothing is re-derived: a use is looked up in [`Checked::uses`] (kept when
//! [`super::CheckOptions::index_names`] is set) or [`Checked::names`], a
//! declaration in the variables' and units' spans.

use super::builtins::{Builtin, Constant};
use super::{Callee, Checked, Resolution, Signature, Type, UnitId, VarId};
use crate::diagnostic::Span;

/// What a name refers to.
#[derive(Clone, Debug, PartialEq)]
pub enum Symbol {
    Var(VarId),
    Unit(UnitId),
    /// A unit known by an `EXT PROCEDURE|FONCTION` header: defined in
    /// another file, found by the linker. `header` is the header's span.
    ExtUnit {
        name: String,
        sig: Option<Signature>,
        header: Option<Span>,
    },
    Builtin(Builtin),
    Constant(Constant),
    Channel(i64),
    Simul,
}

/// A name at a span: what it is, its type where it has one, and where it
/// is declared in this compilation (none for predeclared names).
#[derive(Clone, Debug, PartialEq)]
pub struct NameInfo {
    pub symbol: Symbol,
    pub ty: Option<Type>,
    pub declared: Option<Span>,
}

impl Checked {
    /// The name whose span is exactly `span` (a use or a declaration).
    pub fn name_at(&self, span: Span) -> Option<NameInfo> {
        if let Some(info) = self.uses.get(&span) {
            let res = info.res.as_ref()?;
            let mut found = self.resolved(res, span)?;
            if !matches!(found.symbol, Symbol::Unit(_) | Symbol::ExtUnit { .. }) {
                found.ty = Some(info.ty.clone());
            }
            return Some(found);
        }
        if let Some(res) = self.names.get(&span) {
            return self.resolved(res, span);
        }
        if let Some(&u) = self.unit_at.get(&span) {
            return Some(self.unit_info(u));
        }
        if let Some(i) = self.vars.iter().position(|v| v.span == span) {
            return Some(self.var_info(VarId(i as u32)));
        }
        self.units.iter().find_map(|u| {
            let (name, sig, header) = u.ext_units.iter().find(|(_, _, s)| {
                s.start <= span.start && span.end <= s.end && s.file == span.file
            })?;
            Some(NameInfo {
                symbol: Symbol::ExtUnit {
                    name: name.clone(),
                    sig: Some(sig.clone()),
                    header: Some(*header),
                },
                ty: sig.result.clone(),
                declared: Some(*header),
            })
        })
    }

    fn resolved(&self, res: &Resolution, at: Span) -> Option<NameInfo> {
        let plain = |symbol| NameInfo {
            symbol,
            ty: None,
            declared: None,
        };
        Some(match res {
            Resolution::Var(v) | Resolution::Element(v) => self.var_info(*v),
            Resolution::Constant(c) => NameInfo {
                ty: Some(c.ty()),
                ..plain(Symbol::Constant(*c))
            },
            Resolution::Builtin(b) => plain(Symbol::Builtin(*b)),
            Resolution::Channel(k) => NameInfo {
                ty: Some(Type::Entier),
                ..plain(Symbol::Channel(*k))
            },
            Resolution::Simul => plain(Symbol::Simul),
            Resolution::Call(Callee::Unit(u)) => self.unit_info(*u),
            Resolution::Call(Callee::Ext(name)) => self.ext_unit(name, at),
        })
    }

    fn var_info(&self, v: VarId) -> NameInfo {
        let var = self.var(v);
        NameInfo {
            symbol: Symbol::Var(v),
            ty: Some(var.ty.clone()),
            declared: Some(var.span),
        }
    }

    fn unit_info(&self, u: UnitId) -> NameInfo {
        let unit = self.unit(u);
        NameInfo {
            symbol: Symbol::Unit(u),
            ty: unit.sig.result.clone(),
            declared: Some(unit.name_span),
        }
    }

    /// The EXT header of `name` in the file of the use (the nearest one
    /// before it), or any header of that name.
    fn ext_unit(&self, name: &str, at: Span) -> NameInfo {
        let headers = self
            .units
            .iter()
            .flat_map(|u| &u.ext_units)
            .filter(|(n, _, _)| n == name);
        let best = headers
            .clone()
            .filter(|(_, _, s)| s.file == at.file && s.start <= at.start)
            .max_by_key(|(_, _, s)| s.start)
            .or_else(|| headers.clone().next());
        NameInfo {
            symbol: Symbol::ExtUnit {
                name: name.to_string(),
                sig: best.map(|(_, s, _)| s.clone()),
                header: best.map(|(_, _, s)| *s),
            },
            ty: best.and_then(|(_, s, _)| s.result.clone()),
            declared: best.map(|(_, _, s)| *s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::{check, CheckOptions};
    use crate::diagnostic::FileId;
    use crate::syntax::parse;

    #[test]
    fn uses_lead_to_declarations_only_when_indexed() {
        let src =
            "PROGRAMME P;\nEXT PROCEDURE Q(REEL);\nREEL X;\nDEBUT\nX := SQRT(X);\nQ(X);\nFIN;\n";
        let p = parse(src, FileId(0));
        let span_of = |needle: &str, nth: usize| {
            let at = src.match_indices(needle).nth(nth).unwrap().0;
            Span::new(FileId(0), at, at + needle.len())
        };
        let opts = CheckOptions {
            index_names: true,
            ..CheckOptions::default()
        };
        let c = check(&[&p.file], &opts);
        assert!(c.diagnostics.is_empty(), "{:?}", c.diagnostics);
        let decl = span_of("X", 1); // 0 is the X of EXT
        let use_ = c.name_at(span_of("X", 3)).unwrap();
        assert_eq!(use_.declared, Some(decl));
        assert_eq!(use_.ty, Some(Type::Reel));
        let sqrt = c.name_at(span_of("SQRT", 0)).unwrap();
        assert_eq!(sqrt.symbol, Symbol::Builtin(Builtin::Sqrt));
        let at = src.find("Q(X)").unwrap();
        let q = c.name_at(Span::new(FileId(0), at, at + 1)).unwrap();
        assert!(matches!(q.symbol, Symbol::ExtUnit { ref name, .. } if name == "Q"));
        // a compiler's check keeps no index
        let plain = check(&[&p.file], &CheckOptions::default());
        assert!(plain.uses.is_empty());
        assert!(plain.name_at(span_of("X", 2)).is_none());
    }
}
