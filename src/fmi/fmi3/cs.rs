//! Stepping and the variable-dependency queries of FMI 3.0 Co-Simulation.

use super::interface;
use super::*;
use crate::fmi::instance::Phase;
use crate::fmi::shims::{out_arg, slice_mut};

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    with_instance(instance, F, |inst| {
        try_status!(inst.require_interface(F, false));
        let event = try_status!(out_arg(inst, F, "eventHandlingNeeded", eventHandlingNeeded));
        let terminate = try_status!(out_arg(inst, F, "terminateSimulation", terminateSimulation));
        let early = try_status!(out_arg(inst, F, "earlyReturn", earlyReturn));
        let last = try_status!(out_arg(inst, F, "lastSuccessfulTime", lastSuccessfulTime));
        let status = inst.do_step(F, currentCommunicationPoint, communicationStepSize);
        // No events. A step that stopped (the plant at its singularity) reports the time it
        // reached and asks the importer to terminate; it returns early where allowed.
        let stopped = inst.phase() == Phase::StepFailed && status == Status::Ok;
        *event = fmi3False;
        *early = (stopped && inst.early_return_allowed()) as fmi3Boolean;
        *terminate = stopped as fmi3Boolean;
        *last = inst.time();
        status
    })
}

/// The knowns output or state derivative `vr` depends on directly, or the logged reason
/// why there is no answer.
fn dependencies(inst: &mut Instance, func: &str, vr: u32) -> Result<&'static [u32], Status> {
    let me = inst.rules().model_exchange;
    inst.begin(
        func,
        if me {
            phases::me::DEPENDENCIES
        } else {
            phases::DEPENDENCIES
        },
    )?;
    let id = inst.info().identifier;
    let Some(iface) = interface::by_identifier(id) else {
        return Err(inst.fatal(func, &format!("no FMI 3.0 interface for model {id}")));
    };
    let Some(v) = iface.variable(vr) else {
        return Err(inst.error(
            func,
            &format!("value reference {vr} is not a variable of {id}"),
        ));
    };
    // Before and in Initialization Mode the initial unknowns' (InitialUnknown), after it
    // the outputs' (Output), and in Model Exchange the state derivatives'
    // (ContinuousStateDerivative).
    let initial = matches!(
        inst.phase(),
        Phase::Instantiated | Phase::InitializationMode
    );
    let (table, what): (Vec<_>, _) = if initial {
        (iface.initial.iter().collect(), "an initial unknown (ModelStructure/InitialUnknown), whose dependencies this FMU gives before and in Initialization Mode")
    } else if me {
        (iface.outputs.iter().chain(iface.derivatives).collect(), "an output or a state derivative (ModelStructure/Output, ContinuousStateDerivative), whose dependencies this FMU gives after Initialization Mode")
    } else {
        (iface.outputs.iter().collect(), "an output (ModelStructure/Output), whose dependencies this FMU gives after Initialization Mode")
    };
    match table.into_iter().find(|(o, _)| *o == vr) {
        Some((_, deps)) => Ok(deps),
        None => Err(inst.error(
            func,
            &format!("'{}' (value reference {vr}) is not {what}", v.name),
        )),
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut size_t,
) -> fmi3Status {
    const F: &str = "fmi3GetNumberOfVariableDependencies";
    with_instance(instance, F, |inst| {
        let n = try_status!(out_arg(inst, F, "nDependencies", nDependencies));
        *n = try_status!(dependencies(inst, F, valueReference)).len();
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut size_t,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut size_t,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: size_t,
) -> fmi3Status {
    const F: &str = "fmi3GetVariableDependencies";
    with_instance(instance, F, |inst| {
        let deps = try_status!(dependencies(inst, F, dependent));
        if nDependencies != deps.len() {
            let msg = format!("nDependencies = {nDependencies}, but value reference {dependent} has {} (fmi3GetNumberOfVariableDependencies)", deps.len());
            return inst.error(F, &msg);
        }
        let n = nDependencies;
        let e_dep = try_status!(slice_mut(
            inst,
            F,
            "elementIndicesOfDependent",
            elementIndicesOfDependent,
            n
        ));
        let ind = try_status!(slice_mut(inst, F, "independents", independents, n));
        let e_ind = try_status!(slice_mut(
            inst,
            F,
            "elementIndicesOfIndependents",
            elementIndicesOfIndependents,
            n
        ));
        let kinds = try_status!(slice_mut(inst, F, "dependencyKinds", dependencyKinds, n));
        // Whole variables (providesPerElementDependencies = false: element index 0).
        for (i, &d) in deps.iter().enumerate() {
            (e_dep[i], ind[i], e_ind[i], kinds[i]) = (0, d, 0, fmi3Dependent);
        }
        Status::Ok
    })
}
