//! A controller as the firmware runs it: the law of `SmcParams` with its state, stepped
//! once per sample. Each step does what the controller FMU does at a communication point
//! t: the torque from the inputs at t, then the state advanced over the step h.

// A build with no law at all (the baseline of docs/firmware.md's size table) uses none of it.
#![cfg_attr(no_law, allow(unused, unreachable_code))]

use crate::params::{Error, SmcParams};
use nalgebra::Vector3;
#[cfg(feature = "fuzzy-smc")]
use smc_laws::fuzzy::{self, Mamdani};
use smc_laws::laws;
#[cfg(feature = "fuzzy-smc")]
use smc_laws::laws::FuzzyGains;
use smc_laws::motor::Inertia;
use smc_laws::reference::Reference;
#[cfg(feature = "super-twisting-smc")]
use smc_laws::sampled;
use smc_laws::sampled::{Inputs, Sampler, Setup, Target};
use smc_laws::sliding::{Sliding, Surface};

/// A law with its gains and its own state. (Its size is the largest law's: the caller's
/// storage holds any of them, and there is no heap to box the fuzzy engine in.) A firmware
/// build can leave laws out (the crate's features, one per law).
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
enum Law {
    #[cfg(feature = "smc")]
    Smc(Vector3<f64>),
    #[cfg(feature = "saturation-smc")]
    Saturation(Vector3<f64>, Vector3<f64>),
    #[cfg(feature = "pd-parallel-smc")]
    PdParallel(Vector3<f64>, Vector3<f64>),
    #[cfg(feature = "fuzzy-smc")]
    Fuzzy(FuzzyGains, Mamdani),
    /// No law built in: every init is refused (SMC_ERR_LAW).
    #[cfg(no_law)]
    None,
    #[cfg(feature = "super-twisting-smc")]
    SuperTwisting {
        k1: Vector3<f64>,
        k2: Vector3<f64>,
        v: Vector3<f64>,
    },
}

impl Law {
    fn torque(&self, s: &Sliding) -> Vector3<f64> {
        match self {
            #[cfg(feature = "smc")]
            Law::Smc(k) => laws::smc(s, k),
            #[cfg(feature = "saturation-smc")]
            Law::Saturation(k, phi) => laws::saturation(s, k, phi),
            #[cfg(feature = "pd-parallel-smc")]
            Law::PdParallel(ka, kb) => laws::pd_parallel(s, ka, kb),
            #[cfg(feature = "fuzzy-smc")]
            Law::Fuzzy(g, engine) => laws::fuzzy(s, g, engine),
            #[cfg(feature = "super-twisting-smc")]
            Law::SuperTwisting { k1, v, .. } => laws::super_twisting(s, k1, v),
            #[cfg(no_law)]
            Law::None => Vector3::zeros(),
        }
    }
}

/// The outputs of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Step {
    pub tau: Vector3<f64>,
    pub s: Vector3<f64>,
    pub e: Vector3<f64>,
    pub q_ref: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct Controller {
    setup: Setup,
    law: Law,
    sampler: Sampler,
}

fn v3(x: [f64; 3]) -> Vector3<f64> {
    Vector3::from(x)
}

impl Controller {
    /// The controller of the parameters `p`, at its start state; Err if they are invalid.
    pub fn new(p: &SmcParams) -> Result<Controller, Error> {
        p.validate()?;
        let target = match p.reference {
            0 => Target::External,
            1 => Target::Step {
                target: v3(p.step_target),
                time: p.step_time,
            },
            _ => Target::Sine {
                offset: v3(p.sine_offset),
                amplitude: v3(p.sine_amplitude),
                frequency: p.sine_frequency,
            },
        };
        let setup = Setup {
            surface: if p.surface == 2 {
                Surface::Pid
            } else {
                Surface::Pd
            },
            lambda: v3(p.lambda),
            model: Inertia {
                ia: p.Ia_hat,
                ic: p.Ic_hat,
            },
            tau_max: v3(p.tau_max),
            target,
        };
        let law = match p.law {
            #[cfg(feature = "smc")]
            1 => Law::Smc(v3(p.K)),
            #[cfg(feature = "saturation-smc")]
            2 => Law::Saturation(v3(p.K), v3(p.phi)),
            #[cfg(feature = "pd-parallel-smc")]
            3 => Law::PdParallel(v3(p.Ka), v3(p.Kb)),
            #[cfg(feature = "fuzzy-smc")]
            4 => Law::Fuzzy(
                FuzzyGains {
                    ka: v3(p.Ka),
                    kf: v3(p.Kf),
                    ge: p.Ge,
                    gde: p.Gde,
                    use_equivalent: p.use_equivalent != 0,
                    resolution: p.fuzzy_resolution as usize,
                },
                fuzzy::pd_like(),
            ),
            #[cfg(feature = "super-twisting-smc")]
            5 => Law::SuperTwisting {
                k1: v3(p.k1),
                k2: v3(p.k2),
                v: Vector3::zeros(),
            },
            _ => return Err(Error::Law),
        };
        Ok(Controller {
            setup,
            law,
            sampler: Sampler::default(),
        })
    }

    /// One sample at time `t` with the inputs `x`, then the state advanced over `h`: the
    /// torque is the FMU's output at t, and the state the FMU's after fmi2DoStep(t, h).
    /// Err leaves the state as it was.
    pub fn step(&mut self, t: f64, h: f64, x: &Inputs) -> Result<Step, Error> {
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        let r = &x.reference;
        let inputs_ok = finite(&x.q) && finite(&x.dq) && finite(&r.q) && finite(&r.dq);
        if !(inputs_ok && finite(&r.ddq) && t.is_finite() && h.is_finite() && h >= 0.0) {
            return Err(Error::Input);
        }
        let mut sampler = self.sampler;
        let sample = sampler.sample(&self.setup, x, t);
        let s = sample.sliding;
        let tau = Sampler::output(&self.setup, self.law.torque(&s)).map_err(|_| Error::Torque)?;
        sampler.start(x);
        sampler
            .integrate(&self.setup, &s, h)
            .map_err(|_| Error::Overflow)?;
        #[cfg(feature = "super-twisting-smc")]
        #[allow(irrefutable_let_patterns)] // a build with super-twisting alone
        if let Law::SuperTwisting { k2, v, .. } = &mut self.law {
            *v = sampled::super_twisting_advance(v, &s, k2, h).map_err(|_| Error::Overflow)?;
        }
        self.sampler = sampler;
        Ok(Step {
            tau,
            s: s.s,
            e: s.e,
            q_ref: sample.reference.q,
        })
    }
}

/// The inputs of one step from C's arrays.
pub fn inputs(
    q: [f64; 3],
    dq: [f64; 3],
    q_ref: [f64; 3],
    dq_ref: [f64; 3],
    ddq_ref: [f64; 3],
) -> Inputs {
    Inputs {
        q: v3(q),
        dq: v3(dq),
        reference: Reference {
            q: v3(q_ref),
            dq: v3(dq_ref),
            ddq: v3(ddq_ref),
        },
    }
}
