//! NaN, Inf and huge values, and times and steps at the limits of floating point.

use crate::common::dl::{self, Fmu};
use crate::support::*;
use smc_fmu::fmi::fmi2::*;
use smc_fmu::model::{Causality, VarType};
use std::ffi::c_char;
use std::ptr::null_mut;

/// What a huge but finite value does is documented in docs/conformance.md ("Bad values"): refused by a
/// range or rule, or accepted and then either computed or refused by the step (an
/// overflowing state is fmi2Error); never a hang, a panic or a non-finite output.
pub fn nan_inf_and_huge_values() {
    for id in dl::ALL.iter().copied() {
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
            for x in [1e300, -1e300, 1e-300, 1e308, -1e308, f64::MAX, -f64::MAX] {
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
                states_read_back(&f, &i, &format!("{} = {x}", v.name));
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
}

fn vr(id: &str, name: &str) -> u32 {
    let v = info(id).variables.iter().find(|v| v.name == name);
    v.unwrap_or_else(|| panic!("{id} has no {name}")).vr as u32
}

/// A state that serializes with fmi2OK must deserialize with fmi2OK (and a refused
/// serialization is logged); the instance keeps its phase either way.
fn states_read_back(f: &Fmu, i: &Inst, what: &str) {
    let a = &f.api;
    unsafe {
        let mut s = null_mut();
        if (a.fmi2GetFMUstate)(i.c, &mut s) != fmi2OK {
            return;
        }
        let mut n = 0;
        let size = (a.fmi2SerializedFMUstateSize)(i.c, s, &mut n);
        if size == fmi2OK {
            let mut buf = vec![0 as c_char; n];
            let w = (a.fmi2SerializeFMUstate)(i.c, s, buf.as_mut_ptr(), n);
            let mut back = null_mut();
            let r = (a.fmi2DeSerializeFMUstate)(i.c, buf.as_ptr(), n, &mut back);
            check(w == fmi2OK && r == fmi2OK, || {
                format!(
                    "{}: {what}: serialized with {w}, read back with {r}: {:?}",
                    f.id,
                    i.errors()
                )
            });
            (a.fmi2FreeFMUstate)(i.c, &mut back);
        } else {
            check(!i.errors().is_empty(), || {
                format!("{}: {what}: size {size} unlogged", f.id)
            });
        }
        (a.fmi2FreeFMUstate)(i.c, &mut s);
    }
}

/// Finite, in-range values whose arithmetic overflows: every output read with fmi2OK is
/// finite, or the read (or the step) is fmi2Error with a message.
pub fn no_non_finite_result_with_ok() {
    let controllers = [
        "SMC",
        "SaturationSMC",
        "PDParallelSMC",
        "FuzzySMC",
        "SuperTwistingSMC",
    ];
    let mut cases: Vec<(&str, Vec<(&str, f64)>)> = vec![
        ("Actuator", vec![("tau_cmd[1]", 1e308), ("mu", 1e-3)]),
        (
            "Actuator",
            vec![("tau_cmd[1]", -1e308), ("rate_limit", 1e308)],
        ),
        ("Sensor", vec![("q[1]", 1e308), ("counts", 3.0)]),
        ("Sensor", vec![("q[1]", -1e308), ("noise_q", 1e308)]),
        ("SphericalMotor", vec![("disturbance_std", 1e308)]),
        ("SphericalMotor", vec![("disturbance_std", f64::MAX)]),
        ("SphericalMotor", vec![("dq0[1]", 1e154), ("dq0[3]", 1e154)]),
    ];
    for c in controllers {
        cases.push((c, vec![("reference", 1.0), ("step_target[1]", 1e308)]));
        cases.push((
            c,
            vec![
                ("lambda[1]", 0.0),
                ("q[1]", -1e308),
                ("reference", 1.0),
                ("step_target[1]", 1e308),
            ],
        ));
        cases.push((c, vec![("q[2]", 1e308), ("dq[1]", 1e308)]));
        cases.push((
            c,
            vec![("surface", 2.0), ("q[1]", 1e308), ("lambda[1]", 1e3)],
        ));
    }
    for (id, values) in cases {
        let f = Fmu::load(id);
        let a = &f.api;
        let outputs: Vec<u32> = info(id)
            .variables
            .iter()
            .filter(|v| v.ty == VarType::Real)
            .map(|v| v.vr as u32)
            .collect();
        let i = in_phase(&f, InitializationMode).unwrap();
        let what = format!("{values:?}");
        unsafe {
            let mut set_ok = true;
            for (name, x) in &values {
                let r = vr(id, name);
                let s = if ["surface", "reference", "counts"].contains(name) {
                    (a.fmi2SetInteger)(i.c, &r, 1, &(*x as i32))
                } else {
                    (a.fmi2SetReal)(i.c, &r, 1, x)
                };
                set_ok &= s == fmi2OK;
            }
            if !set_ok {
                check(!i.errors().is_empty(), || {
                    format!("{id} {what}: refused unlogged")
                });
                continue;
            }
            let mut status = (a.fmi2ExitInitializationMode)(i.c);
            for k in 0..50 {
                let mut out = vec![0.0f64; outputs.len()];
                let g = (a.fmi2GetReal)(i.c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr());
                let bad: Vec<usize> = (0..out.len()).filter(|&j| !out[j].is_finite()).collect();
                check(g != fmi2OK || bad.is_empty(), || {
                    format!("{id} {what}: fmi2GetReal OK with non-finite values at vr {bad:?}")
                });
                check(g == fmi2OK || !i.errors().is_empty(), || {
                    format!("{id} {what}: GetReal {g} unlogged")
                });
                if status != fmi2OK || g != fmi2OK {
                    break;
                }
                status = (a.fmi2DoStep)(i.c, k as f64 * 1e-3, 1e-3, 0);
                check(status == fmi2OK || !i.errors().is_empty(), || {
                    format!("{id} {what}: step {status} unlogged")
                });
            }
            states_read_back(&f, &i, &what);
        }
    }
}

/// Every model, at start times up to the float limit, with steps from the smallest
/// double up: every call returns within its time limit, with OK (finite outputs),
/// Discard or Error (logged).
pub fn every_call_returns_at_extreme_times_and_steps() {
    use std::sync::Arc;
    use std::time::Duration;
    let starts = [
        0.0,
        1e7,
        1.7e9,
        1e15,
        1e17,
        1e300,
        -1e300,
        f64::MAX / 2.0,
        f64::MAX,
    ];
    let steps = [1e-3, 1e-9, 1e-300, 5e-324, 1.0, 1e6, 1e300, f64::MAX];
    for id in dl::ALL.iter().copied() {
        let f = Arc::new(Shared(Fmu::load(id)));
        let holds: &[(f64, f64)] = if id == "SphericalMotor" {
            &[
                (0.0, 0.01),
                (0.3, 0.01),
                (0.3, 1e-9),
                (0.3, 1e-300),
                (0.3, 1e300),
            ]
        } else {
            &[(0.0, 0.0)]
        };
        for &t0 in &starts {
            for &h in &steps {
                for &(std, hold) in holds {
                    let what = format!("{id} start {t0:e} h {h:e} disturbance ({std}, {hold:e})");
                    let f = Arc::clone(&f);
                    let w = what.clone();
                    let r = within(Duration::from_secs(20), &what, move || {
                        let f = &f.0;
                        let a = &f.api;
                        let i = Inst::new(f);
                        let mut wrong = Vec::new();
                        unsafe {
                            assert_eq!((a.fmi2SetupExperiment)(i.c, 0, 0.0, t0, 0, 0.0), fmi2OK);
                            assert_eq!((a.fmi2EnterInitializationMode)(i.c), fmi2OK);
                            if id == "SphericalMotor" {
                                let vrs = [vr(id, "disturbance_std"), vr(id, "disturbance_hold")];
                                assert_eq!(
                                    (a.fmi2SetReal)(i.c, vrs.as_ptr(), 2, [std, hold].as_ptr()),
                                    fmi2OK
                                );
                            }
                            // With the disturbance on, a start time whose hold intervals
                            // are not resolved (t / hold >= 2^40) is refused already here.
                            let x = t0.abs() / hold;
                            let unresolved = std > 0.0 && (x.is_nan() || x >= 2f64.powi(40));
                            let x = (a.fmi2ExitInitializationMode)(i.c);
                            if unresolved {
                                let e = i.errors();
                                if x != fmi2Error || e.len() != 1 || !e[0].contains("2^40") {
                                    wrong.push(format!("{w}: exit initialization: {x} {e:?}"));
                                }
                                return wrong;
                            }
                            assert_eq!(x, fmi2OK);
                            let mut t = t0;
                            for _ in 0..2 {
                                i.clear();
                                let s = (a.fmi2DoStep)(i.c, t, h, 0);
                                let e = i.errors();
                                let logged = if s == fmi2OK {
                                    e.is_empty()
                                } else {
                                    e.len() == 1
                                };
                                if ![fmi2OK, fmi2Discard, fmi2Error].contains(&s) || !logged {
                                    wrong.push(format!("{w}: doStep at {t:e}: {s} {e:?}"));
                                }
                                if s != fmi2OK {
                                    break;
                                }
                                let mut x = [0.0f64; 3];
                                let g =
                                    (a.fmi2GetReal)(i.c, [0u32, 1, 2].as_ptr(), 3, x.as_mut_ptr());
                                if g == fmi2OK && x.iter().any(|v| !v.is_finite()) {
                                    wrong.push(format!("{w}: non-finite output {x:?} with OK"));
                                }
                                t += h;
                            }
                        }
                        wrong
                    });
                    for w in r.unwrap_or_default() {
                        check(false, || w);
                    }
                    count_case();
                }
            }
        }
    }
    // The reproductions behind these cases: a 1e-9 s hold at t = 1e7 s (it used to hang in
    // fmi2DoStep) is refused when initialization mode ends.
    let f = Fmu::load("SphericalMotor");
    let a = &f.api;
    let i = Inst::new(&f);
    unsafe {
        assert_eq!((a.fmi2SetupExperiment)(i.c, 0, 0.0, 1e7, 0, 0.0), fmi2OK);
        assert_eq!((a.fmi2EnterInitializationMode)(i.c), fmi2OK);
        let vrs = [
            vr("SphericalMotor", "disturbance_std"),
            vr("SphericalMotor", "disturbance_hold"),
        ];
        assert_eq!(
            (a.fmi2SetReal)(i.c, vrs.as_ptr(), 2, [0.3, 1e-9].as_ptr()),
            fmi2OK
        );
        let s = (a.fmi2ExitInitializationMode)(i.c);
        let e = i.errors();
        check(
            s == fmi2Error && e.len() == 1 && e[0].contains("2^40"),
            || format!("tiny hold at 1e7: {s} {e:?}"),
        );
    }
    let f = Fmu::load("SMC");
    let i = in_phase(&f, StepComplete).unwrap();
    unsafe {
        let first = (f.api.fmi2DoStep)(i.c, 0.0, 1e308, 0);
        let second = (f.api.fmi2DoStep)(i.c, 1e308, 1e308, 0);
        let e = i.errors();
        check(
            first == fmi2OK
                && second == fmi2Error
                && e.len() == 1
                && e[0].contains("not a finite time"),
            || format!("steps to 2e308: {first} {second} {e:?}"),
        );
    }
}

/// A trajectory through beta = 0 (or pi) is stopped with fmi2Discard before it crosses,
/// wherever the crossing falls between RK4 stage points; never stepped over with OK, and
/// never an overflow Error. Start angles from a fixed seed (replayable).
pub fn the_singularity_is_never_stepped_over() {
    let id = "SphericalMotor";
    let f = Fmu::load(id);
    let a = &f.api;
    let mut starts = vec![
        (0.01, -1.0),
        (0.010025, -1.0),
        (0.0100125, -1.0),
        (-0.01, 1.0),
    ];
    starts.push((std::f64::consts::PI - 0.0101, 1.0));
    let mut seed: u64 = 0x5EED_0008;
    for _ in 0..40 {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
        starts.push((0.005 + 0.015 * u, -1.0));
    }
    for &(beta0, rate) in &starts {
        for alpha_rate in [0.0, 0.1, 1.0] {
            let i = in_phase(&f, InitializationMode).unwrap();
            let what = format!("beta0 = {beta0}, dbeta0 = {rate}, dalpha0 = {alpha_rate}");
            unsafe {
                let vrs = [vr(id, "q0[2]"), vr(id, "dq0[2]"), vr(id, "dq0[1]")];
                assert_eq!(
                    (a.fmi2SetReal)(i.c, vrs.as_ptr(), 3, [beta0, rate, alpha_rate].as_ptr()),
                    fmi2OK
                );
                assert_eq!((a.fmi2ExitInitializationMode)(i.c), fmi2OK);
                let energy = |c| {
                    let mut e = 0.0;
                    (a.fmi2GetReal)(c, &vr(id, "energy"), 1, &mut e);
                    e
                };
                let e0 = energy(i.c);
                let (mut last, mut k, mut same_side) = (fmi2OK, 0, true);
                while last == fmi2OK && k < 100 {
                    last = (a.fmi2DoStep)(i.c, k as f64 * 1e-3, 1e-3, 0);
                    k += 1;
                    let mut beta = 0.0;
                    (a.fmi2GetReal)(i.c, &vr(id, "q[2]"), 1, &mut beta);
                    same_side &= beta.sin() * beta0.sin() > 0.0;
                }
                let mut t = f64::NAN;
                (a.fmi2GetRealStatus)(i.c, 2, &mut t); // fmi2LastSuccessfulTime
                                                       // Without an alpha rate beta moves at a constant rate and crosses zero at
                                                       // t = |beta0| / |rate| (or pi at (pi - beta0) / rate); with one, the
                                                       // centrifugal barrier turns it back before the singularity, and the
                                                       // refined substeps must carry it through with the energy kept.
                let drift = (energy(i.c) / e0 - 1.0).abs();
                let ok = if alpha_rate == 0.0 {
                    let crossing = beta0.sin().abs() / rate.abs();
                    last == fmi2Discard && t <= crossing + 1e-12
                } else {
                    last == fmi2Discard || (last == fmi2OK && drift < 1e-6)
                };
                check(ok && same_side, || {
                    format!(
                        "{what}: step {k} gave {last} (LastSuccessfulTime {t}), beta on its side: {same_side}, energy drift {drift:e}: {:?}",
                        i.errors()
                    )
                });
            }
        }
    }
}
