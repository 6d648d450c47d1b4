//! The front end never panics and always ends, whatever the input: random
//! soups of LM tokens (which reach far more of the parser than random
//! bytes), random bytes, and truncations of real programs.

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

fn run_all(text: &str) {
    let files = vec![("t.lm".to_string(), text.to_string())];
    for depth in [Depth::Syntax, Depth::Check] {
        let c = compile_sources(&files, depth, &CheckOptions::default(), &mut NoFiles);
        for d in &c.diagnostics {
            assert!(d.span.start <= d.span.end && d.span.end as usize <= text.len());
        }
    }
    let parsed = lm::syntax::parse(text, FileId(0));
    for lang in [Lang::Fr, Lang::En] {
        let _ = lm::fmt::translate(text, &parsed, lang);
    }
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
        let mut cut = 0;
        while cut <= text.len() {
            if text.is_char_boundary(cut) {
                run_all(&text[..cut]);
            }
            cut += 7;
        }
    }
}
