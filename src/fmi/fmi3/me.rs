//! The FMI 3.0 Model Exchange functions (section 3.2), for models that declare
//! ModelExchange (the plant): the same instance core as FMI 2.0 Model Exchange under FMI
//! 3.0's state machine (`phases::me`). On a Co-Simulation instance each is refused; there
//! fmi3EnterEventMode and fmi3UpdateDiscreteStates refuse as Co-Simulation's Event Mode,
//! which this FMU does not have (hasEventMode = false).

use super::phases::me as allowed;
use super::*;
use crate::fmi::instance::{Phase, Quantity};
use crate::fmi::shims::{out_arg, slice_mut};

/// Runs `f` on a Model Exchange instance behind `c`; a Co-Simulation one refuses in any
/// state, as the functions of what the FMU does not provide do.
unsafe fn with_me(
    c: fmi3Instance,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> fmi3Status {
    with_instance(c, func, |inst| {
        if inst.rules().model_exchange {
            return f(inst);
        }
        if let Err(s) = inst.begin(func, inst.rules().any) {
            return s;
        }
        let why = "Model Exchange is not supported by an instance of fmi3InstantiateCoSimulation (the plant provides it through fmi3InstantiateModelExchange)";
        inst.error(func, why)
    })
}

/// Co-Simulation's Event Mode, which the FMU does not have: the refusal of
/// fmi3EnterEventMode and fmi3UpdateDiscreteStates on a Co-Simulation instance.
fn no_event_mode(inst: &mut Instance, func: &str) -> Status {
    inst.unsupported(
        func,
        inst.rules().any,
        "Event Mode of Co-Simulation (hasEventMode = false) is",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterEventMode";
    with_instance(instance, F, |inst| {
        if !inst.rules().model_exchange {
            return no_event_mode(inst, F);
        }
        inst.enter_event_mode(F, allowed::ENTER_EVENT)
    })
}

/// providesEvaluateDiscreteStates = false: in Event Mode the call is ignored (2.3.5), the
/// discrete states change only in fmi3UpdateDiscreteStates.
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EvaluateDiscreteStates";
    with_instance(instance, F, |inst| {
        if !inst.rules().model_exchange {
            return no_event_mode(inst, F);
        }
        match inst.begin(F, allowed::EVENT) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3UpdateDiscreteStates";
    with_instance(instance, F, |inst| {
        if !inst.rules().model_exchange {
            return no_event_mode(inst, F);
        }
        let update = try_status!(out_arg(
            inst,
            F,
            "discreteStatesNeedUpdate",
            discreteStatesNeedUpdate
        ));
        let terminate = try_status!(out_arg(inst, F, "terminateSimulation", terminateSimulation));
        let nominals = try_status!(out_arg(
            inst,
            F,
            "nominalsOfContinuousStatesChanged",
            nominalsOfContinuousStatesChanged
        ));
        let values = try_status!(out_arg(
            inst,
            F,
            "valuesOfContinuousStatesChanged",
            valuesOfContinuousStatesChanged
        ));
        let defined = try_status!(out_arg(
            inst,
            F,
            "nextEventTimeDefined",
            nextEventTimeDefined
        ));
        let next = try_status!(out_arg(inst, F, "nextEventTime", nextEventTime));
        let info = try_status!(inst.new_discrete_states(F, allowed::EVENT));
        (*update, *nominals, *values) = (fmi3False, fmi3False, fmi3False);
        *terminate = info.terminate as fmi3Boolean;
        *defined = info.next_time.is_some() as fmi3Boolean;
        *next = info.next_time.unwrap_or(0.0);
        // A stop is reported with terminateSimulation and a logged warning.
        if info.terminate {
            Status::Warning
        } else {
            Status::Ok
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterContinuousTimeMode";
    with_me(instance, F, |inst| {
        inst.enter_continuous_time_mode(F, allowed::EVENT)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    const F: &str = "fmi3CompletedIntegratorStep";
    with_me(instance, F, |inst| {
        let event = try_status!(out_arg(inst, F, "enterEventMode", enterEventMode));
        let terminate = try_status!(out_arg(inst, F, "terminateSimulation", terminateSimulation));
        let s = inst.completed_integrator_step(F, allowed::CONTINUOUS_TIME);
        (*event, *terminate) = (fmi3False, fmi3False);
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    const F: &str = "fmi3SetTime";
    with_me(instance, F, |inst| {
        inst.set_time(F, allowed::CONTINUOUS_TIME, time)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: size_t,
) -> fmi3Status {
    const F: &str = "fmi3SetContinuousStates";
    with_me(instance, F, |inst| {
        let x = try_status!(slice(
            inst,
            F,
            "continuousStates",
            continuousStates,
            nContinuousStates
        ));
        inst.set_states(F, allowed::CONTINUOUS_TIME, x)
    })
}

/// Body of the functions that fill an array of states, nominals, derivatives or indicators.
unsafe fn fill(
    c: fmi3Instance,
    (func, arg): (&str, &str),
    which: Quantity,
    allowed: &[Phase],
    p: *mut fmi3Float64,
    n: size_t,
) -> fmi3Status {
    with_me(c, func, |inst| {
        let out = try_status!(slice_mut(inst, func, arg, p, n));
        inst.continuous(func, allowed, which, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: size_t,
) -> fmi3Status {
    let names = ("fmi3GetContinuousStateDerivatives", "derivatives");
    let q = Quantity::Derivatives;
    fill(
        instance,
        names,
        q,
        allowed::EVALUATE,
        derivatives,
        nContinuousStates,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: size_t,
) -> fmi3Status {
    let names = ("fmi3GetEventIndicators", "eventIndicators");
    let q = Quantity::Indicators;
    fill(
        instance,
        names,
        q,
        allowed::EVALUATE,
        eventIndicators,
        nEventIndicators,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: size_t,
) -> fmi3Status {
    let names = ("fmi3GetContinuousStates", "continuousStates");
    let q = Quantity::States;
    fill(
        instance,
        names,
        q,
        allowed::EVALUATE,
        continuousStates,
        nContinuousStates,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: size_t,
) -> fmi3Status {
    let names = ("fmi3GetNominalsOfContinuousStates", "nominals");
    let q = Quantity::Nominals;
    fill(
        instance,
        names,
        q,
        allowed::NOMINALS,
        nominals,
        nContinuousStates,
    )
}

/// Body of fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
unsafe fn count(
    c: fmi3Instance,
    (func, arg): (&str, &str),
    which: Quantity,
    n: *mut size_t,
) -> fmi3Status {
    with_me(c, func, |inst| {
        let out = try_status!(out_arg(inst, func, arg, n));
        *out = try_status!(inst.count_of(func, allowed::COUNTS, which));
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut size_t,
) -> fmi3Status {
    let names = ("fmi3GetNumberOfContinuousStates", "nContinuousStates");
    count(instance, names, Quantity::States, nContinuousStates)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut size_t,
) -> fmi3Status {
    let names = ("fmi3GetNumberOfEventIndicators", "nEventIndicators");
    count(instance, names, Quantity::Indicators, nEventIndicators)
}
