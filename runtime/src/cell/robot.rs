//! The `[[robot]]` sections: which URDF, where it stands, its tool, home
//! pose, joint and cartesian limits, servo model, gripper and force sensor.
//!
//! Joint limits come from the URDF; a cell may only narrow them. Vectors
//! have one value per moving joint of the chain ([rad] or [mm]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;

use super::{
    pose6, CellError, CellOptions, Ctx, ACCELERATION_RANGE, BANDWIDTH_RANGE, DAMPING_RANGE,
    EFFORT_RANGE, LENGTH_RANGE, NOISE_RANGE, SPEED_RANGE, STIFFNESS_RANGE,
};
use crate::math::{Real, Vec3};
use crate::robot::arm::Arm;
pub use crate::robot::racord::CartesianLimits;
use crate::robot::{load_urdf, JointKind, JointVec, TriMesh, UrdfError, UrdfOptions};

/// `via = { ... }`: neighbourhood spheres of VIA points.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Via {
    /// [mm]
    pub radius: f64,
    /// [rad]
    pub rot_radius: f64,
}

impl Default for Via {
    /// cell.md's example values.
    fn default() -> Self {
        Via {
            radius: 10.0,
            rot_radius: 0.1,
        }
    }
}

/// How the simulated axes follow their set points.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Servo {
    /// Each axis is where it was told to be.
    #[default]
    Ideal,
    /// Each axis is a second-order system.
    SecondOrder {
        /// [rad/s]
        bandwidth: f64,
        damping: f64,
    },
}

/// `[robot.gripper]` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GripperSection {
    /// [mm]
    pub max_opening: f64,
    /// [mm/s]
    pub speed: f64,
    /// Collision geometry of one finger (OBJ or STL [mm]); the other is
    /// its mirror image.
    pub fingers: PathBuf,
    /// [N]: the grip force PRESSION reads while the fingers hold an object
    /// (docs/decisions-tools.md; default [`DEFAULT_GRIP_FORCE`])
    pub grip_force: Option<f64>,
}

/// The grip force of a gripper whose cell gives none [N].
pub const DEFAULT_GRIP_FORCE: f64 = 10.0;

/// `[[robot.actuator]]` as written: a generic tool that `ACTIONNER OUTIL j
/// AVEC [x1, …]` drives (docs/decisions-tools.md).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSection {
    pub name: String,
    /// `j` of `ACTIONNER OUTIL j` (default: its place among the robot's
    /// actuators, from 1)
    pub number: Option<u32>,
    /// the names of the `AVEC [..]` values, in order
    #[serde(default)]
    pub parameters: Vec<String>,
    /// how long one action lasts: seconds, or the name of the parameter
    /// that gives them
    pub time: toml::Value,
    /// what the action sets when it ends: a channel of the cell and its
    /// value (docs/decisions-tools.md)
    #[serde(default)]
    pub sets: Option<SetsSection>,
}

/// `sets = { channel = "NAME", value = … }` of an actuator as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetsSection {
    pub channel: String,
    /// a value of the channel's kind, or the name of one of the actuator's
    /// parameters (whose value is written)
    pub value: toml::Value,
}

/// What an actuator's action sets when it has run its time.
#[derive(Clone, Debug, PartialEq)]
pub struct Sets {
    /// the channel's number (`[[channel]]`)
    pub channel: u32,
    pub value: SetValue,
}

/// The value an actuator sets.
#[derive(Clone, Debug, PartialEq)]
pub enum SetValue {
    /// this value, of the channel's kind
    Value(super::ChannelValue),
    /// the value of parameter k (from 0) of the action, on a REEL channel
    /// (or an ENTIER one, when it is whole)
    Parameter(usize),
}

/// How long an action of an actuator lasts.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionTime {
    /// [s]
    Fixed(f64),
    /// the value of parameter k (from 0) [s]
    Parameter(usize),
}

/// A checked actuator.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuator {
    pub name: String,
    pub number: u32,
    pub parameters: Vec<String>,
    pub time: ActionTime,
    /// what the action sets at its end (filled in once the cell's channels
    /// are known)
    pub sets: Option<Sets>,
}

/// A checked gripper.
#[derive(Clone, Debug)]
pub struct Gripper {
    /// [mm]
    pub max_opening: f64,
    /// [mm/s]
    pub speed: f64,
    pub finger: Arc<TriMesh>,
    pub finger_path: PathBuf,
    /// [N]
    pub grip_force: f64,
}

/// `[robot.force]`: the simulated force sensor.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ForceSensor {
    /// [N/mm] of a contact's penetration.
    pub stiffness: f64,
    /// [N], standard deviation.
    pub noise: f64,
    /// [mm]: an expected contact deeper than this is a crash too.
    pub max_penetration: f64,
}

/// `[[robot]]` as written. Keys that must be present are options here so
/// that their absence gets a message saying what is expected.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    pub name: Option<String>,
    pub urdf: Option<PathBuf>,
    pub flange: Option<String>,
    pub base: Option<[f64; 6]>,
    pub tool: Option<[f64; 6]>,
    pub home: Option<Vec<f64>>,
    pub joint_acceleration: Option<Vec<f64>>,
    pub joint_speed: Option<Vec<f64>>,
    pub joint_min: Option<Vec<f64>>,
    pub joint_max: Option<Vec<f64>>,
    pub cartesian: Option<CartesianLimits>,
    pub via: Option<Via>,
    /// `"ideal"`, or `{ kind = "second-order", bandwidth = …, damping = … }`.
    pub servo: Option<toml::Value>,
    pub gripper: Option<GripperSection>,
    pub force: Option<ForceSensor>,
    pub actuator: Option<Vec<ActuatorSection>>,
}

/// A checked robot of the cell: ROBOT(i).
#[derive(Clone, Debug)]
pub struct CellRobot {
    pub name: String,
    pub urdf: PathBuf,
    /// Chain (with the cell's narrowed limits), IK, base and tool.
    pub arm: Arm,
    /// Joint values at start [rad | mm].
    pub home: JointVec,
    /// [rad/s² | mm/s²]
    pub joint_acceleration: JointVec,
    pub cartesian: CartesianLimits,
    pub via: Via,
    pub servo: Servo,
    pub gripper: Option<Gripper>,
    pub force: Option<ForceSensor>,
    /// the tools ACTIONNER drives, by number
    pub actuators: Vec<Actuator>,
}

impl RobotSection {
    pub(crate) fn check(
        &self,
        ctx: &mut Ctx,
        index: usize,
        package_paths: &[PathBuf],
        options: &CellOptions,
    ) -> Result<CellRobot, CellError> {
        let key = |k: &str| format!("robot[{index}].{k}");
        let name = self
            .name
            .clone()
            .ok_or_else(|| ctx.missing(key("name"), "the robot's name, e.g. name = \"puma\""))?;
        if name.is_empty() {
            return Err(ctx.invalid(key("name"), "a non-empty name", "\"\""));
        }
        let urdf_rel = self
            .urdf
            .as_ref()
            .ok_or_else(|| ctx.missing(key("urdf"), "the path of the robot's URDF file"))?;
        let urdf = ctx.existing_path(&key("urdf"), urdf_rel)?;
        let urdf_options = UrdfOptions {
            package_paths: package_paths.to_vec(),
            ros_package_path: options.ros_package_path.clone(),
            flange: self.flange.clone(),
            ..UrdfOptions::default()
        };
        let loaded = load_urdf(&urdf, &urdf_options).map_err(|e| {
            let k = if matches!(e, UrdfError::NoSuchLink { .. }) {
                key("flange")
            } else {
                key("urdf")
            };
            ctx.urdf(&k, e)
        })?;
        ctx.notes.extend(loaded.notes);
        let mut chain = loaded.chain;
        let n = chain.dof();
        if n == 0 {
            return Err(ctx.invalid(
                key("urdf"),
                "a chain with at least one moving joint",
                "none",
            ));
        }
        let joint_names: Vec<String> = chain.joints.iter().map(|j| j.name.clone()).collect();
        let vector = |k: &str, v: &Option<Vec<f64>>| -> Result<Option<Vec<f64>>, CellError> {
            let Some(v) = v else { return Ok(None) };
            if v.len() != n {
                return Err(ctx.invalid(
                    key(k),
                    format!("{n} values, one per joint ({})", joint_names.join(", ")),
                    format!("{} values", v.len()),
                ));
            }
            for (j, x) in v.iter().enumerate() {
                ctx.finite(&format!("{}[{j}]", key(k)), *x)?;
            }
            Ok(Some(v.clone()))
        };
        let joint_min = vector("joint_min", &self.joint_min)?;
        let joint_max = vector("joint_max", &self.joint_max)?;
        let joint_speed = vector("joint_speed", &self.joint_speed)?;
        let home = vector("home", &self.home)?;
        let joint_acceleration = vector("joint_acceleration", &self.joint_acceleration)?
            .ok_or_else(|| {
                ctx.missing(
                    key("joint_acceleration"),
                    format!("{n} accelerations [rad/s² or mm/s²], one per joint (a URDF has none)"),
                )
            })?;
        // Narrow the URDF limits.
        for (j, joint) in chain.joints.iter_mut().enumerate() {
            let unit = unit_of(joint.kind);
            let who = format!("joint {} '{}'", j + 1, joint.name);
            let urdf_min = joint.limits.min;
            let urdf_max = joint.limits.max;
            // the URDF's own numbers, in mm where they were m: 1e306 m is
            // finite in the file and not once in mm
            let uk = |what: &str| format!("{} <limit {what}> of `{}`", key("urdf"), joint.name);
            if joint.kind != JointKind::Continuous {
                ctx.finite(&uk("lower"), urdf_min)?;
                ctx.finite(&uk("upper"), urdf_max)?;
            }
            if let Some(e) = joint.limits.effort {
                ctx.within(&uk("effort"), e, EFFORT_RANGE, "N·mm or N")?;
            }
            if let Some(v) = &joint_min {
                if v[j] < urdf_min {
                    return Err(ctx
                        .invalid(
                            format!("{}[{j}]", key("joint_min")),
                            format!(
                                "at least the URDF's lower limit {} {unit} of {who}",
                                num(urdf_min)
                            ),
                            v[j],
                        )
                        .with_help("a cell may only narrow the URDF's limits"));
                }
                joint.limits.min = v[j];
            }
            if let Some(v) = &joint_max {
                if v[j] > urdf_max {
                    return Err(ctx
                        .invalid(
                            format!("{}[{j}]", key("joint_max")),
                            format!(
                                "at most the URDF's upper limit {} {unit} of {who}",
                                num(urdf_max)
                            ),
                            v[j],
                        )
                        .with_help("a cell may only narrow the URDF's limits"));
                }
                joint.limits.max = v[j];
            }
            if joint.limits.min >= joint.limits.max {
                return Err(ctx.invalid(
                    format!("{}[{j}]", key("joint_max")),
                    format!(
                        "above the lower limit {} {unit} of {who}",
                        num(joint.limits.min)
                    ),
                    joint.limits.max,
                ));
            }
            // A continuous joint given limits turns between them.
            if joint.kind == JointKind::Continuous
                && (joint.limits.min.is_finite() || joint.limits.max.is_finite())
            {
                joint.kind = JointKind::Revolute;
            }
            let urdf_speed = joint.limits.velocity;
            match &joint_speed {
                Some(v) => {
                    let k = format!("{}[{j}]", key("joint_speed"));
                    let s = ctx.within(&k, v[j], SPEED_RANGE, "rad/s or mm/s")?;
                    if urdf_speed > 0.0 && s > urdf_speed {
                        return Err(ctx
                            .invalid(
                                k,
                                format!(
                                    "at most the URDF's velocity {} {unit}/s of {who}",
                                    num(urdf_speed)
                                ),
                                s,
                            )
                            .with_help("a cell may only narrow the URDF's limits"));
                    }
                    joint.limits.velocity = s;
                }
                None if urdf_speed <= 0.0 => {
                    return Err(ctx
                        .missing(
                            key("joint_speed"),
                            format!("speed limits: the URDF gives {who} velocity 0"),
                        )
                        .with_help(format!(
                            "add joint_speed = [...] with {n} speeds [rad/s or mm/s]"
                        )))
                }
                None => {
                    ctx.within(&uk("velocity"), urdf_speed, SPEED_RANGE, "rad/s or mm/s")?;
                }
            }
            let k = format!("{}[{j}]", key("joint_acceleration"));
            ctx.within(
                &k,
                joint_acceleration[j],
                ACCELERATION_RANGE,
                "rad/s² or mm/s²",
            )?;
        }
        let home = home.unwrap_or_else(|| vec![0.0; n]);
        for (j, joint) in chain.joints.iter().enumerate() {
            if home[j] < joint.limits.min || home[j] > joint.limits.max {
                let unit = unit_of(joint.kind);
                let e = ctx.invalid(
                    format!("{}[{j}]", key("home")),
                    format!(
                        "a value within the limits [{}, {}] {unit} of joint {} '{}'",
                        num(joint.limits.min),
                        num(joint.limits.max),
                        j + 1,
                        joint.name
                    ),
                    home[j],
                );
                return Err(if self.home.is_some() {
                    e
                } else {
                    e.with_help(format!(
                        "home defaults to 0 for every joint; give home = [...] with {n} values within the limits"
                    ))
                });
            }
        }
        let base = pose6(ctx, &key("base"), &self.base.unwrap_or([0.0; 6]))?;
        let tool = pose6(ctx, &key("tool"), &self.tool.unwrap_or([0.0; 6]))?;
        let cartesian = self.cartesian.ok_or_else(|| {
            ctx.missing(
                key("cartesian"),
                "{ speed = mm/s, acceleration = mm/s², rot_speed = rad/s, rot_acceleration = rad/s² }",
            )
        })?;
        let ck = |k: &str| format!("{}.{k}", key("cartesian"));
        ctx.within(&ck("speed"), cartesian.speed, SPEED_RANGE, "mm/s")?;
        ctx.within(
            &ck("acceleration"),
            cartesian.acceleration,
            ACCELERATION_RANGE,
            "mm/s²",
        )?;
        ctx.within(&ck("rot_speed"), cartesian.rot_speed, SPEED_RANGE, "rad/s")?;
        ctx.within(
            &ck("rot_acceleration"),
            cartesian.rot_acceleration,
            ACCELERATION_RANGE,
            "rad/s²",
        )?;
        let via = self.via.unwrap_or_default();
        ctx.non_negative(&format!("{}.radius", key("via")), via.radius)?;
        ctx.non_negative(&format!("{}.rot_radius", key("via")), via.rot_radius)?;
        let servo = match &self.servo {
            None => Servo::Ideal,
            Some(v) => servo(ctx, &key("servo"), v)?,
        };
        let gripper = match &self.gripper {
            None => None,
            Some(g) => Some(gripper(ctx, &key("gripper"), g)?),
        };
        let force = match self.force {
            None => None,
            Some(f) => {
                let fk = |k: &str| format!("{}.{k}", key("force"));
                ctx.within(&fk("stiffness"), f.stiffness, STIFFNESS_RANGE, "N/mm")?;
                ctx.within(&fk("noise"), f.noise, NOISE_RANGE, "N")?;
                ctx.within(
                    &fk("max_penetration"),
                    f.max_penetration,
                    LENGTH_RANGE,
                    "mm",
                )?;
                Some(f)
            }
        };
        let mut actuators: Vec<Actuator> = Vec::new();
        for (k, a) in self.actuator.iter().flatten().enumerate() {
            let ak = format!("{}[{k}]", key("actuator"));
            let number = a.number.unwrap_or(k as u32 + 1);
            if number == 0 || actuators.iter().any(|b| b.number == number) {
                return Err(ctx.invalid(
                    format!("{ak}.number"),
                    "a tool number ≥ 1 that no other actuator of the robot has",
                    number,
                ));
            }
            let time = match &a.time {
                toml::Value::String(p) => match a.parameters.iter().position(|q| q == p) {
                    Some(i) => ActionTime::Parameter(i),
                    None => {
                        return Err(ctx.invalid(
                            format!("{ak}.time"),
                            "seconds, or the name of one of the actuator's parameters",
                            format!("\"{p}\""),
                        ))
                    }
                },
                v => {
                    let t = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
                    match t {
                        Some(t) => ActionTime::Fixed(ctx.non_negative(&format!("{ak}.time"), t)?),
                        None => {
                            return Err(ctx.invalid(
                                format!("{ak}.time"),
                                "seconds, or the name of one of the actuator's parameters",
                                v,
                            ))
                        }
                    }
                }
            };
            actuators.push(Actuator {
                name: a.name.clone(),
                number,
                parameters: a.parameters.clone(),
                time,
                sets: None,
            });
        }
        let to_vec = |v: &[f64]| JointVec::from_slice(v).unwrap_or_else(|| chain.zero());
        Ok(CellRobot {
            name,
            urdf,
            home: to_vec(&home),
            joint_acceleration: to_vec(&joint_acceleration),
            arm: Arm::new(chain.clone(), base, tool),
            cartesian,
            via,
            servo,
            gripper,
            force,
            actuators,
        })
    }
}

/// The unit of a joint's values.
fn unit_of(kind: JointKind) -> &'static str {
    if kind == JointKind::Prismatic {
        "mm"
    } else {
        "rad"
    }
}

/// A limit as people read it: at most 4 decimals.
fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

fn servo(ctx: &Ctx, key: &str, v: &toml::Value) -> Result<Servo, CellError> {
    const EXPECTED: &str =
        "\"ideal\" or { kind = \"second-order\", bandwidth = rad/s, damping = ratio }";
    match v {
        toml::Value::String(s) if s == "ideal" => Ok(Servo::Ideal),
        toml::Value::String(s) if s == "second-order" => Err(ctx.missing(
            format!("{key}.bandwidth"),
            "a second-order servo needs { kind = \"second-order\", bandwidth = …, damping = … }",
        )),
        toml::Value::Table(t) => {
            for k in t.keys() {
                if !["kind", "bandwidth", "damping"].contains(&k.as_str()) {
                    return Err(ctx.invalid(
                        format!("{key}.{k}"),
                        "one of kind, bandwidth, damping",
                        format!("key `{k}`"),
                    ));
                }
            }
            let number = |k: &str| -> Result<Option<f64>, CellError> {
                match t.get(k) {
                    None => Ok(None),
                    Some(x) => x
                        .as_float()
                        .or_else(|| x.as_integer().map(|i| i as f64))
                        .map(Some)
                        .ok_or_else(|| ctx.invalid(format!("{key}.{k}"), "a number", x)),
                }
            };
            match t.get("kind").and_then(|k| k.as_str()) {
                Some("ideal") if t.len() == 1 => Ok(Servo::Ideal),
                Some("second-order") => {
                    let bandwidth = number("bandwidth")?.ok_or_else(|| {
                        ctx.missing(format!("{key}.bandwidth"), "the servo bandwidth [rad/s]")
                    })?;
                    let damping = number("damping")?.ok_or_else(|| {
                        ctx.missing(format!("{key}.damping"), "the servo damping ratio")
                    })?;
                    Ok(Servo::SecondOrder {
                        bandwidth: ctx.within(
                            &format!("{key}.bandwidth"),
                            bandwidth,
                            BANDWIDTH_RANGE,
                            "rad/s",
                        )?,
                        damping: ctx.within(
                            &format!("{key}.damping"),
                            damping,
                            DAMPING_RANGE,
                            "(a ratio)",
                        )?,
                    })
                }
                _ => Err(ctx.invalid(format!("{key}.kind"), EXPECTED, v)),
            }
        }
        other => Err(ctx.invalid(key, EXPECTED, other)),
    }
}

fn gripper(ctx: &Ctx, key: &str, g: &GripperSection) -> Result<Gripper, CellError> {
    let max_opening = ctx.within(
        &format!("{key}.max_opening"),
        g.max_opening,
        LENGTH_RANGE,
        "mm",
    )?;
    let speed = ctx.within(&format!("{key}.speed"), g.speed, SPEED_RANGE, "mm/s")?;
    let fk = format!("{key}.fingers");
    let finger_path = ctx.existing_path(&fk, &g.fingers)?;
    let finger = load_cell_mesh(ctx, &fk, &finger_path)?;
    let grip_force = match g.grip_force {
        None => DEFAULT_GRIP_FORCE,
        Some(f) => ctx.non_negative(&format!("{key}.grip_force"), f)?,
    };
    Ok(Gripper {
        max_opening,
        speed,
        grip_force,
        finger: Arc::new(finger),
        finger_path,
    })
}

/// A mesh referenced by a cell file: [mm], no scaling.
fn load_cell_mesh(ctx: &Ctx, key: &str, path: &Path) -> Result<TriMesh, CellError> {
    TriMesh::load(path, Vec3::repeat(1.0 as Real)).map_err(|source| ctx.mesh(key, source))
}
