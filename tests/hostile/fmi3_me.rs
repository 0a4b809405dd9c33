//! The hostile importer on the plant's FMI 3.0 Model Exchange interface: every function in
//! every state of the FMI 3.0 ME state machine (transcribed from the standard, sections
//! 2.3 and 3.2, for the states this FMU can reach), the Co-Simulation functions on an ME
//! instance, NULL arrays and out arguments, wrong array sizes, non-finite states and
//! times, and the controllers refusing Model Exchange.

use crate::common::dl::ALL;
use crate::common::dl3::{Fmu3, Messages};
use crate::fmi3_standard::{step3, vr3, Inst3};
use crate::support::*;
use smc_fmu::fmi::fmi3::*;
use std::ptr::{null, null_mut};

const NX: usize = 6;
const NZ: usize = 1;

use crate::model_exchange::{MePhase, ME_PHASES};
use MePhase as M;

/// A fresh FMI 3.0 ME instance of the plant brought into `phase`.
fn in_me_phase(f: &Fmu3, phase: MePhase) -> Inst3<'_> {
    let i = Inst3::new_me(f);
    let a = &f.api;
    let bp = &mut 0u8 as *mut u8;
    let mut t = 0.0;
    unsafe {
        if phase == M::Failed {
            assert_eq!((a.fmi3ExitInitializationMode)(i.c), fmi3Error);
        } else if phase != M::Instantiated {
            let r = (a.fmi3EnterInitializationMode)(i.c, 0, 0.0, 0.0, 0, 0.0);
            assert_eq!(r, fmi3OK);
            if phase == M::Stopping {
                // |sin beta| between the accelerations' threshold (1e-6) and the event
                // indicator's (2e-6): defined, but the first event update stops.
                let q0 = [0.0, 1.5e-6, 0.0];
                let r = (a.fmi3SetFloat64)(i.c, &vr3("SphericalMotor", "q0"), 1, q0.as_ptr(), 3);
                assert_eq!(r, fmi3OK);
            }
            if phase != M::Initialization {
                assert_eq!((a.fmi3ExitInitializationMode)(i.c), fmi3OK);
            }
            if phase == M::Stopping {
                let mut term = 0u8;
                let r = (a.fmi3UpdateDiscreteStates)(i.c, bp, &mut term, bp, bp, bp, &mut t);
                assert_eq!((r, term), (fmi3Warning, 1));
            }
            if phase == M::ContinuousTime {
                assert_eq!((a.fmi3EnterContinuousTimeMode)(i.c), fmi3OK);
            }
            if phase == M::Terminated {
                assert_eq!((a.fmi3Terminate)(i.c), fmi3OK);
            }
        }
    }
    i.clear();
    i
}

const FUNCS: [&str; 21] = [
    "fmi3SetDebugLogging",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat64",
    "fmi3SetFloat64",
    "fmi3EnterEventMode",
    "fmi3UpdateDiscreteStates",
    "fmi3EvaluateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetFMUState",
];

/// FMI 3.0 Model Exchange: where each function may be called. Section 2.3 (common states:
/// Instantiated, Initialization Mode, Event Mode, the Initialized super state, Terminated)
/// and section 3.2 (Continuous-Time Mode).
fn allowed(func: &str) -> &'static [MePhase] {
    // 2.3.2: in Instantiated, "get variable start values" (tau has one).
    const GET: &[MePhase] = &[
        M::Instantiated,
        M::Initialization,
        M::Event,
        M::ContinuousTime,
        M::Stopping,
        M::Terminated,
        M::Failed,
    ];
    match func {
        "fmi3SetDebugLogging" | "fmi3Reset" | "fmi3GetFMUState" => &ME_PHASES,
        // 3.2: the nominals from Initialization Mode on; the numbers where the structure
        // may change, Instantiated and Event Mode (Stopping is Event Mode too).
        "fmi3GetNominalsOfContinuousStates" => &GET[1..],
        "fmi3GetNumberOfContinuousStates" | "fmi3GetNumberOfEventIndicators" => {
            &[M::Instantiated, M::Event, M::Stopping]
        }
        // providesEvaluateDiscreteStates = false: ignored in Event Mode (2.3.5).
        "fmi3EvaluateDiscreteStates" => &[M::Event, M::Stopping],
        "fmi3EnterInitializationMode" => &[M::Instantiated],
        "fmi3ExitInitializationMode" => &[M::Initialization],
        "fmi3Terminate" => &[M::Event, M::ContinuousTime, M::Stopping],
        "fmi3GetFloat64" => GET,
        "fmi3GetContinuousStateDerivatives"
        | "fmi3GetEventIndicators"
        | "fmi3GetContinuousStates" => &GET[1..],
        // The input tau: start values, then inputs in Event and Continuous-Time Mode.
        "fmi3SetFloat64" => &[
            M::Instantiated,
            M::Initialization,
            M::Event,
            M::Stopping,
            M::ContinuousTime,
        ],
        // Continuous-Time Mode -> Event Mode.
        "fmi3EnterEventMode" => &[M::ContinuousTime],
        "fmi3CompletedIntegratorStep" | "fmi3SetContinuousStates" | "fmi3SetTime" => {
            &[M::ContinuousTime]
        }
        "fmi3UpdateDiscreteStates" | "fmi3EnterContinuousTimeMode" => &[M::Event, M::Stopping],
        f => panic!("{f}"),
    }
}

/// One well-formed call of `func` (the input tau for get/set, arrays of the right size).
unsafe fn call(a: &crate::common::dl3::Api3, c: fmi3Instance, func: &str) -> fmi3Status {
    let (mut x, mut z) = ([0.5; NX], [0.0; NZ]);
    let (mut b, mut n, mut t) = (0u8, 0usize, 0.0);
    let bp = &mut b as *mut u8;
    let tau = vr3("SphericalMotor", "tau");
    let mut state = null_mut();
    match func {
        "fmi3SetDebugLogging" => (a.fmi3SetDebugLogging)(c, 0, 0, null()),
        "fmi3EnterInitializationMode" => (a.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0),
        "fmi3ExitInitializationMode" => (a.fmi3ExitInitializationMode)(c),
        "fmi3Terminate" => (a.fmi3Terminate)(c),
        "fmi3Reset" => (a.fmi3Reset)(c),
        "fmi3GetFloat64" => (a.fmi3GetFloat64)(c, &tau, 1, x.as_mut_ptr(), 3),
        "fmi3SetFloat64" => (a.fmi3SetFloat64)(c, &tau, 1, x.as_ptr(), 3),
        "fmi3EnterEventMode" => (a.fmi3EnterEventMode)(c),
        "fmi3UpdateDiscreteStates" => (a.fmi3UpdateDiscreteStates)(c, bp, bp, bp, bp, bp, &mut t),
        "fmi3EvaluateDiscreteStates" => (a.fmi3EvaluateDiscreteStates)(c),
        "fmi3EnterContinuousTimeMode" => (a.fmi3EnterContinuousTimeMode)(c),
        "fmi3CompletedIntegratorStep" => (a.fmi3CompletedIntegratorStep)(c, 1, bp, bp),
        "fmi3SetTime" => (a.fmi3SetTime)(c, 0.0),
        "fmi3SetContinuousStates" => (a.fmi3SetContinuousStates)(c, x.as_ptr(), NX),
        "fmi3GetContinuousStateDerivatives" => {
            (a.fmi3GetContinuousStateDerivatives)(c, x.as_mut_ptr(), NX)
        }
        "fmi3GetEventIndicators" => (a.fmi3GetEventIndicators)(c, z.as_mut_ptr(), NZ),
        "fmi3GetContinuousStates" => (a.fmi3GetContinuousStates)(c, x.as_mut_ptr(), NX),
        "fmi3GetNominalsOfContinuousStates" => {
            (a.fmi3GetNominalsOfContinuousStates)(c, x.as_mut_ptr(), NX)
        }
        "fmi3GetNumberOfContinuousStates" => (a.fmi3GetNumberOfContinuousStates)(c, &mut n),
        "fmi3GetNumberOfEventIndicators" => (a.fmi3GetNumberOfEventIndicators)(c, &mut n),
        "fmi3GetFMUState" => {
            let r = (a.fmi3GetFMUState)(c, &mut state);
            if !state.is_null() {
                (a.fmi3FreeFMUState)(c, &mut state);
            }
            r
        }
        f => panic!("{f}"),
    }
}

pub fn every_function_in_every_me_state() {
    let f = Fmu3::load("SphericalMotor");
    for phase in ME_PHASES {
        for func in FUNCS {
            let i = in_me_phase(&f, phase);
            let status = unsafe { call(&f.api, i.c, func) };
            let errors = i.errors();
            // After terminateSimulation the event update says it again, with a Warning.
            let want = match phase == M::Stopping && func == "fmi3UpdateDiscreteStates" {
                true => fmi3Warning,
                false => fmi3OK,
            };
            if allowed(func).contains(&phase) {
                let said = match want == fmi3Warning {
                    true => errors.len() == 1 && errors[0].contains("terminateSimulation"),
                    false => errors.is_empty(),
                };
                check(status == want && said, || {
                    format!("fmi3 ME {func} in {phase:?}: {status} (want {want}), {errors:?}")
                });
            } else {
                let named = errors.len() == 1
                    && errors[0].contains("illegal call sequence")
                    && errors[0].contains(func);
                check(status == fmi3Error && named, || {
                    format!("fmi3 ME {func} in {phase:?}: {status} (want 3), {errors:?}")
                });
            }
        }
    }
    // The counts the model description gives.
    let i = in_me_phase(&f, M::Instantiated);
    let (mut nx, mut nz) = (0, 0);
    unsafe {
        let r = (f.api.fmi3GetNumberOfContinuousStates)(i.c, &mut nx);
        let s = (f.api.fmi3GetNumberOfEventIndicators)(i.c, &mut nz);
        check((r, s, nx, nz) == (fmi3OK, fmi3OK, NX, NZ), || {
            format!("numbers of states and indicators: {r} {s} {nx} {nz}")
        });
    }
}

type Case<'a> = (
    &'a str,
    MePhase,
    Box<dyn Fn(fmi3Instance) -> fmi3Status + 'a>,
);

/// NULL arrays and out arguments, wrong sizes, non-finite values: fmi3Error, one message.
fn bad_arguments(a: &crate::common::dl3::Api3) -> Vec<Case<'_>> {
    let x = Box::leak(Box::new([0.0; NX + 1])).as_mut_ptr();
    let b: *mut u8 = Box::leak(Box::new(0u8));
    let t: *mut f64 = Box::leak(Box::new(0.0));
    let nan = [f64::NAN, 0.7, 0.0, 0.0, 0.0, 0.0];
    let ct = M::ContinuousTime;
    vec![
        (
            "GetDerivatives NULL",
            ct,
            Box::new(|c| unsafe { (a.fmi3GetContinuousStateDerivatives)(c, null_mut(), NX) }),
        ),
        (
            "GetDerivatives nx 5",
            ct,
            Box::new(move |c| unsafe { (a.fmi3GetContinuousStateDerivatives)(c, x, NX - 1) }),
        ),
        (
            "GetDerivatives nx 7",
            ct,
            Box::new(move |c| unsafe { (a.fmi3GetContinuousStateDerivatives)(c, x, NX + 1) }),
        ),
        (
            "GetEventIndicators n 0",
            ct,
            Box::new(move |c| unsafe { (a.fmi3GetEventIndicators)(c, x, 0) }),
        ),
        (
            "GetEventIndicators n 2",
            ct,
            Box::new(move |c| unsafe { (a.fmi3GetEventIndicators)(c, x, 2) }),
        ),
        (
            "GetEventIndicators NULL",
            M::Event,
            Box::new(|c| unsafe { (a.fmi3GetEventIndicators)(c, null_mut(), NZ) }),
        ),
        (
            "GetContinuousStates NULL",
            M::Event,
            Box::new(|c| unsafe { (a.fmi3GetContinuousStates)(c, null_mut(), NX) }),
        ),
        (
            "GetNominals nx 5",
            M::Event,
            Box::new(move |c| unsafe { (a.fmi3GetNominalsOfContinuousStates)(c, x, NX - 1) }),
        ),
        (
            "GetNumberOfContinuousStates NULL",
            M::Event,
            Box::new(|c| unsafe { (a.fmi3GetNumberOfContinuousStates)(c, null_mut()) }),
        ),
        (
            "GetNumberOfEventIndicators NULL",
            M::Event,
            Box::new(|c| unsafe { (a.fmi3GetNumberOfEventIndicators)(c, null_mut()) }),
        ),
        (
            "SetContinuousStates NULL",
            ct,
            Box::new(|c| unsafe { (a.fmi3SetContinuousStates)(c, null(), NX) }),
        ),
        (
            "SetContinuousStates nx 5",
            ct,
            Box::new(move |c| unsafe { (a.fmi3SetContinuousStates)(c, x, NX - 1) }),
        ),
        (
            "SetContinuousStates NaN",
            ct,
            Box::new(move |c| unsafe { (a.fmi3SetContinuousStates)(c, nan.as_ptr(), NX) }),
        ),
        (
            "SetTime NaN",
            ct,
            Box::new(|c| unsafe { (a.fmi3SetTime)(c, f64::NAN) }),
        ),
        (
            "SetTime Inf",
            ct,
            Box::new(|c| unsafe { (a.fmi3SetTime)(c, f64::INFINITY) }),
        ),
        (
            "UpdateDiscreteStates NULL flag",
            M::Event,
            Box::new(move |c| unsafe {
                (a.fmi3UpdateDiscreteStates)(c, b, null_mut(), b, b, b, t)
            }),
        ),
        (
            "UpdateDiscreteStates NULL time",
            M::Event,
            Box::new(move |c| unsafe {
                (a.fmi3UpdateDiscreteStates)(c, b, b, b, b, b, null_mut())
            }),
        ),
        (
            "CompletedIntegratorStep NULL",
            ct,
            Box::new(move |c| unsafe { (a.fmi3CompletedIntegratorStep)(c, 1, null_mut(), b) }),
        ),
        (
            "CompletedIntegratorStep NULL 2",
            ct,
            Box::new(move |c| unsafe { (a.fmi3CompletedIntegratorStep)(c, 1, b, null_mut()) }),
        ),
        (
            "set a tunable parameter in continuous time",
            ct,
            Box::new(|c| unsafe {
                let vr = vr3("SphericalMotor", "max_substep");
                (a.fmi3SetFloat64)(c, &vr, 1, &1e-3, 1)
            }),
        ),
        (
            "DoStep on an ME instance",
            M::Event,
            Box::new(|c| unsafe { step3(a, c, 0.0, 1e-3) }),
        ),
        (
            "DoStep on an ME instance in continuous time",
            ct,
            Box::new(|c| unsafe { step3(a, c, 0.0, 1e-3) }),
        ),
    ]
}

pub fn wrong_interface_null_arrays_sizes_and_values() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    for (what, phase, case) in &bad_arguments(a) {
        let i = in_me_phase(&f, *phase);
        let s = case(i.c);
        check(s == fmi3Error && i.errors().len() == 1, || {
            format!("fmi3 ME {what}: {s} {:?}", i.errors())
        });
    }
    unsafe {
        // The states at the singularity: the derivatives ask for a smaller step (Discard).
        let i = in_me_phase(&f, M::ContinuousTime);
        let (at, mut dx) = ([0.0; NX], [0.0; NX]);
        let s = (a.fmi3SetContinuousStates)(i.c, at.as_ptr(), NX);
        let d = (a.fmi3GetContinuousStateDerivatives)(i.c, dx.as_mut_ptr(), NX);
        check(
            s == fmi3OK && d == fmi3Discard && i.errors().len() == 1,
            || format!("fmi3 derivatives at beta = 0: {s} {d}"),
        );
        // The event indicator is the variable the model description names.
        let i = in_me_phase(&f, M::ContinuousTime);
        let (mut z, mut v) = ([0.0], [0.0]);
        let vr = vr3("SphericalMotor", "singularity_indicator");
        let r = (a.fmi3GetEventIndicators)(i.c, z.as_mut_ptr(), NZ);
        let g = (a.fmi3GetFloat64)(i.c, &vr, 1, v.as_mut_ptr(), 1);
        check(r == fmi3OK && g == fmi3OK && z == v && z[0] > 0.0, || {
            format!("indicator {z:?} and its variable {v:?}: {r} {g}")
        });
    }
    unsafe { ahead_and_back(&f) };
    // The controllers have no Model Exchange.
    for id in &ALL[1..] {
        let g = Fmu3::load(id);
        let log: Box<Messages> = Box::default();
        let c = unsafe { g.instantiate_me(&log) };
        let said = log
            .borrow()
            .iter()
            .any(|m| m.2.contains("Co-Simulation only"));
        check(c.is_null() && said, || {
            format!(
                "{id} instantiated for FMI 3.0 Model Exchange: {:?}",
                log.borrow()
            )
        });
    }
}

/// A solver may set the time ahead of the next time event (the held disturbance stays the
/// last event's): the FMU state taken there restores. Going back before the last event
/// update's hold interval is refused (found by fuzzing: such a state did not restore).
unsafe fn ahead_and_back(f: &Fmu3) {
    let a = &f.api;
    let (mut b, mut t) = (0u8, 0.0);
    let bp = &mut b as *mut u8;
    let i = in_me_phase(f, M::ContinuousTime);
    let ahead = (a.fmi3SetTime)(i.c, 1.0);
    let mut s = null_mut();
    let (g, mut n) = ((a.fmi3GetFMUState)(i.c, &mut s), 0);
    let z = (a.fmi3SerializedFMUStateSize)(i.c, s, &mut n);
    let mut buf = vec![0u8; n];
    let w = (a.fmi3SerializeFMUState)(i.c, s, buf.as_mut_ptr(), n);
    let mut back = null_mut();
    let r = (a.fmi3DeserializeFMUState)(i.c, buf.as_ptr(), n, &mut back);
    let set = (a.fmi3SetFMUState)(i.c, back);
    check(
        [ahead, g, z, w, r, set] == [fmi3OK; 6] && i.errors().is_empty(),
        || {
            format!(
                "a state ahead of the time event: {ahead} {g} {z} {w} {r} {set} {:?}",
                i.errors()
            )
        },
    );
    let i = in_me_phase(f, M::ContinuousTime);
    let steps = [
        (a.fmi3SetTime)(i.c, 0.5),
        (a.fmi3EnterEventMode)(i.c),
        (a.fmi3UpdateDiscreteStates)(i.c, bp, bp, bp, bp, bp, &mut t),
        (a.fmi3EnterContinuousTimeMode)(i.c),
    ];
    let early = (a.fmi3SetTime)(i.c, 0.1);
    let said = i
        .errors()
        .first()
        .is_some_and(|e| e.contains("cannot be undone"));
    check(steps == [fmi3OK; 4] && early == fmi3Error && said, || {
        format!(
            "time set back before the last event: {steps:?} {early} {:?}",
            i.errors()
        )
    });
}
