//! The checker: scopes, types, declarations, labels, parameter modes,
//! RETOUR rules and EXT headers (lm.md §3–8, §11).
//!
//! It never fails: it returns what it resolved (the [`Checked`] side
//! tables, keyed by expression) and every diagnostic. Code generation reads
//! the side tables; it never re-derives a type or a resolution.

pub mod builtins;
mod flow;
pub mod types;

use crate::diagnostic::{Diagnostic, Span};
use crate::syntax::ast::*;
use crate::syntax::token::Lang;
use builtins::{Builtin, Constant};
use std::collections::HashMap;
pub use types::{Dims, Type};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct UnitId(pub u32);

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VarId(pub u32);

/// Where a variable lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarKind {
    /// Declared in a PROGRAMME: visible to its nested units, and to other
    /// units through `EXT`.
    Global,
    Local,
    Param(ParamMode),
    /// `EXT type name;`: a global of the PROGRAMME of another unit.
    ExtGlobal,
}

#[derive(Clone, Debug)]
pub struct VarInfo {
    pub name: String,
    pub ty: Type,
    pub kind: VarKind,
    pub unit: UnitId,
    pub span: Span,
    /// For a FICHIER: its direction and its path as written.
    pub file: Option<(Option<FileDir>, Option<String>)>,
}

/// A procedure's or function's signature.
#[derive(Clone, Debug, PartialEq)]
pub struct Signature {
    pub kind: UnitKind,
    pub params: Vec<(ParamMode, Type)>,
    pub result: Option<Type>,
}

/// What a called name refers to.
#[derive(Clone, Debug, PartialEq)]
pub enum Callee {
    /// A unit of this compilation (nested, or a top-level unit).
    Unit(UnitId),
    /// A unit declared by `EXT PROCEDURE|FONCTION name`, found by the linker.
    Ext(String),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Resolution {
    Var(VarId),
    /// `T(i, j)`: an element of the array variable.
    Element(VarId),
    Constant(Constant),
    Builtin(Builtin),
    Call(Callee),
    /// A channel of the cell, predeclared as an ENTIER constant.
    Channel(i64),
    /// The simulator's command file `SIMUL`.
    Simul,
}

#[derive(Clone, Debug)]
pub struct UnitInfo {
    pub name: String,
    pub kind: UnitKind,
    pub parent: Option<UnitId>,
    pub sig: Signature,
    pub params: Vec<VarId>,
    /// Locals (and, for a PROGRAMME, its globals), in declaration order.
    pub locals: Vec<VarId>,
    pub ext_vars: Vec<VarId>,
    /// `EXT PROCEDURE/FONCTION` headers declared in this unit.
    pub ext_units: Vec<(String, Signature, Span)>,
    pub lang: Lang,
    pub span: Span,
    pub name_span: Span,
}

/// What the checker learnt about an expression.
#[derive(Clone, Debug)]
pub struct ExprInfo {
    pub ty: Type,
    pub res: Option<Resolution>,
}

/// The checker's result: side tables over the trees it was given.
#[derive(Clone, Debug, Default)]
pub struct Checked {
    pub units: Vec<UnitInfo>,
    pub vars: Vec<VarInfo>,
    /// By file, then by expression id (ids are dense within a file).
    exprs: Vec<Vec<Option<ExprInfo>>>,
    /// Names that are not expressions (loop variables, files of DANS and
    /// REWIND, called procedures, labels, blocks), by their span.
    pub names: HashMap<Span, Resolution>,
    /// The unit declared at a unit's name span.
    pub unit_at: HashMap<Span, UnitId>,
    pub diagnostics: Vec<Diagnostic>,
}

impl Checked {
    pub fn expr(&self, e: &Expr) -> Option<&ExprInfo> {
        self.exprs
            .get(e.span.file.0 as usize)
            .and_then(|f| f.get(e.id.0 as usize))
            .and_then(Option::as_ref)
    }

    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    pub fn unit(&self, id: UnitId) -> &UnitInfo {
        &self.units[id.0 as usize]
    }

    pub fn var(&self, id: VarId) -> &VarInfo {
        &self.vars[id.0 as usize]
    }
}

/// Checker settings.
#[derive(Clone, Debug, Default)]
pub struct CheckOptions {
    /// Channels named in the cell: predeclared ENTIER constants.
    pub channels: Vec<(String, i64)>,
}

/// Check a whole compilation: every file given (one of which may hold the
/// PROGRAMME). EXT headers are matched against definitions found among
/// these files; a definition elsewhere is the linker's business.
pub fn check(files: &[&File], opts: &CheckOptions) -> Checked {
    let mut c = Checker {
        out: Checked::default(),
        opts,
        frames: Vec::new(),
        top_units: HashMap::new(),
        cur_unit: None,
    };
    // Top-level units of every file, for EXT matching.
    let mut tops = Vec::new();
    for f in files {
        // The expression table of the file, sized once: `record` then
        // only writes its slot.
        if let Some(file) = first_file_id(f) {
            let i = file.0 as usize;
            if c.out.exprs.len() <= i {
                c.out.exprs.resize_with(i + 1, Vec::new);
            }
            let table = &mut c.out.exprs[i];
            if table.len() < f.expr_count as usize {
                table.resize_with(f.expr_count as usize, || None);
            }
        }
        for item in &f.items {
            match item {
                Item::Unit(u) => tops.push(u),
                Item::Fragment(fr) => c.error(
                    fr.span,
                    "statements outside of any unit: a file holds PROGRAMME, PROCEDURE or FONCTION units \
                     (`lm check --syntax` accepts a fragment)",
                ),
            }
        }
    }
    let mut programmes = 0;
    for u in &tops {
        if u.kind == UnitKind::Programme {
            programmes += 1;
            if programmes > 1 {
                c.error(
                    u.name.span,
                    "a program has one PROGRAMME; this is a second one",
                );
            }
        }
    }
    for u in &tops {
        let id = c.check_unit(u, None);
        if let Some(prev) = c.top_units.get(&u.name.text) {
            let prev_span = c.out.unit(*prev).name_span;
            let d = Diagnostic::error(
                u.name.span,
                format!("the unit `{}` is defined twice", u.name.text),
            )
            .with_label(prev_span, "first defined here");
            c.out.diagnostics.push(d);
        } else {
            c.top_units.insert(u.name.text.clone(), id);
        }
    }
    c.check_ext_headers();
    let mut diags = std::mem::take(&mut c.out.diagnostics);
    diags.sort_by_key(|d| (d.span.file, d.span.start));
    c.out.diagnostics = diags;
    c.out
}

#[derive(Clone, Debug)]
enum Sym {
    Var(VarId),
    Unit(UnitId),
    Ext(Signature),
}

/// Scope look-ups hash short names all the time: FNV, not SipHash.
type FastMap<K, V> = crate::hash::FnvMap<K, V>;

#[derive(Default)]
struct Frame {
    names: FastMap<String, (Sym, Span)>,
    labels: FastMap<String, Span>,
    /// QUAND labels (for ACTIVER) and CODEBUT block names.
    when_labels: FastMap<String, Span>,
    blocks: FastMap<String, Span>,
}

struct Checker<'o> {
    out: Checked,
    opts: &'o CheckOptions,
    frames: Vec<Frame>,
    top_units: HashMap<String, UnitId>,
    cur_unit: Option<UnitId>,
}

fn unit_word(k: UnitKind) -> &'static str {
    match k {
        UnitKind::Programme => "PROGRAMME",
        UnitKind::Procedure => "PROCEDURE",
        UnitKind::Fonction => "FONCTION",
    }
}

impl Checker<'_> {
    fn error(&mut self, span: Span, msg: impl Into<String>) {
        self.out.diagnostics.push(Diagnostic::error(span, msg));
    }

    fn type_of_spec(&mut self, t: &TypeSpec) -> Type {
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
                Type::Array(base, Dims::Fixed(dims))
            }
        }
    }

    /// Declare a name in the innermost frame; a second declaration is an
    /// error at the second.
    fn declare(&mut self, name: &Name, sym: Sym) -> bool {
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

    fn new_var(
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

    fn lookup(&self, name: &str) -> Option<&(Sym, Span)> {
        self.frames.iter().rev().find_map(|f| f.names.get(name))
    }

    fn sig_of_params(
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

    fn check_unit(&mut self, u: &Unit, parent: Option<UnitId>) -> UnitId {
        let id = self.declare_unit(u, parent);
        self.check_unit_body(u, id, parent);
        id
    }

    /// Give a unit its id and signature, before any body is checked, so
    /// that calls to it (recursive, or from a sibling) resolve.
    fn declare_unit(&mut self, u: &Unit, parent: Option<UnitId>) -> UnitId {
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

    fn check_unit_body(&mut self, u: &Unit, id: UnitId, parent: Option<UnitId>) {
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

    fn declare_items<'u>(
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

    fn decl(&mut self, d: &Decl, id: UnitId, kind: VarKind) {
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

    /// Every EXT header must agree with the definition, where the
    /// definition is among the checked files.
    fn check_ext_headers(&mut self) {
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

    fn collect_labels(&mut self, stmts: &[Stmt]) {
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
                    if matches!(s.kind, StmtKind::When { .. }) {
                        frame.when_labels.insert(l.text.clone(), l.span);
                    }
                }
            }
            self.for_each_child_list(s, |c, list| c.collect_labels(list));
            if let StmtKind::Cobegin(blocks) = &s.kind {
                for b in blocks {
                    if let Some(l) = &b.label {
                        let frame = self.frames.last_mut().expect("a unit frame is open");
                        frame.blocks.insert(l.text.clone(), l.span);
                    }
                }
            }
        }
    }

    fn for_each_child_list(&mut self, s: &Stmt, mut f: impl FnMut(&mut Self, &[Stmt])) {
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

    fn label_known(&self, name: &str) -> Option<Span> {
        self.frames.last().and_then(|f| f.labels.get(name).copied())
    }

    // ----- statements ----------------------------------------------------

    fn stmts(&mut self, list: &[Stmt]) {
        for s in list {
            self.stmt(s);
        }
    }

    fn cond(&mut self, e: &Expr, what: &str) {
        let t = self.expr(e);
        if !t.fits(&Type::Booleen) {
            self.error(e.span, format!("{what} must be a BOOLEEN, found {t}"));
        }
    }

    fn want(&mut self, e: &Expr, want: &Type, what: &str) -> Type {
        let t = self.expr(e);
        if !t.fits(want) {
            self.error(e.span, format!("{what} must be {want}, found {t}"));
        }
        t
    }

    fn want_num(&mut self, e: &Expr, what: &str) {
        let t = self.expr(e);
        if !t.is_numeric() {
            self.error(e.span, format!("{what} must be a number, found {t}"));
        }
    }

    fn cur_kind(&self) -> UnitKind {
        self.cur_unit
            .map_or(UnitKind::Programme, |u| self.out.unit(u).kind)
    }

    fn stmt(&mut self, s: &Stmt) {
        match &s.kind {
            StmtKind::Assign { target, value } => self.assign(target, value),
            StmtKind::Call { name, args } => self.call_stmt(name, args),
            StmtKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                self.cond(cond, "the condition of SI");
                self.stmts(then_branch);
                if let Some(e) = else_branch {
                    self.stmts(e);
                }
            }
            StmtKind::While { cond, body } => {
                self.cond(cond, "the condition of TANTQUE");
                self.stmts(body);
            }
            StmtKind::For {
                var,
                from,
                to,
                step,
                body,
            } => {
                match self.lookup(&var.text).cloned() {
                    Some((Sym::Var(v), _)) => {
                        let vi = self.out.var(v).clone();
                        if vi.ty != Type::Entier {
                            self.error(
                                var.span,
                                format!(
                                    "the loop variable `{}` must be an ENTIER, found {}",
                                    var.text, vi.ty
                                ),
                            );
                        }
                        self.out.names.insert(var.span, Resolution::Var(v));
                    }
                    _ if !var.text.is_empty() => self.error(
                        var.span,
                        format!("the loop variable `{}` is not declared", var.text),
                    ),
                    _ => {}
                }
                self.want(from, &Type::Entier, "the start of POUR");
                self.want(to, &Type::Entier, "the end of POUR");
                if let Some(st) = step {
                    self.want(st, &Type::Entier, "the step of POUR");
                    if const_int(st) == Some(0) {
                        self.error(st.span, "the step of POUR cannot be 0");
                    }
                }
                self.stmts(body);
            }
            StmtKind::Case { arms, otherwise } => {
                for a in arms {
                    self.cond(&a.cond, "a guard of CAS");
                    self.stmt(&a.stmt);
                }
                if let Some(o) = otherwise {
                    self.stmt(o);
                }
            }
            StmtKind::Pause(arms) => {
                for a in arms {
                    self.cond(&a.cond, "a guard of PAUSE");
                    self.stmt(&a.stmt);
                }
            }
            StmtKind::Block(b) | StmtKind::Cycle(b) => self.stmts(b),
            StmtKind::Cobegin(b) => self.stmts(b),
            StmtKind::Goto(l) => {
                if !l.text.is_empty() && self.label_known(&l.text).is_none() {
                    self.error(
                        l.span,
                        format!("the label `{}` is not defined in this unit", l.text),
                    );
                }
            }
            StmtKind::Return(v) => self.ret(s.span, v.as_ref()),
            StmtKind::Write { items, target } => {
                for it in items {
                    let t = self.expr(it);
                    if matches!(t, Type::Array(..) | Type::Fichier | Type::Void) {
                        self.error(it.span, format!("ECRIRE cannot print {t}"));
                    }
                }
                self.io_target(target, true);
            }
            StmtKind::Read { targets, source } => {
                for t in targets {
                    let ty = self.lvalue(t, "LIRE");
                    if matches!(ty, Type::Array(..) | Type::Fichier) {
                        self.error(t.span, format!("LIRE cannot read {ty}"));
                    }
                }
                self.io_target(source, false);
            }
            StmtKind::Rewind(f) => {
                self.file_name(f);
            }
            StmtKind::Lier { frame, to, by } => {
                self.frame_var(frame, "LIER");
                self.want(to, &Type::Repere, "the frame linked to");
                if !matches!(to.kind, ExprKind::Name(_) | ExprKind::Call { .. }) {
                    self.error(to.span, "LIER links two frames (REPERE)");
                }
                if let Some(b) = by {
                    self.want(b, &Type::Trsf, "the transform after PAR");
                }
            }
            StmtKind::Delier { frame, from } => {
                self.want(frame, &Type::Repere, "the frame of DELIER");
                if let Some(f) = from {
                    self.want(f, &Type::Repere, "the frame after DE");
                }
            }
            StmtKind::Manuel(r) => self.robot(r.as_ref()),
            StmtKind::Move(m) => self.motion(m),
            StmtKind::SetSpeed { robot, value, .. } => {
                self.robot(robot.as_deref());
                self.want_num(value, "the speed coefficient");
                if let Some(v) = const_real(value) {
                    if !(v > 0.0 && v <= 1.0) {
                        self.error(
                            value.span,
                            format!("the speed coefficient must be in (0, 1], found {v}"),
                        );
                    }
                }
            }
            StmtKind::Gripper {
                action,
                robot,
                opts,
                ..
            } => {
                self.robot(robot.as_deref());
                if let GripperAction::Spread { value, .. } = action {
                    self.want_num(value, "the opening");
                }
                self.opts(opts);
            }
            StmtKind::Actuate {
                tool,
                robot,
                params,
                opts,
                ..
            } => {
                if let Some(t) = tool {
                    self.want(t, &Type::Entier, "the tool number");
                }
                self.robot(robot.as_deref());
                for p in params {
                    self.want_num(p, "a tool parameter");
                }
                self.opts(opts);
            }
            StmtKind::StopRobot(n) => {
                if let Some(n) = n {
                    self.want(n, &Type::Entier, "the robot number");
                }
            }
            StmtKind::StopTool { tool, robot } => {
                if let Some(t) = tool {
                    self.want(t, &Type::Entier, "the tool number");
                }
                self.robot(robot.as_deref());
            }
            StmtKind::When { cond, body } => {
                self.cond(cond, "the condition of QUAND");
                self.stmt(body);
            }
            StmtKind::Enable(l) | StmtKind::Disable(l) => {
                let known = self
                    .frames
                    .last()
                    .and_then(|f| f.when_labels.get(&l.text))
                    .is_some();
                if !known && !l.text.is_empty() {
                    self.error(
                        l.span,
                        format!("`{}` is not the label of a QUAND in this unit", l.text),
                    );
                }
            }
            StmtKind::Send { value, to } => {
                if let Some(v) = value {
                    let t = self.expr(v);
                    if matches!(t, Type::Array(..) | Type::Fichier | Type::Chaine) {
                        self.error(v.span, format!("ENVOYER cannot send {t}"));
                    }
                }
                self.block_name(to);
            }
            StmtKind::Receive { target, from } => {
                if let Some(t) = target {
                    self.lvalue(t, "RECEVOIR");
                }
                self.block_name(from);
            }
            StmtKind::Achieve(_) => self.geo_refused(s.span),
            StmtKind::Empty | StmtKind::Error => {}
        }
    }

    fn geo_refused(&mut self, span: Span) {
        let d = Diagnostic::error(span, "this is LM-GEO, not plain LM")
            .with_note("translate the program with `lmgeo FILE.lmg -o FILE.lm`, then check or run the LM it writes");
        self.out.diagnostics.push(d);
    }

    fn block_name(&mut self, b: &Name) {
        let known = self
            .frames
            .last()
            .and_then(|f| f.blocks.get(&b.text))
            .is_some();
        if !known && !b.text.is_empty() {
            self.error(
                b.span,
                format!(
                    "`{}` is not the name of a CODEBUT block in this unit",
                    b.text
                ),
            );
        }
    }

    fn ret(&mut self, span: Span, v: Option<&Expr>) {
        let kind = self.cur_kind();
        match (kind, v) {
            (UnitKind::Fonction, None) => self.error(
                span,
                "a FONCTION returns a value: write `RETOUR expression;`",
            ),
            (UnitKind::Fonction, Some(e)) => {
                let want = self
                    .cur_unit
                    .and_then(|u| self.out.unit(u).sig.result.clone())
                    .unwrap_or(Type::Error);
                let t = self.expr(e);
                if !t.fits(&want) {
                    self.error(e.span, format!("this FONCTION returns {want}, found {t}"));
                }
            }
            (_, Some(e)) => {
                self.expr(e);
                let unit = unit_word(kind);
                self.error(
                    span,
                    format!("a {unit} returns no value: `RETOUR` takes no expression here"),
                );
            }
            (_, None) => {}
        }
    }

    fn io_target(&mut self, t: &IoTarget, writing: bool) {
        match t {
            IoTarget::Terminal => {}
            IoTarget::File(f) => {
                if f.text == "SIMUL" && self.lookup("SIMUL").is_none() {
                    if !writing {
                        self.error(f.span, "SIMUL takes commands: it can be written, not read");
                    }
                    self.out.names.insert(f.span, Resolution::Simul);
                } else {
                    self.file_name(f);
                }
            }
            IoTarget::Channels(chs) => {
                for c in chs {
                    self.want(c, &Type::Entier, "a channel number");
                }
            }
        }
    }

    fn file_name(&mut self, f: &Name) {
        match self.lookup(&f.text).cloned() {
            Some((Sym::Var(v), _)) => {
                let ty = self.out.var(v).ty.clone();
                if ty != Type::Fichier {
                    self.error(f.span, format!("`{}` is {ty}, not a FICHIER", f.text));
                }
                self.out.names.insert(f.span, Resolution::Var(v));
            }
            _ if !f.text.is_empty() => {
                self.error(f.span, format!("the file `{}` is not declared", f.text))
            }
            _ => {}
        }
    }

    fn robot(&mut self, r: Option<&RobotRef>) {
        if let Some(RobotRef {
            number: Some(n), ..
        }) = r
        {
            self.want(n, &Type::Entier, "the robot number");
            if let Some(k) = const_int(n) {
                if k < 1 {
                    self.error(n.span, format!("robots are numbered from 1, found {k}"));
                }
            }
        }
    }

    fn opts(&mut self, opts: &[MoveOpt]) {
        for o in opts {
            match &o.kind {
                MoveOptKind::Speed(e) => {
                    self.want_num(e, "the speed coefficient");
                    if let Some(v) = const_real(e) {
                        if !(v > 0.0 && v <= 1.0) {
                            self.error(
                                e.span,
                                format!("the speed coefficient must be in (0, 1], found {v}"),
                            );
                        }
                    }
                }
                MoveOptKind::Duration(e) => self.want_num(e, "the duration"),
                MoveOptKind::Frequency(e) => self.want_num(e, "the frequency"),
                MoveOptKind::Until(c) => self.cond(c, "the stop condition of JUSQUA"),
                MoveOptKind::NoWait => {}
                MoveOptKind::When { cond, body } => {
                    self.cond(cond, "the condition of QUAND");
                    self.stmt(body);
                }
            }
        }
    }

    fn mode(&mut self, m: &Option<ModeSpec>) {
        if let Some(ModeSpec {
            mode: MoveMode::Evitant { margin: Some(e) },
            ..
        }) = m
        {
            self.want_num(e, "the margin");
        }
    }

    fn motion(&mut self, m: &Move) {
        match &m.target {
            MoveTarget::Frame(f) => {
                let t = self.expr(f);
                if !matches!(t, Type::Repere | Type::Error) {
                    self.error(
                        f.span,
                        format!("DEPLACER moves a frame (REPERE), found {t}"),
                    );
                } else if let Some(ExprInfo {
                    res: Some(Resolution::Builtin(Builtin::Station)),
                    ..
                }) = self.out.expr(f)
                {
                    self.error(
                        f.span,
                        "STATION is the fixed reference frame: it cannot be moved",
                    );
                }
            }
            MoveTarget::Axes { goals, robot } => {
                for g in goals {
                    self.want(&g.joint, &Type::Entier, "the joint number");
                    if let Some(k) = const_int(&g.joint) {
                        if k < 1 {
                            self.error(
                                g.joint.span,
                                format!("joints are numbered from 1, found {k}"),
                            );
                        }
                    }
                    self.want_num(&g.value, "the joint value");
                }
                self.robot(robot.as_ref());
            }
        }
        match &m.path {
            MovePath::To { goal, mode } => {
                self.want(goal, &Type::Trsf, "the destination");
                self.mode(mode);
            }
            MovePath::By { delta, mode } => {
                self.want(delta, &Type::Trsf, "the relative displacement");
                self.mode(mode);
            }
            MovePath::Via { points, goal, mode } => {
                for p in points {
                    self.want(&p.point, &Type::Trsf, "a via point");
                    self.mode(&p.mode);
                    self.opts(&p.opts);
                }
                self.want(goal, &Type::Trsf, "the destination");
                self.mode(mode);
            }
            MovePath::Circle { arc, p1, p2, .. } => {
                if let Some(a) = arc {
                    self.want_num(a, "the arc angle");
                }
                self.want(p1, &Type::Trsf, "the first point of the circle");
                self.want(p2, &Type::Trsf, "the second point of the circle");
            }
            MovePath::Achieve(_) => self.geo_refused(m.span),
            MovePath::Table(TableSource::File(f)) => self.file_name(f),
            MovePath::Table(TableSource::Path(..)) | MovePath::Axes | MovePath::Error => {}
        }
        self.opts(&m.opts);
    }

    /// The frame moved by LIER: a REPERE variable (not a state frame).
    fn frame_var(&mut self, e: &Expr, what: &str) {
        let t = self.expr(e);
        if !matches!(t, Type::Repere | Type::Error) {
            self.error(e.span, format!("{what} links a frame (REPERE), found {t}"));
        }
    }

    fn assign(&mut self, target: &Expr, value: &Expr) {
        let tt = self.lvalue(target, "an assignment");
        let vt = self.expr(value);
        if matches!(tt, Type::Array(..)) {
            self.error(
                target.span,
                "a whole array cannot be assigned; assign its elements",
            );
        } else if tt == Type::Fichier {
            self.error(target.span, "a FICHIER cannot be assigned");
        } else if !vt.fits(&tt) {
            let hint = if tt == Type::Entier && vt == Type::Reel {
                " (use ENT(x) to truncate)"
            } else {
                ""
            };
            self.error(value.span, format!("cannot assign {vt} to {tt}{hint}"));
        }
    }

    /// A designator that may be assigned; returns its type.
    fn lvalue(&mut self, e: &Expr, what: &str) -> Type {
        let (name, args) = match &e.kind {
            ExprKind::Name(n) => (n, None),
            ExprKind::Call { name, args } => (&**name, Some(args)),
            ExprKind::Error => return Type::Error,
            _ => {
                self.expr(e);
                self.error(e.span, format!("{what} needs a variable here"));
                return Type::Error;
            }
        };
        match self.lookup(&name.text).cloned() {
            Some((Sym::Var(v), _)) => {
                let t = self.expr(e);
                let vi = self.out.var(v);
                if let VarKind::Param(ParamMode::Etat) = vi.kind {
                    self.error(
                        e.span,
                        format!("`{}` is an ETAT parameter: it is read-only", name.text),
                    );
                }
                t
            }
            Some((Sym::Unit(_) | Sym::Ext(_), _)) => {
                self.error(
                    name.span,
                    format!("`{}` is a procedure or function, not a variable", name.text),
                );
                Type::Error
            }
            None => {
                if let Some(b) = Builtin::lookup(&name.text) {
                    if b.is_state() {
                        let msg = if matches!(b, Builtin::Robot | Builtin::Station) {
                            format!(
                                "`{}` is a state frame: it cannot be assigned; move it with DEPLACER",
                                name.text
                            )
                        } else {
                            format!("`{}` is a state variable: it is read-only", name.text)
                        };
                        self.error(name.span, msg);
                    } else {
                        self.error(
                            name.span,
                            format!("`{}` is a built-in function, not a variable", name.text),
                        );
                    }
                    return Type::Error;
                }
                if Constant::lookup(&name.text).is_some() || self.channel(&name.text).is_some() {
                    self.error(
                        name.span,
                        format!(
                            "`{}` is a predeclared constant: it cannot be assigned",
                            name.text
                        ),
                    );
                    return Type::Error;
                }
                if let Some(args) = args {
                    for a in args {
                        self.expr(a);
                    }
                }
                self.error(name.span, format!("`{}` is not declared", name.text));
                Type::Error
            }
        }
    }

    /// A visible name close to `name` (a slip of one or two letters, or
    /// `_` for `-` forgotten), for "did you mean".
    fn suggest(&self, name: &str) -> Option<String> {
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

    fn channel(&self, name: &str) -> Option<i64> {
        self.opts
            .channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, k)| *k)
    }

    fn call_stmt(&mut self, name: &Name, args: &[Expr]) {
        let found = match self.lookup(&name.text).cloned() {
            Some((Sym::Unit(u), _)) => Some((self.out.unit(u).sig.clone(), Callee::Unit(u))),
            Some((Sym::Ext(sig), _)) => Some((sig, Callee::Ext(name.text.clone()))),
            other => {
                self.call_stmt_unresolved(name, args, other.is_some());
                None
            }
        };
        if let Some((sig, callee)) = found {
            if sig.kind == UnitKind::Fonction {
                self.error(
                    name.span,
                    format!(
                        "`{}` is a FONCTION: use its value in an expression",
                        name.text
                    ),
                );
            }
            self.out.names.insert(name.span, Resolution::Call(callee));
            self.args(name, &sig, args);
        }
    }

    /// A called name that is a variable (`is_var`) or is not declared.
    fn call_stmt_unresolved(&mut self, name: &Name, args: &[Expr], is_var: bool) {
        if is_var {
            self.error(
                name.span,
                format!("`{}` is a variable, not a procedure", name.text),
            );
            return;
        }
        for a in args {
            self.expr(a);
        }
        let note = match self.top_units.get(&name.text) {
            Some(u) => format!(
                "a unit `{}` is compiled beside this one: declare it with `EXT {} {}(…);`",
                name.text,
                unit_word(self.out.unit(*u).kind),
                name.text
            ),
            None => format!(
                "declare it with `EXT PROCEDURE {}(…);` if it is compiled elsewhere",
                name.text
            ),
        };
        let d = Diagnostic::error(
            name.span,
            format!("the procedure `{}` is not declared", name.text),
        )
        .with_note(note);
        self.out.diagnostics.push(d);
    }

    /// Arguments against a signature: count, types and modes.
    fn args(&mut self, name: &Name, sig: &Signature, args: &[Expr]) {
        if args.len() != sig.params.len() {
            self.error(
                name.span,
                format!(
                    "`{}` takes {} argument{}, given {}",
                    name.text,
                    sig.params.len(),
                    if sig.params.len() == 1 { "" } else { "s" },
                    args.len()
                ),
            );
        }
        for (i, (a, (mode, want))) in args.iter().zip(&sig.params).enumerate() {
            let n = i + 1;
            let is_array = matches!(want, Type::Array(..));
            if is_array || *mode == ParamMode::Adr {
                // By address: a variable of exactly the parameter's type.
                let t = if matches!(a.kind, ExprKind::Name(_) | ExprKind::Call { .. }) {
                    self.lvalue_or_state(a)
                } else {
                    self.expr(a);
                    self.error(
                        a.span,
                        format!("argument {n} is passed by address (ADR): it must be a variable"),
                    );
                    continue;
                };
                let ok = match (want, &t) {
                    (_, Type::Error) => true,
                    (Type::Array(b, Dims::Open), Type::Array(b2, _)) => b == b2,
                    (Type::Array(b, d), Type::Array(b2, d2)) => b == b2 && d == d2,
                    (w, t) => w == t,
                };
                if !ok {
                    self.error(
                        a.span,
                        format!("argument {n} must be a variable of type {want}, found {t}"),
                    );
                }
            } else if *mode == ParamMode::Etat {
                let t = self.expr(a);
                let is_state_or_var = matches!(
                    self.out.expr(a).and_then(|i| i.res.clone()),
                    Some(Resolution::Builtin(b)) if b.is_state()
                ) || matches!(
                    self.out.expr(a).and_then(|i| i.res.clone()),
                    Some(Resolution::Var(_) | Resolution::Element(_))
                );
                if !is_state_or_var {
                    self.error(a.span, format!("argument {n} is an ETAT parameter: pass a state variable or a variable"));
                }
                if !t.fits(want) {
                    self.error(a.span, format!("argument {n} must be {want}, found {t}"));
                }
            } else {
                let t = self.expr(a);
                if !t.fits(want) {
                    self.error(a.span, format!("argument {n} must be {want}, found {t}"));
                }
            }
        }
    }

    fn lvalue_or_state(&mut self, a: &Expr) -> Type {
        let name = match &a.kind {
            ExprKind::Name(n) => n,
            ExprKind::Call { name, .. } => &**name,
            _ => return self.expr(a),
        };
        if self.lookup(&name.text).is_none()
            && Builtin::lookup(&name.text).is_some_and(Builtin::is_state)
        {
            let t = self.expr(a);
            self.error(
                a.span,
                "a state variable cannot be passed by address (ADR); pass it ETAT or VAL",
            );
            return t;
        }
        self.lvalue(a, "an ADR argument")
    }

    // ----- expressions ---------------------------------------------------

    fn record(&mut self, e: &Expr, ty: Type, res: Option<Resolution>) -> Type {
        let (file, id) = (e.span.file.0 as usize, e.id.0 as usize);
        if let Some(slot) = self.out.exprs.get_mut(file).and_then(|f| f.get_mut(id)) {
            *slot = Some(ExprInfo {
                ty: ty.clone(),
                res,
            });
            return ty;
        }
        // An included file's expressions: its table grows here.
        if self.out.exprs.len() <= file {
            self.out.exprs.resize_with(file + 1, Vec::new);
        }
        let per_file = &mut self.out.exprs[file];
        if per_file.len() <= id {
            per_file.resize_with(id + 1, || None);
        }
        per_file[id] = Some(ExprInfo {
            ty: ty.clone(),
            res,
        });
        ty
    }

    fn expr(&mut self, e: &Expr) -> Type {
        match &e.kind {
            ExprKind::Int(_) => self.record(e, Type::Entier, None),
            ExprKind::Real(_) => self.record(e, Type::Reel, None),
            ExprKind::Bool(_) => self.record(e, Type::Booleen, None),
            ExprKind::Str(_) => self.record(e, Type::Chaine, None),
            ExprKind::Error => self.record(e, Type::Error, None),
            ExprKind::Unary { op, operand } => {
                let t = self.expr(operand);
                match types::unary(*op, &t) {
                    Ok(r) => self.record(e, r, None),
                    Err(m) => {
                        self.error(e.span, m);
                        self.record(e, Type::Error, None)
                    }
                }
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let l = self.expr(lhs);
                let r = self.expr(rhs);
                match types::binary(*op, &l, &r) {
                    Ok(t) => self.record(e, t, None),
                    Err(m) => {
                        self.error(e.span, m);
                        self.record(e, Type::Error, None)
                    }
                }
            }
            ExprKind::Name(n) => self.name_expr(e, n),
            ExprKind::Call { name, args } => self.call_expr(e, name, args),
        }
    }

    fn name_expr(&mut self, e: &Expr, n: &Name) -> Type {
        match self.lookup(&n.text).cloned() {
            Some((Sym::Var(v), _)) => {
                let t = self.out.var(v).ty.clone();
                self.record(e, t, Some(Resolution::Var(v)))
            }
            Some((Sym::Unit(u), _)) => {
                let sig = self.out.unit(u).sig.clone();
                self.fn_value(e, n, &sig, Callee::Unit(u), &[])
            }
            Some((Sym::Ext(sig), _)) => self.fn_value(e, n, &sig, Callee::Ext(n.text.clone()), &[]),
            None => {
                if let Some(c) = Constant::lookup(&n.text) {
                    return self.record(e, c.ty(), Some(Resolution::Constant(c)));
                }
                if let Some(k) = self.channel(&n.text) {
                    return self.record(e, Type::Entier, Some(Resolution::Channel(k)));
                }
                if let Some(b) = Builtin::lookup(&n.text) {
                    if b.callable_bare() {
                        let t = b.check(&[]).unwrap_or(Type::Error);
                        return self.record(e, t, Some(Resolution::Builtin(b)));
                    }
                    self.error(
                        n.span,
                        format!(
                            "`{}` is a function: it needs its arguments in parentheses",
                            n.text
                        ),
                    );
                    return self.record(e, Type::Error, None);
                }
                if !n.text.is_empty() {
                    let mut d = Diagnostic::error(n.span, format!("`{}` is not declared", n.text));
                    if let Some(s) = self.suggest(&n.text) {
                        d = d.with_note(format!("did you mean `{s}`?"));
                    }
                    self.out.diagnostics.push(d);
                }
                self.record(e, Type::Error, None)
            }
        }
    }

    fn fn_value(
        &mut self,
        e: &Expr,
        n: &Name,
        sig: &Signature,
        callee: Callee,
        args: &[Expr],
    ) -> Type {
        if sig.kind != UnitKind::Fonction {
            self.error(
                n.span,
                format!("`{}` is a PROCEDURE: it has no value", n.text),
            );
            for a in args {
                self.expr(a);
            }
            return self.record(e, Type::Error, None);
        }
        self.args(n, sig, args);
        let t = sig.result.clone().unwrap_or(Type::Error);
        self.record(e, t, Some(Resolution::Call(callee)))
    }

    fn call_expr(&mut self, e: &Expr, name: &Name, args: &[Expr]) -> Type {
        match self.lookup(&name.text).cloned() {
            Some((Sym::Var(v), _)) => {
                let vt = self.out.var(v).ty.clone();
                let Type::Array(base, dims) = vt else {
                    self.error(
                        name.span,
                        format!("`{}` is {vt}, not an array or a function", name.text),
                    );
                    for a in args {
                        self.expr(a);
                    }
                    return self.record(e, Type::Error, None);
                };
                if let Dims::Fixed(d) = &dims {
                    if d.len() != args.len() {
                        self.error(
                            e.span,
                            format!(
                                "`{}` has {} dimension{}, given {} ind{}",
                                name.text,
                                d.len(),
                                if d.len() == 1 { "" } else { "s" },
                                args.len(),
                                if args.len() == 1 { "ex" } else { "ices" }
                            ),
                        );
                    }
                    for (a, bound) in args.iter().zip(d) {
                        if let Some(k) = const_int(a) {
                            if k < 1 || k > *bound {
                                self.error(
                                    a.span,
                                    format!(
                                        "index {k} is out of the bounds 1..{bound} of `{}`",
                                        name.text
                                    ),
                                );
                            }
                        }
                    }
                }
                for a in args {
                    self.want(a, &Type::Entier, "an index");
                }
                self.record(e, Type::of_base(base), Some(Resolution::Element(v)))
            }
            Some((Sym::Unit(u), _)) => {
                let sig = self.out.unit(u).sig.clone();
                self.fn_value(e, name, &sig, Callee::Unit(u), args)
            }
            Some((Sym::Ext(sig), _)) => {
                self.fn_value(e, name, &sig, Callee::Ext(name.text.clone()), args)
            }
            None => {
                let types: Vec<Type> = args.iter().map(|a| self.expr(a)).collect();
                if let Some(b) = Builtin::lookup(&name.text) {
                    return match b.check(&types) {
                        Ok(t) => self.record(e, t, Some(Resolution::Builtin(b))),
                        Err(m) => {
                            self.error(e.span, format!("`{}` {m}", name.text));
                            self.record(e, Type::Error, Some(Resolution::Builtin(b)))
                        }
                    };
                }
                if !name.text.is_empty() {
                    self.error(
                        name.span,
                        format!("the function or array `{}` is not declared", name.text),
                    );
                }
                self.record(e, Type::Error, None)
            }
        }
    }
}

/// The file a tree was parsed from (the span of its first item).
fn first_file_id(f: &File) -> Option<crate::diagnostic::FileId> {
    f.items.first().map(|it| match it {
        Item::Unit(u) => u.span.file,
        Item::Fragment(fr) => fr.span.file,
    })
}

fn d_span(d: &Decl) -> Span {
    match d {
        Decl::Var { span, .. }
        | Decl::File { span, .. }
        | Decl::ExtUnit { span, .. }
        | Decl::ExtVar { span, .. } => *span,
    }
}

fn sig_mismatch(ext: &Signature, def: &Signature) -> Option<String> {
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

/// The value of a constant integer expression (literals, + - * /, unary -).
pub fn const_int(e: &Expr) -> Option<i64> {
    match &e.kind {
        ExprKind::Int(v) => Some(*v),
        ExprKind::Unary {
            op: UnOp::Neg,
            operand,
        } => const_int(operand)?.checked_neg(),
        ExprKind::Binary { op, lhs, rhs } => {
            let (a, b) = (const_int(lhs)?, const_int(rhs)?);
            match op {
                BinOp::Add => a.checked_add(b),
                BinOp::Sub => a.checked_sub(b),
                BinOp::Mul => a.checked_mul(b),
                BinOp::Div if b != 0 => a.checked_div(b),
                _ => None,
            }
        }
        _ => None,
    }
}

/// The value of a numeric literal (possibly negated).
fn const_real(e: &Expr) -> Option<f64> {
    match &e.kind {
        ExprKind::Int(v) => Some(*v as f64),
        ExprKind::Real(v) => Some(*v),
        ExprKind::Unary {
            op: UnOp::Neg,
            operand,
        } => const_real(operand).map(|v| -v),
        _ => None,
    }
}
