//! The generic FMI layer shared by every model: one version-neutral instance (state
//! machine, checks, values, FMU states, logging) and one C front per standard.
//!
//! - `fmi2/`, `fmi3/`: the exported C functions of FMI 2.0 and FMI 3.0 Co-Simulation, with
//!   each standard's phase tables; the only modules with `unsafe` code, with `shims`,
//!   `handles` and `platform`.
//! - `instance`: the safe, version-neutral instance; `state`: the FMU-state byte format.

pub mod fmi2;
pub mod fmi3;
pub mod handles;
pub mod instance;
pub mod platform;
mod shims;
pub mod snapshot;
