//! A recording RACORD controller (thesis ch. 3 §2): implements both levels,
//! accepts every command and keeps it, so a test can run a whole program and
//! read back exactly what the executive sent to the arm.

use crate::math::{Iso3, Real};
use crate::robot::racord::{AxisError, AxisLimits};
use crate::robot::{
    AxisLevel, AxisSample, CartesianLevel, CartesianLimits, CartesianSample, JointVec,
};
use std::cell::RefCell;
use std::rc::Rc;

/// One command received, in order.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Axes(AxisSample),
    FreeSegment { cp_goal: Iso3, speed_factor: Real },
    Cartesian(CartesianSample),
}

/// Records what it is sent; its position is the last set point.
#[derive(Clone, Debug)]
pub struct Recorder {
    pub limits: AxisLimits,
    pub cartesian: CartesianLimits,
    pub position: JointVec,
    pub cp: Iso3,
    pub commands: Vec<Command>,
}

impl Recorder {
    pub fn new(limits: AxisLimits, cartesian: CartesianLimits, start: JointVec, cp: Iso3) -> Self {
        Recorder {
            limits,
            cartesian,
            position: start,
            cp,
            commands: Vec::new(),
        }
    }

    /// The axis samples received, in order.
    pub fn axis_samples(&self) -> impl Iterator<Item = &AxisSample> {
        self.commands.iter().filter_map(|c| match c {
            Command::Axes(s) => Some(s),
            _ => None,
        })
    }
}

impl AxisLevel for Recorder {
    type Error = AxisError;

    fn axis_limits(&self) -> AxisLimits {
        self.limits
    }

    fn position(&self) -> JointVec {
        self.position
    }

    fn send_axes(&mut self, sample: &AxisSample) -> Result<(), AxisError> {
        if sample.position.len() != self.position.len() {
            return Err(AxisError::WrongAxisCount {
                expected: self.position.len(),
                got: sample.position.len(),
            });
        }
        self.position = sample.position;
        self.commands.push(Command::Axes(*sample));
        Ok(())
    }
}

impl CartesianLevel for Recorder {
    type Error = AxisError;

    fn cartesian_limits(&self) -> CartesianLimits {
        self.cartesian
    }

    fn cp(&self) -> Iso3 {
        self.cp
    }

    fn move_free(&mut self, cp_goal: &Iso3, speed_factor: Real) -> Result<(), AxisError> {
        self.cp = *cp_goal;
        self.commands.push(Command::FreeSegment {
            cp_goal: *cp_goal,
            speed_factor,
        });
        Ok(())
    }

    fn send_cartesian(&mut self, sample: &CartesianSample) -> Result<(), AxisError> {
        // NaN is refused too
        if sample.period.is_nan() || sample.period <= 0.0 {
            return Err(AxisError::BadPeriod {
                period: sample.period,
            });
        }
        self.cp = sample.cp_in_station;
        self.commands.push(Command::Cartesian(*sample));
        Ok(())
    }
}

/// A recorder the executive drives while the caller keeps a handle on it.
#[derive(Clone, Debug)]
pub struct Shared(pub Rc<RefCell<Recorder>>);

impl AxisLevel for Shared {
    type Error = AxisError;

    fn axis_limits(&self) -> AxisLimits {
        self.0.borrow().limits
    }

    fn position(&self) -> JointVec {
        self.0.borrow().position
    }

    fn send_axes(&mut self, sample: &AxisSample) -> Result<(), AxisError> {
        self.0.borrow_mut().send_axes(sample)
    }
}
