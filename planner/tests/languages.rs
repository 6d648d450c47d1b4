//! French and English `.lmt` keywords (lmtraj.md §4) give the same plan:
//! every specification of tests/data/cases is translated word for word
//! into the other language and must plan to the same table, bit for bit.

use lm::diagnostic::FileId;
use lm_planner::{plan, PlanConfig};

const WORDS: &[(&str, &str)] = &[
    ("TRAJECTOIRE", "TRAJECTORY"),
    ("PERIODE", "PERIOD"),
    ("LIMITES", "LIMITS"),
    ("VITESSE", "SPEED"),
    ("VITESSE_ANGULAIRE", "ANGULAR_SPEED"),
    ("ACCELERATION_ANGULAIRE", "ANGULAR_ACCELERATION"),
    ("FINSEGMENT", "ENDSEGMENT"),
    ("RAYON", "RADIUS"),
    ("FIN", "END"),
    // Only in a SEGMENT header (A is also a name).
    ("DE", "FROM"),
    ("A", "TO"),
];

fn other(word: &str) -> Option<&'static str> {
    WORDS.iter().find_map(|&(fr, en)| {
        if word == fr {
            Some(en)
        } else if word == en {
            Some(fr)
        } else {
            None
        }
    })
}

/// Translate keywords both ways; in a `SEGMENT p DE a A b` header only the
/// third and fifth words are DE / A (the files' bounds have no spaces).
fn translate(text: &str) -> String {
    let mut out = String::new();
    for line in text.split_inclusive('\n') {
        let header = line.trim_start().starts_with("SEGMENT ");
        let mut word = String::new();
        let mut index = 0;
        let flush = |word: &mut String, out: &mut String, index: &mut usize| {
            if !word.is_empty() {
                *index += 1;
                let at_bound = header && (*index == 3 || *index == 5);
                let is_bound_word = matches!(word.as_str(), "DE" | "A" | "FROM" | "TO");
                match other(word) {
                    Some(t) if !is_bound_word || at_bound => out.push_str(t),
                    _ => out.push_str(word),
                }
                word.clear();
            }
        };
        for c in line.chars() {
            if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
                word.push(c);
            } else {
                flush(&mut word, &mut out, &mut index);
                out.push(c);
            }
        }
        flush(&mut word, &mut out, &mut index);
    }
    out
}

#[test]
fn both_languages_plan_the_same_table() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cases");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        let moved = translate(&text);
        let french = text.contains("TRAJECTOIRE");
        assert_ne!(
            moved.contains("TRAJECTOIRE"),
            french,
            "{}: not translated:\n{moved}",
            p.display()
        );
        assert!(
            moved.contains(if french { " TO " } else { " A " }),
            "{moved}"
        );
        let a = plan(&text, FileId(0), &PlanConfig::default()).unwrap();
        let b = plan(&moved, FileId(0), &PlanConfig::default())
            .unwrap_or_else(|d| panic!("{}: {d:?}\n{moved}", p.display()));
        assert_eq!(a.table(), b.table(), "{}", p.display());
        assert_eq!(a.report.slowdowns, b.report.slowdowns);
        n += 1;
    }
    assert!(n >= 5);
}
