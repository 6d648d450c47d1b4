//! Cell files (cell.md): the simulated work cell a program runs in.
//!
//! A cell file is read in two steps: serde parses the TOML into the
//! [`CellFile`] sections (unknown keys and wrong types are errors there),
//! then [`Cell::load`] checks values and ranges, resolves paths relative to
//! the file, loads the robots' URDFs and meshes, and builds the typed
//! [`Cell`]. Every error names the file, the key (`robot[0].joint_min[2]`)
//! and what was expected.

pub mod executive;
pub mod manual;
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
    Via,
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

impl CellFile {
    /// Cell `text` (as if read from `file`) read against the schema: TOML
    /// types and keys only, no value checked and no robot loaded. For tools
    /// that need a section of the cell (lmgeo's objects) and no robot.
    pub fn parse(text: &str, file: &Path) -> Result<CellFile, CellError> {
        toml::from_str(text).map_err(|e| syntax_error(text, file, &e))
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

/// Why a cell file could not be used.
#[derive(Debug, Error)]
pub enum CellError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: {key}: {message}")]
    Syntax {
        file: PathBuf,
        line: usize,
        column: usize,
        /// The key at the error, as far as the text shows it.
        key: String,
        message: String,
    },
    #[error("{file}: {key}: expected {expected}, found {found}")]
    Invalid {
        file: PathBuf,
        key: String,
        expected: String,
        found: String,
    },
    #[error("{file}: {key}: missing; expected {expected}")]
    Missing {
        file: PathBuf,
        key: String,
        expected: String,
    },
    #[error("{file}: {key}: {source}")]
    Urdf {
        file: PathBuf,
        key: String,
        #[source]
        source: Box<UrdfError>,
    },
    #[error("{file}: {key}: {source}")]
    Mesh {
        file: PathBuf,
        key: String,
        #[source]
        source: MeshError,
    },
    #[error("{file}: {key}: file {path} does not exist")]
    MissingFile {
        file: PathBuf,
        key: String,
        path: PathBuf,
    },
}

/// What the checks of every section share: the file, its folder, notes.
pub(crate) struct Ctx<'a> {
    pub file: &'a Path,
    pub dir: &'a Path,
    pub notes: Vec<String>,
}

impl Ctx<'_> {
    pub fn invalid(
        &self,
        key: impl Into<String>,
        expected: impl Into<String>,
        found: impl std::fmt::Display,
    ) -> CellError {
        CellError::Invalid {
            file: self.file.to_path_buf(),
            key: key.into(),
            expected: expected.into(),
            found: found.to_string(),
        }
    }

    pub fn missing(&self, key: impl Into<String>, expected: impl Into<String>) -> CellError {
        CellError::Missing {
            file: self.file.to_path_buf(),
            key: key.into(),
            expected: expected.into(),
        }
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
            Err(CellError::MissingFile {
                file: self.file.to_path_buf(),
                key: key.to_string(),
                path,
            })
        }
    }
}

impl Cell {
    /// Read and check the cell file at `file`.
    pub fn load(file: &Path, options: &CellOptions) -> Result<Cell, CellError> {
        let text = std::fs::read_to_string(file).map_err(|source| CellError::Io {
            file: file.to_path_buf(),
            source,
        })?;
        Cell::parse(&text, file, options)
    }

    /// Check cell `text` as if read from `file`.
    pub fn parse(text: &str, file: &Path, options: &CellOptions) -> Result<Cell, CellError> {
        let raw = CellFile::parse(text, file)?;
        let dir = file.parent().unwrap_or(Path::new("."));
        let mut ctx = Ctx {
            file,
            dir,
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

/// A TOML error with its place and, as far as the text shows, its key
/// (`robot[1].base`): the table header above the error and the key on its
/// line.
fn syntax_error(text: &str, file: &Path, e: &toml::de::Error) -> CellError {
    let offset = e.span().map(|s| s.start).unwrap_or(0).min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = offset - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    CellError::Syntax {
        file: file.to_path_buf(),
        line,
        column,
        key: key_at(text, offset),
        message: e.message().trim().to_string(),
    }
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
        (true, true) => "(top level)".to_string(),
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
        let base = text.find("3\n").unwrap();
        assert_eq!(key_at(text, base), "robot[1].base");
        let speed = text.find("\"x\"").unwrap();
        assert_eq!(key_at(text, speed), "robot[1].gripper.speed");
    }
}
