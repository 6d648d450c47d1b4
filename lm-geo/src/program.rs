//! An LM-GEO program's geometric part: its objects (with their models),
//! assemblies and situations, resolved against the model base and solved.
//!
//! Everything is read from the tree the LM front end built; diagnostics
//! point at the LM-GEO source, or at the `.geo` file for a model's errors.

use crate::model::{self, Model};
use crate::solve::{self, Constraint, Entity, Freedom, Mismatch, Relation, Solution, SolveError};
use lm::cell::{CellFile, ObjectSection};
use lm::check::builtins::Constant;
use lm::diagnostic::{Diagnostic, SourceMap, Span};
use lm::math::{Iso3, Real, Vec3};
use lm::syntax::ast::{self, DeclItem, EntityRef, GeoDecl, RelationKind};
use std::path::{Path, PathBuf};

/// Where models and cells are looked for.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// `--models DIR`, searched after the program's own directory.
    pub models_dir: Option<PathBuf>,
    /// The cell file that `CELLULE "x"` objects come from (default: `cell.toml`
    /// next to the program).
    pub cell: Option<PathBuf>,
    pub solve: solve::SolveOptions,
}

/// How an object's frame is given.
#[derive(Clone, Debug, PartialEq)]
pub enum Binding {
    World,
    /// `LIE A ROBOT n [PAR t]`: robot number (1 by default) and the source
    /// text of t.
    Linked {
        robot: i64,
        by: Option<String>,
    },
    /// `CELLULE "x"`: the cell object's pose `[x,y,z,psi,theta,phi]`.
    Cell {
        object: String,
        pose: [Real; 6],
    },
}

/// An object of the program: OBJET(index).
#[derive(Clone, Debug)]
pub struct Object {
    /// Canonical name.
    pub name: String,
    /// As written first.
    pub spelling: String,
    pub span: Span,
    pub index: usize,
    pub binding: Binding,
    pub model: Option<Model>,
}

/// `ASSEMBLAGE name = base + part SELON situation`.
#[derive(Clone, Debug)]
pub struct Assembly {
    pub name: String,
    pub base: String,
    pub part: String,
    pub using: String,
    pub span: Span,
}

/// A solved situation: SITUATION(index).
#[derive(Clone, Debug)]
pub struct Situation {
    pub name: String,
    pub spelling: String,
    pub span: Span,
    pub index: usize,
    /// Object names (canonical): the placed one and the reference.
    pub placed: String,
    pub reference: String,
    /// Each relation's source text.
    pub relations: Vec<String>,
    pub solution: Option<Solution>,
}

/// The geometric part of one program.
#[derive(Clone, Debug, Default)]
pub struct Geometry {
    pub objects: Vec<Object>,
    pub assemblies: Vec<Assembly>,
    pub situations: Vec<Situation>,
    /// Spans of every geometric declaration (rewritten away).
    pub decl_spans: Vec<Span>,
    object_at: NameMap<usize>,
    situation_at: NameMap<usize>,
}

/// A map keyed by canonical names.
///
/// Code generation looks up every identifier token of the program among
/// the object names: FNV, not SipHash.
pub type NameMap<V> = lm::hash::FnvMap<String, V>;

impl Geometry {
    pub fn object(&self, name: &str) -> Option<&Object> {
        self.object_at.get(name).map(|&i| &self.objects[i])
    }

    /// The OBJET index a name stands for (an assembly stands for its base).
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        if let Some(o) = self.object(name) {
            return Some(o.index);
        }
        let a = self.assemblies.iter().find(|a| a.name == name)?;
        self.frame_index(&a.base)
    }

    pub fn situation(&self, name: &str) -> Option<&Situation> {
        self.situation_at.get(name).map(|&i| &self.situations[i])
    }
}

fn text_of(src: &str, span: Span) -> &str {
    src.get(span.range()).unwrap_or("")
}

/// A number as a person reads it: at most 6 decimals, no trailing zeros.
pub fn fmt_num(x: Real) -> String {
    let s = format!("{:.6}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

pub fn fmt_vec(v: &Vec3) -> String {
    format!("({}, {}, {})", fmt_num(v.x), fmt_num(v.y), fmt_num(v.z))
}

/// Evaluate a constant distance expression [mm].
fn constant(e: &ast::Expr) -> Option<Real> {
    use ast::ExprKind as K;
    match &e.kind {
        K::Int(i) => Some(*i as Real),
        K::Real(r) => Some(*r),
        // PI and the unit constants (MM, CM, DG, …): the checker's table.
        K::Name(n) => Constant::lookup(&n.text).and_then(Constant::real_value),
        K::Unary {
            op: ast::UnOp::Neg,
            operand,
        } => constant(operand).map(|v| -v),
        K::Binary { op, lhs, rhs } => {
            let (a, b) = (constant(lhs)?, constant(rhs)?);
            match op {
                ast::BinOp::Add => Some(a + b),
                ast::BinOp::Sub => Some(a - b),
                ast::BinOp::Mul => Some(a * b),
                ast::BinOp::Div if b != 0.0 => Some(a / b),
                _ => None,
            }
        }
        _ => None,
    }
}

/// The LM-GEO declarations of a tree with the unit that holds them.
pub struct Found<'a> {
    pub decls: Vec<&'a GeoDecl>,
    /// Spans of other units that hold some too (an error).
    pub strays: Vec<Span>,
}

fn geo_of(decls: &[DeclItem]) -> Vec<&GeoDecl> {
    decls
        .iter()
        .filter_map(|d| match d {
            DeclItem::Geo(g) => Some(g),
            _ => None,
        })
        .collect()
}

fn walk_units<'a>(decls: &'a [DeclItem], out: &mut Vec<Vec<&'a GeoDecl>>) {
    for d in decls {
        if let DeclItem::Unit(u) = d {
            out.push(geo_of(&u.decls));
            walk_units(&u.decls, out);
        }
    }
}

pub fn find_decls(file: &ast::File) -> Found<'_> {
    let mut groups: Vec<Vec<&GeoDecl>> = Vec::new();
    for item in &file.items {
        match item {
            ast::Item::Unit(u) => {
                groups.push(geo_of(&u.decls));
                walk_units(&u.decls, &mut groups);
            }
            ast::Item::Fragment(f) => {
                groups.push(geo_of(&f.decls));
                walk_units(&f.decls, &mut groups);
            }
        }
    }
    let mut nonempty = groups.into_iter().filter(|g| !g.is_empty());
    let decls = nonempty.next().unwrap_or_default();
    let strays = nonempty.flat_map(|g| g.into_iter().map(geo_span)).collect();
    Found { decls, strays }
}

pub fn geo_span(g: &GeoDecl) -> Span {
    match g {
        GeoDecl::Object { span, .. }
        | GeoDecl::Situation { span, .. }
        | GeoDecl::Assembly { span, .. } => *span,
    }
}

/// Reads model and cell files; a test may serve them from memory.
pub trait ModelSource {
    /// The text and path of model `spelling` (as written, then lower case).
    fn model(&mut self, spelling: &str) -> Option<(PathBuf, String)>;
    /// The text and path of the cell file.
    fn cell(&mut self) -> Result<(PathBuf, String), String>;
}

/// Models next to the program (`<dir>/<name>.geo`, `<dir>/models/<name>.geo`),
/// then in `--models DIR`.
pub struct FsModels {
    pub program_dir: PathBuf,
    pub models_dir: Option<PathBuf>,
    pub cell: Option<PathBuf>,
}

impl ModelSource for FsModels {
    fn model(&mut self, spelling: &str) -> Option<(PathBuf, String)> {
        let mut dirs = vec![self.program_dir.clone(), self.program_dir.join("models")];
        dirs.extend(self.models_dir.iter().cloned());
        for d in &dirs {
            for n in [spelling.to_string(), spelling.to_lowercase()] {
                let p = d.join(format!("{n}.geo"));
                if let Ok(t) = std::fs::read_to_string(&p) {
                    return Some((p, t));
                }
            }
        }
        None
    }

    fn cell(&mut self) -> Result<(PathBuf, String), String> {
        let p = self
            .cell
            .clone()
            .unwrap_or_else(|| self.program_dir.join("cell.toml"));
        std::fs::read_to_string(&p)
            .map(|t| (p.clone(), t))
            .map_err(|e| format!("cannot read the cell {}: {e}", p.display()))
    }
}

struct Builder<'a> {
    src: &'a str,
    sources: &'a mut SourceMap,
    models: &'a mut dyn ModelSource,
    opts: &'a Options,
    diags: Vec<Diagnostic>,
    geo: Geometry,
    cell: Option<Result<Vec<ObjectSection>, String>>,
    /// Situations being solved, by index (an assembly's situation is
    /// solved on demand): a cycle through assemblies is an error, not a hang.
    solving: Vec<usize>,
}

/// Collect, resolve and solve the geometric declarations of `file`
/// (source text `src`).
pub fn build(
    file: &ast::File,
    src: &str,
    sources: &mut SourceMap,
    models: &mut dyn ModelSource,
    opts: &Options,
) -> (Geometry, Vec<Diagnostic>) {
    let found = find_decls(file);
    let mut b = Builder {
        src,
        sources,
        models,
        opts,
        diags: Vec::new(),
        geo: Geometry::default(),
        cell: None,
        solving: Vec::new(),
    };
    for s in &found.strays {
        b.diags.push(Diagnostic::error(
            *s,
            "LM-GEO declarations must all stand in one unit (the one that uses them)",
        ));
    }
    let decls = b.declare(&found.decls);
    for i in 0..decls.len() {
        b.solve_index(i, &decls);
    }
    (b.geo, b.diags)
}

/// The declaration of each situation, by index in [`Geometry::situations`].
type SituationDecls<'d> = [&'d GeoDecl];

impl Builder<'_> {
    /// Declare the objects, assemblies and situations; returns the
    /// declaration of each situation kept, in order.
    fn declare<'d>(&mut self, decls: &[&'d GeoDecl]) -> Vec<&'d GeoDecl> {
        // Most declarations of a large program are situations.
        let mut situations = Vec::with_capacity(decls.len());
        self.geo.situations.reserve(decls.len());
        self.geo.situation_at.reserve(decls.len());
        self.geo.decl_spans.reserve(decls.len());
        for &g in decls {
            self.geo.decl_spans.push(geo_span(g));
            match g {
                GeoDecl::Object {
                    name, linked, cell, ..
                } => {
                    if let Some(o) = self.geo.object(&name.text) {
                        let first = o.span;
                        self.diags.push(
                            Diagnostic::error(
                                name.span,
                                format!("object `{}` is declared twice", name.text),
                            )
                            .with_label(first, "first declared here"),
                        );
                        continue;
                    }
                    let binding = if let Some(l) = linked {
                        let robot = match &l.robot.number {
                            None => 1,
                            Some(e) => match constant(e) {
                                Some(v) if v.fract() == 0.0 && v >= 1.0 => v as i64,
                                _ => {
                                    self.diags.push(Diagnostic::error(
                                        e.span,
                                        "the robot's number must be a constant integer",
                                    ));
                                    1
                                }
                            },
                        };
                        Binding::Linked {
                            robot,
                            by: l.by.as_ref().map(|e| text_of(self.src, e.span).to_string()),
                        }
                    } else if let Some((c, span)) = cell {
                        match self.cell_pose(c) {
                            Ok(pose) => Binding::Cell {
                                object: c.clone(),
                                pose,
                            },
                            Err(e) => {
                                self.diags.push(Diagnostic::error(*span, e));
                                Binding::World
                            }
                        }
                    } else {
                        Binding::World
                    };
                    self.add_object(name, binding);
                }
                GeoDecl::Assembly {
                    name,
                    parts,
                    using,
                    span,
                } => {
                    if parts.len() != 2 {
                        self.diags.push(Diagnostic::error(
                            *span,
                            format!(
                                "an assembly joins two parts by one situation; `{}` names {}",
                                name.text,
                                parts.len()
                            ),
                        ));
                        continue;
                    }
                    for p in parts {
                        self.ensure_object(p);
                    }
                    self.geo.assemblies.push(Assembly {
                        name: name.text.clone(),
                        base: parts[0].text.clone(),
                        part: parts[1].text.clone(),
                        using: using.text.clone(),
                        span: *span,
                    });
                }
                GeoDecl::Situation {
                    name,
                    relations,
                    span,
                } => {
                    if self.geo.situation(&name.text).is_some() {
                        self.diags.push(Diagnostic::error(
                            name.span,
                            format!("situation `{}` is declared twice", name.text),
                        ));
                        continue;
                    }
                    let idx = self.geo.situations.len() + 1;
                    self.geo.situation_at.insert(name.text.clone(), idx - 1);
                    situations.push(g);
                    self.geo.situations.push(Situation {
                        name: name.text.clone(),
                        spelling: text_of(self.src, name.span).to_string(),
                        span: *span,
                        index: idx,
                        placed: String::new(),
                        reference: String::new(),
                        relations: relations
                            .iter()
                            .map(|r| {
                                text_of(self.src, r.span)
                                    .trim_end_matches(';')
                                    .trim()
                                    .to_string()
                            })
                            .collect(),
                        solution: None,
                    });
                    // Objects named only in relations are world objects.
                    for r in relations {
                        for e in [&r.placed, &r.reference] {
                            if let Some(outer) = e.path.last().filter(|_| e.path.len() >= 2) {
                                if self.geo.assemblies.iter().all(|a| a.name != outer.text) {
                                    self.ensure_object(outer);
                                }
                            }
                        }
                    }
                }
            }
        }
        situations
    }

    fn ensure_object(&mut self, name: &ast::Name) {
        if self.geo.object(&name.text).is_none()
            && self.geo.assemblies.iter().all(|a| a.name != name.text)
        {
            self.add_object(name, Binding::World);
        }
    }

    fn add_object(&mut self, name: &ast::Name, binding: Binding) {
        let spelling = text_of(self.src, name.span).to_string();
        let model = self.load_model(&spelling, name);
        let index = self.geo.objects.len() + 1;
        self.geo.object_at.insert(name.text.clone(), index - 1);
        self.geo.objects.push(Object {
            name: name.text.clone(),
            spelling,
            span: name.span,
            index,
            binding,
            model,
        });
    }

    fn load_model(&mut self, spelling: &str, name: &ast::Name) -> Option<Model> {
        let Some((path, text)) = self.models.model(spelling) else {
            self.diags.push(Diagnostic::error(
                name.span,
                format!(
                    "no model for `{spelling}`: looked for {}.geo next to the program{}",
                    spelling.to_lowercase(),
                    self.opts
                        .models_dir
                        .as_ref()
                        .map(|d| format!(" and in {}", d.display()))
                        .unwrap_or_default()
                ),
            ));
            return None;
        };
        let id = self
            .sources
            .add(path.to_string_lossy().into_owned(), text.clone());
        match model::parse(&text, id, &path) {
            Ok(m) => {
                if m.name != name.text {
                    self.diags.push(Diagnostic::error(
                        name.span,
                        format!(
                            "the model file {} describes `{}`, not `{}`",
                            path.display(),
                            m.name,
                            name.text
                        ),
                    ));
                }
                Some(m)
            }
            Err(ds) => {
                self.diags.extend(ds);
                None
            }
        }
    }

    fn cell_pose(&mut self, object: &str) -> Result<[Real; 6], String> {
        if self.cell.is_none() {
            let loaded = self.models.cell().and_then(|(path, text)| {
                // The cell as `lm run` reads it (lm::cell's schema).
                CellFile::parse(&text, &path)
                    .map(|c| c.objects)
                    .map_err(|e| format!("the cell does not read: {e}"))
            });
            self.cell = Some(loaded);
        }
        match self.cell.as_ref() {
            Some(Ok(objs)) => objs
                .iter()
                .find(|o| o.name == object)
                .map(|o| o.pose)
                .ok_or_else(|| format!("the cell has no object named \"{object}\"")),
            Some(Err(e)) => Err(e.clone()),
            None => Err("no cell".into()),
        }
    }

    /// The entity `path` names, in the frame of its outermost object.
    fn resolve<'r>(
        &mut self,
        r: &'r EntityRef,
        decls: &SituationDecls,
    ) -> Option<(&'r str, Entity)> {
        let path = &r.path;
        if path.len() < 2 {
            return None;
        }
        let outer = path[path.len() - 1].text.as_str();
        let mut frame = Iso3::identity();
        let mut obj = outer;
        let hit: String;
        // Inner objects, from the outside in.
        for inner in path[1..path.len() - 1].iter().rev() {
            let Some(a) = self.geo.assemblies.iter().find(|a| a.name == obj).cloned() else {
                self.diags.push(Diagnostic::error(
                    inner.span,
                    format!(
                        "`{obj}` is not an assembly: `{}` cannot be one of its parts",
                        inner.text
                    ),
                ));
                return None;
            };
            let t = self.part_in_assembly(&a, &inner.text, inner.span, decls)?;
            frame *= t;
            obj = &inner.text;
        }
        let ename = &path[0];
        if let Some(a) = self.geo.assemblies.iter().find(|a| a.name == obj).cloned() {
            // `e DE bloc`: the one part that has e.
            let mut hits = Vec::new();
            for part in [&a.base, &a.part] {
                if let Some(m) = self.geo.object(part).and_then(|o| o.model.as_ref()) {
                    if m.entity(&ename.text).is_some() {
                        hits.push(part.clone());
                    }
                }
            }
            if hits.len() != 1 {
                self.diags.push(Diagnostic::error(
                    ename.span,
                    if hits.is_empty() {
                        format!("no part of `{obj}` has an entity `{}`", ename.text)
                    } else {
                        format!(
                            "both parts of `{obj}` have an entity `{}`: write `{} DE part DE {obj}`",
                            ename.text, ename.text
                        )
                    },
                ));
                return None;
            }
            let t = self.part_in_assembly(&a, &hits[0], ename.span, decls)?;
            frame *= t;
            hit = hits.swap_remove(0);
            obj = &hit;
        }
        let o = self.geo.object(obj)?;
        let m = o.model.as_ref()?;
        let Some(e) = m.entity(&ename.text) else {
            let known: Vec<&str> = m.entities.iter().map(|e| e.name.as_str()).collect();
            self.diags.push(Diagnostic::error(
                ename.span,
                format!(
                    "the model of `{}` has no entity `{}` (it has {})",
                    o.spelling,
                    ename.text,
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ),
            ));
            return None;
        };
        Some((outer, e.entity.transformed(&frame)))
    }

    /// The frame of `part` in assembly `a`'s frame.
    fn part_in_assembly(
        &mut self,
        a: &Assembly,
        part: &str,
        span: Span,
        decls: &SituationDecls,
    ) -> Option<Iso3> {
        if part == a.base {
            return Some(Iso3::identity());
        }
        if part != a.part {
            self.diags.push(Diagnostic::error(
                span,
                format!("`{part}` is not a part of the assembly `{}`", a.name),
            ));
            return None;
        }
        let i = *self.geo.situation_at.get(&a.using)?;
        let t = self.solve_index(i, decls)?;
        let sit = &self.geo.situations[i];
        if sit.placed == a.part && sit.reference == a.base {
            Some(t)
        } else if sit.placed == a.base && sit.reference == a.part {
            Some(t.inverse())
        } else {
            self.diags.push(Diagnostic::error(
                a.span,
                format!(
                    "`{}` does not relate `{}` and `{}`",
                    a.using, a.base, a.part
                ),
            ));
            None
        }
    }

    /// Solve situation `i` (once) and give its transform.
    fn solve_index(&mut self, i: usize, decls: &SituationDecls) -> Option<Iso3> {
        let sit = &self.geo.situations[i];
        if let Some(s) = &sit.solution {
            return Some(s.placed_in_reference);
        }
        if self.solving.contains(&i) {
            let span = sit.span;
            let msg = format!(
                "situation `{}` depends on itself through an assembly",
                sit.name
            );
            self.diags.push(Diagnostic::error(span, msg));
            return None;
        }
        let GeoDecl::Situation {
            name: sname,
            relations,
            ..
        } = *decls.get(i)?
        else {
            return None;
        };
        self.solving.push(i);
        let result = self.solve_situation(sname, relations, decls);
        self.solving.pop();
        let (placed, reference, sol) = result?;
        let t = sol.placed_in_reference;
        let sit = &mut self.geo.situations[i];
        sit.placed = placed;
        sit.reference = reference;
        sit.solution = Some(sol);
        Some(t)
    }

    fn solve_situation(
        &mut self,
        sname: &ast::Name,
        relations: &[ast::Relation],
        decls: &SituationDecls,
    ) -> Option<(String, String, Solution)> {
        if relations.is_empty() {
            self.diags.push(Diagnostic::error(
                sname.span,
                format!("situation `{}` has no relation", sname.text),
            ));
            return None;
        }
        let mut constraints = Vec::new();
        let mut placed_obj: Option<(&str, Span)> = None;
        let mut ref_obj: Option<(&str, Span)> = None;
        let mut ok = true;
        for r in relations {
            let p = self.resolve(&r.placed, decls);
            let q = self.resolve(&r.reference, decls);
            let (Some((po, pe)), Some((qo, qe))) = (p, q) else {
                ok = false;
                continue;
            };
            for (slot, obj, span, side) in [
                (&mut placed_obj, po, r.placed.span, "placed"),
                (&mut ref_obj, qo, r.reference.span, "reference"),
            ] {
                match slot {
                    None => *slot = Some((obj, span)),
                    Some((o, first)) if *o != obj => {
                        self.diags.push(
                            Diagnostic::error(
                                span,
                                format!(
                                    "a situation relates two objects: the {side} one is `{o}` here, `{obj}` there"
                                ),
                            )
                            .with_label(*first, "first here"),
                        );
                        ok = false;
                    }
                    _ => {}
                }
            }
            let d = match &r.distance {
                None => None,
                Some(e) => match constant(e) {
                    Some(v) => Some(v),
                    None => {
                        self.diags.push(Diagnostic::error(
                            e.span,
                            "the distance must be a constant [mm]",
                        ));
                        ok = false;
                        continue;
                    }
                },
            };
            let rel = match (r.kind, d, pe.kind()) {
                (RelationKind::Contre, Some(d), _) => Relation::Against(d),
                (RelationKind::ParalleleA, Some(d), _) => Relation::ParallelPlanes(d),
                (RelationKind::ParalleleA, None, solve::EntityKind::Line) => {
                    Relation::ParallelLines
                }
                (RelationKind::AligneAvec, None, _) => Relation::Aligned,
                (RelationKind::Sur, None, _) => Relation::On,
                (RelationKind::Contre | RelationKind::ParalleleA, None, _) => {
                    self.diags.push(Diagnostic::error(
                        r.span,
                        "between planes the relation takes a distance [mm], e.g. `EST-CONTRE(0)`",
                    ));
                    ok = false;
                    continue;
                }
                (_, Some(_), _) => {
                    self.diags.push(Diagnostic::error(
                        r.distance.as_ref().map(|e| e.span).unwrap_or(r.span),
                        "only the plane relations EST-CONTRE and EST-PARALLELE-A take a distance",
                    ));
                    ok = false;
                    continue;
                }
            };
            let c = Constraint {
                relation: rel,
                placed: pe,
                reference: qe,
            };
            if let Err(SolveError::WrongKinds {
                placed,
                reference,
                expected,
                ..
            }) = solve::check_kinds(&[c])
            {
                self.diags.push(Diagnostic::error(
                    r.span,
                    format!(
                        "this relation needs two {expected}, but `{}` is {placed} and `{}` is {reference}",
                        r.placed.path[0].text, r.reference.path[0].text
                    ),
                ));
                ok = false;
                continue;
            }
            constraints.push(c);
        }
        let ((po, _), (qo, qspan)) = (placed_obj?, ref_obj?);
        if po == qo {
            self.diags.push(Diagnostic::error(
                qspan,
                format!("a situation relates two different objects; both sides are `{po}`"),
            ));
            return None;
        }
        if !ok {
            return None;
        }
        let symmetry = self
            .geo
            .object(po)
            .and_then(|o| o.model.as_ref())
            .and_then(|m| m.symmetry);
        match solve::solve(&constraints, symmetry, &self.opts.solve) {
            Ok(sol) => {
                for red in &sol.redundant {
                    let r = &relations[red.relation];
                    let mut d = Diagnostic::warning(
                        r.span,
                        redundancy_message(&sname.text, red.relation, &red.implied_by),
                    );
                    for i in &red.implied_by {
                        d = d.with_label(relations[*i].span, format!("relation {}", i + 1));
                    }
                    self.diags.push(d);
                }
                Some((po.to_string(), qo.to_string(), sol))
            }
            Err(e) => {
                self.report(sname, relations, po, e);
                None
            }
        }
    }

    fn report(
        &mut self,
        sname: &ast::Name,
        relations: &[ast::Relation],
        placed: &str,
        e: SolveError,
    ) {
        let d = match e {
            SolveError::WrongKinds { relation, .. } => {
                Diagnostic::error(relations[relation].span, e.to_string())
            }
            SolveError::Underconstrained { freedoms } => {
                let parts: Vec<String> = freedoms.iter().map(describe_freedom).collect();
                let n: u32 = freedoms.iter().map(Freedom::dof).sum();
                Diagnostic::error(
                    sname.span,
                    format!(
                        "{} is not explicit enough: the placed object {} can still {} ({} free DOF)",
                        sname.text,
                        placed,
                        parts.join(", and "),
                        n
                    ),
                )
            }
            SolveError::Incompatible {
                relations: rs,
                mismatch,
            } => {
                let nums: Vec<String> = rs.iter().map(|i| (i + 1).to_string()).collect();
                let ent = |i: usize, side: usize| -> String {
                    let r = &relations[i];
                    let e = if side == 0 { &r.placed } else { &r.reference };
                    text_of(self.src, e.path[0].span).to_string()
                };
                let names = |side: usize| -> Vec<String> {
                    let mut v: Vec<String> = Vec::new();
                    for &i in &rs {
                        let e = ent(i, side);
                        if !v.contains(&e) {
                            v.push(e);
                        }
                    }
                    v
                };
                let list = |side: usize| join_and(&names(side));
                let single = |side: usize| names(side).len() == 1;
                let why = match mismatch {
                    Mismatch::PlaneGap {
                        reference,
                        required,
                    } if single(1) => format!(
                        "{} require the plane {} at two places {} mm apart",
                        list(0),
                        list(1),
                        fmt_num((reference - required).abs())
                    ),
                    Mismatch::PlaneGap {
                        reference,
                        required,
                    } => format!(
                        "planes {} are {} mm apart but {} require {} mm",
                        list(1),
                        fmt_num(reference),
                        list(0),
                        fmt_num(required)
                    ),
                    Mismatch::Distance {
                        reference,
                        required,
                    } if single(0) => format!(
                        "{} are {} mm apart but {} must lie on each (off by {} mm)",
                        list(1),
                        fmt_num(reference),
                        list(0),
                        fmt_num((reference - required).abs())
                    ),
                    Mismatch::Angle {
                        reference,
                        required,
                    } => format!(
                        "{} make an angle of {} rad but {} make {} rad (off by {} rad)",
                        list(1),
                        fmt_num(reference),
                        list(0),
                        fmt_num(required),
                        fmt_num((reference - required).abs())
                    ),
                    Mismatch::Distance {
                        reference,
                        required,
                    } => format!(
                        "{} are {} mm apart but {} are {} mm apart",
                        list(1),
                        fmt_num(reference),
                        list(0),
                        fmt_num(required)
                    ),
                    Mismatch::Direction(a) => {
                        format!("their directions disagree by {} rad", fmt_num(a))
                    }
                    Mismatch::Offset(mm) => format!("they disagree by {} mm", fmt_num(mm)),
                };
                let mut d = Diagnostic::error(
                    relations[*rs.last().unwrap_or(&0)].span,
                    format!(
                        "{} of {} are incompatible: {why}",
                        plural("relation", &nums),
                        sname.text
                    ),
                );
                for &i in &rs {
                    d = d.with_label(relations[i].span, format!("relation {}", i + 1));
                }
                d
            }
        };
        self.diags.push(d);
    }
}

/// "relation 3 of `S` is redundant: it removes no DOF that relation 2 does
/// not already remove" (relations 0-based in, 1-based out), written in one
/// buffer: a program may have thousands of these.
fn redundancy_message(situation: &str, relation: usize, implied_by: &[usize]) -> String {
    use std::fmt::Write;
    let mut m = String::with_capacity(96 + situation.len());
    // Writing into a String cannot fail: the results are ignored.
    let _ = write!(
        m,
        "relation {} of `{situation}` is redundant: it removes no DOF that relation",
        relation + 1
    );
    if implied_by.len() != 1 {
        m.push('s');
    }
    for (k, i) in implied_by.iter().enumerate() {
        let sep = match k {
            0 => " ",
            _ if k + 1 == implied_by.len() => " and ",
            _ => ", ",
        };
        let _ = write!(m, "{sep}{}", i + 1);
    }
    m.push_str(if implied_by.len() == 1 {
        " does not already remove"
    } else {
        " do not already remove"
    });
    m
}

fn join_and(v: &[String]) -> String {
    match v.len() {
        0 => String::new(),
        1 => v[0].clone(),
        n => format!("{} and {}", v[..n - 1].join(", "), v[n - 1]),
    }
}

fn plural(word: &str, nums: &[String]) -> String {
    if nums.len() == 1 {
        format!("{word} {}", nums[0])
    } else {
        format!("{word}s {}", join_and(nums))
    }
}

/// "turn about the axis through (0, 0, 40) along (0, 0, 1)".
pub fn describe_freedom(f: &Freedom) -> String {
    match f {
        Freedom::Rotation { point, axis, pitch } => {
            let mut s = format!(
                "turn about the axis through {} along {}",
                fmt_vec(point),
                fmt_vec(axis)
            );
            if *pitch != 0.0 {
                s.push_str(&format!(" (a screw of {} mm/rad)", fmt_num(*pitch)));
            }
            s
        }
        Freedom::RotationAboutPoint { point } => {
            format!("turn about any axis through {}", fmt_vec(point))
        }
        Freedom::Translation { direction } => format!("slide along {}", fmt_vec(direction)),
    }
}

/// The program directory of a path (for [`FsModels`]).
pub fn dir_of(path: &Path) -> PathBuf {
    path.parent().map(Path::to_path_buf).unwrap_or_default()
}
