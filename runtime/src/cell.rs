//! Cell files (cell.md): the simulated work cell a program runs in.
//!
//! A cell file is read in two steps: serde parses the TOML into the
//! [`CellFile`] sections (unknown keys and wrong types are errors there),
//! then [`Cell::load`] checks values and ranges, resolves paths relative to
//! the file, loads the robots' URDFs and meshes, and builds the typed
//! [`Cell`]. Every error names the file, the line and column, the key as
//! a user reads it (`robot 1 (puma).joint_min value 3`, see `place`) and
//! what was expected.

pub mod executive;
pub mod manual;
mod place;
pub mod robot;
pub mod scene;
pub mod signal;

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use thiserror::Error;

pub use executive::{Executive, ExecutiveSection};
pub use manual::{Jog, Manual, ManualSection};
pub use robot::{
    ActionTime, Actuator, CartesianLimits, CellRobot, ForceSensor, Gripper, RobotSection, Servo,
    SetValue, Sets, SetsSection, Via,
};
pub use scene::{Camera, CameraSection, CellObject, ObjectSection, Tracking, Uncertainty};
pub use signal::{Channel, ChannelKind, ChannelSection, ChannelValue};

use crate::robot::{MeshError, UrdfError};

/// Range of a speed limit: [rad/s] or [mm/s] (decisions.md, cell values).
pub const SPEED_RANGE: (f64, f64) = (1e-6, 1e9);
/// Range of an acceleration limit: [rad/s²] or [mm/s²].
pub const ACCELERATION_RANGE: (f64, f64) = (1e-6, 1e12);
/// Range of a loop period: [s], 1 µs to 10 s.
pub const PERIOD_RANGE: (f64, f64) = (1e-6, 10.0);
/// Range of the simulated controller's speed: [LM-E words/s].
pub const IPS_RANGE: (f64, f64) = (1.0, 1e12);
/// Range of a length the cell sets (gripper opening, penetration): [mm].
pub const LENGTH_RANGE: (f64, f64) = (1e-6, 1e6);
/// Range of a contact stiffness: [N/mm].
pub const STIFFNESS_RANGE: (f64, f64) = (1e-6, 1e9);
/// Range of a force sensor's noise (0: none): [N].
pub const NOISE_RANGE: (f64, f64) = (0.0, 1e9);
/// Range of a servo's bandwidth: [rad/s].
pub const BANDWIDTH_RANGE: (f64, f64) = (1e-6, 1e9);
/// Range of a servo's damping ratio.
pub const DAMPING_RANGE: (f64, f64) = (1e-6, 1e6);
/// Range of a joint's effort limit from its URDF: [N·mm] or [N].
pub const EFFORT_RANGE: (f64, f64) = (1e-6, 1e15);

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellFile {
    /// Where `package://NAME/...` of a URDF is looked for first.
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
    #[serde(default)]
    pub executive: ExecutiveSection,
    #[serde(default, rename = "robot")]
    pub robots: Vec<RobotSection>,
    #[serde(default, rename = "object")]
    pub objects: Vec<ObjectSection>,
    #[serde(default, rename = "camera")]
    pub cameras: Vec<CameraSection>,
    #[serde(default, rename = "channel")]
    pub channels: Vec<ChannelSection>,
    #[serde(default)]
    pub manual: Option<ManualSection>,
}

/// Cell `text` (as if read from `file`) as a TOML document with its spans,
/// or the TOML syntax error at its place.
fn read_doc<'t>(text: &'t str, file: &Path) -> Result<place::Doc<'t>, CellError> {
    place::Doc::parse(text).map_err(|e| {
        syntax_error(
            text,
            file,
            None,
            e.span(),
            e.message().trim().to_string(),
            None,
        )
    })
}

impl CellFile {
    /// Cell `text` (as if read from `file`) read against the schema: TOML
    /// types and keys only, no value checked and no robot loaded. For tools
    /// that need a section of the cell (lmgeo's objects) and no robot.
    pub fn parse(text: &str, file: &Path) -> Result<CellFile, CellError> {
        let doc = read_doc(text, file)?;
        CellFile::from_doc(text, file, &doc)
    }

    /// The schema's reading of a text that is TOML: first every missing
    /// key in one error, then serde's first complaint in words.
    fn from_doc(text: &str, file: &Path, doc: &place::Doc) -> Result<CellFile, CellError> {
        let absent = place::absent_keys(doc);
        if !absent.is_empty() {
            let ctx = Ctx {
                file,
                dir: Path::new("."),
                text,
                doc: Some(doc),
                notes: Vec::new(),
            };
            return Err(ctx.absent(&absent));
        }
        toml::from_str(text).map_err(|e| {
            let (message, help) = place::serde_in_words(e.message());
            syntax_error(text, file, Some(doc), e.span(), message, help)
        })
    }
}

/// Where a cell is read from and what the environment adds.
#[derive(Clone, Debug, Default)]
pub struct CellOptions {
    /// `ROS_PACKAGE_PATH`, searched after the cell's `package_paths`.
    pub ros_package_path: Option<OsString>,
}

impl CellOptions {
    /// Options with `ROS_PACKAGE_PATH` from the environment.
    pub fn from_env() -> CellOptions {
        CellOptions {
            ros_package_path: std::env::var_os("ROS_PACKAGE_PATH"),
        }
    }
}

/// A checked cell, ready to simulate.
#[derive(Clone, Debug)]
pub struct Cell {
    /// The cell file.
    pub file: PathBuf,
    /// `package_paths`, resolved against the cell's folder.
    pub package_paths: Vec<PathBuf>,
    pub executive: Executive,
    /// ROBOT(1), ROBOT(2), ... in file order.
    pub robots: Vec<CellRobot>,
    pub objects: Vec<CellObject>,
    pub cameras: Vec<Camera>,
    pub channels: Vec<Channel>,
    pub manual: Manual,
    /// Remarks that are not errors (e.g. skipped visual meshes).
    pub notes: Vec<String>,
}

impl Cell {
    /// The checker's settings for programs run in this cell: its channel
    /// names as predeclared ENTIER constants (lm.md §6); the front end
    /// knows nothing of cells.
    pub fn check_options(&self) -> crate::check::CheckOptions {
        crate::check::CheckOptions {
            channels: self
                .channels
                .iter()
                .map(|c| (crate::syntax::keywords::fold(&c.name), c.number as i64))
                .collect(),
            ..crate::check::CheckOptions::default()
        }
    }
}

/// Why a cell file could not be used: the file, where in it (the key's
/// line and column when the text has the key), the key as a user reads it
/// (`robot 1 (puma).cartesian.speed`), what is wrong and, where the fix is
/// obvious, a help.
///
/// The details are boxed (reached through `Deref`) so that a `Result`
/// carrying one stays small.
#[derive(Debug)]
pub struct CellError(pub Box<CellErrorDetails>);

/// What a [`CellError`] holds.
#[derive(Debug)]
pub struct CellErrorDetails {
    pub file: PathBuf,
    /// Where in the file, when the error is about a part of its text.
    pub at: Option<At>,
    /// The key, robots and other arrays of tables counted from 1; empty
    /// when the error is about the whole file.
    pub key: String,
    pub kind: CellErrorKind,
    /// How to fix it, when that is obvious.
    pub help: Option<String>,
    /// Other places the error concerns (the other missing keys).
    pub also: Vec<(At, String)>,
}

/// A place in the cell text.
#[derive(Clone, Debug, PartialEq)]
pub struct At {
    /// 1-based line and column (columns count characters).
    pub line: usize,
    pub column: usize,
    /// Byte range in the text.
    pub span: std::ops::Range<usize>,
}

impl At {
    fn of(text: &str, span: std::ops::Range<usize>) -> At {
        let start = span.start.min(text.len());
        let before = &text[..start];
        let line = before.matches('\n').count() + 1;
        let line_begin = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
        // a table's span covers its lines: its first line (the header) is
        // the place
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        At {
            line,
            column: before[line_begin..].chars().count() + 1,
            span: start..span.end.clamp(start, line_end),
        }
    }
}

/// What is wrong with a cell file.
#[derive(Debug, Error)]
pub enum CellErrorKind {
    #[error("cannot read: {source}")]
    Io {
        #[source]
        source: std::io::Error,
    },
    /// The TOML does not read, or a key or value does not fit the schema.
    #[error("{message}")]
    Syntax { message: String },
    #[error("expected {expected}, found {found}")]
    Invalid { expected: String, found: String },
    /// Every missing key of the file: its name and what it holds.
    #[error("{}", missing_text(.keys))]
    Missing { keys: Vec<(String, String)> },
    #[error("{source}")]
    Urdf {
        #[source]
        source: Box<UrdfError>,
    },
    #[error("{source}")]
    Mesh {
        #[source]
        source: MeshError,
    },
    #[error("file {} does not exist", .path.display())]
    MissingFile { path: PathBuf },
}

fn missing_text(keys: &[(String, String)]) -> String {
    match keys {
        [(k, e)] => format!("`{k}` is missing; expected {e}"),
        _ => {
            let list: Vec<String> = keys.iter().map(|(k, e)| format!("`{k}` ({e})")).collect();
            format!("{} keys are missing: {}", keys.len(), list.join(", "))
        }
    }
}

impl std::ops::Deref for CellError {
    type Target = CellErrorDetails;
    fn deref(&self) -> &CellErrorDetails {
        &self.0
    }
}

impl std::ops::DerefMut for CellError {
    fn deref_mut(&mut self) -> &mut CellErrorDetails {
        &mut self.0
    }
}

impl std::fmt::Display for CellError {
    /// `FILE[:LINE:COL]: [KEY: ]MESSAGE`, the file named once.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.place())?;
        if !self.key.is_empty() {
            write!(f, ": {}", self.key)?;
        }
        write!(f, ": {}", self.kind)
    }
}

impl std::error::Error for CellError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        std::error::Error::source(&self.kind)
    }
}

impl CellError {
    /// `FILE:LINE:COL`, or `FILE` when no part of the text is at fault.
    pub fn place(&self) -> String {
        match &self.at {
            Some(at) => format!("{}:{}:{}", self.file.display(), at.line, at.column),
            None => self.file.display().to_string(),
        }
    }

    /// The message after the place: `KEY: what is wrong`.
    pub fn message(&self) -> String {
        if self.key.is_empty() {
            self.kind.to_string()
        } else {
            format!("{}: {}", self.key, self.kind)
        }
    }

    fn bare(file: &Path, kind: CellErrorKind) -> CellError {
        CellError(Box::new(CellErrorDetails {
            file: file.to_path_buf(),
            at: None,
            key: String::new(),
            kind,
            help: None,
            also: Vec::new(),
        }))
    }
}

/// What the checks of every section share: the file, its folder, its
/// text with spans (to place and name keys), notes.
pub(crate) struct Ctx<'a> {
    pub file: &'a Path,
    pub dir: &'a Path,
    pub text: &'a str,
    pub doc: Option<&'a place::Doc<'a>>,
    pub notes: Vec<String>,
}

impl Ctx<'_> {
    /// An error about key `raw` (`robot[0].home[1]`), placed and named.
    pub fn error(&self, raw: &str, kind: CellErrorKind) -> CellError {
        let (key, span) = place::locate(self.doc, raw);
        CellError(Box::new(CellErrorDetails {
            file: self.file.to_path_buf(),
            at: span.map(|s| At::of(self.text, s)),
            key,
            kind,
            help: None,
            also: Vec::new(),
        }))
    }

    pub fn invalid(
        &self,
        key: impl AsRef<str>,
        expected: impl Into<String>,
        found: impl std::fmt::Display,
    ) -> CellError {
        self.error(
            key.as_ref(),
            CellErrorKind::Invalid {
                expected: expected.into(),
                found: found.to_string(),
            },
        )
    }

    /// `key` is missing (a key serde does not require but a check does).
    pub fn missing(&self, key: impl AsRef<str>, expected: impl Into<String>) -> CellError {
        self.absent(&[place::Absent {
            raw: key.as_ref().to_string(),
            expected: "",
        }])
        .with_expected(expected.into())
    }

    /// One error naming every absent key, at the first one's table.
    fn absent(&self, keys: &[place::Absent]) -> CellError {
        // the places, each with the keys missing there, in file order
        let mut places: Vec<(At, Vec<String>)> = Vec::new();
        let mut names = Vec::new();
        for a in keys {
            let (name, span) = place::locate(self.doc, &a.raw);
            if let Some(s) = span {
                let at = At::of(self.text, s);
                let last = a.raw.rsplit('.').next().unwrap_or(&a.raw);
                match places.iter_mut().find(|(p, _)| *p == at) {
                    Some((_, ks)) => ks.push(format!("`{last}`")),
                    None => places.push((at, vec![format!("`{last}`")])),
                }
            }
            names.push((name, a.expected.to_string()));
        }
        let mut places = places.into_iter();
        CellError(Box::new(CellErrorDetails {
            file: self.file.to_path_buf(),
            at: places.next().map(|(at, _)| at),
            key: String::new(),
            kind: CellErrorKind::Missing { keys: names },
            help: None,
            also: places
                .map(|(at, ks)| (at, format!("{} missing here", ks.join(", "))))
                .collect(),
        }))
    }

    pub fn urdf(&self, key: &str, e: UrdfError) -> CellError {
        self.error(
            key,
            CellErrorKind::Urdf {
                source: Box::new(e),
            },
        )
    }

    pub fn mesh(&self, key: &str, source: MeshError) -> CellError {
        self.error(key, CellErrorKind::Mesh { source })
    }

    /// `value` must lie within `[lo, hi]` (a sane floor and ceiling, so
    /// that no later division or product under- or overflows), `unit` its
    /// unit as written in the message.
    pub fn within(
        &self,
        key: &str,
        value: f64,
        (lo, hi): (f64, f64),
        unit: &str,
    ) -> Result<f64, CellError> {
        if value.is_finite() && (lo..=hi).contains(&value) {
            Ok(value)
        } else {
            // 1e-300 as itself, not as 300 zeros
            let found = if value != 0.0 && !(1e-4..1e15).contains(&value.abs()) {
                format!("{value:e}")
            } else {
                value.to_string()
            };
            let bound = |x: f64| match x {
                0.0 => "0".to_string(),
                _ => format!("{x:e}"),
            };
            Err(self.invalid(
                key,
                format!("a number within [{}, {}] {unit}", bound(lo), bound(hi)),
                found,
            ))
        }
    }

    /// `value` must be finite and > 0. Every key of this tree now has a
    /// floor and ceiling ([`Ctx::within`]); kept for the keys other
    /// branches add (the tools' gripper keys) until they get theirs.
    #[allow(dead_code)]
    pub fn positive(&self, key: &str, value: f64) -> Result<f64, CellError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(self.invalid(key, "a number > 0", value))
        }
    }

    /// `value` must be finite and ≥ 0.
    pub fn non_negative(&self, key: &str, value: f64) -> Result<f64, CellError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(self.invalid(key, "a number ≥ 0", value))
        }
    }

    /// `value` must be finite.
    pub fn finite(&self, key: &str, value: f64) -> Result<f64, CellError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.invalid(key, "a finite number", value))
        }
    }

    /// A path of the cell file, relative to its folder, that must exist.
    pub fn existing_path(&self, key: &str, rel: &Path) -> Result<PathBuf, CellError> {
        let path = self.dir.join(rel);
        if path.exists() {
            Ok(path)
        } else {
            Err(self
                .error(key, CellErrorKind::MissingFile { path })
                .with_help("paths in a cell file are relative to the file's folder"))
        }
    }
}

impl CellError {
    /// The same error with a help line.
    pub fn with_help(mut self, help: impl Into<String>) -> CellError {
        self.help = Some(help.into());
        self
    }

    /// A one-key `Missing` with what the key holds.
    fn with_expected(mut self, expected: String) -> CellError {
        if let CellErrorKind::Missing { keys } = &mut self.kind {
            for k in keys {
                k.1 = expected.clone();
            }
        }
        self
    }
}

impl Cell {
    /// Read and check the cell file at `file`.
    pub fn load(file: &Path, options: &CellOptions) -> Result<Cell, CellError> {
        let text = std::fs::read_to_string(file)
            .map_err(|source| CellError::bare(file, CellErrorKind::Io { source }))?;
        Cell::parse(&text, file, options)
    }

    /// Check cell `text` as if read from `file`.
    pub fn parse(text: &str, file: &Path, options: &CellOptions) -> Result<Cell, CellError> {
        let doc = read_doc(text, file)?;
        let raw = CellFile::from_doc(text, file, &doc)?;
        let dir = file.parent().unwrap_or(Path::new("."));
        let mut ctx = Ctx {
            file,
            dir,
            text,
            doc: Some(&doc),
            notes: Vec::new(),
        };
        let package_paths: Vec<PathBuf> = raw.package_paths.iter().map(|p| dir.join(p)).collect();
        let executive = raw.executive.check(&ctx)?;
        let mut robots = Vec::with_capacity(raw.robots.len());
        for (i, r) in raw.robots.iter().enumerate() {
            let robot = r.check(&mut ctx, i, &package_paths, options)?;
            if robots.iter().any(|o: &CellRobot| o.name == robot.name) {
                return Err(ctx.invalid(
                    format!("robot[{i}].name"),
                    "a name no other robot has",
                    &robot.name,
                ));
            }
            robots.push(robot);
        }
        let objects = scene::check_objects(&ctx, &raw.objects)?;
        let cameras = scene::check_cameras(&ctx, &raw.cameras, &objects)?;
        let channels = signal::check_channels(&ctx, &raw.channels)?;
        signal::check_sets(&ctx, &raw.robots, &mut robots, &channels)?;
        let manual = match &raw.manual {
            Some(m) => m.check(&ctx)?,
            None => Manual::default(),
        };
        Ok(Cell {
            file: file.to_path_buf(),
            package_paths,
            executive,
            robots,
            objects,
            cameras,
            channels,
            manual,
            notes: ctx.notes,
        })
    }
}

/// A TOML or schema error at byte range `span` of the text, its key (as
/// far as the text shows it: the table header above and the key on the
/// line) named for people when the document is at hand.
fn syntax_error(
    text: &str,
    file: &Path,
    doc: Option<&place::Doc>,
    span: Option<std::ops::Range<usize>>,
    message: String,
    help: Option<String>,
) -> CellError {
    let span = span.unwrap_or(0..0);
    let raw = key_at(text, span.start.min(text.len()));
    // without the document (the text does not parse) arrays are counted
    // from 1 all the same, only unnamed
    let key = place::locate(doc, &raw).0;
    CellError(Box::new(CellErrorDetails {
        file: file.to_path_buf(),
        at: Some(At::of(text, span)),
        key,
        kind: CellErrorKind::Syntax { message },
        help,
        also: Vec::new(),
    }))
}

/// The dotted key path at byte `offset` of a TOML text.
fn key_at(text: &str, offset: usize) -> String {
    let mut table = String::new();
    let mut counts: Vec<(String, usize)> = Vec::new();
    for line in text[..offset].split_inclusive('\n') {
        let t = line.trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let n = match counts.iter_mut().find(|(k, _)| *k == name) {
                Some((_, c)) => {
                    *c += 1;
                    *c - 1
                }
                None => {
                    counts.push((name.clone(), 1));
                    0
                }
            };
            table = format!("{name}[{n}]");
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            let name = name.trim();
            // A sub-table of the last array element, e.g. [robot.gripper].
            table = match name.split_once('.') {
                Some((head, rest)) => match counts.iter().find(|(k, _)| k == head) {
                    Some((_, c)) => format!("{head}[{}].{rest}", c - 1),
                    None => name.to_string(),
                },
                None => name.to_string(),
            };
        }
    }
    let line_begin = text[..offset].rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line_end = text[offset..]
        .find('\n')
        .map(|i| offset + i)
        .unwrap_or(text.len());
    let current = &text[line_begin..line_end];
    let key = current
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| !k.starts_with('['))
        .unwrap_or_default();
    match (table.is_empty(), key.is_empty()) {
        (true, true) => String::new(),
        (true, false) => key,
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}

/// Six numbers `[x, y, z, psi, theta, phi]` [mm, rad] as a transform.
pub(crate) fn pose6(ctx: &Ctx, key: &str, v: &[f64; 6]) -> Result<crate::math::Iso3, CellError> {
    for (i, x) in v.iter().enumerate() {
        ctx.finite(&format!("{key}[{i}]"), *x)?;
    }
    Ok(crate::math::trsf(v[0], v[1], v[2], v[3], v[4], v[5]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_at_follows_array_tables_and_sub_tables() {
        let text = "seed = 1\n[[robot]]\nname = \"a\"\n[[robot]]\nbase = 3\n[robot.gripper]\nspeed = \"x\"\n";
        assert_eq!(key_at(text, 0), "seed");
        assert_eq!(key_at("\n", 0), "");
        let base = text.find("3\n").unwrap();
        assert_eq!(key_at(text, base), "robot[1].base");
        let speed = text.find("\"x\"").unwrap();
        assert_eq!(key_at(text, speed), "robot[1].gripper.speed");
    }
}
