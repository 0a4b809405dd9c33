//! The sensor: at each sample n (a communication point) it reads the rotor's q and dq and
//! reports them quantized, noisy and `delay` samples late. Noise is a function of (seed, n,
//! channel), so a sample read twice or replayed from a saved state is the same number.

use crate::disturbance::normal;
use crate::math::Portable;
use std::collections::VecDeque;

/// Added to the seed for the rate noise's stream, so that it is not the angle noise's.
const RATE_STREAM: u64 = 0x3C6E_F372_FE94_F82B;

/// How the sensor reports dq.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Velocity {
    /// 0: the rotor's dq plus its own white noise (a tachometer or gyro).
    Measured,
    /// 1: the backward difference of the reported angle, through a first-order low-pass.
    Estimated,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Counts per revolution of the encoder; 0 = no quantization.
    pub counts: u32,
    pub noise_q: f64,
    pub noise_dq: f64,
    pub seed: u64,
    pub velocity: Velocity,
    /// Time constant of the velocity estimate's low-pass [s]; 0 = the raw difference.
    pub filter: f64,
}

/// The encoder's quantization: the nearest multiple of 2 pi / counts.
pub fn quantize(x: f64, counts: u32) -> f64 {
    if counts == 0 {
        return x;
    }
    let step = std::f64::consts::TAU / counts as f64;
    (x / step).round() * step
}

/// One sample: the six reported values (q then dq).
pub type Sample = [f64; 6];

/// What the sensor remembers between samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// Samples taken so far (the next one is number n).
    pub n: u64,
    /// The last reported angle and its time, for the difference.
    pub last_q: [f64; 3],
    pub last_t: f64,
    /// The velocity estimate's low-pass state.
    pub filtered: [f64; 3],
    /// The first sample, reported until `delay` samples exist.
    pub first: Sample,
    /// The last `delay` samples, oldest first.
    pub line: VecDeque<Sample>,
}

impl Sensor {
    pub fn new() -> Sensor {
        Sensor {
            n: 0,
            last_q: [0.0; 3],
            last_t: 0.0,
            filtered: [0.0; 3],
            first: [0.0; 6],
            line: VecDeque::new(),
        }
    }

    /// Sample n of the rotor's (q, dq) at time t, as the sensor measures it now.
    pub fn measure(&self, p: &Params, q: [f64; 3], dq: [f64; 3], t: f64) -> (Sample, [f64; 3]) {
        let mut out = [0.0; 6];
        let mut filtered = self.filtered;
        for i in 0..3 {
            let noise = p.noise_q * normal(p.seed, self.n, i as u64);
            out[i] = quantize(q[i], p.counts) + noise;
            out[i + 3] = match p.velocity {
                Velocity::Measured => {
                    dq[i] + p.noise_dq * normal(p.seed.wrapping_add(RATE_STREAM), self.n, i as u64)
                }
                Velocity::Estimated if self.n == 0 => 0.0,
                Velocity::Estimated => {
                    let raw = (out[i] - self.last_q[i]) / (t - self.last_t);
                    let a = if p.filter > 0.0 {
                        1.0 - (-(t - self.last_t) / p.filter).exp_p()
                    } else {
                        1.0
                    };
                    filtered[i] += a * (raw - filtered[i]);
                    filtered[i]
                }
            };
        }
        (out, filtered)
    }

    /// What the sensor reports at sample n, given that sample's measurement.
    pub fn report(&self, delay: usize, now: Sample) -> Sample {
        if delay == 0 || self.n == 0 {
            now
        } else if self.line.len() == delay {
            self.line[0]
        } else {
            self.first
        }
    }

    /// Ends sample n (taken at t): it joins the delay line and the estimator's memory.
    pub fn commit(&mut self, delay: usize, sample: Sample, filtered: [f64; 3], t: f64) {
        if self.n == 0 {
            self.first = sample;
        }
        if delay > 0 {
            if self.line.len() == delay {
                self.line.pop_front();
            }
            self.line.push_back(sample);
        }
        self.last_q.copy_from_slice(&sample[..3]);
        self.last_t = t;
        self.filtered = filtered;
        self.n += 1;
    }
}

impl Default for Sensor {
    fn default() -> Self {
        Sensor::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> Params {
        Params {
            counts: 0,
            noise_q: 0.0,
            noise_dq: 0.0,
            seed: 1,
            velocity: Velocity::Measured,
            filter: 0.0,
        }
    }

    #[test]
    fn quantization_rounds_to_the_nearest_count() {
        let step = std::f64::consts::TAU / 4096.0;
        assert_eq!(quantize(0.4 * step, 4096), 0.0);
        assert_eq!(quantize(-2.6 * step, 4096), -3.0 * step);
        assert_eq!(quantize(0.123, 0), 0.123);
    }

    #[test]
    fn an_ideal_sensor_reports_its_input() {
        let s = Sensor::new();
        let (m, _) = s.measure(&params(), [0.1, 0.2, 0.3], [1.0, 2.0, 3.0], 0.0);
        assert_eq!(m, [0.1, 0.2, 0.3, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn a_delay_of_two_reports_the_sample_two_back() {
        let mut s = Sensor::new();
        let mut seen = vec![];
        for k in 0..5 {
            let x = k as f64;
            let (m, f) = s.measure(&params(), [x; 3], [x; 3], x * 1e-3);
            seen.push(s.report(2, m)[0]);
            s.commit(2, m, f, x * 1e-3);
        }
        assert_eq!(seen, [0.0, 0.0, 0.0, 1.0, 2.0]);
    }

    #[test]
    fn the_estimate_of_a_ramp_is_its_slope() {
        let p = Params {
            velocity: Velocity::Estimated,
            ..params()
        };
        let mut s = Sensor::new();
        let mut last = [0.0; 6];
        for k in 0..4 {
            let t = k as f64 * 1e-3;
            let (m, f) = s.measure(&p, [2.0 * t; 3], [0.0; 3], t);
            last = m;
            s.commit(0, m, f, t);
        }
        assert!((last[3] - 2.0).abs() < 1e-12);
    }
}
