//! `lm fmt`: rewrite a file wholly in one keyword table, keeping comments,
//! layout and names as written (lm.md §1, §12).
//!
//! Translation goes by the role the parser gave each keyword, so `SINON`
//! becomes `ELSE` in a SI and `OTHERWISE` in a CAS. Keywords the parser
//! could not place (inside a syntax error) fall back to their usual role.

use crate::check::builtins::Builtin;
use crate::diagnostic::{Diagnostic, FileId};
use crate::syntax::ast::{Decl, DeclItem, File, Item, Unit};
use crate::syntax::keywords::Role;
use crate::syntax::token::{Kw, Lang, TokenKind};
use crate::syntax::Parsed;
use std::collections::HashSet;

/// The table most of a file's keywords come from (French on a tie).
pub fn dominant_lang(parsed: &Parsed) -> Lang {
    let (mut fr, mut en) = (0usize, 0usize);
    for r in &parsed.roles {
        let t = &parsed.lexed.tokens[r.first as usize];
        let fr_spelling = r.role.spelling(Lang::Fr);
        let en_spelling = r.role.spelling(Lang::En);
        if fr_spelling == en_spelling {
            continue;
        }
        if en_spelling.starts_with(&t.text) {
            en += 1;
        } else {
            fr += 1;
        }
    }
    if en > fr {
        Lang::En
    } else {
        Lang::Fr
    }
}

/// Why a text was not rewritten.
#[derive(Debug, thiserror::Error)]
pub enum FmtError {
    /// Where the text does not parse, a keyword's role is a guess: a
    /// rewrite could change what the program means once fixed.
    #[error("the file has syntax errors; it is left unchanged")]
    Syntax { diagnostics: Vec<Diagnostic> },
}

/// What `lm fmt` does to one text (parsed as `file`): every keyword in
/// `lang`'s table, or the text's main table when `lang` is `None`.
pub fn rewrite(text: &str, file: FileId, lang: Option<Lang>) -> Result<String, FmtError> {
    let parsed = crate::syntax::parse(text, file);
    if !parsed.diagnostics.is_empty() {
        return Err(FmtError::Syntax {
            diagnostics: parsed.diagnostics,
        });
    }
    let lang = lang.unwrap_or_else(|| dominant_lang(&parsed));
    Ok(translate(text, &parsed, lang))
}

/// The usual role of a keyword outside any grammatical context.
fn default_role(kw: Kw) -> Role {
    match kw {
        Kw::Programme => Role::Programme,
        Kw::Procedure => Role::Procedure,
        Kw::Fonction => Role::Fonction,
        Kw::Ext => Role::Ext,
        Kw::Debut => Role::Debut,
        Kw::Fin => Role::Fin,
        Kw::Entier => Role::Entier,
        Kw::Reel => Role::Reel,
        Kw::Booleen => Role::Booleen,
        Kw::Vecteur => Role::Vecteur,
        Kw::Trsf | Kw::Transformation => Role::Trsf,
        Kw::Repere => Role::Repere,
        Kw::Fichier => Role::Fichier,
        Kw::Tableau => Role::Tableau,
        Kw::Val => Role::Val,
        Kw::Adr => Role::Adr,
        Kw::Etat => Role::Etat,
        Kw::Retour => Role::Retour,
        Kw::Si => Role::Si,
        Kw::Alors => Role::Alors,
        Kw::Sinon => Role::Sinon,
        Kw::Finsi => Role::Finsi,
        Kw::Tantque => Role::Tantque,
        Kw::Faire => Role::Faire,
        Kw::Finfaire => Role::Finfaire,
        Kw::Pour => Role::Pour,
        Kw::Jusqua => Role::JusquaStop,
        Kw::Pas => Role::Pas,
        Kw::Cas => Role::Cas,
        Kw::Fincas => Role::Fincas,
        Kw::Allera => Role::Allera,
        Kw::Et => Role::Et,
        Kw::Ou => Role::Ou,
        Kw::Non => Role::Non,
        Kw::Vrai => Role::Vrai,
        Kw::Faux => Role::Faux,
        Kw::Ecrire => Role::Ecrire,
        Kw::Lire => Role::Lire,
        Kw::Rewind => Role::Rewind,
        Kw::Lier => Role::Lier,
        Kw::Delier => Role::Delier,
        Kw::Pause => Role::Pause,
        Kw::Finpause => Role::Finpause,
        Kw::Cycle => Role::Cycle,
        Kw::Fincycle => Role::Fincycle,
        Kw::Manuel => Role::Manuel,
        Kw::Deplacer => Role::Deplacer,
        Kw::Fixer => Role::Fixer,
        Kw::Ouvrir => Role::Ouvrir,
        Kw::Fermer => Role::Fermer,
        Kw::Ecarter => Role::Ecarter,
        Kw::Actionner => Role::Actionner,
        Kw::Arreter => Role::Arreter,
        Kw::Quand => Role::Quand,
        Kw::Activer => Role::Activer,
        Kw::Desactiver => Role::Desactiver,
        Kw::Codebut => Role::Codebut,
        Kw::Cofin => Role::Cofin,
        Kw::Envoyer => Role::Envoyer,
        Kw::Recevoir => Role::Recevoir,
        Kw::Immediat => Role::Immediat,
        Kw::Sans | Kw::Nowait => Role::SansAttente,
        Kw::Inclure => Role::Inclure,
        Kw::To => Role::A,
    }
}

/// Every name the file declares: predeclared aliases with one of these
/// names are the user's and are not translated.
fn declared_names(file: &File) -> HashSet<String> {
    fn items(out: &mut HashSet<String>, items: &[DeclItem]) {
        for it in items {
            match it {
                DeclItem::Unit(u) => unit(out, u),
                DeclItem::Include(i) => items_inner(out, &i.items),
                DeclItem::Geo(_) => {}
                DeclItem::Decl(d) => match d {
                    Decl::Var { names, .. } | Decl::ExtVar { names, .. } => {
                        out.extend(names.iter().map(|n| n.text.clone()))
                    }
                    Decl::File { entries, .. } => {
                        out.extend(entries.iter().map(|e| e.name.text.clone()))
                    }
                    Decl::ExtUnit { name, .. } => {
                        out.insert(name.text.clone());
                    }
                },
            }
        }
    }
    fn items_inner(out: &mut HashSet<String>, its: &[DeclItem]) {
        items(out, its)
    }
    fn unit(out: &mut HashSet<String>, u: &Unit) {
        out.insert(u.name.text.clone());
        out.extend(u.params.iter().map(|p| p.name.text.clone()));
        items(out, &u.decls);
    }
    let mut out = HashSet::new();
    for it in &file.items {
        match it {
            Item::Unit(u) => unit(&mut out, u),
            Item::Fragment(f) => items(&mut out, &f.decls),
        }
    }
    out
}

/// The text of `parsed` (whose source is `text`) with every keyword in
/// `lang`'s table. Everything else — names, numbers, strings, comments,
/// white space — is copied byte for byte.
pub fn translate(text: &str, parsed: &Parsed, lang: Lang) -> String {
    let tokens = &parsed.lexed.tokens;
    // The replacement for each token range, by first token.
    let mut plan: Vec<Option<(usize, String)>> = vec![None; tokens.len()];
    let mut covered = vec![false; tokens.len()];
    for r in &parsed.roles {
        let (a, b) = (r.first as usize, r.last as usize);
        if b >= tokens.len() || covered[a..=b].iter().any(|c| *c) {
            continue;
        }
        for c in &mut covered[a..=b] {
            *c = true;
        }
        plan[a] = Some((b, r.role.spelling(lang).to_string()));
    }
    let declared = declared_names(&parsed.file);
    for (i, t) in tokens.iter().enumerate() {
        if covered[i] {
            continue;
        }
        match t.kind {
            TokenKind::Kw(kw) => {
                // Inside a syntax error: the keyword's usual role. The
                // built-in TRSF(…) keeps its name in both tables.
                let is_trsf_fn = kw == Kw::Trsf
                    && tokens
                        .get(i + 1)
                        .is_some_and(|n| n.is_sym(crate::syntax::token::Sym::LParen));
                if !is_trsf_fn {
                    plan[i] = Some((i, default_role(kw).spelling(lang).to_string()));
                }
            }
            TokenKind::Ident if !declared.contains(&t.text) => {
                if let Some((fr, en)) = Builtin::aliases(&t.text) {
                    let want = if lang == Lang::En { en } else { fr };
                    plan[i] = Some((i, want.to_string()));
                }
            }
            _ => {}
        }
    }
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    let mut pos = 0usize;
    let mut i = 0;
    while i < tokens.len() {
        if let Some((last, spelling)) = &plan[i] {
            let start = tokens[i].span.start as usize;
            let end = tokens[*last].span.end as usize;
            out.push_str(&text[pos..start]);
            out.push_str(spelling);
            pos = end;
            i = *last + 1;
        } else {
            i += 1;
        }
    }
    out.push_str(&text[pos..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::parse;

    fn tr(src: &str, lang: Lang) -> String {
        translate(src, &parse(src, FileId(0)), lang)
    }

    #[test]
    fn sinon_by_role() {
        let src = "SI A ALORS X := 1; SINON X := 2; FINSI;\nCAS A -> X:=1; SINON -> X:=2; FINCAS;";
        let en = tr(src, Lang::En);
        assert_eq!(
            en,
            "IF A THEN X := 1; ELSE X := 2; ENDIF;\nCASE A -> X:=1; OTHERWISE -> X:=2; ENDCASE;"
        );
        assert_eq!(tr(&en, Lang::Fr), src);
    }

    #[test]
    fn multiword_phrases_and_comments() {
        let src = "CO garde;\nDEPLACER ROBOT A P EN CARTESIEN SANS   ATTENTE; CO fin;";
        let en = tr(src, Lang::En);
        assert_eq!(en, "CO garde;\nMOVE ROBOT TO P CARTESIAN NOWAIT; CO fin;");
        assert_eq!(
            tr(&en, Lang::Fr),
            "CO garde;\nDEPLACER ROBOT A P EN CARTESIEN SANS ATTENTE; CO fin;"
        );
    }

    #[test]
    fn aliases_translate_unless_declared() {
        assert_eq!(tr("X := EN_DEPL(1);", Lang::En), "X := IN_MOTION(1);");
        assert_eq!(
            tr("PROGRAMME P; REEL TEMPS; DEBUT X := TEMPS; FIN;", Lang::En),
            "PROGRAM P; REAL TEMPS; BEGIN X := TEMPS; END;"
        );
    }
}
