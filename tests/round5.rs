//! Regressions of review round 5, on the models' pure logic (the `Model` trait, as the FMI
//! layer drives it): each failed before its fix.

use smc_fmu::model::{Model, StepResult, Vars};
use smc_fmu::models::actuator::{Actuator, MAX_HELD};
use smc_fmu::models::sensor::Sensor;
use smc_fmu::models::super_twisting_smc::SuperTwistingSmc;
use smc_fmu::tables::{actuator as a, sensor as s, super_twisting_smc as st};

fn started<M: Model>(set: &[(usize, f64)], t0: f64) -> (M, Vars) {
    let mut vars = Vars::new(M::info());
    for &(vr, x) in set {
        vars.set(vr, x);
    }
    let mut m = M::new();
    m.initialize(&mut vars, t0).unwrap();
    (m, vars)
}

/// Finding 1: an importer that sets inputs, steps, then reads (FMI engines) gets the rate
/// of the samples of the inputs at their own times, not a difference of one held input.
#[test]
fn the_sensors_rate_estimate_is_right_in_the_set_step_get_order() {
    for filter in [0.0, 0.002] {
        let (mut m, mut vars) = started::<Sensor>(
            &[(s::VELOCITY, 1.0), (s::FILTER, filter), (s::COUNTS, 0.0)],
            0.0,
        );
        let h = 1e-3;
        let mut read = vec![];
        for k in 0..200 {
            let t = k as f64 * h;
            vars.set_vec3(s::Q, &[2.0 * t; 3].into()); // a ramp q = 2 t
            m.values_set();
            assert_eq!(m.step(&mut vars, t, h), StepResult::Done);
            m.update_outputs(&mut vars, t + h).unwrap();
            read.push(vars.get(s::DQ_MEAS[0]));
        }
        // After the filter has settled the estimate is the slope (the sample of q(t) read
        // at t + h: one step behind, as any set-step-get loop is).
        let last = *read.last().unwrap();
        assert!((last - 2.0).abs() < 1e-9, "filter {filter}: {last}");
        assert!(
            vars.get(s::Q_MEAS[0]) == 2.0 * 199.0 * h,
            "the read reports the sample taken at t"
        );
    }
}

/// Finding 1, the other order: a master that sets the new angles and reads at once (the
/// Gauss-Seidel loop) reads the sample of those angles, as before.
#[test]
fn the_sensor_read_after_a_set_is_the_sample_of_that_input() {
    let (mut m, mut vars) = started::<Sensor>(
        &[(s::VELOCITY, 1.0), (s::COUNTS, 0.0), (s::FILTER, 0.0)],
        0.0,
    );
    let h = 1e-3;
    for k in 0..10 {
        let t = k as f64 * h;
        vars.set_vec3(s::Q, &[2.0 * t; 3].into());
        m.values_set();
        m.update_outputs(&mut vars, t).unwrap();
        assert_eq!(vars.get(s::Q_MEAS[1]), 2.0 * t);
        if k > 0 {
            assert!((vars.get(s::DQ_MEAS[1]) - 2.0).abs() < 1e-9);
        }
        assert_eq!(m.step(&mut vars, t, h), StepResult::Done);
    }
}

fn actuator_run(t0: f64, h: f64, delay: f64, steps: usize) -> Vec<f64> {
    let (mut m, mut vars) = started::<Actuator>(&[(a::DELAY, delay), (a::MU, 0.0)], t0);
    let mut out = vec![];
    for k in 0..steps {
        let t = t0 + k as f64 * h;
        vars.set_vec3(a::TAU_CMD, &[k as f64 + 1.0; 3].into());
        m.values_set();
        assert_eq!(m.step(&mut vars, t, h), StepResult::Done);
        m.update_outputs(&mut vars, t + h).unwrap();
        out.push(vars.get(a::TAU[0]));
    }
    out
}

/// Finding 2: far from t = 0, or with tiny steps, the delay line dropped commands (or let
/// them through undelayed) with status OK.
#[test]
fn the_actuators_delay_holds_far_from_zero_and_with_tiny_steps() {
    let near_zero = actuator_run(0.0, 1e-3, 5e-3, 40);
    for (t0, h, delay) in [
        (1e6, 1e-3, 5e-3),
        (1e7, 1e-3, 5e-3),
        (1e5, 1e-4, 5e-4),
        (1e4, 1e-5, 5e-5),
        (0.0, 2e-10, 1e-9),
    ] {
        let got = actuator_run(t0, h, delay, 40);
        assert_eq!(got, near_zero, "start {t0}, step {h}, delay {delay}");
    }
    assert_eq!(
        near_zero[3..6],
        [0.0, 1.0, 2.0],
        "the first command arrives after 5 steps"
    );
}

/// Finding 3: the torque limit acts on the command before the delay: a later change of
/// the limit does not reach a command already given.
#[test]
fn the_torque_limit_clamps_the_command_before_the_delay() {
    let (mut m, mut vars) = started::<Actuator>(&[(a::DELAY, 2e-3), (a::MU, 0.0)], 0.0);
    let h = 1e-3;
    let mut out = vec![];
    for k in 0..4 {
        let t = k as f64 * h;
        vars.set_vec3(a::TAU_CMD, &[1.0; 3].into());
        if k == 1 {
            vars.set(a::TAU_LIMIT, 0.5);
        }
        m.values_set();
        assert_eq!(m.step(&mut vars, t, h), StepResult::Done);
        m.update_outputs(&mut vars, t + h).unwrap();
        out.push(vars.get(a::TAU[0]));
    }
    assert_eq!(out, [0.0, 1.0, 0.5, 0.5]);
}

/// Finding 5: a delay that needs more held commands than the line keeps fails the first
/// step, with the limit the XML states, not a step far into the run.
#[test]
fn a_delay_longer_than_the_line_fails_the_first_step_and_the_xml_says_so() {
    let (mut m, mut vars) = started::<Actuator>(&[(a::DELAY, 1.0)], 0.0);
    match m.step(&mut vars, 0.0, 2e-6) {
        StepResult::Failed(why) => assert!(why.contains("262142"), "{why}"),
        r => panic!("{r:?}"),
    }
    let (mut m, mut vars) = started::<Actuator>(&[(a::DELAY, 1.0)], 0.0);
    assert_eq!(
        m.step(&mut vars, 0.0, 1.0 / (MAX_HELD - 2) as f64),
        StepResult::Done
    );
    let xml = Actuator::info().model_description_xml;
    assert!(xml.contains(&format!("at most {} communication steps", MAX_HELD - 2)));
}

/// Finding 4: super-twisting's integral v cannot grow past a finite number unnoticed.
#[test]
fn super_twistings_integral_overflow_fails_the_step() {
    let big = [
        (st::K2[0], 1e308),
        (st::K2[1], 1e308),
        (st::K2[2], 1e308),
        (st::TAU_MAX[0], 1.0),
    ];
    let (mut m, mut vars) = started::<SuperTwistingSmc>(&big, 0.0);
    let mut t = 0.0;
    let failed = (0..3).find_map(|_| {
        let r = m.step(&mut vars, t, 10.0);
        t += 10.0;
        match r {
            StepResult::Failed(why) => Some(why),
            _ => {
                let mut state = vec![];
                m.save(&mut state);
                assert!(
                    state.iter().all(|x| x.is_finite()),
                    "a step returned Done with {state:?}"
                );
                None
            }
        }
    });
    let why = failed.expect("the overflowing step fails");
    assert!(why.contains("overflows"), "{why}");
}
