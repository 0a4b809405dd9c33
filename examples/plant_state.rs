//! The packaged plant's state after 8 s at 1 ms through the C ABI, spinning, with the
//! disturbance on and a scripted torque: q and dq printed to the last digit, so that two
//! builds of the library can be compared (cargo bench does: SMC_FMU_LIBRARY swaps it).
//!     target/release/examples/plant_state [free|driven] [change of dq0[1], for the
//!     run's sensitivity to its initial state]; SMC_FMU_GUID: the GUID that library knows

#[path = "../tests/common/dl.rs"]
mod dl;

use smc_fmu::fmi::fmi2::*;
use smc_fmu::tables::spherical_motor as v;

fn main() {
    let f = match std::env::var_os("SMC_FMU_LIBRARY") {
        Some(lib) => dl::Fmu::load_replaced("SphericalMotor", std::path::Path::new(&lib)),
        None => dl::Fmu::load("SphericalMotor"),
    };
    // An earlier build knows its own release's GUID (cargo bench passes it).
    let f = match std::env::var("SMC_FMU_GUID") {
        Ok(guid) => f.with_guid(&guid),
        Err(_) => f,
    };
    let cb = dl::callbacks_with(dl::quiet, std::ptr::null_mut());
    let a = &f.api;
    let vr = |i: usize| i as fmi2ValueReference;
    let set = |c, i: usize, x: f64| unsafe {
        assert_eq!((a.fmi2SetReal)(c, &vr(i), 1, &x), fmi2OK);
    };
    unsafe {
        let c = f.instantiate(&cb);
        assert_eq!((a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!((a.fmi2EnterInitializationMode)(c), fmi2OK);
        let nudge: f64 = std::env::args().nth(2).map_or(0.0, |s| s.parse().unwrap());
        for (i, x) in v::DQ0.into_iter().zip([1.5 + nudge, -0.7, 2.2]) {
            set(c, i, x);
        }
        let free = std::env::args().nth(1).as_deref() == Some("free");
        if !free {
            set(c, v::DISTURBANCE_STD, 0.3);
        }
        assert_eq!((a.fmi2ExitInitializationMode)(c), fmi2OK);
        for k in 0..8000 {
            let t = k as f64 * 1e-3;
            let tau = if free {
                [0.0; 3]
            } else {
                [0.02 * (3.0 * t).sin(), -0.015 * (2.0 * t).cos(), 0.01]
            };
            for (i, x) in v::TAU.into_iter().zip(tau) {
                set(c, i, x);
            }
            assert_eq!((a.fmi2DoStep)(c, t, 1e-3, 1), fmi2OK);
        }
        let out: Vec<u32> = v::Q.iter().chain(&v::DQ).map(|&i| vr(i)).collect();
        let mut x = [0.0; 6];
        assert_eq!((a.fmi2GetReal)(c, out.as_ptr(), 6, x.as_mut_ptr()), fmi2OK);
        for x in x {
            println!("{x:.17e}");
        }
        (a.fmi2FreeInstance)(c);
    }
}
