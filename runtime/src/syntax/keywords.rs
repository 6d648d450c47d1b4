//! The two keyword tables (lm.md §1, §12) and the roles keywords play.
//!
//! A [`Role`] is a keyword in its grammatical place: `SINON` of a `SI` is
//! `ELSE` but `SINON` of a `CAS` is `OTHERWISE`; `DE` of a relative move is
//! `BY` but `DE` of `DELIER` is `FROM`. The parser records the role of every
//! keyword it consumes, so `lm fmt` can translate by role, never by guess.

use super::token::{Kw, Lang};

/// Canonical form of a word: upper case, accents folded, `-` as `_`.
pub fn fold(word: &str) -> String {
    if word.is_ascii() {
        // The common case, without per-character Unicode case mapping.
        let mut out = word.to_ascii_uppercase();
        if out.contains('-') {
            out = out.replace('-', "_");
        }
        return out;
    }
    let mut out = String::with_capacity(word.len());
    for c in word.chars() {
        let base = match c {
            'à' | 'â' | 'ä' | 'á' | 'À' | 'Â' | 'Ä' | 'Á' => 'A',
            'é' | 'è' | 'ê' | 'ë' | 'É' | 'È' | 'Ê' | 'Ë' => 'E',
            'î' | 'ï' | 'í' | 'Î' | 'Ï' | 'Í' => 'I',
            'ô' | 'ö' | 'ó' | 'Ô' | 'Ö' | 'Ó' => 'O',
            'ù' | 'û' | 'ü' | 'ú' | 'Ù' | 'Û' | 'Ü' | 'Ú' => 'U',
            'ç' | 'Ç' => 'C',
            'ÿ' | 'Ÿ' => 'Y',
            '-' => '_',
            c => c,
        };
        for u in base.to_uppercase() {
            out.push(u);
        }
    }
    out
}

/// The reserved words of both tables, folded, with their concept.
const RESERVED: &[(&str, Kw, Lang)] = &[
    ("PROGRAMME", Kw::Programme, Lang::Fr),
    ("PROCEDURE", Kw::Procedure, Lang::Fr),
    ("FONCTION", Kw::Fonction, Lang::Fr),
    ("EXT", Kw::Ext, Lang::Fr),
    ("DEBUT", Kw::Debut, Lang::Fr),
    ("FIN", Kw::Fin, Lang::Fr),
    ("ENTIER", Kw::Entier, Lang::Fr),
    ("REEL", Kw::Reel, Lang::Fr),
    ("BOOLEEN", Kw::Booleen, Lang::Fr),
    ("VECTEUR", Kw::Vecteur, Lang::Fr),
    ("TRSF", Kw::Trsf, Lang::Fr),
    ("TRANSFORMATION", Kw::Transformation, Lang::Fr),
    ("REPERE", Kw::Repere, Lang::Fr),
    ("FICHIER", Kw::Fichier, Lang::Fr),
    ("TABLEAU", Kw::Tableau, Lang::Fr),
    ("VAL", Kw::Val, Lang::Fr),
    ("ADR", Kw::Adr, Lang::Fr),
    ("ETAT", Kw::Etat, Lang::Fr),
    ("RETOUR", Kw::Retour, Lang::Fr),
    ("SI", Kw::Si, Lang::Fr),
    ("ALORS", Kw::Alors, Lang::Fr),
    ("SINON", Kw::Sinon, Lang::Fr),
    ("FINSI", Kw::Finsi, Lang::Fr),
    ("TANTQUE", Kw::Tantque, Lang::Fr),
    ("FAIRE", Kw::Faire, Lang::Fr),
    ("FINFAIRE", Kw::Finfaire, Lang::Fr),
    ("POUR", Kw::Pour, Lang::Fr),
    ("JUSQUA", Kw::Jusqua, Lang::Fr),
    ("PAS", Kw::Pas, Lang::Fr),
    ("CAS", Kw::Cas, Lang::Fr),
    ("FINCAS", Kw::Fincas, Lang::Fr),
    ("ALLERA", Kw::Allera, Lang::Fr),
    ("ET", Kw::Et, Lang::Fr),
    ("OU", Kw::Ou, Lang::Fr),
    ("NON", Kw::Non, Lang::Fr),
    ("VRAI", Kw::Vrai, Lang::Fr),
    ("FAUX", Kw::Faux, Lang::Fr),
    ("ECRIRE", Kw::Ecrire, Lang::Fr),
    ("LIRE", Kw::Lire, Lang::Fr),
    ("REWIND", Kw::Rewind, Lang::Fr),
    ("LIER", Kw::Lier, Lang::Fr),
    ("DELIER", Kw::Delier, Lang::Fr),
    ("PAUSE", Kw::Pause, Lang::Fr),
    ("FINPAUSE", Kw::Finpause, Lang::Fr),
    ("CYCLE", Kw::Cycle, Lang::Fr),
    ("FINCYCLE", Kw::Fincycle, Lang::Fr),
    ("MANUEL", Kw::Manuel, Lang::Fr),
    ("DEPLACER", Kw::Deplacer, Lang::Fr),
    ("FIXER", Kw::Fixer, Lang::Fr),
    ("OUVRIR", Kw::Ouvrir, Lang::Fr),
    ("FERMER", Kw::Fermer, Lang::Fr),
    ("ECARTER", Kw::Ecarter, Lang::Fr),
    ("ACTIONNER", Kw::Actionner, Lang::Fr),
    ("ARRETER", Kw::Arreter, Lang::Fr),
    ("QUAND", Kw::Quand, Lang::Fr),
    ("ACTIVER", Kw::Activer, Lang::Fr),
    ("DESACTIVER", Kw::Desactiver, Lang::Fr),
    ("CODEBUT", Kw::Codebut, Lang::Fr),
    ("COFIN", Kw::Cofin, Lang::Fr),
    ("ENVOYER", Kw::Envoyer, Lang::Fr),
    ("RECEVOIR", Kw::Recevoir, Lang::Fr),
    ("IMMEDIAT", Kw::Immediat, Lang::Fr),
    ("SANS", Kw::Sans, Lang::Fr),
    ("INCLURE", Kw::Inclure, Lang::Fr),
    // English twins. PAUSE, CYCLE, REWIND, PROCEDURE, VIA, CO are spelled alike.
    ("PROGRAM", Kw::Programme, Lang::En),
    ("FUNCTION", Kw::Fonction, Lang::En),
    ("EXTERNAL", Kw::Ext, Lang::En),
    ("BEGIN", Kw::Debut, Lang::En),
    ("END", Kw::Fin, Lang::En),
    ("INTEGER", Kw::Entier, Lang::En),
    ("REAL", Kw::Reel, Lang::En),
    ("BOOLEAN", Kw::Booleen, Lang::En),
    ("VECTOR", Kw::Vecteur, Lang::En),
    ("TRANSFORM", Kw::Trsf, Lang::En),
    ("FRAME", Kw::Repere, Lang::En),
    ("FILE", Kw::Fichier, Lang::En),
    ("ARRAY", Kw::Tableau, Lang::En),
    ("VALUE", Kw::Val, Lang::En),
    ("REF", Kw::Adr, Lang::En),
    ("STATE", Kw::Etat, Lang::En),
    ("RETURN", Kw::Retour, Lang::En),
    ("IF", Kw::Si, Lang::En),
    ("THEN", Kw::Alors, Lang::En),
    ("ELSE", Kw::Sinon, Lang::En),
    ("OTHERWISE", Kw::Sinon, Lang::En),
    ("ENDIF", Kw::Finsi, Lang::En),
    ("WHILE", Kw::Tantque, Lang::En),
    ("DO", Kw::Faire, Lang::En),
    ("ENDDO", Kw::Finfaire, Lang::En),
    ("FOR", Kw::Pour, Lang::En),
    ("TO", Kw::To, Lang::En),
    ("UNTIL", Kw::Jusqua, Lang::En),
    ("STEP", Kw::Pas, Lang::En),
    ("CASE", Kw::Cas, Lang::En),
    ("ENDCASE", Kw::Fincas, Lang::En),
    ("GOTO", Kw::Allera, Lang::En),
    ("AND", Kw::Et, Lang::En),
    ("OR", Kw::Ou, Lang::En),
    ("NOT", Kw::Non, Lang::En),
    ("TRUE", Kw::Vrai, Lang::En),
    ("FALSE", Kw::Faux, Lang::En),
    ("WRITE", Kw::Ecrire, Lang::En),
    ("READ", Kw::Lire, Lang::En),
    ("AFFIX", Kw::Lier, Lang::En),
    ("UNFIX", Kw::Delier, Lang::En),
    ("ENDPAUSE", Kw::Finpause, Lang::En),
    ("ENDCYCLE", Kw::Fincycle, Lang::En),
    ("MANUAL", Kw::Manuel, Lang::En),
    ("MOVE", Kw::Deplacer, Lang::En),
    ("SET", Kw::Fixer, Lang::En),
    ("OPEN", Kw::Ouvrir, Lang::En),
    ("CLOSE", Kw::Fermer, Lang::En),
    ("SPREAD", Kw::Ecarter, Lang::En),
    ("ACTUATE", Kw::Actionner, Lang::En),
    ("STOP", Kw::Arreter, Lang::En),
    ("WHEN", Kw::Quand, Lang::En),
    ("ENABLE", Kw::Activer, Lang::En),
    ("DISABLE", Kw::Desactiver, Lang::En),
    ("COBEGIN", Kw::Codebut, Lang::En),
    ("COEND", Kw::Cofin, Lang::En),
    ("SEND", Kw::Envoyer, Lang::En),
    ("RECEIVE", Kw::Recevoir, Lang::En),
    ("IMMEDIATE", Kw::Immediat, Lang::En),
    ("NOWAIT", Kw::Nowait, Lang::En),
    ("INCLUDE", Kw::Inclure, Lang::En),
];

/// Every reserved word of both tables, folded, with its concept and table
/// (the editors' grammar is generated from this, `editors/`).
pub fn reserved_words() -> &'static [(&'static str, Kw, Lang)] {
    RESERVED
}

/// Every reserved word of both tables, folded, with its table (`lm repl`
/// completes them).
pub fn spellings() -> impl Iterator<Item = (&'static str, Lang)> {
    RESERVED.iter().map(|&(w, _, l)| (w, l))
}

/// The reserved word spelled `folded`, if it is one.
pub fn reserved(folded: &str) -> Option<(Kw, Lang)> {
    // Every reserved word is 2 to 14 letters A-Z, so a word packs into a
    // u128 key (letters are never 0, so keys of different lengths differ)
    // and the look-up is a binary search over integers: no hashing, no
    // string comparison. The lexer asks for every word of the program.
    type Table = Vec<(u128, Kw, Lang)>;
    static TABLE: std::sync::OnceLock<Table> = std::sync::OnceLock::new();
    let key = pack_word(folded.as_bytes())?;
    let table = TABLE.get_or_init(|| {
        let mut t: Table = RESERVED
            .iter()
            .filter_map(|&(w, k, l)| Some((pack_word(w.as_bytes())?, k, l)))
            .collect();
        t.sort_by_key(|e| e.0);
        t
    });
    let i = table.binary_search_by_key(&key, |e| e.0).ok()?;
    Some((table[i].1, table[i].2))
}

/// The key of a word that could be reserved (2 to 14 letters A-Z).
fn pack_word(w: &[u8]) -> Option<u128> {
    if !(2..=14).contains(&w.len()) {
        return None;
    }
    let mut key = 0u128;
    for &b in w {
        if !b.is_ascii_uppercase() {
            return None;
        }
        key = key << 8 | u128::from(b);
    }
    Some(key)
}

/// A keyword in its grammatical place, with its spelling in each table.
/// Multi-word spellings (`SANS ATTENTE`) cover several tokens.
macro_rules! roles {
    ($($(#[$doc:meta])* $name:ident => $fr:literal, $en:literal;)*) => {
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Role { $($(#[$doc])* $name),* }

        impl Role {
            /// The spelling of this role in `lang`'s table.
            pub fn spelling(self, lang: Lang) -> &'static str {
                match (self, lang) {
                    $((Role::$name, Lang::Fr) => $fr, (Role::$name, Lang::En) => $en,)*
                }
            }

            pub const ALL: &'static [Role] = &[$(Role::$name),*];
        }
    };
}

roles! {
    Programme => "PROGRAMME", "PROGRAM";
    Procedure => "PROCEDURE", "PROCEDURE";
    Fonction => "FONCTION", "FUNCTION";
    Ext => "EXT", "EXTERNAL";
    Debut => "DEBUT", "BEGIN";
    Fin => "FIN", "END";
    Entier => "ENTIER", "INTEGER";
    Reel => "REEL", "REAL";
    Booleen => "BOOLEEN", "BOOLEAN";
    Vecteur => "VECTEUR", "VECTOR";
    Trsf => "TRSF", "TRANSFORM";
    Repere => "REPERE", "FRAME";
    Fichier => "FICHIER", "FILE";
    Entree => "ENTREE", "INPUT";
    Sortie => "SORTIE", "OUTPUT";
    Tableau => "TABLEAU", "ARRAY";
    Val => "VAL", "VALUE";
    Adr => "ADR", "REF";
    Etat => "ETAT", "STATE";
    Retour => "RETOUR", "RETURN";
    Si => "SI", "IF";
    Alors => "ALORS", "THEN";
    Sinon => "SINON", "ELSE";
    Finsi => "FINSI", "ENDIF";
    Tantque => "TANTQUE", "WHILE";
    Faire => "FAIRE", "DO";
    Finfaire => "FINFAIRE", "ENDDO";
    Pour => "POUR", "FOR";
    JusquaFor => "JUSQUA", "TO";
    Pas => "PAS", "STEP";
    Cas => "CAS", "CASE";
    SinonCas => "SINON", "OTHERWISE";
    Fincas => "FINCAS", "ENDCASE";
    Allera => "ALLERA", "GOTO";
    Et => "ET", "AND";
    Ou => "OU", "OR";
    Non => "NON", "NOT";
    Vrai => "VRAI", "TRUE";
    Faux => "FAUX", "FALSE";
    Ecrire => "ECRIRE", "WRITE";
    Lire => "LIRE", "READ";
    Dans => "DANS", "IN";
    SurVoie => "SUR VOIE", "ON CHANNEL";
    Rewind => "REWIND", "REWIND";
    Lier => "LIER", "AFFIX";
    /// `A` of LIER, ENVOYER, a destination, ECARTER, FIXER VITESSE.
    A => "A", "TO";
    /// `PAR` of LIER.
    ParLier => "PAR", "BY";
    Delier => "DELIER", "UNFIX";
    /// `DE` of DELIER, RECEVOIR.
    DeFrom => "DE", "FROM";
    /// `DE` of a relative move or opening.
    DeBy => "DE", "BY";
    Pause => "PAUSE", "PAUSE";
    Finpause => "FINPAUSE", "ENDPAUSE";
    Cycle => "CYCLE", "CYCLE";
    Fincycle => "FINCYCLE", "ENDCYCLE";
    Manuel => "MANUEL", "MANUAL";
    Deplacer => "DEPLACER", "MOVE";
    Immediat => "IMMEDIAT", "IMMEDIATE";
    Via => "VIA", "VIA";
    /// `[EN] LIBRE`: `lm fmt` writes the thesis' usual form with `EN`.
    EnLibre => "EN LIBRE", "FREE";
    /// `[EN] CARTESIEN`, written with `EN` by `lm fmt`.
    EnCartesien => "EN CARTESIEN", "CARTESIAN";
    EnEvitant => "EN EVITANT", "AVOIDING";
    AvecMarge => "AVEC MARGE", "WITH MARGIN";
    Suivant => "SUIVANT", "ALONG";
    Cercle => "CERCLE", "CIRCLE";
    Tangent => "TANGENT", "TANGENT";
    ParCercle => "PAR", "THROUGH";
    AvecVitesse => "AVEC VITESSE", "WITH SPEED";
    AvecDuree => "AVEC DUREE", "WITH DURATION";
    AvecFrequence => "AVEC FREQUENCE", "WITH FREQUENCY";
    /// `AVEC` before the parameter list of ACTIONNER.
    Avec => "AVEC", "WITH";
    JusquaStop => "JUSQUA", "UNTIL";
    SansAttente => "SANS ATTENTE", "NOWAIT";
    Axe => "AXE", "AXIS";
    Du => "DU", "OF";
    Robot => "ROBOT", "ROBOT";
    Fixer => "FIXER", "SET";
    Vitesse => "VITESSE", "SPEED";
    Ouvrir => "OUVRIR", "OPEN";
    Fermer => "FERMER", "CLOSE";
    Ecarter => "ECARTER", "SPREAD";
    Pince => "PINCE", "GRIPPER";
    Actionner => "ACTIONNER", "ACTUATE";
    Outil => "OUTIL", "TOOL";
    Arreter => "ARRETER", "STOP";
    Quand => "QUAND", "WHEN";
    Activer => "ACTIVER", "ENABLE";
    Desactiver => "DESACTIVER", "DISABLE";
    Codebut => "CODEBUT", "COBEGIN";
    Cofin => "COFIN", "COEND";
    Envoyer => "ENVOYER", "SEND";
    Recevoir => "RECEVOIR", "RECEIVE";
    Signal => "SIGNAL", "SIGNAL";
    Inclure => "INCLURE", "INCLUDE";
    // LM-GEO (lm-geo.md): contextual words of `.lmg` programs.
    Objet => "OBJET", "OBJECT";
    LieA => "LIE A", "AFFIXED TO";
    Cellule => "CELLULE", "CELL";
    Situation => "SITUATION", "SITUATION";
    Finsituation => "FINSITUATION", "ENDSITUATION";
    Assemblage => "ASSEMBLAGE", "ASSEMBLY";
    Selon => "SELON", "USING";
    /// `DE` between an entity and its object.
    DeOf => "DE", "OF";
    EstContre => "EST-CONTRE", "AGAINST";
    EstParalleleA => "EST-PARALLELE-A", "PARALLEL-TO";
    EstAligneAvec => "EST-ALIGNE-AVEC", "ALIGNED-WITH";
    EstSur => "EST-SUR", "ON";
    PourRealiser => "POUR REALISER", "TO ACHIEVE";
    Realiser => "REALISER", "ACHIEVE";
}

/// Contextual words, folded, in both tables: the parser accepts either
/// spelling where the grammar expects the word.
pub mod word {
    pub const A: &[&str] = &["A"];
    pub const DE: &[&str] = &["DE"];
    pub const BY: &[&str] = &["BY"];
    pub const FROM: &[&str] = &["FROM"];
    pub const PAR: &[&str] = &["PAR"];
    pub const THROUGH: &[&str] = &["THROUGH"];
    pub const DANS: &[&str] = &["DANS", "IN"];
    pub const SUR: &[&str] = &["SUR", "ON"];
    pub const VOIE: &[&str] = &["VOIE", "CHANNEL"];
    pub const VIA: &[&str] = &["VIA"];
    pub const EN: &[&str] = &["EN"];
    pub const LIBRE: &[&str] = &["LIBRE", "FREE"];
    pub const CARTESIEN: &[&str] = &["CARTESIEN", "CARTESIAN"];
    pub const EVITANT: &[&str] = &["EVITANT"];
    pub const AVOIDING: &[&str] = &["AVOIDING"];
    pub const AVEC: &[&str] = &["AVEC", "WITH"];
    pub const MARGE: &[&str] = &["MARGE", "MARGIN"];
    pub const SUIVANT: &[&str] = &["SUIVANT", "ALONG"];
    pub const CERCLE: &[&str] = &["CERCLE", "CIRCLE"];
    pub const TANGENT: &[&str] = &["TANGENT"];
    pub const VITESSE: &[&str] = &["VITESSE", "SPEED"];
    pub const DUREE: &[&str] = &["DUREE", "DURATION"];
    pub const FREQUENCE: &[&str] = &["FREQUENCE", "FREQUENCY"];
    pub const ATTENTE: &[&str] = &["ATTENTE"];
    pub const AXE: &[&str] = &["AXE", "AXIS"];
    pub const DU: &[&str] = &["DU", "OF"];
    pub const ROBOT: &[&str] = &["ROBOT"];
    pub const PINCE: &[&str] = &["PINCE", "GRIPPER"];
    pub const OUTIL: &[&str] = &["OUTIL", "TOOL"];
    pub const SIGNAL: &[&str] = &["SIGNAL"];
    pub const ENTREE: &[&str] = &["ENTREE", "INPUT"];
    pub const SORTIE: &[&str] = &["SORTIE", "OUTPUT"];
    // LM-GEO
    pub const OBJET: &[&str] = &["OBJET", "OBJECT"];
    pub const LIE: &[&str] = &["LIE", "AFFIXED"];
    pub const CELLULE: &[&str] = &["CELLULE", "CELL"];
    pub const SITUATION: &[&str] = &["SITUATION"];
    pub const FINSITUATION: &[&str] = &["FINSITUATION", "ENDSITUATION"];
    pub const ASSEMBLAGE: &[&str] = &["ASSEMBLAGE", "ASSEMBLY"];
    pub const SELON: &[&str] = &["SELON", "USING"];
    pub const OF: &[&str] = &["DE", "OF"];
    pub const REALISER: &[&str] = &["REALISER", "ACHIEVE"];
    pub const CONTRE: &[&str] = &["EST_CONTRE", "AGAINST"];
    pub const PARALLELE: &[&str] = &["EST_PARALLELE_A", "PARALLEL_TO"];
    pub const ALIGNE: &[&str] = &["EST_ALIGNE_AVEC", "ALIGNED_WITH"];
    pub const SUR_POINT: &[&str] = &["EST_SUR", "ON"];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fold_handles_accents_case_and_dashes() {
        assert_eq!(fold("Réel"), "REEL");
        assert_eq!(fold("trou-cube"), "TROU_CUBE");
        assert_eq!(fold("ARRÊTER"), "ARRETER");
    }

    #[test]
    fn every_reserved_word_is_found() {
        for &(w, k, l) in RESERVED {
            assert_eq!(reserved(w), Some((k, l)), "{w}");
        }
        assert_eq!(reserved("FINSI"), Some((Kw::Finsi, Lang::Fr)));
        assert_eq!(reserved("FINS"), None);
        assert_eq!(reserved("FINSIX"), None);
        assert_eq!(reserved("FIN_SI"), None);
        assert_eq!(reserved("X"), None);
        assert_eq!(reserved("TRANSFORMATIONS"), None);
        assert_eq!(reserved("ENDIF"), Some((Kw::Finsi, Lang::En)));
        assert_eq!(reserved("ROBOT"), None);
    }

    #[test]
    fn no_english_spelling_is_french_reserved_with_another_meaning() {
        for (w, k, l) in RESERVED {
            if *l == Lang::En {
                if let Some((k2, Lang::Fr)) = reserved(w) {
                    assert_eq!(*k, k2, "{w}");
                }
            }
        }
    }
}
