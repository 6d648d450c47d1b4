//! The language server's answers, from the front end: the open documents
//! (buffers over disk), their diagnostics, hover, go to definition,
//! formatting and translation. Typed values in, typed values out: nothing
//! here prints or touches the transport.

use super::external::{self, Tools};
use super::text::LineIndex;
use super::uri;
use lm::check::lookup::{NameInfo, Symbol};
use lm::check::{CheckOptions, VarKind};
use lm::diagnostic::{self as front, FileId, Severity, SourceMap, Span};
use lm::frontend::{compile_sources, Compilation, Depth, FsLoader};
use lm::syntax::ast::{Decl, DeclItem, Item, UnitKind};
use lm::syntax::include::IncludeLoader;
use lm::syntax::token::{Kw, Lang, TokenKind};
use lsp_types::{
    Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, Hover, HoverContents, Location,
    MarkupContent, MarkupKind, Position, Range, TextEdit, Uri,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The languages the server knows, by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `.lm`: checked by the front end in this process.
    Lm,
    /// `.lmg` (LM-GEO): parsed here, checked by `lmgeo`.
    Geo,
    /// `.lmt` (lmtraj specification): checked by `lmtraj`.
    Traj,
}

impl Kind {
    pub fn of(path: &str) -> Kind {
        let ext = Path::new(path)
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("lmg") => Kind::Geo,
            Some("lmt") => Kind::Traj,
            _ => Kind::Lm,
        }
    }
}

/// One open document.
#[derive(Clone, Debug)]
pub struct Doc {
    pub uri: Uri,
    /// The file's path for a `file:` URI.
    pub path: Option<PathBuf>,
    pub text: String,
    pub version: i32,
}

impl Doc {
    /// The name the front end shows and resolves INCLURE from.
    fn name(&self) -> String {
        match &self.path {
            Some(p) => p.to_string_lossy().into_owned(),
            None => self.uri.as_str().to_string(),
        }
    }

    fn kind(&self) -> Kind {
        Kind::of(&self.name())
    }
}

/// Why a request got no answer.
#[derive(Debug, thiserror::Error)]
pub enum AnswerError {
    #[error("{0} is not open")]
    NotOpen(String),
    #[error("{0}")]
    Format(#[from] lm::fmt::FmtError),
    #[error("`lm fmt` formats .lm and .lmg files; a .lmt specification is kept as written")]
    NotFormattable,
}

/// Server settings, from the client's `initializationOptions`.
#[derive(Clone, Debug, Default)]
pub struct Settings {
    /// Checker options (the channel names of `--cell`); `index_names` is
    /// always set, hover and definition read it.
    pub check: CheckOptions,
}

/// The open documents and what the server answers about them.
#[derive(Default)]
pub struct Workspace {
    docs: HashMap<String, Doc>,
    settings: Settings,
    tools: Tools,
}

impl Workspace {
    pub fn new(settings: Settings, tools: Tools) -> Workspace {
        let mut settings = settings;
        settings.check.index_names = true;
        Workspace {
            docs: HashMap::new(),
            settings,
            tools,
        }
    }

    pub fn open(&mut self, uri: Uri, text: String, version: i32) {
        let path = uri::to_path(&uri);
        let key = uri.as_str().to_string();
        self.docs.insert(
            key,
            Doc {
                uri,
                path,
                text,
                version,
            },
        );
    }

    /// Replaces a document's text (full sync); an unknown document is opened.
    pub fn change(&mut self, uri: Uri, text: String, version: i32) {
        self.open(uri, text, version);
    }

    /// The open `.lm` documents.
    pub fn lm_uris(&self) -> Vec<Uri> {
        self.docs
            .values()
            .filter(|d| d.kind() == Kind::Lm)
            .map(|d| d.uri.clone())
            .collect()
    }

    pub fn close(&mut self, uri: &Uri) {
        self.docs.remove(uri.as_str());
    }

    pub fn doc(&self, uri: &Uri) -> Result<&Doc, AnswerError> {
        self.docs
            .get(uri.as_str())
            .ok_or_else(|| AnswerError::NotOpen(uri.as_str().to_string()))
    }

    /// The text of a file: its open buffer, else the disk.
    fn text_of(&self, path: &Path) -> Option<String> {
        self.buffer_of(path)
            .map(str::to_string)
            .or_else(|| std::fs::read_to_string(path).ok())
    }

    fn buffer_of(&self, path: &Path) -> Option<&str> {
        let real = path.canonicalize().ok();
        self.docs.values().find_map(|d| {
            let p = d.path.as_deref()?;
            let same = p == path || (real.is_some() && p.canonicalize().ok() == real);
            same.then_some(d.text.as_str())
        })
    }

    /// The front end over one `.lm` document, INCLURE read from open
    /// buffers first. A file of declarations only (one that is included)
    /// is parsed only, as the checker would refuse it alone.
    fn compile(&self, doc: &Doc) -> Compilation {
        let parsed = lm::syntax::parse(&doc.text, FileId(0));
        let include_only = !parsed.file.items.is_empty()
            && parsed
                .file
                .items
                .iter()
                .all(|i| matches!(i, Item::Fragment(f) if f.body.is_empty()));
        let depth = if include_only || doc.kind() == Kind::Geo {
            Depth::Syntax
        } else {
            Depth::Check
        };
        let mut loader = BufferLoader { ws: self };
        compile_sources(
            &[(doc.name(), doc.text.clone())],
            depth,
            &self.settings.check,
            &mut loader,
        )
    }

    /// Every diagnostic of a document, ranges in the document's UTF-16.
    pub fn diagnostics(&self, uri: &Uri) -> Result<Vec<Diagnostic>, AnswerError> {
        let doc = self.doc(uri)?;
        Ok(match doc.kind() {
            Kind::Lm => {
                let c = self.compile(doc);
                self.convert(doc, &c.sources, &c.diagnostics)
            }
            Kind::Geo => {
                // The parse is this process's (lmgeo's own parser); the
                // models and the solving are lmgeo's.
                let c = self.compile(doc);
                if c.has_errors() {
                    self.convert(doc, &c.sources, &c.diagnostics)
                } else {
                    external::check(&self.tools, external::Tool::Geo, doc)
                }
            }
            Kind::Traj => external::check(&self.tools, external::Tool::Traj, doc),
        })
    }

    fn convert(
        &self,
        doc: &Doc,
        sources: &SourceMap,
        diags: &[front::Diagnostic],
    ) -> Vec<Diagnostic> {
        let index = LineIndex::new(&doc.text);
        let mut out = Vec::new();
        for d in diags {
            let mut message = d.message.clone();
            let range = if d.span.file == FileId(0) {
                index.range(d.span.start as usize, d.span.end as usize)
            } else {
                // In an included file: shown at the INCLURE that brought it.
                let (name, line, col) = sources.locate(d.span);
                message = format!("in {name}:{line}:{col}: {message}");
                include_span(sources, doc, d.span.file)
                    .map_or_else(Range::default, |s| index.range(s.0, s.1))
            };
            for n in &d.notes {
                message.push('\n');
                message.push_str(n);
            }
            let related: Vec<_> = d
                .labels
                .iter()
                .filter_map(|(span, label)| {
                    Some(DiagnosticRelatedInformation {
                        location: self.location(doc, sources, *span)?,
                        message: label.clone(),
                    })
                })
                .collect();
            out.push(Diagnostic {
                range,
                severity: Some(severity(d.severity)),
                source: Some("lm".into()),
                message,
                related_information: (!related.is_empty()).then_some(related),
                ..Diagnostic::default()
            });
        }
        out
    }

    /// The LSP location of a span of a compilation of `doc`.
    fn location(&self, doc: &Doc, sources: &SourceMap, span: Span) -> Option<Location> {
        if span.file == FileId(0) {
            let index = LineIndex::new(&doc.text);
            return Some(Location::new(
                doc.uri.clone(),
                index.range(span.start as usize, span.end as usize),
            ));
        }
        let file = sources.files().get(span.file.0 as usize)?;
        let path = absolute(Path::new(&file.name));
        let index = LineIndex::new(&file.text);
        Some(Location::new(
            uri::from_path(&path)?,
            index.range(span.start as usize, span.end as usize),
        ))
    }

    /// The token of `doc` at `pos` (the one the cursor is in or just after).
    fn token_at(
        text: &str,
        offset: usize,
    ) -> Option<(usize, lm::syntax::token::Token, Option<Kw>)> {
        let parsed = lm::syntax::parse(text, FileId(0));
        let tokens = parsed.lexed.tokens;
        let i = tokens
            .iter()
            .position(|t| {
                t.kind != TokenKind::Eof
                    && (t.span.start as usize) <= offset
                    && offset < t.span.end as usize
            })
            .or_else(|| {
                tokens.iter().position(|t| {
                    matches!(t.kind, TokenKind::Ident | TokenKind::Kw(_))
                        && t.span.end as usize == offset
                })
            })?;
        let before = i.checked_sub(1).and_then(|j| match tokens[j].kind {
            TokenKind::Kw(k) => Some(k),
            _ => None,
        });
        Some((i, tokens[i].clone(), before))
    }

    pub fn hover(&self, uri: &Uri, pos: Position) -> Result<Option<Hover>, AnswerError> {
        let doc = self.doc(uri)?;
        if doc.kind() == Kind::Traj {
            return Ok(None);
        }
        let index = LineIndex::new(&doc.text);
        let offset = index.offset(pos);
        let Some((i, tok, _)) = Self::token_at(&doc.text, offset) else {
            return Ok(None);
        };
        let range = Some(index.range(tok.span.start as usize, tok.span.end as usize));
        let text = match tok.kind {
            TokenKind::Ident => {
                let c = self.compile(doc);
                let Some(info) = c.checked.as_ref().and_then(|k| k.name_at(tok.span)) else {
                    return Ok(None);
                };
                describe(&c, &info, &tok.text)
            }
            TokenKind::Kw(_) => match keyword_twin(&doc.text, i) {
                Some(t) => t,
                None => return Ok(None),
            },
            _ => return Ok(None),
        };
        Ok(Some(Hover {
            contents: HoverContents::Markup(MarkupContent {
                kind: MarkupKind::Markdown,
                value: text,
            }),
            range,
        }))
    }

    pub fn definition(&self, uri: &Uri, pos: Position) -> Result<Option<Location>, AnswerError> {
        let doc = self.doc(uri)?;
        if doc.kind() == Kind::Traj {
            return Ok(None);
        }
        let index = LineIndex::new(&doc.text);
        let Some((_, tok, before)) = Self::token_at(&doc.text, index.offset(pos)) else {
            return Ok(None);
        };
        // `INCLURE "f.lm"`: the included file.
        if tok.kind == TokenKind::Str && before == Some(Kw::Inclure) {
            let Some(dir) = doc.path.as_deref().and_then(Path::parent) else {
                return Ok(None);
            };
            let target = dir.join(&tok.text);
            return Ok(target
                .is_file()
                .then(|| uri::from_path(&absolute(&target)))
                .flatten()
                .map(|u| Location::new(u, Range::default())));
        }
        if tok.kind != TokenKind::Ident {
            return Ok(None);
        }
        let c = self.compile(doc);
        let Some(checked) = c.checked.as_ref() else {
            return Ok(None);
        };
        let Some(info) = checked.name_at(tok.span) else {
            return Ok(None);
        };
        // Defined in another unit: its definition in the files beside.
        let elsewhere = match &info.symbol {
            Symbol::ExtUnit { name, .. } => self.find_elsewhere(doc, name, Wanted::Unit),
            Symbol::Var(v) if checked.var(*v).kind == VarKind::ExtGlobal => {
                self.find_elsewhere(doc, &checked.var(*v).name, Wanted::Global)
            }
            _ => None,
        };
        if elsewhere.is_some() {
            return Ok(elsewhere);
        }
        Ok(info
            .declared
            .and_then(|span| self.location(doc, &c.sources, span)))
    }

    /// A top-level unit or a PROGRAMME's global named `name`, in the
    /// document or the `.lm` files of its folder (open buffers over disk).
    fn find_elsewhere(&self, doc: &Doc, name: &str, wanted: Wanted) -> Option<Location> {
        let dir = doc.path.as_deref()?.parent()?;
        let mut files: Vec<PathBuf> = vec![doc.path.clone()?];
        let mut others: Vec<PathBuf> = std::fs::read_dir(dir)
            .ok()?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().is_some_and(|e| e == "lm") && Some(p.as_path()) != doc.path.as_deref()
            })
            .collect();
        // Open buffers not yet saved to this folder count too.
        for d in self.docs.values() {
            if let Some(p) = &d.path {
                if p.parent() == Some(dir) && !others.contains(p) && Some(p) != doc.path.as_ref() {
                    others.push(p.clone());
                }
            }
        }
        others.sort();
        files.extend(others);
        for path in files {
            let Some(text) = self.text_of(&path) else {
                continue;
            };
            let parsed = lm::syntax::parse(&text, FileId(0));
            for item in &parsed.file.items {
                let Item::Unit(u) = item else { continue };
                let span = match wanted {
                    Wanted::Unit if u.name.text == name && u.kind != UnitKind::Programme => {
                        Some(u.name.span)
                    }
                    Wanted::Global if u.kind == UnitKind::Programme => {
                        u.decls.iter().find_map(|d| match d {
                            DeclItem::Decl(Decl::Var { names, .. }) => {
                                names.iter().find(|n| n.text == name).map(|n| n.span)
                            }
                            _ => None,
                        })
                    }
                    _ => None,
                };
                if let Some(span) = span {
                    let index = LineIndex::new(&text);
                    return Some(Location::new(
                        uri::from_path(&absolute(&path))?,
                        index.range(span.start as usize, span.end as usize),
                    ));
                }
            }
        }
        None
    }

    /// `lm fmt` on a document: the edits that make it formatted in `lang`
    /// (its main table when `None`).
    pub fn format(&self, uri: &Uri, lang: Option<Lang>) -> Result<Vec<TextEdit>, AnswerError> {
        let doc = self.doc(uri)?;
        if doc.kind() == Kind::Traj {
            return Err(AnswerError::NotFormattable);
        }
        let out = lm::fmt::rewrite(&doc.text, FileId(0), lang)?;
        if out == doc.text {
            return Ok(Vec::new());
        }
        let index = LineIndex::new(&doc.text);
        Ok(vec![TextEdit::new(index.range(0, doc.text.len()), out)])
    }
}

#[derive(Clone, Copy)]
enum Wanted {
    Unit,
    Global,
}

fn severity(s: Severity) -> DiagnosticSeverity {
    match s {
        Severity::Error => DiagnosticSeverity::ERROR,
        Severity::Warning => DiagnosticSeverity::WARNING,
        Severity::Note => DiagnosticSeverity::INFORMATION,
    }
}

fn absolute(p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().map_or_else(|_| p.to_path_buf(), |d| d.join(p))
    }
}

/// The byte range of the INCLURE of `doc` that read `file` (directly).
fn include_span(sources: &SourceMap, doc: &Doc, file: FileId) -> Option<(usize, usize)> {
    let name = &sources.files().get(file.0 as usize)?.name;
    let dir = Path::new(&doc.name()).parent()?.to_path_buf();
    let parsed = lm::syntax::parse(&doc.text, FileId(0));
    fn walk(items: &[DeclItem], dir: &Path, name: &str) -> Option<(usize, usize)> {
        items.iter().find_map(|d| match d {
            DeclItem::Include(i) if dir.join(&i.path).to_string_lossy() == name => {
                Some((i.span.start as usize, i.span.end as usize))
            }
            DeclItem::Unit(u) => walk(&u.decls, dir, name),
            _ => None,
        })
    }
    parsed.file.items.iter().find_map(|it| match it {
        Item::Unit(u) => walk(&u.decls, &dir, name),
        Item::Fragment(f) => walk(&f.decls, &dir, name),
    })
}

/// Hover text of a name: its type and declaration, or a built-in's doc.
fn describe(c: &Compilation, info: &NameInfo, spelling: &str) -> String {
    let checked = c.checked.as_ref();
    let at = |span: Span| {
        let (file, line, col) = c.sources.locate(span);
        let file = Path::new(file)
            .file_name()
            .map_or(file.to_string(), |f| f.to_string_lossy().into_owned());
        format!("{file}:{line}:{col}")
    };
    let sig_text = |params: &[(lm::syntax::ast::ParamMode, lm::check::Type)]| {
        params
            .iter()
            .map(|(m, t)| format!("{} {t}", m.name()))
            .collect::<Vec<_>>()
            .join("; ")
    };
    match &info.symbol {
        Symbol::Var(v) => {
            let Some(var) = checked.map(|k| k.var(*v)) else {
                return String::new();
            };
            let what = match var.kind {
                VarKind::Global => "global variable".to_string(),
                VarKind::Local => "local variable".to_string(),
                VarKind::Param(m) => format!("parameter ({})", m.name()),
                VarKind::ExtGlobal => "EXT global (of the PROGRAMME)".to_string(),
            };
            let unit = checked.map_or(String::new(), |k| k.unit(var.unit).name.clone());
            // An element `T(i)` has the base type; the declaration is shown.
            let element = match &info.ty {
                Some(t) if *t != var.ty => format!(" (this element: {t})"),
                _ => String::new(),
            };
            format!(
                "```lm\n{} {}\n```\n{what} of `{unit}`, declared at {}{element}",
                var.ty,
                var.name,
                at(var.span)
            )
        }
        Symbol::Unit(u) => {
            let Some(unit) = checked.map(|k| k.unit(*u)) else {
                return String::new();
            };
            let word = match unit.kind {
                UnitKind::Programme => "PROGRAMME",
                UnitKind::Procedure => "PROCEDURE",
                UnitKind::Fonction => "FONCTION",
            };
            let result = unit
                .sig
                .result
                .as_ref()
                .map_or(String::new(), |t| format!(": {t}"));
            format!(
                "```lm\n{word} {}({}){result}\n```\ndefined at {}",
                unit.name,
                sig_text(&unit.sig.params),
                at(unit.name_span)
            )
        }
        Symbol::ExtUnit { name, sig, header } => {
            let head = sig.as_ref().map_or(String::new(), |s| {
                let word = if s.kind == UnitKind::Fonction {
                    "FONCTION"
                } else {
                    "PROCEDURE"
                };
                let result = s
                    .result
                    .as_ref()
                    .map_or(String::new(), |t| format!(": {t}"));
                format!("EXT {word} {name}({}){result}", sig_text(&s.params))
            });
            let place = header.map_or(String::new(), |h| format!(", header at {}", at(h)));
            format!("```lm\n{head}\n```\nexternal unit, found by the linker{place}")
        }
        Symbol::Builtin(b) => {
            let ty = info.ty.as_ref().map_or(String::new(), |t| format!(": {t}"));
            let kind = if b.is_state() {
                "state variable"
            } else {
                "built-in function"
            };
            format!("```lm\n{spelling}{ty}\n```\n{kind}: {}", b.doc())
        }
        Symbol::Constant(k) => {
            format!(
                "```lm\n{} {spelling}\n```\npredeclared constant: {}",
                k.ty(),
                k.doc()
            )
        }
        Symbol::Channel(n) => format!("```lm\nENTIER {spelling} = {n}\n```\nchannel of the cell"),
        Symbol::Simul => "`SIMUL`: the simulator's command file".to_string(),
    }
}

/// Hover of a keyword: its role's spelling in both tables.
fn keyword_twin(text: &str, token: usize) -> Option<String> {
    let parsed = lm::syntax::parse(text, FileId(0));
    let r = parsed
        .roles
        .iter()
        .find(|r| (r.first as usize) <= token && token <= r.last as usize)?;
    let (fr, en) = (r.role.spelling(Lang::Fr), r.role.spelling(Lang::En));
    Some(format!("keyword `{fr}` (English `{en}`)"))
}

/// INCLURE through the open buffers: the file system loader's checks (the
/// folder confinement, a regular file), then the buffer's text if the file
/// is open in the editor.
struct BufferLoader<'w> {
    ws: &'w Workspace,
}

impl IncludeLoader for BufferLoader<'_> {
    fn load(&mut self, including: &str, path: &str) -> Result<(String, String), String> {
        let (name, text) = FsLoader.load(including, path)?;
        let text = self
            .ws
            .buffer_of(Path::new(&name))
            .map_or(text, str::to_string);
        Ok((name, text))
    }
}
