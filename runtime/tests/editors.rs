//! `editors/`: the TextMate grammar is generated from the keyword tables
//! (this test fails when the two disagree; `LM_BLESS=1` rewrites the
//! grammar), and the VS Code extension names that grammar and starts
//! `lm lsp` (checked offline: no npm).

use lm::syntax::keywords::{reserved_words, Role};
use lm::syntax::token::{Kw, Lang};
use serde_json::{json, Value};
use std::collections::BTreeSet;
use std::path::PathBuf;

fn editors() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../editors")
}

/// A folded word as a pattern: any case (the `(?i)` of the rule), the
/// accented letters that fold to its letters, `-` or `_` where it has `_`
/// or `-`, one or more blanks between the words of a phrase.
fn word_pattern(word: &str) -> String {
    let mut out = String::new();
    for c in word.chars() {
        out.push_str(match c {
            'A' => "[AÀÂÄÁ]",
            'E' => "[EÉÈÊË]",
            'I' => "[IÎÏÍ]",
            'O' => "[OÔÖÓ]",
            'U' => "[UÙÛÜÚ]",
            'C' => "[CÇ]",
            '_' | '-' => "[-_]",
            ' ' => "\\s+",
            _ => {
                out.push(c);
                continue;
            }
        });
    }
    out
}

/// A rule matching any of `words` as whole words, longest first (so that
/// `FINSI` is not read as `FIN` then `SI`).
fn rule(scope: &str, words: &BTreeSet<String>) -> Value {
    let mut ws: Vec<&String> = words.iter().collect();
    ws.sort_by(|a, b| b.len().cmp(&a.len()).then(a.cmp(b)));
    let alts: Vec<String> = ws.iter().map(|w| word_pattern(w)).collect();
    json!({
        "name": scope,
        "match": format!("(?i)(?<![\\p{{L}}\\p{{N}}_])(?:{})(?![\\p{{L}}\\p{{N}}_])", alts.join("|")),
    })
}

fn grammar() -> Value {
    let mut types = BTreeSet::new();
    let mut constants = BTreeSet::new();
    let mut operators = BTreeSet::new();
    let mut control = BTreeSet::new();
    for &(word, kw, _lang) in reserved_words() {
        let set = match kw {
            Kw::Entier
            | Kw::Reel
            | Kw::Booleen
            | Kw::Vecteur
            | Kw::Trsf
            | Kw::Transformation
            | Kw::Repere
            | Kw::Fichier
            | Kw::Tableau => &mut types,
            Kw::Vrai | Kw::Faux => &mut constants,
            Kw::Et | Kw::Ou | Kw::Non => &mut operators,
            _ => &mut control,
        };
        set.insert(word.to_string());
    }
    // Contextual words and phrases of the roles (`SANS ATTENTE`,
    // `EST-CONTRE`, `A`, `DE`, …) that are not reserved words.
    let reserved: BTreeSet<String> = reserved_words().iter().map(|w| w.0.to_string()).collect();
    let mut contextual = BTreeSet::new();
    for role in Role::ALL {
        for lang in [Lang::Fr, Lang::En] {
            let spelling = role.spelling(lang).replace('-', "_");
            if !reserved.contains(&spelling) {
                contextual.insert(spelling);
            }
        }
    }
    json!({
        "$schema": "https://raw.githubusercontent.com/martinring/tmlanguage/master/tmlanguage.json",
        "name": "LM",
        "scopeName": "source.lm",
        "fileTypes": ["lm", "lmg", "lmt"],
        "comment": "Generated from runtime/src/syntax/keywords.rs by runtime/tests/editors.rs (LM_BLESS=1): do not edit by hand.",
        "patterns": [
            { "include": "#comment" },
            { "include": "#string" },
            { "include": "#number" },
            { "include": "#keywords" }
        ],
        "repository": {
            "comment": {
                "name": "comment.block.lm",
                "begin": "(?i)(?<![\\p{L}\\p{N}_])[CÇ][OÔÖÓ](?![\\p{L}\\p{N}_])",
                "end": ";"
            },
            "string": {
                "name": "string.quoted.double.lm",
                "begin": "\"",
                "end": "\"(?!\")",
                "patterns": [ { "name": "constant.character.escape.lm", "match": "\"\"" } ]
            },
            "number": {
                "name": "constant.numeric.lm",
                "match": "(?<![\\p{L}\\p{N}_])(?:\\d+(?:\\.\\d*)?|\\.\\d+)(?:[eE][+-]?\\d+)?(?![\\p{L}\\p{N}_])"
            },
            "keywords": {
                "patterns": [
                    rule("storage.type.lm", &types),
                    rule("constant.language.lm", &constants),
                    rule("keyword.operator.word.lm", &operators),
                    rule("keyword.control.lm", &control),
                    rule("keyword.other.lm", &contextual)
                ]
            }
        }
    })
}

#[test]
fn the_grammar_is_the_keyword_tables() {
    let path = editors().join("lm.tmLanguage.json");
    let want = serde_json::to_string_pretty(&grammar()).unwrap() + "\n";
    if std::env::var_os("LM_BLESS").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "{} disagrees with the keyword tables: regenerate it with LM_BLESS=1 cargo test --release -p lm --test editors",
        path.display()
    );
    // every reserved word of both tables is in it
    for &(word, _, _) in reserved_words() {
        assert!(have.contains(&word_pattern(word)), "{word}");
    }
}

#[test]
fn the_vscode_extension_names_the_grammar_and_starts_lm_lsp() {
    let dir = editors().join("vscode");
    let pkg: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("package.json")).unwrap()).unwrap();
    let grammars = pkg["contributes"]["grammars"].as_array().unwrap();
    assert!(grammars.iter().any(|g| g["scopeName"] == "source.lm"
        && g["path"]
            .as_str()
            .is_some_and(|p| dir.join(p).canonicalize().ok()
                == editors().join("lm.tmLanguage.json").canonicalize().ok())));
    let langs = pkg["contributes"]["languages"].as_array().unwrap();
    let exts: BTreeSet<&str> = langs
        .iter()
        .flat_map(|l| l["extensions"].as_array().unwrap())
        .filter_map(Value::as_str)
        .collect();
    assert!(
        exts.is_superset(&BTreeSet::from([".lm", ".lmg", ".lmt"])),
        "{exts:?}"
    );
    for l in langs {
        let conf = l["configuration"].as_str().unwrap();
        let conf: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(conf)).unwrap()).unwrap();
        assert!(conf["brackets"].is_array());
    }
    let main = pkg["main"].as_str().unwrap();
    let js = std::fs::read_to_string(dir.join(main)).unwrap();
    assert!(js.contains("vscode-languageclient"), "{main}");
    assert!(js.contains("args: ['lsp']"), "{main} starts `lm lsp`");
    assert!(js.contains("lm.translate"), "{main} offers the translation");
    assert!(pkg["dependencies"]["vscode-languageclient"].is_string());
}
