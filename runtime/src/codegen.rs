//! The code generator: checked syntax trees to LM-E object files.
//!
//! One pass over each unit's statements, as the thesis' compiler: forward
//! branches name a fresh entry of the branch table that is filled in when
//! the target is reached. Types and resolutions come from the checker's
//! side tables; nothing is re-derived here. Every statement starts a line
//! table entry, so runtime errors find their source line and column.

mod emitter;
mod expr;
mod guard;
mod stmt;

use crate::check::{self, Checked, Dims, Signature, UnitId, VarId, VarKind};
use crate::diagnostic::{Diagnostic, FileId, SourceMap, Span};
use crate::lme::object::{self as obj, area, ObjectFile, ParamSig, Type, UnitKind};
use crate::syntax::ast;
use emitter::Emitter;
use std::collections::HashMap;

// The checker refuses arrays by the executive's own limit.
const _: () = assert!(check::MAX_ARRAY_CELLS == crate::lme::codec::MAX_CELLS);

/// Where a variable lives, as the unit being compiled sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Storage {
    /// a scalar local (or VAL parameter) of an area
    Local(usize, u32),
    /// an entry of the unit's global table
    Global(u32),
    /// an ADR or FICHIER parameter: a reference slot
    Ref(u32),
    /// an ETAT parameter
    State(u32),
}

/// A variable's LM-E view: its storage, its element type, whether it is an
/// array.
#[derive(Clone, Copy, Debug)]
struct VarSlot {
    storage: Storage,
    ty: Type,
    array: bool,
}

/// The LM-E type of a checker type (arrays give their element type).
fn lme_type(t: &check::Type) -> Option<(Type, bool)> {
    use check::Type as C;
    Some(match t {
        C::Entier => (Type::Int, false),
        C::Reel => (Type::Real, false),
        C::Booleen => (Type::Bool, false),
        C::Vecteur => (Type::Vec, false),
        C::Trsf => (Type::Trsf, false),
        C::Repere => (Type::Frame, false),
        C::Fichier => (Type::File, false),
        C::Array(b, _) => (lme_type(&check::Type::of_base(*b))?.0, true),
        _ => return None,
    })
}

fn sig_of(s: &Signature) -> Option<(UnitKind, Vec<ParamSig>)> {
    let kind = match s.kind {
        ast::UnitKind::Programme => UnitKind::Program,
        ast::UnitKind::Procedure => UnitKind::Procedure,
        ast::UnitKind::Fonction => UnitKind::Function(lme_type(s.result.as_ref()?)?.0),
    };
    let mut params = Vec::new();
    for (m, t) in &s.params {
        let (ty, array) = lme_type(t)?;
        params.push(ParamSig {
            mode: match m {
                ast::ParamMode::Val => obj::ParamMode::Val,
                ast::ParamMode::Adr => obj::ParamMode::Adr,
                ast::ParamMode::Etat => obj::ParamMode::Etat,
            },
            array,
            ty,
        });
    }
    Some((kind, params))
}

fn file_decl(v: &check::VarInfo) -> obj::FileDecl {
    let (dir, path) = v.file.clone().unwrap_or((None, None));
    obj::FileDecl {
        name: v.name.clone(),
        dir: match dir {
            None => obj::FileDir::Any,
            Some(ast::FileDir::Entree) => obj::FileDir::Input,
            Some(ast::FileDir::Sortie) => obj::FileDir::Output,
        },
        path: path.unwrap_or_else(|| v.name.to_lowercase()),
    }
}

/// A construct the checks accepted without the facts code generation
/// needs (its type, its declaration, a parsed form). Code generation runs
/// only on a program the checks passed without error, and every such
/// construct is either refused by them (LM-GEO statements, ETAT arguments
/// that are not state variables, wrong built-in arguments) or never built
/// by the parser (a joint motion with a path); reaching this is a bug of
/// lm, and the message says so and what to do, in the user's words.
fn unresolved(span: Span, what: &str) -> Diagnostic {
    Diagnostic::error(
        span,
        format!("lm cannot compile {what} although `lm check` accepts it"),
    )
    .with_note("this is a bug of lm: please report it with this program")
}

/// Compiles every unit of `file` (the tree of root `file_id`) into one
/// object file named after `source_name`. The compilation must have been
/// checked without errors.
pub fn compile_file(
    checked: &Checked,
    sources: &SourceMap,
    file: &ast::File,
    source_name: &str,
) -> Result<ObjectFile, Diagnostic> {
    let mut units = Vec::new();
    for item in &file.items {
        match item {
            ast::Item::Unit(u) => compile_tree(checked, sources, u.span.file, u, &mut units)?,
            ast::Item::Fragment(f) => {
                return Err(Diagnostic::error(
                    f.span,
                    "a fragment of statements cannot be compiled",
                ))
            }
        }
    }
    Ok(ObjectFile {
        source: source_name.to_string(),
        units,
    })
}

fn nested_units<'a>(items: &'a [ast::DeclItem], out: &mut Vec<&'a ast::Unit>) {
    for d in items {
        match d {
            ast::DeclItem::Unit(u) => out.push(u),
            ast::DeclItem::Include(i) => nested_units(&i.items, out),
            ast::DeclItem::Geo(_) => {}
            ast::DeclItem::Decl(_) => {}
        }
    }
}

fn compile_tree(
    checked: &Checked,
    sources: &SourceMap,
    root: FileId,
    u: &ast::Unit,
    out: &mut Vec<obj::Unit>,
) -> Result<(), Diagnostic> {
    let id = *checked
        .unit_at
        .get(&u.name.span)
        .ok_or_else(|| unresolved(u.name.span, "this unit"))?;
    let mut unit = UnitCompiler::new(checked, sources, id, u)?.compile(u)?;
    // A unit brought by INCLURE names its own file, so its lines are found.
    if u.span.file != root {
        unit.source = sources.get(u.span.file).name.clone();
    }
    out.push(unit);
    let mut nested = Vec::new();
    nested_units(&u.decls, &mut nested);
    for n in nested {
        compile_tree(checked, sources, root, n, out)?;
    }
    Ok(())
}

/// The state of compiling one unit.
struct UnitCompiler<'a> {
    checked: &'a Checked,
    sources: &'a SourceMap,
    id: UnitId,
    em: Emitter,
    vars: HashMap<VarId, VarSlot>,
    globals: HashMap<VarId, u32>,
    calls: HashMap<String, u32>,
    labels: HashMap<String, u32>,
    /// while a QUAND's guard is compiled: the reads it froze, by span, with
    /// the type and hidden local of their copy (`codegen/guard.rs`)
    frozen: HashMap<crate::diagnostic::Span, (Type, u32)>,
    /// the PROGRAMME's own variables are globals
    is_program: bool,
}

impl<'a> UnitCompiler<'a> {
    fn new(
        checked: &'a Checked,
        sources: &'a SourceMap,
        id: UnitId,
        u: &ast::Unit,
    ) -> Result<UnitCompiler<'a>, Diagnostic> {
        let info = checked.unit(id);
        let (kind, params) =
            sig_of(&info.sig).ok_or_else(|| unresolved(u.name.span, "this unit's signature"))?;
        let mut unit = obj::Unit::new(info.name.clone(), kind);
        unit.params = params;
        unit.english = info.lang == crate::syntax::token::Lang::En;
        let mut c = UnitCompiler {
            checked,
            sources,
            id,
            em: Emitter::new(unit),
            vars: HashMap::new(),
            globals: HashMap::new(),
            calls: HashMap::new(),
            labels: HashMap::new(),
            frozen: HashMap::new(),
            is_program: kind == UnitKind::Program,
        };
        c.layout(u)?;
        Ok(c)
    }

    fn new_local(&mut self, ar: usize, name: &str) -> u32 {
        let n = self.em.unit.locals[ar];
        self.em.unit.locals[ar] += 1;
        if !name.is_empty() {
            self.em.unit.names.push(obj::LocalName {
                area: ar as u8,
                index: n,
                name: name.to_string(),
            });
        }
        n
    }

    /// Gives every parameter and local its slot: VAL scalars first in their
    /// areas, references, arrays and state parameters in declaration order
    /// (the machine fills parameters in the same order).
    fn layout(&mut self, u: &ast::Unit) -> Result<(), Diagnostic> {
        let info = self.checked.unit(self.id).clone();
        for (&v, sig) in info.params.iter().zip(self.em.unit.params.clone()) {
            let vi = self.checked.var(v);
            let storage = if sig.array {
                Storage::Local(area::ARRAY, self.new_local(area::ARRAY, &vi.name))
            } else if sig.ty == Type::File || sig.mode == obj::ParamMode::Adr {
                Storage::Ref(self.new_local(area::REF, &vi.name))
            } else if sig.mode == obj::ParamMode::Etat {
                Storage::State(self.new_local(area::STATE, &vi.name))
            } else {
                Storage::Local(area::of(sig.ty), self.new_local(area::of(sig.ty), &vi.name))
            };
            self.vars.insert(
                v,
                VarSlot {
                    storage,
                    ty: sig.ty,
                    array: sig.array,
                },
            );
        }
        for &v in &info.locals {
            let vi = self.checked.var(v).clone();
            let (ty, array) =
                lme_type(&vi.ty).ok_or_else(|| unresolved(vi.span, "this variable's type"))?;
            let dims: Vec<u32> = match &vi.ty {
                check::Type::Array(_, Dims::Fixed(d)) => {
                    let mut out = Vec::new();
                    for &x in d {
                        out.push(u32::try_from(x).ok().filter(|&x| x >= 1).ok_or_else(|| {
                            let why = if x < 1 {
                                "must be at least 1".to_string()
                            } else {
                                format!(
                                    "exceeds the {} memory cells an array may hold",
                                    check::MAX_ARRAY_CELLS
                                )
                            };
                            Diagnostic::error(vi.span, format!("array bound {x} {why}"))
                        })?);
                    }
                    out
                }
                _ => Vec::new(),
            };
            if self.is_program && vi.kind == VarKind::Global {
                self.em.unit.defs.push(obj::GlobalDef {
                    name: vi.name.clone(),
                    ty,
                    dims,
                    file: (ty == Type::File).then(|| file_decl(&vi)),
                    slot: 0,
                    base: 0,
                });
                continue;
            }
            let storage = if array {
                self.em.unit.arrays.push(obj::ArrayDecl { ty, dims });
                Storage::Local(area::ARRAY, self.new_local(area::ARRAY, &vi.name))
            } else if ty == Type::File {
                self.em.unit.files.push(file_decl(&vi));
                Storage::Local(area::FILE, self.new_local(area::FILE, &vi.name))
            } else {
                Storage::Local(area::of(ty), self.new_local(area::of(ty), &vi.name))
            };
            self.vars.insert(v, VarSlot { storage, ty, array });
        }
        let cells: u64 = self.em.unit.locals.iter().map(|&n| n as u64).sum::<u64>()
            + self
                .em
                .unit
                .arrays
                .iter()
                .map(|a| a.dims.iter().map(|&d| d as u64).product::<u64>())
                .sum::<u64>();
        if cells > crate::lme::codec::MAX_CELLS {
            return Err(Diagnostic::error(
                u.name.span,
                format!(
                    "the variables of {} need {cells} memory cells; the executive allows {}",
                    u.name.text,
                    crate::lme::codec::MAX_CELLS
                ),
            ));
        }
        Ok(())
    }

    /// The slot of a variable, entering PROGRAMME globals and EXT globals
    /// in the unit's global table on first use.
    fn slot(&mut self, v: VarId, span: Span) -> Result<VarSlot, Diagnostic> {
        if let Some(s) = self.vars.get(&v) {
            return Ok(*s);
        }
        let vi = self.checked.var(v);
        if !matches!(vi.kind, VarKind::Global | VarKind::ExtGlobal) {
            return Err(unresolved(span, &format!("the variable {}", vi.name)));
        }
        let (ty, array) =
            lme_type(&vi.ty).ok_or_else(|| unresolved(span, "this variable's type"))?;
        let k = match self.globals.get(&v) {
            Some(&k) => k,
            None => {
                let k = self.em.unit.globals.len() as u32;
                self.em.unit.globals.push(obj::GlobalRef {
                    name: vi.name.clone(),
                    ty,
                    array,
                    ext: vi.kind == VarKind::ExtGlobal,
                });
                self.globals.insert(v, k);
                k
            }
        };
        Ok(VarSlot {
            storage: Storage::Global(k),
            ty,
            array,
        })
    }

    fn call_index(
        &mut self,
        callee: &check::Callee,
        span: Span,
    ) -> Result<(u32, UnitKind), Diagnostic> {
        let (name, sig) = match callee {
            check::Callee::Unit(u) => {
                let info = self.checked.unit(*u);
                (info.name.clone(), info.sig.clone())
            }
            check::Callee::Ext(name) => {
                let mut found = None;
                let mut cur = Some(self.id);
                while let Some(u) = cur {
                    let info = self.checked.unit(u);
                    if let Some((_, s, _)) = info.ext_units.iter().find(|(n, _, _)| n == name) {
                        found = Some(s.clone());
                        break;
                    }
                    cur = info.parent;
                }
                (
                    name.clone(),
                    found.ok_or_else(|| unresolved(span, &format!("the call of {name}")))?,
                )
            }
        };
        let (kind, params) =
            sig_of(&sig).ok_or_else(|| unresolved(span, "this call's signature"))?;
        if let Some(&k) = self.calls.get(&name) {
            return Ok((k, kind));
        }
        let k = self.em.unit.calls.len() as u32;
        let line = self.sources.locate(span).1;
        self.em.unit.calls.push(obj::CallRef {
            name: name.clone(),
            kind,
            params,
            line,
        });
        self.calls.insert(name, k);
        Ok((k, kind))
    }

    /// Starts a line-table entry at statement `span`.
    fn mark(&mut self, span: Span) {
        let (_, line, col) = self.sources.locate(span);
        self.em.mark(line, col);
    }

    fn compile(mut self, u: &ast::Unit) -> Result<obj::Unit, Diagnostic> {
        self.mark(u.span);
        for s in &u.body {
            self.stmt(s)?;
        }
        self.mark(u.end);
        let end = match self.em.unit.kind {
            UnitKind::Program => crate::lme::Opcode::Halt,
            UnitKind::Procedure => crate::lme::Opcode::Ret,
            UnitKind::Function(_) => crate::lme::Opcode::NoReturn,
        };
        self.em.op(end, 0);
        if let Some((name, _)) = self
            .labels
            .iter()
            .find(|(_, &b)| self.em.unit.branches[b as usize] == u32::MAX)
        {
            return Err(Diagnostic::error(
                u.span,
                format!("label {name} is never defined"),
            ));
        }
        Ok(self.em.finish())
    }
}

/// Compiles the root files of a checked compilation, one object file each,
/// named as `sources` names them. The caller (the front end's
/// `Compilation::checked` and `root_files`) hands the pieces over, so that
/// codegen depends on the checker's tables and the trees, not on how the
/// front end gathered them.
pub fn compile_all(
    checked: &Checked,
    sources: &SourceMap,
    roots: &[(FileId, &ast::File)],
) -> Result<Vec<ObjectFile>, Diagnostic> {
    roots
        .iter()
        .map(|&(root, file)| compile_file(checked, sources, file, &sources.get(root).name))
        .collect()
}
