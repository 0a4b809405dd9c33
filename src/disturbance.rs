//! The plant's external disturbance (SPEC section 2): piecewise constant Gaussian noise,
//! reproducible from a seed with splitmix64 and independent of the communication step.

use nalgebra::Vector3;

const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// Output number `m` (m = 0, 1, ...) of splitmix64 seeded with `seed`.
pub fn splitmix64(seed: u64, m: u64) -> u64 {
    let mut z = seed.wrapping_add(m.wrapping_add(1).wrapping_mul(GOLDEN_GAMMA));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// u(m) in [0, 1): the top 53 bits of output m.
pub fn uniform(seed: u64, m: u64) -> f64 {
    (splitmix64(seed, m) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Standard normal n(k, axis) by Box-Muller, axis 0..3, from outputs 2j and 2j+1, j = 3k + axis.
/// The indices are taken modulo 2^64, as splitmix64's own arithmetic is.
pub fn normal(seed: u64, k: u64, axis: u64) -> f64 {
    let j = k.wrapping_mul(3).wrapping_add(axis);
    let u1 = uniform(seed, j.wrapping_mul(2));
    let u2 = uniform(seed, j.wrapping_mul(2).wrapping_add(1));
    (-2.0 * (1.0 - u1).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The largest t / T at which hold boundaries are still resolved: below 2^40 the spacing
/// of doubles is under 2.5e-4 T, so every hold interval has a length and boundaries
/// computed as k T are in order.
pub const MAX_INTERVALS: f64 = (1u64 << 40) as f64;

/// The disturbance process of one plant instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance {
    pub std: f64,
    pub hold: f64,
    pub seed: u64,
}

impl Disturbance {
    pub fn is_off(&self) -> bool {
        self.std == 0.0
    }

    /// Index k of the hold interval [kT, (k+1)T) that contains `t`. Times within a relative
    /// 1e-9 of a boundary (at most 1e-3 T) count as on it, so that t = 0.3 reached as
    /// 0.1 + 0.2 is in k = 30.
    pub fn interval(&self, t: f64) -> u64 {
        let x = t / self.hold;
        let k = x.round();
        if (x - k).abs() <= (1e-9 * k.max(1.0)).min(1e-3) {
            k.max(0.0) as u64
        } else {
            x.floor().max(0.0) as u64
        }
    }

    /// Why hold intervals cannot be told apart up to time `t`, if they cannot.
    pub fn unresolved(&self, t: f64) -> Option<String> {
        let x = t.abs() / self.hold;
        (!self.is_off() && (x.is_nan() || x >= MAX_INTERVALS)).then(|| {
            format!(
                "t / disturbance_hold = {t} / {} = {x:e} exceeds 2^40 = {MAX_INTERVALS:e}: the hold boundaries are no longer resolved in double precision (use a longer disturbance_hold, an earlier start time, or disturbance_std = 0)",
                self.hold
            )
        })
    }

    /// Start time of hold interval k.
    pub fn boundary(&self, k: u64) -> f64 {
        k as f64 * self.hold
    }

    /// The torque applied during hold interval k.
    pub fn value(&self, k: u64) -> Vector3<f64> {
        if self.is_off() {
            return Vector3::zeros();
        }
        Vector3::new(
            self.std * normal(self.seed, k, 0),
            self.std * normal(self.seed, k, 1),
            self.std * normal(self.seed, k, 2),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_published_sequence_for_seed_zero() {
        // The first outputs of splitmix64 seeded with 0, as published with the algorithm.
        assert_eq!(splitmix64(0, 0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(0, 1), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(splitmix64(0, 2), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn uniform_is_in_unit_interval_and_normal_has_unit_variance() {
        let n = 30000u64;
        let (mut sum, mut sq) = (0.0, 0.0);
        for k in 0..n / 3 {
            for a in 0..3 {
                let x = normal(2016, k, a);
                sum += x;
                sq += x * x;
            }
        }
        let mean = sum / n as f64;
        let var = sq / n as f64 - mean * mean;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
        assert!((0..1000).all(|m| (0.0..1.0).contains(&uniform(7, m))));
    }

    #[test]
    fn intervals_snap_to_boundaries() {
        let d = Disturbance {
            std: 0.3,
            hold: 0.01,
            seed: 1,
        };
        assert_eq!(d.interval(0.0), 0);
        assert_eq!(d.interval(0.3), 30);
        assert_eq!(d.interval(0.1 + 0.2), 30);
        assert_eq!(d.interval(0.30999), 30);
        assert_eq!(d.interval(0.009999), 0);
        assert_eq!(d.value(3), d.value(3));
        assert_ne!(d.value(3), d.value(4));
    }
}
