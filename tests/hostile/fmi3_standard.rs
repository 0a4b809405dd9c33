//! The FMI 3.0 side of the hostile importer: instances of the FMI 3.0 FMUs brought into each
//! state, the FMI 3.0 Co-Simulation state machine as the standard states it (section 4.2,
//! for the states this FMU can reach: no Configuration, Event or Intermediate Update Mode),
//! and one well-formed call of every function.

use crate::common::dl3::{Fmu3, Messages};
use crate::support::*;
use smc_fmu::fmi::fmi3::*;
use std::ptr::{null, null_mut};

/// One FMI 3.0 instance with its own log.
pub struct Inst3<'a> {
    pub f: &'a Fmu3,
    pub c: fmi3Instance,
    pub log: Box<Messages>,
}

impl<'a> Inst3<'a> {
    pub fn new(f: &'a Fmu3) -> Inst3<'a> {
        let log: Box<Messages> = Box::default();
        let c = unsafe { f.instantiate(&log) };
        assert!(!c.is_null(), "{:?}", log.borrow());
        Inst3 { f, c, log }
    }
    /// A Model Exchange instance (the plant's).
    pub fn new_me(f: &'a Fmu3) -> Inst3<'a> {
        let log: Box<Messages> = Box::default();
        let c = unsafe { f.instantiate_me(&log) };
        assert!(!c.is_null(), "{:?}", log.borrow());
        Inst3 { f, c, log }
    }
    /// The messages logged with a status other than fmi3OK.
    pub fn errors(&self) -> Vec<String> {
        let log = self.log.borrow();
        log.iter()
            .filter(|m| m.0 != fmi3OK)
            .map(|m| m.2.clone())
            .collect()
    }
    pub fn clear(&self) {
        self.log.borrow_mut().clear();
    }
}

impl Drop for Inst3<'_> {
    fn drop(&mut self) {
        unsafe { (self.f.api.fmi3FreeInstance)(self.c) };
    }
}

/// The FMI 3.0 value reference of variable `name` of model `id` (the FMI 2.0 one of its
/// first element).
pub fn vr3(id: &str, name: &str) -> u32 {
    let iface = interface::by_identifier(id).unwrap();
    iface.variables.iter().find(|v| v.name == name).unwrap().vr
}

/// Runs fmi3DoStep with out arguments; the status.
pub unsafe fn step3(a: &crate::common::dl3::Api3, c: fmi3Instance, t: f64, h: f64) -> fmi3Status {
    let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    (a.fmi3DoStep)(c, t, h, 0, &mut e, &mut term, &mut early, &mut last)
}

thread_local! {
    /// The phase `in_phase3` last made, for the calls whose well-formed arguments depend on
    /// it (the dependencies of an output differ before and after initialization).
    static LAST_PHASE: std::cell::Cell<Phase> = const { std::cell::Cell::new(Instantiated) };
}

/// A fresh FMI 3.0 instance brought into `phase` (None: only the plant can fail a step).
pub fn in_phase3(f: &Fmu3, phase: Phase) -> Option<Inst3<'_>> {
    LAST_PHASE.with(|p| p.set(phase));
    let i = Inst3::new(f);
    let a = &f.api;
    unsafe {
        match phase {
            Instantiated => {}
            Error => assert_eq!(step3(a, i.c, 0.0, 1e-3), fmi3Error),
            _ => {
                assert_eq!(
                    (a.fmi3EnterInitializationMode)(i.c, 0, 0.0, 0.0, 0, 0.0),
                    fmi3OK
                );
                if phase == StepFailed {
                    if f.id != "SphericalMotor" {
                        return None;
                    }
                    // Near the singularity beta = 0 and heading into it.
                    let (q0, dq0) = ([0.0, 0.01, 0.0], [0.0, -1.0, 0.0]);
                    let set = |n: &str, x: &[f64; 3]| {
                        (a.fmi3SetFloat64)(i.c, &vr3(&f.id, n), 1, x.as_ptr(), 3)
                    };
                    assert_eq!(set("q0", &q0), fmi3OK);
                    assert_eq!(set("dq0", &dq0), fmi3OK);
                }
                if phase != InitializationMode {
                    assert_eq!((a.fmi3ExitInitializationMode)(i.c), fmi3OK);
                }
                if phase == StepFailed {
                    // Stops early: fmi3OK with terminateSimulation.
                    let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
                    let r =
                        (a.fmi3DoStep)(i.c, 0.0, 0.1, 0, &mut e, &mut term, &mut early, &mut last);
                    assert_eq!((r, term), (fmi3OK, 1));
                }
                if phase == Terminated {
                    assert_eq!((a.fmi3Terminate)(i.c), fmi3OK);
                }
            }
        }
    }
    i.clear();
    Some(i)
}

/// Functions of what this FMU does not provide: fmi3Error with the reason, in any state.
pub const UNSUPPORTED: [&str; 30] = [
    "fmi3EnterEventMode",
    "fmi3EnterStepMode",
    "fmi3UpdateDiscreteStates",
    "fmi3EvaluateDiscreteStates",
    "fmi3GetOutputDerivatives",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetClock",
    "fmi3SetClock",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3ActivateModelPartition",
];

/// Getters and setters of the types no model has (with n = 0 they only check the state).
pub const ABSENT_TYPES: [&str; 10] = [
    "Float32", "Int8", "UInt8", "Int16", "UInt16", "UInt32", "Int64", "UInt64", "String", "Binary",
];

/// Every fmi3 function that takes an instance: the provided ones, then the refusing ones.
pub fn funcs3() -> Vec<String> {
    let mut f: Vec<String> = [
        "fmi3SetDebugLogging",
        "fmi3EnterInitializationMode",
        "fmi3ExitInitializationMode",
        "fmi3Terminate",
        "fmi3Reset",
        "fmi3GetFloat64",
        "fmi3GetInt32",
        "fmi3GetBoolean",
        "fmi3SetFloat64",
        "fmi3SetInt32",
        "fmi3SetBoolean",
        "fmi3GetNumberOfVariableDependencies",
        "fmi3GetVariableDependencies",
        "fmi3GetFMUState",
        "fmi3SetFMUState",
        "fmi3FreeFMUState",
        "fmi3SerializedFMUStateSize",
        "fmi3SerializeFMUState",
        "fmi3DeserializeFMUState",
        "fmi3DoStep",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for t in ABSENT_TYPES {
        f.push(format!("fmi3Get{t}"));
        f.push(format!("fmi3Set{t}"));
    }
    f.extend(UNSUPPORTED.iter().map(|s| s.to_string()));
    f
}

/// Where each function may be called, transcribed from the FMI 3.0 standard's CS state
/// machine (not from the implementation), for the states this FMU can reach.
pub fn allowed3(func: &str) -> &'static [Phase] {
    const ALL: &[Phase] = &PHASES;
    // 2.3.2: in Instantiated, "get variable start values" (the calls here read none).
    const GET: &[Phase] = &[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    const SET: &[Phase] = &[Instantiated, InitializationMode, StepComplete];
    match func {
        "fmi3SetDebugLogging" | "fmi3Reset" => ALL,
        "fmi3EnterInitializationMode" => &[Instantiated],
        "fmi3ExitInitializationMode" => &[InitializationMode],
        "fmi3Terminate" => &[StepComplete, StepFailed],
        "fmi3DoStep" => &[StepComplete],
        "fmi3GetNumberOfVariableDependencies" | "fmi3GetVariableDependencies" => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
        ],
        f if f.contains("FMUState") => ALL,
        f if UNSUPPORTED.contains(&f) => ALL,
        f if f.starts_with("fmi3Get") => GET,
        f if f.starts_with("fmi3Set") => SET,
        f => panic!("{f}"),
    }
}

/// The status where allowed: what is not provided is fmi3Error.
pub fn status_when_allowed3(func: &str) -> fmi3Status {
    if UNSUPPORTED.contains(&func) {
        fmi3Error
    } else {
        fmi3OK
    }
}

/// A state and its bytes from a donor instance in Step Mode.
pub struct Donor3<'a> {
    /// Keeps the state alive (freed with its instance).
    pub _inst: Inst3<'a>,
    pub state: fmi3FMUState,
    pub bytes: Vec<u8>,
}

pub fn donor3(f: &Fmu3) -> Donor3<'_> {
    let inst = in_phase3(f, StepComplete).unwrap();
    let a = &f.api;
    let (mut state, mut size) = (null_mut(), 0);
    unsafe {
        assert_eq!((a.fmi3GetFMUState)(inst.c, &mut state), fmi3OK);
        assert_eq!(
            (a.fmi3SerializedFMUStateSize)(inst.c, state, &mut size),
            fmi3OK
        );
    }
    let mut bytes = vec![0u8; size];
    unsafe {
        assert_eq!(
            (a.fmi3SerializeFMUState)(inst.c, state, bytes.as_mut_ptr(), size),
            fmi3OK
        )
    };
    Donor3 {
        _inst: inst,
        state,
        bytes,
    }
}

/// The output whose dependencies `fmi3GetNumberOfVariableDependencies` is asked for.
fn first_output(id: &str) -> u32 {
    interface::by_identifier(id).unwrap().outputs[0].0
}

/// Runs `f` with a state of instance `c` itself (other instances' states are refused), or
/// the donor's where `c` gives none.
unsafe fn with_own3(
    a: &crate::common::dl3::Api3,
    c: fmi3Instance,
    d: &Donor3,
    f: impl FnOnce(fmi3FMUState) -> fmi3Status,
) -> fmi3Status {
    let mut own = null_mut();
    if c.is_null() || (a.fmi3GetFMUState)(c, &mut own) != fmi3OK {
        return f(d.state);
    }
    let r = f(own);
    (a.fmi3FreeFMUState)(c, &mut own);
    r
}

/// Calls `func` on instance pointer `c` with well-formed arguments (n = 0 arrays, valid
/// states of `c` or the donor's, valid out pointers).
pub unsafe fn call3(f: &Fmu3, c: fmi3Instance, d: &Donor3, func: &str) -> fmi3Status {
    let a = &f.api;
    let (mut x, mut n, mut b, mut u) = (0.0f64, 0usize, 0u8, 0u64);
    let (mut q, mut k) = (0i32, 0i32);
    let bp = &mut b as *mut u8;
    match func {
        "fmi3SetDebugLogging" => (a.fmi3SetDebugLogging)(c, 0, 0, null()),
        "fmi3EnterInitializationMode" => (a.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0),
        "fmi3ExitInitializationMode" => (a.fmi3ExitInitializationMode)(c),
        "fmi3Terminate" => (a.fmi3Terminate)(c),
        "fmi3Reset" => (a.fmi3Reset)(c),
        "fmi3GetFloat64" => (a.fmi3GetFloat64)(c, null(), 0, null_mut(), 0),
        "fmi3GetInt32" => (a.fmi3GetInt32)(c, null(), 0, null_mut(), 0),
        "fmi3GetBoolean" => (a.fmi3GetBoolean)(c, null(), 0, null_mut(), 0),
        "fmi3SetFloat64" => (a.fmi3SetFloat64)(c, null(), 0, null(), 0),
        "fmi3SetInt32" => (a.fmi3SetInt32)(c, null(), 0, null(), 0),
        "fmi3SetBoolean" => (a.fmi3SetBoolean)(c, null(), 0, null(), 0),
        "fmi3GetFloat32" => (a.fmi3GetFloat32)(c, null(), 0, null_mut(), 0),
        "fmi3SetFloat32" => (a.fmi3SetFloat32)(c, null(), 0, null(), 0),
        "fmi3GetInt8" => (a.fmi3GetInt8)(c, null(), 0, null_mut(), 0),
        "fmi3SetInt8" => (a.fmi3SetInt8)(c, null(), 0, null(), 0),
        "fmi3GetUInt8" => (a.fmi3GetUInt8)(c, null(), 0, null_mut(), 0),
        "fmi3SetUInt8" => (a.fmi3SetUInt8)(c, null(), 0, null(), 0),
        "fmi3GetInt16" => (a.fmi3GetInt16)(c, null(), 0, null_mut(), 0),
        "fmi3SetInt16" => (a.fmi3SetInt16)(c, null(), 0, null(), 0),
        "fmi3GetUInt16" => (a.fmi3GetUInt16)(c, null(), 0, null_mut(), 0),
        "fmi3SetUInt16" => (a.fmi3SetUInt16)(c, null(), 0, null(), 0),
        "fmi3GetUInt32" => (a.fmi3GetUInt32)(c, null(), 0, null_mut(), 0),
        "fmi3SetUInt32" => (a.fmi3SetUInt32)(c, null(), 0, null(), 0),
        "fmi3GetInt64" => (a.fmi3GetInt64)(c, null(), 0, null_mut(), 0),
        "fmi3SetInt64" => (a.fmi3SetInt64)(c, null(), 0, null(), 0),
        "fmi3GetUInt64" => (a.fmi3GetUInt64)(c, null(), 0, null_mut(), 0),
        "fmi3SetUInt64" => (a.fmi3SetUInt64)(c, null(), 0, null(), 0),
        "fmi3GetString" => (a.fmi3GetString)(c, null(), 0, null_mut(), 0),
        "fmi3SetString" => (a.fmi3SetString)(c, null(), 0, null(), 0),
        "fmi3GetBinary" => (a.fmi3GetBinary)(c, null(), 0, null_mut(), null_mut(), 0),
        "fmi3SetBinary" => (a.fmi3SetBinary)(c, null(), 0, null(), null(), 0),
        "fmi3GetNumberOfVariableDependencies" => {
            (a.fmi3GetNumberOfVariableDependencies)(c, first_output(&f.id), &mut n)
        }
        "fmi3GetVariableDependencies" => {
            let out = first_output(&f.id);
            let iface = interface::by_identifier(&f.id).unwrap();
            let initial = matches!(
                LAST_PHASE.with(|p| p.get()),
                Instantiated | InitializationMode
            );
            let table = if initial {
                iface.initial
            } else {
                iface.outputs
            };
            let deps = table.iter().find(|(o, _)| *o == out).unwrap().1.len();
            let (mut e1, mut iv, mut e2, mut kinds) =
                (vec![0; deps], vec![0; deps], vec![0; deps], vec![0; deps]);
            let p = |v: &mut Vec<usize>| v.as_mut_ptr();
            let (pe1, pe2) = (p(&mut e1), p(&mut e2));
            (a.fmi3GetVariableDependencies)(
                c,
                out,
                pe1,
                iv.as_mut_ptr(),
                pe2,
                kinds.as_mut_ptr(),
                deps,
            )
        }
        "fmi3GetFMUState" => {
            let mut out = null_mut();
            let r = (a.fmi3GetFMUState)(c, &mut out);
            if !out.is_null() {
                (a.fmi3FreeFMUState)(c, &mut out);
            }
            r
        }
        "fmi3SetFMUState" => with_own3(a, c, d, |s| (a.fmi3SetFMUState)(c, s)),
        "fmi3FreeFMUState" => {
            let mut none: fmi3FMUState = null_mut();
            (a.fmi3FreeFMUState)(c, &mut none)
        }
        "fmi3SerializedFMUStateSize" => {
            with_own3(a, c, d, |s| (a.fmi3SerializedFMUStateSize)(c, s, &mut n))
        }
        "fmi3SerializeFMUState" => {
            let mut buf = vec![0u8; d.bytes.len()];
            with_own3(a, c, d, |s| {
                (a.fmi3SerializeFMUState)(c, s, buf.as_mut_ptr(), buf.len())
            })
        }
        "fmi3DeserializeFMUState" => {
            let mut out = null_mut();
            let r = (a.fmi3DeserializeFMUState)(c, d.bytes.as_ptr(), d.bytes.len(), &mut out);
            if !out.is_null() {
                (a.fmi3FreeFMUState)(c, &mut out);
            }
            r
        }
        "fmi3DoStep" => step3(a, c, 0.0, 1e-3),
        "fmi3EnterEventMode" => (a.fmi3EnterEventMode)(c),
        "fmi3EnterStepMode" => (a.fmi3EnterStepMode)(c),
        "fmi3UpdateDiscreteStates" => (a.fmi3UpdateDiscreteStates)(c, bp, bp, bp, bp, bp, &mut x),
        "fmi3EvaluateDiscreteStates" => (a.fmi3EvaluateDiscreteStates)(c),
        "fmi3GetOutputDerivatives" => {
            (a.fmi3GetOutputDerivatives)(c, null(), 0, null(), null_mut(), 0)
        }
        "fmi3GetDirectionalDerivative" => {
            (a.fmi3GetDirectionalDerivative)(c, null(), 0, null(), 0, null(), 0, null_mut(), 0)
        }
        "fmi3GetAdjointDerivative" => {
            (a.fmi3GetAdjointDerivative)(c, null(), 0, null(), 0, null(), 0, null_mut(), 0)
        }
        "fmi3EnterConfigurationMode" => (a.fmi3EnterConfigurationMode)(c),
        "fmi3ExitConfigurationMode" => (a.fmi3ExitConfigurationMode)(c),
        "fmi3GetClock" => (a.fmi3GetClock)(c, null(), 0, null_mut()),
        "fmi3SetClock" => (a.fmi3SetClock)(c, null(), 0, null()),
        "fmi3GetIntervalDecimal" => (a.fmi3GetIntervalDecimal)(c, null(), 0, &mut x, &mut q),
        "fmi3GetIntervalFraction" => {
            (a.fmi3GetIntervalFraction)(c, null(), 0, &mut u, &mut u, &mut q)
        }
        "fmi3GetShiftDecimal" => (a.fmi3GetShiftDecimal)(c, null(), 0, &mut x),
        "fmi3GetShiftFraction" => (a.fmi3GetShiftFraction)(c, null(), 0, &mut u, &mut u),
        "fmi3SetIntervalDecimal" => (a.fmi3SetIntervalDecimal)(c, null(), 0, &x),
        "fmi3SetIntervalFraction" => (a.fmi3SetIntervalFraction)(c, null(), 0, &u, &u),
        "fmi3SetShiftDecimal" => (a.fmi3SetShiftDecimal)(c, null(), 0, &x),
        "fmi3SetShiftFraction" => (a.fmi3SetShiftFraction)(c, null(), 0, &u, &u),
        "fmi3EnterContinuousTimeMode" => (a.fmi3EnterContinuousTimeMode)(c),
        "fmi3CompletedIntegratorStep" => (a.fmi3CompletedIntegratorStep)(c, 1, bp, bp),
        "fmi3SetTime" => (a.fmi3SetTime)(c, 0.0),
        "fmi3SetContinuousStates" => (a.fmi3SetContinuousStates)(c, null(), 0),
        "fmi3GetContinuousStateDerivatives" => {
            (a.fmi3GetContinuousStateDerivatives)(c, null_mut(), 0)
        }
        "fmi3GetEventIndicators" => (a.fmi3GetEventIndicators)(c, null_mut(), 0),
        "fmi3GetContinuousStates" => (a.fmi3GetContinuousStates)(c, null_mut(), 0),
        "fmi3GetNominalsOfContinuousStates" => {
            (a.fmi3GetNominalsOfContinuousStates)(c, null_mut(), 0)
        }
        "fmi3GetNumberOfEventIndicators" => (a.fmi3GetNumberOfEventIndicators)(c, &mut n),
        "fmi3GetNumberOfContinuousStates" => (a.fmi3GetNumberOfContinuousStates)(c, &mut n),
        "fmi3ActivateModelPartition" => {
            k += 1;
            (a.fmi3ActivateModelPartition)(c, k as u32, 0.0)
        }
        f => panic!("{f}"),
    }
}
