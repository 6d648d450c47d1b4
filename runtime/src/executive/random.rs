//! The run's random draws (cell.md: "every random draw comes from the
//! cell's seed"): a small seeded generator of our own, xoshiro256** seeded
//! through SplitMix64, and normal deviates by Box–Muller. Our own rather
//! than a crate because the bytes of a run must not change with a
//! dependency's version (rand's `StdRng` says its algorithm may change
//! between releases), and the whole generator is thirty lines. Each use
//! (object uncertainty, force noise, camera noise) has its own stream,
//! derived from the seed and a tag, so that reading one more sensor does
//! not move the objects of the next run.

use crate::math::{Iso3, Real, Rot3, Vec3};

/// One stream of random numbers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

/// SplitMix64's step: spreads any seed (0 included) over the state.
fn splitmix(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The streams of a run, by what they draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// the objects' offsets (`uncertainty`, INCERTITUDE)
    Uncertainty = 1,
    /// the force sensors' noise
    Force = 2,
    /// the cameras' noise
    Camera = 3,
}

impl Rng {
    /// The stream `stream` of the run of seed `seed`.
    pub fn new(seed: u64, stream: Stream) -> Rng {
        let mut x = seed ^ (stream as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
        Rng {
            s: [
                splitmix(&mut x),
                splitmix(&mut x),
                splitmix(&mut x),
                splitmix(&mut x),
            ],
        }
    }

    /// The next 64 random bits (xoshiro256**).
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let out = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        out
    }

    /// Uniform in (0, 1]: never 0, so that its logarithm is finite.
    pub fn uniform(&mut self) -> Real {
        ((self.next_u64() >> 11) + 1) as Real * (1.0 / (1u64 << 53) as Real)
    }

    /// A normal deviate of mean 0 and standard deviation `sigma` (exactly 0
    /// when `sigma` is 0, drawing nothing: a cell without noise gives the
    /// same run whatever the seed).
    pub fn normal(&mut self, sigma: Real) -> Real {
        if sigma == 0.0 {
            return 0.0;
        }
        // Box–Muller, one of the pair (the other would need a cache, and a
        // stream's position would then depend on the parity of its draws)
        let (u1, u2) = (self.uniform(), self.uniform());
        sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// A random rigid offset: a translation with each STATION component of
    /// spread `position` [mm], and a rotation whose rotation vector has each
    /// component of spread `angle` [rad]. The identity when both are 0.
    pub fn offset(&mut self, position: Real, angle: Real) -> (Vec3, Rot3) {
        let d = Vec3::new(
            self.normal(position),
            self.normal(position),
            self.normal(position),
        );
        let w = Vec3::new(self.normal(angle), self.normal(angle), self.normal(angle));
        (d, Rot3::from_scaled_axis(w))
    }
}

/// `pose` moved by an offset: translated by `d` in STATION and turned by
/// `r` about its own origin (so the angle does not move the origin).
pub fn offset_pose(pose: &Iso3, (d, r): &(Vec3, Rot3)) -> Iso3 {
    let mut out = *pose;
    out.translation.vector += d;
    out.rotation *= r;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_numbers_and_streams_differ() {
        let (mut a, mut b) = (Rng::new(7, Stream::Force), Rng::new(7, Stream::Force));
        let mut c = Rng::new(7, Stream::Camera);
        let xs: Vec<u64> = (0..4).map(|_| a.next_u64()).collect();
        assert_eq!(xs, (0..4).map(|_| b.next_u64()).collect::<Vec<_>>());
        assert_ne!(xs, (0..4).map(|_| c.next_u64()).collect::<Vec<_>>());
    }

    #[test]
    fn normal_has_its_mean_and_spread() {
        let mut r = Rng::new(3, Stream::Uncertainty);
        let n = 100_000;
        let xs: Vec<Real> = (0..n).map(|_| r.normal(2.0)).collect();
        let mean = xs.iter().sum::<Real>() / n as Real;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / (n - 1) as Real;
        // standard errors: 2/√n = 0.006 for the mean, about 0.5 % for σ
        assert!(mean.abs() < 0.03, "{mean}");
        assert!((var.sqrt() - 2.0).abs() < 0.03, "{}", var.sqrt());
    }

    #[test]
    fn no_spread_is_exactly_no_offset() {
        let mut r = Rng::new(11, Stream::Uncertainty);
        let p = crate::math::trsf(1.0, 2.0, 3.0, 0.1, 0.2, 0.3);
        assert_eq!(offset_pose(&p, &r.offset(0.0, 0.0)), p);
    }
}
