//! The sliding-mode control laws of smc-fmu, with no heap and no standard library: the
//! reference generator, the tracking error and sliding surfaces with the model-based
//! equivalent term (the spherical motor's H, B, C), the five laws with the Mamdani engine of
//! the fuzzy one, the torque limit, and the sampled controller around them.
//!
//! One copy of each law: the controller FMUs (the `smc-fmu` library) and the firmware C API
//! (`smc-laws-c`) both call this crate, so a law computes the same bits in both.

#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]

pub mod fuzzy;
pub mod laws;
pub mod math;
pub mod motor;
pub mod reference;
pub mod sampled;
pub mod sliding;
