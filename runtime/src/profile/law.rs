//! A one-axis law of piecewise-constant acceleration, and its sampling at any
//! time (trajectory generation at the trajectory period, interpolation at the
//! servo period: thesis ch. 3 §8).

use super::AxisState;
use crate::math::Real;

/// Position [unit], velocity [unit/s] and acceleration [unit/s²] of an axis at
/// one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub pos: Real,
    pub vel: Real,
    pub acc: Real,
}

/// One constant-acceleration piece: it starts at `start` [s] in state
/// (`pos`, `vel`) and lasts `duration` [s] at `acc` [unit/s²].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Phase {
    pub start: Real,
    pub duration: Real,
    pub acc: Real,
    pub pos: Real,
    pub vel: Real,
}

/// Number of phases of every [`Profile`]: brake to the velocity limit, first
/// ramp (the thesis' T_A, A), cruise, second ramp (T_D, D). Unused phases
/// last zero.
pub const PHASES: usize = 4;

const BRAKE: usize = 0;
const RAMP_IN: usize = 1;
const CRUISE: usize = 2;
const RAMP_OUT: usize = 3;

/// A trapezoidal (or triangular) velocity law of one axis over
/// `[0, duration]`, preceded by a braking phase when the axis starts faster
/// than its velocity limit. Stored as lengths and accelerations only, so that
/// eight of them stay small enough to plan and copy in a few hundred
/// nanoseconds; the states at the phase starts are rebuilt when sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile {
    start: AxisState,
    lengths: [Real; PHASES],
    accs: [Real; PHASES],
    duration: Real,
    end: AxisState,
}

impl Profile {
    /// An axis that stays at `pos`.
    pub const fn at_rest(pos: Real) -> Self {
        Self {
            start: AxisState { pos, vel: 0.0 },
            lengths: [0.0; PHASES],
            accs: [0.0; PHASES],
            duration: 0.0,
            end: AxisState { pos, vel: 0.0 },
        }
    }

    /// Chains `pieces` (duration [s], acceleration) from `start`. `duration`
    /// and `end` are the exact total and goal the pieces reach up to
    /// rounding: sampling at or after `duration` returns `end`, so that
    /// synchronised axes land exactly on their targets at the common time.
    pub(super) fn from_pieces(
        start: AxisState,
        pieces: [(Real, Real); PHASES],
        duration: Real,
        end: AxisState,
    ) -> Self {
        // a zero-length piece has no acceleration worth reporting
        let accs = pieces.map(|(t, a)| if t > 0.0 { a } else { 0.0 });
        Self {
            start,
            lengths: pieces.map(|(t, _)| t),
            accs,
            duration,
            end,
        }
    }

    /// Total duration [s].
    pub fn duration(&self) -> Real {
        self.duration
    }

    /// State at t = 0.
    pub fn start(&self) -> AxisState {
        self.start
    }

    /// State at the end (the goal).
    pub fn end(&self) -> AxisState {
        self.end
    }

    /// The four phases (brake, first ramp, cruise, second ramp) with the
    /// state each starts from.
    pub fn phases(&self) -> [Phase; PHASES] {
        let mut phases = [Phase::default(); PHASES];
        let (mut start, mut pos, mut vel) = (0.0, self.start.pos, self.start.vel);
        for (k, phase) in phases.iter_mut().enumerate() {
            let (duration, acc) = (self.lengths[k], self.accs[k]);
            *phase = Phase {
                start,
                duration,
                acc,
                pos,
                vel,
            };
            pos += (vel + 0.5 * acc * duration) * duration;
            vel += acc * duration;
            start += duration;
        }
        phases
    }

    /// Length of the initial braking down to the velocity limit [s] (zero
    /// unless the axis started above it, e.g. after C was lowered).
    pub fn brake_time(&self) -> Real {
        self.lengths[BRAKE]
    }

    /// The thesis' T_A [s]: length of the first ramp.
    pub fn acceleration_time(&self) -> Real {
        self.lengths[RAMP_IN]
    }

    /// The thesis' A [unit/s²]: signed acceleration of the first ramp.
    pub fn acceleration(&self) -> Real {
        self.accs[RAMP_IN]
    }

    /// Length of the constant-velocity phase [s].
    pub fn cruise_time(&self) -> Real {
        self.lengths[CRUISE]
    }

    /// The thesis' "vitesse palier" [unit/s]: velocity between the ramps.
    pub fn cruise_velocity(&self) -> Real {
        self.start.vel
            + self.accs[BRAKE] * self.lengths[BRAKE]
            + self.accs[RAMP_IN] * self.lengths[RAMP_IN]
    }

    /// The thesis' T_D [s]: length of the second ramp.
    pub fn deceleration_time(&self) -> Real {
        self.lengths[RAMP_OUT]
    }

    /// The thesis' D [unit/s²]: signed acceleration of the second ramp.
    pub fn deceleration(&self) -> Real {
        self.accs[RAMP_OUT]
    }

    /// State at time `t` [s]. Before 0 the axis is at its start; after the end
    /// it goes on at its final velocity, which is what the next segment of a
    /// VIA chain starts from (and standing still for a move that ends at
    /// rest).
    pub fn sample(&self, t: Real) -> State {
        if t >= self.duration {
            return State {
                pos: self.end.pos + self.end.vel * (t - self.duration),
                vel: self.end.vel,
                acc: 0.0,
            };
        }
        let mut rest = t.max(0.0);
        let (mut pos, mut vel) = (self.start.pos, self.start.vel);
        for k in 0..PHASES {
            let (length, acc) = (self.lengths[k], self.accs[k]);
            if rest < length || k == PHASES - 1 {
                return State {
                    pos: pos + (vel + 0.5 * acc * rest) * rest,
                    vel: vel + acc * rest,
                    acc,
                };
            }
            pos += (vel + 0.5 * acc * length) * length;
            vel += acc * length;
            rest -= length;
        }
        State { pos, vel, acc: 0.0 }
    }
}
