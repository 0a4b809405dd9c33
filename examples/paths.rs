//! The hot paths of the packaged FMUs, each run N times after its set-up, for instruction
//! counts: the count of `paths PATH N` minus that of `paths PATH 0`, over N, is one pass.
//!     valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/paths plant-step 1000
//! The same work as cargo bench's figures of the same name. PATH: plant-step (fmi2DoStep,
//! h = 1 ms, the plant spinning), smc-step / fuzzy-step (set every input, get every
//! output, fmi2DoStep), set-real-6 (fmi2SetReal of the controller's q and dq). A third
//! argument sets the plant's max_substep: the time per substep is the difference of two
//! such runs over the difference of their substep counts.

#[path = "../tests/common/dl.rs"]
mod dl;

use smc_fmu::fmi::fmi2::*;
use smc_fmu::model::{Causality, VarInfo, VarType};

fn instance(f: &dl::Fmu, cb: &fmi2CallbackFunctions, max_substep: Option<f64>) -> fmi2Component {
    let a = &f.api;
    unsafe {
        let c = f.instantiate(cb);
        assert!(!c.is_null());
        assert_eq!((a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!((a.fmi2EnterInitializationMode)(c), fmi2OK);
        if f.id == "SphericalMotor" {
            // Spinning, as in cargo bench.
            let dq0 = smc_fmu::tables::spherical_motor::DQ0.map(|vr| vr as u32);
            let x = [0.5, -0.3, 0.8];
            assert_eq!((a.fmi2SetReal)(c, dq0.as_ptr(), 3, x.as_ptr()), fmi2OK);
            if let Some(m) = max_substep {
                let vr = smc_fmu::tables::spherical_motor::MAX_SUBSTEP as u32;
                assert_eq!((a.fmi2SetReal)(c, &vr, 1, &m), fmi2OK);
            }
        }
        assert_eq!((a.fmi2ExitInitializationMode)(c), fmi2OK);
        c
    }
}

/// The value references of the model's Real variables of causality `c`.
fn of_causality(id: &str, c: Causality) -> Vec<u32> {
    let info = (smc_fmu::models::by_identifier(id).unwrap().info)();
    let real = |v: &&VarInfo| v.causality == c && v.ty == VarType::Real;
    info.variables
        .iter()
        .filter(real)
        .map(|v| v.vr as u32)
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map(String::as_str).unwrap_or("plant-step");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let max_substep: Option<f64> = args.get(3).and_then(|s| s.parse().ok());
    let id = match path {
        "plant-step" => "SphericalMotor",
        "fuzzy-step" => "FuzzySMC",
        _ => "SMC",
    };
    // SMC_FMU_LIBRARY: another build of the library (e.g. target/release's, with symbols).
    let f = match std::env::var_os("SMC_FMU_LIBRARY") {
        Some(lib) => dl::Fmu::load_replaced(id, std::path::Path::new(&lib)),
        None => dl::Fmu::load(id),
    };
    let cb = dl::callbacks_with(dl::quiet, std::ptr::null_mut());
    let a = &f.api;
    let c = instance(&f, &cb, max_substep);
    // Controllers: q, dq are value references 0..5 (the generated tables' order).
    let six = [0u32, 1, 2, 3, 4, 5];
    let (inputs, outputs) = (
        of_causality(id, Causality::Input),
        of_causality(id, Causality::Output),
    );
    let xin: Vec<f64> = (0..inputs.len()).map(|k| 0.3 + 0.01 * k as f64).collect();
    let mut u = vec![0.0; outputs.len()];
    let started = std::time::Instant::now();
    unsafe {
        for k in 0..n {
            let t = k as f64 * 1e-3;
            let x = [0.01, 0.8, 0.02, 0.1, -0.1, 0.05];
            match path {
                "plant-step" => assert_eq!((a.fmi2DoStep)(c, t, 1e-3, 1), fmi2OK),
                "set-real-6" => {
                    assert_eq!((a.fmi2SetReal)(c, six.as_ptr(), 6, x.as_ptr()), fmi2OK)
                }
                _ => {
                    let (ni, no) = (inputs.len(), outputs.len());
                    assert_eq!(
                        (a.fmi2SetReal)(c, inputs.as_ptr(), ni, xin.as_ptr()),
                        fmi2OK
                    );
                    assert_eq!(
                        (a.fmi2GetReal)(c, outputs.as_ptr(), no, u.as_mut_ptr()),
                        fmi2OK
                    );
                    assert_eq!((a.fmi2DoStep)(c, t, 1e-3, 1), fmi2OK);
                }
            }
        }
        std::hint::black_box(u);
        // For quick comparisons by hand; cargo bench's figures are the reported ones.
        let ns = started.elapsed().as_nanos() as f64 / n.max(1) as f64;
        eprintln!("{path}: {ns:.1} ns per pass");
        (a.fmi2FreeInstance)(c);
    }
}
