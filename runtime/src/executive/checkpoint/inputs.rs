//! The run's doors to the outside, recorded for a checkpoint and replayed
//! on resume: standard input (LIRE), standard output (ECRIRE, muted before
//! the resume point), the channels a process serves, MANUEL's terminal
//! jogs. Reals are kept as their bits, so that a value replayed is the value
//! read.

use super::{ChannelRead, Session};
use crate::cell::ChannelValue;
use crate::executive::channel::{ChannelError, ChannelInfo, Esvoie};
use crate::executive::manual::{Jog, Pendant};
use crate::math::{Iso3, Real, Vec3};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Read, Write};
use std::sync::Arc;

/// A channel's value as the checkpoint keeps it (reals as `f64` bits; a
/// transform as its translation and unit quaternion `i j k w`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Value {
    Bool(bool),
    Int(i64),
    Real(u64),
    Vec([u64; 3]),
    Trsf([u64; 7]),
}

fn iso_bits(t: &Iso3) -> [u64; 7] {
    let v = t.translation.vector;
    let q = t.rotation.coords;
    [v.x, v.y, v.z, q.x, q.y, q.z, q.w].map(f64::to_bits)
}

fn iso_of(b: &[u64; 7]) -> Iso3 {
    let [x, y, z, i, j, k, w] = b.map(f64::from_bits);
    Iso3::from_parts(
        nalgebra::Translation3::new(x, y, z),
        nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, i, j, k)),
    )
}

/// Whether `b` is a transform: finite, its quaternion of unit norm.
fn check_iso(b: &[u64; 7]) -> Result<(), String> {
    let r = b.map(f64::from_bits);
    if r.iter().any(|x| !x.is_finite()) {
        return Err("a transform with a number that is not finite".into());
    }
    let n = (r[3] * r[3] + r[4] * r[4] + r[5] * r[5] + r[6] * r[6]).sqrt();
    if (n - 1.0).abs() > 1e-9 {
        return Err("a rotation whose quaternion is not of norm 1".into());
    }
    Ok(())
}

impl Value {
    pub fn of(v: &ChannelValue) -> Value {
        match v {
            ChannelValue::Boolean(b) => Value::Bool(*b),
            ChannelValue::Integer(i) => Value::Int(*i),
            ChannelValue::Real(x) => Value::Real(x.to_bits()),
            ChannelValue::Vector(v) => Value::Vec([v.x, v.y, v.z].map(f64::to_bits)),
            ChannelValue::Transform(t) => Value::Trsf(iso_bits(t)),
        }
    }

    pub fn value(&self) -> ChannelValue {
        match self {
            Value::Bool(b) => ChannelValue::Boolean(*b),
            Value::Int(i) => ChannelValue::Integer(*i),
            Value::Real(x) => ChannelValue::Real(f64::from_bits(*x)),
            Value::Vec(v) => {
                let [x, y, z] = v.map(f64::from_bits);
                ChannelValue::Vector(Vec3::new(x, y, z))
            }
            Value::Trsf(t) => ChannelValue::Transform(iso_of(t)),
        }
    }

    /// Whether a value read from a file is one a device could give.
    pub(super) fn check(&self) -> Result<(), String> {
        match self {
            Value::Real(x) if !f64::from_bits(*x).is_finite() => Err("not finite".into()),
            Value::Vec(v) if v.iter().any(|x| !f64::from_bits(*x).is_finite()) => {
                Err("not finite".into())
            }
            Value::Trsf(t) => check_iso(t),
            _ => Ok(()),
        }
    }
}

/// One of MANUEL's jogs as the checkpoint keeps it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JogRecord {
    /// joint (from 0), delta as `f64` bits [rad | mm]
    Axis {
        joint: usize,
        delta: u64,
    },
    By([u64; 7]),
    To([u64; 7]),
    Rendre,
}

impl JogRecord {
    pub fn of(j: &Jog) -> JogRecord {
        match j {
            Jog::Axis { joint, delta } => JogRecord::Axis {
                joint: *joint,
                delta: delta.to_bits(),
            },
            Jog::By(t) => JogRecord::By(iso_bits(t)),
            Jog::To(t) => JogRecord::To(iso_bits(t)),
            Jog::Rendre => JogRecord::Rendre,
        }
    }

    pub fn jog(&self) -> Jog {
        match self {
            JogRecord::Axis { joint, delta } => Jog::Axis {
                joint: *joint,
                delta: Real::from_bits(*delta),
            },
            JogRecord::By(t) => Jog::By(iso_of(t)),
            JogRecord::To(t) => Jog::To(iso_of(t)),
            JogRecord::Rendre => Jog::Rendre,
        }
    }

    pub(super) fn check(&self) -> Result<(), String> {
        match self {
            JogRecord::Axis { delta, .. } if !f64::from_bits(*delta).is_finite() => {
                Err("a joint increment that is not finite".into())
            }
            JogRecord::By(t) | JogRecord::To(t) => check_iso(t),
            _ => Ok(()),
        }
    }
}

/// Standard input for LIRE: the checkpoint's bytes first, then `inner`;
/// every byte consumed is logged in the session (the next checkpoint's).
pub struct ReplayStdin<R> {
    replay: Vec<u8>,
    at: usize,
    inner: R,
    session: Arc<Session>,
}

impl<R: BufRead> ReplayStdin<R> {
    pub fn new(replay: Vec<u8>, inner: R, session: Arc<Session>) -> ReplayStdin<R> {
        ReplayStdin {
            replay,
            at: 0,
            inner,
            session,
        }
    }
}

impl<R: BufRead> Read for ReplayStdin<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let avail = self.fill_buf()?;
        let n = avail.len().min(buf.len());
        buf[..n].copy_from_slice(&avail[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for ReplayStdin<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        if self.at < self.replay.len() {
            return Ok(&self.replay[self.at..]);
        }
        self.inner.fill_buf()
    }

    fn consume(&mut self, amt: usize) {
        if self.at < self.replay.len() {
            let end = (self.at + amt).min(self.replay.len());
            self.session.log_stdin(&self.replay[self.at..end]);
            self.at = end;
            return;
        }
        // the bytes consumed are those the last fill_buf gave (a BufRead
        // gives its buffer again without reading)
        if let Ok(buf) = self.inner.fill_buf() {
            let n = amt.min(buf.len());
            self.session.log_stdin(&buf[..n]);
        }
        self.inner.consume(amt);
    }
}

/// Standard output for ECRIRE: counted, and muted before the resume point.
pub struct GatedOutput<W> {
    inner: W,
    session: Arc<Session>,
}

impl<W: Write> GatedOutput<W> {
    pub fn new(inner: W, session: Arc<Session>) -> GatedOutput<W> {
        GatedOutput { inner, session }
    }
}

impl<W: Write> Write for GatedOutput<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.session.output(buf.len()) {
            self.inner.write_all(buf)?;
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// A device served by a process, its reads logged; before the resume point
/// its reads are the checkpoint's (the process is not asked: it starts at
/// the resume point) and its writes are dropped.
pub struct LoggedDevice {
    inner: Box<dyn Esvoie>,
    session: Arc<Session>,
}

impl LoggedDevice {
    pub fn new(inner: Box<dyn Esvoie>, session: Arc<Session>) -> LoggedDevice {
        LoggedDevice { inner, session }
    }
}

impl Esvoie for LoggedDevice {
    fn read(&mut self, channel: &ChannelInfo, now: Real) -> Result<ChannelValue, ChannelError> {
        let v = if self.session.live() {
            self.inner.read(channel, now)?
        } else {
            let fail = |reason: String| ChannelError::Device {
                channel: channel.number,
                name: channel.name.clone(),
                reason,
            };
            match self.session.replay_channel() {
                Some(r) if r.channel == channel.number => r.value.value(),
                Some(r) => {
                    return Err(fail(format!(
                        "the checkpoint's next read is of channel {}: the run differs from the stopped one",
                        r.channel
                    )))
                }
                None => {
                    return Err(fail(
                        "the checkpoint has no more reads of the process's channels: the run differs from the stopped one"
                            .into(),
                    ))
                }
            }
        };
        self.session.log_channel(ChannelRead {
            channel: channel.number,
            value: Value::of(&v),
        });
        Ok(v)
    }

    fn write(
        &mut self,
        channel: &ChannelInfo,
        value: &ChannelValue,
        now: Real,
    ) -> Result<(), ChannelError> {
        if self.session.live() {
            self.inner.write(channel, value, now)
        } else {
            Ok(())
        }
    }
}

/// MANUEL's pendant at the terminal, its jogs logged; before the resume
/// point they are the checkpoint's.
pub struct LoggedPendant {
    inner: Box<dyn Pendant>,
    session: Arc<Session>,
}

impl LoggedPendant {
    pub fn new(inner: Box<dyn Pendant>, session: Arc<Session>) -> LoggedPendant {
        LoggedPendant { inner, session }
    }
}

impl Pendant for LoggedPendant {
    fn next(&mut self, robot: u32, pose: &Iso3) -> Result<Jog, String> {
        let jog = if self.session.live() {
            self.inner.next(robot, pose)?
        } else {
            self.session
                .replay_jog()
                .ok_or("the checkpoint has no more of MANUEL's jogs: the run differs from the stopped one")?
                .jog()
        };
        self.session.log_jog(JogRecord::of(&jog));
        Ok(jog)
    }
}
