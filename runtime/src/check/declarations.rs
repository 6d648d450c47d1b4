//! Units and declarations: signatures, the two passes over a unit
//! (declare every name, then check the body) and variable declarations.

use super::{
    const_int, flow, Checker, Dims, FastMap, Frame, Signature, Sym, Type, UnitId, UnitInfo,
    VarKind, MAX_ARRAY_CELLS,
};
use crate::diagnostic::{Diagnostic, Span};
use crate::syntax::ast::*;

impl Checker<'_> {
    pub(super) fn type_of_spec(&mut self, t: &TypeSpec) -> Type {
        let base = t.base;
        match &t.array {
            None => Type::of_base(base),
            Some(a) if a.dims.is_empty() => Type::Array(base, Dims::Open),
            Some(a) => {
                if a.dims.len() > 3 {
                    self.error(
                        t.span,
                        format!(
                            "an array has at most 3 dimensions, this one has {}",
                            a.dims.len()
                        ),
                    );
                }
                let mut dims = Vec::new();
                for d in &a.dims {
                    match const_int(d) {
                        Some(n) if n >= 1 => dims.push(n),
                        Some(n) => {
                            self.error(
                                d.span,
                                format!("an array bound must be at least 1, found {n}"),
                            );
                            dims.push(1);
                        }
                        None => {
                            self.error(d.span, "an array bound must be a constant ENTIER");
                            dims.push(1);
                        }
                    }
                }
                // The product saturates: 2^32 × 2^32 stays a number to name.
                let cells = dims
                    .iter()
                    .fold(1u64, |acc, &n| acc.saturating_mul(n as u64));
                if cells > MAX_ARRAY_CELLS {
                    let span = a.dims[0].span.to(a.dims[a.dims.len() - 1].span);
                    self.out.diagnostics.push(
                        Diagnostic::error(
                            span,
                            format!(
                                "this array has {cells} elements; an array holds at most \
                                 {MAX_ARRAY_CELLS} (2^22) memory cells"
                            ),
                        )
                        .with_note(
                            "help: split the data over smaller arrays or keep it in a FICHIER",
                        ),
                    );
                }
                Type::Array(base, Dims::Fixed(dims))
            }
        }
    }

    pub(super) fn sig_of_params(
        &mut self,
        params: &[ParamType],
        result: &Option<TypeSpec>,
        kind: UnitKind,
    ) -> Signature {
        let params = params
            .iter()
            .map(|p| (p.mode, self.type_of_spec(&p.ty)))
            .collect();
        let result = result.as_ref().map(|t| self.type_of_spec(t));
        Signature {
            kind,
            params,
            result,
        }
    }

    // ----- units ---------------------------------------------------------

    pub(super) fn check_unit(&mut self, u: &Unit, parent: Option<UnitId>) -> UnitId {
        let id = self.declare_unit(u, parent);
        self.check_unit_body(u, id, parent);
        id
    }

    /// Give a unit its id and signature, before any body is checked, so
    /// that calls to it (recursive, or from a sibling) resolve.
    pub(super) fn declare_unit(&mut self, u: &Unit, parent: Option<UnitId>) -> UnitId {
        let id = UnitId(self.out.units.len() as u32);
        let params_sig: Vec<(ParamMode, Type)> = u
            .params
            .iter()
            .map(|p| (p.mode, self.type_of_spec(&p.ty)))
            .collect();
        let result = u.result.as_ref().map(|t| self.type_of_spec(t));
        if let Some(r) = &result {
            if matches!(r, Type::Array(..) | Type::Fichier) {
                self.error(
                    u.result.as_ref().map_or(u.name.span, |t| t.span),
                    format!("a FONCTION cannot return {r}"),
                );
            }
        }
        self.out.units.push(UnitInfo {
            name: u.name.text.clone(),
            kind: u.kind,
            parent,
            sig: Signature {
                kind: u.kind,
                params: params_sig.clone(),
                result: result.clone(),
            },
            params: Vec::new(),
            locals: Vec::new(),
            ext_vars: Vec::new(),
            ext_units: Vec::new(),
            lang: u.lang,
            span: u.span,
            name_span: u.name.span,
        });
        self.out.unit_at.insert(u.name.span, id);
        id
    }

    pub(super) fn check_unit_body(&mut self, u: &Unit, id: UnitId, parent: Option<UnitId>) {
        let params_sig = self.out.units[id.0 as usize].sig.params.clone();
        // A nested unit is visible in its parent's frame (declared there by
        // the parent before checking bodies).
        let saved_unit = self.cur_unit.replace(id);
        // A top-level unit sees its own name (recursion) in a frame of its
        // own, below its parameters and locals, which may shadow it.
        if parent.is_none() && u.kind != UnitKind::Programme {
            let mut own = Frame::default();
            own.names
                .insert(u.name.text.clone(), (Sym::Unit(id), u.name.span));
            self.frames.push(own);
        }
        // Sized for the parameters and about two names a declaration: the
        // map is not rehashed while the unit declares them.
        let expected = u.params.len() + 2 * u.decls.len();
        self.frames.push(Frame {
            names: FastMap::with_capacity_and_hasher(expected, Default::default()),
            ..Frame::default()
        });
        for (p, (_, ty)) in u.params.iter().zip(params_sig) {
            if p.mode == ParamMode::Etat && matches!(ty, Type::Array(..)) {
                self.error(
                    p.name.span,
                    "an array is passed by address: ETAT does not apply to TABLEAU",
                );
            }
            let v = self.new_var(&p.name, ty, VarKind::Param(p.mode), None);
            self.out.units[id.0 as usize].params.push(v);
        }
        let local_kind = if u.kind == UnitKind::Programme {
            VarKind::Global
        } else {
            VarKind::Local
        };
        let mut nested = Vec::new();
        self.declare_items(&u.decls, id, local_kind, &mut nested);
        // Nested units: every name and signature first (so siblings may
        // call each other and themselves), then the bodies.
        let ids: Vec<UnitId> = nested
            .iter()
            .map(|n| {
                let nid = self.declare_unit(n, Some(id));
                self.declare(&n.name, Sym::Unit(nid));
                nid
            })
            .collect();
        for (n, nid) in nested.into_iter().zip(ids) {
            self.check_unit_body(n, nid, Some(id));
        }
        // Labels of the body, then the statements.
        self.collect_labels(&u.body);
        for s in &u.body {
            self.stmt(s);
        }
        if u.kind == UnitKind::Fonction && !flow::always_returns(&u.body) {
            let d = Diagnostic::error(
                u.end,
                format!(
                    "the FONCTION `{}` can reach its end without `RETOUR`",
                    u.name.text
                ),
            )
            .with_label(
                u.name.span,
                "this function must return a value on every path",
            );
            self.out.diagnostics.push(d);
        }
        self.frames.pop();
        if parent.is_none() && u.kind != UnitKind::Programme {
            self.frames.pop();
        }
        self.cur_unit = saved_unit;
    }

    pub(super) fn declare_items<'u>(
        &mut self,
        items: &'u [DeclItem],
        id: UnitId,
        kind: VarKind,
        nested: &mut Vec<&'u Unit>,
    ) {
        for item in items {
            match item {
                DeclItem::Unit(n) => nested.push(n),
                DeclItem::Include(inc) => self.declare_items(&inc.items, id, kind, nested),
                DeclItem::Decl(d) => self.decl(d, id, kind),
                DeclItem::Geo(g) => {
                    let span = match g {
                        GeoDecl::Object { span, .. }
                        | GeoDecl::Situation { span, .. }
                        | GeoDecl::Assembly { span, .. } => *span,
                    };
                    self.geo_refused(span);
                }
            }
        }
    }

    pub(super) fn decl(&mut self, d: &Decl, id: UnitId, kind: VarKind) {
        match d {
            Decl::Var { ty, names, .. } => {
                let t = self.type_of_spec(ty);
                if matches!(t, Type::Array(_, Dims::Open)) {
                    self.error(
                        ty.span,
                        "an array declaration needs its bounds: TABLEAU(n) type",
                    );
                }
                for n in names {
                    let v = self.new_var(n, t.clone(), kind, None);
                    self.out.units[id.0 as usize].locals.push(v);
                }
            }
            Decl::File { dir, entries, .. } => {
                for e in entries {
                    let v = self.new_var(
                        &e.name,
                        Type::Fichier,
                        kind,
                        Some((*dir, e.path.as_ref().map(|p| p.0.clone()))),
                    );
                    self.out.units[id.0 as usize].locals.push(v);
                }
            }
            Decl::ExtVar { ty, names, .. } => {
                if self.out.units[id.0 as usize].kind == UnitKind::Programme {
                    self.error(
                        d_span(d),
                        "`EXT` globals are declared in the other units; the PROGRAMME declares its globals plainly",
                    );
                }
                let t = self.type_of_spec(ty);
                for n in names {
                    let v = self.new_var(n, t.clone(), VarKind::ExtGlobal, None);
                    self.out.units[id.0 as usize].ext_vars.push(v);
                }
            }
            Decl::ExtUnit {
                kind: k,
                name,
                params,
                result,
                span,
            } => {
                let sig = self.sig_of_params(params, result, *k);
                if self.declare(name, Sym::Ext(sig.clone())) {
                    self.out.units[id.0 as usize]
                        .ext_units
                        .push((name.text.clone(), sig, *span));
                }
            }
        }
    }
}

pub(super) fn d_span(d: &Decl) -> Span {
    match d {
        Decl::Var { span, .. }
        | Decl::File { span, .. }
        | Decl::ExtUnit { span, .. }
        | Decl::ExtVar { span, .. } => *span,
    }
}

pub(super) fn unit_word(k: UnitKind) -> &'static str {
    match k {
        UnitKind::Programme => "PROGRAMME",
        UnitKind::Procedure => "PROCEDURE",
        UnitKind::Fonction => "FONCTION",
    }
}
