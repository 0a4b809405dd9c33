//! This build against an earlier one (SMC_FMU_BASELINE: its libsmc_fmu.so, put into copies
//! of the packaged FMUs), measured in the same run with the repetitions interleaved, so
//! that the ratios hold whatever else the machine does; and the plant's state after 8 s
//! through both (examples/plant_state).

use super::targets::{scaled_targets, Target, TARGETS};
use super::{best, closed_loop, dl, input_values, instruction_counts, of_causality, vrs, Bench};
use smc_fmu::model::Causality;
use std::path::Path;

/// The full step of the main table: set every input, get every output, fmi2DoStep.
fn full_step(b: &Bench, steps: usize) -> f64 {
    let id = b.f.id.as_str();
    let a = &b.f.api;
    let inputs = of_causality(id, Causality::Input);
    let outputs = of_causality(id, Causality::Output);
    let xin = input_values(id, inputs.len());
    let mut xout = vec![0.0f64; outputs.len()];
    let c = b.instance(&[]);
    let ns = best(1, steps, || unsafe {
        for k in 0..steps {
            (a.fmi2SetReal)(c, inputs.as_ptr(), inputs.len(), xin.as_ptr());
            (a.fmi2GetReal)(c, outputs.as_ptr(), outputs.len(), xout.as_mut_ptr());
            (a.fmi2DoStep)(c, k as f64 * 1e-3, 1e-3, 1);
        }
    });
    unsafe { (a.fmi2FreeInstance)(c) };
    ns
}

/// fmi2DoStep of the spinning plant.
fn plant_step(b: &Bench, steps: usize) -> f64 {
    let a = &b.f.api;
    let dq0 = vrs("SphericalMotor", &["dq0[1]", "dq0[2]", "dq0[3]"]);
    let c = b.instance(&dq0.into_iter().zip([0.5, -0.3, 0.8]).collect::<Vec<_>>());
    let ns = best(1, steps, || unsafe {
        for k in 0..steps {
            (a.fmi2DoStep)(c, k as f64 * 1e-3, 1e-3, 1);
        }
    });
    unsafe { (a.fmi2FreeInstance)(c) };
    ns
}

/// fmi2SetReal of the 6 measured inputs q, dq of a controller.
pub fn set_six(b: &Bench, n: usize) -> f64 {
    let a = &b.f.api;
    let vr = vrs(
        &b.f.id,
        &["q[1]", "q[2]", "q[3]", "dq[1]", "dq[2]", "dq[3]"],
    );
    let x = [0.01, 0.8, 0.02, 0.1, -0.1, 0.05];
    let c = b.instance(&[]);
    let ns = best(1, n, || unsafe {
        for _ in 0..n {
            (a.fmi2SetReal)(c, vr.as_ptr(), 6, x.as_ptr());
        }
    });
    unsafe { (a.fmi2FreeInstance)(c) };
    ns
}

/// The same measurement of the two builds, alternately, the best of `reps` each.
fn interleaved(reps: usize, now: &Bench, before: &Bench, f: impl Fn(&Bench) -> f64) -> (f64, f64) {
    (0..reps).fold((f64::INFINITY, f64::INFINITY), |(n, b), _| {
        (n.min(f(now)), b.min(f(before)))
    })
}

/// Model `id` with the baseline's library, instantiated with the baseline's own GUID when
/// its sources say it (SMC_FMU_BASELINE_XML: its modelDescription/ folder): a release that
/// changed an interface changed its GUID too.
fn baseline_fmu(id: &str, lib: &Path) -> dl::Fmu {
    let f = dl::Fmu::load_replaced(id, lib);
    match baseline_guid(id) {
        Some(guid) => f.with_guid(&guid),
        None => f,
    }
}

/// The GUID of model `id` in the baseline's sources, if SMC_FMU_BASELINE_XML names them.
fn baseline_guid(id: &str) -> Option<String> {
    let dir = std::env::var_os("SMC_FMU_BASELINE_XML")?;
    let xml = std::fs::read_to_string(Path::new(&dir).join(format!("{id}.xml"))).ok()?;
    Some(dl::attribute(&xml, "guid"))
}

/// The before/now tables, or why there are none.
pub fn report(baseline: Option<&Path>) -> Vec<String> {
    let Some(lib) = baseline.filter(|p| p.is_file()) else {
        return vec![
            "No earlier build to compare with: scripts/bench.sh builds one (SMC_FMU_BASELINE)."
                .into(),
        ];
    };
    let now: Vec<dl::Fmu> = dl::ALL.iter().map(|id| dl::Fmu::load(id)).collect();
    let before: Vec<dl::Fmu> = dl::ALL.iter().map(|id| baseline_fmu(id, lib)).collect();
    let (now, before): (Vec<Bench>, Vec<Bench>) = (
        now.iter().map(Bench::new).collect(),
        before.iter().map(Bench::new).collect(),
    );
    let rev = std::env::var("SMC_FMU_BASELINE_REV").unwrap_or_else(|_| "the baseline".into());
    let mut out = vec![
        format!(
            "| path, this build vs {rev} (same run, interleaved) | before | now | now / before |"
        ),
        "|---|---|---|---|".into(),
    ];
    // (target, measured now, measured before), in the order of TARGETS.
    let mut measured: Vec<(Target, f64, f64)> = Vec::new();
    let mut row = |t: &Target, id: &str, (n, b): (f64, f64)| {
        assert!(t.what.contains(id), "{} is not a path of {id}", t.what);
        out.push(format!(
            "| {} | {b:.2} {unit} | {n:.2} {unit} | {:.3} |",
            t.what,
            n / b,
            unit = t.unit
        ));
        measured.push((*t, n, b));
    };
    let [plant, full @ .., set6, loop_smc, loop_fuzzy] = &TARGETS;
    row(
        plant,
        &now[0].f.id,
        interleaved(7, &now[0], &before[0], |b| plant_step(b, 20_000)),
    );
    for (k, t) in full.iter().enumerate().map(|(k, t)| (k + 1, t)) {
        row(
            t,
            &now[k].f.id,
            interleaved(7, &now[k], &before[k], |b| full_step(b, 20_000)),
        );
    }
    row(
        set6,
        &now[1].f.id,
        interleaved(7, &now[1], &before[1], |b| set_six(b, 200_000)),
    );
    for (k, t) in [(1, loop_smc), (4, loop_fuzzy)] {
        let ms = |p: &[Bench]| best(1, 1, || closed_loop(&p[0], &p[k], 8000)) / 1e6;
        let (n, b) = (0..7).fold((f64::INFINITY, f64::INFINITY), |(n, b), _| {
            (n.min(ms(&now)), b.min(ms(&before)))
        });
        row(t, &now[k].f.id, (n, b));
    }
    out.push(String::new());
    let (counts_now, counts_before) = (instruction_counts(None), instruction_counts(Some(lib)));
    out.push(format!(
        "| path (callgrind) | instructions per pass, {rev} | now |"
    ));
    out.push("|---|---|---|".into());
    for (n, b) in counts_now.iter().zip(&counts_before).skip(2) {
        let cells = |l: &str| {
            l.split('|')
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .map(String::from)
                .collect::<Vec<_>>()
        };
        let (n, b) = (cells(n), cells(b));
        out.push(format!(
            "| {} | {} | {} |",
            n[0],
            b.get(1).map_or("", |s| s.as_str()),
            n.get(1).map_or("", |s| s.as_str())
        ));
    }
    out.push(String::new());
    out.extend(plant_states(lib, &rev));
    out.push(String::new());
    out.extend(scaled_targets(&measured, &rev));
    out
}

/// A plant_state run: its arguments, and the baseline's library or None for this build.
type Run<'a> = (&'a str, Option<&'a Path>);

/// q and dq after 8 s through each build (examples/plant_state), per scenario.
fn plant_states(lib: &Path, rev: &str) -> Vec<String> {
    let exe = dl::fmu_dir()
        .parent()
        .unwrap()
        .join("release/examples/plant_state");
    let run = |scenario: &str, library: Option<&Path>| -> Option<Vec<f64>> {
        let mut c = std::process::Command::new(&exe);
        c.args(scenario.split(' '));
        if let Some(l) = library {
            c.env("SMC_FMU_LIBRARY", l);
            if let Some(guid) = baseline_guid("SphericalMotor") {
                c.env("SMC_FMU_GUID", guid);
            }
        }
        let out = c.output().ok().filter(|o| o.status.success())?;
        let x: Vec<f64> = String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.trim().parse().ok())
            .collect();
        (x.len() == 6).then_some(x)
    };
    let mut out = vec![
        format!("| plant state after 8 s at 1 ms (examples/plant_state), this build vs {rev} | max abs difference of q [rad] | of dq [rad/s] |"),
        "|---|---|---|".into(),
    ];
    // Each row: what, and the two runs (scenario, baseline library or this build).
    let (free, driven) = (
        "spinning freely (dq0 = (1.5, -0.7, 2.2) rad/s, no torque, no disturbance)",
        "the same with a scripted torque and the disturbance on (std 0.3 N m)",
    );
    let scale = |build: &str| {
        format!("for scale: {build}'s driven run with dq0[1] changed by 1e-15 rad/s (about 5 ulp) vs unchanged")
    };
    let rows: [(String, Run, Run); 4] = [
        (free.into(), ("free", None), ("free", Some(lib))),
        (driven.into(), ("driven", None), ("driven", Some(lib))),
        (
            scale("this build"),
            ("driven 1e-15", None),
            ("driven", None),
        ),
        (
            scale(rev),
            ("driven 1e-15", Some(lib)),
            ("driven", Some(lib)),
        ),
    ];
    for (what, (sa, la), (sb, lb)) in rows {
        match (run(sa, la), run(sb, lb)) {
            (Some(n), Some(b)) => {
                let d =
                    |r: std::ops::Range<usize>| r.map(|i| (n[i] - b[i]).abs()).fold(0.0, f64::max);
                out.push(format!("| {what} | {:.1e} | {:.1e} |", d(0..3), d(3..6)));
            }
            _ => out.push(format!(
                "| {what} | not measured: needs `cargo build --release --example plant_state` | |"
            )),
        }
    }
    out
}

/// This source built as shipped vs built without the project's rustflags (LLVM's SLP
/// vectorizer on, its default): the measurement behind .cargo/config.toml.
pub fn slp_report(default_flags: Option<&Path>) -> Vec<String> {
    let Some(lib) = default_flags.filter(|p| p.is_file()) else {
        return vec!["No build with the default flags to compare with: scripts/bench.sh builds one (SMC_FMU_SLP_LIBRARY).".into()];
    };
    let mut out = vec![
        "| path, this source: as shipped (SLP vectorizer off) vs LLVM's default (on), same run | SLP on | SLP off (shipped) | off / on |".into(),
        "|---|---|---|---|".into(),
    ];
    for (id, what) in [
        ("SphericalMotor", "fmi2DoStep, h = 1 ms"),
        ("SMC", "full step"),
        ("FuzzySMC", "full step"),
    ] {
        let (shipped, other) = (dl::Fmu::load(id), dl::Fmu::load_replaced(id, lib));
        let (shipped, other) = (Bench::new(&shipped), Bench::new(&other));
        let (off, on) = if id == "SphericalMotor" {
            interleaved(7, &shipped, &other, |b| plant_step(b, 20_000))
        } else {
            interleaved(7, &shipped, &other, |b| full_step(b, 20_000))
        };
        out.push(format!(
            "| {id} {what} | {on:.2} ns | {off:.2} ns | {:.3} |",
            off / on
        ));
    }
    out
}
