//! What a contact does (cell.md): every trajectory step of every motion is
//! swept through the collision world ([`crate::collision`]) from the joints
//! of the last sample to the new ones. An unexpected contact is a runtime
//! error naming the two solids and the time, the robot stopped where the
//! contact begins; with `--collisions warn` it is recorded (once per pair,
//! until the pair separates) and the motion goes on. The clearance of each
//! robot to every solid not its own is kept per motion and over the run.

use crate::cell::Cell;
use crate::collision::{
    Carrier, Clearance, ClearanceTracker, FingerGeometry, FingerMove, SolidId, World,
    CONTACT_TOLERANCE,
};
use crate::math::{Iso3, Real};
use crate::robot::MAX_JOINTS;

use super::{Executive, MotionError};

/// What an unexpected contact does (`lm run --collisions`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OnContact {
    /// a runtime error; the robot stops at the contact
    #[default]
    Error,
    /// reported, and the run goes on
    Warn,
}

/// One contact of the run (the report's `collisions`).
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionEvent {
    /// when it began [s]
    pub t: Real,
    /// the line of the statement whose motion made it
    pub line: u32,
    /// the robot's solid (`robot/link`)
    pub a: String,
    /// the other solid
    pub b: String,
}

/// The closest approach of a robot to a solid not its own.
#[derive(Clone, Debug, PartialEq)]
pub struct ClearanceRecord {
    /// [mm]
    pub distance: Real,
    /// the robot's solid
    pub a: String,
    /// the other solid
    pub b: String,
}

/// The executive's collision state.
#[derive(Clone, Debug, Default)]
pub struct Contacts {
    pub world: World,
    pub on_contact: OnContact,
    /// contacts reported (with [`OnContact::Warn`], or the one that stopped
    /// the run)
    pub events: Vec<CollisionEvent>,
    /// pairs touching now (reported, not reported again until apart)
    touching: Vec<(SolidId, SolidId)>,
    /// per motion record, the closest approach
    motion: Vec<Option<Clearance>>,
    /// per robot, the closest approach over the run
    robot: Vec<Option<Clearance>>,
    /// per robot, what its clearance keeps between samples
    trackers: Vec<ClearanceTracker>,
    /// per robot, how deep its tool may go in an expected contact [mm]
    /// (`[robot.force] max_penetration`; 0 without it)
    allowance: Vec<Real>,
    /// the robot (from 0) and motion record whose stop condition the VM is
    /// monitoring
    watched: Option<(usize, usize)>,
    /// per motion record, whether its stop condition read the moving
    /// robot's force or contact variables: its tool's contacts are expected
    guarded: Vec<bool>,
    /// expected contacts still touching (allowed until they separate)
    expected: Vec<(SolidId, SolidId)>,
    /// the cell's fixtures (`[[object]] fixture = true`): never grasped
    fixtures: Vec<SolidId>,
    /// every grasp and release of the run, in order (the replay moves the
    /// objects with them; a few dozen bytes each)
    pub holds: Vec<HoldChange>,
    /// the end of the last step swept [s]: when a grasp or release happens
    pub(super) now: Real,
}

/// A solid taken or let go at `t` [s]: from then on it is carried by
/// `carrier` at `solid_in_carrier` (a body frame of a robot, or STATION).
#[derive(Clone, Debug)]
pub struct HoldChange {
    pub t: Real,
    pub solid: SolidId,
    pub carrier: crate::collision::Carrier,
    pub solid_in_carrier: Iso3,
}

impl Contacts {
    /// The world of the cell: its robots (links, fingers open) at their
    /// home joints, and its objects.
    pub fn for_cell(cell: &Cell) -> Contacts {
        let mut world = World::new();
        let mut fixtures = Vec::new();
        for o in &cell.objects {
            // a mesh with no volume cannot touch anything: left out (the
            // cell loader already refuses an empty mesh)
            let added = if o.pieces.is_empty() {
                world.add_object(&o.name, &o.mesh, o.pose_in_station)
            } else {
                world.add_object_pieces(&o.name, &o.pieces, o.pose_in_station)
            };
            if let Ok(id) = added {
                if o.fixture {
                    fixtures.push(id);
                }
            }
        }
        for r in &cell.robots {
            let fingers = r.gripper.as_ref().map(|g| FingerGeometry {
                gripper_in_flange: r.arm.tool_in_flange
                    * crate::math::Iso3::translation(
                        0.0,
                        0.0,
                        -crate::collision::world::finger_length(&g.finger),
                    ),
                mesh: g.finger.clone(),
                opening: g.max_opening,
            });
            if world
                .add_robot(
                    &r.name,
                    &r.arm.chain,
                    r.arm.base_in_station,
                    fingers.as_ref(),
                    r.home.as_slice(),
                )
                .is_err()
            {
                // a finger mesh with no volume: the robot without fingers
                let _ = world.add_robot(
                    &r.name,
                    &r.arm.chain,
                    r.arm.base_in_station,
                    None,
                    r.home.as_slice(),
                );
            }
        }
        Contacts {
            allowance: cell
                .robots
                .iter()
                .map(|r| r.force.map_or(0.0, |f| f.max_penetration))
                .collect(),
            robot: vec![None; world.robots.len()],
            trackers: vec![ClearanceTracker::default(); world.robots.len()],
            world,
            fixtures,
            ..Contacts::default()
        }
    }

    /// Whether solid `id` is a cell object the fingers can take: fixed in
    /// STATION (not held) and not one of the cell's fixtures.
    pub fn graspable(&self, id: SolidId) -> bool {
        self.world.is_fixed(id) && !self.fixtures.contains(&self.world.body_of(id).start)
    }

    /// The VM monitors the stop condition of motion record `record` of
    /// robot `robot` (from 0) from now on.
    pub(super) fn watching(&mut self, robot: usize, record: usize) {
        self.watched = Some((robot, record));
    }

    /// The program read a force or contact variable (FX..MZ, FORCE,
    /// CONTACT, PRESSION) of robot `robot` (from 0) while its motion
    /// `record` runs: when that motion's stop condition is being monitored
    /// (the VM evaluates it first when the motion starts, before any
    /// sample), the motion is guarded and its tool's contacts are expected.
    pub(super) fn sensed(&mut self, robot: usize, record: Option<usize>) {
        if let (Some(w), Some(rec)) = (self.watched, record) {
            if w == (robot, rec) {
                if self.guarded.len() <= rec {
                    self.guarded.resize(rec + 1, false);
                }
                self.guarded[rec] = true;
            }
        }
    }

    /// Whether motion record `record` is guarded (see [`Contacts::sensed`]).
    pub fn guarded(&self, record: usize) -> bool {
        self.guarded.get(record).copied().unwrap_or(false)
    }

    /// Whether solid `id` is robot `robot`'s tool: its fingers, or without
    /// a gripper the solids of its flange body.
    pub fn is_tool(&self, robot: usize, id: SolidId) -> bool {
        let Some(r) = self.world.robots.get(robot) else {
            return false;
        };
        // what the tool holds touches like the tool (a guarded insertion)
        if self.world.holder(id) == Some(robot) {
            return true;
        }
        match &r.gripper {
            Some((_, fingers)) => fingers.contains(&id),
            None => {
                let last = r.chain.bodies.len().saturating_sub(1);
                self.world.solids[id].carrier == Carrier::Body { robot, body: last }
            }
        }
    }

    /// `CONTACT(i)`: whether robot `robot`'s (from 0) tool touches a solid
    /// not its own now (at its last sample).
    pub fn tool_touches(&self, robot: usize) -> bool {
        let Some(r) = self.world.robots.get(robot) else {
            return false;
        };
        self.world.pairs_of(robot).iter().any(|&(a, b)| {
            self.is_tool(robot, a) && !r.solids.contains(&b) && self.world.contact(a, b).is_some()
        })
    }

    /// The closest approach during motion record `record`.
    pub fn motion_clearance(&self, record: usize) -> Option<ClearanceRecord> {
        self.named(self.motion.get(record).copied().flatten())
    }

    /// The closest approach of robot `robot` (from 0) over the run.
    pub fn robot_clearance(&self, robot: usize) -> Option<ClearanceRecord> {
        self.named(self.robot.get(robot).copied().flatten())
    }

    fn named(&self, c: Option<Clearance>) -> Option<ClearanceRecord> {
        c.map(|c| ClearanceRecord {
            distance: c.distance,
            a: self.world.solids[c.a].name.clone(),
            b: self.world.solids[c.b].name.clone(),
        })
    }

    /// The clearance at the robot's new placement.
    fn note_clearance(&mut self, robot: usize, record: usize) {
        if self.motion.len() <= record {
            self.motion.resize(record + 1, None);
        }
        let best = |c: &Option<Clearance>| c.map_or(Real::INFINITY, |c| c.distance);
        // only a pair closer than the motion's closest so far can change a
        // record (the run's closest is never farther than the motion's)
        let below = best(&self.motion[record]);
        let now = self
            .world
            .clearance_tracked(robot, &mut self.trackers[robot], below);
        if let Some(c) = now {
            if c.distance < best(&self.motion[record]) {
                self.motion[record] = Some(c);
            }
            if c.distance < best(&self.robot[robot]) {
                self.robot[robot] = Some(c);
            }
        }
    }
}

impl Contacts {
    /// Moves robot `robot`'s fingers towards `target` [mm] (pairs touching
    /// already are not stopped by: they may part), stopping at the first
    /// new contact; then forgets the touching pairs that have parted.
    pub(super) fn move_fingers(&mut self, robot: usize, target: Real) -> FingerMove {
        if robot >= self.world.robots.len() {
            return FingerMove {
                opening: target,
                hit: None,
            };
        }
        let touching = &self.touching;
        let skip = |a: SolidId, b: SolidId| touching.contains(&(a, b));
        let m = self.world.move_fingers(robot, target, &skip);
        let world = &self.world;
        self.touching
            .retain(|&(a, b)| world.distance(a, b) <= CONTACT_TOLERANCE);
        m
    }

    /// Robot `robot` holds solid `id`: carried from now on; the pairs it
    /// touches as it is taken (the table it stands on) are not contacts
    /// until they part.
    pub(super) fn grasp(&mut self, robot: usize, id: SolidId) {
        if robot >= self.world.robots.len() || !self.world.is_fixed(id) {
            return;
        }
        // an object of several pieces is taken whole, logged by its first
        let body = self.world.body_of(id);
        self.world.hold(robot, body.start);
        self.log_hold(body.start);
        for &(a, b) in self.world.pairs_of(robot) {
            if (body.contains(&a) || body.contains(&b))
                && self.world.distance(a, b) <= CONTACT_TOLERANCE
            {
                self.touching.push((a, b));
            }
        }
    }

    /// Solid `id` stays where it is (with the other pieces of its object);
    /// the pairs it touches then (the fingers that held it) are not
    /// contacts until they part.
    pub(super) fn release(&mut self, id: SolidId) {
        let Some(robot) = self.world.holder(id) else {
            return;
        };
        let body = self.world.body_of(id);
        self.world.release(body.start);
        self.log_hold(body.start);
        self.touching
            .retain(|(a, b)| !body.contains(a) && !body.contains(b));
        for &(a, b) in self.world.pairs_of(robot) {
            if (body.contains(&a) || body.contains(&b))
                && self.world.distance(a, b) <= CONTACT_TOLERANCE
            {
                self.touching.push((a, b));
            }
        }
    }

    fn log_hold(&mut self, id: SolidId) {
        let s = &self.world.solids[id];
        self.holds.push(HoldChange {
            t: self.now,
            solid: id,
            carrier: s.carrier,
            solid_in_carrier: s.shape_in_carrier,
        });
    }

    /// Records an unexpected contact of `line` at `t` [s] (the report's
    /// `collisions`) and returns its error.
    pub(super) fn contact_event(
        &mut self,
        (a, b): (SolidId, SolidId),
        t: Real,
        line: u32,
    ) -> MotionError {
        let event = CollisionEvent {
            t,
            line,
            a: self.world.solids[a].name.clone(),
            b: self.world.solids[b].name.clone(),
        };
        self.events.push(event.clone());
        self.touching.push((a, b));
        MotionError::Collision {
            a: event.a,
            b: event.b,
            t,
        }
    }
}

impl Executive {
    /// Sweeps robot `robot` from its joints now to `q_new` over the step
    /// from `t0` to `t1` [s] of the motion of `line` (report record
    /// `record`). An unexpected contact in error mode leaves the robot at
    /// the contact's joints and returns the error and the contact time.
    /// `bodies_new`: the chain's body frames at `q_new` when the caller has
    /// them (a path sample's), so that the world computes no FK of its own.
    pub(super) fn collide(
        &mut self,
        robot: usize,
        q_new: &[Real],
        bodies_new: Option<&[Iso3; MAX_JOINTS + 1]>,
        (t0, t1): (Real, Real),
        line: u32,
        record: usize,
    ) -> Result<(), (MotionError, Real)> {
        let c = &mut self.contacts;
        c.now = t1;
        if robot >= c.world.robots.len() {
            return Ok(());
        }
        let n = q_new.len().min(MAX_JOINTS);
        let mut q0 = [0.0; MAX_JOINTS];
        q0[..n].copy_from_slice(&self.robots[robot].q.as_slice()[..n]);
        // from where the executive has the robot (a motion's exact end may
        // differ from its last swept sample by rounding); most often the
        // world has it there already, from the last step's end
        if c.world.robots[robot].q.as_slice() != &q0[..n] {
            c.world.place(robot, &q0[..n]);
        }
        let mut s0 = 0.0;
        // a guarded motion's tool may touch the solids not its robot's up
        // to the allowance (cell.md, expected contacts)
        let allow = c.allowance.get(robot).copied().unwrap_or(0.0);
        let guarded = allow > 0.0 && c.guarded(record);
        let (tools, own): (Vec<SolidId>, Vec<SolidId>) = if guarded {
            let own = c.world.robots[robot].solids.clone();
            (
                own.iter()
                    .copied()
                    .filter(|&id| c.is_tool(robot, id))
                    .collect(),
                own,
            )
        } else {
            (Vec::new(), Vec::new())
        };
        loop {
            let (touching, expected) = (&c.touching, &c.expected);
            let rule = |a: SolidId, b: SolidId| {
                if touching.contains(&(a, b)) {
                    None
                } else if (tools.contains(&a) && !own.contains(&b)) || expected.contains(&(a, b)) {
                    Some(allow)
                } else {
                    Some(0.0)
                }
            };
            // the body frames at q_new (a path sample's own FK) place the
            // robot there when the step is free
            let sweep = c.world.sweep_with_bodies(robot, q_new, bodies_new, &rule);
            let Some(hit) = sweep.hit else {
                break;
            };
            // `hit.s` is along what was left of the step
            let s = s0 + (1.0 - s0) * hit.s;
            let t = t0 + s * (t1 - t0);
            let event = CollisionEvent {
                t,
                line,
                a: c.world.solids[hit.a].name.clone(),
                b: c.world.solids[hit.b].name.clone(),
            };
            c.events.push(event.clone());
            if c.on_contact == OnContact::Error {
                let rs = &mut self.robots[robot];
                for ((q, a), b) in rs.q.as_mut_slice().iter_mut().zip(&q0).zip(q_new) {
                    *q = a + s * (b - a);
                }
                c.note_clearance(robot, record);
                let e = if hit.depth > 0.0 {
                    MotionError::Penetration {
                        a: event.a,
                        b: event.b,
                        t,
                        depth: hit.depth,
                        limit: allow,
                    }
                } else {
                    MotionError::Collision {
                        a: event.a,
                        b: event.b,
                        t,
                    }
                };
                return Err((e, t));
            }
            c.touching.push((hit.a, hit.b));
            s0 = s;
        }
        // pairs that were touching and are now apart may be reported again
        let world = &c.world;
        c.touching
            .retain(|&(a, b)| world.distance(a, b) <= CONTACT_TOLERANCE);
        // an expected contact stays expected until the pair separates (the
        // motion after a guarded approach may withdraw the tool)
        if guarded {
            for &a in &tools {
                for &(pa, b) in world.pairs_of(robot) {
                    if pa == a
                        && !own.contains(&b)
                        && !c.expected.contains(&(a, b))
                        && world.contact(a, b).is_some()
                    {
                        c.expected.push((a, b));
                    }
                }
            }
        }
        if !c.expected.is_empty() {
            c.expected
                .retain(|&(a, b)| world.distance(a, b) <= CONTACT_TOLERANCE);
        }
        c.note_clearance(robot, record);
        Ok(())
    }
}
