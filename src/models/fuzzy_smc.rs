//! FuzzySMC: sliding mode control with a PD-like Mamdani fuzzy term,
//! tau = [use_equivalent] tau_eq - Ka sgn(S) + Kf F(Ge e, Gde de).

use super::controller::{Controller, Law};
use crate::control::laws::{self, FuzzyGains};
use crate::control::sliding::Sliding;
use crate::fuzzy::{self, Mamdani};
use crate::model::{ModelInfo, Vars};
use crate::tables::fuzzy_smc as v;
use nalgebra::Vector3;

#[derive(Clone, Debug)]
pub struct Fuzzy {
    engine: Mamdani,
}

impl Law for Fuzzy {
    const VRS: super::controller::Common = crate::common_vrs!(fuzzy_smc);
    fn info() -> &'static ModelInfo {
        &v::INFO
    }
    fn equations() -> &'static [&'static str] {
        &[
            "Law: tau = [use_equivalent] tau_eq - Ka sgn(S) + Kf F(Ge e, Gde de), per axis.",
            "F is a PD-like Mamdani system: e in [-0.1, 0.1] with 7 triangles NB..PB centred at -0.1 + k/30 (half-width 1/30); de in [-1, 1] with N (-2, -1, -0.2), Z (-0.8, 0, 0.8), P (0.2, 1, 2); output in [-1.5, 1.5] with 7 triangles centred at -1.5 + 0.5 k (half-width 0.5). Inputs are clipped to their universes; AND = min, implication = min, aggregation = max; centroid over fuzzy_resolution evenly spaced points (101 by default); F = 0 if no rule fires.",
            "Rules (output by de row, e column PB PM PS Z NS NM NB): P: NB NB NB NB NM NS Z; Z: NB NM NS Z PS PM PB; N: Z PS PM PB PB PB PB. F is odd: F(-e, -de) = -F(e, de), and F(0, 0) = 0.",
            "Without use_equivalent (the default, as in the paper) the law is model-free.",
        ]
    }
    fn new() -> Self {
        Fuzzy {
            engine: fuzzy::pd_like(),
        }
    }
    fn torque(&self, vars: &Vars, s: &Sliding) -> Vector3<f64> {
        let g = FuzzyGains {
            ka: vars.vec3(v::KA),
            kf: vars.vec3(v::KF),
            ge: vars.get(v::GE),
            gde: vars.get(v::GDE),
            use_equivalent: vars.bool(v::USE_EQUIVALENT),
            resolution: vars.int(v::FUZZY_RESOLUTION) as usize,
        };
        laws::fuzzy(s, &g, &self.engine)
    }
}

pub type FuzzySmc = Controller<Fuzzy>;
