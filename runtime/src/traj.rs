//! Trajectory tables (`.traj`, lmtraj.md §2): relative, time-sampled motions
//! written by `lmtraj` and played by `DEPLACER … SUIVANT`.
//!
//! Row k is sample k relative to sample k−1, so a table has no absolute pose
//! in it and can be played from anywhere. Units: [mm], [rad], [s].

use crate::math::{Iso3, Real, Rot3, Vec3};
use nalgebra as na;
use std::fmt::Write as _;

/// The only table version this reader knows.
pub const VERSION: u32 = 1;

/// Number of numeric fields of a row.
pub const ROW_FIELDS: usize = 12;

/// Relative tolerance on `DUREE = POINTS × PERIODE`.
const DURATION_TOL: Real = 1e-9;

/// One sample of a table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajRow {
    /// Translation from sample k−1 to sample k, in the frame of k−1 [mm].
    pub translation: Vec3,
    /// Rotation from k−1 to k as a rotation vector (axis × angle), in the
    /// frame of k−1 [rad].
    pub rotation: Vec3,
    /// Linear velocity of sample k in the frame of sample k [mm/s].
    pub linear_velocity: Vec3,
    /// Angular velocity of sample k in the frame of sample k [rad/s].
    pub angular_velocity: Vec3,
}

impl TrajRow {
    /// The rigid motion from sample k−1 to sample k.
    pub fn delta(&self) -> Iso3 {
        Iso3::from_parts(
            na::Translation3::from(self.translation),
            Rot3::from_scaled_axis(self.rotation),
        )
    }

    /// The row that takes `prev` to `next` (both expressed in one frame),
    /// with velocities already expressed in `next`'s frame.
    pub fn between(
        prev: &Iso3,
        next: &Iso3,
        linear_velocity: Vec3,
        angular_velocity: Vec3,
    ) -> TrajRow {
        let d = prev.inverse() * next;
        TrajRow {
            translation: d.translation.vector,
            rotation: d.rotation.scaled_axis(),
            linear_velocity,
            angular_velocity,
        }
    }
}

/// A whole table: header and rows (row 0 of the motion, the start, is
/// implicit).
#[derive(Clone, Debug, PartialEq)]
pub struct TrajTable {
    pub name: String,
    /// Sampling period [s].
    pub period: Real,
    pub rows: Vec<TrajRow>,
}

/// A table that cannot be read; every variant names its 1-based line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrajError {
    #[error("line {line}: expected the header `LMTRAJ {VERSION}`, found `{found}`")]
    MissingMagic { line: usize, found: String },
    #[error("line {line}: unknown table version `{version}` (this reader knows {VERSION})")]
    UnknownVersion { line: usize, version: String },
    #[error("line {line}: header `{key}` given twice")]
    DuplicateHeader { line: usize, key: &'static str },
    #[error("line {line}: header `{key}` needs {expected}, found `{found}`")]
    BadHeaderValue {
        line: usize,
        key: &'static str,
        expected: &'static str,
        found: String,
    },
    #[error(
        "line {line}: unknown header `{word}` (expected NOM, PERIODE, POINTS, DUREE or a row)"
    )]
    UnknownHeader { line: usize, word: String },
    #[error("line {line}: the header lacks `{key}`")]
    MissingHeader { line: usize, key: &'static str },
    #[error("line {line}: DUREE {duration} is not POINTS × PERIODE = {expected}")]
    DurationMismatch {
        line: usize,
        duration: Real,
        expected: Real,
    },
    #[error("line {line}: a row has {ROW_FIELDS} fields, this one has {found}")]
    FieldCount { line: usize, found: usize },
    #[error("line {line}: field {field} `{text}` is not a finite number")]
    BadNumber {
        line: usize,
        field: usize,
        text: String,
    },
    #[error("line {line}: POINTS says {declared} rows, the table has {found}")]
    RowCount {
        line: usize,
        declared: usize,
        found: usize,
    },
}

impl TrajError {
    /// The 1-based line the error is about.
    pub fn line(&self) -> usize {
        match *self {
            TrajError::MissingMagic { line, .. }
            | TrajError::UnknownVersion { line, .. }
            | TrajError::DuplicateHeader { line, .. }
            | TrajError::BadHeaderValue { line, .. }
            | TrajError::UnknownHeader { line, .. }
            | TrajError::MissingHeader { line, .. }
            | TrajError::DurationMismatch { line, .. }
            | TrajError::FieldCount { line, .. }
            | TrajError::BadNumber { line, .. }
            | TrajError::RowCount { line, .. } => line,
        }
    }
}

/// Header keys, by concept (French spelling first).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Key {
    Name,
    Period,
    Points,
    Duration,
}

impl Key {
    fn from_word(w: &str) -> Option<Key> {
        match w.to_ascii_uppercase().as_str() {
            "NOM" | "NAME" => Some(Key::Name),
            "PERIODE" | "PERIOD" => Some(Key::Period),
            "POINTS" => Some(Key::Points),
            "DUREE" | "DURATION" => Some(Key::Duration),
            _ => None,
        }
    }

    fn text(self) -> &'static str {
        match self {
            Key::Name => "NOM",
            Key::Period => "PERIODE",
            Key::Points => "POINTS",
            Key::Duration => "DUREE",
        }
    }
}

fn strip_comment(line: &str) -> &str {
    match line.find('#') {
        Some(i) => &line[..i],
        None => line,
    }
    .trim()
}

/// Whether a line is a row: it starts like a number, or its first word
/// reads as one (`NaN`, `inf`), so that a row of such values is refused as
/// a row that is not finite, not as an unknown header.
fn starts_numeric(s: &str) -> bool {
    matches!(s.chars().next(), Some(c) if c.is_ascii_digit() || c == '-' || c == '+' || c == '.')
        || s.split_whitespace()
            .next()
            .is_some_and(|w| w.parse::<Real>().is_ok())
}

impl TrajTable {
    /// Duration of the table: `POINTS × PERIODE` [s].
    pub fn duration(&self) -> Real {
        self.rows.len() as Real * self.period
    }

    /// Read a table (lmtraj.md §2).
    pub fn parse(text: &str) -> Result<TrajTable, TrajError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, strip_comment(l)))
            .filter(|(_, l)| !l.is_empty());
        let last_line = text.lines().count().max(1);

        let (magic_line, magic) = lines.next().ok_or(TrajError::MissingMagic {
            line: last_line,
            found: String::new(),
        })?;
        let mut words = magic.split_whitespace();
        if !words
            .next()
            .is_some_and(|w| w.eq_ignore_ascii_case("LMTRAJ"))
        {
            return Err(TrajError::MissingMagic {
                line: magic_line,
                found: magic.to_string(),
            });
        }
        let version: Vec<&str> = words.collect();
        if version != [VERSION.to_string().as_str()] {
            return Err(TrajError::UnknownVersion {
                line: magic_line,
                version: version.join(" "),
            });
        }

        let mut name: Option<String> = None;
        let mut period: Option<(usize, Real)> = None;
        let mut points: Option<(usize, usize)> = None;
        let mut duration: Option<(usize, Real)> = None;
        let mut rows = Vec::new();
        let mut first_row_line = None;

        for (line, l) in lines {
            if first_row_line.is_none() && !starts_numeric(l) {
                let (word, rest) = match l.split_once(char::is_whitespace) {
                    Some((w, r)) => (w, r.trim()),
                    None => (l, ""),
                };
                let key = Key::from_word(word).ok_or_else(|| TrajError::UnknownHeader {
                    line,
                    word: word.to_string(),
                })?;
                let bad = |expected| TrajError::BadHeaderValue {
                    line,
                    key: key.text(),
                    expected,
                    found: rest.to_string(),
                };
                let dup = TrajError::DuplicateHeader {
                    line,
                    key: key.text(),
                };
                match key {
                    Key::Name => {
                        if rest.is_empty() || rest.contains(char::is_whitespace) {
                            return Err(bad("one word"));
                        }
                        if name.replace(rest.to_string()).is_some() {
                            return Err(dup);
                        }
                    }
                    Key::Period => {
                        let p: Real = rest
                            .parse()
                            .ok()
                            .filter(|p: &Real| p.is_finite() && *p > 0.0)
                            .ok_or_else(|| bad("a positive number of seconds"))?;
                        if period.replace((line, p)).is_some() {
                            return Err(dup);
                        }
                    }
                    Key::Points => {
                        let n: usize = rest.parse().map_err(|_| bad("a whole number of rows"))?;
                        if points.replace((line, n)).is_some() {
                            return Err(dup);
                        }
                    }
                    Key::Duration => {
                        let d: Real = rest
                            .parse()
                            .ok()
                            .filter(|d: &Real| d.is_finite() && *d >= 0.0)
                            .ok_or_else(|| bad("a number of seconds"))?;
                        if duration.replace((line, d)).is_some() {
                            return Err(dup);
                        }
                    }
                }
                continue;
            }
            if first_row_line.is_none() {
                first_row_line = Some(line);
                Self::check_header(line, &name, period, points, duration)?;
            }
            rows.push(parse_row(line, l)?);
            if let Some((_, n)) = points {
                if rows.len() > n {
                    return Err(TrajError::RowCount {
                        line,
                        declared: n,
                        found: rows.len(),
                    });
                }
            }
        }
        if first_row_line.is_none() {
            Self::check_header(last_line, &name, period, points, duration)?;
        }
        let (points_line, n) = points.unwrap_or((last_line, 0));
        if rows.len() != n {
            return Err(TrajError::RowCount {
                line: if rows.is_empty() {
                    points_line
                } else {
                    last_line
                },
                declared: n,
                found: rows.len(),
            });
        }
        Ok(TrajTable {
            name: name.unwrap_or_default(),
            period: period.map(|p| p.1).unwrap_or(0.0),
            rows,
        })
    }

    fn check_header(
        line: usize,
        name: &Option<String>,
        period: Option<(usize, Real)>,
        points: Option<(usize, usize)>,
        duration: Option<(usize, Real)>,
    ) -> Result<(), TrajError> {
        let missing = |key| TrajError::MissingHeader { line, key };
        if name.is_none() {
            return Err(missing("NOM"));
        }
        let (_, p) = period.ok_or_else(|| missing("PERIODE"))?;
        let (_, n) = points.ok_or_else(|| missing("POINTS"))?;
        let (dline, d) = duration.ok_or_else(|| missing("DUREE"))?;
        let expected = n as Real * p;
        if (d - expected).abs() > DURATION_TOL * expected.max(p) {
            return Err(TrajError::DurationMismatch {
                line: dline,
                duration: d,
                expected,
            });
        }
        Ok(())
    }

    /// The table as text, French headers, shortest round-trip numbers (so
    /// composing the rows read back gives the same poses bit for bit).
    ///
    /// The rows' numbers are formatted by zmij: the shortest digits that
    /// read back to the same f64, like `Display`, about five times faster,
    /// which matters when the text of a 1,000-row table is a fifth of a
    /// whole lmtraj run. They may come out in exponent form (`1.5e-7`); the
    /// reader takes both.
    pub fn write(&self) -> String {
        let mut out = String::with_capacity(160 + self.rows.len() * 12 * 24);
        let _ = writeln!(out, "LMTRAJ {VERSION}");
        let _ = writeln!(out, "NOM {}", self.name);
        let _ = writeln!(out, "PERIODE {}", self.period);
        let _ = writeln!(out, "POINTS {}", self.rows.len());
        let _ = writeln!(out, "DUREE {}", duration_text(self.duration(), self.period));
        out.push_str("# dx dy dz rx ry rz vx vy vz wx wy wz\n");
        let mut buf = zmij::Buffer::new();
        for r in &self.rows {
            let fields = [
                r.translation,
                r.rotation,
                r.linear_velocity,
                r.angular_velocity,
            ];
            for (k, c) in fields.iter().flat_map(|v| v.iter()).enumerate() {
                if k > 0 {
                    out.push(' ');
                }
                // Zeros are most fields of many tables: skip the formatter
                // (and −0 would print as "-0").
                if *c == 0.0 {
                    out.push('0');
                } else {
                    out.push_str(buf.format(*c));
                }
            }
            out.push('\n');
        }
        out
    }

    /// Poses of samples 0…POINTS relative to sample 0 (so the first is the
    /// identity).
    pub fn poses(&self) -> Vec<Iso3> {
        let mut out = Vec::with_capacity(self.rows.len() + 1);
        let mut pose = Iso3::identity();
        out.push(pose);
        for r in &self.rows {
            pose *= r.delta();
            out.push(pose);
        }
        out
    }

    /// The end pose relative to the start.
    pub fn end_pose(&self) -> Iso3 {
        self.rows
            .iter()
            .fold(Iso3::identity(), |pose, r| pose * r.delta())
    }

    /// Velocities of samples 1…POINTS expressed in the frame of sample 0:
    /// `(linear [mm/s], angular [rad/s])`.
    pub fn velocities_in_start(&self) -> Vec<(Vec3, Vec3)> {
        let mut rot = Rot3::identity();
        self.rows
            .iter()
            .map(|r| {
                rot *= Rot3::from_scaled_axis(r.rotation);
                (rot * r.linear_velocity, rot * r.angular_velocity)
            })
            .collect()
    }
}

/// `x` with at most 9 decimals and no trailing zeros: for header values
/// such as DUREE, where POINTS × PERIODE would otherwise print as
/// `1.9080000000000001`.
pub fn short(x: Real) -> String {
    let s = format!("{x:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// DUREE as [`short`] prints it when that reads back within a tenth of the
/// reader's tolerance (measured as the reader measures it, against
/// `max(DUREE, PERIODE)`), else in full: a PERIODE such as `10*MS/3` needs
/// more than 9 decimals, and a short table's POINTS × PERIODE would
/// otherwise be refused.
fn duration_text(d: Real, period: Real) -> String {
    let s = short(d);
    match s.parse::<Real>() {
        Ok(back) if (back - d).abs() <= 0.1 * DURATION_TOL * d.max(period) => s,
        _ => format!("{d}"),
    }
}

fn parse_row(line: usize, l: &str) -> Result<TrajRow, TrajError> {
    let fields: Vec<&str> = l.split_whitespace().collect();
    if fields.len() != ROW_FIELDS {
        return Err(TrajError::FieldCount {
            line,
            found: fields.len(),
        });
    }
    let mut v = [0.0; ROW_FIELDS];
    for (i, f) in fields.iter().enumerate() {
        v[i] = f
            .parse::<Real>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| TrajError::BadNumber {
                line,
                field: i + 1,
                text: f.to_string(),
            })?;
    }
    Ok(TrajRow {
        translation: Vec3::new(v[0], v[1], v[2]),
        rotation: Vec3::new(v[3], v[4], v[5]),
        linear_velocity: Vec3::new(v[6], v[7], v[8]),
        angular_velocity: Vec3::new(v[9], v[10], v[11]),
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_period_of_many_decimals_reads_back() {
        let period = 0.01 / 3.0;
        let mut t = TrajTable::parse(&format!(
            "LMTRAJ 1\nNOM P\nPERIODE {period}\nPOINTS 1\nDUREE {period}\n0 0 0 0 0 0 0 0 0 0 0 0\n"
        ))
        .expect("one row");
        let row = t.rows[0];
        t.rows = vec![row; 46];
        let back = TrajTable::parse(&t.write()).expect("its own table reads back");
        assert_eq!(back.rows.len(), 46);
    }

    use super::*;
    use crate::math::trsf;

    fn sample() -> TrajTable {
        let a = trsf(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let b = trsf(1.5, -0.25, 0.125, 0.01, -0.02, 0.03);
        let c = trsf(3.0, -0.5, 0.5, 0.02, -0.03, 0.05);
        TrajTable {
            name: "t".into(),
            period: 0.01,
            rows: vec![
                TrajRow::between(&a, &b, Vec3::new(150.0, 0.0, 0.0), Vec3::zeros()),
                TrajRow::between(&b, &c, Vec3::zeros(), Vec3::new(0.0, 0.0, 1.0)),
            ],
        }
    }

    #[test]
    fn write_then_parse_round_trips_bit_for_bit() {
        let t = sample();
        let back = TrajTable::parse(&t.write()).unwrap();
        assert_eq!(back, t);
        let end = back.end_pose();
        let want = trsf(3.0, -0.5, 0.5, 0.02, -0.03, 0.05);
        assert!((end.translation.vector - want.translation.vector).norm() < 1e-12);
        assert!(end.rotation.angle_to(&want.rotation) < 1e-12);
    }

    #[test]
    fn english_headers_and_comments_are_read() {
        let text = "# c\nLMTRAJ 1\nNAME x\nPERIOD 0.5\nPOINTS 1\nDURATION 0.5\n\
                    1 0 0 0 0 0 2 0 0 0 0 0 # tail\n";
        let t = TrajTable::parse(text).unwrap();
        assert_eq!(t.name, "x");
        assert_eq!(t.rows.len(), 1);
        assert_eq!(t.rows[0].linear_velocity.x, 2.0);
    }

    #[test]
    fn every_error_names_its_line() {
        let ok = sample().write();
        let cases: Vec<(String, usize, &str)> = vec![
            ("".into(), 1, "LMTRAJ"),
            ("NOM x\n".into(), 1, "LMTRAJ"),
            (ok.replace("LMTRAJ 1", "LMTRAJ 2"), 1, "version"),
            (
                ok.replace("POINTS 2\nDUREE 0.02", "POINTS 3\nDUREE 0.03"),
                8,
                "POINTS says 3",
            ),
            (ok.replace("DUREE 0.02", "DUREE 0.03"), 5, "DUREE"),
            (ok.replace("NOM t\n", ""), 6, "NOM"),
            (ok.replace("PERIODE 0.01", "PERIODE -1"), 3, "PERIODE"),
            (
                ok.replace("POINTS 2\nDUREE 0.02", "POINTS 1\nDUREE 0.01"),
                8,
                "POINTS says 1",
            ),
            (format!("{ok}0 0 0\n"), 9, "fields"),
            (
                ok.replace("0.01\n", "0.01\nVITESSE 3\n"),
                4,
                "unknown header",
            ),
        ];
        for (text, line, what) in cases {
            let e = TrajTable::parse(&text).expect_err(&text);
            assert_eq!(e.line(), line, "{e} in\n{text}");
            assert!(e.to_string().contains(what), "{e}");
        }
        let mut bad = ok.lines().map(String::from).collect::<Vec<_>>();
        bad[6] = bad[6].replacen(' ', " nan ", 1);
        let e = TrajTable::parse(&(bad.join("\n") + "\n")).unwrap_err();
        assert_eq!(e.line(), 7);
    }
}
