//! The hostile importer on the FMI 3.0 FMUs: call sequence, NULL pointers, value
//! references, types and array sizes, bad values, stale handles and state bytes. Each case
//! must give the status FMI 3.0 requires and exactly one logged message (none where there
//! is no live instance to log with), and never crash.

use crate::common::dl::{Fmu, ALL};
use crate::common::dl3::{Fmu3, Messages};
use crate::fmi3_standard::*;
use crate::support::*;
use smc_fmu::fmi::fmi3::*;
use smc_fmu::model::VarType;
use std::ptr::{null, null_mut};

fn one_error(i: &Inst3, status: fmi3Status, want: fmi3Status) -> bool {
    status == want && i.errors().len() == 1
}

pub fn every_function_in_every_state() {
    for id in ALL.iter().copied() {
        let f = Fmu3::load(id);
        let d = donor3(&f);
        for phase in PHASES {
            for func in funcs3() {
                let Some(i) = in_phase3(&f, phase) else {
                    continue;
                };
                let status = unsafe { call3(&f, i.c, &d, &func) };
                let errors = i.errors();
                if allowed3(&func).contains(&phase) {
                    let want = status_when_allowed3(&func);
                    let reason = want == fmi3OK
                        || errors.first().is_some_and(|e| e.contains("not supported"));
                    let messages = usize::from(want != fmi3OK);
                    check(status == want && errors.len() == messages && reason, || {
                        format!("{id} {func} in {phase:?}: status {status} (want {want}), messages {errors:?}")
                    });
                } else {
                    let named = errors.len() == 1
                        && errors[0].contains("illegal call sequence")
                        && errors[0].contains(&func);
                    check(status == fmi3Error && named, || {
                        format!("{id} {func} in {phase:?}: status {status} (want 3), messages {errors:?}")
                    });
                    let r = unsafe { (f.api.fmi3Reset)(i.c) };
                    check(r == fmi3OK, || {
                        format!("{id} fmi3Reset after {func} in {phase:?}: {r}")
                    });
                }
            }
        }
    }
}

/// One call on an instance pointer.
type Call<'a> = Box<dyn Fn(fmi3Instance) -> fmi3Status + 'a>;

pub fn null_instance_null_arrays_and_refused_instantiation() {
    for id in ALL.iter().copied() {
        let f = Fmu3::load(id);
        let a = &f.api;
        let d = donor3(&f);
        unsafe {
            let mut junk = [0u64; 64];
            for c in [null_mut(), junk.as_mut_ptr() as fmi3Instance] {
                for func in funcs3() {
                    let s = call3(&f, c, &d, &func);
                    check(s == fmi3Error, || {
                        format!("{id} {func} on a bad instance pointer: {s}")
                    });
                }
                (a.fmi3FreeInstance)(c);
            }
            // An output array of three of each model.
            let q = vr3(
                id,
                match id {
                    "SphericalMotor" => "q",
                    "Sensor" => "q_meas",
                    _ => "tau",
                },
            );
            let (mut b, mut t) = (0u8, 0.0f64);
            let (bp, tp): (*mut u8, *mut f64) = (&mut b, &mut t);
            let cases: Vec<(&str, Call)> = vec![
                (
                    "GetFloat64 vr",
                    Box::new(|c| (a.fmi3GetFloat64)(c, null(), 1, [0.0; 3].as_mut_ptr(), 3)),
                ),
                (
                    "GetFloat64 values",
                    Box::new(|c| (a.fmi3GetFloat64)(c, &q, 1, null_mut(), 3)),
                ),
                (
                    "SetFloat64 values",
                    Box::new(|c| (a.fmi3SetFloat64)(c, &q, 1, null(), 3)),
                ),
                (
                    "GetInt32 values",
                    Box::new(|c| (a.fmi3GetInt32)(c, null(), 1, null_mut(), 1)),
                ),
                (
                    "SetBoolean values",
                    Box::new(|c| (a.fmi3SetBoolean)(c, null(), 1, null(), 1)),
                ),
                (
                    "SetDebugLogging categories",
                    Box::new(|c| (a.fmi3SetDebugLogging)(c, 1, 2, null())),
                ),
                (
                    "DoStep eventHandlingNeeded",
                    Box::new(|c| (a.fmi3DoStep)(c, 0.0, 1e-3, 0, null_mut(), bp, bp, tp)),
                ),
                (
                    "DoStep terminateSimulation",
                    Box::new(|c| (a.fmi3DoStep)(c, 0.0, 1e-3, 0, bp, null_mut(), bp, tp)),
                ),
                (
                    "DoStep earlyReturn",
                    Box::new(|c| (a.fmi3DoStep)(c, 0.0, 1e-3, 0, bp, bp, null_mut(), tp)),
                ),
                (
                    "DoStep lastSuccessfulTime",
                    Box::new(|c| (a.fmi3DoStep)(c, 0.0, 1e-3, 0, bp, bp, bp, null_mut())),
                ),
                (
                    "GetFMUState slot",
                    Box::new(|c| (a.fmi3GetFMUState)(c, null_mut())),
                ),
                (
                    "SerializeFMUState buffer",
                    Box::new(|c| (a.fmi3SerializeFMUState)(c, d.state, null_mut(), d.bytes.len())),
                ),
                (
                    "DeserializeFMUState bytes",
                    Box::new(|c| (a.fmi3DeserializeFMUState)(c, null(), 8, &mut null_mut())),
                ),
                (
                    "SerializedFMUStateSize size",
                    Box::new(|c| (a.fmi3SerializedFMUStateSize)(c, d.state, null_mut())),
                ),
                (
                    "GetNumberOfVariableDependencies n",
                    Box::new(|c| {
                        let out = interface::by_identifier(id).unwrap().outputs[0].0;
                        (a.fmi3GetNumberOfVariableDependencies)(c, out, null_mut())
                    }),
                ),
            ];
            for (what, case) in &cases {
                let i = in_phase3(&f, StepComplete).unwrap();
                let s = case(i.c);
                check(one_error(&i, s, fmi3Error), || {
                    format!("{id} NULL {what}: {s}, {:?}", i.errors())
                });
            }
        }
        refused_instantiations(&f);
    }
}

/// fmi3Instantiate* that must return NULL and log why (or not crash without a logger).
fn refused_instantiations(f: &Fmu3) {
    let a = &f.api;
    let log = Messages::default();
    let env = &log as *const Messages as *mut std::ffi::c_void;
    let logger: fmi3LogMessageCallback = Some(crate::common::dl3::record);
    let tok = f.token.as_ptr();
    let name = c"x".as_ptr();
    let vr = 0u32;
    // fmi3InstantiateCoSimulation(name, token, eventModeUsed, required variables).
    let cs = move |n: fmi3String, t: fmi3String, event: u8, req: usize| unsafe {
        let r = if req > 0 { &vr as *const u32 } else { null() };
        (a.fmi3InstantiateCoSimulation)(n, t, null(), 0, 1, event, 0, r, req, env, logger, None)
    };
    type Inst<'a> = Box<dyn Fn() -> fmi3Instance + 'a>;
    let mut cases: Vec<(&str, Inst)> = vec![
        ("NULL name", Box::new(move || cs(null(), tok, 0, 0))),
        ("empty name", Box::new(move || cs(c"".as_ptr(), tok, 0, 0))),
        ("NULL token", Box::new(move || cs(name, null(), 0, 0))),
        (
            "wrong token",
            Box::new(move || cs(name, c"{0}".as_ptr(), 0, 0)),
        ),
        ("eventModeUsed", Box::new(move || cs(name, tok, 1, 0))),
        (
            "requiredIntermediateVariables",
            Box::new(move || cs(name, tok, 0, 1)),
        ),
        (
            "Scheduled Execution",
            Box::new(move || unsafe {
                (a.fmi3InstantiateScheduledExecution)(
                    name,
                    tok,
                    null(),
                    0,
                    1,
                    env,
                    logger,
                    None,
                    None,
                    None,
                )
            }),
        ),
    ];
    // Model Exchange: the controllers have none (the plant's is tested in fmi3_me.rs).
    if f.id != "SphericalMotor" {
        cases.push((
            "Model Exchange",
            Box::new(move || unsafe {
                (a.fmi3InstantiateModelExchange)(name, tok, null(), 0, 1, env, logger)
            }),
        ));
    }
    for (what, case) in &cases {
        log.borrow_mut().clear();
        let c = case();
        let n = log.borrow().iter().filter(|m| m.0 == fmi3Error).count();
        check(c.is_null() && n == 1, || {
            format!(
                "{} instantiate with {what}: {c:?}, {:?}",
                f.id,
                log.borrow()
            )
        });
        // Without a logger (FMI 3.0 allows NULL): refused all the same, nothing to crash on.
        let c2 = unsafe {
            (a.fmi3InstantiateCoSimulation)(
                name,
                c"{0}".as_ptr(),
                null(),
                0,
                0,
                0,
                0,
                null(),
                0,
                env,
                None,
                None,
            )
        };
        check(c2.is_null(), || {
            format!("{} instantiate without a logger", f.id)
        });
    }
}

/// Calls the typed getter `ty` (a type name) on `vrs` with `n` values; the status.
unsafe fn get_as(f: &Fmu3, c: fmi3Instance, ty: &str, vrs: &[u32], n: usize) -> fmi3Status {
    let a = &f.api;
    let (p, k) = (vrs.as_ptr(), vrs.len());
    let mut buf = vec![0u64; n.max(1)];
    let out = buf.as_mut_ptr();
    match ty {
        "Float64" => (a.fmi3GetFloat64)(c, p, k, out as *mut f64, n),
        "Int32" => (a.fmi3GetInt32)(c, p, k, out as *mut i32, n),
        "Boolean" => (a.fmi3GetBoolean)(c, p, k, out as *mut u8, n),
        "Float32" => (a.fmi3GetFloat32)(c, p, k, out as *mut f32, n),
        "Int8" => (a.fmi3GetInt8)(c, p, k, out as *mut i8, n),
        "UInt8" => (a.fmi3GetUInt8)(c, p, k, out as *mut u8, n),
        "Int16" => (a.fmi3GetInt16)(c, p, k, out as *mut i16, n),
        "UInt16" => (a.fmi3GetUInt16)(c, p, k, out as *mut u16, n),
        "UInt32" => (a.fmi3GetUInt32)(c, p, k, out as *mut u32, n),
        "Int64" => (a.fmi3GetInt64)(c, p, k, out as *mut i64, n),
        "UInt64" => (a.fmi3GetUInt64)(c, p, k, out, n),
        "String" => (a.fmi3GetString)(c, p, k, out as *mut fmi3String, n),
        t => panic!("{t}"),
    }
}

const TYPES: [&str; 12] = [
    "Float64", "Int32", "Boolean", "Float32", "Int8", "UInt8", "Int16", "UInt16", "UInt32",
    "Int64", "UInt64", "String",
];

fn type_of(v: &interface::Variable) -> &'static str {
    match v.ty {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

pub fn value_references_types_and_array_sizes() {
    for id in ALL.iter().copied() {
        let f = Fmu3::load(id);
        let iface = interface::by_identifier(id).unwrap();
        let i = in_phase3(&f, StepComplete).unwrap();
        let last = iface.variables.last().unwrap();
        // Past the end, the largest, and an element of an array that is not its first.
        let array = iface.variables.iter().find(|v| v.len > 1).unwrap();
        let unknown = [last.vr + last.len as u32, u32::MAX, array.vr + 1];
        unsafe {
            for vr in unknown {
                for ty in TYPES {
                    i.clear();
                    let s = get_as(&f, i.c, ty, &[vr], 1);
                    check(one_error(&i, s, fmi3Error), || {
                        format!("{id} fmi3Get{ty} of unknown vr {vr}: {s}")
                    });
                    (f.api.fmi3Reset)(i.c);
                    let _ = (f.api.fmi3EnterInitializationMode)(i.c, 0, 0.0, 0.0, 0, 0.0);
                    let _ = (f.api.fmi3ExitInitializationMode)(i.c);
                }
            }
            for v in iface.variables {
                for ty in TYPES {
                    for n in [v.len.saturating_sub(1), v.len, v.len + 1] {
                        i.clear();
                        let s = get_as(&f, i.c, ty, &[v.vr], n);
                        let good = ty == type_of(v) && n == v.len;
                        let ok = if good {
                            s == fmi3OK && i.errors().is_empty()
                        } else {
                            one_error(&i, s, fmi3Error)
                        };
                        check(ok, || {
                            format!(
                                "{id} fmi3Get{ty} of '{}' ({} values) with nValues {n}: {s} {:?}",
                                v.name,
                                v.len,
                                i.errors()
                            )
                        });
                        if !good {
                            (f.api.fmi3Reset)(i.c);
                            let _ = (f.api.fmi3EnterInitializationMode)(i.c, 0, 0.0, 0.0, 0, 0.0);
                            let _ = (f.api.fmi3ExitInitializationMode)(i.c);
                        }
                    }
                }
            }
            // Several arrays at once: nValues is their total.
            let reals: Vec<&interface::Variable> = iface
                .variables
                .iter()
                .filter(|v| v.ty == VarType::Real)
                .collect();
            let vrs: Vec<u32> = reals.iter().map(|v| v.vr).collect();
            let total: usize = reals.iter().map(|v| v.len).sum();
            i.clear();
            let s = get_as(&f, i.c, "Float64", &vrs, total);
            check(s == fmi3OK && i.errors().is_empty(), || {
                format!("{id} every Float64 at once: {s} {:?}", i.errors())
            });
        }
        booleans_that_are_not_bytes_0_or_1(&f);
    }
}

fn booleans_that_are_not_bytes_0_or_1(f: &Fmu3) {
    let iface = interface::by_identifier(&f.id).unwrap();
    for v in iface.variables.iter().filter(|v| v.ty == VarType::Boolean) {
        for byte in [2u8, 0xff] {
            let i = in_phase3(f, Instantiated).unwrap();
            let s = unsafe { (f.api.fmi3SetBoolean)(i.c, &v.vr, 1, &byte, 1) };
            check(one_error(&i, s, fmi3Error), || {
                format!("{} fmi3SetBoolean '{}' = byte {byte}: {s}", f.id, v.name)
            });
        }
    }
}

pub fn bad_values_and_times() {
    for id in ALL.iter().copied() {
        let f = Fmu3::load(id);
        let a = &f.api;
        let iface = interface::by_identifier(id).unwrap();
        let info = info(id);
        // Every settable Float64 element: NaN, infinities, and below its minimum.
        for v in iface
            .variables
            .iter()
            .filter(|v| v.ty == VarType::Real && (v.vr as usize) < info.variables.len())
        {
            let scalar = &info.variables[v.vr as usize];
            if !matches!(
                scalar.causality,
                smc_fmu::model::Causality::Parameter | smc_fmu::model::Causality::Input
            ) {
                continue;
            }
            let mut bad = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
            bad.extend(scalar.min.map(|m| m - 1.0 - m.abs()));
            for x in bad {
                for k in 0..v.len {
                    let i = in_phase3(&f, Instantiated).unwrap();
                    let mut values: Vec<f64> = (0..v.len)
                        .map(|e| info.variables[v.vr as usize + e].start)
                        .collect();
                    values[k] = x;
                    let s = unsafe { (a.fmi3SetFloat64)(i.c, &v.vr, 1, values.as_ptr(), v.len) };
                    check(one_error(&i, s, fmi3Error), || {
                        format!("{id} '{}'[{k}] = {x}: {s} {:?}", v.name, i.errors())
                    });
                }
            }
        }
        // Times: fmi3EnterInitializationMode and fmi3DoStep.
        let enter: [(u8, f64, f64, u8, f64); 5] = [
            (0, 0.0, f64::NAN, 0, 0.0),
            (0, 0.0, 1.0, 1, 0.5),
            (1, f64::NAN, 0.0, 0, 0.0),
            (1, -1.0, 0.0, 0, 0.0),
            (0, 0.0, 0.0, 1, f64::INFINITY),
        ];
        for (td, tol, start, sd, stop) in enter {
            let i = in_phase3(&f, Instantiated).unwrap();
            let s = unsafe { (a.fmi3EnterInitializationMode)(i.c, td, tol, start, sd, stop) };
            check(one_error(&i, s, fmi3Error), || {
                format!("{id} enter init ({td}, {tol}, {start}, {sd}, {stop}): {s}")
            });
        }
        for (t, h) in [
            (f64::NAN, 1e-3),
            (0.0, f64::NAN),
            (0.0, 0.0),
            (0.0, -1e-3),
            (1.0, 1e-3),
            (0.0, f64::INFINITY),
            (0.0, -0.0),
        ] {
            let i = in_phase3(&f, StepComplete).unwrap();
            let s = unsafe { step3(a, i.c, t, h) };
            check(one_error(&i, s, fmi3Error), || {
                format!("{id} fmi3DoStep({t}, {h}): {s} {:?}", i.errors())
            });
        }
    }
}

pub fn stale_handles_are_refused() {
    for id in ALL.iter().copied() {
        let f = Fmu3::load(id);
        let d = donor3(&f);
        unsafe {
            for _ in 0..20 {
                let log = Messages::default();
                let old = f.instantiate(&log);
                (f.api.fmi3FreeInstance)(old);
                let new = f.instantiate(&log); // likely reuses the slot
                log.borrow_mut().clear();
                for func in funcs3() {
                    let s = call3(&f, old, &d, &func);
                    check(s == fmi3Error && log.borrow().is_empty(), || {
                        format!("{id} {func} on a freed instance: {s}")
                    });
                }
                (f.api.fmi3FreeInstance)(old); // double free: a no-op
                check(step3(&f.api, new, 0.0, 1e-3) == fmi3Error, || {
                    format!("{id} the new instance is its own")
                });
                (f.api.fmi3FreeInstance)(new);
            }
            // A state freed, or freed with its instance, is refused.
            let i = in_phase3(&f, StepComplete).unwrap();
            let mut s = null_mut();
            assert_eq!((f.api.fmi3GetFMUState)(i.c, &mut s), fmi3OK);
            let stale = s;
            assert_eq!((f.api.fmi3FreeFMUState)(i.c, &mut s), fmi3OK);
            i.clear();
            let r = (f.api.fmi3SetFMUState)(i.c, stale);
            check(one_error(&i, r, fmi3Error), || {
                format!("{id} a freed FMU state: {r}")
            });
            let other = in_phase3(&f, StepComplete).unwrap();
            let mut s2 = null_mut();
            assert_eq!((f.api.fmi3GetFMUState)(other.c, &mut s2), fmi3OK);
            drop(other);
            let j = in_phase3(&f, StepComplete).unwrap();
            let r = (f.api.fmi3SetFMUState)(j.c, s2);
            check(one_error(&j, r, fmi3Error), || {
                format!("{id} a state freed with its instance: {r}")
            });
        }
        fmi2_handles_are_not_fmi3_handles(id, &f);
    }
}

/// The two fronts keep their own handle tables: an fmi2 instance or state is refused by the
/// fmi3 functions of the same library.
fn fmi2_handles_are_not_fmi3_handles(id: &str, f3: &Fmu3) {
    let f2 = Fmu::load(id);
    let i2 = in_phase(&f2, StepComplete).unwrap();
    let s = unsafe { step3(&f3.api, i2.c, 0.0, 1e-3) };
    check(s == fmi3Error, || {
        format!("{id} an fmi2 instance in fmi3DoStep: {s}")
    });
}

pub fn state_bytes_from_both_versions() {
    for id in ALL.iter().copied() {
        let f = Fmu3::load(id);
        let d = donor3(&f);
        let good = d.bytes.clone();
        let refused = |bytes: &[u8]| {
            let i = in_phase3(&f, StepComplete).unwrap();
            let mut out = null_mut();
            let s = unsafe {
                (f.api.fmi3DeserializeFMUState)(i.c, bytes.as_ptr(), bytes.len(), &mut out)
            };
            s == fmi3Error && out.is_null() && i.errors().len() == 1
        };
        for cut in 0..good.len() {
            check(refused(&good[..cut]), || {
                format!("{id}: truncated to {cut}")
            });
        }
        // Seeded flips: a bit of each byte in turn.
        for k in 0..good.len() {
            let mut b = good.clone();
            b[k] ^= 1 << (k % 8);
            let accepted_equal = !refused(&b);
            // A flip inside a value may give another valid state; the checksum refuses it.
            check(!accepted_equal, || {
                format!("{id}: byte {k} flipped was accepted")
            });
        }
        for other in ALL.iter().filter(|o| **o != id) {
            let o = Fmu3::load(other);
            let bytes = donor3(&o).bytes.clone();
            check(refused(&bytes), || {
                format!("{id} accepted a state of {other}")
            });
        }
        // The format is shared: an FMI 2.0 state of the same model restores in FMI 3.0 and
        // the next step gives the same outputs as the FMI 2.0 instance.
        let f2 = Fmu::load(id);
        let d2 = crate::standard::donor(&f2);
        let i = in_phase3(&f, StepComplete).unwrap();
        let mut s = null_mut();
        let r = unsafe {
            (f.api.fmi3DeserializeFMUState)(i.c, d2.bytes.as_ptr(), d2.bytes.len(), &mut s)
        };
        let r2 = unsafe { (f.api.fmi3SetFMUState)(i.c, s) };
        check(r == fmi3OK && r2 == fmi3OK, || {
            format!("{id} an fmi2 state in fmi3: {r} {r2}")
        });
        // Every Float64 but time at once (FMI 3.0), every Real (FMI 2.0): the same values
        // in the same order, since each array is its FMI 2.0 elements.
        let iface = interface::by_identifier(id).unwrap();
        let time = iface.variables.last().unwrap();
        let floats: Vec<u32> = iface
            .variables
            .iter()
            .filter(|v| v.ty == VarType::Real && v.vr != time.vr)
            .map(|v| v.vr)
            .collect();
        let reals: Vec<u32> = info(id)
            .variables
            .iter()
            .filter(|v| v.ty == VarType::Real)
            .map(|v| v.vr as u32)
            .collect();
        let (mut t, mut y2, mut y3) = (0.0, vec![0.0; reals.len()], vec![1.0; reals.len()]);
        let ok = unsafe {
            let a2 = &f2.api;
            (f.api.fmi3GetFloat64)(i.c, &time.vr, 1, &mut t, 1) == fmi3OK
                && (a2.fmi2DoStep)(d2.inst.c, t, 1e-3, 0) == 0
                && (a2.fmi2GetReal)(d2.inst.c, reals.as_ptr(), reals.len(), y2.as_mut_ptr()) == 0
                && step3(&f.api, i.c, t, 1e-3) == fmi3OK
                && (f.api.fmi3GetFloat64)(
                    i.c,
                    floats.as_ptr(),
                    floats.len(),
                    y3.as_mut_ptr(),
                    y3.len(),
                ) == fmi3OK
        };
        let same = y2.iter().zip(&y3).all(|(a, b)| a.to_bits() == b.to_bits());
        check(ok && same, || {
            format!(
                "{id}: the step after an fmi2 state differs in fmi3: {:?}",
                i.errors()
            )
        });
    }
}
