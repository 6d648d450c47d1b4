//! The world of solids the checks run on: robot links (the URDF collision
//! geometry of each chain body), the fingers of a robot's gripper, and fixed
//! objects, each placed in STATION, with the pairs that are checked. Links
//! of one robot joined by a joint (adjacent bodies, or one body) are never a
//! pair; other pairs of one robot are (self-collision); fixed solids (and a
//! robot's base, which stands still) are never checked against each other.

use std::sync::Arc;

use parry3d_f64::bounding_volume::Aabb;
use thiserror::Error;

use super::adapter::CollisionShape;
use crate::math::{Iso3, Real};
use crate::robot::{Chain, JointKind, TriMesh, MAX_JOINTS};

/// Index of a solid in [`World::solids`].
pub type SolidId = usize;

/// What moves a solid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Carrier {
    /// Fixed in STATION.
    Fixed,
    /// Body `body` (0: the base) of robot `robot` (from 0).
    Body { robot: usize, body: usize },
}

/// One convex shape in the world.
#[derive(Clone, Debug)]
pub struct Solid {
    /// `robot/link` for a robot's link or finger, the object's name otherwise
    pub name: String,
    pub carrier: Carrier,
    pub shape: CollisionShape,
    /// the shape in its carrier's frame (a body frame, or STATION)
    pub shape_in_carrier: Iso3,
    /// the shape in STATION when it was last stored (a fixed solid's pose;
    /// for a carried solid see [`World::pose`]: its body's placement since
    /// is what counts)
    pub(super) stored_pose: Iso3,
    /// its box in STATION at `stored_pose`
    pub(super) stored_aabb: Aabb,
    /// the world's stamp when `stored_pose` was stored: a carried solid's
    /// stored pose holds until its robot is placed again (after a grasp
    /// the held solid keeps the pose it was taken at, bit for bit, until
    /// then)
    pub(super) stored_at: u64,
}

/// A two-finger gripper on a robot's flange: one finger mesh [mm] (inner
/// face x = 0, z along the tool axis), the other its mirror in x.
#[derive(Clone, Debug)]
pub struct FingerGeometry {
    pub mesh: Arc<TriMesh>,
    /// the gripper frame in the flange frame: ROBOT(i) moved back along its
    /// z by the finger length, so the finger tips are at ROBOT(i)
    pub gripper_in_flange: Iso3,
    /// distance between the inner faces [mm]
    pub opening: Real,
}

/// A robot as the world knows it.
#[derive(Clone, Debug)]
pub struct RobotGeometry {
    pub name: String,
    pub chain: Chain,
    pub base_in_station: Iso3,
    /// its solids, links first, then the fingers
    pub solids: Vec<SolidId>,
    /// the gripper and its two finger solids, if it has one
    pub gripper: Option<(FingerGeometry, [SolidId; 2])>,
    /// `rate[b][j]`: how far any point of body b can move per unit of joint
    /// j [mm/rad | mm/mm] (0 for the joints after b)
    pub rate: Vec<[Real; MAX_JOINTS]>,
    /// joints of the last placement [rad | mm]
    pub q: Vec<Real>,
    /// its body frames in STATION at the last placement (base first): a
    /// carried solid's pose is its body's frame times its shape's frame,
    /// found only when asked (see [`World::pose`])
    pub bodies_in_station: [Iso3; MAX_JOINTS + 1],
    /// the world's stamp of the last placement
    pub placed_at: u64,
    /// the solids it holds (in `solids` too, carried by its last body)
    pub held: Vec<SolidId>,
}

/// Geometry the world cannot use.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorldError {
    #[error("{solid}: its mesh spans no volume")]
    FlatMesh { solid: String },
}

/// The solids and the pairs that are checked.
#[derive(Clone, Debug, Default)]
pub struct World {
    pub solids: Vec<Solid>,
    pub robots: Vec<RobotGeometry>,
    /// per robot, the checked pairs with one of its solids first
    pairs_of: Vec<Vec<(SolidId, SolidId)>>,
    /// the sweep's pairs under advancement, kept to spare an allocation a
    /// step
    pub(super) active: Vec<super::sweep::Active>,
    /// the objects of several convex pieces (solids pushed one after the
    /// other, the first named by the object): one rigid body, moved, held
    /// and released whole
    pieces: Vec<std::ops::Range<SolidId>>,
    /// counts every change of a solid's pose or of the pairs: the sweep's
    /// distance bounds hold only while nothing else moved
    pub(super) stamp: u64,
    /// per robot, what its last free sweep left: the stamp just after it
    /// and, per pair of `pairs_of`, a lower bound of the pair's distance
    /// at that placement
    pub(super) sweep_bounds: Vec<super::sweep::SweepBounds>,
    /// per robot, per pair of `pairs_of`: the body carrying its first
    /// solid and, for a pair within the robot, the second's (the sweep's
    /// pass reads these instead of the solids)
    pub(super) pair_bodies: Vec<Vec<super::sweep::PairBodies>>,
    /// counts every change other than a robot's placement (a solid added,
    /// moved in STATION, taken, released, a gripper opened): what the
    /// clearance keeps holds only while it stays
    pub(super) layout: u64,
    /// per body of every robot (robot r's body b at `odometer_base[r] + b`;
    /// index 0 stands for a fixed solid, always 0), a bound of how far any
    /// point of the body has moved in all since it was added [mm]: summed
    /// over the placements, each step bounded by the motion rates
    pub(super) odometer: Vec<Real>,
    pub(super) odometer_base: Vec<usize>,
}

impl World {
    /// An empty world.
    pub fn new() -> World {
        World::default()
    }

    /// Adds a fixed solid from a mesh [mm] placed at `pose` in STATION.
    pub fn add_object(
        &mut self,
        name: &str,
        mesh: &TriMesh,
        pose: Iso3,
    ) -> Result<SolidId, WorldError> {
        let shape = CollisionShape::hull(mesh, false).ok_or_else(|| WorldError::FlatMesh {
            solid: name.to_string(),
        })?;
        Ok(self.push(name.to_string(), Carrier::Fixed, shape, pose))
    }

    /// Adds a fixed object of several convex pieces (each the hull of its
    /// points [mm], all in the object's frame) placed at `pose` in STATION:
    /// one solid per piece, all named `name`, one rigid body. Returns the
    /// first piece's solid. A piece spanning no volume is an error.
    pub fn add_object_pieces(
        &mut self,
        name: &str,
        pieces: &[TriMesh],
        pose: Iso3,
    ) -> Result<SolidId, WorldError> {
        let first = self.solids.len();
        for p in pieces {
            let shape = CollisionShape::hull(p, false).ok_or_else(|| WorldError::FlatMesh {
                solid: name.to_string(),
            })?;
            self.push(name.to_string(), Carrier::Fixed, shape, pose);
        }
        if self.solids.len() > first + 1 {
            self.pieces.push(first..self.solids.len());
        }
        Ok(first)
    }

    /// The solids of the rigid body solid `id` belongs to: its object's
    /// pieces, or itself.
    pub fn body_of(&self, id: SolidId) -> std::ops::Range<SolidId> {
        self.pieces
            .iter()
            .find(|r| r.contains(&id))
            .cloned()
            .unwrap_or(id..id + 1)
    }

    /// Whether solid `id` is a piece of an object other than its first
    /// (which stands for the object: its name, its pose, its holds).
    pub fn is_later_piece(&self, id: SolidId) -> bool {
        self.body_of(id).start != id
    }

    /// Adds a robot's links (and fingers) at joints `q`; returns its index.
    pub fn add_robot(
        &mut self,
        name: &str,
        chain: &Chain,
        base_in_station: Iso3,
        fingers: Option<&FingerGeometry>,
        q: &[Real],
    ) -> Result<usize, WorldError> {
        let robot = self.robots.len();
        let mut ids = Vec::new();
        for (b, body) in chain.bodies.iter().enumerate() {
            for link in &body.links {
                for g in &link.collision {
                    let solid = format!("{name}/{}", link.name);
                    let Some((shape, fix)) = CollisionShape::of(&g.shape) else {
                        return Err(WorldError::FlatMesh { solid });
                    };
                    let local = link.link_in_body * g.shape_in_link * fix;
                    ids.push(self.push(solid, Carrier::Body { robot, body: b }, shape, local));
                }
            }
        }
        let last = chain.bodies.len() - 1;
        let finger_ids = match fingers {
            None => None,
            Some(f) => {
                let mut pair = [0; 2];
                for (k, mirror) in [false, true].into_iter().enumerate() {
                    let solid = format!("{name}/finger{}", k + 1);
                    let shape = CollisionShape::hull(&f.mesh, mirror).ok_or_else(|| {
                        WorldError::FlatMesh {
                            solid: solid.clone(),
                        }
                    })?;
                    let local = finger_in_body(chain, f, mirror);
                    pair[k] = self.push(solid, Carrier::Body { robot, body: last }, shape, local);
                    ids.push(pair[k]);
                }
                Some(pair)
            }
        };
        let rate = motion_rates(chain, &ids, &self.solids);
        if self.odometer.is_empty() {
            self.odometer.push(0.0);
        }
        self.odometer_base.push(self.odometer.len());
        self.odometer
            .resize(self.odometer.len() + chain.bodies.len(), 0.0);
        self.robots.push(RobotGeometry {
            name: name.to_string(),
            chain: chain.clone(),
            base_in_station,
            solids: ids,
            gripper: fingers.cloned().zip(finger_ids),
            rate,
            q: q.to_vec(),
            bodies_in_station: [Iso3::identity(); MAX_JOINTS + 1],
            placed_at: 0,
            held: Vec::new(),
        });
        self.place(robot, q);
        self.make_pairs();
        Ok(robot)
    }

    fn push(
        &mut self,
        name: String,
        carrier: Carrier,
        shape: CollisionShape,
        local: Iso3,
    ) -> SolidId {
        let aabb = shape.aabb(&local);
        self.stamp += 1;
        self.layout += 1;
        self.solids.push(Solid {
            name,
            carrier,
            shape,
            shape_in_carrier: local,
            stored_pose: local,
            stored_aabb: aabb,
            stored_at: self.stamp,
        });
        self.solids.len() - 1
    }

    /// Places robot `robot`'s solids at joints `q` [rad | mm].
    pub fn place(&mut self, robot: usize, q: &[Real]) {
        let bodies = self.robots[robot].chain.body_poses(q);
        self.place_bodies(robot, q, bodies);
    }

    /// [`World::place`] with the chain's body frames at `q` in its base
    /// frame already computed (`Chain::body_poses`, base first): a caller
    /// that has them (a path sample's FK) shares them.
    ///
    /// Only the body frames are kept: a solid's pose and box are found when
    /// a check asks for them ([`World::pose`], [`World::aabb`]), by the same
    /// product as before, so most solids of a sample that no pair needs
    /// cost nothing.
    pub fn place_bodies(&mut self, robot: usize, q: &[Real], bodies: [Iso3; MAX_JOINTS + 1]) {
        self.place_moved(robot, q, &bodies, None);
    }

    /// [`World::place_bodies`] given, when the caller has it, how far each
    /// body can have moved from the last placement (`moved[b]` [mm], at
    /// least Σ_j rate[b][j]·|Δq_j|: the sweep's step).
    pub(super) fn place_moved(
        &mut self,
        robot: usize,
        q: &[Real],
        bodies: &[Iso3; MAX_JOINTS + 1],
        moved: Option<&[Real; MAX_JOINTS + 1]>,
    ) {
        self.stamp += 1;
        let r = &mut self.robots[robot];
        // each body in STATION once (a body may carry several solids)
        let nb = r.chain.bodies.len();
        for (s, b) in r.bodies_in_station.iter_mut().zip(bodies).take(nb) {
            *s = r.base_in_station * *b;
        }
        r.placed_at = self.stamp;
        // how far each body moved: no farther than along the straight
        // joint line from the last placement, whatever the path between
        // (the rates bound every point's speed along it); each sum rounded
        // up, so the odometers never fall short
        let odometer = &mut self.odometer[self.odometer_base[robot]..][..nb];
        if let Some(moved) = moved {
            for (o, m) in odometer.iter_mut().zip(moved) {
                *o = (*o + m) * super::sweep::ROUND_UP;
            }
        } else if r.q.len() == q.len() {
            for (o, row) in odometer.iter_mut().zip(&r.rate) {
                let mut t = 0.0;
                for ((rate, a), b) in row.iter().zip(&r.q).zip(q) {
                    t += rate * (b - a).abs();
                }
                *o = (*o + t) * super::sweep::ROUND_UP;
            }
        } else {
            // (no bound: what counts on the odometers is forgotten)
            self.layout += 1;
        }
        r.q.clear();
        r.q.extend_from_slice(q);
    }

    /// The index in `odometer` of the body carrying solid `id` (0 for a
    /// fixed solid).
    pub(super) fn odometer_of(&self, id: SolidId) -> usize {
        match self.solids[id].carrier {
            Carrier::Fixed => 0,
            Carrier::Body { robot, body } => self.odometer_base[robot] + body,
        }
    }

    /// Solid `id` in STATION now: a fixed solid where it stands, a carried
    /// one at its body's frame of the last placement times its shape's
    /// frame (until its robot is placed again after a grasp, where it was
    /// taken).
    #[inline]
    pub fn pose(&self, id: SolidId) -> Iso3 {
        let s = &self.solids[id];
        match s.carrier {
            Carrier::Body { robot, body } if self.robots[robot].placed_at > s.stored_at => {
                self.robots[robot].bodies_in_station[body] * s.shape_in_carrier
            }
            _ => s.stored_pose,
        }
    }

    /// Solid `id`'s box in STATION now (see [`World::pose`]).
    #[inline]
    pub fn aabb(&self, id: SolidId) -> Aabb {
        let s = &self.solids[id];
        match s.carrier {
            Carrier::Body { robot, .. } if self.robots[robot].placed_at > s.stored_at => {
                s.shape.aabb(&self.pose(id))
            }
            _ => s.stored_aabb,
        }
    }

    /// Stores solid `id`'s pose now as its own (before its carrier
    /// changes).
    pub(super) fn store_pose(&mut self, id: SolidId) {
        let (pose, aabb) = (self.pose(id), self.aabb(id));
        let s = &mut self.solids[id];
        s.stored_pose = pose;
        s.stored_aabb = aabb;
        s.stored_at = self.stamp;
    }

    /// Sets the opening of robot `robot`'s gripper [mm] (the fingers move
    /// symmetrically); no effect on a robot without one.
    pub fn set_opening(&mut self, robot: usize, opening: Real) {
        let r = &mut self.robots[robot];
        let Some((f, ids)) = &mut r.gripper else {
            return;
        };
        f.opening = opening;
        self.layout += 1;
        for (k, &id) in ids.iter().enumerate() {
            self.solids[id].shape_in_carrier = finger_in_body(&r.chain, f, k == 1);
        }
        let q = r.q.clone();
        self.place(robot, &q);
    }

    /// Puts fixed solid `id` at `pose` in STATION (an object's drawn
    /// uncertainty), with the other pieces of its object; no effect on a
    /// solid a robot carries.
    pub fn move_fixed(&mut self, id: SolidId, pose: Iso3) {
        self.stamp += 1;
        self.layout += 1;
        for k in self.body_of(id) {
            let s = &mut self.solids[k];
            if s.carrier == Carrier::Fixed {
                s.stored_pose = pose;
                s.shape_in_carrier = pose;
                s.stored_aabb = s.shape.aabb(&pose);
                s.stored_at = self.stamp;
            }
        }
    }

    /// The pairs checked when robot `robot` moves, its solid first.
    pub fn pairs_of(&self, robot: usize) -> &[(SolidId, SolidId)] {
        self.pairs_of.get(robot).map_or(&[], |p| p.as_slice())
    }

    /// Whether two solids are ever checked against each other.
    pub fn checked(&self, a: SolidId, b: SolidId) -> bool {
        match (self.solids[a].carrier, self.solids[b].carrier) {
            (Carrier::Fixed, Carrier::Fixed) => false,
            (
                Carrier::Body {
                    robot: ra,
                    body: ba,
                },
                Carrier::Body {
                    robot: rb,
                    body: bb,
                },
            ) => ra != rb || ba.abs_diff(bb) > 1,
            // a robot's base stands still in STATION like a fixed solid
            (Carrier::Fixed, Carrier::Body { body, .. })
            | (Carrier::Body { body, .. }, Carrier::Fixed) => body != 0,
        }
    }

    /// The motion rates and checked pairs again, after a solid changed
    /// carrier (a grasp or a release).
    pub(super) fn rebuild(&mut self) {
        self.stamp += 1;
        self.layout += 1;
        for r in 0..self.robots.len() {
            let rate = motion_rates(&self.robots[r].chain, &self.robots[r].solids, &self.solids);
            self.robots[r].rate = rate;
        }
        self.make_pairs();
    }

    /// The checked pairs of every robot, and their bodies.
    fn make_pairs(&mut self) {
        self.pairs_of = self.list_pairs();
        self.pair_bodies = self
            .pairs_of
            .iter()
            .enumerate()
            .map(|(robot, pairs)| {
                pairs
                    .iter()
                    .map(|&(a, b)| {
                        let body = |id: SolidId| match self.solids[id].carrier {
                            Carrier::Body { robot: r, body } if r == robot => Some(body),
                            _ => None,
                        };
                        let (a, own) = (body(a), body(b));
                        let channel = match (a, own) {
                            (Some(ba), Some(bb)) => {
                                ba.max(bb) * super::sweep::CHANNELS_ROW + ba.min(bb)
                            }
                            (Some(ba), None) => ba * super::sweep::CHANNELS_ROW,
                            // (never for a robot's own solid: the channel
                            // that stays +∞, so the pair is never skipped)
                            _ => super::sweep::CHANNELS_ROW * super::sweep::CHANNELS_ROW,
                        };
                        super::sweep::PairBodies { a, own, channel }
                    })
                    .collect()
            })
            .collect();
    }

    fn list_pairs(&self) -> Vec<Vec<(SolidId, SolidId)>> {
        let mut out = vec![Vec::new(); self.robots.len()];
        for (r, pairs) in out.iter_mut().enumerate() {
            for &a in &self.robots[r].solids {
                for b in 0..self.solids.len() {
                    // a pair within the robot is listed once
                    let own = self.robots[r].solids.contains(&b);
                    if (own && b <= a) || !self.checked(a, b) {
                        continue;
                    }
                    pairs.push((a, b));
                }
            }
        }
        out
    }

    /// The largest [`World::travel`] of robot `robot`'s solids for `dq` [mm].
    pub fn max_travel(&self, robot: usize, dq: &[Real]) -> Real {
        self.robots[robot]
            .solids
            .iter()
            .map(|&id| self.travel(id, dq))
            .fold(0.0, Real::max)
    }

    /// The bound of how far any point of solid `id` moves when its robot
    /// goes in a straight joint line by `dq` [mm] (0 for a fixed solid).
    pub fn travel(&self, id: SolidId, dq: &[Real]) -> Real {
        match self.solids[id].carrier {
            Carrier::Fixed => 0.0,
            Carrier::Body { robot, body } => self.robots[robot].rate[body]
                .iter()
                .zip(dq)
                .map(|(r, d)| r * d.abs())
                .sum(),
        }
    }
}

/// A finger's shape in the flange's body frame at the gripper's opening.
fn finger_in_body(chain: &Chain, f: &FingerGeometry, mirror: bool) -> Iso3 {
    f.finger_in_body(chain, f.opening, mirror)
}

impl FingerGeometry {
    /// The first finger's mesh frame (the second's with `mirror`, its mesh
    /// mirrored in x) in the flange's body frame of `chain`, the fingers
    /// `opening` [mm] apart.
    pub fn finger_in_body(&self, chain: &Chain, opening: Real, mirror: bool) -> Iso3 {
        let half = 0.5 * opening;
        let x = if mirror { -half } else { half };
        chain.flange_in_body * self.gripper_in_flange * Iso3::translation(x, 0.0, 0.0)
    }
}

/// `rate[b][j]` of [`RobotGeometry`]: a point p of body b moves by at most
/// Σ_j |Δq_j|·|p − pivot_j| on a straight joint line (revolute j), or
/// |Δq_j| (prismatic j); |p − pivot_j| is bounded along the chain by the
/// joint offsets (and prismatic strokes) from joint j to body b, plus the
/// radius of b's shapes about its frame. Configuration-independent, so a
/// step that keeps within the distance found can never pass through a body.
fn motion_rates(chain: &Chain, ids: &[SolidId], solids: &[Solid]) -> Vec<[Real; MAX_JOINTS]> {
    let n = chain.bodies.len();
    let mut radius = vec![0.0 as Real; n];
    for &id in ids {
        let s = &solids[id];
        if let Carrier::Body { body, .. } = s.carrier {
            let r = s.shape_in_carrier.translation.vector.norm() + s.shape.radius;
            radius[body] = radius[body].max(r);
        }
    }
    // the offset from body k's frame to body k+1's frame (joint k), its
    // stroke included for a prismatic joint
    let offset: Vec<Real> = chain
        .joints
        .iter()
        .map(|j| {
            let stroke = match j.kind {
                JointKind::Prismatic => j.limits.min.abs().max(j.limits.max.abs()),
                _ => 0.0,
            };
            j.origin.translation.vector.norm() + if stroke.is_finite() { stroke } else { 1e6 }
        })
        .collect();
    let mut rate = vec![[0.0; MAX_JOINTS]; n];
    for (b, row) in rate.iter_mut().enumerate().skip(1) {
        for (j, (r, joint)) in row.iter_mut().zip(&chain.joints).take(b).enumerate() {
            *r = match joint.kind {
                JointKind::Prismatic => 1.0,
                // pivot of joint j = body j+1's origin
                _ => offset[j + 1..b].iter().sum::<Real>() + radius[b],
            };
        }
    }
    rate
}

/// The length of a finger mesh along the tool axis: its largest z [mm].
pub fn finger_length(mesh: &TriMesh) -> Real {
    mesh.bounds().1.z
}
