//! A robot placed in the work cell: its chain and IK solver, where its base
//! stands in STATION, and the tool frame ROBOT(i) on its flange (CP).
//!
//! Frames: `base_in_station` places the chain's base; the flange is the
//! thesis' CP (repère extrémité); `tool_in_flange` gives ROBOT(i), so
//! `robot_in_station = base_in_station · flange_in_base(q) · tool_in_flange`.

use nalgebra as na;

use super::chain::{Chain, JointVec, MAX_JOINTS};
use super::dynamics::{DynamicsError, DynamicsWorkspace, STANDARD_GRAVITY};
use super::ik::{IkConfig, IkError, IkSolver};
use super::kinematics::{Jacobian, Lu6};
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

    /// The direct coordinate changer (thesis ch. 3 §15): CP in STATION and
    /// its twist (v [mm/s] of its origin, ω [rad/s]) in STATION axes, from
    /// the axes' (θ, θ̇).
    pub fn cp_state(&self, q: &[Real], qd: &[Real]) -> (Iso3, Vec3, Vec3) {
        let jac = self.chain.jacobian(q);
        let mut v = Vec3::zeros();
        let mut w = Vec3::zeros();
        for (j, &rate) in qd.iter().enumerate().take(self.chain.dof()) {
            v += jac.fixed_view::<3, 1>(0, j) * rate;
            w += jac.fixed_view::<3, 1>(3, j) * rate;
        }
        let r = self.base_in_station.rotation;
        (self.cp_in_station(q), r * v, r * w)
    }

    /// Joint speeds giving CP the twist (v [mm/s], ω [rad/s], STATION axes)
    /// at q: for six axes the square Jacobian's solution, otherwise (or
    /// where it has no inverse) the least-squares solution, damped a little
    /// for chains with fewer than six axes or near a singularity.
    pub fn joint_velocity(&self, q: &[Real], v: &Vec3, w: &Vec3) -> JointVec {
        self.joint_velocity_from(&self.chain.jacobian(q), v, w)
    }

    /// [`Arm::joint_velocity`] of a six-axis arm from the LU of its square
    /// Jacobian at q (the IK's check computed it); the Jacobian itself
    /// where the LU has no inverse.
    pub fn joint_velocity_lu(&self, lu: &Lu6, jac: &Jacobian, v: &Vec3, w: &Vec3) -> JointVec {
        let r = self.base_in_station.rotation.inverse();
        let (vb, wb) = (r * v, r * w);
        let twist = na::Vector6::new(vb.x, vb.y, vb.z, wb.x, wb.y, wb.z);
        match lu.solve(&twist) {
            Some(x) if self.chain.dof() == 6 => {
                let mut out = self.chain.zero();
                out.copy_from_slice(x.as_slice());
                out
            }
            _ => self.joint_velocity_from(jac, v, w),
        }
    }

    /// [`Arm::joint_velocity`] from the Jacobian at the flange at q (one
    /// the IK's check already computed).
    pub fn joint_velocity_from(&self, jac: &Jacobian, v: &Vec3, w: &Vec3) -> JointVec {
        let chain = &self.chain;
        let r = self.base_in_station.rotation.inverse();
        let (vb, wb) = (r * v, r * w);
        let twist = na::Vector6::new(vb.x, vb.y, vb.z, wb.x, wb.y, wb.z);
        // six axes: the square Jacobian solved as it is (a sixth of the
        // normal equations' work; the same answer within rounding where it
        // is invertible, which the callers along a path have checked)
        if chain.dof() == 6 {
            let square: na::Matrix6<Real> = jac.fixed_view::<6, 6>(0, 0).into_owned();
            if let Some(x) = Lu6::new(&square).solve(&twist) {
                let mut out = chain.zero();
                out.copy_from_slice(x.as_slice());
                return out;
            }
        }
        let mut a = jac.transpose() * jac;
        for i in 0..MAX_JOINTS {
            a[(i, i)] += if i < chain.dof() {
                1e-12 * (1.0 + a[(i, i)])
            } else {
                1.0
            };
        }
        let b = jac.transpose() * twist;
        let x = a
            .cholesky()
            .map(|c| c.solve(&b))
            .unwrap_or_else(na::SVector::zeros);
        let mut out = chain.zero();
        for (i, o) in out.iter_mut().enumerate() {
            *o = x[i];
        }
        out
    }

    /// The inverse coordinate changer (thesis ch. 3 §4, §14): the axes'
    /// (θ, θ̇) for CP at `cp_in_station` moving with the twist (v, ω), from
    /// the `current` joints.
    pub fn joint_state_for_cp(
        &self,
        cp_in_station: &Iso3,
        v: &Vec3,
        w: &Vec3,
        current: &[Real],
        config: &IkConfig,
    ) -> Result<(JointVec, JointVec), IkError> {
        let q = self.solve_cp(cp_in_station, current, config)?;
        let qd = self.joint_velocity(&q, v, w);
        Ok((q, qd))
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
