//! The hostile importer on the plant's FMI 2.0 Model Exchange interface: every function in
//! every state of the ME state machine (transcribed from the standard, section 3.2.3, for
//! the states this FMU can reach), the functions of the other interface type, NULL
//! arrays and out arguments, wrong array sizes, non-finite states and times, and the
//! controllers refusing Model Exchange.

use crate::common::dl::{Fmu, ALL};
use crate::support::*;
use smc_fmu::fmi::fmi2::*;
use std::ptr::{null, null_mut};

const NX: usize = 6;
const NZ: usize = 1;

/// The states of the ME state machine this FMU can reach (FMI 2.0 and 3.0 alike).
/// `Stopping` is Event Mode after an event update that set terminateSimulation (every Event
/// Mode call stays allowed there, FMI 2.0 section 3.2.3: the importer should terminate); `Failed`
/// is where an error leaves the instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MePhase {
    Instantiated,
    Initialization,
    Event,
    ContinuousTime,
    Stopping,
    Terminated,
    Failed,
}
use MePhase as M;

pub const ME_PHASES: [MePhase; 7] = [
    M::Instantiated,
    M::Initialization,
    M::Event,
    M::ContinuousTime,
    M::Stopping,
    M::Terminated,
    M::Failed,
];

fn plant() -> Fmu {
    Fmu::load("SphericalMotor")
}

/// A fresh ME instance of the plant brought into `phase`.
fn in_me_phase(f: &Fmu, phase: MePhase) -> Inst<'_> {
    let i = Inst::new_as(f, fmi2ModelExchange);
    let a = &f.api;
    unsafe {
        if phase == M::Failed {
            assert_eq!((a.fmi2ExitInitializationMode)(i.c), fmi2Error);
        } else if phase != M::Instantiated {
            assert_eq!((a.fmi2SetupExperiment)(i.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            assert_eq!((a.fmi2EnterInitializationMode)(i.c), fmi2OK);
            if phase == M::Stopping {
                // |sin beta| between the accelerations' threshold (1e-6) and the event
                // indicator's (2e-6): defined, but the first event update stops.
                let vr = info("SphericalMotor")
                    .variables
                    .iter()
                    .find(|v| v.name == "q0[2]")
                    .unwrap()
                    .vr as u32;
                assert_eq!((a.fmi2SetReal)(i.c, &vr, 1, &1.5e-6), fmi2OK);
            }
            if phase != M::Initialization {
                assert_eq!((a.fmi2ExitInitializationMode)(i.c), fmi2OK);
            }
            if phase == M::Stopping {
                let mut info = fmi2EventInfo::default();
                assert_eq!((a.fmi2NewDiscreteStates)(i.c, &mut info), fmi2Warning);
                assert_eq!(info.terminateSimulation, 1);
            }
            if phase == M::ContinuousTime {
                assert_eq!((a.fmi2EnterContinuousTimeMode)(i.c), fmi2OK);
            }
            if phase == M::Terminated {
                assert_eq!((a.fmi2Terminate)(i.c), fmi2OK);
            }
        }
    }
    i.clear();
    i
}

const FUNCS: [&str; 19] = [
    "fmi2SetDebugLogging",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2SetReal",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2GetFMUstate",
];

/// FMI 2.0 Model Exchange (section 3.2.3 of 2.0.4): where each function may be called.
fn allowed(func: &str) -> &'static [MePhase] {
    const ALL_BUT_FAILED_ENDS: &[MePhase] = &ME_PHASES;
    const GET: &[MePhase] = &[
        M::Initialization,
        M::Event,
        M::ContinuousTime,
        M::Stopping,
        M::Terminated,
        M::Failed,
    ];
    match func {
        "fmi2SetDebugLogging" | "fmi2Reset" | "fmi2GetFMUstate" => ALL_BUT_FAILED_ENDS,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[M::Instantiated],
        "fmi2ExitInitializationMode" => &[M::Initialization],
        "fmi2Terminate" => &[M::Event, M::ContinuousTime, M::Stopping],
        "fmi2GetReal"
        | "fmi2GetDerivatives"
        | "fmi2GetEventIndicators"
        | "fmi2GetContinuousStates" => GET,
        "fmi2GetNominalsOfContinuousStates" => &[
            M::Instantiated,
            M::Initialization,
            M::Event,
            M::ContinuousTime,
            M::Stopping,
            M::Terminated,
            M::Failed,
        ],
        "fmi2SetReal" => &[
            M::Instantiated,
            M::Initialization,
            M::Event,
            M::Stopping,
            M::ContinuousTime,
        ],
        "fmi2EnterEventMode" => &[M::Event, M::Stopping, M::ContinuousTime],
        "fmi2CompletedIntegratorStep" | "fmi2SetContinuousStates" => &[M::ContinuousTime],
        "fmi2NewDiscreteStates" | "fmi2EnterContinuousTimeMode" => &[M::Event, M::Stopping],
        // Event Mode only for an FMU without continuous states.
        "fmi2SetTime" => &[M::ContinuousTime],
        f => panic!("{f}"),
    }
}

/// One well-formed call of `func` (the input tau[1] for get/set, arrays of the right size).
unsafe fn call(a: &crate::common::dl::Api, c: fmi2Component, func: &str) -> fmi2Status {
    let (mut x, mut z, mut info) = ([0.5; NX], [0.0; NZ], fmi2EventInfo::default());
    let (mut b1, mut b2, tau) = (0, 0, 12u32);
    let mut state = null_mut();
    match func {
        "fmi2SetDebugLogging" => (a.fmi2SetDebugLogging)(c, 0, 0, null()),
        "fmi2SetupExperiment" => (a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
        "fmi2EnterInitializationMode" => (a.fmi2EnterInitializationMode)(c),
        "fmi2ExitInitializationMode" => (a.fmi2ExitInitializationMode)(c),
        "fmi2Terminate" => (a.fmi2Terminate)(c),
        "fmi2Reset" => (a.fmi2Reset)(c),
        "fmi2GetReal" => (a.fmi2GetReal)(c, &tau, 1, x.as_mut_ptr()),
        "fmi2SetReal" => (a.fmi2SetReal)(c, &tau, 1, x.as_ptr()),
        "fmi2EnterEventMode" => (a.fmi2EnterEventMode)(c),
        "fmi2NewDiscreteStates" => (a.fmi2NewDiscreteStates)(c, &mut info),
        "fmi2EnterContinuousTimeMode" => (a.fmi2EnterContinuousTimeMode)(c),
        "fmi2CompletedIntegratorStep" => (a.fmi2CompletedIntegratorStep)(c, 1, &mut b1, &mut b2),
        "fmi2SetTime" => (a.fmi2SetTime)(c, 0.0),
        "fmi2SetContinuousStates" => (a.fmi2SetContinuousStates)(c, x.as_ptr(), NX),
        "fmi2GetDerivatives" => (a.fmi2GetDerivatives)(c, x.as_mut_ptr(), NX),
        "fmi2GetEventIndicators" => (a.fmi2GetEventIndicators)(c, z.as_mut_ptr(), NZ),
        "fmi2GetContinuousStates" => (a.fmi2GetContinuousStates)(c, x.as_mut_ptr(), NX),
        "fmi2GetNominalsOfContinuousStates" => {
            (a.fmi2GetNominalsOfContinuousStates)(c, x.as_mut_ptr(), NX)
        }
        "fmi2GetFMUstate" => {
            let r = (a.fmi2GetFMUstate)(c, &mut state);
            if !state.is_null() {
                (a.fmi2FreeFMUstate)(c, &mut state);
            }
            r
        }
        f => panic!("{f}"),
    }
}

pub fn every_function_in_every_me_state() {
    let f = plant();
    for phase in ME_PHASES {
        for func in FUNCS {
            let i = in_me_phase(&f, phase);
            let status = unsafe { call(&f.api, i.c, func) };
            let errors = i.errors();
            // After terminateSimulation the event update says it again, with a Warning.
            let want = match phase == M::Stopping && func == "fmi2NewDiscreteStates" {
                true => fmi2Warning,
                false => fmi2OK,
            };
            if allowed(func).contains(&phase) {
                let said = match want == fmi2Warning {
                    true => errors.len() == 1 && errors[0].contains("terminateSimulation"),
                    false => errors.is_empty(),
                };
                check(status == want && said, || {
                    format!("ME {func} in {phase:?}: {status} (want {want}), {errors:?}")
                });
            } else {
                let named = errors.len() == 1
                    && errors[0].contains("illegal call sequence")
                    && errors[0].contains(func);
                check(status == fmi2Error && named, || {
                    format!("ME {func} in {phase:?}: {status} (want 3), {errors:?}")
                });
            }
        }
    }
}

pub fn wrong_interface_null_arrays_sizes_and_values() {
    let f = plant();
    let a = &f.api;
    unsafe {
        // Co-Simulation functions on an ME instance, ME functions on a CS instance.
        for phase in [M::Event, M::ContinuousTime] {
            let i = in_me_phase(&f, phase);
            let mut t = 0.0;
            let s = (a.fmi2GetRealStatus)(i.c, 2, &mut t);
            check(s == fmi2Error && i.errors().len() == 1, || {
                format!("GetRealStatus on ME: {s}")
            });
            let i = in_me_phase(&f, phase);
            let s = (a.fmi2DoStep)(i.c, 0.0, 1e-3, 0);
            check(s == fmi2Error && i.errors().len() == 1, || {
                format!("DoStep on ME: {s}")
            });
        }
        for func in &FUNCS[8..18] {
            let i = in_phase(&f, StepComplete).unwrap();
            let s = call(a, i.c, func);
            let named = i
                .errors()
                .first()
                .is_some_and(|e| e.contains("Model Exchange function"));
            check(s == fmi2Error && named, || {
                format!("{func} on a CS instance: {s} {:?}", i.errors())
            });
        }
        let mut x = [0.0; NX + 1];
        let mut b = 0;
        type Case<'a> = (
            &'a str,
            MePhase,
            Box<dyn Fn(fmi2Component) -> fmi2Status + 'a>,
        );
        let xp = x.as_mut_ptr();
        let bp: *mut i32 = &mut b;
        let nan = [f64::NAN, 0.7, 0.0, 0.0, 0.0, 0.0];
        let cases: Vec<Case> = vec![
            (
                "GetDerivatives NULL",
                M::ContinuousTime,
                Box::new(|c| (a.fmi2GetDerivatives)(c, null_mut(), NX)),
            ),
            (
                "GetDerivatives nx 5",
                M::ContinuousTime,
                Box::new(move |c| (a.fmi2GetDerivatives)(c, xp, NX - 1)),
            ),
            (
                "GetDerivatives nx 7",
                M::ContinuousTime,
                Box::new(move |c| (a.fmi2GetDerivatives)(c, xp, NX + 1)),
            ),
            (
                "GetEventIndicators ni 0",
                M::ContinuousTime,
                Box::new(move |c| (a.fmi2GetEventIndicators)(c, xp, 0)),
            ),
            (
                "GetEventIndicators ni 2",
                M::ContinuousTime,
                Box::new(move |c| (a.fmi2GetEventIndicators)(c, xp, 2)),
            ),
            (
                "GetEventIndicators NULL",
                M::Event,
                Box::new(|c| (a.fmi2GetEventIndicators)(c, null_mut(), NZ)),
            ),
            (
                "GetContinuousStates NULL",
                M::Event,
                Box::new(|c| (a.fmi2GetContinuousStates)(c, null_mut(), NX)),
            ),
            (
                "GetNominals nx 5",
                M::Event,
                Box::new(move |c| (a.fmi2GetNominalsOfContinuousStates)(c, xp, NX - 1)),
            ),
            (
                "SetContinuousStates NULL",
                M::ContinuousTime,
                Box::new(|c| (a.fmi2SetContinuousStates)(c, null(), NX)),
            ),
            (
                "SetContinuousStates nx 5",
                M::ContinuousTime,
                Box::new(move |c| (a.fmi2SetContinuousStates)(c, xp, NX - 1)),
            ),
            (
                "SetContinuousStates NaN",
                M::ContinuousTime,
                Box::new(move |c| (a.fmi2SetContinuousStates)(c, nan.as_ptr(), NX)),
            ),
            (
                "SetTime NaN",
                M::ContinuousTime,
                Box::new(|c| (a.fmi2SetTime)(c, f64::NAN)),
            ),
            (
                "SetTime Inf",
                M::Event,
                Box::new(|c| (a.fmi2SetTime)(c, f64::INFINITY)),
            ),
            (
                "NewDiscreteStates NULL",
                M::Event,
                Box::new(|c| (a.fmi2NewDiscreteStates)(c, null_mut())),
            ),
            (
                "CompletedIntegratorStep NULL",
                M::ContinuousTime,
                Box::new(move |c| (a.fmi2CompletedIntegratorStep)(c, 1, null_mut(), bp)),
            ),
            (
                "CompletedIntegratorStep NULL 2",
                M::ContinuousTime,
                Box::new(move |c| (a.fmi2CompletedIntegratorStep)(c, 1, bp, null_mut())),
            ),
            (
                "set a tunable parameter in continuous time",
                M::ContinuousTime,
                Box::new(|c| {
                    let vr = info("SphericalMotor")
                        .variables
                        .iter()
                        .find(|v| v.name == "max_substep")
                        .unwrap()
                        .vr as u32;
                    (a.fmi2SetReal)(c, &vr, 1, &1e-3)
                }),
            ),
        ];
        for (what, phase, case) in &cases {
            let i = in_me_phase(&f, *phase);
            let s = case(i.c);
            check(s == fmi2Error && i.errors().len() == 1, || {
                format!("ME {what}: {s} {:?}", i.errors())
            });
        }
        // The states at the singularity: GetDerivatives asks for a smaller step (Discard).
        let i = in_me_phase(&f, M::ContinuousTime);
        let at = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let s = (a.fmi2SetContinuousStates)(i.c, at.as_ptr(), NX);
        let d = (a.fmi2GetDerivatives)(i.c, x.as_mut_ptr(), NX);
        check(
            s == fmi2OK && d == fmi2Discard && i.errors().len() == 1,
            || format!("derivatives at beta = 0: {s} {d}"),
        );
    }
    for id in &ALL[1..] {
        let g = Fmu::load(id);
        let log: Box<crate::common::Log> = Box::default();
        let cb = crate::common::callbacks(&log);
        let c = unsafe { g.instantiate_as(&cb, fmi2ModelExchange) };
        let said = log
            .borrow()
            .iter()
            .any(|m| m.text.contains("Co-Simulation only"));
        check(c.is_null() && said, || {
            format!("{id} instantiated for Model Exchange")
        });
    }
}
