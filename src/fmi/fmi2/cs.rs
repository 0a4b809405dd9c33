//! Stepping, the status queries, and the functions this FMU does not provide (their
//! capability flags are false).

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::*;
use crate::fmi::instance::Phase;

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
        inst.unsupported(F, phases::GET, "directional derivatives are")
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
            phases::SET,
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
            phases::OUTPUT_DERIVATIVES,
            "output derivatives (maxOutputDerivativeOrder = 0) are",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2CancelStep";
    // No step is ever in progress (canRunAsynchronuously = false): always out of sequence.
    with_instance(c, F, |inst| {
        inst.unsupported(F, phases::NONE, "asynchronous steps are")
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
    const F: &str = "fmi2DoStep";
    with_instance(c, F, |inst| {
        inst.do_step(F, currentCommunicationPoint, communicationStepSize)
    })
}

/// fmi2StatusKind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    fn from_code(c: i32) -> Option<StatusKind> {
        match c {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
}

/// The value returned by one of the fmi2Get*Status functions.
#[derive(Clone, Copy, Debug, PartialEq)]
enum StatusValue {
    Real(f64),
    Boolean(bool),
}

fn get_status(inst: &mut Instance, func: &str, kind: i32) -> Result<StatusValue, Status> {
    inst.begin(func, phases::STATUS)?;
    inst.require_interface(func, false)?;
    let Some(k) = StatusKind::from_code(kind) else {
        return Err(inst.error(func, &format!("{kind} is not an fmi2StatusKind")));
    };
    let value = match (func, k) {
        ("fmi2GetRealStatus", StatusKind::LastSuccessfulTime) => StatusValue::Real(inst.time()),
        ("fmi2GetBooleanStatus", StatusKind::Terminated) => {
            // After a discarded step the model cannot continue (a singularity).
            StatusValue::Boolean(inst.phase() == Phase::StepFailed)
        }
        _ => {
            inst.log(
                Status::Discard,
                "logStatusDiscard",
                &format!(
                    "{func}: status {k:?} is not available (this FMU has no asynchronous steps)"
                ),
            );
            return Err(Status::Discard);
        }
    };
    Ok(value)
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
        let v = try_status!(get_status(inst, func, kind));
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
