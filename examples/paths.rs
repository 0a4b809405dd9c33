//! The hot paths of the packaged FMUs, each run N times after its set-up, for instruction
//! counts: the count of `paths PATH N` minus that of `paths PATH 0`, over N, is one pass.
//!     valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/paths plant-step 1000
//! PATH: plant-step (fmi2DoStep, h = 1 ms), smc-step / fuzzy-step (set the 6 inputs, get
//! the 3 torques, fmi2DoStep), set-real-6 (fmi2SetReal of the controller's 6 inputs).

#[path = "../tests/common/dl.rs"]
mod dl;

use smc_fmu::fmi::fmi2::*;

fn instance(f: &dl::Fmu, cb: &fmi2CallbackFunctions) -> fmi2Component {
    let a = &f.api;
    unsafe {
        let c = f.instantiate(cb);
        assert!(!c.is_null());
        assert_eq!((a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!((a.fmi2EnterInitializationMode)(c), fmi2OK);
        assert_eq!((a.fmi2ExitInitializationMode)(c), fmi2OK);
        c
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).map(String::as_str).unwrap_or("plant-step");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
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
    let c = instance(&f, &cb);
    // Controllers: q, dq are value references 0..5, tau 15..17.
    let (inputs, outputs) = ([0u32, 1, 2, 3, 4, 5], [15u32, 16, 17]);
    let mut u = [0.0; 3];
    let started = std::time::Instant::now();
    unsafe {
        for k in 0..n {
            let t = k as f64 * 1e-3;
            let x = [0.01 * (k % 7) as f64, 0.8, 0.02, 0.1, -0.1, 0.05];
            match path {
                "plant-step" => assert_eq!((a.fmi2DoStep)(c, t, 1e-3, 1), fmi2OK),
                "set-real-6" => {
                    assert_eq!((a.fmi2SetReal)(c, inputs.as_ptr(), 6, x.as_ptr()), fmi2OK)
                }
                _ => {
                    assert_eq!((a.fmi2SetReal)(c, inputs.as_ptr(), 6, x.as_ptr()), fmi2OK);
                    assert_eq!(
                        (a.fmi2GetReal)(c, outputs.as_ptr(), 3, u.as_mut_ptr()),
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
