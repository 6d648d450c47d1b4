//! The thesis programs of `../shared/thesis-programs/` are the first users
//! of the front end (issue: LM front end, "Done means").

use lm::check::CheckOptions;
use lm::diagnostic::FileId;
use lm::frontend::{compile_paths, compile_sources, Depth, FsLoader};
use lm::syntax::keywords::{reserved, Role};
use lm::syntax::token::{Lang, TokenKind};
use std::path::{Path, PathBuf};

fn thesis_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/thesis-programs")
}

fn lm_files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(thesis_dir())
        .expect("../shared/thesis-programs beside the repository")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "lm"))
        .collect();
    v.sort();
    assert!(
        v.len() >= 9,
        "expected the ten thesis programs, found {}",
        v.len()
    );
    v
}

fn diags(path: &Path, depth: Depth) -> Vec<(u32, u32, String)> {
    let c = compile_paths(&[path.to_path_buf()], depth, &CheckOptions::default());
    c.diagnostics
        .iter()
        .map(|d| {
            let (_, l, col) = c.sources.locate(d.span);
            (l, col, d.message.clone())
        })
        .collect()
}

#[test]
fn every_program_parses_but_soudure() {
    for f in lm_files() {
        let d = diags(&f, Depth::Syntax);
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        if name == "soudure.lm" {
            // The inner SI has no FINSI: reported once, at the FINFAIRE line.
            let text = std::fs::read_to_string(&f).unwrap();
            let finfaire_line = text
                .lines()
                .position(|l| l.trim_start().starts_with("FINFAIRE"))
                .unwrap() as u32
                + 1;
            assert_eq!(d.len(), 1, "{d:?}");
            assert_eq!(d[0].0, finfaire_line);
            assert!(d[0].2.contains("FINSI"), "{d:?}");
        } else {
            assert!(d.is_empty(), "{name}: {d:?}");
        }
    }
}

#[test]
fn inserer_slips_are_each_reported_at_their_line() {
    let f = thesis_dir().join("inserer.lm");
    let text = std::fs::read_to_string(&f).unwrap();
    // Search the code, not the header comment that describes the slips.
    let code_start = text
        .lines()
        .position(|l| l.starts_with("PROCEDURE"))
        .unwrap();
    let line_of = |needle: &str| {
        (text
            .lines()
            .skip(code_start)
            .position(|l| l.contains(needle))
            .unwrap()
            + code_start) as u32
            + 1
    };
    let d = diags(&f, Depth::Check);
    let lines: Vec<(u32, &str)> = d.iter().map(|(l, _, m)| (*l, m.as_str())).collect();
    assert_eq!(d.len(), 4, "{d:?}");
    assert_eq!(lines[0].0, line_of("REEL DIAMETRE, EPS"));
    assert!(lines[0].1.contains("DIAMETRE") && lines[0].1.contains("twice"));
    assert_eq!(lines[1].0, line_of("POSFIN)"));
    assert!(lines[1].1.contains("POSFIN"));
    assert_eq!(lines[2].0, line_of("RETOUR VRAI"));
    assert_eq!(lines[3].0, line_of("RETOUR FAUX"));
    assert!(lines[2].1.contains("RETOUR") && lines[3].1.contains("RETOUR"));
}

#[test]
fn lme_exemple_checks_clean() {
    assert!(diags(&thesis_dir().join("lme_exemple.lm"), Depth::Check).is_empty());
}

/// Every keyword token of an English text is spelled from the English table.
fn assert_no_french_keyword(name: &str, en: &str) {
    let parsed = lm::syntax::parse(en, FileId(0));
    for r in &parsed.roles {
        let words: Vec<&str> = parsed.lexed.tokens[r.first as usize..=r.last as usize]
            .iter()
            .map(|t| t.text.as_str())
            .collect();
        assert_eq!(
            words.join(" "),
            r.role.spelling(Lang::En),
            "{name}: French word in role {:?}",
            r.role
        );
    }
    let fr_only: Vec<&str> = Role::ALL
        .iter()
        .flat_map(|r| r.spelling(Lang::Fr).split(' '))
        .filter(|w| {
            !Role::ALL
                .iter()
                .any(|r| r.spelling(Lang::En).split(' ').any(|e| e == *w))
        })
        .collect();
    for (i, t) in parsed.lexed.tokens.iter().enumerate() {
        let is_trsf_fn = t.text == "TRSF"
            && parsed
                .lexed
                .tokens
                .get(i + 1)
                .is_some_and(|n| n.is_sym(lm::syntax::token::Sym::LParen));
        if let TokenKind::Kw(_) = t.kind {
            if !is_trsf_fn {
                let (_, lang) = reserved(&t.text).unwrap();
                let alike = matches!(t.text.as_str(), "PROCEDURE" | "PAUSE" | "CYCLE" | "REWIND");
                assert!(
                    lang == Lang::En || alike,
                    "{name}: French keyword {}",
                    t.text
                );
            }
        }
        // A French contextual word standing where the parser took it as a keyword.
        let in_role = parsed
            .roles
            .iter()
            .any(|r| (r.first as usize..=r.last as usize).contains(&i));
        assert!(
            !(in_role && fr_only.contains(&t.text.as_str())),
            "{name}: French word {}",
            t.text
        );
    }
}

/// Token texts with the `EN` that translation adds before a bare LIBRE or
/// CARTESIEN removed: the one documented normalisation of a round trip.
fn tokens_modulo_en(text: &str) -> Vec<String> {
    let toks = lm::syntax::lexer::lex(text, FileId(0)).tokens;
    let mut out = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        let next = toks.get(i + 1).map(|n| n.text.as_str());
        if t.text == "EN" && matches!(next, Some("LIBRE" | "CARTESIEN")) {
            continue;
        }
        out.push(format!("{:?}:{}", t.kind, t.text));
    }
    out
}

fn normalise_keywords(msg: &str) -> String {
    let mut m = msg.to_string();
    for r in Role::ALL {
        let (fr, en) = (r.spelling(Lang::Fr), r.spelling(Lang::En));
        m = m.replace(&format!("`{en}`"), &format!("`{fr}`"));
    }
    m
}

#[test]
fn english_translation_is_complete_reversible_and_checks_alike() {
    for f in lm_files() {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let fr = std::fs::read_to_string(&f).unwrap();
        let en = lm::fmt::translate(&fr, &lm::syntax::parse(&fr, FileId(0)), Lang::En);
        assert_no_french_keyword(&name, &en);
        let back = lm::fmt::translate(&en, &lm::syntax::parse(&en, FileId(0)), Lang::Fr);
        assert_eq!(
            tokens_modulo_en(&back),
            tokens_modulo_en(&fr),
            "{name}: fr→en→fr"
        );
        // The English program gets the same diagnostics, line by line.
        let depth = if name == "soudure.lm" || !fr.contains("DEBUT") {
            Depth::Syntax
        } else {
            Depth::Check
        };
        let run = |text: &str| {
            let c = compile_sources(
                &[(name.clone(), text.to_string())],
                depth,
                &CheckOptions::default(),
                &mut FsLoader,
            );
            c.diagnostics
                .iter()
                .map(|d| (c.sources.locate(d.span).1, normalise_keywords(&d.message)))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(&en), run(&fr), "{name}: English diagnostics differ");
    }
}

#[test]
fn prise_boite_lmg_parses_with_the_lm_front_end() {
    let d = diags(&thesis_dir().join("prise_boite.lmg"), Depth::Syntax);
    assert!(d.is_empty(), "{d:?}");
}
