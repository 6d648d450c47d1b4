//! The model base: `.geo` files (lm-geo.md §1), an object's frame and its
//! named planes, lines and points, some taken from groups of its OBJ mesh.
//!
//! The grammar is small and read with the LM lexer (same words, numbers,
//! `CO … ;` comments and positions), in French or English:
//! `OBJET n; MAILLAGE "m.obj"; PLAN p POINT (x,y,z) NORMALE (x,y,z);
//! PLAN p FACE "g"; LIGNE l POINT (…) DIRECTION (…); LIGNE l ARETE "a";
//! POINT q (x,y,z); SYMETRIE AXE l; FINOBJET;`

pub mod mesh;

use crate::solve::{Axis, Entity};
use lm::diagnostic::{Diagnostic, FileId, Span};
use lm::math::Vec3;
use lm::syntax::lexer;
use lm::syntax::token::{Sym, Token, TokenKind};
use std::path::{Path, PathBuf};

/// One named entity of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedEntity {
    /// Canonical (upper case, `-` as `_`).
    pub name: String,
    pub entity: Entity,
    pub span: Span,
}

/// An object's model: entities in the object's frame [mm].
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub name: String,
    pub mesh: Option<PathBuf>,
    pub entities: Vec<NamedEntity>,
    /// The line named by `SYMETRIE AXE`, as an axis.
    pub symmetry: Option<Axis>,
}

impl Model {
    pub fn entity(&self, name: &str) -> Option<&NamedEntity> {
        self.entities.iter().find(|e| e.name == name)
    }
}

struct Reader<'a> {
    toks: &'a [Token],
    pos: usize,
    diags: Vec<Diagnostic>,
}

fn is(t: &Token, words: &[&str]) -> bool {
    matches!(t.kind, TokenKind::Ident | TokenKind::Kw(_)) && words.contains(&t.text.as_str())
}

impl Reader<'_> {
    fn peek(&self) -> &Token {
        &self.toks[self.pos.min(self.toks.len() - 1)]
    }

    fn bump(&mut self) -> Token {
        let t = self.peek().clone();
        if self.pos < self.toks.len() - 1 {
            self.pos += 1;
        }
        t
    }

    fn at(&self, words: &[&str]) -> bool {
        is(self.peek(), words)
    }

    fn eat(&mut self, words: &[&str]) -> bool {
        if self.at(words) {
            self.bump();
            true
        } else {
            false
        }
    }

    fn fail(&mut self, what: &str) -> Option<()> {
        let t = self.peek();
        let found = match t.kind {
            TokenKind::Eof => "the end of the file".to_string(),
            _ => format!("`{}`", t.spelling()),
        };
        let d = Diagnostic::error(t.span, format!("expected {what}, found {found}"));
        self.diags.push(d);
        None
    }

    fn expect(&mut self, words: &[&str], what: &str) -> Option<()> {
        if self.eat(words) {
            Some(())
        } else {
            self.fail(what)
        }
    }

    fn sym(&mut self, s: Sym) -> Option<()> {
        if self.peek().is_sym(s) {
            self.bump();
            Some(())
        } else {
            self.fail(&format!("`{}`", s.text()))
        }
    }

    fn name(&mut self, what: &str) -> Option<(String, Span)> {
        let t = self.peek().clone();
        if matches!(t.kind, TokenKind::Ident | TokenKind::Kw(_)) {
            self.bump();
            Some((t.text, t.span))
        } else {
            self.fail(what).map(|_| (String::new(), t.span))
        }
    }

    fn string(&mut self, what: &str) -> Option<(String, Span)> {
        let t = self.peek().clone();
        if t.kind == TokenKind::Str {
            self.bump();
            Some((t.text, t.span))
        } else {
            self.fail(what).map(|_| (String::new(), t.span))
        }
    }

    fn number(&mut self) -> Option<f64> {
        let mut sign = 1.0;
        if self.peek().is_sym(Sym::Minus) {
            self.bump();
            sign = -1.0;
        } else if self.peek().is_sym(Sym::Plus) {
            self.bump();
        }
        let t = self.peek().clone();
        if matches!(t.kind, TokenKind::Int | TokenKind::Real) {
            if let Ok(v) = t.text.parse::<f64>() {
                self.bump();
                return Some(sign * v);
            }
        }
        self.fail("a number [mm]").and(None)
    }

    fn vector(&mut self) -> Option<(Vec3, Span)> {
        let start = self.peek().span;
        self.sym(Sym::LParen)?;
        let x = self.number()?;
        self.sym(Sym::Comma)?;
        let y = self.number()?;
        self.sym(Sym::Comma)?;
        let z = self.number()?;
        let end = self.peek().span;
        self.sym(Sym::RParen)?;
        Some((Vec3::new(x, y, z), start.to(end)))
    }

    fn unit(&mut self, what: &str) -> Option<Vec3> {
        let (v, span) = self.vector()?;
        let n = v.norm();
        if n < 1e-12 || !n.is_finite() {
            self.diags.push(Diagnostic::error(
                span,
                format!("the {what} is not a direction: it is zero"),
            ));
            return None;
        }
        Some(v / n)
    }

    fn skip_to_semi(&mut self) {
        while !self.peek().is_sym(Sym::Semi) && self.peek().kind != TokenKind::Eof {
            self.bump();
        }
        self.bump();
    }
}

const OBJET: &[&str] = &["OBJET", "OBJECT"];
const FINOBJET: &[&str] = &["FINOBJET", "ENDOBJECT"];
const MAILLAGE: &[&str] = &["MAILLAGE", "MESH"];
const PLAN: &[&str] = &["PLAN", "PLANE"];
const LIGNE: &[&str] = &["LIGNE", "LINE"];
const POINT: &[&str] = &["POINT"];
const NORMALE: &[&str] = &["NORMALE", "NORMAL"];
const DIRECTION: &[&str] = &["DIRECTION"];
const FACE: &[&str] = &["FACE"];
const ARETE: &[&str] = &["ARETE", "EDGE"];
const SYMETRIE: &[&str] = &["SYMETRIE", "SYMMETRY"];
const AXE: &[&str] = &["AXE", "AXIS"];

/// Read a model from its text. `path` is where it came from (meshes are
/// found relative to it). Diagnostics point into `file`.
pub fn parse(text: &str, file: FileId, path: &Path) -> Result<Model, Vec<Diagnostic>> {
    let lexed = lexer::lex(text, file);
    if !lexed.diagnostics.is_empty() {
        return Err(lexed.diagnostics);
    }
    let mut r = Reader {
        toks: &lexed.tokens,
        pos: 0,
        diags: Vec::new(),
    };
    let model = read_model(&mut r, path);
    match model {
        Some(m) if r.diags.is_empty() => Ok(m),
        _ => Err(r.diags),
    }
}

fn read_model(r: &mut Reader, path: &Path) -> Option<Model> {
    r.expect(OBJET, "`OBJET` and the object's name")?;
    let (name, _) = r.name("the object's name")?;
    r.sym(Sym::Semi)?;
    let mut model = Model {
        name,
        mesh: None,
        entities: Vec::new(),
        symmetry: None,
    };
    let mut mesh: Option<(mesh::Mesh, Span)> = None;
    let mut symmetry: Option<(String, Span)> = None;
    let dir = path.parent().unwrap_or(Path::new(""));
    loop {
        let start = r.peek().span;
        if r.eat(FINOBJET) {
            r.sym(Sym::Semi)?;
            break;
        }
        if r.peek().kind == TokenKind::Eof {
            r.fail("`FINOBJET` to close the model")?;
        }
        let before = r.diags.len();
        let item: Option<()> = (|| {
            if r.eat(MAILLAGE) {
                let (file, span) = r.string("the mesh file as a string")?;
                let full = dir.join(&file);
                match mesh::Mesh::load(&full) {
                    Ok(m) => mesh = Some((m, span)),
                    Err(e) => {
                        r.diags.push(Diagnostic::error(span, e.to_string()));
                        return None;
                    }
                }
                model.mesh = Some(full);
            } else if r.eat(PLAN) {
                let (n, span) = r.name("the plane's name")?;
                let entity = if r.eat(POINT) {
                    let (point, _) = r.vector()?;
                    r.expect(NORMALE, "`NORMALE` and the plane's normal")?;
                    let normal = r.unit("normal")?;
                    Entity::Plane { point, normal }
                } else if r.eat(FACE) {
                    let (g, gspan) = r.string("the mesh group as a string")?;
                    let Some((m, _)) = &mesh else {
                        r.diags.push(Diagnostic::error(
                            gspan,
                            "`FACE` needs the model's `MAILLAGE` (an OBJ mesh) first",
                        ));
                        return None;
                    };
                    match m.plane(&g) {
                        Ok(e) => e,
                        Err(e) => {
                            r.diags.push(Diagnostic::error(gspan, e.to_string()));
                            return None;
                        }
                    }
                } else {
                    return r.fail("`POINT (x, y, z) NORMALE (x, y, z)` or `FACE \"group\"`");
                };
                model.entities.push(NamedEntity {
                    name: n,
                    entity,
                    span: start.to(span),
                });
            } else if r.eat(LIGNE) {
                let (n, span) = r.name("the line's name")?;
                let entity = if r.eat(POINT) {
                    let (point, _) = r.vector()?;
                    r.expect(DIRECTION, "`DIRECTION` and the line's direction")?;
                    let direction = r.unit("direction")?;
                    Entity::Line { point, direction }
                } else if r.eat(ARETE) {
                    let (g, gspan) = r.string("the mesh group as a string")?;
                    let Some((m, _)) = &mesh else {
                        r.diags.push(Diagnostic::error(
                            gspan,
                            "`ARETE` needs the model's `MAILLAGE` (an OBJ mesh) first",
                        ));
                        return None;
                    };
                    match m.line(&g) {
                        Ok(e) => e,
                        Err(e) => {
                            r.diags.push(Diagnostic::error(gspan, e.to_string()));
                            return None;
                        }
                    }
                } else {
                    return r.fail("`POINT (x, y, z) DIRECTION (x, y, z)` or `ARETE \"group\"`");
                };
                model.entities.push(NamedEntity {
                    name: n,
                    entity,
                    span: start.to(span),
                });
            } else if r.eat(POINT) {
                let (n, span) = r.name("the point's name")?;
                let (p, _) = r.vector()?;
                model.entities.push(NamedEntity {
                    name: n,
                    entity: Entity::Point(p),
                    span: start.to(span),
                });
            } else if r.eat(SYMETRIE) {
                r.expect(AXE, "`AXE` and the line the object is symmetric about")?;
                symmetry = Some(r.name("a line of the model")?);
            } else {
                return r.fail("`PLAN`, `LIGNE`, `POINT`, `MAILLAGE`, `SYMETRIE` or `FINOBJET`");
            }
            r.sym(Sym::Semi)
        })();
        if item.is_none() {
            if r.diags.len() == before {
                r.fail("`;`");
            }
            r.skip_to_semi();
        }
    }
    // Duplicate names are ambiguous in a relation.
    for (i, e) in model.entities.iter().enumerate() {
        if let Some(first) = model.entities[..i].iter().find(|f| f.name == e.name) {
            r.diags.push(
                Diagnostic::error(e.span, format!("`{}` is named twice in this model", e.name))
                    .with_label(first.span, "first named here"),
            );
        }
    }
    if let Some((s, span)) = symmetry {
        match model.entity(&s).map(|e| e.entity) {
            Some(Entity::Line { point, direction }) => {
                model.symmetry = Some(Axis { point, direction });
            }
            Some(_) => r.diags.push(Diagnostic::error(
                span,
                format!("`SYMETRIE AXE` needs a line; `{s}` is not one"),
            )),
            None => r.diags.push(Diagnostic::error(
                span,
                format!("no line `{s}` in this model"),
            )),
        }
    }
    Some(model)
}
