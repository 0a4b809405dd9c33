//! The FMI 3.0 FMU-state functions; the bodies are shared with FMI 2.0 (`shims`), and so
//! is the byte format (`fmi::snapshot`).

use super::*;

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: the shared body checks every argument.
    code(unsafe { shims::get_state(&FRONT, instance, "fmi3GetFMUState", FMUState) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    // SAFETY: as above.
    code(unsafe { shims::set_state(&FRONT, instance, "fmi3SetFMUState", FMUState) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: as above.
    code(unsafe { shims::free_state(&FRONT, instance, "fmi3FreeFMUState", FMUState) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut size_t,
) -> fmi3Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    // SAFETY: as above.
    code(unsafe { shims::state_size(&FRONT, instance, F, FMUState, size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: size_t,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    // SAFETY: as above.
    code(unsafe { shims::serialize_state(&FRONT, instance, F, FMUState, serializedState, size) })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: size_t,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    // SAFETY: as above.
    code(unsafe { shims::deserialize_state(&FRONT, instance, F, serializedState, size, FMUState) })
}
