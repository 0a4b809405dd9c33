//! The plant's external disturbance (docs/spec.md, the plant): either the paper's piecewise
//! constant Gaussian noise (held), or a band-limited multisine (smooth, analytic in time),
//! both reproducible from a seed with splitmix64 and independent of the communication step.

use crate::math::Portable;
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
    (-2.0 * (1.0 - u1).ln_p()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos_p()
}

/// The largest t / T at which hold boundaries are still resolved: below 2^40 the spacing
/// of doubles is under 2.5e-4 T, so every hold interval has a length and boundaries
/// computed as k T are in order.
pub const MAX_INTERVALS: f64 = (1u64 << 40) as f64;

/// Sines per axis of the band-limited disturbance.
pub const COMPONENTS: usize = 8;

/// The lowest frequency of a component, as a fraction of the bandwidth: the components'
/// frequencies are drawn uniformly in [LOWEST, 1) times the bandwidth.
pub const LOWEST: f64 = 0.1;

/// Added to the seed for the multisine's draws, so that its stream is not the held
/// disturbance's.
const BAND_STREAM: u64 = 0x5DEE_CE66_D1CE_4E5B;

/// Which disturbance the plant applies (parameter `disturbance_kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// 0: piecewise constant on hold intervals (the paper's).
    Held,
    /// 1: a sum of sines below the bandwidth.
    BandLimited,
}

impl Kind {
    pub fn from_int(k: i32) -> Kind {
        if k == 1 {
            Kind::BandLimited
        } else {
            Kind::Held
        }
    }
}

/// The disturbance process of one plant instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance {
    pub std: f64,
    pub hold: f64,
    pub seed: u64,
    pub kind: Kind,
    /// Upper frequency limit of the band-limited kind [Hz].
    pub bandwidth: f64,
}

impl Disturbance {
    pub fn is_off(&self) -> bool {
        self.std == 0.0
    }

    /// Whether the disturbance is on and piecewise constant (hold boundaries matter).
    pub fn is_held(&self) -> bool {
        !self.is_off() && self.kind == Kind::Held
    }

    /// The band-limited disturbance, when that is the one on.
    pub fn wave(&self) -> Option<Multisine> {
        (!self.is_off() && self.kind == Kind::BandLimited).then(|| Multisine::new(self))
    }

    /// The torque at time `t` (for the held kind, of the interval containing `t`).
    pub fn at(&self, t: f64) -> Vector3<f64> {
        match self.wave() {
            Some(w) => w.at(t),
            None => self.value(self.interval(t)),
        }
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
        (self.is_held() && (x.is_nan() || x >= MAX_INTERVALS)).then(|| {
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

/// tau_dist[i](t) = std sqrt(2 / M) sum_j sin(w_ij t + p_ij), M = COMPONENTS: each axis'
/// RMS is `std` (the components' frequencies differ), and it has no power at or above the
/// bandwidth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Multisine {
    amplitude: f64,
    /// Angular frequencies [rad/s] and phases, per axis and component.
    w: [[f64; COMPONENTS]; 3],
    phase: [[f64; COMPONENTS]; 3],
}

impl Multisine {
    fn new(d: &Disturbance) -> Multisine {
        let seed = d.seed.wrapping_add(BAND_STREAM);
        let mut w = [[0.0; COMPONENTS]; 3];
        let mut phase = [[0.0; COMPONENTS]; 3];
        for axis in 0..3 {
            for j in 0..COMPONENTS {
                let m = 2 * (axis * COMPONENTS + j) as u64;
                let f = d.bandwidth * (LOWEST + (1.0 - LOWEST) * uniform(seed, m));
                w[axis][j] = 2.0 * std::f64::consts::PI * f;
                phase[axis][j] = 2.0 * std::f64::consts::PI * uniform(seed, m + 1);
            }
        }
        Multisine {
            amplitude: d.std * (2.0 / COMPONENTS as f64).sqrt(),
            w,
            phase,
        }
    }

    pub fn at(&self, t: f64) -> Vector3<f64> {
        Vector3::from_fn(|axis, _| {
            let sum: f64 = (0..COMPONENTS)
                .map(|j| (self.w[axis][j] * t + self.phase[axis][j]).sin_p())
                .sum();
            self.amplitude * sum
        })
    }

    /// The components at `t`, advanced by `dt` per `Phasors::advance`: one sin_cos per
    /// component per communication step instead of one per substep.
    pub fn phasors(&self, t: f64, dt: f64) -> Phasors {
        let mut p = Phasors {
            amplitude: self.amplitude,
            now: [[(0.0, 0.0); COMPONENTS]; 3],
            turn: [[(0.0, 0.0); COMPONENTS]; 3],
        };
        for axis in 0..3 {
            for j in 0..COMPONENTS {
                p.now[axis][j] = (self.w[axis][j] * t + self.phase[axis][j]).sin_cos_p();
                p.turn[axis][j] = (self.w[axis][j] * dt).sin_cos_p();
            }
        }
        p
    }
}

/// The multisine's components as (sin, cos) pairs at a time that `advance` moves on.
#[derive(Clone, Copy, Debug)]
pub struct Phasors {
    amplitude: f64,
    now: [[(f64, f64); COMPONENTS]; 3],
    turn: [[(f64, f64); COMPONENTS]; 3],
}

impl Phasors {
    pub fn value(&self) -> Vector3<f64> {
        Vector3::from_fn(|axis, _| {
            self.amplitude * self.now[axis].iter().map(|&(s, _)| s).sum::<f64>()
        })
    }

    /// To the next time: sin(x + d) = s cd + c sd, cos(x + d) = c cd - s sd.
    pub fn advance(&mut self) {
        for (now, turn) in self.now.iter_mut().zip(&self.turn) {
            for ((s, c), &(sd, cd)) in now.iter_mut().zip(turn) {
                (*s, *c) = (*s * cd + *c * sd, *c * cd - *s * sd);
            }
        }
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
            kind: Kind::Held,
            bandwidth: 2.0,
        };
        assert_eq!(d.interval(0.0), 0);
        assert_eq!(d.interval(0.3), 30);
        assert_eq!(d.interval(0.1 + 0.2), 30);
        assert_eq!(d.interval(0.30999), 30);
        assert_eq!(d.interval(0.009999), 0);
        assert_eq!(d.value(3), d.value(3));
        assert_ne!(d.value(3), d.value(4));
    }

    fn band(bandwidth: f64) -> Disturbance {
        Disturbance {
            std: 0.3,
            hold: 0.01,
            seed: 2016,
            kind: Kind::BandLimited,
            bandwidth,
        }
    }

    #[test]
    fn the_multisine_has_the_std_and_no_component_at_or_above_the_bandwidth() {
        let d = band(2.0);
        let w = d.wave().unwrap();
        let top = w.w.iter().flatten().fold(0.0f64, |a, &x| a.max(x));
        let low = w.w.iter().flatten().fold(f64::MAX, |a, &x| a.min(x));
        assert!(top < 2.0 * std::f64::consts::PI * 2.0 && low >= 0.2 * std::f64::consts::PI * 2.0);
        // RMS over a long record is std (the sines are of different frequencies).
        let n = 200_000;
        let sq: Vector3<f64> = (0..n)
            .map(|k| w.at(k as f64 * 5e-3).map(|x| x * x))
            .sum::<Vector3<f64>>()
            / n as f64;
        for x in sq.iter() {
            assert!((x.sqrt() - 0.3).abs() < 0.03, "rms {}", x.sqrt());
        }
        assert_eq!(d.at(1.234), w.at(1.234));
        assert!(
            !band(2.0).is_held()
                && Disturbance {
                    kind: Kind::Held,
                    ..d
                }
                .is_held()
        );
    }

    #[test]
    fn phasors_follow_the_closed_form() {
        let w = band(5.0).wave().unwrap();
        let mut p = w.phasors(0.37, 1e-4);
        for k in 0..1000 {
            let exact = w.at(0.37 + k as f64 * 1e-4);
            assert!((p.value() - exact).norm() < 1e-12, "substep {k}");
            p.advance();
        }
    }
}
