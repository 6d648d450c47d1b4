//! Figures of a table and its check against the limits, judged on the table
//! alone (lmtraj.md §3): the speed of every row, and the change of velocity
//! between consecutive rows over PERIODE.

use crate::spec::Limits;
use lm::traj::TrajTable;
use serde::Serialize;

/// Allowance on accelerations measured from the table (sampling).
pub const ACCEL_ALLOWANCE: f64 = 0.01;

/// Largest values reached by a table.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Figures {
    pub duration_s: f64,
    pub points: usize,
    pub period_s: f64,
    /// [mm/s]
    pub max_speed: f64,
    /// [mm/s²]
    pub max_acceleration: f64,
    /// [rad/s]
    pub max_rot_speed: f64,
    /// [rad/s²]
    pub max_rot_acceleration: f64,
}

/// Which measured quantity broke its limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Speed,
    Acceleration,
    RotSpeed,
    RotAcceleration,
}

impl Quantity {
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Speed => "speed",
            Quantity::Acceleration => "acceleration",
            Quantity::RotSpeed => "angular speed",
            Quantity::RotAcceleration => "angular acceleration",
        }
    }
}

/// The worst excess of one quantity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Excess {
    pub quantity: Quantity,
    /// 1-based row.
    pub row: usize,
    pub value: f64,
    pub limit: f64,
}

/// Measure a table.
pub fn figures(table: &TrajTable) -> Figures {
    let mut f = Figures {
        duration_s: table.duration(),
        points: table.rows.len(),
        period_s: table.period,
        ..Figures::default()
    };
    let vel = table.velocities_in_start();
    let mut prev = (lm::math::Vec3::zeros(), lm::math::Vec3::zeros());
    for (v, w) in &vel {
        f.max_speed = f.max_speed.max(v.norm());
        f.max_rot_speed = f.max_rot_speed.max(w.norm());
        f.max_acceleration = f.max_acceleration.max((v - prev.0).norm() / table.period);
        f.max_rot_acceleration = f
            .max_rot_acceleration
            .max((w - prev.1).norm() / table.period);
        prev = (*v, *w);
    }
    f
}

/// For each quantity over its limit, the row where it is worst (speeds
/// exactly, accelerations with [`ACCEL_ALLOWANCE`]).
pub fn excesses(table: &TrajTable, lim: &Limits) -> Vec<Excess> {
    let vel = table.velocities_in_start();
    let mut worst: [Option<Excess>; 4] = [None; 4];
    let mut note = |q: Quantity, row: usize, value: f64, limit: f64, allowed: f64| {
        if value > allowed {
            let slot = &mut worst[q as usize];
            if slot.is_none_or(|e| value / limit > e.value / e.limit) {
                *slot = Some(Excess {
                    quantity: q,
                    row,
                    value,
                    limit,
                });
            }
        }
    };
    let tol = 1.0 + 1e-9;
    let acc_tol = 1.0 + ACCEL_ALLOWANCE;
    let mut prev = (lm::math::Vec3::zeros(), lm::math::Vec3::zeros());
    for (r, (v, w)) in vel.iter().enumerate() {
        let row = r + 1;
        note(Quantity::Speed, row, v.norm(), lim.speed, lim.speed * tol);
        note(
            Quantity::RotSpeed,
            row,
            w.norm(),
            lim.rot_speed,
            lim.rot_speed * tol,
        );
        let a = (v - prev.0).norm() / table.period;
        let al = (w - prev.1).norm() / table.period;
        note(
            Quantity::Acceleration,
            row,
            a,
            lim.acceleration,
            lim.acceleration * acc_tol,
        );
        note(
            Quantity::RotAcceleration,
            row,
            al,
            lim.rot_acceleration,
            lim.rot_acceleration * acc_tol,
        );
        prev = (*v, *w);
    }
    worst.into_iter().flatten().collect()
}

/// Relative allowance of a row's displacement over what its velocities
/// cover in one period: a planned speed may peak between two samples.
pub const JUMP_ALLOWANCE: f64 = 0.5;
/// Absolute allowance on a row's displacement: [mm] and [rad], the digits
/// a table is written with.
pub const JUMP_FLOOR: f64 = 1e-6;

/// What is wrong with one row of a table, before any limit is asked.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum RowFault {
    /// The row's values are finite but their sizes or the composed pose
    /// overflow (e.g. 1e308 in two fields).
    NotFinite { row: usize },
    /// The row moves further in one period than its velocities (and the
    /// previous row's) allow: [mm] for translation, [rad] for rotation.
    Jump {
        row: usize,
        rotation: bool,
        moved: f64,
        allowed: f64,
    },
}

impl RowFault {
    /// 1-based row.
    pub fn row(self) -> usize {
        match self {
            RowFault::NotFinite { row } | RowFault::Jump { row, .. } => row,
        }
    }
}

impl std::fmt::Display for RowFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            RowFault::NotFinite { row } => write!(
                f,
                "row {row}: its values overflow: a displacement, a speed or the pose composed up to it is not finite"
            ),
            RowFault::Jump {
                row,
                rotation,
                moved,
                allowed,
            } => {
                let (what, unit) = if rotation {
                    ("turns", "rad")
                } else {
                    ("moves", "mm")
                };
                write!(
                    f,
                    "row {row} {what} {} {unit} in one period, its velocities allow at most {} {unit}: the table jumps",
                    lm::traj::short(moved),
                    lm::traj::short(allowed)
                )
            }
        }
    }
}

/// The first row that is not finite once composed, or that jumps: moves
/// further in one PERIODE than the larger speed of its two samples covers
/// (sample 0 is at rest), with [`JUMP_ALLOWANCE`] and [`JUMP_FLOOR`].
pub fn row_fault(table: &TrajTable) -> Option<RowFault> {
    let t = table.period;
    let mut prev = (0.0, 0.0);
    let mut pose = lm::math::Iso3::identity();
    for (r, row) in table.rows.iter().enumerate() {
        let row_no = r + 1;
        let (d, rot) = (row.translation.norm(), row.rotation.norm());
        let (v, w) = (row.linear_velocity.norm(), row.angular_velocity.norm());
        pose *= row.delta();
        let composed = pose.translation.vector.norm().is_finite()
            && pose.rotation.coords.iter().all(|c| c.is_finite());
        if !(d.is_finite() && rot.is_finite() && v.is_finite() && w.is_finite() && composed) {
            return Some(RowFault::NotFinite { row: row_no });
        }
        for (rotation, moved, speed) in [(false, d, v.max(prev.0)), (true, rot, w.max(prev.1))] {
            let allowed = speed * t * (1.0 + JUMP_ALLOWANCE) + JUMP_FLOOR;
            if moved > allowed {
                return Some(RowFault::Jump {
                    row: row_no,
                    rotation,
                    moved,
                    allowed,
                });
            }
        }
        prev = (v, w);
    }
    None
}
