//! The hostile importer: every packaged FMU's shared library dlopened and called the way
//! careless or malicious importers call it. Each case must give the status the FMI 2.0
//! standard requires and exactly one logged message, and never crash. A summary of the
//! cases goes to target/hostile-summary.txt (scripts/test.sh prints it).

mod common;

use common::dl::{self, Fmu};
use common::{callbacks, Log};
use proptest::prelude::*;
use smc_fmu::fmi::ffi::*;
use smc_fmu::model::{Causality, ModelInfo, VarType};
use std::cell::{Cell, RefCell};
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

thread_local! {
    // Per test (each test runs on its own thread).
    static CASES: Cell<usize> = const { Cell::new(0) };
    static WRONG: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

fn cases() -> usize {
    CASES.with(Cell::get)
}

fn count_case() {
    CASES.with(|c| c.set(c.get() + 1));
}

fn info(id: &str) -> &'static ModelInfo {
    (smc_fmu::models::by_identifier(id).unwrap().info)()
}

/// Records one case; `ok` false is a wrong status or message count.
fn check(ok: bool, what: impl FnOnce() -> String) {
    count_case();
    if !ok {
        WRONG.with(|w| w.borrow_mut().push(what()));
    }
}

/// Serializes writes of the summary file by the tests running in parallel.
static SUMMARY: Mutex<()> = Mutex::new(());

fn report(section: &str, before: usize) {
    let n = cases() - before;
    let wrong = WRONG.with(|w| w.borrow().clone());
    let _guard = SUMMARY.lock().unwrap();
    let line = format!(
        "hostile {section}: {n} cases, 0 crashes, {} wrong statuses\n",
        wrong.len()
    );
    let path = dl::fmu_dir().parent().unwrap().join("hostile-summary.txt");
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    let mut lines: Vec<String> = text
        .lines()
        .filter(|l| !l.starts_with(&format!("hostile {section}:")))
        .map(String::from)
        .collect();
    lines.push(line.trim_end().to_string());
    lines.sort();
    let _ = std::fs::write(&path, lines.join("\n") + "\n");
    assert!(
        wrong.is_empty(),
        "{section}: {} wrong:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
}

/// One instance of a loaded FMU with its own log.
struct Inst<'a> {
    f: &'a Fmu,
    c: fmi2Component,
    log: Box<Log>,
    _cb: Box<fmi2CallbackFunctions>,
}

impl<'a> Inst<'a> {
    fn new(f: &'a Fmu) -> Inst<'a> {
        let log: Box<Log> = Box::default();
        let cb = Box::new(callbacks(&log));
        let c = unsafe { f.instantiate(&*cb) };
        assert!(!c.is_null());
        Inst { f, c, log, _cb: cb }
    }
    fn errors(&self) -> Vec<String> {
        self.log
            .borrow()
            .iter()
            .filter(|m| m.status >= fmi2Warning)
            .map(|m| m.text.clone())
            .collect()
    }
    fn clear(&self) {
        self.log.borrow_mut().clear();
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        unsafe { (self.f.api.fmi2FreeInstance)(self.c) };
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}
use Phase::*;

/// A fresh instance brought into `phase`, or None where the model cannot get there
/// (only the plant can fail a step).
fn in_phase<'a>(f: &'a Fmu, phase: Phase) -> Option<Inst<'a>> {
    let i = Inst::new(f);
    let a = &f.api;
    unsafe {
        match phase {
            Instantiated => {}
            Error => {
                assert_eq!((a.fmi2DoStep)(i.c, 0.0, 1e-3, 0), fmi2Error);
            }
            _ => {
                assert_eq!((a.fmi2SetupExperiment)(i.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
                assert_eq!((a.fmi2EnterInitializationMode)(i.c), fmi2OK);
                if phase == StepFailed {
                    if f.id != "SphericalMotor" {
                        return None;
                    }
                    let inf = info(&f.id);
                    let vr =
                        |n: &str| inf.variables.iter().find(|v| v.name == n).unwrap().vr as u32;
                    let (vrs, vals) = ([vr("q0[2]"), vr("dq0[2]")], [0.01, -1.0]);
                    assert_eq!((a.fmi2SetReal)(i.c, vrs.as_ptr(), 2, vals.as_ptr()), fmi2OK);
                }
                if phase != InitializationMode {
                    assert_eq!((a.fmi2ExitInitializationMode)(i.c), fmi2OK);
                }
                if phase == StepFailed {
                    assert_eq!((a.fmi2DoStep)(i.c, 0.0, 0.1, 0), fmi2Discard);
                }
                if phase == Terminated {
                    assert_eq!((a.fmi2Terminate)(i.c), fmi2OK);
                }
            }
        }
    }
    i.clear();
    Some(i)
}

const PHASES: [Phase; 6] = [
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];

/// The FMI 2.0 Co-Simulation state machine (standard, section 4.2.4), for the states this
/// FMU can reach: where each function may be called. Transcribed from the standard, not
/// from the implementation.
fn allowed_by_standard(func: &str) -> &'static [Phase] {
    const ALL: &[Phase] = &[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    const GET: &[Phase] = &[
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    const SET: &[Phase] = &[Instantiated, InitializationMode, StepComplete];
    match func {
        "fmi2SetDebugLogging" | "fmi2Reset" => ALL,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[Instantiated],
        "fmi2ExitInitializationMode" => &[InitializationMode],
        "fmi2Terminate" => &[StepComplete, StepFailed],
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => GET,
        "fmi2SetReal"
        | "fmi2SetInteger"
        | "fmi2SetBoolean"
        | "fmi2SetString"
        | "fmi2SetRealInputDerivatives" => SET,
        "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => ALL,
        "fmi2GetRealOutputDerivatives" => &[StepComplete, StepFailed, Terminated, Error],
        "fmi2DoStep" => &[StepComplete],
        "fmi2CancelStep" => &[], // only while an asynchronous step is in progress: never here
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => &[StepComplete, StepFailed, Terminated],
        f => panic!("{f}"),
    }
}

/// The status a call must give where it is allowed: capabilities this FMU does not have
/// are fmi2Error, status kinds it does not report are fmi2Discard.
fn status_when_allowed(func: &str) -> fmi2Status {
    match func {
        "fmi2GetDirectionalDerivative"
        | "fmi2SetRealInputDerivatives"
        | "fmi2GetRealOutputDerivatives" => fmi2Error,
        "fmi2GetStatus" | "fmi2GetIntegerStatus" | "fmi2GetStringStatus" => fmi2Discard,
        _ => fmi2OK,
    }
}

const FUNCS: [&str; 30] = [
    "fmi2SetDebugLogging",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// A state and its bytes from a donor instance, for the state functions.
struct Donor<'a> {
    inst: Inst<'a>,
    state: fmi2FMUstate,
    bytes: Vec<u8>,
}

fn donor(f: &Fmu) -> Donor<'_> {
    let inst = in_phase(f, StepComplete).unwrap();
    let a = &f.api;
    let mut state = null_mut();
    let mut size = 0;
    unsafe {
        assert_eq!((a.fmi2GetFMUstate)(inst.c, &mut state), fmi2OK);
        assert_eq!(
            (a.fmi2SerializedFMUstateSize)(inst.c, state, &mut size),
            fmi2OK
        );
    }
    let mut bytes = vec![0u8; size];
    unsafe {
        assert_eq!(
            (a.fmi2SerializeFMUstate)(inst.c, state, bytes.as_mut_ptr() as *mut c_char, size),
            fmi2OK
        )
    };
    Donor { inst, state, bytes }
}

/// Calls `func` on instance pointer `c` with well-formed arguments (n = 0 arrays, valid
/// states from the donor).
unsafe fn call(a: &dl::Api, c: fmi2Component, d: &Donor, func: &str) -> fmi2Status {
    let (mut x, mut n, mut st, mut b) = (0.0f64, 0i32, 0i32, 0i32);
    let mut s: fmi2String = null();
    match func {
        "fmi2SetDebugLogging" => (a.fmi2SetDebugLogging)(c, 0, 0, null()),
        "fmi2SetupExperiment" => (a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
        "fmi2EnterInitializationMode" => (a.fmi2EnterInitializationMode)(c),
        "fmi2ExitInitializationMode" => (a.fmi2ExitInitializationMode)(c),
        "fmi2Terminate" => (a.fmi2Terminate)(c),
        "fmi2Reset" => (a.fmi2Reset)(c),
        "fmi2GetReal" => (a.fmi2GetReal)(c, null(), 0, null_mut()),
        "fmi2GetInteger" => (a.fmi2GetInteger)(c, null(), 0, null_mut()),
        "fmi2GetBoolean" => (a.fmi2GetBoolean)(c, null(), 0, null_mut()),
        "fmi2GetString" => (a.fmi2GetString)(c, null(), 0, null_mut()),
        "fmi2SetReal" => (a.fmi2SetReal)(c, null(), 0, null()),
        "fmi2SetInteger" => (a.fmi2SetInteger)(c, null(), 0, null()),
        "fmi2SetBoolean" => (a.fmi2SetBoolean)(c, null(), 0, null()),
        "fmi2SetString" => (a.fmi2SetString)(c, null(), 0, null()),
        "fmi2GetFMUstate" => {
            let mut out = null_mut();
            let r = (a.fmi2GetFMUstate)(c, &mut out);
            if !out.is_null() {
                (a.fmi2FreeFMUstate)(d.inst.c, &mut out);
            }
            r
        }
        "fmi2SetFMUstate" => (a.fmi2SetFMUstate)(c, d.state),
        "fmi2FreeFMUstate" => {
            let mut none: fmi2FMUstate = null_mut();
            (a.fmi2FreeFMUstate)(c, &mut none)
        }
        "fmi2SerializedFMUstateSize" => {
            let mut size = 0;
            (a.fmi2SerializedFMUstateSize)(c, d.state, &mut size)
        }
        "fmi2SerializeFMUstate" => {
            let mut buf = vec![0u8; d.bytes.len()];
            (a.fmi2SerializeFMUstate)(c, d.state, buf.as_mut_ptr() as *mut c_char, buf.len())
        }
        "fmi2DeSerializeFMUstate" => {
            let mut out = null_mut();
            let r = (a.fmi2DeSerializeFMUstate)(
                c,
                d.bytes.as_ptr() as *const c_char,
                d.bytes.len(),
                &mut out,
            );
            if !out.is_null() {
                (a.fmi2FreeFMUstate)(d.inst.c, &mut out);
            }
            r
        }
        "fmi2GetDirectionalDerivative" => {
            (a.fmi2GetDirectionalDerivative)(c, null(), 0, null(), 0, null(), null_mut())
        }
        "fmi2SetRealInputDerivatives" => {
            (a.fmi2SetRealInputDerivatives)(c, null(), 0, null(), null())
        }
        "fmi2GetRealOutputDerivatives" => {
            (a.fmi2GetRealOutputDerivatives)(c, null(), 0, null(), null_mut())
        }
        "fmi2DoStep" => (a.fmi2DoStep)(c, 0.0, 1e-3, 0),
        "fmi2CancelStep" => (a.fmi2CancelStep)(c),
        "fmi2GetStatus" => (a.fmi2GetStatus)(c, 0, &mut st),
        "fmi2GetRealStatus" => (a.fmi2GetRealStatus)(c, 2, &mut x),
        "fmi2GetIntegerStatus" => (a.fmi2GetIntegerStatus)(c, 0, &mut n),
        "fmi2GetBooleanStatus" => (a.fmi2GetBooleanStatus)(c, 3, &mut b),
        "fmi2GetStringStatus" => (a.fmi2GetStringStatus)(c, 1, &mut s),
        f => panic!("{f}"),
    }
}

#[test]
fn every_function_in_every_state() {
    let before = cases();
    for id in dl::ALL {
        let f = Fmu::load(id);
        let d = donor(&f);
        for phase in PHASES {
            for func in FUNCS {
                let Some(i) = in_phase(&f, phase) else {
                    continue;
                };
                let status = unsafe { call(&f.api, i.c, &d, func) };
                let errors = i.errors();
                if allowed_by_standard(func).contains(&phase) {
                    let want = status_when_allowed(func);
                    let messages = if want == fmi2OK { 0 } else { 1 };
                    check(status == want && errors.len() == messages, || {
                        format!("{id} {func} in {phase:?}: status {status} (want {want}), messages {errors:?}")
                    });
                } else {
                    let named = errors.len() == 1
                        && errors[0].contains("illegal call sequence")
                        && errors[0].contains(func);
                    check(status == fmi2Error && named, || {
                        format!("{id} {func} in {phase:?}: status {status} (want 3), messages {errors:?}")
                    });
                    // The instance is in the Error state now; fmi2Reset recovers it.
                    let r = unsafe { (f.api.fmi2Reset)(i.c) };
                    check(r == fmi2OK, || {
                        format!("{id} reset after {func} in {phase:?}: {r}")
                    });
                }
            }
        }
    }
    report("call sequence", before);
}

/// One call on an instance pointer.
type Call<'a> = Box<dyn Fn(fmi2Component) -> fmi2Status + 'a>;

#[test]
fn null_instance_and_null_arrays() {
    let before = cases();
    for id in dl::ALL {
        let f = Fmu::load(id);
        let a = &f.api;
        let d = donor(&f);
        unsafe {
            // NULL and stale instance pointers: fmi2Error, nothing to log to.
            let mut junk = [0u64; 64];
            for c in [null_mut(), junk.as_mut_ptr() as fmi2Component] {
                for func in FUNCS {
                    let s = call(a, c, &d, func);
                    check(s == fmi2Error, || {
                        format!("{id} {func} on a bad instance pointer: {s}")
                    });
                }
                (a.fmi2FreeInstance)(c);
            }
            // NULL arrays with n > 0, in a state where the call is allowed.
            let vr = [0u32];
            let cases: Vec<(&str, Call)> = vec![
                (
                    "GetReal vr",
                    Box::new(|c| (a.fmi2GetReal)(c, null(), 1, [0.0].as_mut_ptr())),
                ),
                (
                    "GetReal value",
                    Box::new(|c| (a.fmi2GetReal)(c, vr.as_ptr(), 1, null_mut())),
                ),
                (
                    "GetInteger value",
                    Box::new(|c| (a.fmi2GetInteger)(c, vr.as_ptr(), 1, null_mut())),
                ),
                (
                    "GetBoolean value",
                    Box::new(|c| (a.fmi2GetBoolean)(c, vr.as_ptr(), 1, null_mut())),
                ),
                (
                    "GetString value",
                    Box::new(|c| (a.fmi2GetString)(c, vr.as_ptr(), 1, null_mut())),
                ),
                (
                    "SetReal vr",
                    Box::new(|c| (a.fmi2SetReal)(c, null(), 2, [0.0, 0.0].as_ptr())),
                ),
                (
                    "SetReal value",
                    Box::new(|c| (a.fmi2SetReal)(c, vr.as_ptr(), 1, null())),
                ),
                (
                    "SetInteger value",
                    Box::new(|c| (a.fmi2SetInteger)(c, vr.as_ptr(), 1, null())),
                ),
                (
                    "SetBoolean value",
                    Box::new(|c| (a.fmi2SetBoolean)(c, vr.as_ptr(), 1, null())),
                ),
                (
                    "SetString value",
                    Box::new(|c| (a.fmi2SetString)(c, vr.as_ptr(), 1, null())),
                ),
                (
                    "SetDebugLogging categories",
                    Box::new(|c| (a.fmi2SetDebugLogging)(c, 1, 3, null())),
                ),
                (
                    "GetFMUstate out",
                    Box::new(|c| (a.fmi2GetFMUstate)(c, null_mut())),
                ),
                (
                    "SetFMUstate state",
                    Box::new(|c| (a.fmi2SetFMUstate)(c, null_mut())),
                ),
                (
                    "FreeFMUstate out",
                    Box::new(|c| (a.fmi2FreeFMUstate)(c, null_mut())),
                ),
                (
                    "SerializedFMUstateSize size",
                    Box::new(|c| (a.fmi2SerializedFMUstateSize)(c, d.state, null_mut())),
                ),
                (
                    "SerializeFMUstate buffer",
                    Box::new(|c| (a.fmi2SerializeFMUstate)(c, d.state, null_mut(), d.bytes.len())),
                ),
                (
                    "SerializeFMUstate short",
                    Box::new(|c| {
                        (a.fmi2SerializeFMUstate)(c, d.state, [0 as c_char; 4].as_mut_ptr(), 4)
                    }),
                ),
                (
                    "DeSerializeFMUstate buffer",
                    Box::new(|c| (a.fmi2DeSerializeFMUstate)(c, null(), 100, &mut null_mut())),
                ),
                (
                    "DeSerializeFMUstate out",
                    Box::new(|c| {
                        (a.fmi2DeSerializeFMUstate)(
                            c,
                            d.bytes.as_ptr() as *const c_char,
                            d.bytes.len(),
                            null_mut(),
                        )
                    }),
                ),
                (
                    "GetRealStatus value",
                    Box::new(|c| (a.fmi2GetRealStatus)(c, 2, null_mut())),
                ),
                (
                    "GetBooleanStatus value",
                    Box::new(|c| (a.fmi2GetBooleanStatus)(c, 3, null_mut())),
                ),
                (
                    "GetRealStatus bad kind",
                    Box::new(|c| (a.fmi2GetRealStatus)(c, 99, &mut 0.0)),
                ),
            ];
            for (what, f_) in &cases {
                let i = in_phase(&f, StepComplete).unwrap();
                let s = f_(i.c);
                let e = i.errors();
                check(s == fmi2Error && e.len() == 1, || {
                    format!("{id} NULL {what}: status {s}, messages {e:?}")
                });
            }
        }
    }
    report("NULL pointers", before);
}

#[test]
fn unknown_value_references_and_wrong_types() {
    let before = cases();
    for id in dl::ALL {
        let f = Fmu::load(id);
        let a = &f.api;
        let inf = info(id);
        let n = inf.variables.len() as u32;
        let get = |i: &Inst, ty: VarType, vr: u32| unsafe {
            let (mut x, mut k, mut s) = (0.0, 0, null());
            match ty {
                VarType::Real => (a.fmi2GetReal)(i.c, &vr, 1, &mut x),
                VarType::Integer => (a.fmi2GetInteger)(i.c, &vr, 1, &mut k),
                VarType::Boolean => (a.fmi2GetBoolean)(i.c, &vr, 1, &mut k),
                VarType::String => (a.fmi2GetString)(i.c, &vr, 1, &mut s),
            }
        };
        let set = |i: &Inst, ty: VarType, vr: u32| unsafe {
            let s: fmi2String = c"x".as_ptr();
            match ty {
                VarType::Real => (a.fmi2SetReal)(i.c, &vr, 1, &0.5),
                VarType::Integer => (a.fmi2SetInteger)(i.c, &vr, 1, &1),
                VarType::Boolean => (a.fmi2SetBoolean)(i.c, &vr, 1, &1),
                VarType::String => (a.fmi2SetString)(i.c, &vr, 1, &s),
            }
        };
        let types = [
            VarType::Real,
            VarType::Integer,
            VarType::Boolean,
            VarType::String,
        ];
        for ty in types {
            for vr in [n, n + 1, 1000, u32::MAX] {
                for setter in [false, true] {
                    let i = in_phase(&f, InitializationMode).unwrap();
                    let s = if setter {
                        set(&i, ty, vr)
                    } else {
                        get(&i, ty, vr)
                    };
                    let e = i.errors();
                    check(
                        s == fmi2Error && e.len() == 1 && e[0].contains("not a variable"),
                        || format!("{id} {ty:?} vr {vr} set={setter}: {s} {e:?}"),
                    );
                }
            }
        }
        // Every variable through the accessors of the other types.
        for v in inf.variables {
            for ty in types.into_iter().filter(|t| *t != v.ty) {
                let i = in_phase(&f, InitializationMode).unwrap();
                let s = get(&i, ty, v.vr as u32);
                let e = i.errors();
                check(s == fmi2Error && e.len() == 1, || {
                    format!("{id} {} read as {ty:?}: {s} {e:?}", v.name)
                });
            }
            // And with its own type: allowed (outputs are readable in initialization mode).
            let i = in_phase(&f, InitializationMode).unwrap();
            let s = get(&i, v.ty, v.vr as u32);
            check(s == fmi2OK, || format!("{id} {} read: {s}", v.name));
            // Outputs are never set.
            if v.causality == Causality::Output {
                let i = in_phase(&f, StepComplete).unwrap();
                let s = set(&i, v.ty, v.vr as u32);
                check(s == fmi2Error && i.errors().len() == 1, || {
                    format!("{id} set output {}: {s}", v.name)
                });
            }
        }
    }
    report("value references and types", before);
}

/// What a huge but finite value does is documented in README ("Bad values"): refused by a
/// range or rule, or accepted and then either computed or refused by the step (an
/// overflowing state is fmi2Error); never a hang, a panic or a non-finite output.
#[test]
fn nan_inf_and_huge_values() {
    let before = cases();
    for id in dl::ALL {
        let f = Fmu::load(id);
        let a = &f.api;
        let inf = info(id);
        let settable = inf.variables.iter().filter(|v| {
            v.ty == VarType::Real && matches!(v.causality, Causality::Input | Causality::Parameter)
        });
        let outputs: Vec<u32> = inf
            .variables
            .iter()
            .filter(|v| v.ty == VarType::Real)
            .map(|v| v.vr as u32)
            .collect();
        for v in settable {
            let vr = v.vr as u32;
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let i = in_phase(&f, InitializationMode).unwrap();
                let s = unsafe { (a.fmi2SetReal)(i.c, &vr, 1, &x) };
                let e = i.errors();
                check(
                    s == fmi2Error && e.len() == 1 && e[0].contains("not a finite number"),
                    || format!("{id} {} = {x}: {s} {e:?}", v.name),
                );
            }
            for x in [1e300, -1e300, 1e-300] {
                let i = in_phase(&f, InitializationMode).unwrap();
                let s = unsafe { (a.fmi2SetReal)(i.c, &vr, 1, &x) };
                if s != fmi2OK {
                    check(s == fmi2Error && i.errors().len() == 1, || {
                        format!("{id} {} = {x}: {s}", v.name)
                    });
                    continue;
                }
                let mut status = unsafe { (a.fmi2ExitInitializationMode)(i.c) };
                let mut t = 0.0;
                for _ in 0..3 {
                    if status != fmi2OK {
                        break;
                    }
                    status = unsafe { (a.fmi2DoStep)(i.c, t, 1e-3, 0) };
                    t += 1e-3;
                }
                let mut out = vec![0.0f64; outputs.len()];
                let g = unsafe {
                    (a.fmi2GetReal)(i.c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr())
                };
                let finite = g != fmi2OK || out.iter().all(|y| y.is_finite());
                let logged = status == fmi2OK || !i.errors().is_empty();
                check(
                    [fmi2OK, fmi2Discard, fmi2Error].contains(&status) && finite && logged,
                    || {
                        format!("{id} {} = {x}: step {status}, get {g}, finite {finite}, logged {logged}", v.name)
                    },
                );
            }
        }
        // Communication steps of every size: refused, or done. The plant refuses a step
        // that needs more than 1e7 RK4 substeps; a controller's step costs the same for
        // any h.
        for h in [f64::NAN, f64::INFINITY, -1.0, 0.0, 1e300, 1e9] {
            let i = in_phase(&f, StepComplete).unwrap();
            let s = unsafe { (a.fmi2DoStep)(i.c, 0.0, h, 0) };
            let refused = !(h > 0.0 && h.is_finite()) || id == "SphericalMotor";
            let want = if refused { (fmi2Error, 1) } else { (fmi2OK, 0) };
            check((s, i.errors().len()) == want, || {
                format!("{id} doStep h = {h}: {s} {:?}", i.errors())
            });
        }
        for t in [f64::NAN, 1.0, -1.0] {
            let i = in_phase(&f, StepComplete).unwrap();
            let s = unsafe { (a.fmi2DoStep)(i.c, t, 1e-3, 0) };
            check(s == fmi2Error && i.errors().len() == 1, || {
                format!("{id} doStep t = {t}: {s}")
            });
        }
    }
    report("NaN, Inf and huge values", before);
}

/// Bytes of a valid serialized state of each model.
fn valid_states() -> Vec<(String, Vec<u8>)> {
    dl::ALL
        .iter()
        .map(|id| {
            let f = Fmu::load(id);
            let d = donor(&f);
            let b = d.bytes.clone();
            drop(d);
            (id.to_string(), b)
        })
        .collect()
}

fn deserialize_is_refused(f: &Fmu, bytes: &[u8]) -> bool {
    let i = in_phase(f, StepComplete).unwrap();
    let mut out = null_mut();
    let s = unsafe {
        (f.api.fmi2DeSerializeFMUstate)(i.c, bytes.as_ptr() as *const c_char, bytes.len(), &mut out)
    };
    let ok = s == fmi2Error && out.is_null() && i.errors().len() == 1;
    count_case();
    ok
}

#[test]
fn deserialize_refuses_truncated_flipped_foreign_and_random_buffers() {
    let before = cases();
    let states = valid_states();
    for (id, good) in &states {
        let f = Fmu::load(id);
        // Another model's valid state.
        for (other, bytes) in &states {
            if other != id {
                check(deserialize_is_refused(&f, bytes), || {
                    format!("{id} accepted a state of {other}")
                });
            }
        }
        let len = good.len();
        let config = ProptestConfig {
            cases: 700,
            failure_persistence: None,
            ..ProptestConfig::default()
        };
        // A runner per property: a runner counts its cases across runs.
        let runner = || proptest::test_runner::TestRunner::new(config.clone());
        runner()
            .run(&(0..len), |cut| {
                prop_assert!(
                    deserialize_is_refused(&f, &good[..cut]),
                    "{id}: truncated to {cut}"
                );
                Ok(())
            })
            .unwrap();
        runner()
            .run(&proptest::collection::vec(0..len * 8, 1..4), |bits| {
                let mut b = good.clone();
                for bit in &bits {
                    b[bit / 8] ^= 1 << (bit % 8);
                }
                // Flipping the same bit twice restores it: only real changes count.
                prop_assume!(b != *good);
                prop_assert!(
                    deserialize_is_refused(&f, &b),
                    "{id}: bits {bits:?} flipped"
                );
                Ok(())
            })
            .unwrap();
        runner()
            .run(&proptest::collection::vec(any::<u8>(), 0..2 * len), |b| {
                prop_assert!(deserialize_is_refused(&f, &b), "{id}: random buffer");
                Ok(())
            })
            .unwrap();
        // Random bytes behind a valid header.
        runner()
            .run(&proptest::collection::vec(any::<u8>(), 0..len), |tail| {
                let mut b = good[..good.len().min(40)].to_vec();
                b.extend(tail);
                prop_assume!(b != *good);
                prop_assert!(
                    deserialize_is_refused(&f, &b),
                    "{id}: valid header, random body"
                );
                Ok(())
            })
            .unwrap();
    }
    report("deserialization", before);
}

struct Shared(Fmu);
// SAFETY: the loaded library is made for concurrent use of distinct instances; the Fmu
// holds only function pointers and the library handle.
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

/// Every FMU for 0.5 s: the plant alone with the disturbance, and a closed loop per
/// controller. Returns all outputs at every step, as bits.
fn workload(fmus: &[Shared]) -> Vec<u64> {
    let mut out = Vec::new();
    let plant = &fmus[0].0;
    let pinfo = info("SphericalMotor");
    let pvr = |n: &str| pinfo.variables.iter().find(|v| v.name == n).unwrap().vr as u32;
    let p_out: Vec<u32> = ["q[1]", "q[2]", "q[3]", "dq[1]", "dq[2]", "dq[3]"]
        .iter()
        .map(|n| pvr(n))
        .collect();
    let p_in: Vec<u32> = ["tau[1]", "tau[2]", "tau[3]"]
        .iter()
        .map(|n| pvr(n))
        .collect();
    for ctrl in &fmus[1..] {
        let c = &ctrl.0;
        let cinfo = info(&c.id);
        let cvr = |n: &str| cinfo.variables.iter().find(|v| v.name == n).unwrap().vr as u32;
        let c_in: Vec<u32> = ["q[1]", "q[2]", "q[3]", "dq[1]", "dq[2]", "dq[3]"]
            .iter()
            .map(|n| cvr(n))
            .collect();
        let c_out: Vec<u32> = ["tau[1]", "tau[2]", "tau[3]"]
            .iter()
            .map(|n| cvr(n))
            .collect();
        let p = in_phase(plant, InitializationMode).unwrap();
        unsafe {
            let std = pvr("disturbance_std");
            (plant.api.fmi2SetReal)(p.c, &std, 1, &0.3);
            (plant.api.fmi2ExitInitializationMode)(p.c);
        }
        let k = in_phase(c, StepComplete).unwrap();
        let (mut y, mut u) = (vec![0.0f64; 6], vec![0.0f64; 3]);
        for step in 0..500 {
            let t = step as f64 * 1e-3;
            unsafe {
                (plant.api.fmi2GetReal)(p.c, p_out.as_ptr(), 6, y.as_mut_ptr());
                (c.api.fmi2SetReal)(k.c, c_in.as_ptr(), 6, y.as_ptr());
                (c.api.fmi2GetReal)(k.c, c_out.as_ptr(), 3, u.as_mut_ptr());
                (plant.api.fmi2SetReal)(p.c, p_in.as_ptr(), 3, u.as_ptr());
                assert_eq!((plant.api.fmi2DoStep)(p.c, t, 1e-3, 0), fmi2OK);
                assert_eq!((c.api.fmi2DoStep)(k.c, t, 1e-3, 0), fmi2OK);
            }
            out.extend(y.iter().chain(&u).map(|x| x.to_bits()));
        }
    }
    out
}

#[test]
fn eight_threads_give_the_single_threaded_results() {
    let before = cases();
    let fmus: Vec<Shared> = dl::ALL.iter().map(|id| Shared(Fmu::load(id))).collect();
    let alone = workload(&fmus);
    let results: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8).map(|_| s.spawn(|| workload(&fmus))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (k, r) in results.iter().enumerate() {
        check(*r == alone, || {
            format!("thread {k} differs from the single-threaded run")
        });
    }
    report("threads", before);
}

#[test]
fn each_library_instantiates_only_its_own_model() {
    // One shared library serves every model, but inside <Model>.fmu (named <Model>.so)
    // it accepts only that model's GUID.
    let before = cases();
    let fmus: Vec<Fmu> = dl::ALL.iter().map(|id| Fmu::load(id)).collect();
    for f in &fmus {
        for other in &fmus {
            let log: Box<Log> = Box::default();
            let cb = callbacks(&log);
            let guid = CString::new(other.guid.as_str()).unwrap();
            let c = unsafe {
                (f.api.fmi2Instantiate)(
                    c"x".as_ptr(),
                    fmi2CoSimulation,
                    guid.as_ptr(),
                    null(),
                    &cb,
                    0,
                    0,
                )
            };
            let messages: Vec<String> = log.borrow().iter().map(|m| m.text.clone()).collect();
            if f.id == other.id {
                check(!c.is_null() && messages.is_empty(), || {
                    format!("{} refused its own GUID: {messages:?}", f.id)
                });
                unsafe { (f.api.fmi2FreeInstance)(c) };
            } else {
                let named = messages.len() == 1
                    && messages[0].contains("does not match")
                    && messages[0].contains(&f.guid);
                check(c.is_null() && named, || {
                    format!("{} accepted {}'s GUID: {messages:?}", f.id, other.id)
                });
            }
        }
    }
    report("GUIDs", before);
}
