//! `INCLURE "file.lm";`: the included file's declarations are spliced in
//! where the INCLURE stands (lm.md §1).
//!
//! Reading files is the caller's business, through [`IncludeLoader`], so the
//! front end stays free of I/O policy; cycles are detected here.

use super::ast::{DeclItem, File, Item, Unit};
use super::{parse, Parsed};
use crate::diagnostic::{Diagnostic, FileId, SourceMap};

/// Finds and reads an included file named relative to the including one.
pub trait IncludeLoader {
    /// Returns the name to show in diagnostics and the text, or a message.
    fn load(&mut self, including: &str, path: &str) -> Result<(String, String), String>;
}

/// Resolve every INCLURE of `parsed` (recursively), adding the included
/// files to `sources` and their diagnostics to `diags`.
pub fn resolve(
    parsed: &mut Parsed,
    file: FileId,
    sources: &mut SourceMap,
    loader: &mut dyn IncludeLoader,
    diags: &mut Vec<Diagnostic>,
) {
    let mut stack = vec![sources.get(file).name.clone()];
    resolve_file(&mut parsed.file, sources, loader, diags, &mut stack);
}

fn resolve_file(
    file: &mut File,
    sources: &mut SourceMap,
    loader: &mut dyn IncludeLoader,
    diags: &mut Vec<Diagnostic>,
    stack: &mut Vec<String>,
) {
    for item in &mut file.items {
        match item {
            Item::Unit(u) => resolve_unit(u, sources, loader, diags, stack),
            Item::Fragment(f) => resolve_items(&mut f.decls, sources, loader, diags, stack),
        }
    }
}

fn resolve_unit(
    unit: &mut Unit,
    sources: &mut SourceMap,
    loader: &mut dyn IncludeLoader,
    diags: &mut Vec<Diagnostic>,
    stack: &mut Vec<String>,
) {
    resolve_items(&mut unit.decls, sources, loader, diags, stack);
}

fn resolve_items(
    items: &mut [DeclItem],
    sources: &mut SourceMap,
    loader: &mut dyn IncludeLoader,
    diags: &mut Vec<Diagnostic>,
    stack: &mut Vec<String>,
) {
    for item in items {
        match item {
            DeclItem::Unit(u) => resolve_unit(u, sources, loader, diags, stack),
            DeclItem::Decl(_) | DeclItem::Geo(_) => {}
            DeclItem::Include(inc) => {
                let including = stack.last().cloned().unwrap_or_default();
                match loader.load(&including, &inc.path) {
                    Err(msg) => diags.push(Diagnostic::error(
                        inc.span,
                        format!("cannot include \"{}\": {msg}", inc.path),
                    )),
                    Ok((name, _)) if stack.contains(&name) => diags.push(
                        Diagnostic::error(
                            inc.span,
                            format!("include cycle: \"{name}\" includes itself"),
                        )
                        .with_note(format!("inclusion chain: {}", stack.join(" -> "))),
                    ),
                    Ok((name, text)) => {
                        let id = sources.add(name.clone(), text);
                        let mut sub = parse(&sources.get(id).text.clone(), id);
                        diags.append(&mut sub.diagnostics);
                        let mut sub_items = Vec::new();
                        for it in sub.file.items {
                            match it {
                                Item::Fragment(f) => {
                                    if !f.body.is_empty() {
                                        diags.push(Diagnostic::error(
                                            f.span,
                                            "an included file may hold declarations and procedures only, not statements",
                                        ));
                                    }
                                    sub_items.extend(f.decls);
                                }
                                Item::Unit(u) => sub_items.push(DeclItem::Unit(u)),
                            }
                        }
                        stack.push(name);
                        resolve_items(&mut sub_items, sources, loader, diags, stack);
                        stack.pop();
                        inc.items = sub_items;
                    }
                }
            }
        }
    }
}
