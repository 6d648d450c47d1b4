//! Collision geometry and queries, knowing nothing of LM: a world of rigid
//! solids (robot links, tool fingers, cell objects) placed in STATION, a
//! broad phase on their bounding boxes, and one query per file — distance
//! (clearance), contact (penetration at the present poses) and the swept
//! check of a joint motion between two samples (conservative advancement),
//! so that no step jumps over a contact. parry3d-f64 does the geometry; it
//! is reached only through [`adapter`]. See docs/decisions-collision.md.

pub mod adapter;
pub mod broad;
pub mod contact;
pub mod distance;
pub mod grasp;
pub mod plan;
pub mod sweep;
pub mod world;

pub use contact::Contact;
pub use distance::{Clearance, ClearanceTracker};
pub use grasp::FingerMove;
pub use plan::{check_path, plan, Plan, PlanConfig, PlanError};
pub use sweep::{Sweep, SweepHit};
pub use world::{Carrier, FingerGeometry, RobotGeometry, Solid, SolidId, World, WorldError};

/// Two solids closer than this are touching [mm]: the conservative
/// advancement stops there, and it bounds the error of a reported contact
/// time (as a distance along the motion).
pub const CONTACT_TOLERANCE: crate::math::Real = 1e-3;
