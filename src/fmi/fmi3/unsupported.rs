//! The FMI 3.0 functions of what this FMU does not provide: each is exported with its exact
//! signature, changes nothing and returns fmi3Error with the reason logged (the capability
//! flags in the modelDescription say the same). Instantiating for Scheduled Execution
//! returns NULL, with the reason logged.

use super::*;

/// An exported function that only refuses: `what` completes "... not supported by this FMU".
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $t:ty),*) => $what:expr;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name(instance: fmi3Instance, $($arg: $t),*) -> fmi3Status {
                const F: &str = stringify!($name);
                $(let _ = $arg;)*
                with_instance(instance, F, |inst| inst.unsupported(F, inst.rules().any, $what))
            }
        )*
    };
}

type Vr = *const fmi3ValueReference;

unsupported! {
    fmi3EnterStepMode() => "Event Mode (hasEventMode = false), which fmi3EnterStepMode would leave, is";
    fmi3GetOutputDerivatives(vr: Vr, nvr: size_t, orders: *const fmi3Int32, values: *mut fmi3Float64, n: size_t) => "output derivatives (maxOutputDerivativeOrder = 0) are";
    fmi3GetDirectionalDerivative(u: Vr, nu: size_t, k: Vr, nk: size_t, seed: *const fmi3Float64, ns: size_t, sens: *mut fmi3Float64, nsens: size_t) => "directional derivatives (providesDirectionalDerivatives = false) are";
    fmi3GetAdjointDerivative(u: Vr, nu: size_t, k: Vr, nk: size_t, seed: *const fmi3Float64, ns: size_t, sens: *mut fmi3Float64, nsens: size_t) => "adjoint derivatives (providesAdjointDerivatives = false) are";
    fmi3EnterConfigurationMode() => "Configuration Mode (there are no structural parameters) is";
    fmi3ExitConfigurationMode() => "Configuration Mode (there are no structural parameters) is";
    fmi3GetClock(vr: Vr, nvr: size_t, values: *mut fmi3Clock) => "clocks (there are none) are";
    fmi3SetClock(vr: Vr, nvr: size_t, values: *const fmi3Clock) => "clocks (there are none) are";
    fmi3GetIntervalDecimal(vr: Vr, nvr: size_t, i: *mut fmi3Float64, q: *mut fmi3IntervalQualifier) => "clocks (there are none) are";
    fmi3GetIntervalFraction(vr: Vr, nvr: size_t, c: *mut fmi3UInt64, r: *mut fmi3UInt64, q: *mut fmi3IntervalQualifier) => "clocks (there are none) are";
    fmi3GetShiftDecimal(vr: Vr, nvr: size_t, s: *mut fmi3Float64) => "clocks (there are none) are";
    fmi3GetShiftFraction(vr: Vr, nvr: size_t, c: *mut fmi3UInt64, r: *mut fmi3UInt64) => "clocks (there are none) are";
    fmi3SetIntervalDecimal(vr: Vr, nvr: size_t, i: *const fmi3Float64) => "clocks (there are none) are";
    fmi3SetIntervalFraction(vr: Vr, nvr: size_t, c: *const fmi3UInt64, r: *const fmi3UInt64) => "clocks (there are none) are";
    fmi3SetShiftDecimal(vr: Vr, nvr: size_t, s: *const fmi3Float64) => "clocks (there are none) are";
    fmi3SetShiftFraction(vr: Vr, nvr: size_t, c: *const fmi3UInt64, r: *const fmi3UInt64) => "clocks (there are none) are";
    fmi3ActivateModelPartition(clock: fmi3ValueReference, time: fmi3Float64) => "Scheduled Execution (this is a Co-Simulation FMU) is";
}

/// Logs that interface `what` is not provided and returns NULL.
fn refuse_interface(
    log: fmi3LogMessageCallback,
    env: fmi3InstanceEnvironment,
    logging: bool,
    func: &str,
    what: &str,
) -> fmi3Instance {
    let logger = Logger { log, env };
    let msg = format!(
        "{what} is not provided: this FMU has no ScheduledExecution (use fmi3InstantiateCoSimulation)"
    );
    catch_unwind(|| refuse(logger, logging, func, &msg)).unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let (func, what) = ("fmi3InstantiateScheduledExecution", "Scheduled Execution");
    refuse_interface(logMessage, instanceEnvironment, loggingOn != 0, func, what)
}
