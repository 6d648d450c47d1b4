//! Tokens: what the lexer produces and the parser consumes.
//!
//! Reserved words become [`TokenKind::Kw`]; contextual words (A, DE, VIA,
//! ROBOT, …) stay [`TokenKind::Ident`] and the parser recognises them where
//! the grammar expects them. Comments and white space are kept as trivia so
//! that `lm fmt` can rewrite keywords without touching layout.

use crate::diagnostic::Span;

/// A reserved word, by concept. French and English spellings of the same
/// word map to the same variant; English words whose French twin depends on
/// context (`TO`, `NOWAIT`) have their own variants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kw {
    Programme,
    Procedure,
    Fonction,
    Ext,
    Debut,
    Fin,
    Entier,
    Reel,
    Booleen,
    Vecteur,
    Trsf,
    Transformation,
    Repere,
    Fichier,
    Tableau,
    Val,
    Adr,
    Etat,
    Retour,
    Si,
    Alors,
    Sinon,
    Finsi,
    Tantque,
    Faire,
    Finfaire,
    Pour,
    Jusqua,
    Pas,
    Cas,
    Fincas,
    Allera,
    Et,
    Ou,
    Non,
    Vrai,
    Faux,
    Ecrire,
    Lire,
    Rewind,
    Lier,
    Delier,
    Pause,
    Finpause,
    Cycle,
    Fincycle,
    Manuel,
    Deplacer,
    Fixer,
    Ouvrir,
    Fermer,
    Ecarter,
    Actionner,
    Arreter,
    Quand,
    Activer,
    Desactiver,
    Codebut,
    Cofin,
    Envoyer,
    Recevoir,
    Immediat,
    Sans,
    Inclure,
    /// English `TO`: `FOR … TO` (JUSQUA) and the destination word (A).
    To,
    /// English `NOWAIT` (SANS ATTENTE).
    Nowait,
}

/// Which keyword table a word was spelled from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Lang {
    #[default]
    Fr,
    En,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sym {
    Assign,   // :=
    Plus,     // +
    Minus,    // -
    Star,     // *
    Slash,    // /
    Eq,       // =
    Ne,       // /=
    Lt,       // <
    Le,       // <=
    Gt,       // >
    Ge,       // >=
    LParen,   // (
    RParen,   // )
    LBracket, // [
    RBracket, // ]
    Comma,    // ,
    Semi,     // ;
    Colon,    // :
    Arrow,    // ->
    FatArrow, // =>
}

impl Sym {
    pub fn text(self) -> &'static str {
        match self {
            Sym::Assign => ":=",
            Sym::Plus => "+",
            Sym::Minus => "-",
            Sym::Star => "*",
            Sym::Slash => "/",
            Sym::Eq => "=",
            Sym::Ne => "/=",
            Sym::Lt => "<",
            Sym::Le => "<=",
            Sym::Gt => ">",
            Sym::Ge => ">=",
            Sym::LParen => "(",
            Sym::RParen => ")",
            Sym::LBracket => "[",
            Sym::RBracket => "]",
            Sym::Comma => ",",
            Sym::Semi => ";",
            Sym::Colon => ":",
            Sym::Arrow => "->",
            Sym::FatArrow => "=>",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TokenKind {
    Kw(Kw),
    /// A name or a contextual word; its canonical text is in [`Token::text`].
    Ident,
    Int,
    Real,
    Str,
    Sym(Sym),
    /// Something the lexer could not read (already reported).
    Error,
    Eof,
}

/// One token. `text` is canonical: upper case, accents folded, `-` inside a
/// name as `_`, for identifiers and keywords; the decoded value for strings;
/// the source text for numbers; empty for symbols (see [`Sym::text`]).
///
/// The language and the two marks share one byte (see the accessors): a
/// file has a token every three bytes or so, and this keeps a token at 40
/// bytes rather than 48.
#[derive(Clone, PartialEq)]
pub struct Token {
    pub kind: TokenKind,
    pub span: Span,
    pub text: String,
    flags: u8,
}

const FLAG_EN: u8 = 1;
const FLAG_NL_BEFORE: u8 = 2;
const FLAG_BAD: u8 = 4;

impl Token {
    pub fn new(
        kind: TokenKind,
        span: Span,
        text: String,
        lang: Lang,
        nl_before: bool,
        bad: bool,
    ) -> Token {
        let flags = if lang == Lang::En { FLAG_EN } else { 0 }
            | if nl_before { FLAG_NL_BEFORE } else { 0 }
            | if bad { FLAG_BAD } else { 0 };
        Token {
            kind,
            span,
            text,
            flags,
        }
    }

    /// The table a keyword was spelled from (`Fr` for other tokens).
    pub fn lang(&self) -> Lang {
        if self.flags & FLAG_EN != 0 {
            Lang::En
        } else {
            Lang::Fr
        }
    }

    /// A line break stands between this token and the previous one.
    pub fn nl_before(&self) -> bool {
        self.flags & FLAG_NL_BEFORE != 0
    }

    /// The lexer already reported this token as malformed.
    pub fn bad(&self) -> bool {
        self.flags & FLAG_BAD != 0
    }

    pub fn is_kw(&self, kw: Kw) -> bool {
        self.kind == TokenKind::Kw(kw)
    }

    pub fn is_sym(&self, sym: Sym) -> bool {
        self.kind == TokenKind::Sym(sym)
    }

    /// The canonical text, or the symbol's spelling.
    pub fn spelling(&self) -> &str {
        match self.kind {
            TokenKind::Sym(s) => s.text(),
            _ => &self.text,
        }
    }

    /// A contextual word: an identifier whose canonical text is `word`.
    pub fn is_word(&self, word: &str) -> bool {
        self.kind == TokenKind::Ident && self.text == word
    }
}

/// Non-token text between tokens: white space or a `CO … ;` comment.
#[derive(Clone, Debug, PartialEq)]
pub struct Trivia {
    pub span: Span,
    pub is_comment: bool,
}

impl std::fmt::Debug for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Token")
            .field("kind", &self.kind)
            .field("span", &self.span)
            .field("text", &self.text)
            .field("lang", &self.lang())
            .field("nl_before", &self.nl_before())
            .field("bad", &self.bad())
            .finish()
    }
}
