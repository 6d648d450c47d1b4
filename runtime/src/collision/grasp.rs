//! The gripper's fingers and what they hold: the opening moved by
//! conservative advancement (each finger translates by half the change, so
//! a pair's distance d is safe for a change of 2·d), stopping at the first
//! contact; a held solid carried by the robot's last body (checked with the
//! robot against everything else, never against the fingers and the links
//! next to it), and released where it is.

use super::broad::aabb_distance;
use super::world::{Carrier, SolidId, World};
use super::CONTACT_TOLERANCE;
use crate::math::Real;

/// What a move of the fingers reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FingerMove {
    /// the opening the fingers are at [mm]
    pub opening: Real,
    /// the first contact on the way: a finger and the other solid
    pub hit: Option<(SolidId, SolidId)>,
}

impl World {
    /// The opening of robot `robot`'s gripper [mm] (`None` without one).
    pub fn opening(&self, robot: usize) -> Option<Real> {
        self.robots[robot].gripper.as_ref().map(|(f, _)| f.opening)
    }

    /// Moves robot `robot`'s fingers from their opening to `target` [mm],
    /// stopping at the first contact of a finger with a solid of a checked
    /// pair that `skip` does not exclude. The fingers are left there.
    pub fn move_fingers(
        &mut self,
        robot: usize,
        target: Real,
        skip: &dyn Fn(SolidId, SolidId) -> bool,
    ) -> FingerMove {
        let Some((f, ids)) = &self.robots[robot].gripper else {
            return FingerMove {
                opening: target,
                hit: None,
            };
        };
        let (o0, ids) = (f.opening, *ids);
        let change = target - o0;
        // each finger moves by half the change of the opening
        let reach = 0.5 * change.abs();
        // the pairs the move can close: their boxes within reach now
        let pairs: Vec<(SolidId, SolidId)> = self
            .pairs_of(robot)
            .iter()
            .copied()
            .filter(|&(a, b)| {
                ids.contains(&a)
                    && !skip(a, b)
                    && aabb_distance(&self.aabb(a), &self.aabb(b)) <= reach
            })
            .collect();
        if pairs.is_empty() || reach == 0.0 {
            self.set_opening(robot, target);
            return FingerMove {
                opening: target,
                hit: None,
            };
        }
        let mut s = 0.0;
        loop {
            let opening = o0 + s * change;
            self.set_opening(robot, opening);
            let mut d_min = Real::INFINITY;
            for &(a, b) in &pairs {
                let d = self.distance(a, b);
                if d <= CONTACT_TOLERANCE {
                    return FingerMove {
                        opening,
                        hit: Some((a, b)),
                    };
                }
                d_min = d_min.min(d);
            }
            // no pair can touch before the fingers have moved by d_min
            s += d_min / reach;
            if s >= 1.0 {
                break;
            }
        }
        self.set_opening(robot, target);
        FingerMove {
            opening: target,
            hit: None,
        }
    }

    /// Whether solid `id` is fixed in STATION (a cell object not held).
    pub fn is_fixed(&self, id: SolidId) -> bool {
        self.solids[id].carrier == Carrier::Fixed
    }

    /// The robot holding solid `id` (from 0), if a robot holds it.
    pub fn holder(&self, id: SolidId) -> Option<usize> {
        self.robots.iter().position(|r| r.held.contains(&id))
    }

    /// Robot `robot` takes fixed solid `id` where it is, with the other
    /// pieces of its object: from now on they are carried by the robot's
    /// last body.
    pub fn hold(&mut self, robot: usize, id: SolidId) {
        if !self.is_fixed(id) {
            return;
        }
        let r = &self.robots[robot];
        let last = r.chain.bodies.len() - 1;
        let body = r.base_in_station * r.chain.body_poses(&r.q)[last];
        for k in self.body_of(id) {
            // it keeps the pose it is taken at until the robot moves
            self.store_pose(k);
            let s = &mut self.solids[k];
            s.carrier = Carrier::Body { robot, body: last };
            s.shape_in_carrier = body.inverse() * s.stored_pose;
            let r = &mut self.robots[robot];
            r.solids.push(k);
            r.held.push(k);
        }
        self.rebuild();
    }

    /// Solid `id`, held by a robot, stays where it is, fixed in STATION,
    /// with the other pieces of its object.
    pub fn release(&mut self, id: SolidId) {
        let Some(robot) = self.holder(id) else {
            return;
        };
        let body = self.body_of(id);
        for k in body.clone() {
            self.store_pose(k);
            let s = &mut self.solids[k];
            s.carrier = Carrier::Fixed;
            s.shape_in_carrier = s.stored_pose;
        }
        let r = &mut self.robots[robot];
        r.solids.retain(|x| !body.contains(x));
        r.held.retain(|x| !body.contains(x));
        self.rebuild();
    }

    /// The solid named `name` (a cell object's name), if any.
    pub fn solid_named(&self, name: &str) -> Option<SolidId> {
        self.solids
            .iter()
            .position(|s| s.name.eq_ignore_ascii_case(name))
    }
}
