//! The `.lmt` specification language (lmtraj.md §1, §4): words in French or
//! English, any case; `CO … ;` comments; right-hand sides handed to
//! [`crate::expr`].
//!
//! The lexical level here is deliberately tiny (words, numbers, one-character
//! symbols): expressions are taken as raw source slices between their
//! delimiters, so the statement grammar only needs to find `;`, `,`, `=`,
//! `[`, `]` and a handful of words.

use crate::expr::Expr;
use lm::diagnostic::{Diagnostic, FileId, Severity, Span};

/// The seven equations a segment may give.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Coord {
    X,
    Y,
    Z,
    V,
    Psi,
    Theta,
    Phi,
}

impl Coord {
    pub const ALL: [Coord; 7] = [
        Coord::X,
        Coord::Y,
        Coord::Z,
        Coord::V,
        Coord::Psi,
        Coord::Theta,
        Coord::Phi,
    ];

    fn from_word(w: &str) -> Option<Coord> {
        Some(match w {
            "X" => Coord::X,
            "Y" => Coord::Y,
            "Z" => Coord::Z,
            "V" => Coord::V,
            "PSI" => Coord::Psi,
            "THETA" => Coord::Theta,
            "PHI" => Coord::Phi,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Coord::X => "X",
            Coord::Y => "Y",
            Coord::Z => "Z",
            Coord::V => "V",
            Coord::Psi => "PSI",
            Coord::Theta => "THETA",
            Coord::Phi => "PHI",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Cartesian limits; all bound norms (lmtraj.md §1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// |v| [mm/s].
    pub speed: f64,
    /// |a|, tangential and normal together [mm/s²].
    pub acceleration: f64,
    /// |ω| [rad/s]; ∞ when not given.
    pub rot_speed: f64,
    /// |α| [rad/s²]; ∞ when not given.
    pub rot_acceleration: f64,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            speed: f64::INFINITY,
            acceleration: f64::INFINITY,
            rot_speed: f64::INFINITY,
            rot_acceleration: f64::INFINITY,
        }
    }
}

/// One equation: its compiled right-hand side and where it was written.
#[derive(Clone, Debug)]
pub struct Equation {
    pub coord: Coord,
    pub expr: Expr,
    /// The right-hand side's text.
    pub span: Span,
}

/// `SEGMENT c DE from A to [RAYON r]; … FINSEGMENT;` (`RAYON r` is written
/// without brackets; the brackets are the notation of an option)
#[derive(Clone, Debug)]
pub struct SegmentSpec {
    /// 1-based, in file order.
    pub index: usize,
    pub param: String,
    pub from: f64,
    pub to: f64,
    /// Corner rounding with the previous segment [mm].
    pub radius: Option<f64>,
    equations: [Option<Equation>; 7],
    /// The `SEGMENT` word.
    pub span: Span,
}

impl SegmentSpec {
    pub fn equation(&self, c: Coord) -> Option<&Equation> {
        self.equations[c.index()].as_ref()
    }
}

/// A whole `.lmt` file.
#[derive(Clone, Debug)]
pub struct TrajSpec {
    pub name: String,
    /// Sampling period [s].
    pub period: f64,
    pub limits: Limits,
    pub segments: Vec<SegmentSpec>,
    /// Notes on a specification that is accepted as written but could be
    /// simpler (severity note; the binary prints them).
    pub notes: Vec<Diagnostic>,
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    /// Upper-cased word.
    Word(String),
    Number,
    Sym(char),
    Eof,
}

#[derive(Clone, Debug)]
struct Token {
    tok: Tok,
    start: usize,
    end: usize,
}

fn lex(text: &str) -> Result<Vec<Token>, (usize, usize, String)> {
    let mut out = Vec::new();
    let mut it = text.char_indices().peekable();
    while let Some(&(i, c)) = it.peek() {
        if c.is_whitespace() {
            it.next();
            continue;
        }
        if c.is_alphabetic() || c == '_' {
            let mut end = i;
            while let Some(&(j, d)) = it.peek() {
                if d.is_alphanumeric() || d == '_' {
                    end = j + d.len_utf8();
                    it.next();
                } else {
                    break;
                }
            }
            let word = text[i..end].to_uppercase();
            if word == "CO" {
                // A comment runs to the next `;`, included (lm.md §1).
                let mut closed = false;
                for (_, d) in it.by_ref() {
                    if d == ';' {
                        closed = true;
                        break;
                    }
                }
                if !closed {
                    return Err((i, end, "comment `CO` is never closed by `;`".into()));
                }
                continue;
            }
            out.push(Token {
                tok: Tok::Word(word),
                start: i,
                end,
            });
        } else if c.is_ascii_digit() || c == '.' {
            let mut end = i;
            let mut prev = ' ';
            while let Some(&(j, d)) = it.peek() {
                let exp_sign = (d == '+' || d == '-') && (prev == 'e' || prev == 'E');
                if d.is_ascii_alphanumeric() || d == '.' || exp_sign {
                    end = j + d.len_utf8();
                    prev = d;
                    it.next();
                } else {
                    break;
                }
            }
            out.push(Token {
                tok: Tok::Number,
                start: i,
                end,
            });
        } else {
            it.next();
            out.push(Token {
                tok: Tok::Sym(c),
                start: i,
                end: i + c.len_utf8(),
            });
        }
    }
    out.push(Token {
        tok: Tok::Eof,
        start: text.len(),
        end: text.len(),
    });
    Ok(out)
}

/// Words that begin (or end) a statement, French and English.
const STATEMENT_WORDS: &[&str] = &[
    "TRAJECTOIRE",
    "TRAJECTORY",
    "PERIODE",
    "PERIOD",
    "LIMITES",
    "LIMITS",
    "SEGMENT",
    "FINSEGMENT",
    "ENDSEGMENT",
    "FIN",
    "END",
];

struct Parser<'a> {
    text: &'a str,
    file: FileId,
    toks: Vec<Token>,
    pos: usize,
    diags: Vec<Diagnostic>,
    notes: Vec<Diagnostic>,
}

type PResult<T> = Result<T, Diagnostic>;

fn describe(t: &Tok, text: &str) -> String {
    match t {
        Tok::Word(w) => format!("`{w}`"),
        Tok::Number => format!("number `{text}`"),
        Tok::Sym(c) => format!("`{c}`"),
        Tok::Eof => "end of file".into(),
    }
}

impl Parser<'_> {
    fn peek(&self) -> &Token {
        &self.toks[self.pos]
    }

    fn span_of(&self, t: &Token) -> Span {
        Span::new(self.file, t.start, t.end)
    }

    fn bump(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if t.tok != Tok::Eof {
            self.pos += 1;
        }
        t
    }

    fn is_word(&self, words: &[&str]) -> bool {
        matches!(&self.peek().tok, Tok::Word(w) if words.contains(&w.as_str()))
    }

    fn is_sym(&self, c: char) -> bool {
        self.peek().tok == Tok::Sym(c)
    }

    fn unexpected(&self, expected: &str) -> Diagnostic {
        let t = self.peek();
        Diagnostic::error(
            self.span_of(t),
            format!(
                "expected {expected}, found {}",
                describe(&t.tok, &self.text[t.start..t.end])
            ),
        )
    }

    fn expect_word(&mut self, words: &[&str], expected: &str) -> PResult<Token> {
        if self.is_word(words) {
            Ok(self.bump())
        } else {
            Err(self.unexpected(expected))
        }
    }

    fn expect_sym(&mut self, c: char) -> PResult<Token> {
        if self.is_sym(c) {
            Ok(self.bump())
        } else {
            Err(self.unexpected(&format!("`{c}`")))
        }
    }

    /// Skip to just after the next `;` (statement-level recovery).
    /// `start` is where the failed statement began: recovery always moves
    /// past it, so a statement word the grammar does not expect here cannot
    /// stop the parser in place.
    fn recover(&mut self, start: usize) {
        if self.pos == start {
            self.bump();
        }
        while !matches!(self.peek().tok, Tok::Eof) {
            if self.at_statement_start() {
                return;
            }
            let t = self.bump();
            if t.tok == Tok::Sym(';') {
                break;
            }
        }
    }

    /// At a word that begins a statement (or `X =`): where recovery stops
    /// without consuming, so the statement after a missing `;` still parses.
    fn at_statement_start(&self) -> bool {
        match &self.peek().tok {
            Tok::Word(w) => {
                STATEMENT_WORDS.contains(&w.as_str())
                    || (Coord::from_word(w).is_some()
                        && self
                            .toks
                            .get(self.pos + 1)
                            .is_some_and(|n| n.tok == Tok::Sym('=')))
            }
            _ => false,
        }
    }

    /// After a broken SEGMENT header: skip its body, to after FINSEGMENT.
    fn skip_segment(&mut self) {
        while !matches!(self.peek().tok, Tok::Eof) {
            if self.is_word(&["SEGMENT", "FIN", "END"]) {
                return;
            }
            if self.is_word(&["FINSEGMENT", "ENDSEGMENT"]) {
                self.bump();
                if self.is_sym(';') {
                    self.bump();
                }
                return;
            }
            self.bump();
        }
    }

    /// The raw expression up to (not including) a delimiter at bracket depth
    /// 0: one of `syms`, or one of `words`.
    fn expr_slice(&mut self, syms: &[char], words: &[&str], what: &str) -> PResult<(usize, usize)> {
        let start = self.peek().start;
        let mut end = start;
        let mut depth = 0i32;
        loop {
            let t = self.peek();
            // A statement word, or `X =`, cannot be inside an expression: a
            // `;` is missing before it.
            let starts_statement = self.at_statement_start();
            match &t.tok {
                Tok::Eof => break,
                _ if starts_statement => break,
                Tok::Sym(c) if depth == 0 && syms.contains(c) => break,
                Tok::Sym(';') | Tok::Sym('=') => break,
                Tok::Word(w) if depth == 0 && words.contains(&w.as_str()) => break,
                Tok::Sym('(') => depth += 1,
                Tok::Sym(')') => depth -= 1,
                _ => {}
            }
            end = t.end;
            self.bump();
        }
        if end == start {
            return Err(self.unexpected(&format!("an expression for {what}")));
        }
        Ok((start, end))
    }

    fn compile(
        &self,
        (start, end): (usize, usize),
        param: Option<&str>,
        what: &str,
    ) -> PResult<Expr> {
        Expr::compile(&self.text[start..end], param).map_err(|e| {
            let at = start + e.offset;
            let stop = (at + 1).min(end).max(at);
            Diagnostic::error(
                Span::new(self.file, at, stop),
                format!("in {what}: {}", e.message),
            )
        })
    }

    /// A constant expression (no parameter) and its value.
    fn constant(&mut self, syms: &[char], words: &[&str], what: &str) -> PResult<(f64, Span)> {
        let range = self.expr_slice(syms, words, what)?;
        let span = Span::new(self.file, range.0, range.1);
        let e = self.compile(range, None, what)?;
        let v = e.eval(0.0);
        if !v.is_finite() {
            return Err(Diagnostic::error(
                span,
                format!("{what} is not a finite number ({v})"),
            ));
        }
        Ok((v, span))
    }

    fn positive(&mut self, syms: &[char], words: &[&str], what: &str) -> PResult<f64> {
        let (v, span) = self.constant(syms, words, what)?;
        if v <= 0.0 {
            return Err(Diagnostic::error(
                span,
                format!("{what} must be positive, found {v}"),
            ));
        }
        Ok(v)
    }

    fn limits(&mut self, limits: &mut Limits) -> PResult<()> {
        self.bump();
        loop {
            let t = self.expect_word(
                &[
                    "VITESSE",
                    "SPEED",
                    "ACCELERATION",
                    "VITESSE_ANGULAIRE",
                    "ANGULAR_SPEED",
                    "ACCELERATION_ANGULAIRE",
                    "ANGULAR_ACCELERATION",
                ],
                "a limit (VITESSE, ACCELERATION, VITESSE_ANGULAIRE or ACCELERATION_ANGULAIRE)",
            )?;
            // expect_word only returns words.
            let w = match &t.tok {
                Tok::Word(w) => w.clone(),
                _ => String::new(),
            };
            let what = match w.as_str() {
                "VITESSE" | "SPEED" => "the speed limit",
                "ACCELERATION" => "the acceleration limit",
                "VITESSE_ANGULAIRE" | "ANGULAR_SPEED" => "the angular speed limit",
                _ => "the angular acceleration limit",
            };
            let v = self.positive(&[',', ';'], &[], what)?;
            *match w.as_str() {
                "VITESSE" | "SPEED" => &mut limits.speed,
                "ACCELERATION" => &mut limits.acceleration,
                "VITESSE_ANGULAIRE" | "ANGULAR_SPEED" => &mut limits.rot_speed,
                _ => &mut limits.rot_acceleration,
            } = v;
            if self.is_sym(',') {
                self.bump();
                continue;
            }
            self.expect_sym(';')?;
            return Ok(());
        }
    }

    fn segment(&mut self, index: usize) -> PResult<SegmentSpec> {
        let kw = self.bump();
        let span = self.span_of(&kw);
        let p = self.peek().clone();
        let param = match &p.tok {
            Tok::Word(w) if !matches!(w.as_str(), "DE" | "FROM") => {
                self.bump();
                self.text[p.start..p.end].to_string()
            }
            _ => return Err(self.unexpected("the name of the segment's parameter")),
        };
        self.expect_word(&["DE", "FROM"], "`DE` (or `FROM`)")?;
        let (from, _) = self.constant(&[], &["A", "TO"], "the parameter's start")?;
        self.expect_word(&["A", "TO"], "`A` (or `TO`)")?;
        let (to, to_span) = self.constant(&['['], &["RAYON", "RADIUS"], "the parameter's end")?;
        if to == from {
            return Err(Diagnostic::error(
                to_span,
                format!("the parameter's interval is empty ({from} to {to})"),
            ));
        }
        // `RAYON r` (lmtraj.md §1); `[RAYON r]`, the option's notation of
        // the spec's first example, is accepted with a note.
        let mut radius = None;
        if self.is_word(&["RAYON", "RADIUS"]) {
            self.bump();
            radius = Some(self.positive(&[], &[], "the corner radius")?);
        } else if self.is_sym('[') {
            let open = self.bump();
            let open = self.span_of(&open);
            self.expect_word(&["RAYON", "RADIUS"], "`RAYON` (or `RADIUS`)")?;
            radius = Some(self.positive(&[']'], &[], "the corner radius")?);
            let close = self.peek().clone();
            self.expect_sym(']')?;
            let close = self.span_of(&close);
            self.notes.push(Diagnostic {
                severity: Severity::Note,
                span: open.to(close),
                message: "the brackets around RAYON are not needed".into(),
                labels: Vec::new(),
                notes: vec!["help: write `RAYON r` (lmtraj.md §1)".into()],
            });
        }
        self.expect_sym(';')?;
        let mut equations: [Option<Equation>; 7] = Default::default();
        // Equations written but broken (reported already): not "missing".
        let mut broken = [false; 7];
        loop {
            if self.is_word(&["FINSEGMENT", "ENDSEGMENT"]) {
                self.bump();
                self.expect_sym(';')?;
                break;
            }
            if matches!(self.peek().tok, Tok::Eof) || self.is_word(&["SEGMENT", "FIN", "END"]) {
                return Err(self.unexpected("an equation or `FINSEGMENT`"));
            }
            let coord = match &self.peek().tok {
                Tok::Word(w) => Coord::from_word(w),
                _ => None,
            };
            let before = self.pos;
            match self.equation(&param) {
                Ok(eq) => {
                    let i = eq.coord.index();
                    if let Some(prev) = &equations[i] {
                        let d = Diagnostic::error(
                            eq.span,
                            format!("{} is given twice in segment {index}", eq.coord.name()),
                        )
                        .with_label(prev.span, "first given here");
                        self.diags.push(d);
                    } else {
                        equations[i] = Some(eq);
                    }
                }
                Err(d) => {
                    if let Some(c) = coord {
                        broken[c.index()] = true;
                    }
                    self.diags.push(d);
                    self.recover(before);
                }
            }
        }
        for c in [Coord::X, Coord::Y, Coord::Z, Coord::V] {
            if equations[c.index()].is_none() && !broken[c.index()] {
                self.diags.push(Diagnostic::error(
                    span,
                    format!("segment {index} lacks the equation {} = …;", c.name()),
                ));
            }
        }
        Ok(SegmentSpec {
            index,
            param,
            from,
            to,
            radius,
            equations,
            span,
        })
    }

    fn equation(&mut self, param: &str) -> PResult<Equation> {
        let t = self.peek().clone();
        let coord = match &t.tok {
            Tok::Word(w) => Coord::from_word(w),
            _ => None,
        }
        .ok_or_else(|| self.unexpected("an equation (X, Y, Z, V, PSI, THETA or PHI)"))?;
        self.bump();
        self.expect_sym('=')?;
        let range = self.expr_slice(&[], &[], coord.name())?;
        let expr = self.compile(range, Some(param), coord.name())?;
        self.expect_sym(';')?;
        Ok(Equation {
            coord,
            expr,
            span: Span::new(self.file, range.0, range.1),
        })
    }

    fn file(&mut self) -> PResult<TrajSpec> {
        self.expect_word(
            &["TRAJECTOIRE", "TRAJECTORY"],
            "`TRAJECTOIRE` (or `TRAJECTORY`)",
        )?;
        let name = match &self.peek().tok {
            Tok::Word(_) => {
                let t = self.bump();
                self.text[t.start..t.end].to_string()
            }
            _ => return Err(self.unexpected("the trajectory's name")),
        };
        self.expect_sym(';')?;
        let mut period = None;
        let mut limits = None;
        let mut segments = Vec::new();
        let mut attempted = 0;
        loop {
            let t = self.peek().clone();
            let before = self.pos;
            let r = if self.is_word(&["PERIODE", "PERIOD"]) {
                self.bump();
                self.positive(&[], &[], "the period").and_then(|p| {
                    if period.replace(p).is_some() {
                        return Err(Diagnostic::error(self.span_of(&t), "PERIODE given twice"));
                    }
                    self.expect_sym(';').map(|_| ())
                })
            } else if self.is_word(&["LIMITES", "LIMITS"]) {
                let mut l = Limits::default();
                self.limits(&mut l).and_then(|()| {
                    if limits.replace(l).is_some() {
                        return Err(Diagnostic::error(self.span_of(&t), "LIMITES given twice"));
                    }
                    Ok(())
                })
            } else if self.is_word(&["SEGMENT"]) {
                attempted += 1;
                match self.segment(attempted) {
                    Ok(s) => {
                        segments.push(s);
                        Ok(())
                    }
                    Err(d) => {
                        self.diags.push(d);
                        self.skip_segment();
                        Ok(())
                    }
                }
            } else if self.is_word(&["FIN", "END"]) {
                self.bump();
                if self.is_sym(';') {
                    self.bump();
                }
                if !matches!(self.peek().tok, Tok::Eof) {
                    self.diags.push(self.unexpected("nothing after `FIN`"));
                }
                break;
            } else {
                let d = self.unexpected("`PERIODE`, `LIMITES`, `SEGMENT` or `FIN`");
                if matches!(self.peek().tok, Tok::Eof) {
                    return Err(d);
                }
                Err(d)
            };
            if let Err(d) = r {
                self.diags.push(d);
                self.recover(before);
            }
        }
        let here = Span::new(self.file, 0, 0);
        let period =
            period.ok_or_else(|| Diagnostic::error(here, "the file lacks `PERIODE …;`"))?;
        let limits =
            limits.ok_or_else(|| Diagnostic::error(here, "the file lacks `LIMITES …;`"))?;
        if !limits.speed.is_finite() || !limits.acceleration.is_finite() {
            return Err(Diagnostic::error(
                here,
                "LIMITES must give VITESSE and ACCELERATION",
            ));
        }
        if attempted == 0 {
            return Err(Diagnostic::error(here, "the file has no SEGMENT"));
        }
        Ok(TrajSpec {
            name,
            period,
            limits,
            segments,
            notes: std::mem::take(&mut self.notes),
        })
    }
}

/// Parse a `.lmt` text. All diagnostics found are returned on failure.
pub fn parse(text: &str, file: FileId) -> Result<TrajSpec, Vec<Diagnostic>> {
    let toks = lex(text).map_err(|(s, e, m)| vec![Diagnostic::error(Span::new(file, s, e), m)])?;
    let mut p = Parser {
        text,
        file,
        toks,
        pos: 0,
        diags: Vec::new(),
        notes: Vec::new(),
    };
    let r = p.file();
    let mut diags = p.diags;
    match r {
        Ok(spec) if diags.is_empty() => Ok(spec),
        Ok(_) => Err(diags),
        Err(d) => {
            diags.push(d);
            diags.sort_by_key(|d| d.span.start);
            Err(diags)
        }
    }
}
