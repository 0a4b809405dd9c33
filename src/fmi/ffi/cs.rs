//! Stepping, the status queries, and the functions this FMU does not provide (their
//! capability flags are false).

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::*;

// ---- not provided (capability flags false) -------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: size_t,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: size_t,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    with_instance(c, F, |inst| {
        inst.unsupported(F, allowed::GET, "directional derivatives are")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: size_t,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    with_instance(c, F, |inst| {
        inst.unsupported(
            F,
            allowed::SET,
            "input derivatives (canInterpolateInputs) are",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: size_t,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    with_instance(c, F, |inst| {
        inst.unsupported(
            F,
            allowed::OUTPUT_DERIVATIVES,
            "output derivatives (maxOutputDerivativeOrder = 0) are",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2CancelStep";
    // No step is ever in progress (canRunAsynchronuously = false): always out of sequence.
    with_instance(c, F, |inst| {
        inst.unsupported(F, allowed::NONE, "asynchronous steps are")
    })
}

// ---- stepping and status ---------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2DoStep", |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

/// Shared body of the fmi2Get*Status functions.
unsafe fn status_query<T>(
    c: fmi2Component,
    func: &str,
    kind: fmi2StatusKind,
    out: *mut T,
    put: impl FnOnce(StatusValue, &mut T) -> bool,
) -> fmi2Status {
    with_instance(c, func, |inst| {
        let Some(out) = out.as_mut() else {
            return inst.error(func, "the value pointer is NULL");
        };
        let v = try_status!(inst.get_status(func, kind));
        if put(v, out) {
            Status::Ok
        } else {
            Status::Discard
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    status_query(c, "fmi2GetStatus", s, value, |_, _| false)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    status_query(c, "fmi2GetRealStatus", s, value, |v, out| match v {
        StatusValue::Real(x) => {
            *out = x;
            true
        }
        StatusValue::Boolean(_) => false,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    status_query(c, "fmi2GetIntegerStatus", s, value, |_, _| false)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    status_query(c, "fmi2GetBooleanStatus", s, value, |v, out| match v {
        StatusValue::Boolean(b) => {
            *out = b as fmi2Boolean;
            true
        }
        StatusValue::Real(_) => false,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    status_query(c, "fmi2GetStringStatus", s, value, |_, _| false)
}
