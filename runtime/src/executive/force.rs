//! Force sensing (cell.md, lm.md §6): the wrench robot i's tool (its
//! fingers, or its flange body without a gripper, and what it holds) exerts
//! on the solids not its own, from the contact manifolds of the collision
//! world — each overlapping pair pushes with stiffness × its penetration
//! along the contact normal, applied at the depth-weighted centre of its
//! contact points — in the axes of ROBOT(i), torques about ROBOT(i)'s
//! origin, plus the sensor's noise drawn from the run's seed. FX..MZ,
//! FORCE(i, v, r), PRESSION (the fingers' grip) read it. See
//! docs/decisions-sensors.md.

use super::random::{Rng, Stream};
use super::*;
use crate::cell::ForceSensor;
use crate::collision::adapter;
use crate::math::Vec3;

/// A force and a torque [N, N·mm].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub force: Vec3,
    pub torque: Vec3,
}

/// The force sensors of the cell's robots and their noise.
#[derive(Clone, Debug)]
pub struct ForceSensing {
    /// per robot, its `[robot.force]`
    sensors: Vec<Option<ForceSensor>>,
    noise: Rng,
}

impl ForceSensing {
    pub(super) fn for_cell(cell: &Cell, seed: u64) -> ForceSensing {
        ForceSensing {
            sensors: cell.robots.iter().map(|r| r.force).collect(),
            noise: Rng::new(seed, Stream::Force),
        }
    }
}

impl contacts::Contacts {
    /// The wrench robot `robot`'s (from 0) tool exerts now on the solids
    /// not its robot's, in STATION, torques about `origin` [mm], for a
    /// contact stiffness of `stiffness` [N/mm].
    pub fn tool_wrench(&self, robot: usize, stiffness: Real, origin: &Vec3) -> Wrench {
        let mut w = Wrench::default();
        let Some(r) = self.world.robots.get(robot) else {
            return w;
        };
        for &(a, b) in self.world.pairs_of(robot) {
            // the boxes first: most pairs are apart, and a cell of many
            // solids (objects of several pieces) has thousands of pairs
            let world = &self.world;
            if crate::collision::broad::aabb_distance(&world.aabb(a), &world.aabb(b)) > 0.0 {
                continue;
            }
            if !self.is_tool(robot, a) || r.solids.contains(&b) {
                continue;
            }
            if let Some(p) = pair_wrench(world, a, b, stiffness, origin) {
                w.force += p.force;
                w.torque += p.torque;
            }
        }
        w
    }

    /// The force robot `robot`'s fingers press across their grip now [N]:
    /// of each finger's contacts (with what it holds too), the component
    /// along the direction that finger closes in.
    pub fn finger_squeeze(&self, robot: usize, stiffness: Real) -> Real {
        let Some(r) = self.world.robots.get(robot) else {
            return 0.0;
        };
        let Some((_, fingers)) = &r.gripper else {
            return 0.0;
        };
        let mut squeeze: Real = 0.0;
        for (k, &f) in fingers.iter().enumerate() {
            let world = &self.world;
            let (pf, box_f) = (world.pose(f), world.aabb(f));
            // finger 1 sits at +x of the gripper frame, finger 2 mirrored
            let closing = pf.rotation * Vec3::x() * if k == 0 { -1.0 } else { 1.0 };
            let mut along: Real = 0.0;
            for b in 0..self.world.solids.len() {
                let held = r.held.contains(&b);
                if b == f || (r.solids.contains(&b) && !held) {
                    continue;
                }
                if crate::collision::broad::aabb_distance(&box_f, &world.aabb(b)) > 0.0 {
                    continue;
                }
                if let Some(p) = pair_wrench(world, f, b, stiffness, &Vec3::zeros()) {
                    along += p.force.dot(&closing).max(0.0);
                }
            }
            // the two fingers of one grip press alike: the grip force is
            // the larger of the two
            squeeze = squeeze.max(along);
        }
        squeeze
    }
}

/// What solid `a` exerts on solid `b` when they overlap: stiffness × the
/// deepest penetration along `a`'s normal, at the contact points' centre
/// weighted by their depths; torque about `origin`.
fn pair_wrench(
    world: &crate::collision::World,
    a: crate::collision::SolidId,
    b: crate::collision::SolidId,
    stiffness: Real,
    origin: &Vec3,
) -> Option<Wrench> {
    let (sa, sb) = (&world.solids[a].shape, &world.solids[b].shape);
    let (normal, points) = adapter::contact_patch(sa, &world.pose(a), sb, &world.pose(b))?;
    let deepest = points.iter().map(|p| p.1).fold(0.0, Real::max);
    if deepest <= 0.0 {
        return None;
    }
    let at = pressure_centre(&normal, &points)?;
    let force = normal * (stiffness * deepest);
    Some(Wrench {
        force,
        torque: (at - origin).cross(&force),
    })
}

impl Executive {
    /// Robot `robot`'s (from 0) force sensor, or the error of a robot that
    /// has none (`what` names the variable read).
    fn force_sensor(&self, robot: usize, what: &str) -> Result<ForceSensor, MotionError> {
        self.force
            .sensors
            .get(robot)
            .copied()
            .flatten()
            .ok_or_else(|| {
                motion_err(
                    what,
                    format!(
                        "robot {} ({}) has no force sensor in the cell ([robot.force])",
                        robot + 1,
                        self.robots[robot].name
                    ),
                )
            })
    }

    /// The world's solids of robot `robot` where the executive has it.
    pub(super) fn place_sensing(&mut self, robot: usize) {
        let q = self.robots[robot].q;
        let w = &mut self.contacts.world;
        if robot < w.robots.len() && w.robots[robot].q.as_slice() != q.as_slice() {
            w.place(robot, q.as_slice());
        }
    }

    /// The wrench robot `robot`'s (from 0) tool exerts now, in ROBOT(i)'s
    /// axes and about its origin, without noise.
    pub fn tool_wrench(&mut self, robot: usize) -> Result<Wrench, MotionError> {
        let sensor = self.force_sensor(robot, "FX")?;
        self.place_sensing(robot);
        let r = &self.robots[robot];
        let frame = r.arm.robot_in_station(&r.q);
        let w = self
            .contacts
            .tool_wrench(robot, sensor.stiffness, &frame.translation.vector);
        let inv = frame.rotation.inverse();
        Ok(Wrench {
            force: inv * w.force,
            torque: inv * w.torque,
        })
    }

    /// FX..MZ of robot `robot` (from 0): the component `k` (0..3 force,
    /// 3..6 torque) of the tool's wrench, plus the sensor's noise.
    pub(super) fn read_wrench(&mut self, robot: usize, k: usize) -> Result<Real, MotionError> {
        let name = ["FX", "FY", "FZ", "MX", "MY", "MZ"][k];
        let sensor = self.force_sensor(robot, name)?;
        let w = self.tool_wrench(robot)?;
        let v = if k < 3 { w.force[k] } else { w.torque[k - 3] };
        Ok(v + self.force.noise.normal(sensor.noise))
    }

    /// FORCE(i, v, r): the tool's force along the unit vector of `v`
    /// expressed in frame `r` (its pose in STATION), plus the noise.
    pub(super) fn read_force_along(
        &mut self,
        robot: usize,
        v: &Vec3,
        r: &Iso3,
    ) -> Result<Real, MotionError> {
        let sensor = self.force_sensor(robot, "FORCE")?;
        let n = v.norm();
        if n.is_nan() || n <= 0.0 || !n.is_finite() {
            return Err(motion_err(
                "FORCE",
                "the direction vector has no length (FORCE(i, v, r) needs v /= VECT(0,0,0))",
            ));
        }
        self.place_sensing(robot);
        let rs = &self.robots[robot];
        let origin = rs.arm.robot_in_station(&rs.q).translation.vector;
        let w = self.contacts.tool_wrench(robot, sensor.stiffness, &origin);
        let dir = r.rotation * (v / n);
        Ok(w.force.dot(&dir) + self.force.noise.normal(sensor.noise))
    }

    /// Force channel `channel` (lm.md §6: component `k` of robot `robot`,
    /// from 0) read as a `want`: FX..MZ as the state variables give them,
    /// noise included, and like them guarding the robot's motion when a
    /// stop condition reads it (`JUSQUA SIGN_REE(2050) > 15`).
    pub(super) fn read_force_channel(
        &mut self,
        channel: i64,
        robot: usize,
        k: usize,
        want: crate::vm::ChannelType,
    ) -> Result<crate::vm::ChannelData, MotionError> {
        let name = super::channel::force_channel_name(robot, k);
        // the type first: a wrong read draws no noise
        super::channel::force_channel_value(channel, &name, 0.0, want)?;
        let record = self.robots[robot].task.motion.as_ref().map(|m| m.record);
        self.contacts.sensed(robot, record);
        let v = self.read_wrench(robot, k)?;
        Ok(super::channel::force_channel_value(
            channel, &name, v, want,
        )?)
    }

    /// PRESSION of robot `robot` (from 0): while the fingers hold an object,
    /// the cell's grip force (a position-controlled grasp shows it as no
    /// depth), plus what the fingers press across their grip from their
    /// contacts, with a force sensor. The gripper's own measure: the wrist
    /// sensor's noise is not in it.
    pub(super) fn read_pression(&mut self, robot: usize) -> Real {
        let base = self.robots[robot].tool.pressure;
        let Some(sensor) = self.force.sensors.get(robot).copied().flatten() else {
            return base;
        };
        self.place_sensing(robot);
        base + self.contacts.finger_squeeze(robot, sensor.stiffness)
    }
}

/// Where a contact region's pressure acts: the points (with their depths)
/// are the corners of the overlap and maybe some inside it (parry adds
/// them); the pressure is taken as the depth, linear over the region, so
/// its centre is the depth-weighted centroid of the area of the points'
/// convex polygon in the plane across `normal`. A region of no area (an
/// edge, a vertex) acts at the depth-weighted mean of its points.
fn pressure_centre(normal: &Vec3, points: &[(Vec3, Real)]) -> Option<Vec3> {
    let total: Real = points.iter().map(|p| p.1).sum();
    if total <= 0.0 {
        return None;
    }
    let mean = points.iter().map(|(p, d)| p * *d).sum::<Vec3>() / total;
    let (u, v) = crate::math::orthonormal_pair(normal);
    // the points in the plane, with their depth and height along the normal
    let flat: Vec<[Real; 4]> = points
        .iter()
        .map(|(p, d)| {
            let r = p - mean;
            [r.dot(&u), r.dot(&v), *d, r.dot(normal)]
        })
        .collect();
    let hull = convex_polygon(&flat);
    if hull.len() < 3 {
        return Some(mean);
    }
    // fan from the first corner: each triangle's ∫d dA and ∫d·x dA with
    // the depth linear over it
    let (mut w, mut m) = (0.0, [0.0; 3]);
    let c0 = &flat[hull[0]];
    for k in 1..hull.len() - 1 {
        let (c1, c2) = (&flat[hull[k]], &flat[hull[k + 1]]);
        let area = 0.5 * ((c1[0] - c0[0]) * (c2[1] - c0[1]) - (c2[0] - c0[0]) * (c1[1] - c0[1]));
        let ds = c0[2] + c1[2] + c2[2];
        w += area * ds / 3.0;
        for (j, mj) in m.iter_mut().enumerate() {
            let j = if j == 2 { 3 } else { j };
            let xs = c0[j] + c1[j] + c2[j];
            *mj += area / 12.0 * (ds * xs + c0[2] * c0[j] + c1[2] * c1[j] + c2[2] * c2[j]);
        }
    }
    if w.is_nan() || w.abs() <= 1e-12 {
        return Some(mean);
    }
    Some(mean + u * (m[0] / w) + v * (m[1] / w) + normal * (m[2] / w))
}

/// The corners of the convex polygon of points `[x, y, …]`, counter-
/// clockwise (Andrew's monotone chain); indices into `pts`.
fn convex_polygon(pts: &[[Real; 4]]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    idx.sort_by(|&a, &b| {
        pts[a][0]
            .total_cmp(&pts[b][0])
            .then(pts[a][1].total_cmp(&pts[b][1]))
    });
    let cross = |o: usize, a: usize, b: usize| {
        (pts[a][0] - pts[o][0]) * (pts[b][1] - pts[o][1])
            - (pts[a][1] - pts[o][1]) * (pts[b][0] - pts[o][0])
    };
    // points closer than this to a hull edge's line are on it [mm²]
    const EPS: Real = 1e-9;
    let mut hull: Vec<usize> = Vec::with_capacity(2 * idx.len());
    for pass in 0..2 {
        let start = hull.len();
        let order: Vec<usize> = if pass == 0 {
            idx.clone()
        } else {
            idx.iter().rev().copied().collect()
        };
        for &p in &order {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= EPS
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}
