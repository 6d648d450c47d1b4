//! ESVOIE channels (lm.md §6, thesis ch. 2 §4.3): `ECRIRE … SUR VOIE`,
//! `LIRE … SUR VOIE` and the `SIGN_…` functions, handed to the host with
//! the value's type; the devices behind the channels are the host's.

use super::*;
use crate::vm::host::{ChannelData, ChannelType};

/// The channel type of an LM-E type code (a frame reads and writes its
/// position, a TRSF).
fn channel_type(code: u32) -> Result<ChannelType, ErrorKind> {
    match u8::try_from(code).ok().and_then(Type::from_code) {
        Some(Type::Int) => Ok(ChannelType::Int),
        Some(Type::Real) => Ok(ChannelType::Real),
        Some(Type::Bool) => Ok(ChannelType::Bool),
        Some(Type::Vec) => Ok(ChannelType::Vec),
        Some(Type::Trsf | Type::Frame) => Ok(ChannelType::Trsf),
        _ => Err(corrupt("a channel operation's type")),
    }
}

impl Machine<'_> {
    /// WRCHAN t: pops a value of type t and the channel number, and writes
    /// the value to the channel.
    pub(super) fn write_channel(&mut self, code: u32) -> Result<(), ErrorKind> {
        let value = match channel_type(code)? {
            ChannelType::Int => ChannelData::Int(self.s.pop().ok_or_else(underflow)? as i64),
            ChannelType::Real => {
                ChannelData::Real(f64::from_bits(self.s.pop().ok_or_else(underflow)?))
            }
            ChannelType::Bool => ChannelData::Bool(self.s.pop().ok_or_else(underflow)? != 0),
            ChannelType::Vec => ChannelData::Vec(self.vs.pop().ok_or_else(underflow)?),
            ChannelType::Trsf => ChannelData::Trsf(self.ts.pop().ok_or_else(underflow)?),
        };
        let channel = self.s.pop().ok_or_else(underflow)? as i64;
        // the other tasks have reached now: a device sees the write in order
        self.sync_host()?;
        self.host.channel_write(channel, value, self.time())
    }

    /// A value of type `want` read from `channel` now.
    pub(super) fn read_channel_value(
        &mut self,
        channel: i64,
        want: ChannelType,
    ) -> Result<ChannelData, ErrorKind> {
        self.sync_host()?;
        let v = self.host.channel_read(channel, want, self.time())?;
        if v.kind() != want {
            return Err(corrupt("a channel read of another type than asked"));
        }
        Ok(v)
    }

    /// RDCHAN t: pops the channel number and a variable's address, reads a
    /// value of type t from the channel into the variable.
    pub(super) fn read_channel(
        &mut self,
        code: u32,
        unit: u32,
        b: &[u32; area::COUNT],
    ) -> Result<(), ErrorKind> {
        let frame = u8::try_from(code).ok().and_then(Type::from_code) == Some(Type::Frame);
        let want = channel_type(code)?;
        let channel = self.s.pop().ok_or_else(underflow)? as i64;
        let at = self.adr.pop().ok_or_else(underflow)? as usize;
        let v = self.read_channel_value(channel, want)?;
        let bad = || corrupt("address outside memory");
        match v {
            ChannelData::Int(x) => *self.ints.get_mut(at).ok_or_else(bad)? = Some(x),
            ChannelData::Real(x) => *self.reals.get_mut(at).ok_or_else(bad)? = x,
            ChannelData::Bool(x) => *self.bools.get_mut(at).ok_or_else(bad)? = x as u8,
            ChannelData::Vec(x) => *self.vecs.get_mut(at).ok_or_else(bad)? = x,
            ChannelData::Trsf(x) if !frame => *self.trsfs.get_mut(at).ok_or_else(bad)? = x,
            ChannelData::Trsf(x) => {
                if at >= self.world.len() as usize {
                    return Err(bad());
                }
                if let Err(e) = self.world.assign(at as u32, x) {
                    return Err(self.world_err(unit, b, at as u32, e));
                }
            }
        }
        Ok(())
    }

    /// `SIGN_BOO(ch)` … `SIGN_TRSF(ch)`: the channel's value on the stacks.
    pub(super) fn sign(&mut self, s: Sensor, channel: i64) -> Result<(), ErrorKind> {
        let want = match s {
            Sensor::SignBoo => ChannelType::Bool,
            Sensor::SignEnt => ChannelType::Int,
            Sensor::SignRee => ChannelType::Real,
            Sensor::SignVec => ChannelType::Vec,
            _ => ChannelType::Trsf,
        };
        match self.read_channel_value(channel, want)? {
            ChannelData::Int(x) => self.s.push(x as u64),
            ChannelData::Real(x) => self.s.push(x.to_bits()),
            ChannelData::Bool(x) => self.s.push(x as u64),
            ChannelData::Vec(x) => self.vs.push(x),
            ChannelData::Trsf(x) => self.ts.push(x),
        }
        Ok(())
    }
}
