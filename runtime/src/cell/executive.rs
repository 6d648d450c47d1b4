//! The `[executive]` section: periods of the trajectory and servo loops,
//! the simulated controller's speed, task scheduling and the run's seed.

use serde::Deserialize;

use super::{CellError, Ctx, IPS_RANGE, PERIOD_RANGE};

/// `[executive]` as written; every key has cell.md's default.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExecutiveSection {
    /// [s]
    pub trajectory_period: f64,
    /// [s]
    pub servo_period: f64,
    /// LM-E instructions per second of the simulated controller.
    pub controller_ips: f64,
    /// Instructions a background task runs before the next one's turn.
    pub quantum: u64,
    /// Seed of every random draw of the run.
    pub seed: u64,
}

impl Default for ExecutiveSection {
    fn default() -> Self {
        ExecutiveSection {
            trajectory_period: 0.020,
            servo_period: 0.001,
            controller_ips: 2.0e6,
            quantum: 100,
            seed: 1,
        }
    }
}

/// The checked `[executive]` section.
#[derive(Clone, Debug, PartialEq)]
pub struct Executive {
    /// [s]
    pub trajectory_period: f64,
    /// [s]
    pub servo_period: f64,
    pub controller_ips: f64,
    pub quantum: u64,
    pub seed: u64,
}

impl ExecutiveSection {
    pub(crate) fn check(&self, ctx: &Ctx) -> Result<Executive, CellError> {
        let trajectory_period = ctx.within(
            "executive.trajectory_period",
            self.trajectory_period,
            PERIOD_RANGE,
            "s",
        )?;
        let servo_period = ctx.within(
            "executive.servo_period",
            self.servo_period,
            PERIOD_RANGE,
            "s",
        )?;
        if servo_period > trajectory_period {
            return Err(ctx.invalid(
                "executive.servo_period",
                format!("at most trajectory_period ({trajectory_period} s)"),
                servo_period,
            ));
        }
        let controller_ips = ctx.within(
            "executive.controller_ips",
            self.controller_ips,
            IPS_RANGE,
            "words/s",
        )?;
        if self.quantum == 0 {
            return Err(ctx.invalid("executive.quantum", "an integer ≥ 1", 0));
        }
        Ok(Executive {
            trajectory_period,
            servo_period,
            controller_ips,
            quantum: self.quantum,
            seed: self.seed,
        })
    }
}
