//! Regressions of the third review round (issue 21): the Model Exchange plant stops where
//! the Co-Simulation plant does for a solver that only compares indicator signs, crafted
//! and cross-interface FMU states, fmi2SetReal on a continuous state, and FMI 3.0's early
//! return, initial dependencies, instance names and nValues rule.

use crate::common::dl::Fmu;
use crate::common::dl3::Fmu3;
use crate::fmi3_standard::{vr3, Inst3};
use crate::support::*;
use smc_fmu::fmi::fmi2::*;
use smc_fmu::fmi::fmi3::*;
use std::ffi::c_char;
use std::ptr::{null, null_mut};

const NX: usize = 6;

fn vr(name: &str) -> u32 {
    let v = info("SphericalMotor")
        .variables
        .iter()
        .find(|v| v.name == name);
    v.unwrap().vr as u32
}

/// beta0 = 0.0505 rad heading into beta = 0 at 1 rad/s (the reviewer's case).
const BETA0: f64 = 0.0505;

/// An initialized plant with q0[2] = `beta0`, dq0[2] = -1, of interface `kind`.
unsafe fn heading_into_singularity(f: &Fmu, kind: fmi2Type, beta0: f64) -> Inst<'_> {
    let i = Inst::new_as(f, kind);
    let a = &f.api;
    assert_eq!((a.fmi2SetupExperiment)(i.c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    assert_eq!((a.fmi2EnterInitializationMode)(i.c), fmi2OK);
    assert_eq!((a.fmi2SetReal)(i.c, &vr("q0[2]"), 1, &beta0), fmi2OK);
    assert_eq!((a.fmi2SetReal)(i.c, &vr("dq0[2]"), 1, &-1.0), fmi2OK);
    assert_eq!((a.fmi2ExitInitializationMode)(i.c), fmi2OK);
    i
}

/// The Co-Simulation plant's stop: fmi2LastSuccessfulTime after its Discard.
unsafe fn cs_stop(f: &Fmu) -> f64 {
    let i = heading_into_singularity(f, fmi2CoSimulation, BETA0);
    let a = &f.api;
    let mut t = 0.0;
    while (a.fmi2DoStep)(i.c, t, 1e-3, 1) == fmi2OK {
        t += 1e-3;
        assert!(t < 1.0, "the CS plant never stopped");
    }
    let mut last = f64::NAN; // kind 2: fmi2LastSuccessfulTime
    assert_eq!((a.fmi2GetRealStatus)(i.c, 2, &mut last), fmi2OK);
    last
}

/// A forward-Euler ME loop at step `h` that enters Event Mode where the indicator's sign
/// changes (no root finding): the time it stops at and the logged reason.
unsafe fn me_euler_stop(f: &Fmu, h: f64) -> (f64, Vec<String>) {
    let i = heading_into_singularity(f, fmi2ModelExchange, BETA0);
    let a = &f.api;
    let mut ev = fmi2EventInfo::default();
    assert_eq!((a.fmi2NewDiscreteStates)(i.c, &mut ev), fmi2OK);
    assert_eq!((a.fmi2EnterContinuousTimeMode)(i.c), fmi2OK);
    let (mut x, mut dx, mut z, mut z0) = ([0.0; NX], [0.0; NX], [0.0], [0.0]);
    assert_eq!((a.fmi2GetEventIndicators)(i.c, z0.as_mut_ptr(), 1), fmi2OK);
    let mut t = 0.0;
    while t < 0.2 {
        assert_eq!((a.fmi2GetContinuousStates)(i.c, x.as_mut_ptr(), NX), fmi2OK);
        if (a.fmi2GetDerivatives)(i.c, dx.as_mut_ptr(), NX) != fmi2OK {
            return (t, i.errors());
        }
        t += h;
        x.iter_mut().zip(dx).for_each(|(x, d)| *x += h * d);
        assert_eq!((a.fmi2SetTime)(i.c, t), fmi2OK);
        assert_eq!((a.fmi2SetContinuousStates)(i.c, x.as_ptr(), NX), fmi2OK);
        assert_eq!((a.fmi2GetEventIndicators)(i.c, z.as_mut_ptr(), 1), fmi2OK);
        if (z[0] > 0.0) != (z0[0] > 0.0) {
            assert_eq!((a.fmi2EnterEventMode)(i.c), fmi2OK);
            let s = (a.fmi2NewDiscreteStates)(i.c, &mut ev);
            if ev.terminateSimulation != 0 {
                return (t, i.errors());
            }
            assert_eq!(s, fmi2OK);
            assert_eq!((a.fmi2EnterContinuousTimeMode)(i.c), fmi2OK);
            assert_eq!((a.fmi2GetEventIndicators)(i.c, z.as_mut_ptr(), 1), fmi2OK);
        }
        z0 = z;
    }
    (t, i.errors())
}

pub fn model_exchange_stops_at_the_singularity() {
    let f = Fmu::load("SphericalMotor");
    unsafe {
        let cs = cs_stop(&f);
        check((cs - BETA0).abs() < 1e-3, || format!("CS stopped at {cs}"));
        // Steps of 1 ms and 0.1 ms land on both sides of beta = 0 or just short of it.
        for h in [1e-3, 1e-4, 7e-4] {
            let (t, said) = me_euler_stop(&f, h);
            let named = said.iter().any(|m| m.contains("Euler angles are singular"));
            check((t - cs).abs() <= 2.0 * h && named, || {
                format!("ME Euler h = {h}: stopped at {t} (CS at {cs}), {said:?}")
            });
        }
    }
}

/// A serialized state of `i`.
unsafe fn bytes_of(f: &Fmu, c: fmi2Component) -> Vec<u8> {
    let a = &f.api;
    let (mut s, mut n) = (null_mut(), 0);
    assert_eq!((a.fmi2GetFMUstate)(c, &mut s), fmi2OK);
    assert_eq!((a.fmi2SerializedFMUstateSize)(c, s, &mut n), fmi2OK);
    let mut b = vec![0u8; n];
    let r = (a.fmi2SerializeFMUstate)(c, s, b.as_mut_ptr() as *mut c_char, n);
    assert_eq!(r, fmi2OK);
    (a.fmi2FreeFMUstate)(c, &mut s);
    b
}

/// Deserializes `b` into `c`: the status and whether a message says `why`.
unsafe fn read_into(f: &Fmu, i: &Inst, b: &[u8], why: &str) -> (fmi2Status, bool) {
    let mut s = null_mut();
    let r = (f.api.fmi2DeSerializeFMUstate)(i.c, b.as_ptr() as *const c_char, b.len(), &mut s);
    if !s.is_null() {
        (f.api.fmi2FreeFMUstate)(i.c, &mut s);
    }
    (r, i.errors().iter().any(|m| m.contains(why)))
}

/// `b` with the plant's internal value `k` (of the 9 at its end) set to `x`, CRC redone.
fn crafted(b: &[u8], k: usize, x: f64) -> Vec<u8> {
    let mut c = b[..b.len() - 4].to_vec();
    let at = c.len() - 8 * (9 - k);
    c[at..at + 8].copy_from_slice(&x.to_le_bytes());
    c.extend_from_slice(&crc32fast::hash(&c).to_le_bytes());
    c
}

pub fn crafted_and_cross_interface_states_are_refused() {
    let f = Fmu::load("SphericalMotor");
    unsafe {
        let cs = heading_into_singularity(&f, fmi2CoSimulation, 0.7);
        assert_eq!((f.api.fmi2DoStep)(cs.c, 0.0, 1e-2, 1), fmi2OK);
        let good = bytes_of(&f, cs.c);
        let me = heading_into_singularity(&f, fmi2ModelExchange, 0.7);
        let mut ev = fmi2EventInfo::default();
        assert_eq!((f.api.fmi2NewDiscreteStates)(me.c, &mut ev), fmi2OK);
        assert_eq!((f.api.fmi2Terminate)(me.c), fmi2OK);
        let me_bytes = bytes_of(&f, me.c);
        let cases = [
            ("good", good.clone(), fmi2OK, ""),
            (
                "held interval",
                crafted(&good, 6, 0.0),
                fmi2Error,
                "Model Exchange event data",
            ),
            (
                "event beta",
                crafted(&crafted(&good, 7, 1.0), 8, 0.3),
                fmi2Error,
                "Model Exchange event data",
            ),
            (
                "ME state (Terminated)",
                me_bytes.clone(),
                fmi2Error,
                "Model Exchange instance",
            ),
        ];
        for (what, b, want, why) in cases {
            let i = heading_into_singularity(&f, fmi2CoSimulation, 0.7);
            let (r, said) = read_into(&f, &i, &b, why);
            check(r == want && (want == fmi2OK || said), || {
                format!("CS deserialize {what}: {r}, {:?}", i.errors())
            });
        }
        // Into an ME instance: its own kind is taken; a held interval that is not the
        // state's time's is refused.
        let i = heading_into_singularity(&f, fmi2ModelExchange, 0.7);
        let (r, _) = read_into(&f, &i, &me_bytes, "");
        check(r == fmi2OK, || {
            format!("ME state into ME: {r} {:?}", i.errors())
        });
        let far = crafted(&me_bytes, 6, 1e6);
        let (r, said) = read_into(&f, &i, &far, "held disturbance interval");
        check(r == fmi2Error && said, || {
            format!("ME far interval: {r} {:?}", i.errors())
        });
        let i = heading_into_singularity(&f, fmi2ModelExchange, 0.7);
        let (r, said) = read_into(&f, &i, &good, "Co-Simulation instance");
        check(r == fmi2Error && said, || {
            format!("CS state into ME: {r} {:?}", i.errors())
        });
    }
}

pub fn set_real_on_a_continuous_state() {
    let f = Fmu::load("SphericalMotor");
    unsafe {
        let i = heading_into_singularity(&f, fmi2ModelExchange, 0.7);
        let a = &f.api;
        let mut ev = fmi2EventInfo::default();
        assert_eq!((a.fmi2NewDiscreteStates)(i.c, &mut ev), fmi2OK);
        assert_eq!((a.fmi2EnterContinuousTimeMode)(i.c), fmi2OK);
        let r = (a.fmi2SetReal)(i.c, &vr("q[2]"), 1, &0.9);
        let mut x = [0.0; NX];
        assert_eq!((a.fmi2GetContinuousStates)(i.c, x.as_mut_ptr(), NX), fmi2OK);
        let mut q = 0.0;
        assert_eq!((a.fmi2GetReal)(i.c, &vr("q[2]"), 1, &mut q), fmi2OK);
        check(r == fmi2OK && x[1] == 0.9 && q == 0.9, || {
            format!("SetReal q[2] in CT: {r}, states {x:?}, q[2] {q}")
        });
    }
}

/// fmi3DoStep into the singularity: OK, terminateSimulation, lastSuccessfulTime the time
/// reached and the instance there; earlyReturn only where the importer allowed it.
pub fn fmi3_step_that_stops_returns_early() {
    let f = Fmu3::load("SphericalMotor");
    for allowed in [0u8, 1] {
        let log: Box<crate::common::dl3::Messages> = Box::default();
        let a = &f.api;
        unsafe {
            let c = (a.fmi3InstantiateCoSimulation)(
                c"stop".as_ptr(),
                f.token.as_ptr(),
                null(),
                0,
                1,
                0,
                allowed,
                null(),
                0,
                &*log as *const _ as *mut std::ffi::c_void,
                Some(crate::common::dl3::record),
                None,
            );
            assert!(!c.is_null());
            assert_eq!(
                (a.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0),
                fmi3OK
            );
            let set =
                |n: &str, x: &[f64; 3]| (a.fmi3SetFloat64)(c, &vr3(&f.id, n), 1, x.as_ptr(), 3);
            assert_eq!(set("q0", &[0.0, 0.01, 0.0]), fmi3OK);
            assert_eq!(set("dq0", &[0.0, -1.0, 0.0]), fmi3OK);
            assert_eq!((a.fmi3ExitInitializationMode)(c), fmi3OK);
            let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
            let r = (a.fmi3DoStep)(c, 0.0, 0.1, 0, &mut e, &mut term, &mut early, &mut last);
            let (mut t, time) = (f64::NAN, vr3(&f.id, "time"));
            assert_eq!((a.fmi3GetFloat64)(c, &time, 1, &mut t, 1), fmi3OK);
            let said = log.borrow().iter().any(|m| m.2.contains("singular"));
            check(
                r == fmi3OK && term == 1 && early == allowed && last < 0.0101 && t == last && said,
                || {
                    format!("fmi3DoStep into the singularity (earlyReturnAllowed {allowed}): {r}, terminate {term}, early {early}, last {last}, time {t}")
                },
            );
            (a.fmi3FreeInstance)(c);
        }
    }
}

pub fn fmi3_initial_dependencies_names_and_n_values() {
    let f = Fmu3::load("SphericalMotor");
    let a = &f.api;
    unsafe {
        let i = Inst3::new(&f);
        let q = vr3(&f.id, "q");
        let deps = |c| {
            let mut n = usize::MAX;
            let r = (a.fmi3GetNumberOfVariableDependencies)(c, q, &mut n);
            let mut v = vec![0u32; n.min(8)];
            let (mut e1, mut e2, mut k) = (vec![0; v.len()], vec![0; v.len()], vec![0; v.len()]);
            let r2 = (a.fmi3GetVariableDependencies)(
                c,
                q,
                e1.as_mut_ptr(),
                v.as_mut_ptr(),
                e2.as_mut_ptr(),
                k.as_mut_ptr(),
                v.len(),
            );
            (r, r2, v)
        };
        assert_eq!(
            (a.fmi3EnterInitializationMode)(i.c, 0, 0.0, 0.0, 0, 0.0),
            fmi3OK
        );
        let init = deps(i.c);
        check(init == (fmi3OK, fmi3OK, vec![vr3(&f.id, "q0")]), || {
            format!("q's dependencies in Initialization Mode: {init:?}")
        });
        assert_eq!((a.fmi3ExitInitializationMode)(i.c), fmi3OK);
        // One ModelStructure for both interfaces: after initialization q depends on the
        // continuous state q (a known in Model Exchange), and on no input.
        let step = deps(i.c);
        check(step == (fmi3OK, fmi3OK, vec![q]), || {
            format!("q's dependencies in Step Mode: {step:?}")
        });
        // instanceName of white space only.
        let log: Box<crate::common::dl3::Messages> = Box::default();
        for name in [c" ", c"  \t "] {
            let c = (a.fmi3InstantiateCoSimulation)(
                name.as_ptr(),
                f.token.as_ptr(),
                null(),
                0,
                1,
                0,
                0,
                null(),
                0,
                &*log as *const _ as *mut std::ffi::c_void,
                Some(crate::common::dl3::record),
                None,
            );
            check(c.is_null(), || format!("instanceName {name:?} accepted"));
        }
    }
    // nValueReferences = 0 with nValues = 5: fmi3Error from every getter and setter.
    let i = Inst3::new(&f);
    let mut buf = [0u64; 8];
    let p = buf.as_mut_ptr();
    type Call<'a> = Box<dyn Fn(fmi3Instance) -> fmi3Status + 'a>;
    let calls: Vec<(&str, Call)> = unsafe {
        vec![
            (
                "GetFloat64",
                Box::new(|c| (a.fmi3GetFloat64)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetFloat32",
                Box::new(|c| (a.fmi3GetFloat32)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetInt8",
                Box::new(|c| (a.fmi3GetInt8)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetUInt8",
                Box::new(|c| (a.fmi3GetUInt8)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetInt16",
                Box::new(|c| (a.fmi3GetInt16)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetUInt16",
                Box::new(|c| (a.fmi3GetUInt16)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetInt32",
                Box::new(|c| (a.fmi3GetInt32)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetUInt32",
                Box::new(|c| (a.fmi3GetUInt32)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetInt64",
                Box::new(|c| (a.fmi3GetInt64)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetUInt64",
                Box::new(|c| (a.fmi3GetUInt64)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetBoolean",
                Box::new(|c| (a.fmi3GetBoolean)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetString",
                Box::new(|c| (a.fmi3GetString)(c, null(), 0, p as _, 5)),
            ),
            (
                "GetBinary",
                Box::new(|c| (a.fmi3GetBinary)(c, null(), 0, p as _, p as _, 5)),
            ),
            (
                "SetFloat64",
                Box::new(|c| (a.fmi3SetFloat64)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetFloat32",
                Box::new(|c| (a.fmi3SetFloat32)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetInt8",
                Box::new(|c| (a.fmi3SetInt8)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetUInt8",
                Box::new(|c| (a.fmi3SetUInt8)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetInt16",
                Box::new(|c| (a.fmi3SetInt16)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetUInt16",
                Box::new(|c| (a.fmi3SetUInt16)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetInt32",
                Box::new(|c| (a.fmi3SetInt32)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetUInt32",
                Box::new(|c| (a.fmi3SetUInt32)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetInt64",
                Box::new(|c| (a.fmi3SetInt64)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetUInt64",
                Box::new(|c| (a.fmi3SetUInt64)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetBoolean",
                Box::new(|c| (a.fmi3SetBoolean)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetString",
                Box::new(|c| (a.fmi3SetString)(c, null(), 0, p as _, 5)),
            ),
            (
                "SetBinary",
                Box::new(|c| (a.fmi3SetBinary)(c, null(), 0, p as _, p as _, 5)),
            ),
        ]
    };
    for (what, call) in &calls {
        unsafe { (a.fmi3Reset)(i.c) };
        i.clear();
        unsafe { (a.fmi3EnterInitializationMode)(i.c, 0, 0.0, 0.0, 0, 0.0) };
        let r = call(i.c);
        let said = i.errors().iter().any(|m| m.contains("nValues = 5"));
        check(r == fmi3Error && said, || {
            format!("fmi3{what} with nvr 0, nValues 5: {r} {:?}", i.errors())
        });
    }
}
