//! The serial chain: moving joints, the rigid bodies between them, and what
//! each body carries (URDF links, merged inertia, collision geometry).
//!
//! A chain is built once (from URDF, see [`super::urdf`]) and then read by
//! the kinematics and dynamics without allocation. Body 0 is the base; body
//! `i` (1-based) is moved by joint `i - 1`. Fixed URDF joints are folded in:
//! their links become part of the body they hang on.

use std::sync::Arc;

use nalgebra as na;
use thiserror::Error;

use super::mesh::TriMesh;
use crate::math::{Iso3, Mat3, Real, Vec3};

/// The most moving joints a chain may have; joint vectors are fixed arrays
/// of this size so that kinematics never allocates.
pub const MAX_JOINTS: usize = 8;

/// A joint vector: [rad] for revolute joints, [mm] for prismatic ones.
#[derive(Clone, Copy, PartialEq)]
pub struct JointVec {
    values: [Real; MAX_JOINTS],
    len: u8,
}

impl JointVec {
    /// `n` zeros; `None` when `n` exceeds [`MAX_JOINTS`].
    pub fn zeros(n: usize) -> Option<JointVec> {
        (n <= MAX_JOINTS).then_some(JointVec {
            values: [0.0; MAX_JOINTS],
            len: n as u8,
        })
    }

    /// A copy of `q`; `None` when it is longer than [`MAX_JOINTS`].
    pub fn from_slice(q: &[Real]) -> Option<JointVec> {
        let mut v = JointVec::zeros(q.len())?;
        v.values[..q.len()].copy_from_slice(q);
        Some(v)
    }

    /// A joint vector of `N` values, `N` checked at compile time.
    pub fn from_array<const N: usize>(a: [Real; N]) -> JointVec {
        const { assert!(N <= MAX_JOINTS) };
        let mut values = [0.0; MAX_JOINTS];
        values[..N].copy_from_slice(&a);
        JointVec {
            values,
            len: N as u8,
        }
    }

    pub fn as_slice(&self) -> &[Real] {
        &self.values[..self.len as usize]
    }

    pub fn as_mut_slice(&mut self) -> &mut [Real] {
        &mut self.values[..self.len as usize]
    }
}

impl std::ops::Deref for JointVec {
    type Target = [Real];
    fn deref(&self) -> &[Real] {
        self.as_slice()
    }
}

impl std::ops::DerefMut for JointVec {
    fn deref_mut(&mut self) -> &mut [Real] {
        self.as_mut_slice()
    }
}

impl std::fmt::Debug for JointVec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

/// How a joint moves its child body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis between limits [rad].
    Revolute,
    /// Rotation about the axis without limits.
    Continuous,
    /// Translation along the axis between limits [mm].
    Prismatic,
}

impl JointKind {
    pub fn is_prismatic(self) -> bool {
        self == JointKind::Prismatic
    }
}

/// Position, speed and effort limits of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest position [rad | mm]; −∞ for a continuous joint.
    pub min: Real,
    /// Highest position [rad | mm]; +∞ for a continuous joint.
    pub max: Real,
    /// Highest speed [rad/s | mm/s].
    pub velocity: Real,
    /// Highest torque [N·mm] or force [N], where the URDF gives one.
    pub effort: Option<Real>,
}

/// A moving joint of the chain.
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// The joint frame at q = 0 in the frame of the body before it.
    pub origin: Iso3,
    /// Unit axis in the joint frame.
    pub axis: na::Unit<Vec3>,
    pub limits: JointLimits,
}

impl Joint {
    /// The child body's frame in the parent body's frame at joint value `q`.
    #[inline]
    pub fn child_in_parent(&self, q: Real) -> Iso3 {
        match self.kind {
            JointKind::Prismatic => {
                let mut t = self.origin;
                t.translation.vector += self.origin.rotation * (self.axis.into_inner() * q);
                t
            }
            JointKind::Revolute | JointKind::Continuous => {
                let (s, c) = (0.5 * q).sin_cos();
                let a = self.axis.into_inner() * s;
                let turn = na::UnitQuaternion::new_unchecked(na::Quaternion::new(c, a.x, a.y, a.z));
                Iso3::from_parts(self.origin.translation, self.origin.rotation * turn)
            }
        }
    }

    /// Whether `q` is within the position limits (with `tolerance`).
    pub fn admits(&self, q: Real, tolerance: Real) -> bool {
        q >= self.limits.min - tolerance && q <= self.limits.max + tolerance
    }
}

/// Mass properties of a body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// [kg]
    pub mass: Real,
    /// Centre of mass in the body frame [mm].
    pub com: Vec3,
    /// Inertia about the centre of mass, body axes [kg·mm²].
    pub inertia: Mat3,
}

impl Default for Inertial {
    fn default() -> Self {
        Inertial {
            mass: 0.0,
            com: Vec3::zeros(),
            inertia: Mat3::zeros(),
        }
    }
}

impl Inertial {
    /// `self` and `other` (both in the same frame) as one rigid body.
    pub fn merged(&self, other: &Inertial) -> Inertial {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            // Massless parts still carry rotational inertia in some URDFs
            // (the toolbox PUMA's link 1): keep it about the first origin.
            return Inertial {
                mass: 0.0,
                com: self.com,
                inertia: self.inertia + other.inertia,
            };
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |i: &Inertial| {
            let d = i.com - com;
            i.inertia + (Mat3::identity() * d.dot(&d) - d * d.transpose()) * i.mass
        };
        Inertial {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }

    /// The same body described in a frame where this one's frame is `pose`.
    pub fn transformed(&self, pose: &Iso3) -> Inertial {
        let r = pose.rotation.to_rotation_matrix().into_inner();
        Inertial {
            mass: self.mass,
            com: (pose * na::Point3::from(self.com)).coords,
            inertia: r * self.inertia * r.transpose(),
        }
    }
}

/// A collision or visual shape, in its own frame [mm].
#[derive(Clone, Debug)]
pub enum Shape {
    Box {
        half_extents: Vec3,
    },
    /// Axis along z, centred on the origin.
    Cylinder {
        radius: Real,
        half_length: Real,
    },
    /// Axis along z, centred on the origin; `half_length` excludes the caps.
    Capsule {
        radius: Real,
        half_length: Real,
    },
    Sphere {
        radius: Real,
    },
    Mesh(Arc<TriMesh>),
}

/// A shape placed in a link.
#[derive(Clone, Debug)]
pub struct Geometry {
    pub shape: Shape,
    pub shape_in_link: Iso3,
}

/// A URDF link as carried by a body.
#[derive(Clone, Debug)]
pub struct Link {
    pub name: String,
    /// The link frame in its body's frame (identity for the body's own link).
    pub link_in_body: Iso3,
    pub collision: Vec<Geometry>,
    pub visual: Vec<Geometry>,
}

/// A rigid body between two moving joints.
#[derive(Clone, Debug, Default)]
pub struct Body {
    pub links: Vec<Link>,
    /// Merged mass properties of the links, in the body frame.
    pub inertial: Inertial,
}

/// Malformed chains.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ChainError {
    #[error("the chain has {count} moving joints; at most {max} are supported")]
    TooManyJoints { count: usize, max: usize },
    #[error("the chain needs {expected} bodies for {joints} joints, got {got}")]
    BodyCount {
        joints: usize,
        expected: usize,
        got: usize,
    },
    #[error("joint `{joint}`: limits min {min} > max {max}")]
    InvertedLimits { joint: String, min: Real, max: Real },
}

/// A serial chain from its base to its flange.
#[derive(Clone, Debug)]
pub struct Chain {
    pub name: String,
    pub joints: Vec<Joint>,
    /// `joints.len() + 1` bodies; body 0 is the base.
    pub bodies: Vec<Body>,
    /// The URDF link that carries the tool.
    pub flange_link: String,
    /// The flange frame in the last body's frame.
    pub flange_in_body: Iso3,
    /// A characteristic length [mm] (sum of the offsets along the chain),
    /// used to weigh positions against angles in IK and the singularity
    /// measure.
    pub reach: Real,
}

impl Chain {
    /// Check the parts and build the chain.
    pub fn new(
        name: String,
        joints: Vec<Joint>,
        bodies: Vec<Body>,
        flange_link: String,
        flange_in_body: Iso3,
    ) -> Result<Chain, ChainError> {
        if joints.len() > MAX_JOINTS {
            return Err(ChainError::TooManyJoints {
                count: joints.len(),
                max: MAX_JOINTS,
            });
        }
        if bodies.len() != joints.len() + 1 {
            return Err(ChainError::BodyCount {
                joints: joints.len(),
                expected: joints.len() + 1,
                got: bodies.len(),
            });
        }
        for j in &joints {
            if j.limits.min > j.limits.max {
                return Err(ChainError::InvertedLimits {
                    joint: j.name.clone(),
                    min: j.limits.min,
                    max: j.limits.max,
                });
            }
        }
        let mut reach: Real = joints
            .iter()
            .map(|j| j.origin.translation.vector.norm())
            .sum::<Real>()
            + flange_in_body.translation.vector.norm();
        for j in &joints {
            if j.kind.is_prismatic() && j.limits.max.is_finite() && j.limits.min.is_finite() {
                reach += (j.limits.max - j.limits.min).abs();
            }
        }
        Ok(Chain {
            name,
            joints,
            bodies,
            flange_link,
            flange_in_body,
            reach: reach.max(1.0),
        })
    }

    /// Number of moving joints.
    #[inline]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joint vector of all zeros.
    pub fn zero(&self) -> JointVec {
        // `new` bounds the joint count by MAX_JOINTS.
        JointVec::zeros(self.dof()).unwrap_or(JointVec {
            values: [0.0; MAX_JOINTS],
            len: MAX_JOINTS as u8,
        })
    }

    /// Names of the links and the body carrying each, base first.
    pub fn link_names(&self) -> impl Iterator<Item = (&str, usize)> {
        self.bodies
            .iter()
            .enumerate()
            .flat_map(|(b, body)| body.links.iter().map(move |l| (l.name.as_str(), b)))
    }

    /// The body carrying link `name` and the link's frame in it.
    pub fn find_link(&self, name: &str) -> Option<(usize, &Link)> {
        self.bodies
            .iter()
            .enumerate()
            .find_map(|(b, body)| body.links.iter().find(|l| l.name == name).map(|l| (b, l)))
    }

    /// Total mass of the moving bodies [kg].
    pub fn moving_mass(&self) -> Real {
        self.bodies[1..].iter().map(|b| b.inertial.mass).sum()
    }
}
