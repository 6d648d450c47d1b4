//! A robot placed in the work cell: its chain and IK solver, where its base
//! stands in STATION, and the tool frame ROBOT(i) on its flange (CP).
//!
//! Frames: `base_in_station` places the chain's base; the flange is the
//! thesis' CP (repère extrémité); `tool_in_flange` gives ROBOT(i), so
//! `robot_in_station = base_in_station · flange_in_base(q) · tool_in_flange`.

use super::chain::{Chain, JointVec};
use super::dynamics::{DynamicsError, DynamicsWorkspace, STANDARD_GRAVITY};
use super::ik::{IkConfig, IkError, IkSolver};
use crate::math::{Iso3, Real, Vec3};

/// A chain with its placement and tool.
#[derive(Clone, Debug)]
pub struct Arm {
    pub chain: Chain,
    pub ik: IkSolver,
    pub base_in_station: Iso3,
    pub tool_in_flange: Iso3,
}

impl Arm {
    pub fn new(chain: Chain, base_in_station: Iso3, tool_in_flange: Iso3) -> Arm {
        let ik = IkSolver::for_chain(&chain);
        Arm {
            chain,
            ik,
            base_in_station,
            tool_in_flange,
        }
    }

    /// CP, the flange frame, in STATION.
    pub fn cp_in_station(&self, q: &[Real]) -> Iso3 {
        self.base_in_station * self.chain.flange_in_base(q)
    }

    /// ROBOT(i), the tool frame, in STATION.
    pub fn robot_in_station(&self, q: &[Real]) -> Iso3 {
        self.cp_in_station(q) * self.tool_in_flange
    }

    /// The CP pose that puts ROBOT(i) at `robot_in_station`.
    pub fn cp_for_robot(&self, robot_in_station: &Iso3) -> Iso3 {
        robot_in_station * self.tool_in_flange.inverse()
    }

    /// Joints putting CP at `cp_in_station`, from `current`.
    pub fn solve_cp(
        &self,
        cp_in_station: &Iso3,
        current: &[Real],
        config: &IkConfig,
    ) -> Result<JointVec, IkError> {
        let flange_in_base = self.base_in_station.inverse() * cp_in_station;
        self.ik.solve(&self.chain, &flange_in_base, current, config)
    }

    /// Joints putting ROBOT(i) at `robot_in_station`, from `current`.
    pub fn solve_robot(
        &self,
        robot_in_station: &Iso3,
        current: &[Real],
        config: &IkConfig,
    ) -> Result<JointVec, IkError> {
        self.solve_cp(&self.cp_for_robot(robot_in_station), current, config)
    }

    /// Gravity [mm/s²] in the chain's base frame (STATION's −z).
    pub fn gravity_in_base(&self) -> Vec3 {
        self.base_in_station.rotation.inverse() * Vec3::new(0.0, 0.0, -STANDARD_GRAVITY)
    }

    /// Joint efforts [N·mm | N] for the motion (q, q̇, q̈), checked against
    /// the URDF effort limits.
    pub fn checked_efforts(
        &self,
        q: &[Real],
        qd: &[Real],
        qdd: &[Real],
        ws: &mut DynamicsWorkspace,
    ) -> Result<JointVec, DynamicsError> {
        for v in [q, qd, qdd] {
            if v.len() != self.chain.dof() {
                return Err(DynamicsError::WrongJointCount {
                    expected: self.chain.dof(),
                    got: v.len(),
                });
            }
        }
        let tau = self
            .chain
            .inverse_dynamics(q, qd, qdd, &self.gravity_in_base(), ws);
        self.chain.check_efforts(&tau)?;
        Ok(tau)
    }
}
