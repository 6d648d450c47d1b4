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
