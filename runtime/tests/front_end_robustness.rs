//! The front end never panics and always ends, whatever the input: random
//! soups of LM tokens (which reach far more of the parser than random
//! bytes), random bytes, and truncations of real programs. On every input
//! it also keeps the architecture's invariants: every span (of a
//! diagnostic and of its labels) lies inside the text on character
//! boundaries; the syntax reports at most one error per token position;
//! and on text without syntax errors `lm fmt` round-trips, fr→en→fr and
//! en→fr→en giving back the text in each table.

use lm::check::CheckOptions;
use lm::diagnostic::FileId;
use lm::frontend::{compile_sources, Depth};
use lm::syntax::include::IncludeLoader;
use lm::syntax::token::Lang;
use proptest::prelude::*;

struct NoFiles;
impl IncludeLoader for NoFiles {
    fn load(&mut self, _: &str, path: &str) -> Result<(String, String), String> {
        Err(format!("{path}: not in this test"))
    }
}

const WORDS: &[&str] = &[
    "PROGRAMME",
    "PROCEDURE",
    "FONCTION",
    "EXT",
    "DEBUT",
    "FIN",
    "ENTIER",
    "REEL",
    "BOOLEEN",
    "VECTEUR",
    "TRSF",
    "REPERE",
    "FICHIER",
    "TABLEAU",
    "VAL",
    "ADR",
    "ETAT",
    "RETOUR",
    "SI",
    "ALORS",
    "SINON",
    "FINSI",
    "TANTQUE",
    "FAIRE",
    "FINFAIRE",
    "POUR",
    "JUSQUA",
    "PAS",
    "CAS",
    "FINCAS",
    "ALLERA",
    "ET",
    "OU",
    "NON",
    "VRAI",
    "FAUX",
    "ECRIRE",
    "LIRE",
    "DANS",
    "SUR",
    "VOIE",
    "REWIND",
    "LIER",
    "DELIER",
    "A",
    "DE",
    "PAR",
    "PAUSE",
    "FINPAUSE",
    "CYCLE",
    "FINCYCLE",
    "MANUEL",
    "DEPLACER",
    "VIA",
    "SUIVANT",
    "CERCLE",
    "TANGENT",
    "EN",
    "LIBRE",
    "CARTESIEN",
    "EVITANT",
    "AVEC",
    "MARGE",
    "VITESSE",
    "DUREE",
    "FREQUENCE",
    "SANS",
    "ATTENTE",
    "IMMEDIAT",
    "AXE",
    "DU",
    "ROBOT",
    "FIXER",
    "OUVRIR",
    "FERMER",
    "ECARTER",
    "PINCE",
    "ACTIONNER",
    "OUTIL",
    "ARRETER",
    "QUAND",
    "ACTIVER",
    "DESACTIVER",
    "CODEBUT",
    "COFIN",
    "ENVOYER",
    "RECEVOIR",
    "SIGNAL",
    "INCLURE",
    "CO",
    "BEGIN",
    "END",
    "IF",
    "THEN",
    "ELSE",
    "ENDIF",
    "MOVE",
    "TO",
    "NOWAIT",
    "X",
    "Y",
    "P",
    "TROU-CUBE",
    "VECT",
    "ROT",
    "TRANSLAT",
    "FZ",
    "1",
    "2.5",
    ".5",
    "1E3",
    "\"s\"",
    ":=",
    "+",
    "-",
    "*",
    "/",
    "=",
    "/=",
    "<",
    "<=",
    ">",
    ">=",
    "(",
    ")",
    "[",
    "]",
    ",",
    ";",
    ":",
    "->",
    "=>",
    "\n",
    "é",
    "@",
];

fn span_inside(text: &str, span: lm::diagnostic::Span, what: &str) {
    let (a, b) = (span.start as usize, span.end as usize);
    assert_eq!(span.file, FileId(0), "{what}: a span outside the only file");
    assert!(
        a <= b && b <= text.len(),
        "{what}: span {a}..{b} outside the text ({} bytes)",
        text.len()
    );
    assert!(
        text.is_char_boundary(a) && text.is_char_boundary(b),
        "{what}: span {a}..{b} cuts a character"
    );
}

fn tr(text: &str, lang: Lang) -> String {
    lm::fmt::translate(text, &lm::syntax::parse(text, FileId(0)), lang)
}

fn run_all(text: &str) {
    let files = vec![("t.lm".to_string(), text.to_string())];
    for depth in [Depth::Syntax, Depth::Check] {
        let c = compile_sources(&files, depth, &CheckOptions::default(), &mut NoFiles);
        for d in &c.diagnostics {
            span_inside(text, d.span, &d.message);
            for (s, m) in &d.labels {
                span_inside(text, *s, m);
            }
        }
    }
    let parsed = lm::syntax::parse(text, FileId(0));
    // At most one syntax error per token position (a missing word is
    // reported once; the lexer's reports are not echoed by the parser).
    let mut starts: Vec<u32> = parsed
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.span.start)
        .collect();
    starts.sort_unstable();
    if let Some(w) = starts.windows(2).find(|w| w[0] == w[1]) {
        let at: Vec<&str> = parsed
            .diagnostics
            .iter()
            .filter(|d| d.span.start == w[0])
            .map(|d| d.message.as_str())
            .collect();
        panic!("two syntax errors at byte {}: {at:?}", w[0]);
    }
    let fr = lm::fmt::translate(text, &parsed, Lang::Fr);
    let en = lm::fmt::translate(text, &parsed, Lang::En);
    if !parsed.diagnostics.iter().any(|d| d.is_error()) {
        assert_eq!(
            tr(&tr(&fr, Lang::En), Lang::Fr),
            fr,
            "fr→en→fr changed the text"
        );
        assert_eq!(
            tr(&tr(&en, Lang::Fr), Lang::En),
            en,
            "en→fr→en changed the text"
        );
    }
}

/// Inputs the random tests found, kept as they shrank.
#[test]
fn the_cases_proptest_found() {
    // a comment left open after `(`: the lexer's report, not the parser's
    // "expected `)`" at the same byte as well
    run_all("\u{11c0a}(co\u{1cf30}");
    run_all("PROGRAMME RETOUR PROGRAMME");
    run_all("C\u{d3}\u{1f300}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn token_soup_never_panics(words in prop::collection::vec(prop::sample::select(WORDS), 0..120)) {
        run_all(&words.join(" "));
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,300}") {
        run_all(&text);
    }
}

#[test]
fn every_prefix_of_a_real_program_is_handled() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/check");
    for name in [
        "deplacer_forms.lm",
        "english.lm",
        "parallel.lm",
        "returns.lm",
    ] {
        let text = std::fs::read_to_string(dir.join(name)).expect("golden input");
        // The whole program has no syntax error, so it also round-trips.
        assert!(!lm::syntax::parse(&text, FileId(0))
            .diagnostics
            .iter()
            .any(|d| d.is_error()));
        let mut cut = 0;
        while cut <= text.len() {
            if text.is_char_boundary(cut) {
                run_all(&text[..cut]);
            }
            cut += 7;
        }
    }
}
