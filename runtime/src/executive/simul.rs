//! The simulator's commands (cell.md, thesis ch. 5 §4), sent by `ECRIRE
//! "…" DANS SIMUL`: `INCERTITUDE` (the objects' uncertainty drawn again),
//! `TOUCHER <body> OUI|NON` (a virtual touch sensor on a robot's link, its
//! tool or an object, read by CONTACT(i)), `DILATATION <k>` (the time
//! dilation of a --realtime run), `LIER <a> <b>` / `DELIER <a> <b>` (a
//! rigid link between simulated bodies). Words are case-blind and split by
//! white space; an unknown command or a bad operand is a runtime error. See
//! docs/decisions-sensors.md.

use super::*;
use crate::collision::{Carrier, SolidId};

/// The statement messages name.
const SIMUL: &str = "ECRIRE DANS SIMUL";

/// A body a command names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Body {
    /// a robot's tool (its name alone): its fingers and what it holds, or
    /// its flange body
    Tool(usize),
    /// a solid of the world: `robot/link`, `robot/fingerN`, an object
    Solid(SolidId),
}

/// What the commands set.
#[derive(Clone, Debug)]
pub struct Simulator {
    /// per robot, whether its tool's touch sensor is on (it is at the start:
    /// cell.md's CONTACT(i) is the tool's)
    tool_sensor: Vec<bool>,
    /// the solids whose touch sensor TOUCHER switched on
    sensors: Vec<SolidId>,
    /// `DILATATION k`: simulated seconds per wall-clock second asked of a
    /// --realtime run (1 at the start), handed to the trace sink that paces
    /// it (`TraceSink::dilation`) as it is set
    pub dilation: Real,
}

impl Simulator {
    pub(super) fn for_cell(cell: &Cell) -> Simulator {
        Simulator {
            tool_sensor: vec![true; cell.robots.len()],
            sensors: Vec::new(),
            dilation: 1.0,
        }
    }
}

fn err(command: &str, reason: impl std::fmt::Display) -> MotionError {
    motion_err(SIMUL, format!("`{command}`: {reason}"))
}

impl Executive {
    /// Runs one simulator command (the VM's `Host::simul`) at executive
    /// time `now` [s].
    pub(super) fn simul_command(&mut self, text: &str, now: Real) -> Result<(), MotionError> {
        let words: Vec<&str> = text.split_whitespace().collect();
        let Some(first) = words.first() else {
            return Err(err(
                text,
                "an empty command (INCERTITUDE, TOUCHER, DILATATION, LIER or DELIER)",
            ));
        };
        let args = &words[1..];
        let arity = |n: usize, form: &str| {
            if args.len() == n {
                Ok(())
            } else {
                Err(err(text, format!("expected `{form}`")))
            }
        };
        match first.to_ascii_uppercase().as_str() {
            "INCERTITUDE" => {
                arity(0, "INCERTITUDE")?;
                // the objects moved are logged with the grasps and
                // releases, which the replay plays back
                for id in self.vision.draw(&mut self.contacts.world) {
                    let s = &self.contacts.world.solids[id];
                    let change = super::contacts::HoldChange {
                        t: now,
                        solid: id,
                        carrier: s.carrier,
                        solid_in_carrier: s.shape_in_carrier,
                    };
                    self.contacts.holds.push(change);
                }
            }
            "TOUCHER" => {
                arity(2, "TOUCHER <body> OUI|NON")?;
                let on = match args[1].to_ascii_uppercase().as_str() {
                    "OUI" | "YES" => true,
                    "NON" | "NO" => false,
                    w => return Err(err(text, format!("`{w}` is not OUI or NON"))),
                };
                match self.body(text, args[0])? {
                    Body::Tool(r) => self.simulator.tool_sensor[r] = on,
                    Body::Solid(id) => {
                        let s = &mut self.simulator.sensors;
                        s.retain(|&x| x != id);
                        if on {
                            s.push(id);
                        }
                    }
                }
            }
            "DILATATION" => {
                arity(1, "DILATATION <k>")?;
                let k: Real = args[0]
                    .parse()
                    .ok()
                    .filter(|k: &Real| k.is_finite() && *k > 0.0)
                    .ok_or_else(|| err(text, format!("`{}` is not a number > 0", args[0])))?;
                self.simulator.dilation = k;
                // the pacing of a --realtime run is the trace sink's
                if let Some(sink) = &mut self.trace_sink {
                    sink.dilation(now, k);
                }
            }
            "LIER" => {
                arity(2, "LIER <a> <b>")?;
                let a = self.object_body(text, args[0])?;
                match self.body(text, args[1])? {
                    Body::Tool(r) => self.link_to_robot(a, r),
                    Body::Solid(b) if b == a => return Err(err(text, "a body cannot be linked to itself")),
                    Body::Solid(b) => match self.contacts.world.solids[b].carrier {
                        Carrier::Body { robot, .. } => self.link_to_robot(a, robot),
                        // a part left in a fixture: it stays where it is
                        Carrier::Fixed => self.contacts.release(a),
                    },
                }
            }
            "DELIER" => {
                arity(2, "DELIER <a> <b>")?;
                let a = self.object_body(text, args[0])?;
                let by = match self.body(text, args[1])? {
                    Body::Tool(r) => Some(r),
                    Body::Solid(b) => match self.contacts.world.solids[b].carrier {
                        Carrier::Body { robot, .. } => Some(robot),
                        Carrier::Fixed => None,
                    },
                };
                // a grasp is not undone: the fingers still hold it
                // (docs/decisions-tools.md, LIER and DELIER)
                let gripped = self.robots.iter().any(|r| r.tool.grasped == Some(a));
                if by.is_some() && self.contacts.world.holder(a) == by && !gripped {
                    self.contacts.release(a);
                }
            }
            w => {
                return Err(err(
                    text,
                    format!("unknown simulator command `{w}` (INCERTITUDE, TOUCHER, DILATATION, LIER or DELIER)"),
                ))
            }
        }
        Ok(())
    }

    /// Object `a` carried by robot `r` from where it is.
    fn link_to_robot(&mut self, a: SolidId, r: usize) {
        if self.contacts.world.holder(a) == Some(r) {
            return;
        }
        self.contacts.release(a);
        self.contacts.grasp(r, a);
    }

    /// A body named in a command: a robot's name (its tool), or a solid's
    /// name (`robot/link`, `robot/fingerN`, an object), case-blind.
    fn body(&self, text: &str, name: &str) -> Result<Body, MotionError> {
        if let Some(r) = self
            .robots
            .iter()
            .position(|r| r.name.eq_ignore_ascii_case(name))
        {
            return Ok(Body::Tool(r));
        }
        self.contacts
            .world
            .solid_named(name)
            .map(Body::Solid)
            .ok_or_else(|| {
                err(
                    text,
                    format!("no body `{name}` in the cell (a robot's name for its tool, `robot/link`, or an object's name)"),
                )
            })
    }

    /// A cell object named in a command (what LIER and DELIER move).
    fn object_body(&self, text: &str, name: &str) -> Result<SolidId, MotionError> {
        match self.body(text, name)? {
            Body::Solid(id)
                if self.contacts.world.is_fixed(id) || self.contacts.world.holder(id).is_some() =>
            {
                Ok(id)
            }
            _ => Err(err(
                text,
                format!(
                    "`{name}` is not an object of the cell (only objects are linked and unlinked)"
                ),
            )),
        }
    }

    /// CONTACT(i) for robot `robot` (from 0): its tool touches a solid not
    /// its own (unless TOUCHER switched the tool's sensor off), or a body
    /// with a sensor switched on touches: one of the robot's (a link, a
    /// finger, what it holds) touching anything, or a fixed object touched
    /// by the robot.
    pub(super) fn contact_sensed(&mut self, robot: usize) -> bool {
        if robot >= self.contacts.world.robots.len() {
            return false;
        }
        self.place_sensing(robot);
        if self.simulator.tool_sensor[robot] && self.contacts.tool_touches(robot) {
            return true;
        }
        let w = &self.contacts.world;
        self.simulator.sensors.iter().any(|&s| {
            w.pairs_of(robot)
                .iter()
                .any(|&(a, b)| (a == s || b == s) && w.contact(a, b).is_some())
        })
    }
}
