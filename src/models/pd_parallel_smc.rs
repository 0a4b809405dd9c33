//! PDParallelSMC: sliding mode control with a parallel linear term,
//! tau = tau_eq - Ka sgn(S) - Kb S.

use super::controller::{Controller, Law};
use crate::control::{laws, sliding::Sliding};
use crate::model::{ModelInfo, Vars};
use crate::tables::pd_parallel_smc as v;
use nalgebra::Vector3;

#[derive(Clone, Debug)]
pub struct PdParallel;

impl Law for PdParallel {
    const VRS: super::controller::Common = crate::common_vrs!(pd_parallel_smc);
    fn info() -> &'static ModelInfo {
        &v::INFO
    }
    fn equations() -> &'static [&'static str] {
        &[
            "Law: tau = tau_eq - Ka sgn(S) - Kb S: a small switching gain Ka plus a linear term on S (PD on the error for surface = 1, PID for surface = 2).",
        ]
    }
    fn new() -> Self {
        PdParallel
    }
    fn torque(&self, vars: &Vars, s: &Sliding) -> Vector3<f64> {
        laws::pd_parallel(s, &vars.vec3(v::KA), &vars.vec3(v::KB))
    }
}

pub type PdParallelSmc = Controller<PdParallel>;
