//! The C ABI: every function of the FMI 2.0 common and Co-Simulation API, with the exact
//! signatures of fmi2FunctionTypes.h. This is the only module with `unsafe` code. Each
//! function checks its pointers, turns C arguments into slices and strings, hands them to
//! the safe `Instance`, and never lets a Rust panic unwind into the importer.

#![allow(
    non_snake_case,
    non_camel_case_types,
    non_upper_case_globals,
    clippy::missing_safety_doc
)]

use super::handles::Registry;
use super::instance::{allowed, Instance, Status, StatusValue};
use super::platform;
use super::state::Snapshot;
use crate::models;
use libc::{c_char, c_void, size_t};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::OnceLock;

pub use super::types::*;

/// What an fmi2Component handle stands for: one instance and what its logger needs.
struct Component {
    instance: Instance,
}

/// What an fmi2FMUstate handle stands for.
struct StateBox {
    snapshot: Snapshot,
}

/// Live instances and FMU states of this library (see `handles`).
static INSTANCES: Registry<Component, { 1 << 14 }> = Registry::new();
static STATES: Registry<StateBox, { 1 << 16 }> = Registry::new();

fn handle_of(c: *mut c_void) -> u64 {
    c as usize as u64
}

fn as_handle(h: u64) -> *mut c_void {
    h as usize as *mut c_void
}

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

/// The modelIdentifier this shared library was packaged as (its file name), if it is one.
/// One library serves every model; inside `<id>.fmu` it must only instantiate `<id>`.
fn packaged_identifier() -> Option<&'static str> {
    // Holds a &'static str of the model table, not an allocation: the library may be
    // dlclosed, and a cached String would then be lost memory.
    static ID: OnceLock<Option<&'static str>> = OnceLock::new();
    *ID.get_or_init(|| {
        let stem = platform::library_stem()?;
        models::by_identifier(&stem).map(|e| (e.info)().identifier)
    })
}

/// A C string argument, or None for NULL or invalid UTF-8.
unsafe fn str_arg<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        CStr::from_ptr(p).to_str().ok()
    }
}

/// Runs `f` on the instance behind `c` after checking the pointer, catching any panic.
unsafe fn with_instance(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> fmi2Status {
    // A handle that is not live (NULL, freed, of another library) has no logger to tell.
    let Some(comp) = INSTANCES.get(handle_of(c)) else {
        return fmi2Error;
    };
    match catch_unwind(AssertUnwindSafe(|| f(&mut comp.instance))) {
        Ok(s) => code(s),
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            let inst = &mut comp.instance;
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.fatal(func, &format!("internal error: {what}"))
            }));
            fmi2Fatal
        }
    }
}

/// A slice from an array argument: NULL is accepted only for n = 0.
unsafe fn slice<'a, T>(
    inst: &mut Instance,
    func: &str,
    what: &str,
    p: *const T,
    n: size_t,
) -> Result<&'a [T], Status> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(inst.error(func, &format!("{what} is NULL but n = {n}")))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

unsafe fn slice_mut<'a, T>(
    inst: &mut Instance,
    func: &str,
    what: &str,
    p: *mut T,
    n: size_t,
) -> Result<&'a mut [T], Status> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(inst.error(func, &format!("{what} is NULL but n = {n}")))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

macro_rules! try_status {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(s) => return s,
        }
    };
}

// The other exported functions; declared after the macro, which they use.
mod cs;
pub use cs::*;
mod state;
pub use state::*;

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
        let ptrs = try_status!(slice(inst, F, "categories", categories, nCategories));
        let mut names = Vec::with_capacity(ptrs.len());
        for (i, &p) in ptrs.iter().enumerate() {
            match str_arg(p) {
                Some(s) => names.push(s),
                None => return inst.error(F, &format!("categories[{i}] is NULL or not UTF-8")),
            }
        }
        inst.set_debug_logging(loggingOn != 0, &names)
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
        if fmuType != fmi2CoSimulation {
            return refuse(if fmuType == fmi2ModelExchange {
                "fmuType is fmi2ModelExchange, but this FMU provides Co-Simulation only".into()
            } else {
                format!("fmuType {fmuType} is not an fmi2Type")
            });
        }
        let Some(guid) = str_arg(fmuGUID) else {
            return refuse("fmuGUID is NULL".into());
        };
        let entry = match (models::by_guid(guid), packaged_identifier()) {
            (Some(e), Some(id)) if (e.info)().identifier != id => None,
            (e, _) => e,
        };
        let Some(entry) = entry else {
            let expected = packaged_identifier()
                .and_then(models::by_identifier)
                .map(|e| format!(", expected {}", (e.info)().guid))
                .unwrap_or_default();
            return refuse(format!(
                "fmuGUID '{guid}' does not match this FMU{expected}"
            ));
        };
        let sink_name = name.clone();
        let sink = Box::new(move |s: Status, cat: &str, msg: &str| {
            call_logger(&cb, &sink_name, s, cat, msg)
        });
        let instance = Instance::new((entry.create)(), loggingOn != 0, sink);
        instance.log(
            Status::Ok,
            "logEvents",
            &format!(
                "fmi2Instantiate: {} instantiated",
                (entry.info)().identifier
            ),
        );
        match INSTANCES.insert(Box::new(Component { instance }), 0) {
            Ok(h) => as_handle(h),
            Err(_) => refuse(format!(
                "{} instances of this FMU are alive, the most it can hold at once",
                INSTANCES.capacity()
            )),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // Not live (NULL, already freed, of another library): nothing to free.
    let Some(boxed) = INSTANCES.remove(handle_of(c)) else {
        return;
    };
    // The standard: FreeInstance frees everything the instance allocated, its states too.
    let states = STATES.remove_owned_by(handle_of(c));
    let _ = catch_unwind(AssertUnwindSafe(move || {
        drop(states);
        drop(boxed)
    }));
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
    with_instance(c, "fmi2SetupExperiment", |inst| {
        inst.setup_experiment(
            (toleranceDefined != 0).then_some(tolerance),
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2EnterInitializationMode", |inst| {
        inst.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2ExitInitializationMode", |inst| {
        inst.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Terminate", |inst| inst.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Reset", |inst| inst.reset())
}

// ---- getting and setting values -----------------------------------------------------------

macro_rules! getter {
    ($name:ident, $t:ty, $method:ident) => {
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
                inst.$method(vrs, values)
            })
        }
    };
}

macro_rules! setter {
    ($name:ident, $t:ty, $method:ident) => {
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
                inst.$method(vrs, values)
            })
        }
    };
}

getter!(fmi2GetReal, fmi2Real, get_real);
getter!(fmi2GetInteger, fmi2Integer, get_integer);
getter!(fmi2GetBoolean, fmi2Boolean, get_boolean);
setter!(fmi2SetReal, fmi2Real, set_real);
setter!(fmi2SetInteger, fmi2Integer, set_integer);
setter!(fmi2SetBoolean, fmi2Boolean, set_boolean);

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    with_instance(c, F, |inst| {
        let vrs = try_status!(slice(inst, F, "the value reference array", vr, nvr));
        try_status!(slice_mut(inst, F, "the value array", value, nvr));
        inst.get_string(vrs)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: size_t,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    with_instance(c, F, |inst| {
        let vrs = try_status!(slice(inst, F, "the value reference array", vr, nvr));
        try_status!(slice(inst, F, "the value array", value, nvr));
        inst.set_string(vrs)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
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
