//! Robot models: serial chains loaded from URDF, their kinematics, inverse
//! kinematics and dynamics, and the RACORD interfaces a controller plugs into.
//!
//! Nothing here knows about LM programs: the executive uses these models
//! through [`Chain`] and the [`racord`] traits. Units: [mm], [rad], [s],
//! [kg], [N]; torques [N·mm]. URDF files are in metres and converted on load.

pub mod arm;
pub mod chain;
pub mod dynamics;
pub mod ik;
pub mod kinematics;
pub mod mesh;
pub mod racord;
pub mod urdf;

pub use chain::{Body, Chain, ChainError, Inertial, Joint, JointKind, JointLimits, JointVec, Link};
pub use chain::{Geometry, Shape, MAX_JOINTS};
pub use dynamics::{DynamicsError, DynamicsWorkspace};
pub use ik::{Configuration, IkConfig, IkError, IkSolver};
pub use kinematics::{Jacobian, Lu6};
pub use mesh::{load_obj_groups, MeshError, ObjGroup, TriMesh};
pub use racord::{AxisLevel, AxisSample, CartesianLevel, CartesianLimits, CartesianSample};
pub use urdf::{load_urdf, parse_urdf, GeometryLoading, LoadedChain, UrdfError, UrdfOptions};
