//! The generic FMI 2.0 Co-Simulation layer shared by every model.

pub mod ffi;
pub mod handles;
pub mod instance;
pub mod platform;
pub mod state;
pub mod types;
