//! Steps the packaged plant FMU 2,000 times (h = 1 ms), for instruction counts:
//!     valgrind --tool=callgrind target/release/examples/plant_steps
#[path = "../tests/common/dl.rs"]
mod dl;
fn main() {
    let f = dl::Fmu::load("SphericalMotor");
    let cb = dl::callbacks_with(dl::quiet, std::ptr::null_mut());
    let a = &f.api;
    unsafe {
        let c = f.instantiate(&cb);
        (a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0);
        (a.fmi2EnterInitializationMode)(c);
        let vr = [6u32, 7, 8];
        (a.fmi2SetReal)(c, vr.as_ptr(), 3, [0.5, -0.3, 0.8].as_ptr());
        (a.fmi2ExitInitializationMode)(c);
        for k in 0..2000 {
            (a.fmi2DoStep)(c, k as f64 * 1e-3, 1e-3, 1);
        }
        (a.fmi2FreeInstance)(c);
    }
}
