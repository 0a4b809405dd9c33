//! The parameters of a controller as C sees them (`SmcParams`), set by the FMU's variable
//! names and checked against the FMU's ranges, both from the modelDescription XML
//! (build.rs).

/// One parameter of a law's FMU: its name (without the `[i]` of an array), how many
/// values, whether Integer or Boolean, its declared range and its start values.
pub struct Param {
    pub name: &'static str,
    pub len: usize,
    pub int: bool,
    pub min: f64,
    pub max: f64,
    pub start: [f64; 3],
}

#[allow(clippy::approx_constant)] // the start values as the XML writes them
mod generated {
    use super::Param;
    include!(concat!(env!("OUT_DIR"), "/parameters.rs"));
}
pub use generated::*;

/// A controller's parameters, named as the controller FMUs' parameters. Which ones a law
/// reads: its FMU's (`smc_params_default` sets them to the FMU's start values). Integer
/// and Boolean parameters are `int32_t`.
#[repr(C)]
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SmcParams {
    /// SMC_LAW_*: which law.
    pub law: i32,
    pub lambda: [f64; 3],
    pub Ia_hat: f64,
    pub Ic_hat: f64,
    /// 1 = PD, 2 = PID.
    pub surface: i32,
    pub tau_max: [f64; 3],
    /// 0 = external (the inputs' q_ref, dq_ref, ddq_ref), 1 = step, 2 = sine.
    pub reference: i32,
    pub step_target: [f64; 3],
    pub step_time: f64,
    pub sine_offset: [f64; 3],
    pub sine_amplitude: [f64; 3],
    pub sine_frequency: f64,
    /// SMC, SaturationSMC.
    pub K: [f64; 3],
    /// SaturationSMC.
    pub phi: [f64; 3],
    /// PDParallelSMC, FuzzySMC.
    pub Ka: [f64; 3],
    /// PDParallelSMC.
    pub Kb: [f64; 3],
    /// FuzzySMC.
    pub Kf: [f64; 3],
    pub Ge: f64,
    pub Gde: f64,
    pub use_equivalent: i32,
    pub fuzzy_resolution: i32,
    /// SuperTwistingSMC.
    pub k1: [f64; 3],
    pub k2: [f64; 3],
}

/// Where a parameter lives in `SmcParams`.
pub enum Slot<'a> {
    Real(&'a mut [f64]),
    Int(&'a mut i32),
}

impl SmcParams {
    /// The field of the parameter `name` (an FMU parameter's name without `[i]`).
    pub fn slot(&mut self, name: &str) -> Option<Slot<'_>> {
        use Slot::{Int, Real};
        Some(match name {
            "lambda" => Real(&mut self.lambda),
            "Ia_hat" => Real(core::slice::from_mut(&mut self.Ia_hat)),
            "Ic_hat" => Real(core::slice::from_mut(&mut self.Ic_hat)),
            "surface" => Int(&mut self.surface),
            "tau_max" => Real(&mut self.tau_max),
            "reference" => Int(&mut self.reference),
            "step_target" => Real(&mut self.step_target),
            "step_time" => Real(core::slice::from_mut(&mut self.step_time)),
            "sine_offset" => Real(&mut self.sine_offset),
            "sine_amplitude" => Real(&mut self.sine_amplitude),
            "sine_frequency" => Real(core::slice::from_mut(&mut self.sine_frequency)),
            "K" => Real(&mut self.K),
            "phi" => Real(&mut self.phi),
            "Ka" => Real(&mut self.Ka),
            "Kb" => Real(&mut self.Kb),
            "Kf" => Real(&mut self.Kf),
            "Ge" => Real(core::slice::from_mut(&mut self.Ge)),
            "Gde" => Real(core::slice::from_mut(&mut self.Gde)),
            "use_equivalent" => Int(&mut self.use_equivalent),
            "fuzzy_resolution" => Int(&mut self.fuzzy_resolution),
            "k1" => Real(&mut self.k1),
            "k2" => Real(&mut self.k2),
            _ => return None,
        })
    }

    /// The FMU's start values of law `law`'s parameters (the others 0).
    pub fn defaults(law: i32) -> Option<SmcParams> {
        let (table, _) = table(law)?;
        let mut p = SmcParams {
            law,
            ..SmcParams::default()
        };
        for d in table {
            match p.slot(d.name)? {
                Slot::Real(x) => x.iter_mut().zip(d.start).for_each(|(x, s)| *x = s),
                Slot::Int(x) => *x = d.start[0] as i32,
            }
        }
        Some(p)
    }

    /// Sets the value `index` (0-based) of parameter `name` of this law; Err(what is wrong).
    pub fn set(&mut self, name: &str, index: usize, value: f64) -> Result<(), Error> {
        let (table, _) = table(self.law).ok_or(Error::Law)?;
        let d = table.iter().find(|d| d.name == name).ok_or(Error::Name)?;
        if index >= d.len {
            return Err(Error::Name);
        }
        check(d, value)?;
        match self.slot(name).ok_or(Error::Name)? {
            Slot::Real(x) => *x.get_mut(index).ok_or(Error::Name)? = value,
            Slot::Int(x) => *x = value as i32,
        }
        Ok(())
    }

    /// Checks every parameter of this law against its FMU's range.
    pub fn validate(&self) -> Result<(), Error> {
        let (table, _) = table(self.law).ok_or(Error::Law)?;
        let mut copy = *self;
        for d in table {
            match copy.slot(d.name).ok_or(Error::Name)? {
                Slot::Real(x) => x.iter().try_for_each(|&v| check(d, v))?,
                Slot::Int(x) => check(d, f64::from(*x))?,
            }
        }
        // The laws' own checks beyond the declared ranges (the FMUs make the same).
        let positive = |x: &[f64]| x.iter().all(|&v| v > 0.0);
        if !positive(&[self.Ia_hat, self.Ic_hat]) || (self.law == 2 && !positive(&self.phi)) {
            return Err(Error::Value);
        }
        Ok(())
    }
}

/// `value` is a number of the parameter's kind within its declared range.
fn check(d: &Param, value: f64) -> Result<(), Error> {
    let whole = !d.int || value == (value as i32) as f64;
    if value.is_finite() && whole && value >= d.min && value <= d.max {
        Ok(())
    } else {
        Err(Error::Value)
    }
}

/// What the C API reports (the SMC_ERR_* codes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Error {
    Null,
    Uninitialized,
    Law,
    Name,
    Value,
    Input,
    Torque,
    Overflow,
}
