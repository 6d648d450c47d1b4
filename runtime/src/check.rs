//! The checker: scopes, types, declarations, labels, parameter modes,
//! RETOUR rules and EXT headers (lm.md §3–8, §11).
//!
//! It never fails: it returns what it resolved (the [`Checked`] side
//! tables, keyed by expression) and every diagnostic. Code generation reads
//! the side tables; it never re-derives a type or a resolution.

pub mod builtins;
mod calls;
mod declarations;
mod expressions;
mod ext;
mod flow;
mod labels;
pub mod lookup;
mod messages;
mod motion;
mod scope;
mod statements;
pub mod types;

use crate::diagnostic::{Diagnostic, Span};
use crate::syntax::ast::*;
use crate::syntax::token::Lang;
use builtins::{Builtin, Constant};
use declarations::unit_word;
pub use expressions::const_int;
use expressions::const_real;
use std::collections::HashMap;
pub use types::{Dims, Type};

/// Most elements one array may hold: the memory cells the executive gives a
/// unit's activation or the global memory (LM-E's `MAX_CELLS`, which code
/// generation asserts equal). The checker refuses a bigger array at its
/// declaration, so that `lm check` and `lm compile` refuse the same sizes.
pub const MAX_ARRAY_CELLS: u64 = 1 << 22;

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
    /// The name of every expression that is a name or a call, by the name's
    /// span: what `lm lsp` hovers and follows. Filled only when
    /// [`CheckOptions::index_names`] asks (compilers do not pay for it).
    pub uses: HashMap<Span, ExprInfo>,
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
    /// Keep [`Checked::uses`] (the language server's hover and definition).
    pub index_names: bool,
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
        when_stmt: None,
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
    /// labels defined inside a QUAND's statement: the span of that QUAND
    /// (the innermost); a jump may not cross a QUAND's statement
    in_when: FastMap<String, Span>,
    /// the ENVOYER / RECEVOIR of the unit's CODEBUTs
    messages: messages::Messages,
}

struct Checker<'o> {
    out: Checked,
    opts: &'o CheckOptions,
    frames: Vec<Frame>,
    top_units: HashMap<String, UnitId>,
    cur_unit: Option<UnitId>,
    /// the QUAND whose statement is being checked (innermost): RETOUR and
    /// jumps out of it are refused (check/labels.rs)
    when_stmt: Option<Span>,
}

impl Checker<'_> {
    fn error(&mut self, span: Span, msg: impl Into<String>) {
        self.out.diagnostics.push(Diagnostic::error(span, msg));
    }
}

/// The file a tree was parsed from (the span of its first item).
pub(super) fn first_file_id(f: &File) -> Option<crate::diagnostic::FileId> {
    f.items.first().map(|it| match it {
        Item::Unit(u) => u.span.file,
        Item::Fragment(fr) => fr.span.file,
    })
}
