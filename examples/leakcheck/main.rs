//! Memory check driver, meant to run under valgrind (scripts/leakcheck.sh): for every
//! packaged FMU, dlopened like an importer does, 10,000 instantiate/free cycles and every
//! FMU-state function, including the error paths that log, and calls through freed
//! instance and state handles; then the same through FMI 3.0 (`fmi3.rs`) on the FMI 3.0
//! FMUs, with the functions of what they do not provide and refused instantiations, and
//! the plant's Model Exchange through both versions (`model_exchange.rs`, `model_exchange3.rs`).
//!
//!     cargo build --release --example leakcheck && valgrind ... target/release/examples/leakcheck

#[path = "../../tests/common/dl.rs"]
mod dl;
#[path = "../../tests/common/dl3.rs"]
mod dl3;
mod fmi3;
mod model_exchange;
mod model_exchange3;

use smc_fmu::fmi::fmi2::*;
use std::ffi::{c_char, c_void};
use std::ptr::null_mut;
use std::sync::atomic::{AtomicUsize, Ordering};

static MESSAGES: AtomicUsize = AtomicUsize::new(0);

unsafe extern "C" fn count(
    _: *mut c_void,
    _: fmi2String,
    _: fmi2Status,
    _: fmi2String,
    _: fmi2String,
) {
    MESSAGES.fetch_add(1, Ordering::Relaxed);
}

unsafe fn initialize(a: &dl::Api, c: fmi2Component) {
    assert_eq!((a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    assert_eq!((a.fmi2EnterInitializationMode)(c), fmi2OK);
    assert_eq!((a.fmi2ExitInitializationMode)(c), fmi2OK);
}

/// Calls through freed instance and state handles, with their slots reused, and double
/// frees: each must be refused without reading freed memory (memcheck would say so).
unsafe fn stale_handles(a: &dl::Api, f: &dl::Fmu, cb: &fmi2CallbackFunctions) {
    for _ in 0..100 {
        let old = f.instantiate(cb);
        (a.fmi2FreeInstance)(old);
        let new = f.instantiate(cb); // likely the slot (and memory) `old` had
        initialize(a, new);
        assert_eq!((a.fmi2DoStep)(old, 0.0, 1e-3, 0), fmi2Error);
        assert_eq!((a.fmi2SetupExperiment)(old, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        let mut x = 0.0;
        assert_eq!((a.fmi2GetReal)(old, [0u32].as_ptr(), 1, &mut x), fmi2Error);
        (a.fmi2FreeInstance)(old); // double free: a no-op
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!((a.fmi2GetFMUstate)(new, &mut s), fmi2OK);
        let mut copy = s;
        assert_eq!((a.fmi2FreeFMUstate)(new, &mut s), fmi2OK);
        let mut again: fmi2FMUstate = null_mut();
        assert_eq!((a.fmi2GetFMUstate)(new, &mut again), fmi2OK); // reuses the slot
        assert_eq!((a.fmi2SetFMUstate)(new, copy), fmi2Error);
        assert_eq!((a.fmi2Reset)(new), fmi2OK);
        assert_eq!((a.fmi2FreeFMUstate)(new, &mut copy), fmi2Error);
        let mut n = 0;
        assert_eq!((a.fmi2SerializedFMUstateSize)(new, copy, &mut n), fmi2Error);
        assert_eq!((a.fmi2SetFMUstate)(new, again), fmi2OK);
        // `again` is freed with its instance.
        (a.fmi2FreeInstance)(new);
        assert_eq!((a.fmi2SetFMUstate)(new, again), fmi2Error);
    }
}

fn main() {
    let cycles: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(10_000);
    let cb = dl::callbacks_with(count, null_mut());
    for id in dl::ALL.iter().copied() {
        let f = dl::Fmu::load(id);
        let a = &f.api;
        unsafe {
            // Instantiate / free, with some work in between every tenth time.
            for k in 0..cycles {
                let c = f.instantiate(&cb);
                assert!(!c.is_null());
                if k % 10 == 0 {
                    initialize(a, c);
                    (a.fmi2DoStep)(c, 0.0, 1e-3, 0);
                    let mut x = [0.0; 3];
                    (a.fmi2GetReal)(c, [0u32, 1, 2].as_ptr(), 3, x.as_mut_ptr());
                    (a.fmi2GetReal)(c, [9999u32].as_ptr(), 1, x.as_mut_ptr()); // an error, logged
                    (a.fmi2Reset)(c);
                }
                (a.fmi2FreeInstance)(c);
            }
            stale_handles(a, &f, &cb);
            // Every state function, on good and bad input.
            let c = f.instantiate(&cb);
            initialize(a, c);
            for k in 0..200 {
                let mut s: fmi2FMUstate = null_mut();
                assert_eq!((a.fmi2GetFMUstate)(c, &mut s), fmi2OK);
                assert_eq!((a.fmi2GetFMUstate)(c, &mut s), fmi2OK); // overwrite in place
                (a.fmi2DoStep)(c, k as f64 * 1e-3, 1e-3, 0);
                let mut size = 0;
                assert_eq!((a.fmi2SerializedFMUstateSize)(c, s, &mut size), fmi2OK);
                let mut buf = vec![0u8; size];
                assert_eq!(
                    (a.fmi2SerializeFMUstate)(c, s, buf.as_mut_ptr() as *mut c_char, size),
                    fmi2OK
                );
                let mut t: fmi2FMUstate = null_mut();
                assert_eq!(
                    (a.fmi2DeSerializeFMUstate)(c, buf.as_ptr() as *const c_char, size, &mut t),
                    fmi2OK
                );
                assert_eq!(
                    (a.fmi2DeSerializeFMUstate)(c, buf.as_ptr() as *const c_char, size, &mut t),
                    fmi2OK
                );
                assert_eq!((a.fmi2SetFMUstate)(c, t), fmi2OK);
                buf[size / 2] ^= 0x10;
                let mut bad: fmi2FMUstate = null_mut();
                assert_eq!(
                    (a.fmi2DeSerializeFMUstate)(c, buf.as_ptr() as *const c_char, size, &mut bad),
                    fmi2Error
                );
                assert!(bad.is_null());
                assert_eq!((a.fmi2Reset)(c), fmi2OK); // out of the Error state
                assert_eq!((a.fmi2SetFMUstate)(c, s), fmi2OK); // and back to StepComplete
                assert_eq!((a.fmi2FreeFMUstate)(c, &mut s), fmi2OK);
                assert_eq!((a.fmi2FreeFMUstate)(c, &mut t), fmi2OK);
            }
            (a.fmi2FreeInstance)(c);
        }
        println!("{id}: {cycles} instantiate/free cycles and 200 rounds of state functions");
    }
    model_exchange::check(cycles);
    model_exchange3::check(cycles);
    for id in dl::ALL.iter().copied() {
        fmi3::check(id, cycles);
    }
    println!("{} messages logged", MESSAGES.load(Ordering::Relaxed));
}
