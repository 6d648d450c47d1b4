//! LM-GEO (thesis ch. 5 §5, lm-geo.md): geometric situations between
//! modelled objects, solved to transforms in closed form, and the program
//! rewritten into plain LM.
//!
//! The LM-GEO text is parsed by the LM front end (`lm::syntax`), which
//! already knows OBJET, SITUATION, ASSEMBLAGE and REALISER; [`program`]
//! resolves them against the model base ([`model`]) and solves each
//! situation ([`solve`]); [`codegen`] writes the LM.

pub mod codegen;
pub mod model;
pub mod program;
pub mod solve;

use lm::diagnostic::{Diagnostic, FileId, SourceMap};
use lm::syntax::token::Lang;
use std::path::Path;

pub use program::{FsModels, ModelSource, Options};

/// The result of one translation.
#[derive(Debug, Default)]
pub struct Translation {
    /// The plain LM, when there was no error.
    pub lm: Option<String>,
    /// The LM-GEO file (FileId 0) and every model file read.
    pub sources: SourceMap,
    pub diagnostics: Vec<Diagnostic>,
    pub geometry: program::Geometry,
    pub arrays: Option<codegen::ArrayNames>,
}

impl Translation {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Translate LM-GEO source `text` (shown as `name` in diagnostics).
pub fn translate(
    name: &str,
    text: &str,
    models: &mut dyn ModelSource,
    opts: &Options,
) -> Translation {
    let mut out = Translation::default();
    let id: FileId = out.sources.add(name.to_string(), text.to_string());
    let parsed = lm::syntax::parse(text, id);
    out.diagnostics.extend(parsed.diagnostics.iter().cloned());
    if out.has_errors() {
        return out;
    }
    let (geo, diags) = program::build(&parsed.file, text, &mut out.sources, models, opts);
    out.diagnostics.extend(diags);
    let (lm_text, arrays, diags) = codegen::generate(text, &parsed, &geo);
    out.diagnostics.extend(diags);
    out.geometry = geo;
    out.arrays = Some(arrays);
    out.diagnostics
        .sort_by_key(|d| (d.span.file, d.span.start, d.severity));
    if out.has_errors() {
        return out;
    }
    // The generated words are French; an English program stays English.
    let lm_text = if lm::fmt::dominant_lang(&parsed) == Lang::En {
        let p = lm::syntax::parse(&lm_text, id);
        lm::fmt::translate(&lm_text, &p, Lang::En)
    } else {
        lm_text
    };
    out.lm = Some(lm_text);
    out
}

/// Translate a file on disk, finding models next to it and in
/// `opts.models_dir`.
pub fn translate_path(path: &Path, opts: &Options) -> Translation {
    let name = path.to_string_lossy().into_owned();
    let text = match std::fs::read(path).map(String::from_utf8) {
        Ok(Ok(t)) => t,
        Ok(Err(_)) => return unreadable(&name, "the file is not UTF-8 text"),
        Err(e) => return unreadable(&name, &e.to_string()),
    };
    let mut models = FsModels {
        program_dir: program::dir_of(path),
        models_dir: opts.models_dir.clone(),
        cell: opts.cell.clone(),
    };
    translate(&name, &text, &mut models, opts)
}

fn unreadable(name: &str, why: &str) -> Translation {
    let mut out = Translation::default();
    let id = out.sources.add(name.to_string(), String::new());
    out.diagnostics.push(Diagnostic::error(
        lm::diagnostic::Span::new(id, 0, 0),
        format!("cannot read {name}: {why}"),
    ));
    out
}
