//! The lexer: source text to tokens and trivia (lm.md §1).
//!
//! It never fails: what it cannot read becomes an [`TokenKind::Error`] token
//! and a diagnostic, and lexing goes on.

use super::keywords::{fold, reserved};
use super::token::{Kw, Lang, Sym, Token, TokenKind, Trivia};
use crate::diagnostic::{Diagnostic, FileId, Span};

/// The result of lexing one file. `tokens` ends with exactly one `Eof`.
/// `trivia` lies between tokens, in source order; together they cover
/// the whole text.
#[derive(Clone, Debug, Default)]
pub struct Lexed {
    pub tokens: Vec<Token>,
    pub trivia: Vec<Trivia>,
    pub diagnostics: Vec<Diagnostic>,
}

fn is_ident_start(c: char) -> bool {
    c.is_alphabetic()
}

fn is_ident_continue(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

pub fn lex(text: &str, file: FileId) -> Lexed {
    let mut lx = Lexer {
        text,
        pos: 0,
        file,
        // Dense LM has about one token per three bytes (the 20,000-line
        // bench: 152,000 tokens in 444 kB). Reserve for one per two bytes:
        // a regrowth copies every token, while reserved pages that are
        // never written cost nothing.
        out: Lexed {
            tokens: Vec::with_capacity(text.len() / 2 + 1),
            trivia: Vec::with_capacity(text.len() / 2 + 1),
            diagnostics: Vec::new(),
        },
        nl: false,
        bad: false,
    };
    lx.run();
    lx.out
}

struct Lexer<'a> {
    text: &'a str,
    pos: usize,
    file: FileId,
    out: Lexed,
    /// A line break was seen since the last token.
    nl: bool,
    /// The token being lexed has been reported.
    bad: bool,
}

impl Lexer<'_> {
    fn peek(&self) -> Option<char> {
        // ASCII without UTF-8 decoding: nearly every byte of LM is ASCII.
        match self.text.as_bytes().get(self.pos) {
            None => None,
            Some(&b) if b < 0x80 => Some(b as char),
            Some(_) => self.text[self.pos..].chars().next(),
        }
    }

    fn peek_at(&self, n: usize) -> Option<char> {
        self.text[self.pos..].chars().nth(n)
    }

    fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        Some(c)
    }

    fn span(&self, start: usize) -> Span {
        Span::new(self.file, start, self.pos)
    }

    fn push(&mut self, kind: TokenKind, start: usize, text: String, lang: Lang) {
        let span = self.span(start);
        let nl_before = std::mem::take(&mut self.nl);
        let bad = std::mem::take(&mut self.bad);
        self.out
            .tokens
            .push(Token::new(kind, span, text, lang, nl_before, bad));
    }

    fn error(&mut self, span: Span, msg: impl Into<String>) {
        self.bad = true;
        self.out.diagnostics.push(Diagnostic::error(span, msg));
    }

    /// A run of white space (the character at `start` is one).
    fn white_space(&mut self, start: usize) {
        let bytes = self.text.as_bytes();
        loop {
            match bytes.get(self.pos) {
                Some(b'\n') => {
                    self.nl = true;
                    self.pos += 1;
                }
                // The ASCII white space of `char::is_whitespace`.
                Some(b' ' | b'\t' | b'\r' | 0x0b | 0x0c) => self.pos += 1,
                Some(b) if *b >= 0x80 && self.peek().is_some_and(char::is_whitespace) => {
                    self.bump();
                }
                _ => break,
            }
        }
        self.out.trivia.push(Trivia {
            span: self.span(start),
            is_comment: false,
        });
    }

    fn trivia(&mut self, start: usize, is_comment: bool) {
        if self.text[start..self.pos].contains('\n') {
            self.nl = true;
        }
        self.out.trivia.push(Trivia {
            span: self.span(start),
            is_comment,
        });
    }

    fn run(&mut self) {
        // Dispatch on the byte: nearly all of LM is ASCII, and only a
        // non-ASCII byte pays for decoding its character.
        let bytes = self.text.as_bytes();
        while let Some(&b) = bytes.get(self.pos) {
            let start = self.pos;
            match b {
                b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c => self.white_space(start),
                b'A'..=b'Z' | b'a'..=b'z' => self.word(start),
                b'0'..=b'9' => self.number(start),
                b'.' if bytes.get(start + 1).is_some_and(u8::is_ascii_digit) => self.number(start),
                b'"' => self.string(start),
                0..=0x7f => self.symbol(start, char::from(b)),
                _ => {
                    let Some(c) = self.text[start..].chars().next() else {
                        break;
                    };
                    if c.is_whitespace() {
                        self.white_space(start);
                    } else if c == '\u{feff}' && start == 0 {
                        // A UTF-8 byte-order mark some editors write: trivia,
                        // so `lm fmt` keeps it byte for byte.
                        self.pos += c.len_utf8();
                        self.trivia(start, false);
                    } else if is_ident_start(c) {
                        self.word(start);
                    } else {
                        self.symbol(start, c);
                    }
                }
            }
        }
        let end = self.text.len();
        self.out.tokens.push(Token::new(
            TokenKind::Eof,
            Span::new(self.file, end, end),
            String::new(),
            Lang::Fr,
            true,
            false,
        ));
    }

    /// A name, a keyword, or a `CO … ;` comment.
    fn word(&mut self, start: usize) {
        let bytes = self.text.as_bytes();
        let mut ascii = bytes[start].is_ascii();
        loop {
            loop {
                match bytes.get(self.pos) {
                    Some(b) if b.is_ascii_alphanumeric() || *b == b'_' => self.pos += 1,
                    Some(b) if *b >= 0x80 && self.peek().is_some_and(is_ident_continue) => {
                        ascii = false;
                        self.bump();
                    }
                    _ => break,
                }
            }
            // `TROU-CUBE`: a dash between a name character and a letter
            // continues the name (lm.md §1).
            if self.peek() == Some('-') && self.peek_at(1).is_some_and(char::is_alphabetic) {
                self.bump();
                continue;
            }
            break;
        }
        let raw = &self.text[start..self.pos];
        let folded = if ascii { fold_ascii(raw) } else { fold(raw) };
        if folded == "CO" {
            self.comment(start);
            return;
        }
        match reserved(&folded) {
            Some((kw, lang)) => self.push(TokenKind::Kw(kw), start, folded, lang),
            None => self.push(TokenKind::Ident, start, folded, Lang::Fr),
        }
    }

    fn comment(&mut self, start: usize) {
        // the word `CO` as written (`CÓ` folds to it and is three bytes)
        let word_end = self.pos;
        match self.text[self.pos..].find(';') {
            Some(i) => {
                self.pos += i + 1;
                self.trivia(start, true);
            }
            None => {
                self.pos = self.text.len();
                let span = Span::new(self.file, start, word_end);
                self.error(span, "comment not closed: `CO` needs a `;` to end it");
                self.trivia(start, true);
            }
        }
    }

    fn digits(&mut self) -> usize {
        let s = self.pos;
        let bytes = self.text.as_bytes();
        while bytes.get(self.pos).is_some_and(u8::is_ascii_digit) {
            self.pos += 1;
        }
        self.pos - s
    }

    fn number(&mut self, start: usize) {
        let mut is_real = false;
        self.digits();
        if self.peek() == Some('.') {
            is_real = true;
            self.bump();
            self.digits();
        }
        if matches!(self.peek(), Some('e' | 'E')) {
            let save = self.pos;
            self.bump();
            if matches!(self.peek(), Some('+' | '-')) {
                self.bump();
            }
            if self.digits() == 0 {
                // `2E` or `2E+`: not an exponent; leave the letter to the next token.
                self.pos = save;
            } else {
                is_real = true;
            }
        }
        let raw = self.text[start..self.pos].to_string();
        if self.peek().is_some_and(is_ident_start) {
            // `12ab`: a number glued to a name.
            while self.peek().is_some_and(is_ident_continue) {
                self.bump();
            }
            let span = self.span(start);
            self.error(
                span,
                format!("malformed number `{}`", &self.text[start..self.pos]),
            );
            self.push(TokenKind::Error, start, raw, Lang::Fr);
            return;
        }
        if is_real {
            // Without an exponent, fewer than 300 digits cannot exceed
            // f64::MAX (about 1.8e308): only longer or exponent forms are
            // parsed here (the parser reads the value).
            let may_overflow = raw.len() >= 300 || raw.contains(['e', 'E']);
            if may_overflow && !raw.parse::<f64>().unwrap_or(f64::INFINITY).is_finite() {
                let span = self.span(start);
                self.error(span, format!("real constant `{raw}` is too large"));
            }
            self.push(TokenKind::Real, start, raw, Lang::Fr);
        } else {
            // 18 digits always fit in an i64.
            if raw.len() > 18 && raw.parse::<i64>().is_err() {
                let span = self.span(start);
                self.error(
                    span,
                    format!("integer constant `{raw}` does not fit in 64 bits (at most 9223372036854775807); write it as a REEL with a point"),
                );
            }
            self.push(TokenKind::Int, start, raw, Lang::Fr);
        }
    }

    fn string(&mut self, start: usize) {
        self.bump();
        let mut value = String::new();
        loop {
            match self.bump() {
                Some('"') => {
                    if self.peek() == Some('"') {
                        self.bump();
                        value.push('"');
                    } else {
                        break;
                    }
                }
                Some('\n') | None => {
                    // Strings do not span lines: stop at the line end so one
                    // missing quote does not swallow the rest of the file.
                    if self.text[..self.pos].ends_with('\n') {
                        self.pos -= 1;
                    }
                    let span = self.span(start);
                    self.error(
                        span,
                        "string not closed: expected `\"` before the end of the line",
                    );
                    break;
                }
                Some(c) => value.push(c),
            }
        }
        self.push(TokenKind::Str, start, value, Lang::Fr);
    }

    fn symbol(&mut self, start: usize, c: char) {
        self.bump();
        let next = self.peek();
        let two = |s: Sym, this: &mut Self| {
            this.bump();
            s
        };
        let sym = match (c, next) {
            (':', Some('=')) => two(Sym::Assign, self),
            ('/', Some('=')) => two(Sym::Ne, self),
            ('<', Some('=')) => two(Sym::Le, self),
            ('>', Some('=')) => two(Sym::Ge, self),
            ('-', Some('>')) => two(Sym::Arrow, self),
            ('=', Some('>')) => two(Sym::FatArrow, self),
            (':', _) => Sym::Colon,
            ('/', _) => Sym::Slash,
            ('<', _) => Sym::Lt,
            ('>', _) => Sym::Gt,
            ('-', _) => Sym::Minus,
            ('=', _) => Sym::Eq,
            ('+', _) => Sym::Plus,
            ('*', _) => Sym::Star,
            ('(', _) => Sym::LParen,
            (')', _) => Sym::RParen,
            ('[', _) => Sym::LBracket,
            (']', _) => Sym::RBracket,
            (',', _) => Sym::Comma,
            (';', _) => Sym::Semi,
            _ => {
                let span = self.span(start);
                self.error(span, format!("unexpected character `{c}`"));
                self.push(TokenKind::Error, start, c.to_string(), Lang::Fr);
                return;
            }
        };
        // A symbol's text is its kind: no allocation.
        self.push(TokenKind::Sym(sym), start, String::new(), Lang::Fr);
    }
}

/// [`fold`] of a word of ASCII letters, digits, `_` and `-`, in one pass
/// (the lexer folds every word of the program).
fn fold_ascii(raw: &str) -> String {
    let mut out = String::with_capacity(raw.len());
    out.extend(raw.bytes().map(|b| match b {
        b'-' => '_',
        b => char::from(b.to_ascii_uppercase()),
    }));
    out
}

/// Is this keyword one that the English table spells differently? Used to
/// decide a unit's language from its first keyword.
pub fn kw_has_distinct_english(kw: Kw) -> bool {
    !matches!(kw, Kw::Procedure | Kw::Pause | Kw::Cycle | Kw::Rewind)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<(TokenKind, String)> {
        lex(src, FileId(0))
            .tokens
            .into_iter()
            .map(|t| (t.kind, t.spelling().to_string()))
            .collect()
    }

    #[test]
    fn dash_joins_names_but_not_numbers() {
        let k = kinds("TROU-CUBE N-1 A - B A-B");
        let texts: Vec<_> = k.iter().map(|(_, t)| t.as_str()).collect();
        assert_eq!(
            texts,
            ["TROU_CUBE", "N", "-", "1", "A", "-", "B", "A_B", ""]
        );
    }

    #[test]
    fn numbers_int_and_real() {
        let k = kinds("12 12. 0.7 .5 1E3 2.5E-2 2E");
        let ks: Vec<_> = k.iter().map(|(k, _)| *k).collect();
        assert_eq!(
            ks,
            [
                TokenKind::Int,
                TokenKind::Real,
                TokenKind::Real,
                TokenKind::Real,
                TokenKind::Real,
                TokenKind::Real,
                TokenKind::Error,
                TokenKind::Eof
            ]
        );
    }

    #[test]
    fn comments_run_to_the_semicolon() {
        let l = lex("CO a ; b; COL", FileId(0));
        assert_eq!(l.trivia.iter().filter(|t| t.is_comment).count(), 1);
        let texts: Vec<_> = l.tokens.iter().map(|t| t.spelling()).collect();
        assert_eq!(texts, ["B", ";", "COL", ""]);
    }

    #[test]
    fn strings_double_quotes() {
        let k = kinds(r#""a""b" "x"#);
        assert_eq!(k[0], (TokenKind::Str, "a\"b".to_string()));
        assert_eq!(lex(r#""x"#, FileId(0)).diagnostics.len(), 1);
    }

    #[test]
    fn every_white_space_character_is_trivia() {
        // A vertical tab is white space for `char::is_whitespace`; the
        // lexer once stopped making progress on it.
        let l = lex("A\u{b}B\u{c}\tC\u{a0}D\r\nE", FileId(0));
        let texts: Vec<_> = l.tokens.iter().map(|t| t.spelling()).collect();
        assert_eq!(texts, ["A", "B", "C", "D", "E", ""]);
        assert!(l.tokens[4].nl_before() && !l.tokens[3].nl_before());
        assert!(l.diagnostics.is_empty());
    }

    #[test]
    fn ascii_fold_agrees_with_fold() {
        for w in ["trou-cube", "Abc_9", "X", "a-b-c", "DEBUT"] {
            assert_eq!(fold_ascii(w), fold(w), "{w}");
        }
    }

    #[test]
    fn keywords_fold_accents_and_english() {
        let k = kinds("Réel ENDIF fin");
        assert_eq!(k[0].0, TokenKind::Kw(Kw::Reel));
        assert_eq!(k[1].0, TokenKind::Kw(Kw::Finsi));
        assert_eq!(k[2].0, TokenKind::Kw(Kw::Fin));
    }
}
