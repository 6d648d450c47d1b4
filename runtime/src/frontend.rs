//! The front end as one call: read source files, resolve INCLURE, parse,
//! and (unless only the syntax is wanted) check them together.
//!
//! This is what `lm check`, `lm compile` and `lm run` share. It reads files
//! but prints nothing; diagnostics come back as data with the source map.

use crate::check::{self, CheckOptions, Checked};
use crate::diagnostic::{Diagnostic, FileId, SourceMap, Span};
use crate::syntax::{self, include, Parsed};
use std::path::{Component, Path, PathBuf};

/// Reads included files from the directory of the including file, and only
/// from inside it (lm.md §1 "found next to the including file", confined
/// like FICHIER, §3): no absolute path, no `..`, no link leading out, and
/// only regular files (a FIFO would be opened for a wait).
#[derive(Clone, Debug, Default)]
pub struct FsLoader;

impl include::IncludeLoader for FsLoader {
    fn load(&mut self, including: &str, path: &str) -> Result<(String, String), String> {
        let base = Path::new(including).parent().unwrap_or(Path::new(""));
        let rel = Path::new(path);
        if rel.is_absolute()
            || rel
                .components()
                .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
        {
            return Err(format!(
                "{path:?} is outside the including file's folder (INCLURE takes a path inside it, without `..`)"
            ));
        }
        let full: PathBuf = base.join(rel);
        let name = full.to_string_lossy().into_owned();
        let dir = if base.as_os_str().is_empty() {
            Path::new(".")
        } else {
            base
        };
        let (real, root) = match (full.canonicalize(), dir.canonicalize()) {
            (Ok(r), Ok(d)) => (r, d),
            (Err(e), _) | (_, Err(e)) => return Err(format!("{e} (looked for {name})")),
        };
        if !real.starts_with(&root) {
            return Err(format!(
                "{path:?} leads outside the including file's folder through a link"
            ));
        }
        if !std::fs::metadata(&real).is_ok_and(|m| m.is_file()) {
            return Err(format!("{name} is not a regular file"));
        }
        std::fs::read_to_string(&real)
            .map(|t| (name.clone(), t))
            .map_err(|e| format!("{e} (looked for {name})"))
    }
}

/// How far the front end goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Depth {
    /// Parse only (a fragment of statements is accepted).
    Syntax,
    /// Parse and check.
    #[default]
    Check,
}

/// One run of the front end over a set of files.
#[derive(Debug, Default)]
pub struct Compilation {
    pub sources: SourceMap,
    /// The files given, in order (included files are in `sources` only).
    pub roots: Vec<FileId>,
    pub parsed: Vec<Parsed>,
    pub checked: Option<Checked>,
    pub diagnostics: Vec<Diagnostic>,
}

impl Compilation {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// The checker's tables, or an error if only the syntax was wanted
    /// ([`Depth::Syntax`]): what code generation starts from.
    pub fn checked(&self) -> Result<&Checked, Diagnostic> {
        self.checked
            .as_ref()
            .ok_or_else(|| Diagnostic::error(Span::default(), "the compilation was not checked"))
    }

    /// The files given, each with its tree, in order (included files were
    /// spliced into the tree that includes them).
    pub fn root_files(&self) -> Vec<(FileId, &syntax::ast::File)> {
        self.roots
            .iter()
            .zip(&self.parsed)
            .map(|(&id, p)| (id, &p.file))
            .collect()
    }
}

/// Run the front end over in-memory sources `(name, text)`.
pub fn compile_sources(
    files: &[(String, String)],
    depth: Depth,
    opts: &CheckOptions,
    loader: &mut dyn include::IncludeLoader,
) -> Compilation {
    let mut c = Compilation::default();
    for (name, text) in files {
        let id = c.sources.add(name.clone(), text.clone());
        c.roots.push(id);
        let mut p = syntax::parse(text, id);
        let mut diags = std::mem::take(&mut p.diagnostics);
        include::resolve(&mut p, id, &mut c.sources, loader, &mut diags);
        c.diagnostics.extend(diags);
        c.parsed.push(p);
    }
    if depth == Depth::Check {
        let trees: Vec<_> = c.parsed.iter().map(|p| &p.file).collect();
        let checked = check::check(&trees, opts);
        c.diagnostics.extend(checked.diagnostics.iter().cloned());
        c.checked = Some(checked);
    }
    c.diagnostics.sort_by_key(|d| (d.span.file, d.span.start));
    c
}

/// Read and run the front end over files on disk. A file that cannot be
/// read is a diagnostic of its own.
pub fn compile_paths(paths: &[PathBuf], depth: Depth, opts: &CheckOptions) -> Compilation {
    let mut texts = Vec::new();
    let mut unreadable = Vec::new();
    for p in paths {
        let name = p.to_string_lossy().into_owned();
        match std::fs::read(p) {
            Ok(bytes) => match String::from_utf8(bytes) {
                Ok(t) => texts.push((name, t)),
                Err(_) => unreadable.push((name, "the file is not UTF-8 text".to_string())),
            },
            Err(e) => unreadable.push((name, e.to_string())),
        }
    }
    let mut c = compile_sources(&texts, depth, opts, &mut FsLoader);
    for (name, msg) in unreadable {
        let id = c.sources.add(name.clone(), String::new());
        c.diagnostics.insert(
            0,
            Diagnostic::error(Span::new(id, 0, 0), format!("cannot read {name}: {msg}")),
        );
    }
    c
}
