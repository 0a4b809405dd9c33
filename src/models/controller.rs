//! What the controllers share: a sampled controller around a control law. It holds
//! the reference generator's state and the PID integral, evaluates the law at each
//! communication point from the inputs there, and holds the torque over the step.

use crate::control::reference::Reference;
use crate::control::sampled::{Fault, Inputs, Sampler, Setup, Target};
use crate::control::sliding::{Sliding, Surface};
use crate::dynamics::Inertia;
use crate::fmt::Num;
use crate::model::{Model, ModelInfo, StepResult, Vars};
use nalgebra::Vector3;

/// Value references of the variables every controller has.
pub struct Common {
    pub q: [usize; 3],
    pub dq: [usize; 3],
    pub q_ref_in: [usize; 3],
    pub dq_ref_in: [usize; 3],
    pub ddq_ref_in: [usize; 3],
    pub tau: [usize; 3],
    pub q_ref: [usize; 3],
    pub e: [usize; 3],
    pub s: [usize; 3],
    pub lambda: [usize; 3],
    pub ia_hat: usize,
    pub ic_hat: usize,
    pub surface: usize,
    pub tau_max: [usize; 3],
    pub reference: usize,
    pub step_target: [usize; 3],
    pub step_time: usize,
    pub sine_offset: [usize; 3],
    pub sine_amplitude: [usize; 3],
    pub sine_frequency: usize,
}

/// The `Common` value references of a generated table module.
#[macro_export]
macro_rules! common_vrs {
    ($m:ident) => {
        $crate::models::controller::Common {
            q: $crate::tables::$m::Q,
            dq: $crate::tables::$m::DQ,
            q_ref_in: $crate::tables::$m::Q_REF_IN,
            dq_ref_in: $crate::tables::$m::DQ_REF_IN,
            ddq_ref_in: $crate::tables::$m::DDQ_REF_IN,
            tau: $crate::tables::$m::TAU,
            q_ref: $crate::tables::$m::Q_REF,
            e: $crate::tables::$m::E,
            s: $crate::tables::$m::S,
            lambda: $crate::tables::$m::LAMBDA,
            ia_hat: $crate::tables::$m::IA_HAT,
            ic_hat: $crate::tables::$m::IC_HAT,
            surface: $crate::tables::$m::SURFACE,
            tau_max: $crate::tables::$m::TAU_MAX,
            reference: $crate::tables::$m::REFERENCE,
            step_target: $crate::tables::$m::STEP_TARGET,
            step_time: $crate::tables::$m::STEP_TIME,
            sine_offset: $crate::tables::$m::SINE_OFFSET,
            sine_amplitude: $crate::tables::$m::SINE_AMPLITUDE,
            sine_frequency: $crate::tables::$m::SINE_FREQUENCY,
        }
    };
}

/// One control law: its variables and its torque from the sliding-mode quantities.
pub trait Law: Clone + Send + 'static {
    const VRS: Common;
    fn info() -> &'static ModelInfo;
    /// The law's own paragraphs of documentation (after `COMMON_EQUATIONS`).
    fn equations() -> &'static [&'static str];
    fn new() -> Self;
    /// Checks a law parameter beyond its declared range.
    fn check(_vr: usize, _value: f64) -> Result<(), String> {
        Ok(())
    }
    /// Whether `check` may refuse a value of `vr` (see `Model::checks`).
    fn checks(_vr: usize) -> bool {
        false
    }
    fn torque(&self, vars: &Vars, s: &Sliding) -> Vector3<f64>;
    /// Number of state values the law keeps between samples (super-twisting's v).
    const STATE: usize = 0;
    /// Back to the law's start state (initialization).
    fn reset(&mut self) {}
    /// Advances the law's state over a step of `h` from the sample `s`, inputs held; Err
    /// (the state unchanged) when the new state would not be finite.
    fn advance(&mut self, _vars: &Vars, _s: &Sliding, _h: f64) -> Result<(), String> {
        Ok(())
    }
    /// The law's state, `STATE` numbers.
    fn save(&self, _out: &mut Vec<f64>) {}
    /// Restores `STATE` finite numbers written by `save`.
    fn restore(&mut self, _data: &[f64]) {}
}

/// Paragraphs of documentation every controller shares.
pub const COMMON_EQUATIONS: &[&str] = &[
    "Inputs are the measured plant state q, dq (ZYZ Euler angles) and, for reference = 0, an external reference q_ref_in, dq_ref_in, ddq_ref_in. reference = 1 is a step to step_target at step_time (before it, the angle measured at the first communication point); reference = 2 is sine_offset + sine_amplitude sin(2 pi sine_frequency t) with its exact derivatives.",
    "Tracking error e = q - q_ref, de = dq - dq_ref. Sliding surface, per axis: PD (surface = 1) S = de + lambda e; PID (surface = 2) S = de + lambda e + lambda^2/4 integral(e), where each fmi2DoStep(t, h) adds e(t) h to the integral.",
    "Equivalent term from the controller's own model (Ia_hat, Ic_hat): tau_eq = H^(q) (ddq_ref - lambda de - [PID: lambda^2/4 e]) + B^(q) v1 + C^(q) v2, the plant's H, B, C.",
    "The controller is sampled: after fmi2SetReal of the inputs at time t, tau is the law evaluated at t, and it is held until the next communication point. sgn(0) = 0. Finally tau is clamped to +-tau_max on each axis where tau_max > 0.",
];

#[derive(Clone, Debug)]
pub struct Controller<L: Law> {
    law: L,
    /// The integral of e, the step reference's hold and whether a step was taken.
    sampler: Sampler,
}

impl<L: Law> Controller<L> {
    /// The law crate's setup from the variables.
    fn setup(vars: &Vars) -> Setup {
        let v = &L::VRS;
        let target = match vars.int(v.reference) {
            0 => Target::External,
            1 => Target::Step {
                target: vars.vec3(v.step_target),
                time: vars.get(v.step_time),
            },
            _ => Target::Sine {
                offset: vars.vec3(v.sine_offset),
                amplitude: vars.vec3(v.sine_amplitude),
                frequency: vars.get(v.sine_frequency),
            },
        };
        Setup {
            surface: if vars.int(v.surface) == 2 {
                Surface::Pid
            } else {
                Surface::Pd
            },
            lambda: vars.vec3(v.lambda),
            model: Inertia {
                ia: vars.get(v.ia_hat),
                ic: vars.get(v.ic_hat),
            },
            tau_max: vars.vec3(v.tau_max),
            target,
        }
    }

    fn inputs(vars: &Vars) -> Inputs {
        let v = &L::VRS;
        Inputs {
            q: vars.vec3(v.q),
            dq: vars.vec3(v.dq),
            reference: Reference {
                q: vars.vec3(v.q_ref_in),
                dq: vars.vec3(v.dq_ref_in),
                ddq: vars.vec3(v.ddq_ref_in),
            },
        }
    }
}

impl<L: Law> Model for Controller<L> {
    fn info() -> &'static ModelInfo {
        L::info()
    }

    fn new() -> Self {
        Controller {
            law: L::new(),
            sampler: Sampler::default(),
        }
    }

    fn equations() -> Vec<&'static str> {
        COMMON_EQUATIONS
            .iter()
            .chain(L::equations())
            .copied()
            .collect()
    }

    fn check(&self, vr: usize, value: f64) -> Result<(), String> {
        if (vr == L::VRS.ia_hat || vr == L::VRS.ic_hat) && value <= 0.0 {
            return Err("the controller's model inertia must be greater than 0".into());
        }
        L::check(vr, value)
    }

    fn checks(vr: usize) -> bool {
        vr == L::VRS.ia_hat || vr == L::VRS.ic_hat || L::checks(vr)
    }

    fn initialize(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        self.law.reset();
        self.sampler = Sampler::default();
        self.update_outputs(vars, time)
    }

    fn update_outputs(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        let setup = Self::setup(vars);
        let sample = self.sampler.sample(&setup, &Self::inputs(vars), time);
        let (r, s) = (sample.reference, sample.sliding);
        let tau = Sampler::output(&setup, self.law.torque(vars, &s))
            .map_err(|tau| format!("the torque is not finite ({tau:?})"))?;
        let v = &L::VRS;
        vars.set_vec3(v.tau, &tau);
        vars.set_vec3(v.q_ref, &r.q);
        vars.set_vec3(v.e, &s.e);
        vars.set_vec3(v.s, &s.s);
        Ok(())
    }

    fn step(&mut self, vars: &mut Vars, time: f64, h: f64) -> StepResult {
        let x = Self::inputs(vars);
        self.sampler.start(&x);
        let setup = Self::setup(vars);
        if setup.surface != Surface::Pid && L::STATE == 0 {
            return StepResult::Done; // nothing integrates
        }
        // The sampled e(t) and S(t), held over the step.
        let s = self.sampler.sample(&setup, &x, time).sliding;
        if let Err(why) = self.law.advance(vars, &s, h) {
            return StepResult::Failed(format!("at t = {}: {why}", Num(time)));
        }
        match self.sampler.integrate(&setup, &s, h) {
            Err(Fault::Integral) => StepResult::Failed(format!(
                "the integral of the error overflows at t = {time} (e = {:?}): the reference or the measured angles are out of any physical range",
                s.e.as_slice()
            )),
            _ => StepResult::Done,
        }
    }

    fn save(&self, out: &mut Vec<f64>) {
        let p = &self.sampler;
        out.extend(p.integral.iter().chain(p.hold.iter()));
        out.push(p.started as u8 as f64);
        self.law.save(out);
    }

    fn restore(&mut self, data: &[f64]) -> Result<(), String> {
        if data.len() != 7 + L::STATE {
            return Err(format!(
                "expected {} controller state values (integral, hold, started{}), got {}",
                7 + L::STATE,
                if L::STATE > 0 {
                    ", the law's state"
                } else {
                    ""
                },
                data.len()
            ));
        }
        if let Some(i) = data.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "controller state value {i} is {}, not a finite number",
                data[i]
            ));
        }
        if !(data[6] == 0.0 || data[6] == 1.0) {
            return Err(format!("the started flag is {}, not 0 or 1", data[6]));
        }
        self.sampler = Sampler {
            integral: Vector3::from_column_slice(&data[0..3]),
            hold: Vector3::from_column_slice(&data[3..6]),
            started: data[6] == 1.0,
        };
        self.law.restore(&data[7..]);
        Ok(())
    }
}
