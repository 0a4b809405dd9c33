//! The FMI 3.0 half of the memory check: instantiate/free cycles with work and errors in
//! between, every FMU-state function on good and corrupted bytes, freed handles, the
//! refusing functions and refused instantiations, through the packaged FMI 3.0 library.

use crate::dl3::{Fmu3, Messages};
use smc_fmu::fmi::fmi3::*;
use std::ptr::{null, null_mut};

unsafe fn step(a: &crate::dl3::Api3, c: fmi3Instance, t: f64) -> fmi3Status {
    let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    (a.fmi3DoStep)(c, t, 1e-3, 0, &mut e, &mut term, &mut early, &mut last)
}

unsafe fn start(a: &crate::dl3::Api3, c: fmi3Instance) {
    assert_eq!(
        (a.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0),
        fmi3OK
    );
    assert_eq!((a.fmi3ExitInitializationMode)(c), fmi3OK);
}

unsafe fn states(f: &Fmu3, log: &Messages) {
    let a = &f.api;
    let c = f.instantiate(log);
    start(a, c);
    for k in 0..200 {
        let mut s: fmi3FMUState = null_mut();
        assert_eq!((a.fmi3GetFMUState)(c, &mut s), fmi3OK);
        assert_eq!((a.fmi3GetFMUState)(c, &mut s), fmi3OK); // overwrite in place
        step(a, c, k as f64 * 1e-3); // from the restored time: an error after round 0, logged
        let mut size = 0;
        assert_eq!((a.fmi3SerializedFMUStateSize)(c, s, &mut size), fmi3OK);
        let mut buf = vec![0u8; size];
        assert_eq!(
            (a.fmi3SerializeFMUState)(c, s, buf.as_mut_ptr(), size),
            fmi3OK
        );
        let mut t: fmi3FMUState = null_mut();
        assert_eq!(
            (a.fmi3DeserializeFMUState)(c, buf.as_ptr(), size, &mut t),
            fmi3OK
        );
        assert_eq!(
            (a.fmi3DeserializeFMUState)(c, buf.as_ptr(), size, &mut t),
            fmi3OK
        );
        assert_eq!((a.fmi3SetFMUState)(c, t), fmi3OK);
        buf[size / 2] ^= 0x10;
        let mut bad: fmi3FMUState = null_mut();
        assert_eq!(
            (a.fmi3DeserializeFMUState)(c, buf.as_ptr(), size, &mut bad),
            fmi3Error
        );
        assert!(bad.is_null());
        assert_eq!((a.fmi3Reset)(c), fmi3OK);
        assert_eq!((a.fmi3SetFMUState)(c, s), fmi3OK);
        assert_eq!((a.fmi3FreeFMUState)(c, &mut s), fmi3OK);
        assert_eq!((a.fmi3FreeFMUState)(c, &mut t), fmi3OK);
        // A state left to be freed with its instance.
        let mut kept: fmi3FMUState = null_mut();
        assert_eq!((a.fmi3GetFMUState)(c, &mut kept), fmi3OK);
    }
    (a.fmi3FreeInstance)(c);
}

unsafe fn stale_and_refused(f: &Fmu3, log: &Messages) {
    let a = &f.api;
    for _ in 0..100 {
        let old = f.instantiate(log);
        (a.fmi3FreeInstance)(old);
        let new = f.instantiate(log);
        start(a, new);
        assert_eq!(step(a, old, 0.0), fmi3Error);
        let mut x = 0.0;
        assert_eq!(
            (a.fmi3GetFloat64)(old, [0u32].as_ptr(), 1, &mut x, 1),
            fmi3Error
        );
        (a.fmi3FreeInstance)(old); // double free: a no-op
        assert_eq!((a.fmi3EnterEventMode)(new), fmi3Error); // not provided: logged
        assert_eq!((a.fmi3Reset)(new), fmi3OK);
        (a.fmi3FreeInstance)(new);
        let me = (a.fmi3InstantiateModelExchange)(
            c"x".as_ptr(),
            f.token.as_ptr(),
            null(),
            0,
            0,
            null_mut(),
            None,
        );
        // Only the plant has Model Exchange (model_exchange3.rs exercises it).
        assert_eq!(me.is_null(), f.id != "SphericalMotor");
        (a.fmi3FreeInstance)(me);
        let bad = (a.fmi3InstantiateCoSimulation)(
            c"x".as_ptr(),
            c"{0}".as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            None,
            None,
        );
        assert!(bad.is_null());
    }
}

pub fn check(id: &str, cycles: usize) {
    let f = Fmu3::load(id);
    let a = &f.api;
    let log = Messages::default();
    unsafe {
        for k in 0..cycles {
            let c = f.instantiate(&log);
            assert!(!c.is_null());
            if k % 10 == 0 {
                start(a, c);
                step(a, c, 0.0);
                let mut x = [0.0; 3];
                (a.fmi3GetFloat64)(c, [0u32].as_ptr(), 1, x.as_mut_ptr(), 3);
                (a.fmi3GetFloat64)(c, [9999u32].as_ptr(), 1, x.as_mut_ptr(), 1); // an error, logged
                (a.fmi3Reset)(c);
            }
            (a.fmi3FreeInstance)(c);
            log.borrow_mut().clear();
        }
        stale_and_refused(&f, &log);
        states(&f, &log);
    }
    println!("{id} (FMI 3.0): {cycles} instantiate/free cycles and 200 rounds of state functions");
}
