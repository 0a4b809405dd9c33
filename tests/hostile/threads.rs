//! Distinct instances used from eight threads at once.

use crate::common::dl::{self, Fmu};
use crate::support::*;
use smc_fmu::fmi::fmi2::*;

/// The plant for 0.5 s alone with the disturbance, and a closed loop per controller (the
/// Actuator and Sensor share the same C-ABI layer and hold no global state; they are not
/// in this workload). Returns all outputs at every step, as bits.
pub fn workload(fmus: &[Shared]) -> Vec<u64> {
    let mut out = Vec::new();
    let plant = &fmus[0].0;
    let pinfo = info("SphericalMotor");
    let pvr = |n: &str| pinfo.variables.iter().find(|v| v.name == n).unwrap().vr as u32;
    let p_out: Vec<u32> = ["q[1]", "q[2]", "q[3]", "dq[1]", "dq[2]", "dq[3]"]
        .iter()
        .map(|n| pvr(n))
        .collect();
    let p_in: Vec<u32> = ["tau[1]", "tau[2]", "tau[3]"]
        .iter()
        .map(|n| pvr(n))
        .collect();
    for ctrl in fmus[1..].iter().filter(|f| dl::is_controller(&f.0.id)) {
        let c = &ctrl.0;
        let cinfo = info(&c.id);
        let cvr = |n: &str| cinfo.variables.iter().find(|v| v.name == n).unwrap().vr as u32;
        let c_in: Vec<u32> = ["q[1]", "q[2]", "q[3]", "dq[1]", "dq[2]", "dq[3]"]
            .iter()
            .map(|n| cvr(n))
            .collect();
        let c_out: Vec<u32> = ["tau[1]", "tau[2]", "tau[3]"]
            .iter()
            .map(|n| cvr(n))
            .collect();
        let p = in_phase(plant, InitializationMode).unwrap();
        unsafe {
            let std = pvr("disturbance_std");
            (plant.api.fmi2SetReal)(p.c, &std, 1, &0.3);
            (plant.api.fmi2ExitInitializationMode)(p.c);
        }
        let k = in_phase(c, StepComplete).unwrap();
        let (mut y, mut u) = (vec![0.0f64; 6], vec![0.0f64; 3]);
        for step in 0..500 {
            let t = step as f64 * 1e-3;
            unsafe {
                (plant.api.fmi2GetReal)(p.c, p_out.as_ptr(), 6, y.as_mut_ptr());
                (c.api.fmi2SetReal)(k.c, c_in.as_ptr(), 6, y.as_ptr());
                (c.api.fmi2GetReal)(k.c, c_out.as_ptr(), 3, u.as_mut_ptr());
                (plant.api.fmi2SetReal)(p.c, p_in.as_ptr(), 3, u.as_ptr());
                assert_eq!((plant.api.fmi2DoStep)(p.c, t, 1e-3, 0), fmi2OK);
                assert_eq!((c.api.fmi2DoStep)(k.c, t, 1e-3, 0), fmi2OK);
            }
            out.extend(y.iter().chain(&u).map(|x| x.to_bits()));
        }
    }
    out
}

pub fn eight_threads_give_the_single_threaded_results() {
    let fmus: Vec<Shared> = dl::ALL.iter().map(|id| Shared(Fmu::load(id))).collect();
    let alone = workload(&fmus);
    let results: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8).map(|_| s.spawn(|| workload(&fmus))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (k, r) in results.iter().enumerate() {
        check(*r == alone, || {
            format!("thread {k} differs from the single-threaded run")
        });
    }
}
