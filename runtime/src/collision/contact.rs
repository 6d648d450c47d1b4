//! Contacts at the present poses: the checked pairs of a robot that touch
//! (closer than [`CONTACT_TOLERANCE`]), with how deep they overlap.

use super::adapter;
use super::world::{SolidId, World};
use super::CONTACT_TOLERANCE;
use crate::math::Real;

/// Two solids touching.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub a: SolidId,
    pub b: SolidId,
    /// how deep they overlap [mm] (0 when they only touch)
    pub depth: Real,
}

impl World {
    /// The checked pairs of robot `robot` touching now.
    pub fn contacts(&self, robot: usize) -> Vec<Contact> {
        let mut out = Vec::new();
        for &(a, b) in self.pairs_of(robot) {
            if let Some(c) = self.contact(a, b) {
                out.push(c);
            }
        }
        out
    }

    /// The contact of two solids now, if they touch.
    pub fn contact(&self, a: SolidId, b: SolidId) -> Option<Contact> {
        if super::broad::aabb_distance(&self.aabb(a), &self.aabb(b)) > CONTACT_TOLERANCE {
            return None;
        }
        let (sa, sb) = (&self.solids[a].shape, &self.solids[b].shape);
        let (pa, pb) = (self.pose(a), self.pose(b));
        let d = adapter::distance(sa, &pa, sb, &pb);
        (d <= CONTACT_TOLERANCE).then(|| Contact {
            a,
            b,
            depth: adapter::penetration(sa, &pa, sb, &pb),
        })
    }
}
