//! The FMU-state functions: get, set, free, and (de)serialization, over the state
//! registry; the byte format is in `fmi::state`.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::*;

// ---- FMU state -----------------------------------------------------------------------------

/// The FMU state behind handle `s`, if it is a live state of this library. (A state of
/// another instance of the same model is accepted, as the Reference-FMUs do; `restore`
/// refuses one of another model. It lives until freed or until its instance is freed.)
unsafe fn state_arg<'a>(
    inst: &mut Instance,
    func: &str,
    s: fmi2FMUstate,
) -> Result<&'a mut StateBox, Status> {
    if s.is_null() {
        return Err(inst.error(func, "FMUstate is NULL"));
    }
    // SAFETY: the handle is checked by the registry first; FMI allows one call at a time.
    match STATES.get(handle_of(s)) {
        Some(b) => Ok(b),
        None => Err(inst.error(
            func,
            "FMUstate is not a live FMU state of this FMU (freed, freed with its instance, or never given out)",
        )),
    }
}

fn new_state(
    inst: &mut Instance,
    func: &str,
    c: fmi2Component,
    snapshot: Snapshot,
) -> Result<fmi2FMUstate, Status> {
    match STATES.insert(Box::new(StateBox { snapshot }), handle_of(c)) {
        Ok(h) => Ok(as_handle(h)),
        Err(_) => Err(inst.error(
            func,
            &format!(
                "{} FMU states are alive, the most this FMU can hold at once; free some with fmi2FreeFMUstate",
                STATES.capacity()
            ),
        )),
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    with_instance(c, F, |inst| {
        let Some(slot) = FMUstate.as_mut() else {
            return inst.error(F, "the FMUstate pointer is NULL");
        };
        if slot.is_null() {
            let s = try_status!(inst.snapshot(F));
            *slot = try_status!(new_state(inst, F, c, s));
            Status::Ok
        } else {
            let b = try_status!(state_arg(inst, F, *slot));
            inst.snapshot_into(F, &mut b.snapshot)
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    with_instance(c, F, |inst| {
        let b = try_status!(state_arg(inst, F, FMUstate));
        inst.restore(&b.snapshot)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    with_instance(c, F, |inst| {
        try_status!(inst.begin(F, allowed::ANY_BUT_FATAL));
        let Some(slot) = FMUstate.as_mut() else {
            return inst.error(F, "the FMUstate pointer is NULL");
        };
        if slot.is_null() {
            return Status::Ok; // nothing to free, as the standard allows
        }
        try_status!(state_arg(inst, F, *slot));
        drop(STATES.remove(handle_of(*slot)));
        *slot = std::ptr::null_mut();
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut size_t,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    with_instance(c, F, |inst| {
        let b = try_status!(state_arg(inst, F, FMUstate));
        let Some(size) = size.as_mut() else {
            return inst.error(F, "size is NULL");
        };
        *size = try_status!(inst.serialize(F, &b.snapshot)).len();
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: size_t,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    with_instance(c, F, |inst| {
        let b = try_status!(state_arg(inst, F, FMUstate));
        let bytes = try_status!(inst.serialize(F, &b.snapshot));
        if size != bytes.len() {
            return inst.error(
                F,
                &format!(
                    "size = {size} but the state needs {} bytes (fmi2SerializedFMUstateSize)",
                    bytes.len()
                ),
            );
        }
        let out = try_status!(slice_mut(
            inst,
            F,
            "serializedState",
            serializedState as *mut u8,
            size
        ));
        out.copy_from_slice(&bytes);
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: size_t,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    with_instance(c, F, |inst| {
        let bytes = try_status!(slice(
            inst,
            F,
            "serializedState",
            serializedState as *const u8,
            size
        ));
        let Some(slot) = FMUstate.as_mut() else {
            return inst.error(F, "the FMUstate pointer is NULL");
        };
        if !slot.is_null() {
            try_status!(state_arg(inst, F, *slot));
        }
        let s = try_status!(inst.deserialize(bytes));
        if slot.is_null() {
            *slot = try_status!(new_state(inst, F, c, s));
        } else {
            try_status!(state_arg(inst, F, *slot)).snapshot = s;
        }
        Status::Ok
    })
}
