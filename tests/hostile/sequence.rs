//! Call sequence, NULL pointers and arrays, unknown value references and wrong types.

use crate::common::dl::{self, Fmu};
use crate::standard::*;
use crate::support::*;
use smc_fmu::fmi::fmi2::*;
use smc_fmu::model::{Causality, VarType};
use std::ffi::c_char;
use std::ptr::{null, null_mut};

pub fn every_function_in_every_state() {
    for id in dl::ALL.iter().copied() {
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
}

/// One call on an instance pointer.
pub type Call<'a> = Box<dyn Fn(fmi2Component) -> fmi2Status + 'a>;

pub fn null_instance_and_null_arrays() {
    for id in dl::ALL.iter().copied() {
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
                    Box::new(|c| {
                        let own = own_state(a, c, &d);
                        let r = (a.fmi2SerializedFMUstateSize)(c, own.0, null_mut());
                        free_own(a, c, own);
                        r
                    }),
                ),
                (
                    "SerializeFMUstate buffer",
                    Box::new(|c| {
                        let own = own_state(a, c, &d);
                        let r = (a.fmi2SerializeFMUstate)(c, own.0, null_mut(), d.bytes.len());
                        free_own(a, c, own);
                        r
                    }),
                ),
                (
                    "SerializeFMUstate short",
                    Box::new(|c| {
                        let own = own_state(a, c, &d);
                        let r =
                            (a.fmi2SerializeFMUstate)(c, own.0, [0 as c_char; 4].as_mut_ptr(), 4);
                        free_own(a, c, own);
                        r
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
                let foreign = e.iter().any(|m| m.contains("another instance"));
                check(s == fmi2Error && e.len() == 1 && !foreign, || {
                    format!("{id} NULL {what}: status {s}, messages {e:?}")
                });
            }
        }
    }
}

pub fn unknown_value_references_and_wrong_types() {
    for id in dl::ALL.iter().copied() {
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
}
