//! The sampled controller around a law (docs/spec.md section 3), as the controller FMUs run
//! it: at each sample the law is evaluated from the inputs there and its torque held until
//! the next; between samples the PID surface's integral of e and the law's own state (the
//! super-twisting integral term v) advance by forward Euler over the step h.

use crate::laws;
use crate::motor::Inertia;
use crate::reference::{Generator, Reference};
use crate::sliding::{self, Sliding, Surface};
use nalgebra::Vector3;

/// The reference a controller follows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// From the inputs at each sample.
    External,
    /// `target` from `time` on; before it, q at the first sample.
    Step { target: Vector3<f64>, time: f64 },
    /// offset + amplitude sin(2 pi frequency t).
    Sine {
        offset: Vector3<f64>,
        amplitude: Vector3<f64>,
        frequency: f64,
    },
}

/// What every law shares: its surface, the controller's model and the torque limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup {
    pub surface: Surface,
    pub lambda: Vector3<f64>,
    pub model: Inertia,
    /// Per axis; 0 = unlimited.
    pub tau_max: Vector3<f64>,
    pub target: Target,
}

/// The measurements at one sample, and the reference when `Target::External`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    pub q: Vector3<f64>,
    pub dq: Vector3<f64>,
    pub reference: Reference,
}

/// Why a sample or a step failed; the controller's state is then unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// The integral of e would overflow.
    Integral,
    /// The law's own state (super-twisting's v) would overflow.
    LawState,
}

/// The state a sampled controller keeps between samples, apart from the law's own.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sampler {
    /// The integral of e (PID surface).
    pub integral: Vector3<f64>,
    /// The step reference's value before its time: q at the first sample.
    pub hold: Vector3<f64>,
    /// A step has been taken: `hold` is frozen.
    pub started: bool,
}

/// One sample's results.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub reference: Reference,
    pub sliding: Sliding,
}

impl Sampler {
    /// The reference generator at this sample.
    fn generator(&self, setup: &Setup, x: &Inputs) -> Generator {
        match setup.target {
            Target::External => Generator::External(x.reference),
            Target::Step { target, time } => Generator::Step {
                target,
                time,
                hold: self.hold,
            },
            Target::Sine {
                offset,
                amplitude,
                frequency,
            } => Generator::Sine {
                offset,
                amplitude,
                frequency,
            },
        }
    }

    /// Reference, error, surface and equivalent term at time `t`; before the first step
    /// the step reference's hold follows q.
    pub fn sample(&mut self, setup: &Setup, x: &Inputs, t: f64) -> Sample {
        if !self.started {
            self.hold = x.q;
        }
        let reference = self.generator(setup, x).at(t);
        let sliding = sliding::evaluate(
            setup.surface,
            &setup.lambda,
            setup.model,
            &x.q,
            &x.dq,
            &reference,
            &self.integral,
        );
        Sample { reference, sliding }
    }

    /// The law's torque `tau`, limited; Err(the limited torque) if it is not finite.
    pub fn output(setup: &Setup, tau: Vector3<f64>) -> Result<Vector3<f64>, Vector3<f64>> {
        let tau = laws::limit(tau, &setup.tau_max);
        if tau.iter().all(|x| x.is_finite()) {
            Ok(tau)
        } else {
            Err(tau)
        }
    }

    /// Freezes the hold at the first step.
    pub fn start(&mut self, x: &Inputs) {
        if !self.started {
            self.hold = x.q;
            self.started = true;
        }
    }

    /// Advances the integral of e over the step `h` from the sample `s` (PID surface only).
    pub fn integrate(&mut self, setup: &Setup, s: &Sliding, h: f64) -> Result<(), Fault> {
        if setup.surface != Surface::Pid {
            return Ok(());
        }
        let integral = self.integral + s.e * h;
        if !integral.iter().all(|x| x.is_finite()) {
            return Err(Fault::Integral);
        }
        self.integral = integral;
        Ok(())
    }
}

/// The super-twisting integral term after a step `h` from the sample `s`: v - k2 sgn(S) h;
/// Err (v kept) if it would not be finite.
pub fn super_twisting_advance(
    v: &Vector3<f64>,
    s: &Sliding,
    k2: &Vector3<f64>,
    h: f64,
) -> Result<Vector3<f64>, Fault> {
    let next = v + laws::super_twisting_rate(s, k2) * h;
    if next.iter().all(|x| x.is_finite()) {
        Ok(next)
    } else {
        Err(Fault::LawState)
    }
}
