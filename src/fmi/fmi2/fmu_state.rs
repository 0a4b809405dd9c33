//! The FMI 2.0 FMU-state functions: get, set, free, and (de)serialization. The bodies are
//! shared with FMI 3.0 (`shims`); the byte format is in `fmi::snapshot`.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::*;
use crate::fmi::shims;

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: the shared body checks every argument.
    code(unsafe { shims::get_state(&FRONT, c, "fmi2GetFMUstate", FMUstate) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: as above.
    code(unsafe { shims::set_state(&FRONT, c, "fmi2SetFMUstate", FMUstate) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: as above.
    code(unsafe { shims::free_state(&FRONT, c, "fmi2FreeFMUstate", FMUstate) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut size_t,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    // SAFETY: as above.
    code(unsafe { shims::state_size(&FRONT, c, F, FMUstate, size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: size_t,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    let out = serializedState as *mut u8;
    // SAFETY: as above.
    code(unsafe { shims::serialize_state(&FRONT, c, F, FMUstate, out, size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: size_t,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    let bytes = serializedState as *const u8;
    // SAFETY: as above.
    code(unsafe { shims::deserialize_state(&FRONT, c, F, bytes, size, FMUstate) })
}
