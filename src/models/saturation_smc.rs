//! SaturationSMC: boundary-layer sliding mode control, tau = tau_eq - K sat(S / phi).

use super::controller::{Controller, Law};
use crate::control::{laws, sliding::Sliding};
use crate::model::{ModelInfo, Vars};
use crate::tables::saturation_smc as v;
use nalgebra::Vector3;

#[derive(Clone, Debug)]
pub struct Saturation;

impl Law for Saturation {
    const VRS: super::controller::Common = crate::common_vrs!(saturation_smc);
    fn info() -> &'static ModelInfo {
        &v::INFO
    }
    fn equations() -> &'static [&'static str] {
        &[
            "Law: tau = tau_eq - K sat(S / phi), sat(x) = clamp(x, -1, 1): inside the boundary layer |S| < phi the switching term is linear in S.",
        ]
    }
    fn new() -> Self {
        Saturation
    }
    fn checks(vr: usize) -> bool {
        v::PHI.contains(&vr)
    }
    fn check(vr: usize, value: f64) -> Result<(), String> {
        if Self::checks(vr) && value <= 0.0 {
            return Err("the boundary layer thickness phi must be greater than 0".into());
        }
        Ok(())
    }
    fn torque(&self, vars: &Vars, s: &Sliding) -> Vector3<f64> {
        laws::saturation(s, &vars.vec3(v::K), &vars.vec3(v::PHI))
    }
}

pub type SaturationSmc = Controller<Saturation>;
