//! Synchronised multi-axis moves (thesis ch. 3 §3 DEPLACEMENT LIBRE steps 3–4,
//! §11 STOP LIBRE): every axis starts and stops at the same instant.
//!
//! The duration is the smallest every axis can take: the largest of their
//! shortest times, pushed past any axis' blocked interval it falls into (each
//! push passes one interval for good, so at most one per axis), optionally
//! rounded up to a whole number of sampling periods. Each axis is then
//! re-profiled to that duration. Fixed-size storage: no allocation.

use super::axis::{check_duration, Reduced};
use super::limits::check_speed;
use super::{stop, time_slack, AxisError, AxisMove, AxisState, Limits, Profile, State, SyncError};
use crate::math::Real;

/// Most axes a synchronised move handles.
pub const MAX_AXES: usize = 8;

/// How the duration of a synchronised move is chosen (lm.md §8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// As fast as the limits scaled by the speed coefficient C in (0, 1]
    /// allow (`FIXER VITESSE`, `AVEC VITESSE =`).
    Fastest { speed: Real },
    /// Exactly this duration [s] under the unscaled limits (`AVEC DUREE =`);
    /// an error carrying the shortest possible when it is too short.
    Duration(Real),
}

/// Options of a synchronised move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyncOptions {
    pub timing: Timing,
    /// With `Timing::Fastest`, round the duration up to a whole number of
    /// these periods [s] (so that the move ends on a trajectory sample). An
    /// imposed duration is kept as given.
    pub period: Option<Real>,
}

impl Default for SyncOptions {
    fn default() -> Self {
        Self {
            timing: Timing::Fastest { speed: 1.0 },
            period: None,
        }
    }
}

/// Laws of up to [`MAX_AXES`] axes over one common duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyncProfile {
    axes: usize,
    duration: Real,
    profiles: [Profile; MAX_AXES],
}

impl Default for SyncProfile {
    /// No axes, no time.
    fn default() -> Self {
        Self {
            axes: 0,
            duration: 0.0,
            profiles: [Profile::at_rest(0.0); MAX_AXES],
        }
    }
}

impl SyncProfile {
    /// The synchronised free move of `moves[i]` under `limits[i]`.
    pub fn plan(
        moves: &[AxisMove],
        limits: &[Limits],
        options: &SyncOptions,
    ) -> Result<Self, SyncError> {
        let mut sync = Self::default();
        sync.replan(moves, limits, options)?;
        Ok(sync)
    }

    /// [`plan`](Self::plan) into this value, as a real-time caller reuses one
    /// (Ruckig's `calculate` fills a caller's trajectory the same way): no
    /// copy of the laws. On error this holds no axes.
    pub fn replan(
        &mut self,
        moves: &[AxisMove],
        limits: &[Limits],
        options: &SyncOptions,
    ) -> Result<(), SyncError> {
        self.axes = 0;
        self.duration = 0.0;
        let n = check_counts(moves.len(), limits.len())?;
        let speed = match options.timing {
            Timing::Fastest { speed } => {
                check_speed(speed).map_err(|_| SyncError::InvalidSpeed { value: speed })?;
                speed
            }
            Timing::Duration(t) => {
                if !(t.is_finite() && t >= 0.0) {
                    return Err(SyncError::InvalidDuration { value: t });
                }
                1.0
            }
        };
        if let Some(p) = options.period {
            if !(p.is_finite() && p > 0.0) {
                return Err(SyncError::InvalidPeriod { value: p });
            }
        }
        let mut reduced = [Reduced::default(); MAX_AXES];
        for i in 0..n {
            let on_axis = |error| SyncError::Axis { axis: i, error };
            let lim = if speed == 1.0 {
                limits[i]
            } else {
                limits[i].scaled(speed).map_err(on_axis)?
            };
            Reduced::check(&moves[i], &lim).map_err(on_axis)?;
            reduced[i] = Reduced::analyse(&moves[i], &lim);
        }
        let reduced = &reduced[..n];
        let shortest = earliest_common(reduced, 0.0);
        let duration = match options.timing {
            Timing::Fastest { .. } => match options.period {
                Some(period) => on_sample(reduced, shortest, period),
                None => shortest,
            },
            Timing::Duration(t) => {
                if t < shortest - time_slack(t) {
                    return Err(SyncError::DurationTooShort {
                        requested: t,
                        shortest,
                    });
                }
                for (axis, r) in reduced.iter().enumerate() {
                    if let Err(AxisError::DurationBlocked { from, until, .. }) =
                        check_duration(&r.durations, t)
                    {
                        return Err(SyncError::DurationBlocked {
                            requested: t,
                            axis,
                            from,
                            until,
                        });
                    }
                }
                t
            }
        };
        for i in 0..n {
            self.profiles[i] = reduced[i].profile(&moves[i], duration);
        }
        self.axes = n;
        self.duration = duration;
        Ok(())
    }

    /// All axes brought to rest together (thesis §11 STOP LIBRE): the time
    /// of the slowest to stop at full deceleration, every other axis
    /// decelerating evenly over the same time.
    pub fn stop(states: &[AxisState], limits: &[Limits]) -> Result<Self, SyncError> {
        let n = check_counts(states.len(), limits.len())?;
        let mut duration: Real = 0.0;
        for i in 0..n {
            let t = stop::shortest_time(states[i].vel, &limits[i])
                .map_err(|error| SyncError::Axis { axis: i, error })?;
            duration = duration.max(t);
        }
        let mut profiles = [Profile::at_rest(0.0); MAX_AXES];
        for i in 0..n {
            profiles[i] = stop::within(states[i], &limits[i], duration)
                .map_err(|error| SyncError::Axis { axis: i, error })?;
        }
        Ok(Self {
            axes: n,
            duration,
            profiles,
        })
    }

    /// Common duration [s].
    pub fn duration(&self) -> Real {
        self.duration
    }

    /// Number of axes.
    pub fn axes(&self) -> usize {
        self.axes
    }

    /// The law of each axis.
    pub fn profiles(&self) -> &[Profile] {
        &self.profiles[..self.axes]
    }

    /// State of every axis at time `t` [s], into `out` (as many as both
    /// hold).
    pub fn sample_into(&self, t: Real, out: &mut [State]) {
        for (state, profile) in out.iter_mut().zip(self.profiles()) {
            *state = profile.sample(t);
        }
    }
}

fn check_counts(states: usize, limits: usize) -> Result<usize, SyncError> {
    if states != limits {
        return Err(SyncError::CountMismatch { states, limits });
    }
    if states > MAX_AXES {
        return Err(SyncError::TooManyAxes {
            count: states,
            max: MAX_AXES,
        });
    }
    Ok(states)
}

/// Smallest duration >= `t` [s] every axis admits.
fn earliest_common(axes: &[Reduced], t: Real) -> Real {
    let mut t = axes.iter().fold(t, |t, r| t.max(r.durations.shortest));
    // each change jumps past one blocked interval for good: at most n changes
    for _ in 0..=axes.len() {
        let next = axes.iter().fold(t, |t, r| r.durations.next_feasible(t));
        if next == t {
            break;
        }
        t = next;
    }
    t
}

/// Smallest whole number of `period`s >= `t` [s] that every axis admits
/// (`t` is already admitted by all).
fn on_sample(axes: &[Reduced], t: Real, period: Real) -> Real {
    let mut t = t;
    // each retry passes one more blocked interval: at most n retries
    for _ in 0..=axes.len() {
        let mut k = (t / period).ceil();
        // a t on a sample up to rounding stays there
        if (k - 1.0) * period >= t - time_slack(t) {
            k -= 1.0;
        }
        let on = k * period;
        if axes.iter().all(|r| r.durations.admits(on)) {
            return on;
        }
        t = earliest_common(axes, on);
    }
    t
}
