//! SuperTwistingSMC: the super-twisting algorithm (a second-order sliding mode),
//! tau = tau_eq - k1 |S|^(1/2) sgn(S) + v, dv/dt = -k2 sgn(S), per axis.

use super::controller::{Controller, Law};
use crate::control::{laws, sampled, sliding::Sliding};
use crate::fmt::{Num, Nums};
use crate::model::{ModelInfo, Vars};
use crate::tables::super_twisting_smc as v;
use nalgebra::Vector3;

#[derive(Clone, Debug)]
pub struct SuperTwisting {
    /// The integral term v [N.m], held over a step and advanced at each sample.
    v: Vector3<f64>,
}

impl Law for SuperTwisting {
    const VRS: super::controller::Common = crate::common_vrs!(super_twisting_smc);
    const STATE: usize = 3;
    fn info() -> &'static ModelInfo {
        &v::INFO
    }
    fn equations() -> &'static [&'static str] {
        &[
            "Law: tau = tau_eq - k1 |S|^(1/2) sgn(S) + v, per axis. The switching acts on dv/dt = -k2 sgn(S): the torque is continuous in S, the discontinuity is hidden in its derivative.",
            "Sampled: v starts at 0 at initialization, and each fmi2DoStep(t, h) adds -k2 sgn(S(t)) h (forward Euler at the controller's sample, which is how a digital super-twisting controller runs). v is part of the FMU state.",
            "Default gains (docs/spec.md section 3): Levant's choice k2 = 1.1 L, k1 = 1.5 L^(1/2) for a bound L on the derivative of the perturbation of dS/dt, in torque units with the largest model inertia.",
        ]
    }
    fn new() -> Self {
        SuperTwisting {
            v: Vector3::zeros(),
        }
    }
    fn torque(&self, vars: &Vars, s: &Sliding) -> Vector3<f64> {
        laws::super_twisting(s, &vars.vec3(v::K1), &self.v)
    }
    fn reset(&mut self) {
        self.v = Vector3::zeros();
    }
    fn advance(&mut self, vars: &Vars, s: &Sliding, h: f64) -> Result<(), String> {
        let k2 = vars.vec3(v::K2);
        self.v = sampled::super_twisting_advance(&self.v, s, &k2, h).map_err(|_| {
            format!(
                "the integral term v overflows (k2 = {} over a step of {} s): k2 h is out of any physical range",
                Nums(k2.as_slice()),
                Num(h)
            )
        })?;
        Ok(())
    }
    fn save(&self, out: &mut Vec<f64>) {
        out.extend(self.v.iter());
    }
    fn restore(&mut self, data: &[f64]) {
        self.v = Vector3::from_column_slice(data);
    }
}

pub type SuperTwistingSmc = Controller<SuperTwisting>;
