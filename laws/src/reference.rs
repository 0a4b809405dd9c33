//! Reference trajectories: external (from inputs), step, and sine.

use crate::math::Portable;
use core::f64::consts::PI;
use nalgebra::Vector3;

/// Angle, rate and acceleration of the reference at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    pub q: Vector3<f64>,
    pub dq: Vector3<f64>,
    pub ddq: Vector3<f64>,
}

/// The reference generator of a controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Generator {
    /// Given from outside (inputs `q_ref_in`, `dq_ref_in`, `ddq_ref_in`).
    External(Reference),
    /// `target` from `time` on; before it `hold`, the angle measured at the first
    /// communication point. Rates zero.
    Step {
        target: Vector3<f64>,
        time: f64,
        hold: Vector3<f64>,
    },
    /// offset + amplitude sin(2 pi f t) with its exact derivatives.
    Sine {
        offset: Vector3<f64>,
        amplitude: Vector3<f64>,
        frequency: f64,
    },
}

impl Generator {
    pub fn at(&self, t: f64) -> Reference {
        match *self {
            Generator::External(r) => r,
            Generator::Step { target, time, hold } => Reference {
                q: if t >= time { target } else { hold },
                dq: Vector3::zeros(),
                ddq: Vector3::zeros(),
            },
            Generator::Sine {
                offset,
                amplitude,
                frequency,
            } => {
                let w = 2.0 * PI * frequency;
                let (s, c) = (w * t).sin_cos_p();
                Reference {
                    q: offset + amplitude * s,
                    dq: amplitude * (w * c),
                    ddq: amplitude * (-w * w * s),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_holds_the_first_measurement_until_the_step_time() {
        let g = Generator::Step {
            target: Vector3::repeat(1.0),
            time: 0.5,
            hold: Vector3::new(0.1, 0.2, 0.3),
        };
        assert_eq!(g.at(0.49).q, Vector3::new(0.1, 0.2, 0.3));
        assert_eq!(g.at(0.5).q, Vector3::repeat(1.0));
        assert_eq!(g.at(0.7).dq, Vector3::zeros());
    }

    #[test]
    fn sine_derivatives_are_exact() {
        let g = Generator::Sine {
            offset: Vector3::new(0.0, 0.7, 0.0),
            amplitude: Vector3::repeat(0.5),
            frequency: 0.8,
        };
        let (t, h) = (0.37, 1e-6);
        let fd = (g.at(t + h).q - g.at(t - h).q) / (2.0 * h);
        let fdd = (g.at(t + h).dq - g.at(t - h).dq) / (2.0 * h);
        assert!((fd - g.at(t).dq).norm() < 1e-8);
        assert!((fdd - g.at(t).ddq).norm() < 1e-7);
    }
}
