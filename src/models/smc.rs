//! SMC: conventional sliding mode control, tau = tau_eq - K sgn(S).

use super::controller::{Controller, Law};
use crate::control::{laws, sliding::Sliding};
use crate::model::{ModelInfo, Vars};
use crate::tables::smc as v;
use nalgebra::Vector3;

#[derive(Clone, Debug)]
pub struct Sign;

impl Law for Sign {
    const VRS: super::controller::Common = crate::common_vrs!(smc);
    fn info() -> &'static ModelInfo {
        &v::INFO
    }
    fn equations() -> &'static [&'static str] {
        &["Law: tau = tau_eq - K sgn(S). The discontinuous switching term chatters when sampled."]
    }
    fn new() -> Self {
        Sign
    }
    fn torque(&self, vars: &Vars, s: &Sliding) -> Vector3<f64> {
        laws::smc(s, &vars.vec3(v::K))
    }
}

pub type Smc = Controller<Sign>;
