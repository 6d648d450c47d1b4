//! The `[[channel]]` sections: scripted ESVOIE peripherals, each a value
//! of one type over executive time.

use serde::Deserialize;

use super::{CellError, Ctx};
use crate::math::{trsf, Iso3, Vec3};

/// The type of a channel's values.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ChannelKind {
    Boolean,
    Integer,
    Real,
    Vector,
    Transform,
}

/// `[[channel]]` as written; `script` values are checked against `kind`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSection {
    pub number: u32,
    /// Also an ENTIER constant in LM programs run in this cell.
    pub name: String,
    pub kind: ChannelKind,
    /// `[[time, value], ...]`, time [s] non-decreasing.
    #[serde(default)]
    pub script: Vec<(f64, toml::Value)>,
    /// Or a device served by another process: `[program, args...]`, the
    /// program's path relative to the cell file (docs/decisions-tools.md,
    /// "ESVOIE").
    #[serde(default)]
    pub command: Option<Vec<String>>,
}

/// One value of a channel.
#[derive(Clone, Debug, PartialEq)]
pub enum ChannelValue {
    Boolean(bool),
    Integer(i64),
    Real(f64),
    /// [mm]
    Vector(Vec3),
    /// `[x, y, z, psi, theta, phi]` [mm, rad]
    Transform(Iso3),
}

/// A checked channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    pub number: u32,
    pub name: String,
    pub kind: ChannelKind,
    /// (time [s], value), time non-decreasing.
    pub script: Vec<(f64, ChannelValue)>,
    /// the process that serves the channel: its program (resolved against
    /// the cell's folder) and arguments; `None` for a scripted channel
    pub command: Option<(std::path::PathBuf, Vec<String>)>,
}

impl ChannelKind {
    /// The LM type of the channel's values, for messages.
    pub fn keyword(self) -> &'static str {
        match self {
            ChannelKind::Boolean => "BOOLEEN",
            ChannelKind::Integer => "ENTIER",
            ChannelKind::Real => "REEL",
            ChannelKind::Vector => "VECTEUR",
            ChannelKind::Transform => "TRSF",
        }
    }
}

/// A value of `kind` written in a cell file (a script's, or what an
/// actuator sets), or `None` when it is not one.
pub fn toml_value(kind: ChannelKind, v: &toml::Value) -> Option<ChannelValue> {
    value(kind, v)
}

/// What a value of `kind` is written as in a cell file, for messages.
pub fn expected_value(kind: ChannelKind) -> &'static str {
    expected(kind)
}

fn numbers(v: &toml::Value) -> Option<Vec<f64>> {
    v.as_array()?
        .iter()
        .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
        .collect()
}

fn value(kind: ChannelKind, v: &toml::Value) -> Option<ChannelValue> {
    match kind {
        ChannelKind::Boolean => v.as_bool().map(ChannelValue::Boolean),
        ChannelKind::Integer => v.as_integer().map(ChannelValue::Integer),
        ChannelKind::Real => v
            .as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .filter(|x| x.is_finite())
            .map(ChannelValue::Real),
        ChannelKind::Vector => numbers(v)
            .filter(|n| n.len() == 3 && n.iter().all(|x| x.is_finite()))
            .map(|n| ChannelValue::Vector(Vec3::new(n[0], n[1], n[2]))),
        ChannelKind::Transform => numbers(v)
            .filter(|n| n.len() == 6 && n.iter().all(|x| x.is_finite()))
            .map(|n| ChannelValue::Transform(trsf(n[0], n[1], n[2], n[3], n[4], n[5]))),
    }
}

fn expected(kind: ChannelKind) -> &'static str {
    match kind {
        ChannelKind::Boolean => "true or false",
        ChannelKind::Integer => "an integer",
        ChannelKind::Real => "a number",
        ChannelKind::Vector => "three numbers [x, y, z]",
        ChannelKind::Transform => "six numbers [x, y, z, psi, theta, phi]",
    }
}

pub(crate) fn check_channels(ctx: &Ctx, raw: &[ChannelSection]) -> Result<Vec<Channel>, CellError> {
    let mut out: Vec<Channel> = Vec::with_capacity(raw.len());
    for (i, c) in raw.iter().enumerate() {
        let key = format!("channel[{i}]");
        if out.iter().any(|o| o.number == c.number) {
            return Err(ctx.invalid(
                format!("{key}.number"),
                "a number no other channel has",
                c.number,
            ));
        }
        let ident = c
            .name
            .chars()
            .next()
            .is_some_and(|ch| ch.is_ascii_alphabetic())
            && c.name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || ch == '_');
        if !ident {
            return Err(ctx.invalid(
                format!("{key}.name"),
                "an LM identifier (letters, digits, _)",
                &c.name,
            ));
        }
        if out.iter().any(|o| o.name.eq_ignore_ascii_case(&c.name)) {
            return Err(ctx.invalid(
                format!("{key}.name"),
                "a name no other channel has",
                &c.name,
            ));
        }
        let mut script = Vec::with_capacity(c.script.len());
        let mut last = 0.0;
        for (k, (t, v)) in c.script.iter().enumerate() {
            let tk = format!("{key}.script[{k}][0]");
            let t = ctx.non_negative(&tk, *t)?;
            if t < last {
                return Err(ctx.invalid(tk, format!("a time ≥ the one before ({last} s)"), t));
            }
            last = t;
            let parsed = value(c.kind, v)
                .ok_or_else(|| ctx.invalid(format!("{key}.script[{k}][1]"), expected(c.kind), v))?;
            script.push((t, parsed));
        }
        let command = match &c.command {
            None => None,
            Some(_) if !c.script.is_empty() => {
                return Err(ctx.invalid(
                    format!("{key}.command"),
                    "either a script or a command, not both",
                    "a command beside a script",
                ))
            }
            Some(words) => {
                let Some((program, args)) = words.split_first() else {
                    return Err(ctx.invalid(
                        format!("{key}.command"),
                        "[program, arguments...]",
                        "[]",
                    ));
                };
                let program = ctx.existing_path(&format!("{key}.command"), program.as_ref())?;
                Some((program, args.to_vec()))
            }
        };
        out.push(Channel {
            number: c.number,
            name: c.name.clone(),
            kind: c.kind,
            script,
            command,
        });
    }
    Ok(out)
}

/// The `sets` of every robot's actuators, now that the channels are known:
/// the channel by name, the value of its kind or a parameter's.
pub(crate) fn check_sets(
    ctx: &Ctx,
    raw: &[super::RobotSection],
    robots: &mut [super::CellRobot],
    channels: &[Channel],
) -> Result<(), CellError> {
    use super::robot::{SetValue, Sets};
    for (i, (r, robot)) in raw.iter().zip(robots.iter_mut()).enumerate() {
        for (k, (a, actuator)) in r
            .actuator
            .iter()
            .flatten()
            .zip(robot.actuators.iter_mut())
            .enumerate()
        {
            let Some(sets) = &a.sets else { continue };
            let key = format!("robot[{i}].actuator[{k}].sets");
            let Some(c) = channels
                .iter()
                .find(|c| c.name.eq_ignore_ascii_case(&sets.channel))
            else {
                let names: Vec<&str> = channels.iter().map(|c| c.name.as_str()).collect();
                return Err(ctx.invalid(
                    format!("{key}.channel"),
                    match names.is_empty() {
                        true => "the name of a [[channel]] of the cell (it has none)".to_string(),
                        false => format!("the name of a [[channel]] ({})", names.join(", ")),
                    },
                    format!("\"{}\"", sets.channel),
                ));
            };
            let param = sets
                .value
                .as_str()
                .and_then(|p| a.parameters.iter().position(|q| q == p));
            let value = match param {
                Some(p) if matches!(c.kind, ChannelKind::Real | ChannelKind::Integer) => {
                    SetValue::Parameter(p)
                }
                Some(_) => {
                    return Err(ctx.invalid(
                        format!("{key}.value"),
                        format!(
                            "{} (channel {} is not a number channel)",
                            expected(c.kind),
                            c.name
                        ),
                        &sets.value,
                    ))
                }
                None => SetValue::Value(value(c.kind, &sets.value).ok_or_else(|| {
                    ctx.invalid(
                        format!("{key}.value"),
                        format!(
                            "{}, or the name of one of the actuator's parameters",
                            expected(c.kind)
                        ),
                        &sets.value,
                    )
                })?),
            };
            actuator.sets = Some(Sets {
                channel: c.number,
                value,
            });
        }
    }
    Ok(())
}
