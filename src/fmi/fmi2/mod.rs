//! The FMI 2.0 front: every function of the FMI 2.0 common and Co-Simulation API, with the
//! exact signatures of fmi2FunctionTypes.h. Each function checks its pointers, turns C
//! arguments into slices and strings, hands them to the safe `Instance` with the FMI 2.0
//! rules (`phases`), and never lets a Rust panic unwind into the importer.

#![allow(
    non_snake_case,
    non_camel_case_types,
    non_upper_case_globals,
    clippy::missing_safety_doc
)]

use crate::fmi::instance::{Instance, Status};
use crate::fmi::shims::{self, slice, slice_mut, str_arg, try_status, Front};
use crate::model::VarType;
use libc::{c_char, size_t};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub mod phases;
mod types;
pub use types::*;

/// The live fmi2 instances and FMU states of this library (see `handles`).
static FRONT: Front = Front::new();

fn code(s: Status) -> fmi2Status {
    s as fmi2Status
}

/// Passes a preformatted message to the importer's logger. The message is the format
/// string itself (with '%' doubled), so loggers that do not format print it unchanged.
fn call_logger(
    cb: &fmi2CallbackFunctions,
    name: &CStr,
    status: Status,
    category: &str,
    message: &str,
) {
    let Some(logger) = cb.logger else { return };
    let to_c = |s: &str| CString::new(s.replace('\0', " ")).unwrap_or_default();
    let category = to_c(category);
    let message = to_c(&message.replace('%', "%%"));
    // SAFETY: the importer gave us this logger and environment for this instance; all
    // strings are NUL-terminated and live for the call.
    unsafe {
        logger(
            cb.componentEnvironment,
            name.as_ptr(),
            code(status),
            category.as_ptr(),
            message.as_ptr(),
        );
    }
}

/// Runs `f` on the fmi2 instance behind `c` (see `shims::with_instance`).
unsafe fn with_instance(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> fmi2Status {
    // SAFETY: FMI's one-call-at-a-time contract, passed on.
    code(unsafe { shims::with_instance(&FRONT, c, func, f) })
}

// The other exported functions.
mod cs;
pub use cs::*;
mod me;
pub use me::*;
mod fmu_state;
pub use fmu_state::*;

// ---- inquiry ------------------------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: size_t,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    with_instance(c, F, |inst| {
        shims::debug_logging(inst, F, loggingOn != 0, categories, nCategories)
    })
}

// ---- creation and destruction ---------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let Some(cb) = functions.as_ref().copied() else {
        return std::ptr::null_mut();
    };
    if cb.logger.is_none() {
        return std::ptr::null_mut();
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name_str = str_arg(instanceName);
        let name = CString::new(name_str.unwrap_or("?")).unwrap_or_default();
        let refuse = |msg: String| {
            call_logger(
                &cb,
                &name,
                Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {msg}"),
            );
            std::ptr::null_mut()
        };
        if name_str.is_none_or(str::is_empty) {
            return refuse("instanceName is NULL, empty or not UTF-8".into());
        }
        if fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange {
            return refuse(format!("fmuType {fmuType} is not an fmi2Type"));
        }
        let Some(guid) = str_arg(fmuGUID) else {
            return refuse("fmuGUID is NULL".into());
        };
        let entry = match shims::model_for("fmuGUID", guid) {
            Ok(e) => e,
            Err(m) => return refuse(m),
        };
        let me = fmuType == fmi2ModelExchange;
        if me && !(entry.info)().model_exchange {
            return refuse(format!(
                "fmuType is fmi2ModelExchange, but {} provides Co-Simulation only",
                (entry.info)().identifier
            ));
        }
        let rules = if me {
            &phases::me::RULES
        } else {
            &phases::RULES
        };
        let sink_name = name.clone();
        let sink = Box::new(move |s: Status, cat: &str, msg: &str| {
            call_logger(&cb, &sink_name, s, cat, msg)
        });
        let instance = Instance::new((entry.create)(), rules, loggingOn != 0, sink);
        instance.log(
            Status::Ok,
            "logEvents",
            &format!(
                "fmi2Instantiate: {} instantiated",
                (entry.info)().identifier
            ),
        );
        shims::register(&FRONT, instance).unwrap_or_else(refuse)
    }));
    result.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // The standard: FreeInstance frees everything the instance allocated, its states too.
    // A handle that is not live (NULL, already freed, of another library) is a no-op.
    shims::free_instance(&FRONT, c);
}

// ---- initialization, termination, reset -------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetupExperiment";
    with_instance(c, F, |inst| {
        inst.setup_experiment(
            F,
            (toleranceDefined != 0).then_some(tolerance),
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterInitializationMode";
    with_instance(c, F, |inst| inst.enter_initialization_mode(F))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2ExitInitializationMode";
    with_instance(c, F, |inst| inst.exit_initialization_mode(F))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Terminate", |inst| inst.terminate("fmi2Terminate"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Reset", |inst| inst.reset("fmi2Reset"))
}

// ---- getting and setting values -----------------------------------------------------------

/// An fmi2Get<Type> function: the C value from the f64 the instance holds.
macro_rules! getter {
    ($name:ident, $t:ty, $ty:expr, $to_c:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: size_t,
            value: *mut $t,
        ) -> fmi2Status {
            const F: &str = stringify!($name);
            with_instance(c, F, |inst| {
                let vrs = try_status!(slice(inst, F, "the value reference array", vr, nvr));
                let values = try_status!(slice_mut(inst, F, "the value array", value, nvr));
                inst.get(F, $ty, vrs.iter().copied(), |i, x| values[i] = $to_c(x))
            })
        }
    };
}

/// An fmi2Set<Type> function: the f64 the instance holds from the C value (or why not).
macro_rules! setter {
    ($name:ident, $t:ty, $ty:expr, $from_c:expr) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: size_t,
            value: *const $t,
        ) -> fmi2Status {
            const F: &str = stringify!($name);
            with_instance(c, F, |inst| {
                let vrs = try_status!(slice(inst, F, "the value reference array", vr, nvr));
                let values = try_status!(slice(inst, F, "the value array", value, nvr));
                inst.set(F, $ty, vrs.iter().copied(), |i| $from_c(values[i]))
            })
        }
    };
}

fn boolean(b: fmi2Boolean) -> Result<f64, String> {
    match b {
        0 => Ok(0.0),
        1 => Ok(1.0),
        b => Err(format!(
            "{b} is not an fmi2Boolean (fmi2True = 1, fmi2False = 0)"
        )),
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetReal";
    with_instance(c, F, |inst| {
        let vrs = try_status!(slice(inst, F, "the value reference array", vr, nvr));
        let values = try_status!(slice_mut(inst, F, "the value array", value, nvr));
        inst.get_reals(F, vrs, values)
    })
}

getter!(fmi2GetInteger, fmi2Integer, VarType::Integer, |x: f64| x
    as fmi2Integer);
getter!(
    fmi2GetBoolean,
    fmi2Boolean,
    VarType::Boolean,
    |x| (x != 0.0) as fmi2Boolean
);
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetReal";
    with_instance(c, F, |inst| {
        let vrs = try_status!(slice(inst, F, "the value reference array", vr, nvr));
        let values = try_status!(slice(inst, F, "the value array", value, nvr));
        inst.set_reals(F, vrs, values)
    })
}

setter!(fmi2SetInteger, fmi2Integer, VarType::Integer, |x| Ok(
    f64::from(x)
));
setter!(fmi2SetBoolean, fmi2Boolean, VarType::Boolean, boolean);
// No model has String variables: every value reference is of another type.
getter!(fmi2GetString, fmi2String, VarType::String, |_| {
    std::ptr::null()
});
setter!(fmi2SetString, fmi2String, VarType::String, |_| Err::<
    f64,
    String,
>(
    "no String variables".into()
));

#[cfg(test)]
mod tests {
    use super::*;
    use libc::c_void;
    use std::cell::RefCell;

    thread_local! {
        static LOG: RefCell<Vec<(fmi2Status, String)>> = const { RefCell::new(Vec::new()) };
    }

    unsafe extern "C" fn record(
        _: *mut c_void,
        _: fmi2String,
        s: fmi2Status,
        _: fmi2String,
        m: fmi2String,
    ) {
        let m = CStr::from_ptr(m).to_string_lossy().into_owned();
        LOG.with(|l| l.borrow_mut().push((s, m)));
    }

    #[test]
    fn a_panic_is_caught_logged_and_fatal() {
        type Fixed =
            unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String);
        type Variadic =
            unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
        let cb = fmi2CallbackFunctions {
            // SAFETY: the FMU passes no variadic arguments (messages are preformatted).
            logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(record as Fixed) }),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        let guid = CString::new(crate::tables::spherical_motor::INFO.guid).unwrap();
        unsafe {
            let c = fmi2Instantiate(
                c"p".as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            );
            assert!(!c.is_null());
            let s = with_instance(c, "fmi2Test", |_| panic!("boom"));
            assert_eq!(s, fmi2Fatal);
            assert!(LOG.with(|l| l
                .borrow()
                .iter()
                .any(|(s, m)| *s == fmi2Fatal && m.contains("internal error: boom"))));
            // Fatal: nothing but fmi2FreeInstance works any more.
            assert_eq!(fmi2Reset(c), fmi2Fatal);
            fmi2FreeInstance(c);
        }
    }
}
