//! Regressions of review round 5 through the exported FMI 2.0 functions: the Sensor in the
//! set, step, get order of the engines, and a denormal in an error message.

mod common;

use common::*;
use smc_fmu::fmi::fmi2::*;
use smc_fmu::tables::{actuator as a, sensor as s};

/// A Sensor with neither quantization nor filter (its rate the raw backward difference),
/// initialized, and the value references of q and dq_meas.
fn raw_rate_sensor() -> (Fmu, Vec<u32>, Vec<u32>) {
    let f = Fmu::new(s::INFO.guid);
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2SetInteger(f.c, &(s::COUNTS as u32), 1, &0), OK);
    }
    assert_eq!(f.set(&[s::FILTER as u32], &[0.0]), OK);
    assert_eq!(unsafe { fmi2ExitInitializationMode(f.c) }, OK);
    let q = s::Q.iter().map(|&v| v as u32).collect();
    let dq_meas = s::DQ_MEAS.iter().map(|&v| v as u32).collect();
    (f, q, dq_meas)
}

/// Finding 1 as an engine sees it: a ramp q = 2t set before each fmi2DoStep, the rates read
/// after it. With the filter off the estimate is the slope from the second step on.
#[test]
fn the_sensor_reads_the_ramps_slope_in_the_engines_order() {
    // velocity = 1 (estimated) is the default; no filter, no quantization.
    let (f, q, dq_meas) = raw_rate_sensor();
    let h = 1e-3;
    for k in 0..50 {
        let t = k as f64 * h;
        assert_eq!(f.set(&q, &[2.0 * t; 3]), OK);
        assert_eq!(f.step(t, h), OK);
        let rate = f.get(&dq_meas);
        if k >= 1 {
            assert!(
                rate.iter().all(|r| (r - 2.0).abs() < 1e-9),
                "step {k}: {rate:?}"
            );
        }
    }
}

/// Finding 7: a denormal in an error message is written short, not as 330 digits.
#[test]
fn a_denormal_in_a_message_is_short() {
    let f = Fmu::new(a::INFO.guid);
    assert_eq!(f.set(&[a::DELAY as u32], &[-5e-324]), ERROR);
    let msg = f.last_error();
    assert!(msg.contains("-5e-324") && msg.len() < 300, "{msg}");
}

/// Setting a tunable parameter after a step is not a new input: the next read still reports
/// the sample the step took (a new sample from the held inputs would read the rate as 0).
#[test]
fn a_parameter_set_after_the_step_is_not_a_new_sample() {
    let (f, q, dq_meas) = raw_rate_sensor();
    let h = 1e-3;
    for k in 0..5 {
        let t = k as f64 * h;
        assert_eq!(f.set(&q, &[2.0 * t; 3]), OK);
        assert_eq!(f.step(t, h), OK);
    }
    assert_eq!(f.set(&[s::NOISE_Q as u32], &[0.0]), OK);
    let rate = f.get(&dq_meas);
    assert!(rate.iter().all(|r| (r - 2.0).abs() < 1e-9), "{rate:?}");
}
