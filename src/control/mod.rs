//! The control code of docs/spec.md section 3, from the law crate (`smc-laws`, no_std, the
//! one copy the firmware shares): the reference generator, the tracking error and sliding
//! surfaces with the model-based equivalent term, and the laws.

pub use smc_laws::{laws, reference, sampled, sliding};
