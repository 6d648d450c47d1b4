//! The servo module (thesis ch. 3 §2, Fig. III.2): simulated axes that follow
//! the set points of trajectory generation, every servo period. The ideal
//! servo is exactly at each set point; the second-order one is
//! `q̈ = ωn²(r − q) + 2ζωn(ṙ − q̇) + u`, where the dynamic anticipation `u`
//! is the set point's own acceleration `r̈` (zero without anticipation).

use crate::math::Real;
use crate::profile::State;

/// One axis of a second-order servo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecondOrderAxis {
    /// ωn [rad/s]
    pub bandwidth: Real,
    /// ζ
    pub damping: Real,
    /// position now [rad | mm]
    pub pos: Real,
    /// speed now [rad/s | mm/s]
    pub vel: Real,
}

impl SecondOrderAxis {
    /// An axis at rest at `pos`.
    pub fn at_rest(bandwidth: Real, damping: Real, pos: Real) -> Self {
        SecondOrderAxis {
            bandwidth,
            damping,
            pos,
            vel: 0.0,
        }
    }

    /// Follows the set point `set` given at the start of a servo period of
    /// `dt` [s]; `anticipate` feeds its acceleration forward. The command is
    /// held over the period and integrated exactly (constant acceleration),
    /// so with anticipation a set point of constant acceleration is followed
    /// without error, and only the profile's acceleration switches inside a
    /// period leave one (of the order of a·dt²).
    pub fn step(&mut self, set: &State, dt: Real, anticipate: bool) {
        let w = self.bandwidth;
        let ff = if anticipate { set.acc } else { 0.0 };
        let acc = w * w * (set.pos - self.pos) + 2.0 * self.damping * w * (set.vel - self.vel) + ff;
        self.pos += self.vel * dt + 0.5 * acc * dt * dt;
        self.vel += acc * dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{AxisMove, AxisState, Limits};

    /// Largest |r − q| over a fast 1 rad move sampled every 1 ms.
    fn max_error(anticipate: bool) -> Real {
        let m = AxisMove {
            from: AxisState { pos: 0.0, vel: 0.0 },
            to: AxisState { pos: 1.0, vel: 0.0 },
        };
        let p = m
            .shortest(&Limits {
                velocity: 4.0,
                acceleration: 20.0,
            })
            .unwrap();
        let mut axis = SecondOrderAxis::at_rest(30.0, 0.9, 0.0);
        let dt = 1e-3;
        let mut worst: Real = 0.0;
        let steps = ((p.duration() + 0.2) / dt).round() as usize;
        for k in 1..=steps {
            axis.step(&p.sample((k - 1) as Real * dt), dt, anticipate);
            worst = worst.max((p.sample(k as Real * dt).pos - axis.pos).abs());
        }
        worst
    }

    #[test]
    fn anticipation_cuts_the_tracking_error_of_a_fast_move_a_hundredfold() {
        let (without, with) = (max_error(false), max_error(true));
        assert!(without > 0.01, "without anticipation: {without}");
        assert!(with * 100.0 < without, "with {with}, without {without}");
    }

    #[test]
    fn a_still_set_point_is_held() {
        let mut a = SecondOrderAxis::at_rest(30.0, 0.9, 0.5);
        let set = State {
            pos: 0.5,
            vel: 0.0,
            acc: 0.0,
        };
        for _ in 0..1000 {
            a.step(&set, 1e-3, true);
        }
        assert_eq!(a.pos, 0.5);
    }
}
