//! ESVOIE (thesis ch. 2 §4.3, cell.md "Devices"): the executive's door to
//! the devices on numbered channels. [`Esvoie`] is what a device implements
//! (read and write a channel of a type); the cell's scripted channels
//! ([`Scripted`]) and channels served by another process through pipes
//! ([`Process`]) are its implementations here, and [`Channels`] routes a
//! channel number to its device, checking and converting the types (ENTIER
//! to REEL, and 0 / 1 to BOOLEEN as the thesis writes `ECRIRE 1 SUR VOIE
//! VERROU_1`). A user adds a device with [`Channels::add`]. The force
//! sensors' channels of lm.md §6 (2048 FX … 2053 MZ of robot 1, plus 128 per
//! further robot, thesis ch. 2 §4.3) are numbered here ([`force_channel`])
//! and served by the executive, which has the contacts they read.

use crate::cell::{Cell, ChannelKind, ChannelValue};
use crate::math::{self, Real, Vec3};
use crate::vm::{ChannelData, ChannelType};
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

/// The first force channel: FX of robot 1 (lm.md §6, thesis ch. 2 §4.3).
pub const FORCE_CHANNEL: i64 = 2048;
/// How far apart the force channels of two robots are.
pub const FORCE_CHANNELS_PER_ROBOT: i64 = 128;
/// The force channels' components, in channel order from each robot's
/// first: FX, FY, FZ (N), MX, MY, MZ (N·mm), in the axes of ROBOT(i).
pub const FORCE_COMPONENTS: [&str; 6] = ["FX", "FY", "FZ", "MX", "MY", "MZ"];

/// The robot (from 0) and component (an index of [`FORCE_COMPONENTS`]) of
/// force channel `channel` in a cell of `robots` robots: 2048 + 128 (i − 1)
/// + k is component k of robot i. `None` for any other number.
pub fn force_channel(channel: i64, robots: usize) -> Option<(usize, usize)> {
    let k = channel.checked_sub(FORCE_CHANNEL).filter(|k| *k >= 0)?;
    let (robot, component) = (
        (k / FORCE_CHANNELS_PER_ROBOT) as usize,
        (k % FORCE_CHANNELS_PER_ROBOT) as usize,
    );
    (robot < robots && component < FORCE_COMPONENTS.len()).then_some((robot, component))
}

/// `FZ of robot 1`: how messages name a force channel.
pub fn force_channel_name(robot: usize, component: usize) -> String {
    format!("{} of robot {}", FORCE_COMPONENTS[component], robot + 1)
}

/// A force channel's value (a REEL) as the type `want` a program reads:
/// a REEL, or the type error of any other.
pub fn force_channel_value(
    channel: i64,
    name: &str,
    value: Real,
    want: ChannelType,
) -> Result<ChannelData, ChannelError> {
    match want {
        ChannelType::Real => Ok(ChannelData::Real(value)),
        _ => Err(ChannelError::WrongType {
            channel,
            name: name.to_string(),
            kind: ChannelKind::Real.keyword(),
            what: format!("{} cannot be", article(want.keyword())),
            verb: "read from",
        }),
    }
}

/// A channel as the devices know it.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelInfo {
    pub number: i64,
    pub name: String,
    pub kind: ChannelKind,
}

/// Why a channel could not be read or written (a runtime error at the
/// statement's line).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ChannelError {
    #[error("there is no channel {channel} in the cell ({known})")]
    Unknown { channel: i64, known: String },
    #[error("channel {channel} ({name}) carries {kind} values: {what} {verb} it")]
    WrongType {
        channel: i64,
        name: String,
        kind: &'static str,
        /// `a VECTEUR cannot be written to`, `an ENTIER cannot be read from`
        what: String,
        verb: &'static str,
    },
    #[error("channel {channel} ({name}) has no value at t = {now:.3} s: its script starts at {first:.3} s")]
    NoValue {
        channel: i64,
        name: String,
        now: Real,
        first: Real,
    },
    /// a force sensor's channel (lm.md §6): a sensor is only read
    #[error("channel {channel} is {name}: a force sensor's channel is only read, not written")]
    ReadOnly { channel: i64, name: String },
    /// the process serving it cannot be started, closed its end, or
    /// answered what is not a value
    #[error("channel {channel} ({name}): {reason}")]
    Device {
        channel: i64,
        name: String,
        reason: String,
    },
}

/// A device on one or more channels (thesis ch. 2 §4.3: the interface
/// gets the channel, the direction and the type of the value).
pub trait Esvoie: Send {
    /// The value of `channel` at executive time `now` [s], of the channel's
    /// kind.
    fn read(&mut self, channel: &ChannelInfo, now: Real) -> Result<ChannelValue, ChannelError>;
    /// Writes `value` (of the channel's kind) to `channel` at `now` [s].
    fn write(
        &mut self,
        channel: &ChannelInfo,
        value: &ChannelValue,
        now: Real,
    ) -> Result<(), ChannelError>;
}

/// The cell's scripted channels (`[[channel]] script`): a value over
/// executive time; a value the program writes holds from then until the
/// script's next entry (the latest of the two wins).
#[derive(Clone, Debug, Default)]
pub struct Scripted {
    /// per channel number: its script and the last value written
    channels: Vec<(i64, Script, Option<Timed>)>,
}

/// A value at an instant [s].
type Timed = (Real, ChannelValue);
/// Values over time, time non-decreasing.
type Script = Vec<Timed>;

impl Scripted {
    /// A scripted channel `number` with its (time [s], value) script.
    pub fn add(&mut self, number: i64, script: Vec<(Real, ChannelValue)>) {
        self.channels.push((number, script, None));
    }
}

impl Esvoie for Scripted {
    fn read(&mut self, channel: &ChannelInfo, now: Real) -> Result<ChannelValue, ChannelError> {
        let Some((_, script, written)) = self.channels.iter().find(|c| c.0 == channel.number)
        else {
            return Err(ChannelError::Unknown {
                channel: channel.number,
                known: "not a scripted channel".into(),
            });
        };
        // the script's entry in force now (a sample of simulated time may
        // be an ulp short of the instant written)
        let entry = script.iter().rev().find(|(t, _)| *t <= now + 1e-9);
        match (entry, written) {
            (Some((ts, _)), Some((tw, v))) if tw >= ts => Ok(v.clone()),
            (Some((_, v)), _) => Ok(v.clone()),
            (None, Some((_, v))) => Ok(v.clone()),
            (None, None) => Err(ChannelError::NoValue {
                channel: channel.number,
                name: channel.name.clone(),
                now,
                first: script.first().map_or(Real::INFINITY, |e| e.0),
            }),
        }
    }

    fn write(
        &mut self,
        channel: &ChannelInfo,
        value: &ChannelValue,
        now: Real,
    ) -> Result<(), ChannelError> {
        if let Some(c) = self.channels.iter_mut().find(|c| c.0 == channel.number) {
            c.2 = Some((now, value.clone()));
        }
        Ok(())
    }
}

/// How long a device process may take to answer one request (wall clock):
/// a device that never answers ends the run with an error, never a hang.
pub const ANSWER_TIMEOUT: Duration = Duration::from_secs(10);

/// Channels served by another process, one line per request on its
/// standard input and one line per answer on its standard output:
/// `R <channel> <t>` → the value; `W <channel> <t> <value>` → `ok`; an
/// answer `error <text>` is a runtime error saying the text. Values are
/// written `true`/`false`, an integer, a real, `x y z`, `x y z psi theta
/// phi` (mm, rad), t in seconds of executive time. The process is started
/// at the first request and killed when the run ends.
pub struct Process {
    program: PathBuf,
    args: Vec<String>,
    running: Option<Running>,
}

struct Running {
    child: Child,
    stdin: ChildStdin,
    lines: mpsc::Receiver<std::io::Result<String>>,
}

impl Process {
    pub fn new(program: PathBuf, args: Vec<String>) -> Process {
        Process {
            program,
            args,
            running: None,
        }
    }

    /// Sends `request` and returns the answer line.
    fn ask(&mut self, channel: &ChannelInfo, request: &str) -> Result<String, ChannelError> {
        let fail = |reason: String| ChannelError::Device {
            channel: channel.number,
            name: channel.name.clone(),
            reason,
        };
        if self.running.is_none() {
            let mut child = Command::new(&self.program)
                .args(&self.args)
                .stdin(Stdio::piped())
                .stdout(Stdio::piped())
                .stderr(Stdio::inherit())
                .spawn()
                .map_err(|e| fail(format!("cannot start {}: {e}", self.program.display())))?;
            let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
                return Err(fail("the device process has no pipes".into()));
            };
            // a thread reads the answers, so that a silent device is a
            // timeout rather than a hang
            let (tx, rx) = mpsc::channel();
            std::thread::spawn(move || {
                for line in BufReader::new(stdout).lines() {
                    if tx.send(line).is_err() {
                        break;
                    }
                }
            });
            self.running = Some(Running {
                child,
                stdin,
                lines: rx,
            });
        }
        let Some(r) = self.running.as_mut() else {
            return Err(fail("the device process is not running".into()));
        };
        let closed = |e: &dyn std::fmt::Display| {
            format!(
                "the device process {} closed its end ({e})",
                self.program.display()
            )
        };
        r.stdin
            .write_all(request.as_bytes())
            .and_then(|_| r.stdin.flush())
            .map_err(|e| fail(closed(&e)))?;
        match r.lines.recv_timeout(ANSWER_TIMEOUT) {
            Ok(Ok(line)) => match line.strip_prefix("error") {
                Some(text) => Err(fail(format!("the device says: {}", text.trim()))),
                None => Ok(line),
            },
            Ok(Err(e)) => Err(fail(closed(&e))),
            Err(mpsc::RecvTimeoutError::Disconnected) => Err(fail(closed(&"end of its output"))),
            Err(mpsc::RecvTimeoutError::Timeout) => Err(fail(format!(
                "the device process {} did not answer within {} s",
                self.program.display(),
                ANSWER_TIMEOUT.as_secs()
            ))),
        }
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        if let Some(mut r) = self.running.take() {
            let _ = r.child.kill();
            let _ = r.child.wait();
        }
    }
}

/// A value as a device line writes it.
fn print_value(v: &ChannelValue) -> String {
    match v {
        ChannelValue::Boolean(b) => b.to_string(),
        ChannelValue::Integer(i) => i.to_string(),
        ChannelValue::Real(x) => format!("{x:?}"),
        ChannelValue::Vector(v) => format!("{:?} {:?} {:?}", v.x, v.y, v.z),
        ChannelValue::Transform(t) => {
            let p = math::trsf_params(t);
            format!(
                "{:?} {:?} {:?} {:?} {:?} {:?}",
                p[0], p[1], p[2], p[3], p[4], p[5]
            )
        }
    }
}

/// A device line's value of `kind`.
fn parse_value(kind: ChannelKind, line: &str) -> Option<ChannelValue> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let reals: Option<Vec<Real>> = words
        .iter()
        .map(|w| w.parse::<Real>().ok().filter(|x| x.is_finite()))
        .collect();
    match (kind, words.as_slice()) {
        (ChannelKind::Boolean, [w]) => match w.to_ascii_lowercase().as_str() {
            "true" | "vrai" | "1" => Some(ChannelValue::Boolean(true)),
            "false" | "faux" | "0" => Some(ChannelValue::Boolean(false)),
            _ => None,
        },
        (ChannelKind::Integer, [w]) => w.parse().ok().map(ChannelValue::Integer),
        (ChannelKind::Real, [_]) => reals.map(|r| ChannelValue::Real(r[0])),
        (ChannelKind::Vector, [_, _, _]) => {
            reals.map(|r| ChannelValue::Vector(Vec3::new(r[0], r[1], r[2])))
        }
        (ChannelKind::Transform, [_, _, _, _, _, _]) => {
            reals.map(|r| ChannelValue::Transform(math::trsf(r[0], r[1], r[2], r[3], r[4], r[5])))
        }
        _ => None,
    }
}

impl Esvoie for Process {
    fn read(&mut self, channel: &ChannelInfo, now: Real) -> Result<ChannelValue, ChannelError> {
        let line = self.ask(channel, &format!("R {} {now:?}\n", channel.number))?;
        parse_value(channel.kind, &line).ok_or_else(|| ChannelError::Device {
            channel: channel.number,
            name: channel.name.clone(),
            reason: format!(
                "the device answered `{}`, not a {} value",
                line.trim(),
                channel.kind.keyword()
            ),
        })
    }

    fn write(
        &mut self,
        channel: &ChannelInfo,
        value: &ChannelValue,
        now: Real,
    ) -> Result<(), ChannelError> {
        let line = self.ask(
            channel,
            &format!("W {} {now:?} {}\n", channel.number, print_value(value)),
        )?;
        if line.trim() == "ok" {
            Ok(())
        } else {
            Err(ChannelError::Device {
                channel: channel.number,
                name: channel.name.clone(),
                reason: format!("the device answered `{}` to a write, not `ok`", line.trim()),
            })
        }
    }
}

/// Every channel of the run and the device that serves it.
#[derive(Default)]
pub struct Channels {
    channels: Vec<(ChannelInfo, usize)>,
    devices: Vec<Box<dyn Esvoie>>,
}

impl std::fmt::Debug for Channels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Channels")
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

impl Channels {
    /// The cell's channels: its scripted ones on one device, and one
    /// process per distinct command.
    pub fn for_cell(cell: &Cell) -> Channels {
        let mut out = Channels::default();
        let mut scripted = Scripted::default();
        let mut commands: Vec<((PathBuf, Vec<String>), usize)> = Vec::new();
        let mut scripted_at = None;
        for c in &cell.channels {
            let info = ChannelInfo {
                number: c.number as i64,
                name: c.name.clone(),
                kind: c.kind,
            };
            let device = match &c.command {
                None => {
                    scripted.add(info.number, c.script.clone());
                    *scripted_at.get_or_insert_with(|| {
                        out.devices.push(Box::new(Scripted::default()));
                        out.devices.len() - 1
                    })
                }
                Some(cmd) => match commands.iter().find(|(k, _)| k == cmd) {
                    Some((_, d)) => *d,
                    None => {
                        out.devices
                            .push(Box::new(Process::new(cmd.0.clone(), cmd.1.clone())));
                        commands.push((cmd.clone(), out.devices.len() - 1));
                        out.devices.len() - 1
                    }
                },
            };
            out.channels.push((info, device));
        }
        if let Some(d) = scripted_at {
            out.devices[d] = Box::new(scripted);
        }
        out
    }

    /// Adds a device serving `channels` (a channel number already known is
    /// served by the new device from now on).
    pub fn add(&mut self, channels: Vec<ChannelInfo>, device: Box<dyn Esvoie>) {
        self.devices.push(device);
        let d = self.devices.len() - 1;
        for c in channels {
            self.channels.retain(|(k, _)| k.number != c.number);
            self.channels.push((c, d));
        }
    }

    /// Whether a device serves `channel`.
    pub fn knows(&self, channel: i64) -> bool {
        self.channels.iter().any(|(c, _)| c.number == channel)
    }

    fn find(&self, channel: i64) -> Result<(ChannelInfo, usize), ChannelError> {
        self.channels
            .iter()
            .find(|(c, _)| c.number == channel)
            .cloned()
            .ok_or_else(|| ChannelError::Unknown {
                channel,
                known: if self.channels.is_empty() {
                    "it has none".into()
                } else {
                    let names: Vec<String> = self
                        .channels
                        .iter()
                        .map(|(c, _)| format!("{} {}", c.number, c.name))
                        .collect();
                    format!("its channels: {}", names.join(", "))
                },
            })
    }

    /// A value of type `want` from `channel` at `now` [s].
    pub fn read(
        &mut self,
        channel: i64,
        want: ChannelType,
        now: Real,
    ) -> Result<ChannelData, ChannelError> {
        let (info, d) = self.find(channel)?;
        let v = self.devices[d].read(&info, now)?;
        let got = match (v, want) {
            (ChannelValue::Boolean(b), ChannelType::Bool) => Some(ChannelData::Bool(b)),
            (ChannelValue::Integer(i), ChannelType::Int) => Some(ChannelData::Int(i)),
            (ChannelValue::Integer(i), ChannelType::Real) => Some(ChannelData::Real(i as Real)),
            (ChannelValue::Real(x), ChannelType::Real) => Some(ChannelData::Real(x)),
            (ChannelValue::Vector(v), ChannelType::Vec) => Some(ChannelData::Vec(v)),
            (ChannelValue::Transform(t), ChannelType::Trsf) => Some(ChannelData::Trsf(t)),
            _ => None,
        };
        got.ok_or_else(|| ChannelError::WrongType {
            channel,
            name: info.name.clone(),
            kind: info.kind.keyword(),
            what: format!("{} cannot be", article(want.keyword())),
            verb: "read from",
        })
    }

    /// Sets `channel` to `value`, of its kind (checked when the cell was
    /// loaded: what an actuator sets), at `now` [s].
    pub fn set(
        &mut self,
        channel: i64,
        value: &ChannelValue,
        now: Real,
    ) -> Result<(), ChannelError> {
        let (info, d) = self.find(channel)?;
        // a parameter's value on an ENTIER channel: whole, or refused
        let value = match (value, info.kind) {
            (ChannelValue::Real(x), ChannelKind::Integer) if x.fract() == 0.0 && x.abs() < 9e15 => {
                ChannelValue::Integer(*x as i64)
            }
            (ChannelValue::Real(x), ChannelKind::Integer) => {
                return Err(ChannelError::WrongType {
                    channel,
                    name: info.name.clone(),
                    kind: info.kind.keyword(),
                    what: format!("the REEL {x} cannot be"),
                    verb: "set on",
                })
            }
            (v, _) => v.clone(),
        };
        self.devices[d].write(&info, &value, now)
    }

    /// Writes `value` to `channel` at `now` [s].
    pub fn write(
        &mut self,
        channel: i64,
        value: ChannelData,
        now: Real,
    ) -> Result<(), ChannelError> {
        let (info, d) = self.find(channel)?;
        let v = match (value, info.kind) {
            (ChannelData::Bool(b), ChannelKind::Boolean) => Some(ChannelValue::Boolean(b)),
            // the thesis' ECRIRE 1 SUR VOIE VERROU_1
            (ChannelData::Int(i @ (0 | 1)), ChannelKind::Boolean) => {
                Some(ChannelValue::Boolean(i == 1))
            }
            (ChannelData::Int(i), ChannelKind::Integer) => Some(ChannelValue::Integer(i)),
            (ChannelData::Int(i), ChannelKind::Real) => Some(ChannelValue::Real(i as Real)),
            (ChannelData::Real(x), ChannelKind::Real) => Some(ChannelValue::Real(x)),
            (ChannelData::Vec(v), ChannelKind::Vector) => Some(ChannelValue::Vector(v)),
            (ChannelData::Trsf(t), ChannelKind::Transform) => Some(ChannelValue::Transform(t)),
            _ => None,
        };
        let Some(v) = v else {
            let what = match value {
                ChannelData::Int(i) if info.kind == ChannelKind::Boolean => {
                    format!("the ENTIER {i} (only 0 or 1) cannot be")
                }
                _ => format!("{} cannot be", article(value.kind().keyword())),
            };
            return Err(ChannelError::WrongType {
                channel,
                name: info.name.clone(),
                kind: info.kind.keyword(),
                what,
                verb: "written to",
            });
        };
        self.devices[d].write(&info, &v, now)
    }
}

/// `a REEL`, `an ENTIER`.
fn article(word: &str) -> String {
    match word.as_bytes().first() {
        Some(b'E') => format!("an {word}"),
        _ => format!("a {word}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_channels_are_numbered_as_the_thesis_says() {
        // FX(1) is 2048, FY(1) 2049 … MZ(1) 2053; FX(2) is 2048 + 128,
        // FY(2) 2049 + 128 (thesis ch. 2 §4.3)
        assert_eq!(force_channel(2048, 1), Some((0, 0)));
        assert_eq!(force_channel(2053, 1), Some((0, 5)));
        assert_eq!(force_channel(2048 + 128, 2), Some((1, 0)));
        assert_eq!(force_channel(2049 + 128, 2), Some((1, 1)));
        assert_eq!(force_channel(2053 + 2 * 128, 3), Some((2, 5)));
        // not the cell's robots, not a component, below the range
        assert_eq!(force_channel(2048 + 128, 1), None);
        assert_eq!(force_channel(2054, 1), None);
        assert_eq!(force_channel(2047, 1), None);
        assert_eq!(force_channel(i64::MIN, 1), None);
        assert_eq!(force_channel_name(1, 2), "FZ of robot 2");
    }
}
