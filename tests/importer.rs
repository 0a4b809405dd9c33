//! The packaged FMUs loaded by an independent FMI 2.0 importer, the `fmi` crate
//! (rust-fmi): it unpacks the .fmu files, reads their modelDescription.xml with its own
//! parser, dlopens the shared libraries and runs the closed loop plant + SaturationSMC.
//! Needs `cargo run --release --bin package` first (scripts/test.sh does it).

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use std::path::PathBuf;

fn fmu(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("target/fmu")
        .join(format!("{name}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo run --release --bin package` first",
        p.display()
    );
    p
}

/// Value references by name, from the importer's own reading of the XML.
fn vrs(import: &Fmi2Import, names: &[String]) -> Vec<u32> {
    let vars = &import.model_description().model_variables.variables;
    names
        .iter()
        .map(|n| {
            vars.iter()
                .find(|v| &v.name == n)
                .unwrap_or_else(|| panic!("no variable {n}"))
                .value_reference
        })
        .collect()
}

fn vec3(base: &str) -> Vec<String> {
    (1..=3).map(|i| format!("{base}[{i}]")).collect()
}

#[test]
fn closed_loop_through_the_fmi_crate_matches_the_reference_trace() {
    let plant_fmu: Fmi2Import = fmi::import::from_path(fmu("SphericalMotor")).unwrap();
    let ctrl_fmu: Fmi2Import = fmi::import::from_path(fmu("SaturationSMC")).unwrap();
    assert_eq!(plant_fmu.model_description().fmi_version, "2.0");
    let mut plant = plant_fmu.instantiate_cs("plant", false, false).unwrap();
    let mut ctrl = ctrl_fmu.instantiate_cs("controller", false, false).unwrap();
    let (h, n) = (1e-3, 8000usize);
    for inst in [&mut plant, &mut ctrl] {
        inst.setup_experiment(None, 0.0, Some(n as f64 * h))
            .unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
    }
    let meas: Vec<String> = [vec3("q"), vec3("dq")].concat();
    let p_out = vrs(&plant_fmu, &meas);
    let c_in = vrs(&ctrl_fmu, &meas);
    let c_out = vrs(&ctrl_fmu, &vec3("tau"));
    let p_in = vrs(&plant_fmu, &vec3("tau"));
    let (mut y, mut u) = (vec![0.0; 6], vec![0.0; 3]);
    let mut trace = Vec::new();
    for k in 0..=n {
        let t = k as f64 * h;
        plant.get_real(&p_out, &mut y).unwrap();
        ctrl.set_real(&c_in, &y).unwrap();
        ctrl.get_real(&c_out, &mut u).unwrap();
        if k % 10 == 0 {
            trace.push((t, [y[0], y[1], y[2]]));
        }
        if k < n {
            plant.set_real(&p_in, &u).unwrap();
            plant.do_step(t, h, true).unwrap();
            ctrl.do_step(t, h, true).unwrap();
        }
    }
    plant.terminate().unwrap();
    ctrl.terminate().unwrap();

    // The independent numpy/scipy closed loop (fmu-tests/loop_reference.py).
    let csv = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("fmu-tests/reference/loop_SaturationSMC_nominal.csv"),
    )
    .unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), trace.len());
    let mut worst = 0.0f64;
    for (row, (t, q)) in rows.iter().zip(&trace) {
        assert!((row[0] - t).abs() < 1e-12);
        for i in 0..3 {
            worst = worst.max((row[1 + i] - q[i]).abs());
        }
    }
    assert!(worst < 1e-6, "max |q - reference| = {worst:e} rad");
    let last = trace.last().unwrap().1;
    assert!(
        (last[0] - 1.0).abs() < 1e-3,
        "the step is tracked: {last:?}"
    );
}
