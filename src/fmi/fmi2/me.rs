//! The FMI 2.0 Model Exchange functions (fmi2FunctionTypes.h), for models that declare
//! ModelExchange (the plant): the importer integrates the continuous states, this FMU
//! gives their derivatives, event indicators and time events.

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::phases::me as allowed;
use super::*;
use crate::fmi::instance::Quantity;
use crate::fmi::shims::out_arg;

/// Runs `f` on a Model Exchange instance behind `c` (a Co-Simulation one is refused).
unsafe fn with_me(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> fmi2Status {
    with_instance(c, func, |inst| match inst.require_interface(func, true) {
        Ok(()) => f(inst),
        Err(s) => s,
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterEventMode";
    with_me(c, F, |inst| inst.enter_event_mode(F, allowed::ENTER_EVENT))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    const F: &str = "fmi2NewDiscreteStates";
    with_me(c, F, |inst| {
        let out = try_status!(out_arg(inst, F, "fmi2EventInfo", eventInfo));
        let info = try_status!(inst.new_discrete_states(F, allowed::EVENT));
        *out = fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: info.terminate as fmi2Boolean,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: info.next_time.is_some() as fmi2Boolean,
            nextEventTime: info.next_time.unwrap_or(0.0),
        };
        // A stop is reported with terminateSimulation and a logged warning.
        if info.terminate {
            Status::Warning
        } else {
            Status::Ok
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterContinuousTimeMode";
    with_me(c, F, |inst| {
        inst.enter_continuous_time_mode(F, allowed::EVENT)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    with_me(c, F, |inst| {
        let event = try_status!(out_arg(inst, F, "enterEventMode", enterEventMode));
        let terminate = try_status!(out_arg(inst, F, "terminateSimulation", terminateSimulation));
        let s = inst.completed_integrator_step(F, allowed::CONTINUOUS_TIME);
        (*event, *terminate) = (0, 0);
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    const F: &str = "fmi2SetTime";
    with_me(c, F, |inst| inst.set_time(F, allowed::SET_TIME, time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: size_t,
) -> fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    with_me(c, F, |inst| {
        let x = try_status!(slice(inst, F, "x", x, nx));
        inst.set_states(F, allowed::CONTINUOUS_TIME, x)
    })
}

/// Body of the functions that fill an array of states, nominals, derivatives or indicators.
/// `arg` names the array argument in messages.
unsafe fn fill(
    c: fmi2Component,
    (func, arg): (&str, &str),
    which: Quantity,
    allowed: &[crate::fmi::instance::Phase],
    p: *mut fmi2Real,
    n: size_t,
) -> fmi2Status {
    with_me(c, func, |inst| {
        let out = try_status!(slice_mut(inst, func, arg, p, n));
        inst.continuous(func, allowed, which, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    fill(
        c,
        ("fmi2GetDerivatives", "derivatives"),
        Quantity::Derivatives,
        allowed::EVALUATE,
        derivatives,
        nx,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: size_t,
) -> fmi2Status {
    fill(
        c,
        ("fmi2GetEventIndicators", "eventIndicators"),
        Quantity::Indicators,
        allowed::EVALUATE,
        eventIndicators,
        ni,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    fill(
        c,
        ("fmi2GetContinuousStates", "x"),
        Quantity::States,
        allowed::EVALUATE,
        x,
        nx,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: size_t,
) -> fmi2Status {
    fill(
        c,
        ("fmi2GetNominalsOfContinuousStates", "x_nominal"),
        Quantity::Nominals,
        allowed::NOMINALS,
        x_nominal,
        nx,
    )
}
