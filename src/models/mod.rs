//! The registry of models this library provides. Adding a model: its XML in
//! `modelDescription/`, its file here, and one line in `MODELS`.

pub mod actuator;
pub mod controller;
pub mod fuzzy_smc;
pub mod pd_parallel_smc;
pub mod saturation_smc;
pub mod sensor;
pub mod smc;
pub mod spherical_motor;
pub mod super_twisting_smc;

use crate::model::{DynModel, Model, ModelInfo};

/// A model the FMI layer can instantiate.
pub struct ModelEntry {
    pub info: fn() -> &'static ModelInfo,
    pub create: fn() -> Box<dyn DynModel>,
    pub equations: fn() -> Vec<&'static str>,
}

fn create<M: Model>() -> Box<dyn DynModel> {
    Box::new(M::new())
}

const fn entry<M: Model>() -> ModelEntry {
    ModelEntry {
        info: M::info,
        create: create::<M>,
        equations: M::equations,
    }
}

/// Every model, in packaging order.
pub static MODELS: [ModelEntry; 8] = [
    entry::<spherical_motor::SphericalMotor>(),
    entry::<smc::Smc>(),
    entry::<saturation_smc::SaturationSmc>(),
    entry::<pd_parallel_smc::PdParallelSmc>(),
    entry::<fuzzy_smc::FuzzySmc>(),
    entry::<super_twisting_smc::SuperTwistingSmc>(),
    entry::<actuator::Actuator>(),
    entry::<sensor::Sensor>(),
];

/// The model whose GUID is `guid`.
pub fn by_guid(guid: &str) -> Option<&'static ModelEntry> {
    MODELS.iter().find(|e| (e.info)().guid == guid)
}

/// The model whose modelIdentifier is `id`.
pub fn by_identifier(id: &str) -> Option<&'static ModelEntry> {
    MODELS.iter().find(|e| (e.info)().identifier == id)
}

#[cfg(test)]
mod tests {
    use super::MODELS;

    /// `Model::checks` lets the FMI layer skip `check`: where it says a variable has no
    /// check, `check` must take any number, and where it has one, refuse some.
    #[test]
    fn checks_says_which_variables_check_does_check() {
        let probes = [0.0, -0.0, -1.0, 1.0, -1e300, 1e300, 5e-324, -5e-324];
        for e in &MODELS {
            let model = (e.create)();
            for v in (e.info)().variables {
                let refused = probes.iter().any(|&x| model.check(v.vr, x).is_err());
                assert_eq!(
                    model.checks(v.vr),
                    refused,
                    "{} '{}'",
                    (e.info)().identifier,
                    v.name
                );
            }
        }
    }
}
