//! The registry of models this library provides. Adding a model: its XML in
//! `modelDescription/`, its file here, and one line in `MODELS`.

pub mod spherical_motor;

use crate::model::{DynModel, Model, ModelInfo};

/// A model the FMI layer can instantiate.
pub struct ModelEntry {
    pub info: fn() -> &'static ModelInfo,
    pub create: fn() -> Box<dyn DynModel>,
    pub equations: fn() -> &'static [&'static str],
}

fn create<M: Model>() -> Box<dyn DynModel> {
    Box::new(M::new())
}

fn entry<M: Model>() -> ModelEntry {
    ModelEntry {
        info: M::info,
        create: create::<M>,
        equations: M::equations,
    }
}

/// Every model, in packaging order.
pub fn all() -> Vec<ModelEntry> {
    vec![entry::<spherical_motor::SphericalMotor>()]
}

/// The model whose GUID is `guid`.
pub fn by_guid(guid: &str) -> Option<ModelEntry> {
    all().into_iter().find(|e| (e.info)().guid == guid)
}

/// The model whose modelIdentifier is `id`.
pub fn by_identifier(id: &str) -> Option<ModelEntry> {
    all().into_iter().find(|e| (e.info)().identifier == id)
}
