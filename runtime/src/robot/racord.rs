//! RACORD, the executive's interface to a robot controller (thesis ch. 2
//! §4.2), at its two levels, as traits so that a real controller can be
//! plugged in where the simulated one is:
//!
//! - the cartesian level receives CP poses: the final pose and a speed
//!   coefficient of a free segment, or one (pose, speed, period) per sample
//!   of a cartesian, circular or planned segment;
//! - the axis level receives one (θ, θ̇) per axis per sample.
//!
//! [`CartesianOverAxes`] is the part "downstream of RACORD" that turns the
//! cartesian level into the axis level with a robot model (inverse and
//! direct transforms, joint-space sampling and synchronisation of the
//! axes); [`IdealAxes`] is a simulated axis controller with an ideal servo.

use serde::Deserialize;
use thiserror::Error;

use super::arm::Arm;
use super::chain::JointVec;
use super::ik::{IkConfig, IkError};
use crate::math::{Iso3, Real, Vec3};

/// Cartesian limits of CP motion, which the cartesian level declares.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CartesianLimits {
    /// [mm/s]
    pub speed: Real,
    /// [mm/s²]
    pub acceleration: Real,
    /// [rad/s]
    pub rot_speed: Real,
    /// [rad/s²]
    pub rot_acceleration: Real,
}

/// One sample of a cartesian segment: where CP must be when the period
/// ends, and its velocity there (in STATION).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartesianSample {
    pub cp_in_station: Iso3,
    /// [mm/s]
    pub linear_velocity: Vec3,
    /// [rad/s]
    pub angular_velocity: Vec3,
    /// Time to reach it [s].
    pub period: Real,
}

/// One sample of the axis level: encoder set points and speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisSample {
    /// θ [rad | mm]
    pub position: JointVec,
    /// θ̇ [rad/s | mm/s]
    pub velocity: JointVec,
    /// Time to reach it [s].
    pub period: Real,
}

/// What the axis level declares: soft stops and per-axis limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisLimits {
    /// [rad | mm]
    pub min: JointVec,
    pub max: JointVec,
    /// [rad/s | mm/s]
    pub speed: JointVec,
    /// [rad/s² | mm/s²]
    pub acceleration: JointVec,
}

/// RACORD at the cartesian level.
pub trait CartesianLevel {
    type Error: std::error::Error;
    /// The limits the executive must respect when sampling CP motion.
    fn cartesian_limits(&self) -> CartesianLimits;
    /// CP in STATION now.
    fn cp(&self) -> Iso3;
    /// A free segment to `cp_goal` with speed coefficient `speed_factor`
    /// ∈ (0, 1] (speed limits × C, accelerations × C²); the controller
    /// samples it in joint space.
    fn move_free(&mut self, cp_goal: &Iso3, speed_factor: Real) -> Result<(), Self::Error>;
    /// One sample of a cartesian, circular or planned segment.
    fn send_cartesian(&mut self, sample: &CartesianSample) -> Result<(), Self::Error>;
}

/// RACORD at the axis level.
pub trait AxisLevel {
    type Error: std::error::Error;
    fn axis_limits(&self) -> AxisLimits;
    /// The axes' positions now [rad | mm].
    fn position(&self) -> JointVec;
    /// One (θ, θ̇) sample for every axis.
    fn send_axes(&mut self, sample: &AxisSample) -> Result<(), Self::Error>;
}

/// A sample the simulated axes refuse.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AxisError {
    #[error("axis {axis}: set point {value:.6} outside the soft stops [{min:.6}, {max:.6}]")]
    OutOfLimit {
        axis: usize,
        value: Real,
        min: Real,
        max: Real,
    },
    #[error("axis {axis}: speed {speed:.6} above its limit {limit:.6}")]
    OverSpeed {
        axis: usize,
        speed: Real,
        limit: Real,
    },
    #[error("expected {expected} axes, got {got}")]
    WrongAxisCount { expected: usize, got: usize },
    #[error("sample period {period} s is not > 0")]
    BadPeriod { period: Real },
}

/// Simulated axes with an ideal servo: each accepted set point is reached
/// exactly at the end of its period. Samples beyond a soft stop or a speed
/// limit (with a relative `tolerance`) are refused.
#[derive(Clone, Debug)]
pub struct IdealAxes {
    limits: AxisLimits,
    position: JointVec,
    velocity: JointVec,
    /// Executive time of the last accepted sample [s].
    pub time: Real,
    pub tolerance: Real,
}

impl IdealAxes {
    pub fn new(limits: AxisLimits, start: JointVec) -> IdealAxes {
        IdealAxes {
            limits,
            position: start,
            velocity: JointVec::zeros(start.len()).unwrap_or(start),
            time: 0.0,
            tolerance: 1e-9,
        }
    }

    /// The limits of an arm's chain, with accelerations given apart (a URDF
    /// has none).
    pub fn limits_of(arm: &Arm, acceleration: &JointVec) -> AxisLimits {
        let chain = &arm.chain;
        let mut l = AxisLimits {
            min: chain.zero(),
            max: chain.zero(),
            speed: chain.zero(),
            acceleration: *acceleration,
        };
        for (i, j) in chain.joints.iter().enumerate() {
            l.min[i] = j.limits.min;
            l.max[i] = j.limits.max;
            l.speed[i] = j.limits.velocity;
        }
        l
    }

    /// The last commanded velocity.
    pub fn velocity(&self) -> JointVec {
        self.velocity
    }
}

impl AxisLevel for IdealAxes {
    type Error = AxisError;

    fn axis_limits(&self) -> AxisLimits {
        self.limits
    }

    fn position(&self) -> JointVec {
        self.position
    }

    fn send_axes(&mut self, s: &AxisSample) -> Result<(), AxisError> {
        let n = self.position.len();
        for got in [s.position.len(), s.velocity.len()] {
            if got != n {
                return Err(AxisError::WrongAxisCount { expected: n, got });
            }
        }
        if !is_positive(s.period) {
            return Err(AxisError::BadPeriod { period: s.period });
        }
        let tol = self.tolerance;
        // every slice cut to the axes once: no bound check per axis
        let l = &self.limits;
        let (min, max, speed) = (&l.min[..n], &l.max[..n], &l.speed[..n]);
        let (position, velocity) = (&s.position[..n], &s.velocity[..n]);
        for i in 0..n {
            let (lo, hi) = (min[i], max[i]);
            let v = position[i];
            if v < lo - tol || v > hi + tol || !v.is_finite() {
                return Err(AxisError::OutOfLimit {
                    axis: i,
                    value: v,
                    min: lo,
                    max: hi,
                });
            }
            let limit = speed[i] * (1.0 + tol);
            if velocity[i].abs() > limit {
                return Err(AxisError::OverSpeed {
                    axis: i,
                    speed: velocity[i],
                    limit: speed[i],
                });
            }
        }
        self.position = s.position;
        self.velocity = s.velocity;
        self.time += s.period;
        Ok(())
    }
}

/// Why the cartesian level could not carry out a command.
#[derive(Debug, Error)]
pub enum RacordError<E: std::error::Error + 'static> {
    #[error("inverse transform: {0}")]
    Ik(#[from] IkError),
    #[error("axis level: {0}")]
    Axis(#[source] E),
    #[error("speed factor {0} is not in (0, 1]")]
    SpeedFactor(Real),
    #[error("sample period {0} s is not > 0")]
    Period(Real),
}

/// The cartesian level over an axis level: inverse transform of each CP
/// sample, joint speeds from the Jacobian, and free segments sampled in
/// joint space with every axis synchronised (same start, same end).
pub struct CartesianOverAxes<A: AxisLevel> {
    pub arm: Arm,
    pub axes: A,
    pub cartesian: CartesianLimits,
    pub ik: IkConfig,
    /// Sample period of free segments [s].
    pub period: Real,
}

impl<A: AxisLevel> CartesianLevel for CartesianOverAxes<A>
where
    A::Error: 'static,
{
    type Error = RacordError<A::Error>;

    fn cartesian_limits(&self) -> CartesianLimits {
        self.cartesian
    }

    fn cp(&self) -> Iso3 {
        self.arm.cp_in_station(&self.axes.position())
    }

    fn move_free(&mut self, cp_goal: &Iso3, speed_factor: Real) -> Result<(), Self::Error> {
        if !(speed_factor > 0.0 && speed_factor <= 1.0) {
            return Err(RacordError::SpeedFactor(speed_factor));
        }
        if !is_positive(self.period) {
            return Err(RacordError::Period(self.period));
        }
        let start = self.axes.position();
        let goal = self.arm.solve_cp(cp_goal, &start, &self.ik)?;
        let limits = self.axes.axis_limits();
        // A trapezoidal profile of the path parameter s ∈ [0, 1], as slow
        // as the slowest axis needs, so that all axes start and stop together;
        // the coefficient C scales speeds by C and accelerations by C², so
        // the motion takes T₁/C (lm.md, thesis ch. 3 §6).
        let mut s_speed = Real::INFINITY;
        let mut s_accel = Real::INFINITY;
        for i in 0..start.len() {
            let d = (goal[i] - start[i]).abs();
            if d > 0.0 {
                s_speed = s_speed.min(speed_factor * limits.speed[i] / d);
                s_accel = s_accel.min(speed_factor * speed_factor * limits.acceleration[i] / d);
            }
        }
        if !s_speed.is_finite() {
            return Ok(());
        }
        let profile = Trapezoid::new(s_speed, s_accel);
        let steps = (profile.duration / self.period).ceil().max(1.0) as usize;
        let dt = profile.duration / steps as Real;
        for k in 1..=steps {
            let (s, sd) = profile.at(k as Real * dt);
            let mut sample = AxisSample {
                position: start,
                velocity: start,
                period: dt,
            };
            for i in 0..start.len() {
                let d = goal[i] - start[i];
                sample.position[i] = if k == steps {
                    goal[i]
                } else {
                    start[i] + d * s
                };
                sample.velocity[i] = if k == steps { 0.0 } else { d * sd };
            }
            self.axes.send_axes(&sample).map_err(RacordError::Axis)?;
        }
        Ok(())
    }

    fn send_cartesian(&mut self, sample: &CartesianSample) -> Result<(), Self::Error> {
        if !is_positive(sample.period) {
            return Err(RacordError::Period(sample.period));
        }
        let current = self.axes.position();
        let (q, qd) = self.arm.joint_state_for_cp(
            &sample.cp_in_station,
            &sample.linear_velocity,
            &sample.angular_velocity,
            &current,
            &self.ik,
        )?;
        self.axes
            .send_axes(&AxisSample {
                position: q,
                velocity: qd,
                period: sample.period,
            })
            .map_err(RacordError::Axis)
    }
}

/// Rest-to-rest motion of s from 0 to 1 with speed and acceleration
/// limits: accelerate, cruise, decelerate (or a triangle when short).
#[derive(Clone, Copy, Debug)]
struct Trapezoid {
    speed: Real,
    accel: Real,
    ramp: Real,
    duration: Real,
}

impl Trapezoid {
    fn new(max_speed: Real, accel: Real) -> Trapezoid {
        // Triangle when the peak speed √a would not reach the limit.
        let speed = max_speed.min(accel.sqrt());
        let ramp = speed / accel;
        Trapezoid {
            speed,
            accel,
            ramp,
            duration: 1.0 / speed + ramp,
        }
    }

    /// (s, ṡ) at time t.
    fn at(&self, t: Real) -> (Real, Real) {
        let t = t.clamp(0.0, self.duration);
        if t < self.ramp {
            (0.5 * self.accel * t * t, self.accel * t)
        } else if t <= self.duration - self.ramp {
            (
                0.5 * self.accel * self.ramp * self.ramp + self.speed * (t - self.ramp),
                self.speed,
            )
        } else {
            let r = self.duration - t;
            (1.0 - 0.5 * self.accel * r * r, self.accel * r)
        }
    }
}

/// Finite and > 0 (NaN is not).
fn is_positive(x: Real) -> bool {
    x.is_finite() && x > 0.0
}
