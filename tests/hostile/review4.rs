//! Regressions of the fourth review round (issue 29), FMI 3.0.2 section numbers: outputs
//! at the singularity in Model Exchange, loggingOn = false, Model Exchange time bounds,
//! continuous states set in Event Mode, start values in Instantiated,
//! fmi3EvaluateDiscreteStates, states whose unused hold interval is huge, time among the
//! dependencies, and the libraries' zero bytes.

use crate::common::dl::Fmu;
use crate::common::dl3::{record, Fmu3, Messages};
use crate::fmi3_standard::{vr3, Inst3};
use crate::support::*;
use smc_fmu::fmi::fmi2::*;
use smc_fmu::fmi::fmi3::*;
use std::ptr::{null, null_mut};

const NX: usize = 6;

/// A flag out argument that the call writes.
fn flag() -> *mut u8 {
    Box::leak(Box::new(0u8))
}

/// An FMI 3.0 ME plant through initialization and its first event update, in
/// Continuous-Time Mode; `params` (name, values) set in Initialization Mode, stopTime 1.
unsafe fn me3_running<'a>(f: &'a Fmu3, params: &[(&str, &[f64])]) -> Inst3<'a> {
    let i = Inst3::new_me(f);
    let a = &f.api;
    assert_eq!(
        (a.fmi3EnterInitializationMode)(i.c, 0, 0.0, 0.0, 1, 1.0),
        fmi3OK
    );
    for (name, x) in params {
        let vr = vr3("SphericalMotor", name);
        assert_eq!((a.fmi3SetFloat64)(i.c, &vr, 1, x.as_ptr(), x.len()), fmi3OK);
    }
    assert_eq!((a.fmi3ExitInitializationMode)(i.c), fmi3OK);
    let mut t = 0.0;
    let (b, term) = (flag(), flag());
    let r = (a.fmi3UpdateDiscreteStates)(i.c, b, term, b, b, b, &mut t);
    assert_eq!((r, *term), (fmi3OK, 0), "{:?}", i.errors());
    assert_eq!((a.fmi3EnterContinuousTimeMode)(i.c), fmi3OK);
    i
}

/// Item 1: with beta = 8.3e-15 the outputs R, shaft, tau_dist and energy read (OK), the
/// accelerations do not (Discard, one message), and the event update then stops the run
/// with terminateSimulation (FMI 3.0 and 2.0).
pub fn outputs_near_the_singularity() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    unsafe {
        let i = me3_running(&f, &[("disturbance_std", &[0.3])]);
        let x = [0.0, 8.3e-15, 0.0, 0.0, -0.5, 0.0];
        assert_eq!((a.fmi3SetContinuousStates)(i.c, x.as_ptr(), NX), fmi3OK);
        i.clear();
        let outputs = [21u32, 30, 33, 36];
        let mut out = [0.0; 16];
        let g = (a.fmi3GetFloat64)(i.c, outputs.as_ptr(), 4, out.as_mut_ptr(), 16);
        check(g == fmi3OK && i.errors().is_empty(), || {
            format!("fmi3 outputs at beta = 8.3e-15: {g} {:?}", i.errors())
        });
        let mut ddq = [0.0; 3];
        let d = (a.fmi3GetFloat64)(i.c, &37, 1, ddq.as_mut_ptr(), 3);
        let said = i.errors().first().is_some_and(|e| e.contains("ddq"));
        check(d == fmi3Discard && i.errors().len() == 1 && said, || {
            format!("fmi3 ddq at beta = 8.3e-15: {d} {:?}", i.errors())
        });
        let (b, term) = (flag(), flag());
        let mut t = 0.0;
        let e = (a.fmi3EnterEventMode)(i.c);
        let u = (a.fmi3UpdateDiscreteStates)(i.c, b, term, b, b, b, &mut t);
        check(e == fmi3OK && u == fmi3Warning && *term == 1, || {
            format!("fmi3 event at beta = 8.3e-15: {e} {u} terminate {}", *term)
        });
    }
    let f2 = Fmu::load("SphericalMotor");
    let a = &f2.api;
    unsafe {
        let i = Inst::new_as(&f2, fmi2ModelExchange);
        assert_eq!((a.fmi2SetupExperiment)(i.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!((a.fmi2EnterInitializationMode)(i.c), fmi2OK);
        assert_eq!((a.fmi2ExitInitializationMode)(i.c), fmi2OK);
        let mut ev = fmi2EventInfo::default();
        assert_eq!((a.fmi2NewDiscreteStates)(i.c, &mut ev), fmi2OK);
        assert_eq!((a.fmi2EnterContinuousTimeMode)(i.c), fmi2OK);
        let x = [0.0, 8.3e-15, 0.0, 0.0, -0.5, 0.0];
        assert_eq!((a.fmi2SetContinuousStates)(i.c, x.as_ptr(), NX), fmi2OK);
        let mut out = [0.0; 3];
        let g = (a.fmi2GetReal)(i.c, [21u32, 33, 36].as_ptr(), 3, out.as_mut_ptr());
        check(g == fmi2OK, || {
            format!("fmi2 outputs at beta = 8.3e-15: {g}")
        });
        let e = (a.fmi2EnterEventMode)(i.c);
        let u = (a.fmi2NewDiscreteStates)(i.c, &mut ev);
        check(e == fmi2OK && ev.terminateSimulation == 1, || {
            format!("fmi2 event at beta = 8.3e-15: {e} {u}")
        });
    }
}

/// Item 2: loggingOn = false: the callback is never called, errors included (2.3.1); with
/// loggingOn = true every category is on, logCalls too.
pub fn logging_off_calls_nothing() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    for logging in [0u8, 1] {
        let log: Box<Messages> = Box::default();
        let env = &*log as *const Messages as *mut std::ffi::c_void;
        unsafe {
            let me = (a.fmi3InstantiateModelExchange)(
                c"m".as_ptr(),
                f.token.as_ptr(),
                null(),
                0,
                logging,
                env,
                Some(record),
            );
            let r = (a.fmi3EnterContinuousTimeMode)(me);
            (a.fmi3FreeInstance)(me);
            // fmi3InstantiateCoSimulation with `token` and this loggingOn.
            let cs_with = |token: &std::ffi::CStr| {
                (a.fmi3InstantiateCoSimulation)(
                    c"c".as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    logging,
                    0,
                    0,
                    null(),
                    0,
                    env,
                    Some(record),
                    None,
                )
            };
            let cs = cs_with(&f.token);
            let s = (a.fmi3DoStep)(cs, 0.0, 1e-3, 1, flag(), flag(), flag(), &mut 0.0);
            (a.fmi3FreeInstance)(cs);
            let bad = cs_with(c"{0}");
            let log = log.borrow();
            let calls = log.iter().any(|m| m.1 == "logCalls");
            let ok = r == fmi3Error && s == fmi3Error && bad.is_null();
            let want = if logging == 0 { log.is_empty() } else { calls };
            check(ok && want, || {
                format!(
                    "loggingOn = {logging}: {r} {s} {} messages {:?}",
                    log.len(),
                    log.first()
                )
            });
        }
    }
}

/// Item 3: Model Exchange time stays within [the last event instant, stopTime].
pub fn model_exchange_time_bounds() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    unsafe {
        // Past stopTime a Warning (a solver's step past its last output point, see
        // docs/conformance.md), before the start an Error.
        let cases = [
            (1.5, "after stopTime", fmi3Warning),
            (-5.0, "before startTime", fmi3Error),
        ];
        for (t, what, want) in cases {
            let i = me3_running(&f, &[]);
            let r = (a.fmi3SetTime)(i.c, t);
            let said = i.errors().first().is_some_and(|e| e.contains(what));
            check(r == want && i.errors().len() == 1 && said, || {
                format!("fmi3SetTime({t}): {r} {:?}", i.errors())
            });
        }
        let i = me3_running(&f, &[]);
        let (b, mut t) = (flag(), 0.0);
        let steps = [
            (a.fmi3SetTime)(i.c, 0.0075),
            (a.fmi3EnterEventMode)(i.c),
            (a.fmi3UpdateDiscreteStates)(i.c, b, b, b, b, b, &mut t),
            (a.fmi3EnterContinuousTimeMode)(i.c),
        ];
        let back = (a.fmi3SetTime)(i.c, 0.0070);
        check(steps == [fmi3OK; 4] && back == fmi3Error, || {
            format!("time back before the event at 0.0075, disturbance off: {steps:?} {back}")
        });
        // The bound survives an FMU state's round trip through bytes.
        let i = me3_running(&f, &[]);
        let steps = [
            (a.fmi3SetTime)(i.c, 0.25),
            (a.fmi3EnterEventMode)(i.c),
            (a.fmi3UpdateDiscreteStates)(i.c, b, b, b, b, b, &mut t),
            (a.fmi3EnterContinuousTimeMode)(i.c),
            (a.fmi3SetTime)(i.c, 0.5),
        ];
        let mut s = null_mut();
        let mut n = 0;
        (a.fmi3GetFMUState)(i.c, &mut s);
        (a.fmi3SerializedFMUStateSize)(i.c, s, &mut n);
        let mut buf = vec![0u8; n];
        (a.fmi3SerializeFMUState)(i.c, s, buf.as_mut_ptr(), n);
        let j = me3_running(&f, &[]);
        let mut back = null_mut();
        let r = (a.fmi3DeserializeFMUState)(j.c, buf.as_ptr(), n, &mut back);
        let set = (a.fmi3SetFMUState)(j.c, back);
        let fine = (a.fmi3SetTime)(j.c, 0.3);
        let early = (a.fmi3SetTime)(j.c, 0.2);
        check(
            steps == [fmi3OK; 5] && [r, set, fine] == [fmi3OK; 3] && early == fmi3Error,
            || format!("event bound through bytes: {steps:?} {r} {set} {fine} {early}"),
        );
        (a.fmi3FreeFMUState)(i.c, &mut s);
        (a.fmi3FreeFMUState)(j.c, &mut back);
    }
}

/// Item 4: a continuous state set by fmi3SetFloat64 in Event Mode (3.0.2 errata).
pub fn states_set_in_event_mode() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    unsafe {
        let i = me3_running(&f, &[]);
        let (b, mut t) = (flag(), 0.0);
        assert_eq!((a.fmi3EnterEventMode)(i.c), fmi3OK);
        assert_eq!(
            (a.fmi3UpdateDiscreteStates)(i.c, b, b, b, b, b, &mut t),
            fmi3OK
        );
        let q = [0.1, 0.9, 0.2];
        let s = (a.fmi3SetFloat64)(i.c, &vr3("SphericalMotor", "q"), 1, q.as_ptr(), 3);
        let mut x = [0.0; NX];
        let g = (a.fmi3GetContinuousStates)(i.c, x.as_mut_ptr(), NX);
        check(s == fmi3OK && g == fmi3OK && x[..3] == q, || {
            format!("q set in Event Mode: {s} {g} {x:?} {:?}", i.errors())
        });
    }
}

/// Item 5: start values read in Instantiated (2.3.2), CS and ME; a computed variable has
/// none (Error, one message).
pub fn start_values_in_instantiated() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    for me in [false, true] {
        let i = if me {
            Inst3::new_me(&f)
        } else {
            Inst3::new(&f)
        };
        let mut q0 = [0.0; 3];
        let vr = vr3("SphericalMotor", "q0");
        let r = unsafe { (a.fmi3GetFloat64)(i.c, &vr, 1, q0.as_mut_ptr(), 3) };
        check(
            r == fmi3OK && q0 == [0.0, std::f64::consts::FRAC_PI_4, 0.0],
            || format!("q0 in Instantiated (ME {me}): {r} {q0:?} {:?}", i.errors()),
        );
        let mut q = [0.0; 3];
        let vr = vr3("SphericalMotor", "q");
        let r = unsafe { (a.fmi3GetFloat64)(i.c, &vr, 1, q.as_mut_ptr(), 3) };
        check(r == fmi3Error && i.errors().len() == 1, || {
            format!(
                "q (calculated) in Instantiated (ME {me}): {r} {:?}",
                i.errors()
            )
        });
    }
}

/// Item 6: fmi3EvaluateDiscreteStates is ignored in Event Mode (providesEvaluateDiscreteStates
/// = false), and the event update after it works.
pub fn evaluate_discrete_states_is_ignored() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    unsafe {
        let i = me3_running(&f, &[]);
        let (b, mut t) = (flag(), 0.0);
        let e = (a.fmi3EnterEventMode)(i.c);
        let v = (a.fmi3EvaluateDiscreteStates)(i.c);
        let u = (a.fmi3UpdateDiscreteStates)(i.c, b, b, b, b, b, &mut t);
        check([e, v, u] == [fmi3OK; 3] && i.errors().is_empty(), || {
            format!("EvaluateDiscreteStates: {e} {v} {u} {:?}", i.errors())
        });
    }
}

/// Item 7: states whose hold interval would be huge but is unused serialize: the
/// band-limited kind with disturbance_hold = 1e-300, the disturbance off at startTime 1e14.
pub fn unused_hold_intervals_serialize() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    type Setup = (f64, &'static [(&'static str, &'static [f64])]);
    let cases: [Setup; 2] = [
        (
            0.0,
            &[("disturbance_std", &[0.3]), ("disturbance_hold", &[1e-300])],
        ),
        (1e14, &[]),
    ];
    for (start, params) in cases {
        unsafe {
            let i = Inst3::new_me(&f);
            assert_eq!(
                (a.fmi3EnterInitializationMode)(i.c, 0, 0.0, start, 0, 0.0),
                fmi3OK
            );
            for (name, x) in params {
                let vr = vr3("SphericalMotor", name);
                assert_eq!((a.fmi3SetFloat64)(i.c, &vr, 1, x.as_ptr(), x.len()), fmi3OK);
            }
            if start == 0.0 {
                let kind = vr3("SphericalMotor", "disturbance_kind");
                assert_eq!((a.fmi3SetInt32)(i.c, &kind, 1, &1, 1), fmi3OK);
            }
            assert_eq!((a.fmi3ExitInitializationMode)(i.c), fmi3OK);
            let (b, mut t) = (flag(), 0.0);
            let u = (a.fmi3UpdateDiscreteStates)(i.c, b, b, b, b, b, &mut t);
            let mut s = null_mut();
            let g = (a.fmi3GetFMUState)(i.c, &mut s);
            let mut n = 0;
            let z = (a.fmi3SerializedFMUStateSize)(i.c, s, &mut n);
            let mut buf = vec![0u8; n.max(1)];
            let w = (a.fmi3SerializeFMUState)(i.c, s, buf.as_mut_ptr(), n);
            check([u, g, z, w] == [fmi3OK; 4], || {
                format!(
                    "serialize at start {start}: {u} {g} {z} {w} {:?}",
                    i.errors()
                )
            });
            (a.fmi3FreeFMUState)(i.c, &mut s);
        }
    }
}

/// Item 8: tau_dist and ddq list time among their dependencies (2.4.8).
pub fn time_among_the_dependencies() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    let time = vr3("SphericalMotor", "time");
    unsafe {
        let i = me3_running(&f, &[]);
        for name in ["tau_dist", "ddq"] {
            let vr = vr3("SphericalMotor", name);
            let mut n = 0;
            let r = (a.fmi3GetNumberOfVariableDependencies)(i.c, vr, &mut n);
            let mut knowns = vec![0u32; n];
            let mut elems = vec![0usize; n];
            let mut kinds = vec![0 as fmi3DependencyKind; n];
            let mut kn = vec![0usize; n];
            let d = (a.fmi3GetVariableDependencies)(
                i.c,
                vr,
                elems.as_mut_ptr(),
                knowns.as_mut_ptr(),
                kn.as_mut_ptr(),
                kinds.as_mut_ptr(),
                n,
            );
            check(r == fmi3OK && d == fmi3OK && knowns.contains(&time), || {
                format!("{name}'s dependencies: {r} {d} {knowns:?}")
            });
        }
    }
    let xml = std::fs::read_to_string(f.dir.join("modelDescription.xml")).unwrap();
    let listed = xml.contains("<Output valueReference=\"33\" dependencies=\"43\"/>");
    check(listed, || {
        "tau_dist's Output element does not list time".into()
    });
}

/// Item 10: the libraries hold no megabytes of zeros (the handle tables are in .bss): each
/// linux64 library is under 2 MB (it was 6.1 MB, 78% zero bytes).
pub fn libraries_hold_no_zero_tables() {
    for id in crate::common::dl::ALL.iter().copied() {
        let f = Fmu::load(id);
        let so = f.dir.join(format!("binaries/linux64/{id}.so"));
        let len = std::fs::metadata(&so).map(|m| m.len()).unwrap_or(u64::MAX);
        check(len < 2_000_000, || {
            format!("{} is {len} bytes", so.display())
        });
        let f3 = Fmu3::load(id);
        let so = f3.dir.join(format!("binaries/x86_64-linux/{id}.so"));
        let len = std::fs::metadata(&so).map(|m| m.len()).unwrap_or(u64::MAX);
        check(len < 2_000_000, || {
            format!("{} is {len} bytes", so.display())
        });
    }
}
