//! The FMI 3.0 front: every function of the FMI 3.0 API (fmi3Functions.h) with its exact
//! signature, over the same `Instance` as FMI 2.0 with FMI 3.0's rules (`phases`). Every
//! FMU provides Co-Simulation, the plant Model Exchange too (`me.rs`); Scheduled Execution,
//! Co-Simulation's Event Mode, clocks and intermediate update are declared false and their
//! functions return fmi3Error with a logged reason (`unsupported.rs`). Variables are FMI
//! 3.0 arrays where the source has structured arrays (`interface`).

#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::fmi::instance::{Instance, Status};
use crate::fmi::shims::{self, slice, str_arg, try_status, Front};
use crate::models;
use libc::{c_char, size_t};
use std::ffi::CString;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub mod interface;
pub mod phases;
mod types;
pub use types::*;

mod cs;
pub use cs::*;
mod me;
pub use me::*;
mod fmu_state;
pub use fmu_state::*;
mod unsupported;
pub use unsupported::*;
mod values;
pub use values::*;

/// The live fmi3 instances and FMU states of this library.
static FRONT: Front = Front::new();

fn code(s: Status) -> fmi3Status {
    s as fmi3Status
}

/// The importer's logMessage callback and environment (FMI 3.0 allows no logger: NULL).
#[derive(Clone, Copy)]
struct Logger {
    log: fmi3LogMessageCallback,
    env: fmi3InstanceEnvironment,
}

impl Logger {
    /// FMI 3.0 messages are plain strings (no format string, no instance name).
    fn call(&self, status: Status, category: &str, message: &str) {
        let Some(log) = self.log else { return };
        let to_c = |s: &str| CString::new(s.replace('\0', " ")).unwrap_or_default();
        let (category, message) = (to_c(category), to_c(message));
        // SAFETY: the importer gave this callback and environment for this instance; the
        // strings are NUL-terminated and live for the call.
        unsafe { log(self.env, code(status), category.as_ptr(), message.as_ptr()) }
    }
}

/// Runs `f` on the fmi3 instance behind `c` (see `shims::with_instance`).
unsafe fn with_instance(
    c: fmi3Instance,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> fmi3Status {
    // SAFETY: FMI's one-call-at-a-time contract, passed on.
    code(unsafe { shims::with_instance(&FRONT, c, func, f) })
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: size_t,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    with_instance(instance, F, |inst| {
        shims::debug_logging(inst, F, loggingOn != 0, categories, nCategories)
    })
}

/// What every fmi3Instantiate* checks; Err is the reason to refuse, to be logged.
unsafe fn model_for(
    name: Option<&str>,
    token: fmi3String,
) -> Result<&'static models::ModelEntry, String> {
    // FMI 3.0: at least one character that is not white space.
    if name.is_none_or(|n| n.trim().is_empty()) {
        return Err(
            "instanceName is NULL, not UTF-8, or has no character that is not white space".into(),
        );
    }
    let Some(token) = str_arg(token) else {
        return Err("instantiationToken is NULL or not UTF-8".into());
    };
    shims::model_for("instantiationToken", token)
}

/// Logs why fmi3Instantiate* refused (if loggingOn: 2.3.1 allows no callback otherwise)
/// and returns NULL.
fn refuse(logger: Logger, logging: bool, func: &str, message: &str) -> fmi3Instance {
    if logging {
        logger.call(
            Status::Error,
            "logStatusError",
            &format!("{func}: {message}"),
        );
    }
    std::ptr::null_mut()
}

/// What the fmi3Instantiate* functions share: the checks of `model_for`, then `refusal`'s
/// of the interface's own arguments, then a new instance under `rules`, registered.
unsafe fn instantiate(
    (func, logger): (&str, Logger),
    (name, token): (fmi3String, fmi3String),
    logging: bool,
    rules: &'static crate::fmi::instance::Rules,
    refusal: impl FnOnce(&models::ModelEntry) -> Option<String>,
    configure: impl FnOnce(&mut Instance),
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let entry = match model_for(str_arg(name), token) {
            Ok(e) => e,
            Err(m) => return refuse(logger, logging, func, &m),
        };
        if let Some(why) = refusal(entry) {
            return refuse(logger, logging, func, &why);
        }
        let sink = Box::new(move |s: Status, cat: &str, msg: &str| logger.call(s, cat, msg));
        let mut instance = Instance::new((entry.create)(), rules, logging, sink);
        configure(&mut instance);
        let id = (entry.info)().identifier;
        instance.log(
            Status::Ok,
            "logEvents",
            &format!("{func}: {id} instantiated"),
        );
        shims::register(&FRONT, instance).unwrap_or_else(|m| refuse(logger, logging, func, &m))
    }));
    result.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: size_t,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let logger = Logger {
        log: logMessage,
        env: instanceEnvironment,
    };
    let refusal = |_: &models::ModelEntry| {
        if eventModeUsed != 0 {
            Some(
                "eventModeUsed = true, but this FMU has no Event Mode (hasEventMode = false)"
                    .into(),
            )
        } else if nRequiredIntermediateVariables != 0 {
            Some("requiredIntermediateVariables given, but this FMU has no intermediate update (providesIntermediateUpdate = false)".into())
        } else {
            None
        }
    };
    instantiate(
        ("fmi3InstantiateCoSimulation", logger),
        (instanceName, instantiationToken),
        loggingOn != 0,
        &phases::RULES,
        refusal,
        |inst| inst.allow_early_return(earlyReturnAllowed != 0),
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let logger = Logger {
        log: logMessage,
        env: instanceEnvironment,
    };
    let refusal = |entry: &models::ModelEntry| {
        let info = (entry.info)();
        (!info.model_exchange).then(|| {
            format!("Model Exchange is not provided: {} is Co-Simulation only (use fmi3InstantiateCoSimulation)", info.identifier)
        })
    };
    instantiate(
        ("fmi3InstantiateModelExchange", logger),
        (instanceName, instantiationToken),
        loggingOn != 0,
        &phases::me::RULES,
        refusal,
        |_| {},
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // Frees its FMU states too; a handle that is not live is a no-op.
    shims::free_instance(&FRONT, instance);
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3EnterInitializationMode";
    with_instance(instance, F, |inst| {
        let tolerance = (toleranceDefined != 0).then_some(tolerance);
        let stop = (stopTimeDefined != 0).then_some(stopTime);
        match inst.setup_experiment(F, tolerance, startTime, stop) {
            Status::Ok => inst.enter_initialization_mode(F),
            s => s,
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3ExitInitializationMode";
    with_instance(instance, F, |inst| inst.exit_initialization_mode(F))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Terminate";
    with_instance(instance, F, |inst| inst.terminate(F))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Reset";
    with_instance(instance, F, |inst| inst.reset(F))
}
