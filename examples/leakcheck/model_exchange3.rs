//! The FMI 3.0 Model Exchange part of the memory check: the plant instantiated with
//! fmi3InstantiateModelExchange, event updates and continuous-time evaluations with errors
//! in between, the Co-Simulation step refused on it, FMU states taken in Continuous-Time
//! Mode and serialized, and instantiate/free cycles.

use crate::dl3;
use smc_fmu::fmi::fmi3::*;
use std::ptr::null_mut;

/// Initialization, one event update, Continuous-Time Mode.
unsafe fn start(a: &dl3::Api3, c: fmi3Instance) {
    let (mut b, mut t) = (0u8, 0.0);
    let bp = &mut b as *mut u8;
    let r = (a.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0);
    assert_eq!(r, fmi3OK);
    assert_eq!((a.fmi3ExitInitializationMode)(c), fmi3OK);
    let r = (a.fmi3UpdateDiscreteStates)(c, bp, bp, bp, bp, bp, &mut t);
    assert_eq!(r, fmi3OK);
    assert_eq!((a.fmi3EnterContinuousTimeMode)(c), fmi3OK);
}

unsafe fn integrate(a: &dl3::Api3, c: fmi3Instance, steps: usize) {
    let (mut x, mut dx, mut z) = ([0.0; 6], [0.0; 6], [0.0; 1]);
    let (mut enter, mut stop) = (0u8, 0u8);
    assert_eq!((a.fmi3GetContinuousStates)(c, x.as_mut_ptr(), 6), fmi3OK);
    for k in 0..steps {
        let t = (k + 1) as f64 * 1e-4;
        assert_eq!(
            (a.fmi3GetContinuousStateDerivatives)(c, dx.as_mut_ptr(), 6),
            fmi3OK
        );
        x.iter_mut().zip(&dx).for_each(|(x, d)| *x += 1e-4 * d);
        assert_eq!((a.fmi3SetTime)(c, t), fmi3OK);
        assert_eq!((a.fmi3SetContinuousStates)(c, x.as_ptr(), 6), fmi3OK);
        assert_eq!((a.fmi3GetEventIndicators)(c, z.as_mut_ptr(), 1), fmi3OK);
        let r = (a.fmi3CompletedIntegratorStep)(c, 1, &mut enter, &mut stop);
        assert_eq!(r, fmi3OK);
        assert_eq!((a.fmi3EnterEventMode)(c), fmi3OK);
        let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let r = (a.fmi3DoStep)(c, t, 1e-3, 0, &mut e, &mut term, &mut early, &mut last);
        assert_eq!(r, fmi3Error); // a Co-Simulation function: logged
        (a.fmi3GetContinuousStateDerivatives)(c, dx.as_mut_ptr(), 5); // wrong size: logged
        assert_eq!((a.fmi3Reset)(c), fmi3OK);
        start(a, c);
    }
}

unsafe fn states(a: &dl3::Api3, c: fmi3Instance) {
    for _ in 0..100 {
        let mut s: fmi3FMUState = null_mut();
        assert_eq!((a.fmi3GetFMUState)(c, &mut s), fmi3OK);
        let mut size = 0;
        assert_eq!((a.fmi3SerializedFMUStateSize)(c, s, &mut size), fmi3OK);
        let mut buf = vec![0u8; size];
        let r = (a.fmi3SerializeFMUState)(c, s, buf.as_mut_ptr(), size);
        assert_eq!(r, fmi3OK);
        let mut t: fmi3FMUState = null_mut();
        assert_eq!(
            (a.fmi3DeserializeFMUState)(c, buf.as_ptr(), size, &mut t),
            fmi3OK
        );
        assert_eq!((a.fmi3SetFMUState)(c, t), fmi3OK);
        assert_eq!((a.fmi3FreeFMUState)(c, &mut s), fmi3OK);
        // `t` is left to be freed with the instance.
    }
}

pub fn check(cycles: usize) {
    let f = dl3::Fmu3::load("SphericalMotor");
    let a = &f.api;
    let log = dl3::Messages::default();
    unsafe {
        for k in 0..cycles {
            let c = f.instantiate_me(&log);
            assert!(!c.is_null());
            if k % 10 == 0 {
                start(a, c);
                if k % 100 == 0 {
                    integrate(a, c, 20);
                    states(a, c);
                }
            }
            (a.fmi3FreeInstance)(c);
            log.borrow_mut().clear();
        }
    }
    println!("SphericalMotor (FMI 3.0 Model Exchange): {cycles} instantiate/free cycles, event updates, continuous-time evaluations and state rounds");
}
