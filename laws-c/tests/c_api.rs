//! The C API as C calls it: statuses for bad pointers, names, values and inputs, the state
//! left as it was by a failed call, and every parameter of every controller FMU taken by
//! its name with its start value (the FMU library's own tables of the XML).

use smc_fmu::model::Causality;
use smc_laws_c::params::SmcParams;
use smc_laws_c::*;
use std::ffi::CString;
use std::ptr::{null, null_mut};

/// The controller FMUs in SMC_LAW_* order.
fn infos() -> [(i32, &'static smc_fmu::model::ModelInfo); 5] {
    use smc_fmu::tables as t;
    [
        (SMC_LAW_SMC, &t::smc::INFO),
        (SMC_LAW_SATURATION_SMC, &t::saturation_smc::INFO),
        (SMC_LAW_PD_PARALLEL_SMC, &t::pd_parallel_smc::INFO),
        (SMC_LAW_FUZZY_SMC, &t::fuzzy_smc::INFO),
        (SMC_LAW_SUPER_TWISTING_SMC, &t::super_twisting_smc::INFO),
    ]
}

fn defaults(law: i32) -> SmcParams {
    let mut p = SmcParams::default();
    assert_eq!(unsafe { smc_params_default(&mut p, law) }, SMC_OK);
    p
}

fn set(p: &mut SmcParams, name: &str, value: f64) -> i32 {
    let name = CString::new(name).unwrap();
    unsafe { smc_params_set(p, name.as_ptr(), value) }
}

fn storage() -> Box<SmcController> {
    Box::new(SmcController {
        opaque: [0; SMC_CONTROLLER_WORDS],
    })
}

fn inputs(q: f64) -> SmcInputs {
    SmcInputs {
        q: [q, 0.7, 0.1],
        dq: [0.1, -0.2, 0.3],
        ..SmcInputs::default()
    }
}

fn step(c: &mut SmcController, t: f64, x: &SmcInputs) -> (i32, SmcOutputs) {
    let mut out = SmcOutputs::default();
    let status = unsafe { smc_step(c, t, 1e-3, x, &mut out) };
    (status, out)
}

#[test]
fn every_fmu_parameter_is_taken_by_its_name_with_its_start_value() {
    for (law, info) in infos() {
        let p = defaults(law);
        let mut q = SmcParams {
            law,
            ..SmcParams::default()
        };
        let params = info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter);
        let mut count = 0;
        for v in params {
            assert_eq!(
                set(&mut q, v.name, v.start),
                SMC_OK,
                "{} {}",
                info.identifier,
                v.name
            );
            count += 1;
        }
        assert!(count >= 20, "{}: {count} parameters", info.identifier);
        assert_eq!(
            p, q,
            "{}: the defaults are the start values",
            info.identifier
        );
        // Another law's parameter is not this one's.
        let other = if law == SMC_LAW_FUZZY_SMC {
            "k1[1]"
        } else {
            "Kf[1]"
        };
        assert_eq!(set(&mut q, other, 1.0), SMC_ERR_NAME, "{}", info.identifier);
    }
}

#[test]
fn ranges_are_the_fmus() {
    for (law, info) in infos() {
        let mut p = defaults(law);
        for v in info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
        {
            if let Some(min) = v.min.filter(|m| m.is_finite()) {
                let below = if min == 0.0 {
                    -1e-300
                } else {
                    min - min.abs() * 1e-9 - 1.0
                };
                assert_eq!(
                    set(&mut p, v.name, below),
                    SMC_ERR_VALUE,
                    "{} below min",
                    v.name
                );
            }
            if let Some(max) = v.max.filter(|m| m.is_finite()) {
                assert_eq!(
                    set(&mut p, v.name, max + 1.0),
                    SMC_ERR_VALUE,
                    "{} above max",
                    v.name
                );
            }
            assert_eq!(
                set(&mut p, v.name, f64::NAN),
                SMC_ERR_VALUE,
                "{} NaN",
                v.name
            );
            assert_eq!(set(&mut p, v.name, v.start), SMC_OK);
        }
    }
    let mut p = defaults(SMC_LAW_SMC);
    assert_eq!(
        set(&mut p, "surface", 1.5),
        SMC_ERR_VALUE,
        "an Integer takes whole numbers"
    );
    assert_eq!(set(&mut p, "lambda[4]", 1.0), SMC_ERR_NAME);
    assert_eq!(set(&mut p, "lambda[0]", 1.0), SMC_ERR_NAME);
    assert_eq!(set(&mut p, "lambda[x]", 1.0), SMC_ERR_NAME);
    assert_eq!(set(&mut p, "no_such", 1.0), SMC_ERR_NAME);
    assert_eq!(set(&mut p, "lambda[2]", 3.0), SMC_OK);
    assert_eq!(p.lambda[1], 3.0);
}

#[test]
fn null_pointers_and_bad_laws_get_their_status() {
    let mut p = defaults(SMC_LAW_SMC);
    let mut c = storage();
    let x = inputs(0.5);
    let mut out = SmcOutputs::default();
    let name = CString::new("K[1]").unwrap();
    unsafe {
        assert_eq!(smc_params_default(null_mut(), 1), SMC_ERR_NULL);
        assert_eq!(smc_params_default(&mut p, 0), SMC_ERR_LAW);
        assert_eq!(smc_params_default(&mut p, 6), SMC_ERR_LAW);
        assert_eq!(smc_params_set(null_mut(), name.as_ptr(), 1.0), SMC_ERR_NULL);
        assert_eq!(smc_params_set(&mut p, null(), 1.0), SMC_ERR_NULL);
        assert_eq!(smc_init(null_mut(), &p), SMC_ERR_NULL);
        assert_eq!(smc_init(&mut *c, null()), SMC_ERR_NULL);
        assert_eq!(smc_step(null_mut(), 0.0, 1e-3, &x, &mut out), SMC_ERR_NULL);
        assert_eq!(smc_step(&mut *c, 0.0, 1e-3, null(), &mut out), SMC_ERR_NULL);
        assert_eq!(smc_step(&mut *c, 0.0, 1e-3, &x, null_mut()), SMC_ERR_NULL);
    }
    let mut bad = p;
    bad.law = 9;
    assert_eq!(unsafe { smc_init(&mut *c, &bad) }, SMC_ERR_LAW);
    assert_eq!(set(&mut bad, "K[1]", 1.0), SMC_ERR_LAW);
    for status in [0, -1, -2, -3, -4, -5, -6, -7, -8, 99] {
        let text = unsafe { std::ffi::CStr::from_ptr(smc_status_message(status)) };
        assert!(!text.to_bytes().is_empty());
    }
}

#[test]
fn uninitialized_or_failed_storage_does_not_step() {
    let mut c = storage();
    assert_eq!(step(&mut c, 0.0, &inputs(0.5)).0, SMC_ERR_UNINITIALIZED);
    let mut p = defaults(SMC_LAW_SMC);
    assert_eq!(unsafe { smc_init(&mut *c, &p) }, SMC_OK);
    assert_eq!(step(&mut c, 0.0, &inputs(0.5)).0, SMC_OK);
    // A failed init leaves the storage uninitialized, not the old controller.
    p.Ia_hat = 0.0;
    assert_eq!(unsafe { smc_init(&mut *c, &p) }, SMC_ERR_VALUE);
    assert_eq!(step(&mut c, 0.0, &inputs(0.5)).0, SMC_ERR_UNINITIALIZED);
    let mut s = defaults(SMC_LAW_SATURATION_SMC);
    s.phi[2] = 0.0;
    assert_eq!(unsafe { smc_init(&mut *c, &s) }, SMC_ERR_VALUE, "phi > 0");
}

#[test]
fn bad_inputs_give_zeros_and_leave_the_state() {
    for (law, _) in infos() {
        let mut p = defaults(law);
        p.surface = 2; // an integral to keep
        let (mut a, mut b) = (storage(), storage());
        unsafe {
            assert_eq!(smc_init(&mut *a, &p), SMC_OK);
            assert_eq!(smc_init(&mut *b, &p), SMC_OK);
        }
        for k in 0..50 {
            let t = k as f64 * 1e-3;
            let x = inputs(0.5 + 0.01 * k as f64);
            if k % 7 == 3 {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let (status, out) = step(&mut a, t, &inputs(bad));
                    assert_eq!(status, SMC_ERR_INPUT);
                    assert_eq!(out.tau, [0.0; 3]);
                    let mut out = SmcOutputs::default();
                    let st = unsafe { smc_step(&mut *a, t, -1e-3, &x, &mut out) };
                    assert_eq!(st, SMC_ERR_INPUT, "h < 0");
                    let st = unsafe { smc_step(&mut *a, bad, 1e-3, &x, &mut out) };
                    assert_eq!(st, SMC_ERR_INPUT, "t = {bad}");
                }
            }
            let (ra, rb) = (step(&mut a, t, &x), step(&mut b, t, &x));
            assert_eq!(ra.0, SMC_OK);
            assert_eq!(
                ra.1.tau.map(f64::to_bits),
                rb.1.tau.map(f64::to_bits),
                "law {law}"
            );
        }
    }
}

#[test]
fn an_overflowing_state_is_refused_and_kept() {
    let mut p = defaults(SMC_LAW_SUPER_TWISTING_SMC);
    p.k2 = [1e307; 3];
    let mut c = storage();
    assert_eq!(unsafe { smc_init(&mut *c, &p) }, SMC_OK);
    let x = inputs(0.9);
    let mut out = SmcOutputs::default();
    assert_eq!(
        unsafe { smc_step(&mut *c, 0.0, 10.0, &x, &mut out) },
        SMC_OK
    );
    assert_eq!(
        unsafe { smc_step(&mut *c, 0.0, 10.0, &x, &mut out) },
        SMC_ERR_OVERFLOW
    );
    assert_eq!(out.tau, [0.0; 3]);
}

proptest::proptest! {
    /// Any inputs and any parameters the checks let through: a status, and a finite torque
    /// whenever it is SMC_OK.
    #[test]
    fn any_input_gives_a_status_and_a_finite_torque_on_success(
        law in 1i32..=5,
        vals in proptest::collection::vec(proptest::num::f64::ANY, 16),
        gain in 0.0f64..1e6,
        resolution in 3i32..2000,
    ) {
        let mut p = defaults(law);
        p.K = [gain; 3];
        p.Ka = [gain; 3];
        p.k1 = [gain; 3];
        p.fuzzy_resolution = resolution;
        let mut c = storage();
        proptest::prop_assert_eq!(unsafe { smc_init(&mut *c, &p) }, SMC_OK);
        let x = SmcInputs {
            q: [vals[0], vals[1], vals[2]],
            dq: [vals[3], vals[4], vals[5]],
            q_ref: [vals[6], vals[7], vals[8]],
            dq_ref: [vals[9], vals[10], vals[11]],
            ddq_ref: [vals[12], vals[13], vals[14]],
        };
        let mut out = SmcOutputs::default();
        let status = unsafe { smc_step(&mut *c, vals[15], 1e-3, &x, &mut out) };
        proptest::prop_assert!([SMC_OK, SMC_ERR_INPUT, SMC_ERR_TORQUE, SMC_ERR_OVERFLOW].contains(&status));
        if status == SMC_OK {
            proptest::prop_assert!(out.tau.iter().all(|t| t.is_finite()));
        } else {
            proptest::prop_assert_eq!(out.tau, [0.0; 3]);
        }
    }
}
