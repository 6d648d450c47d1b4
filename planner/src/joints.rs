//! Joint-space check of a table on a robot of the cell (`--cell --from`,
//! lmtraj.md §3): sample 0 is mapped onto a start pose, every sample is
//! solved by IK from the previous joints in the start's configuration, and
//! the joint positions, speeds and accelerations (finite differences at
//! PERIODE) are checked against the robot's limits.
//!
//! Finite differences are averages of the true rates over one or two
//! periods (the speed of an interval is its mean speed; the second
//! difference is the acceleration weighted by a unit hat), so a motion whose
//! joint rates stay within the limits passes with no allowance: the check is
//! exact up to a relative [`JointCheckConfig::tolerance`].

use lm::cell::CellRobot;
use lm::math::{wrap_angle, Iso3, Real, PI};
use lm::robot::{IkConfig, IkError, JointKind, JointVec};
use lm::traj::TrajTable;
use serde::Serialize;
use thiserror::Error;

/// Settings of the check.
#[derive(Clone, Copy, Debug)]
pub struct JointCheckConfig {
    /// IK settings (the default keeps the configuration).
    pub ik: IkConfig,
    /// Relative excess of a speed or acceleration still accepted (rounding).
    pub tolerance: Real,
}

impl Default for JointCheckConfig {
    fn default() -> JointCheckConfig {
        JointCheckConfig {
            ik: IkConfig::default(),
            tolerance: 1e-9,
        }
    }
}

/// Where the table is played: the moved frame's pose at sample 0 and how it
/// hangs on the robot.
#[derive(Clone, Copy, Debug)]
pub struct Placement {
    /// The moved frame at sample 0, in STATION.
    pub start_in_station: Iso3,
    /// The moved frame in ROBOT(i)'s frame (as `LIER F A ROBOT PAR T`);
    /// identity when the table moves ROBOT(i) itself.
    pub frame_in_robot: Iso3,
}

/// Which joint quantity broke its limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointQuantity {
    Position,
    Speed,
    Acceleration,
}

impl std::fmt::Display for JointQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            JointQuantity::Position => "position",
            JointQuantity::Speed => "speed",
            JointQuantity::Acceleration => "acceleration",
        })
    }
}

/// Why a table cannot be played on the robot: the first failing sample.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum JointCheckError {
    #[error(
        "sample {sample} (t = {t} s): joint {joint} `{name}` {quantity} {value:.6} {unit} outside [{min:.6}, {max:.6}]"
    )]
    OutOfLimit {
        /// 0-based sample (row `sample` of the table brings the frame there).
        sample: usize,
        t: Real,
        /// 1-based joint.
        joint: usize,
        name: String,
        quantity: JointQuantity,
        value: Real,
        min: Real,
        max: Real,
        unit: &'static str,
    },
    #[error("sample {sample} (t = {t} s): the robot cannot reach the pose: {source}")]
    Unreachable {
        sample: usize,
        t: Real,
        #[source]
        source: IkError,
    },
}

impl JointCheckError {
    /// The failing sample (0-based; sample k is reached by row k).
    pub fn sample(&self) -> usize {
        match self {
            JointCheckError::OutOfLimit { sample, .. }
            | JointCheckError::Unreachable { sample, .. } => *sample,
        }
    }
}

/// A table that passed, with its figures.
#[derive(Clone, Debug, Serialize)]
pub struct JointCheck {
    pub robot: String,
    /// Samples checked (POINTS + 1).
    pub samples: usize,
    /// Highest |q̇| / limit over the samples and joints, and its 1-based joint.
    pub max_joint_speed_ratio: Real,
    pub speed_joint: usize,
    /// Highest |q̈| / limit, and its 1-based joint.
    pub max_joint_acc_ratio: Real,
    pub acc_joint: usize,
    /// Joint values of every sample [rad | mm].
    #[serde(skip)]
    pub joints: Vec<JointVec>,
}

fn unit(kind: JointKind, rate: usize) -> &'static str {
    match (kind.is_prismatic(), rate) {
        (true, 0) => "mm",
        (true, 1) => "mm/s",
        (true, _) => "mm/s2",
        (false, 0) => "rad",
        (false, 1) => "rad/s",
        (false, _) => "rad/s2",
    }
}

/// The limits a sample's rates are held to, and the largest ratios met.
struct Rates<'a> {
    robot: &'a CellRobot,
    dt: Real,
    /// 1 + the relative tolerance.
    tol: Real,
    out: JointCheck,
}

impl Rates<'_> {
    fn over(
        &self,
        sample: usize,
        i: usize,
        quantity: JointQuantity,
        value: Real,
        limit: Real,
    ) -> JointCheckError {
        let j = &self.robot.arm.chain.joints[i];
        let rate = match quantity {
            JointQuantity::Position => 0,
            JointQuantity::Speed => 1,
            JointQuantity::Acceleration => 2,
        };
        JointCheckError::OutOfLimit {
            sample,
            t: sample as Real * self.dt,
            joint: i + 1,
            name: j.name.clone(),
            quantity,
            value,
            min: -limit,
            max: limit,
            unit: unit(j.kind, rate),
        }
    }

    /// The speeds of the interval ending at `sample`.
    fn speed(&mut self, sample: usize, speed: &[Real]) -> Result<(), JointCheckError> {
        for (i, j) in self.robot.arm.chain.joints.iter().enumerate() {
            let ratio = speed[i].abs() / j.limits.velocity;
            if ratio > self.tol {
                return Err(self.over(
                    sample,
                    i,
                    JointQuantity::Speed,
                    speed[i],
                    j.limits.velocity,
                ));
            }
            if ratio > self.out.max_joint_speed_ratio {
                self.out.max_joint_speed_ratio = ratio;
                self.out.speed_joint = i + 1;
            }
        }
        Ok(())
    }

    /// The acceleration at `sample`: the change from the speed of the
    /// interval before it to the speed of the interval after it, over
    /// PERIODE.
    fn acceleration(
        &mut self,
        sample: usize,
        before: &[Real],
        after: &[Real],
    ) -> Result<(), JointCheckError> {
        for i in 0..self.robot.arm.chain.dof() {
            let acc = (after[i] - before[i]) / self.dt;
            let limit = self.robot.joint_acceleration[i];
            let ratio = acc.abs() / limit;
            if ratio > self.tol {
                return Err(self.over(sample, i, JointQuantity::Acceleration, acc, limit));
            }
            if ratio > self.out.max_joint_acc_ratio {
                self.out.max_joint_acc_ratio = ratio;
                self.out.acc_joint = i + 1;
            }
        }
        Ok(())
    }
}

/// Check `table` played by `robot` from `placement`; the first sample is
/// solved from the robot's home joints, keeping their configuration.
pub fn check_table(
    table: &TrajTable,
    robot: &CellRobot,
    placement: &Placement,
    cfg: &JointCheckConfig,
) -> Result<JointCheck, JointCheckError> {
    let arm = &robot.arm;
    let chain = &arm.chain;
    let dt = table.period;
    let robot_in_frame = placement.frame_in_robot.inverse();
    let station_in_base = arm.base_in_station.inverse();
    let poses = table.poses();
    let mut q: Vec<JointVec> = Vec::with_capacity(poses.len());
    let mut rates = Rates {
        robot,
        dt,
        tol: 1.0 + cfg.tolerance,
        out: JointCheck {
            robot: robot.name.clone(),
            samples: poses.len(),
            max_joint_speed_ratio: 0.0,
            speed_joint: 1,
            max_joint_acc_ratio: 0.0,
            acc_joint: 1,
            joints: Vec::new(),
        },
    };
    let configuration = arm.ik.configuration_of(chain, &robot.home);
    // Joint speeds of the interval ending at the previous sample (rest
    // before sample 0).
    let mut prev_speed = chain.zero();
    for (k, pose) in poses.iter().enumerate() {
        let t = k as Real * dt;
        let robot_in_station = placement.start_in_station * pose * robot_in_frame;
        let flange_in_base = station_in_base * arm.cp_for_robot(&robot_in_station);
        let current: &[Real] = q.last().map_or(&robot.home, |p| p);
        let qk = match arm
            .ik
            .solve_in(chain, &flange_in_base, current, configuration, &cfg.ik)
        {
            Ok(qk) => qk,
            Err(IkError::OutOfLimit { joint, value, .. }) => {
                let i = chain
                    .joints
                    .iter()
                    .position(|j| j.name == joint)
                    .unwrap_or(0);
                let j = &chain.joints[i];
                // The IK gives the angle wrapped; the arm would get there
                // continuously from where it is.
                let value = if j.kind.is_prismatic() {
                    value
                } else {
                    current[i] + wrap_angle(value - current[i])
                };
                return Err(position_error(k, t, i, j, value));
            }
            Err(source) => {
                return Err(JointCheckError::Unreachable {
                    sample: k,
                    t,
                    source,
                })
            }
        };
        if let Some(prev) = q.last() {
            // A revolute joint that would leave its range turns the other
            // way round (fit_to_limits): the path itself leaves the range.
            for (i, j) in chain.joints.iter().enumerate() {
                if j.kind == JointKind::Revolute && (qk[i] - prev[i]).abs() > PI {
                    let value = prev[i] + wrap_angle(qk[i] - prev[i]);
                    if value < j.limits.min || value > j.limits.max {
                        return Err(position_error(k, t, i, j, value));
                    }
                }
            }
            let mut speed = chain.zero();
            for i in 0..chain.dof() {
                speed[i] = (qk[i] - prev[i]) / dt;
            }
            // The acceleration of the previous sample needs this one.
            rates.acceleration(k - 1, &prev_speed, &speed)?;
            rates.speed(k, &speed)?;
            prev_speed = speed;
        }
        q.push(qk);
    }
    // The table ends at rest.
    rates.acceleration(q.len() - 1, &prev_speed, &chain.zero())?;
    rates.out.joints = q;
    Ok(rates.out)
}

fn position_error(
    sample: usize,
    t: Real,
    i: usize,
    j: &lm::robot::Joint,
    value: Real,
) -> JointCheckError {
    JointCheckError::OutOfLimit {
        sample,
        t,
        joint: i + 1,
        name: j.name.clone(),
        quantity: JointQuantity::Position,
        value,
        min: j.limits.min,
        max: j.limits.max,
        unit: unit(j.kind, 0),
    }
}

/// The 1-based text line of each row of a table that [`TrajTable::parse`]
/// accepted: after the first row every non-blank, non-comment line is a
/// row, so the rows are the last POINTS such lines.
pub fn row_lines(text: &str, points: usize) -> Vec<usize> {
    let lines: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| {
            let l = l.split('#').next().unwrap_or("");
            !l.trim().is_empty()
        })
        .map(|(i, _)| i + 1)
        .collect();
    lines[lines.len().saturating_sub(points)..].to_vec()
}
