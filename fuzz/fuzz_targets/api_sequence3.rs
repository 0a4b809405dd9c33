//! Arbitrary sequences of the exported fmi3 functions, on two instances of one model and a
//! few FMU states, with arbitrary value references, nValues, values, times and step sizes
//! (and freed handles), through Co-Simulation or, for the plant, Model Exchange (the first
//! byte's high bit) with the ME functions too. Every call returns a valid status in
//! bounded time, no Float64 is non-finite with fmi3OK, every error is logged, every state
//! that serializes reads back, and nothing leaks.
#![no_main]

#[path = "harness.rs"]
mod harness;

use harness::{model, Input};
use libfuzzer_sys::fuzz_target;
use smc_fmu::fmi::fmi3::interface::{self, Interface};
use smc_fmu::fmi::fmi3::*;
use smc_fmu::model::VarType;
use std::ffi::c_void;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicUsize, Ordering};

static MESSAGES: AtomicUsize = AtomicUsize::new(0);

/// Counts the messages that report a problem (loggingOn also turns on the per-call trace,
/// whose OK messages say nothing about an error).
unsafe extern "C" fn count(_: *mut c_void, status: fmi3Status, _: fmi3String, _: fmi3String) {
    if status != fmi3OK {
        MESSAGES.fetch_add(1, Ordering::Relaxed);
    }
}

fn instantiate(iface: &Interface, token: &std::ffi::CStr, me: bool) -> fmi3Instance {
    let c = unsafe {
        if me {
            fmi3InstantiateModelExchange(
                c"fuzz".as_ptr(),
                token.as_ptr(),
                null(),
                0,
                1, // loggingOn: FMI 3.0 logs nothing, errors included, without it
                null_mut(),
                Some(count),
            )
        } else {
            fmi3InstantiateCoSimulation(
            c"fuzz".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            1, // loggingOn
            0,
            0,
            null(),
            0,
                null_mut(),
                Some(count),
                None,
            )
        }
    };
    assert!(!c.is_null(), "{} refused its own token", iface.identifier);
    c
}

fn status(s: fmi3Status) -> fmi3Status {
    assert!((0..=4).contains(&s), "status {s} is not an fmi3Status");
    s
}

struct Run<'a> {
    iface: &'static Interface,
    /// Model Exchange instances (the plant), else Co-Simulation ones.
    me: bool,
    token: std::ffi::CString,
    input: Input<'a>,
    instances: [fmi3Instance; 2],
    freed: Vec<fmi3Instance>,
    states: [fmi3FMUState; 3],
    quiet: bool,
    steps_left: u32,
    /// Each instance's time as the fuzzer last set it (start time, lastSuccessfulTime).
    times: [f64; 2],
    current: usize,
}

impl Run<'_> {
    fn call(
        &mut self,
        c: fmi3Instance,
        live: bool,
        f: impl FnOnce(fmi3Instance) -> fmi3Status,
    ) -> fmi3Status {
        let before = MESSAGES.load(Ordering::Relaxed);
        let s = status(f(c));
        if live && !self.quiet && s >= fmi3Error {
            assert!(
                MESSAGES.load(Ordering::Relaxed) > before,
                "status {s} without a logged message"
            );
        }
        s
    }

    /// Value references (mostly of variables of `ty`) and nValues (mostly their total).
    fn vrs(&mut self, ty: VarType) -> (Vec<u32>, usize) {
        let vars: Vec<_> = self
            .iface
            .variables
            .iter()
            .filter(|v| v.ty == ty || self.input.byte() < 20)
            .collect();
        let n = self.input.byte() % 5;
        let mut out = Vec::new();
        let mut total = 0;
        for _ in 0..n {
            if self.input.byte() < 230 && !vars.is_empty() {
                let v = vars[self.input.byte() as usize % vars.len()];
                out.push(v.vr);
                total += v.len;
            } else {
                out.push(u32::from_le_bytes(self.input.bytes()));
                total += 1;
            }
        }
        let n_values = if self.input.byte() < 220 {
            total
        } else {
            self.input.byte() as usize % 12
        };
        (out, n_values)
    }

    fn step(&mut self, c: fmi3Instance, live: bool) {
        self.steps_left -= 1;
        let from_fmu = self.input.byte() < 200;
        let h = self.input.real();
        let t = if from_fmu && live {
            self.times[self.current]
        } else {
            self.input.real()
        };
        let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let s = self.call(c, live, |c| unsafe {
            fmi3DoStep(c, t, h, 0, &mut e, &mut term, &mut early, &mut last)
        });
        if live {
            assert!(
                e <= 1 && term <= 1 && early <= 1,
                "out flags that are not C bools"
            );
            if s == fmi3OK {
                assert!(
                    last.is_finite() && term == 0,
                    "fmi3DoStep OK with lastSuccessfulTime {last}, terminate {term}"
                );
            }
            if s <= fmi3Discard {
                self.times[self.current] = last;
            }
        }
    }

    fn round_trip(&mut self, c: fmi3Instance, s: fmi3FMUState) {
        unsafe {
            let mut n = 0;
            if status(fmi3SerializedFMUStateSize(c, s, &mut n)) != fmi3OK {
                return;
            }
            let mut buf = vec![0u8; n];
            assert_eq!(
                status(fmi3SerializeFMUState(c, s, buf.as_mut_ptr(), n)),
                fmi3OK
            );
            let mut back = null_mut();
            assert_eq!(
                status(fmi3DeserializeFMUState(c, buf.as_ptr(), n, &mut back)),
                fmi3OK
            );
            status(fmi3FreeFMUState(c, &mut back));
        }
    }

    fn values(&mut self, c: fmi3Instance, live: bool, op: u8) {
        match op {
            6 => {
                let (vrs, n) = self.vrs(VarType::Real);
                let mut out = vec![0.0; n];
                let s = self.call(c, live, |c| unsafe {
                    fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n)
                });
                if s == fmi3OK {
                    assert!(
                        out.iter().all(|x| x.is_finite()),
                        "fmi3GetFloat64 OK with {out:?}"
                    );
                }
            }
            7 => {
                let (vrs, n) = self.vrs(VarType::Real);
                let values: Vec<f64> = (0..n).map(|_| self.input.real()).collect();
                self.call(c, live, |c| unsafe {
                    fmi3SetFloat64(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n)
                });
            }
            8 => {
                let (vrs, n) = self.vrs(VarType::Integer);
                let mut out = vec![0; n];
                self.call(c, live, |c| unsafe {
                    fmi3GetInt32(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n)
                });
            }
            9 => {
                let (vrs, n) = self.vrs(VarType::Integer);
                let values: Vec<i32> = (0..n)
                    .map(|_| i32::from_le_bytes(self.input.bytes()) % 4)
                    .collect();
                self.call(c, live, |c| unsafe {
                    fmi3SetInt32(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n)
                });
            }
            10 => {
                let (vrs, n) = self.vrs(VarType::Boolean);
                let values: Vec<u8> = (0..n).map(|_| self.input.byte() % 3).collect();
                self.call(c, live, |c| unsafe {
                    fmi3SetBoolean(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), n)
                });
            }
            11 => {
                let (vrs, n) = self.vrs(VarType::Boolean);
                let mut out = vec![7u8; n];
                if self.call(c, live, |c| unsafe {
                    fmi3GetBoolean(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n)
                }) == fmi3OK
                {
                    assert!(
                        out.iter().all(|b| *b <= 1),
                        "fmi3GetBoolean gave a byte that is not a C bool"
                    );
                }
            }
            _ => {
                let (vrs, n) = self.vrs(VarType::String);
                let mut buf = vec![0u64; n.max(1)];
                let p = buf.as_mut_ptr();
                self.call(c, live, |c| unsafe {
                    fmi3GetFloat32(c, vrs.as_ptr(), vrs.len(), p as *mut f32, n)
                });
                self.call(c, live, |c| unsafe {
                    fmi3SetInt64(c, vrs.as_ptr(), vrs.len(), p as *const i64, n)
                });
                self.call(c, live, |c| unsafe {
                    fmi3GetString(c, vrs.as_ptr(), vrs.len(), p as *mut fmi3String, n)
                });
                self.call(c, live, |c| unsafe {
                    fmi3GetUInt8(c, vrs.as_ptr(), vrs.len(), p as *mut u8, n)
                });
            }
        }
    }

    fn states(&mut self, c: fmi3Instance, live: bool, op: u8) {
        let k = self.input.byte() as usize % 3;
        match op {
            14 => {
                let mut s = self.states[k];
                if self.call(c, live, |c| unsafe { fmi3GetFMUState(c, &mut s) }) == fmi3OK {
                    self.states[k] = s;
                }
            }
            15 => {
                let s = self.states[k];
                self.call(c, live, |c| unsafe { fmi3SetFMUState(c, s) });
            }
            16 => {
                let mut s = self.states[k];
                if self.call(c, live, |c| unsafe { fmi3FreeFMUState(c, &mut s) }) == fmi3OK {
                    self.states[k] = s;
                }
            }
            17 => {
                let s = self.states[k];
                if live && !s.is_null() {
                    self.round_trip(c, s);
                }
            }
            _ => {
                let n = self.input.byte() as usize * 4;
                let bytes: Vec<u8> = (0..n).map(|_| self.input.byte()).collect();
                let mut s = null_mut();
                if self.call(c, live, |c| unsafe {
                    fmi3DeserializeFMUState(c, bytes.as_ptr(), n, &mut s)
                }) == fmi3OK
                {
                    self.call(c, live, |c| unsafe { fmi3FreeFMUState(c, &mut s) });
                }
            }
        }
    }

    fn others(&mut self, c: fmi3Instance, live: bool, op: u8) {
        let i = &mut self.input;
        match op {
            19 => {
                let vr = if i.byte() < 230 {
                    let v = self.iface.variables;
                    v[i.byte() as usize % v.len()].vr
                } else {
                    u32::from_le_bytes(i.bytes())
                };
                let mut n = 0usize;
                let asked = (i.byte() % 8) as usize;
                self.call(c, live, |c| unsafe {
                    fmi3GetNumberOfVariableDependencies(c, vr, &mut n)
                });
                let (mut a, mut b, mut d, mut k) = (
                    vec![0; asked],
                    vec![0; asked],
                    vec![0; asked],
                    vec![0; asked],
                );
                self.call(c, live, |c| unsafe {
                    fmi3GetVariableDependencies(
                        c,
                        vr,
                        a.as_mut_ptr(),
                        b.as_mut_ptr(),
                        d.as_mut_ptr(),
                        k.as_mut_ptr(),
                        asked,
                    )
                });
            }
            20 => {
                let on = i.flag();
                let names = ["logEvents", "logCalls", "logStatusError", "nope"];
                let pick: Vec<&std::ffi::CStr> = (0..i.byte() % 3)
                    .map(|_| match names[i.byte() as usize % 4] {
                        "logEvents" => c"logEvents",
                        "logCalls" => c"logCalls",
                        "logStatusError" => c"logStatusError",
                        _ => c"nope",
                    })
                    .collect();
                let ptrs: Vec<fmi3String> = pick.iter().map(|s| s.as_ptr()).collect();
                self.call(c, live, |c| unsafe {
                    fmi3SetDebugLogging(c, on as u8, ptrs.len(), ptrs.as_ptr())
                });
                self.quiet |= !on;
            }
            _ => {
                let mut x = 0.0;
                let mut b = 0u8;
                self.call(c, live, |c| unsafe { fmi3EnterEventMode(c) });
                self.call(c, live, |c| unsafe { fmi3EnterStepMode(c) });
                self.call(c, live, |c| unsafe {
                    fmi3GetOutputDerivatives(c, null(), 0, null(), null_mut(), 0)
                });
                self.call(c, live, |c| unsafe { fmi3SetTime(c, x) });
                self.call(c, live, |c| unsafe {
                    fmi3CompletedIntegratorStep(c, 1, &mut b, &mut b)
                });
                self.call(c, live, |c| unsafe {
                    fmi3GetShiftDecimal(c, null(), 0, &mut x)
                });
            }
        }
    }

    fn op(&mut self) {
        let which = self.input.byte() as usize % 2;
        let mut c = self.instances[which];
        let mut live = !c.is_null();
        if !live {
            if self.input.flag() || self.freed.is_empty() {
                self.instances[which] = instantiate(self.iface, &self.token, self.me);
                return;
            }
            c = self.freed[self.input.byte() as usize % self.freed.len()];
        }
        if self.input.byte() < 8 {
            c = self.freed.last().copied().unwrap_or(null_mut());
            live = false;
        }
        self.current = which;
        let op = self.input.byte() % 23;
        let i = &mut self.input;
        match op {
            0 => {
                unsafe { fmi3FreeInstance(c) };
                if live {
                    self.instances[which] = null_mut();
                    self.freed.push(c);
                    self.states = [null_mut(); 3];
                }
            }
            1 | 2 => {
                let args = if op == 1 {
                    (i.flag() as u8, i.real(), i.real(), i.flag() as u8, i.real())
                } else {
                    (0, 0.0, 0.0, 0, 0.0)
                };
                let s = self.call(c, live, |c| unsafe {
                    fmi3EnterInitializationMode(c, args.0, args.1, args.2, args.3, args.4)
                });
                if s == fmi3OK && live {
                    self.times[which] = args.2;
                }
            }
            3 => drop(self.call(c, live, |c| unsafe { fmi3ExitInitializationMode(c) })),
            4 => drop(self.call(c, live, |c| unsafe { fmi3Terminate(c) })),
            5 => drop(self.call(c, live, |c| unsafe { fmi3Reset(c) })),
            6..=12 => self.values(c, live, op),
            13 if self.steps_left > 0 => self.step(c, live),
            14..=18 => self.states(c, live, op),
            19..=21 => self.others(c, live, op),
            22 => self.model_exchange(c, live),
            _ => {}
        }
    }

    /// One Model Exchange call with arbitrary arguments (array sizes too).
    fn model_exchange(&mut self, c: fmi3Instance, live: bool) {
        let i = &mut self.input;
        let mut x: Vec<f64> = (0..i.byte() % 8).map(|_| i.real()).collect();
        let (n, t, which) = (x.len(), i.real(), i.byte() % 12);
        let p = x.as_mut_ptr();
        let (mut f, mut next, mut count) = ([7u8; 5], 0.0, 0usize);
        let [a, b, c2, d, e] = f.each_mut().map(|v| v as *mut u8);
        let s = match which {
            0 => self.call(c, live, |c| unsafe { fmi3SetTime(c, t) }),
            1 => self.call(c, live, |c| unsafe { fmi3SetContinuousStates(c, p, n) }),
            2 => self.call(c, live, |c| unsafe { fmi3GetContinuousStateDerivatives(c, p, n) }),
            3 => self.call(c, live, |c| unsafe { fmi3GetEventIndicators(c, p, n) }),
            4 => self.call(c, live, |c| unsafe { fmi3GetContinuousStates(c, p, n) }),
            5 => self.call(c, live, |c| unsafe { fmi3GetNominalsOfContinuousStates(c, p, n) }),
            6 => self.call(c, live, |c| unsafe { fmi3EnterEventMode(c) }),
            7 => self.call(c, live, |c| unsafe { fmi3UpdateDiscreteStates(c, a, b, c2, d, e, &mut next) }),
            8 => self.call(c, live, |c| unsafe { fmi3EnterContinuousTimeMode(c) }),
            9 => self.call(c, live, |c| unsafe { fmi3GetNumberOfContinuousStates(c, &mut count) }),
            10 => self.call(c, live, |c| unsafe { fmi3GetNumberOfEventIndicators(c, &mut count) }),
            _ => self.call(c, live, |c| unsafe { fmi3CompletedIntegratorStep(c, 1, a, b) }),
        };
        if s == fmi3OK && (2..=5).contains(&which) {
            assert!(x.iter().all(|v| v.is_finite()), "ME call {which} OK with {x:?}");
        }
        if s <= fmi3Warning && which == 7 {
            assert!(f.iter().all(|v| *v <= 1), "fmi3UpdateDiscreteStates flags {f:?}");
            assert!(f[4] == 0 || next.is_finite(), "next event time {next}");
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let info = model(k);
    let iface = interface::by_identifier(info.identifier).unwrap();
    let token = std::ffi::CString::new(info.guid).unwrap();
    // The high bit asks for Model Exchange where the model has it (the plant).
    let me = k & 0x80 != 0 && info.model_exchange;
    let first = instantiate(iface, &token, me);
    let mut run = Run {
        iface,
        me,
        token,
        input: Input(rest),
        instances: [first, null_mut()],
        freed: Vec::new(),
        states: [null_mut(); 3],
        quiet: false,
        steps_left: 2,
        times: [0.0; 2],
        current: 0,
    };
    let mut ops = 0;
    while !run.input.0.is_empty() && ops < 64 {
        run.op();
        ops += 1;
    }
    for c in run.instances {
        unsafe { fmi3FreeInstance(c) };
    }
});
