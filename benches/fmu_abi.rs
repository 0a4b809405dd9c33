//! `cargo bench`: the packaged FMUs measured through the C ABI, loaded like an importer
//! loads them (unzip, dlopen, dlsym). Needs `cargo run --release --bin package` first.
//! Prints a table and writes it to target/bench-results.md.
//!
//! Each figure is the fastest of several repetitions (the least disturbed by the rest of
//! the machine), on one thread.

#[path = "../tests/common/dl.rs"]
mod dl;

#[path = "fmu_abi/compare.rs"]
mod compare;
#[path = "fmu_abi/targets.rs"]
mod targets;

use smc_fmu::fmi::fmi2::*;
use smc_fmu::model::{Causality, ModelInfo};
use std::fmt::Write as _;
use std::hint::black_box;
use std::ptr::null_mut;
use std::time::Instant;

fn callbacks() -> fmi2CallbackFunctions {
    dl::callbacks_with(dl::quiet, null_mut())
}

fn info(id: &str) -> &'static ModelInfo {
    (smc_fmu::models::by_identifier(id).unwrap().info)()
}

fn vrs(id: &str, names: &[&str]) -> Vec<u32> {
    names
        .iter()
        .map(|n| info(id).variables.iter().find(|v| v.name == *n).unwrap().vr as u32)
        .collect()
}

fn of_causality(id: &str, c: Causality) -> Vec<u32> {
    info(id)
        .variables
        .iter()
        .filter(|v| v.causality == c && v.ty == smc_fmu::model::VarType::Real)
        .map(|v| v.vr as u32)
        .collect()
}

struct Bench<'a> {
    f: &'a dl::Fmu,
    cb: Box<fmi2CallbackFunctions>,
}

impl<'a> Bench<'a> {
    fn new(f: &'a dl::Fmu) -> Self {
        Bench {
            f,
            cb: Box::new(callbacks()),
        }
    }
    /// Instantiated and initialized, with `params` set in initialization mode.
    fn instance(&self, params: &[(u32, f64)]) -> fmi2Component {
        let a = &self.f.api;
        unsafe {
            let c = self.f.instantiate(&*self.cb);
            assert!(!c.is_null());
            (a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0);
            (a.fmi2EnterInitializationMode)(c);
            for (vr, x) in params {
                assert_eq!((a.fmi2SetReal)(c, vr, 1, x), fmi2OK);
            }
            assert_eq!((a.fmi2ExitInitializationMode)(c), fmi2OK);
            c
        }
    }
}

/// Fastest of `reps` timings of `f`, in ns per `per` operations.
fn best(reps: usize, per: usize, mut f: impl FnMut()) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_nanos() as f64 / per as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// The inputs every measurement sets: for the controllers a measurement off the
/// reference; for the plant zero torque, so that it keeps spinning freely (a constant
/// torque would spin it up without bound over a long measurement).
fn input_values(id: &str, n: usize) -> Vec<f64> {
    if id == "SphericalMotor" {
        vec![0.0; n]
    } else {
        (0..n).map(|k| 0.3 + 0.01 * k as f64).collect()
    }
}

fn heap_in_use() -> usize {
    unsafe { libc::mallinfo2().uordblks }
}

/// Closed loop plant + controller for `n` steps of 1 ms through the C ABI.
fn closed_loop(plant: &Bench, ctrl: &Bench, n: usize) {
    let (pa, ca) = (&plant.f.api, &ctrl.f.api);
    let meas = ["q[1]", "q[2]", "q[3]", "dq[1]", "dq[2]", "dq[3]"];
    let (p_out, c_in) = (vrs("SphericalMotor", &meas), vrs(&ctrl.f.id, &meas));
    let (c_out, p_in) = (
        vrs(&ctrl.f.id, &["tau[1]", "tau[2]", "tau[3]"]),
        vrs("SphericalMotor", &["tau[1]", "tau[2]", "tau[3]"]),
    );
    let p = plant.instance(&[]);
    let c = ctrl.instance(&[]);
    let (mut y, mut u) = ([0.0f64; 6], [0.0f64; 3]);
    unsafe {
        for k in 0..n {
            let t = k as f64 * 1e-3;
            (pa.fmi2GetReal)(p, p_out.as_ptr(), 6, y.as_mut_ptr());
            (ca.fmi2SetReal)(c, c_in.as_ptr(), 6, y.as_ptr());
            (ca.fmi2GetReal)(c, c_out.as_ptr(), 3, u.as_mut_ptr());
            (pa.fmi2SetReal)(p, p_in.as_ptr(), 3, u.as_ptr());
            (pa.fmi2DoStep)(p, t, 1e-3, 1);
            (ca.fmi2DoStep)(c, t, 1e-3, 1);
        }
        black_box(y);
        (pa.fmi2FreeInstance)(p);
        (ca.fmi2FreeInstance)(c);
    }
}

/// fmi2DoStep of the plant and the full step of SMC, on the library in the FMUs (built
/// against glibc 2.17 by cargo-zigbuild) and on the host's own build of the same source
/// (target/release/libsmc_fmu.so), repetitions interleaved.
fn builds_compared() -> Vec<(&'static str, &'static str, f64, f64)> {
    let native = dl::fmu_dir()
        .parent()
        .unwrap()
        .join("release/libsmc_fmu.so");
    let mut out = Vec::new();
    for id in ["SphericalMotor", "SMC"] {
        let libs = [dl::Fmu::load(id), dl::Fmu::load_replaced(id, &native)];
        let inputs = of_causality(id, Causality::Input);
        let outputs = of_causality(id, Causality::Output);
        let xin = input_values(id, inputs.len());
        let steps = 20_000;
        let mut best_of = [f64::INFINITY; 2];
        for _ in 0..7 {
            for (k, f) in libs.iter().enumerate() {
                let b = Bench::new(f);
                let a = &f.api;
                let c = b.instance(&[]);
                let mut xout = vec![0.0f64; outputs.len()];
                let ns = best(1, steps, || unsafe {
                    for k in 0..steps {
                        if id != "SphericalMotor" {
                            (a.fmi2SetReal)(c, inputs.as_ptr(), inputs.len(), xin.as_ptr());
                            (a.fmi2GetReal)(c, outputs.as_ptr(), outputs.len(), xout.as_mut_ptr());
                        }
                        (a.fmi2DoStep)(c, k as f64 * 1e-3, 1e-3, 1);
                    }
                });
                unsafe { (a.fmi2FreeInstance)(c) };
                best_of[k] = best_of[k].min(ns);
            }
        }
        let what = if id == "SphericalMotor" {
            "fmi2DoStep"
        } else {
            "set + get + doStep"
        };
        out.push((id, what, best_of[0], best_of[1]));
    }
    out
}

/// The registry lookup alone (as every exported call makes it), and the cheapest call.
fn handle_check(b: &Bench) -> (f64, f64) {
    use smc_fmu::fmi::handles::Registry;
    static REGISTRY: Registry<u64, 1024> = Registry::new();
    let handles: Vec<u64> = (0..64)
        .map(|k| REGISTRY.insert(Box::new(k), 0).unwrap())
        .collect();
    let n = 1_000_000;
    let lookup = best(7, n, || {
        let mut sum = 0u64;
        for k in 0..n {
            let h = black_box(handles[k & 63]);
            sum += unsafe { REGISTRY.get(h) }.map_or(0, |v| *v);
        }
        black_box(sum);
    });
    handles.into_iter().for_each(|h| drop(REGISTRY.remove(h)));
    let c = b.instance(&[]);
    let a = &b.f.api;
    let cheapest = best(7, n, || unsafe {
        for _ in 0..n {
            (a.fmi2GetReal)(black_box(c), std::ptr::null(), 0, null_mut());
        }
    });
    unsafe { (a.fmi2FreeInstance)(c) };
    (lookup, cheapest)
}

/// Instructions per pass of each hot path (examples/paths under callgrind: the count of N
/// passes minus that of none, over N). Counts repeat exactly, whatever the machine is doing.
/// `library`: another build's libsmc_fmu.so in the packaged FMUs' place.
fn instruction_counts(library: Option<&std::path::Path>) -> Vec<String> {
    let exe = dl::fmu_dir()
        .parent()
        .unwrap()
        .join("release/examples/paths");
    let count = |path: &str, n: usize| -> Option<u64> {
        let mut c = std::process::Command::new("valgrind");
        c.args(["--tool=callgrind", "--callgrind-out-file=/dev/null"])
            .arg(&exe)
            .args([path, &n.to_string()]);
        if let Some(lib) = library {
            c.env("SMC_FMU_LIBRARY", lib);
        }
        let out = c.output().ok()?;
        let text = String::from_utf8_lossy(&out.stderr);
        let at = text.find("Collected : ")? + "Collected : ".len();
        text[at..].split_whitespace().next()?.parse().ok()
    };
    let mut lines = vec![
        "| path (packaged library, callgrind) | instructions per pass |".to_string(),
        "|---|---|".to_string(),
    ];
    let n = 1000;
    for (path, what) in [
        ("plant-step", "SphericalMotor fmi2DoStep, h = 1 ms"),
        ("smc-step", "SMC full step (SetReal 6, GetReal 3, doStep)"),
        (
            "fuzzy-step",
            "FuzzySMC full step (SetReal 6, GetReal 3, doStep)",
        ),
        ("set-real-6", "fmi2SetReal of 6 inputs (SMC)"),
    ] {
        match (count(path, n), count(path, 0)) {
            (Some(a), Some(b)) => lines.push(format!("| {what} | {} |", (a - b) / n as u64)),
            _ => lines.push(format!("| {what} | not measured: needs valgrind and `cargo build --release --example paths` (scripts/bench.sh) |")),
        }
    }
    lines
}

/// The numbers of a table row whose first cell starts with `first`.
fn row(md: &str, first: &str) -> Vec<f64> {
    md.lines()
        .find(|l| l.starts_with(&format!("| {first}")))
        .map(|l| {
            l.split('|')
                .skip(2)
                .filter_map(|c| c.trim().parse().ok())
                .collect()
        })
        .unwrap_or_default()
}

/// " of <CPU model> at <MHz> MHz" from /proc/cpuinfo, where there is one: times are
/// only comparable on the same kind of machine.
fn cpu() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |name: &str| {
        info.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split(':').nth(1))
            .map(|v| v.trim().to_string())
    };
    match (field("model name"), field("cpu MHz")) {
        (Some(m), Some(f)) => format!(" of {m} at {f} MHz"),
        (Some(m), None) => format!(" of {m}"),
        _ => String::new(),
    }
}

/// The targets the interleaved comparison with the baseline (`targets::report`) does not
/// carry, against this run: one verdict per target, by one method each.
fn targets_met(md: &str) -> Vec<String> {
    let verdict = |ok: bool| if ok { "met" } else { "NOT met" };
    let mut out = vec![
        "| target the reference VM's table does not carry | measured | limit | verdict |"
            .to_string(),
        "|---|---|---|---|".to_string(),
    ];
    let mut push = |what: &str, x: f64, unit: &str, limit: f64| {
        out.push(format!(
            "| {what} | {x:.2} {unit} | {limit} {unit} | {} |",
            verdict(x <= limit)
        ));
    };
    for c in ["SMC", "SaturationSMC", "PDParallelSMC", "FuzzySMC"] {
        push(
            &format!("{c} fmi2DoStep"),
            row(md, &format!("{c} |"))[0],
            "ns",
            100.0,
        );
    }
    push(
        "handle check per call",
        row(md, "registry lookup")[0],
        "ns",
        5.0,
    );
    let per_step: Vec<f64> = [1000, 2000, 4000, 8000, 16000]
        .iter()
        .map(|n| row(md, &format!("{n} steps |"))[0])
        .collect();
    let spread = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        100.0 * (hi / lo - 1.0)
    };
    out.push(String::new());
    out.push(format!(
        "Cost per step of the closed loop from 1,000 to 16,000 steps: highest / lowest - 1 = {:.1}%.",
        spread(&per_step)
    ));
    let per_instance: Vec<f64> = [1, 10, 100, 1000]
        .iter()
        .map(|n| row(md, &format!("{n} instances |"))[0])
        .collect();
    out.push(format!(
        "Cost per instance-step from 1 to 1,000 plant instances: highest / lowest - 1 = {:.1}%.",
        spread(&per_instance)
    ));
    out
}

fn main() {
    let fmus: Vec<dl::Fmu> = dl::ALL.iter().map(|id| dl::Fmu::load(id)).collect();
    let benches: Vec<Bench> = fmus.iter().map(Bench::new).collect();
    let mut md = String::new();
    let mut line = |s: String| {
        println!("{s}");
        md.push_str(&s);
        md.push('\n');
    };
    line("| FMU | doStep h = 1 ms [ns] | set inputs + get outputs + doStep [ns] | SetReal all inputs [ns] | GetReal all outputs [ns] | instantiate + initialize + free [ns] | heap per instance [bytes] |".into());
    line("|---|---|---|---|---|---|---|".into());
    let steps = 20_000;
    for b in &benches {
        let id = b.f.id.as_str();
        let a = &b.f.api;
        let inputs = of_causality(id, Causality::Input);
        let outputs = of_causality(id, Causality::Output);
        // A moving, well-conditioned state: the plant spinning freely, the controllers
        // fed a measurement off the reference.
        let params: Vec<(u32, f64)> = if id == "SphericalMotor" {
            vrs(id, &["dq0[1]", "dq0[2]", "dq0[3]"])
                .into_iter()
                .zip([0.5, -0.3, 0.8])
                .collect()
        } else {
            vec![]
        };
        let xin = input_values(id, inputs.len());
        let mut xout = vec![0.0f64; outputs.len()];
        // Each repetition on a fresh instance made outside the timed loop.
        let timed = |run: &mut dyn FnMut(fmi2Component)| {
            (0..7)
                .map(|_| {
                    let c = b.instance(&params);
                    let t = Instant::now();
                    run(c);
                    let ns = t.elapsed().as_nanos() as f64 / steps as f64;
                    unsafe { (a.fmi2FreeInstance)(c) };
                    ns
                })
                .fold(f64::INFINITY, f64::min)
        };
        let do_step = timed(&mut |c| unsafe {
            (a.fmi2SetReal)(c, inputs.as_ptr(), inputs.len(), xin.as_ptr());
            for k in 0..steps {
                (a.fmi2DoStep)(c, k as f64 * 1e-3, 1e-3, 1);
            }
        });
        let full_step = timed(&mut |c| unsafe {
            for k in 0..steps {
                (a.fmi2SetReal)(c, inputs.as_ptr(), inputs.len(), xin.as_ptr());
                (a.fmi2GetReal)(c, outputs.as_ptr(), outputs.len(), xout.as_mut_ptr());
                (a.fmi2DoStep)(c, k as f64 * 1e-3, 1e-3, 1);
            }
        });
        let lifecycle = best(5, 2000, || unsafe {
            for _ in 0..2000 {
                let c = b.instance(&params);
                (a.fmi2FreeInstance)(c);
            }
        });
        let c = b.instance(&params);
        let set = best(5, steps, || unsafe {
            for _ in 0..steps {
                (a.fmi2SetReal)(c, inputs.as_ptr(), inputs.len(), xin.as_ptr());
            }
        });
        let get = best(5, steps, || unsafe {
            for _ in 0..steps {
                // A set first, so that the outputs are really recomputed.
                (a.fmi2SetReal)(c, inputs.as_ptr(), 1, xin.as_ptr());
                (a.fmi2GetReal)(c, outputs.as_ptr(), outputs.len(), xout.as_mut_ptr());
            }
        }) - set / inputs.len() as f64;
        unsafe { (a.fmi2FreeInstance)(c) };
        let n = 1000;
        let before = heap_in_use();
        let many: Vec<fmi2Component> = (0..n).map(|_| b.instance(&params)).collect();
        let per_instance = (heap_in_use() - before) / n;
        many.into_iter()
            .for_each(|c| unsafe { (a.fmi2FreeInstance)(c) });
        line(format!("| {id} | {do_step:.0} | {full_step:.0} | {set:.0} | {get:.0} | {lifecycle:.0} | {per_instance} |"));
    }

    line(String::new());
    line("| closed loop, 8 s at 1 ms through the C ABI | time [ms] |".into());
    line("|---|---|".into());
    for ctrl in benches[1..].iter().filter(|b| dl::is_controller(&b.f.id)) {
        let ms = best(10, 1, || closed_loop(&benches[0], ctrl, 8000)) / 1e6;
        line(format!("| SphericalMotor + {} | {ms:.2} |", ctrl.f.id));
    }

    line(String::new());
    line("| closed loop SphericalMotor + FuzzySMC: steps | ns per step |".into());
    line("|---|---|".into());
    for n in [1000, 2000, 4000, 8000, 16000] {
        let ns = best(5, n, || closed_loop(&benches[0], &benches[4], n));
        line(format!("| {n} steps | {ns:.0} |"));
    }

    line(String::new());
    line(
        "| SphericalMotor instances stepped in turn, 200 steps each | ns per instance-step |"
            .into(),
    );
    line("|---|---|".into());
    let a = &benches[0].f.api;
    let dq0 = vrs("SphericalMotor", &["dq0[1]"])[0];
    for count in [1, 10, 100, 1000] {
        let cs: Vec<fmi2Component> = (0..count)
            .map(|k| benches[0].instance(&[(dq0, 0.1 + k as f64 * 1e-3)]))
            .collect();
        let mut k = 0usize;
        let ns = best(3, count * 200, || unsafe {
            for _ in 0..200 {
                for &c in &cs {
                    (a.fmi2DoStep)(c, k as f64 * 1e-3, 1e-3, 1);
                }
                k += 1;
            }
        });
        cs.into_iter()
            .for_each(|c| unsafe { (a.fmi2FreeInstance)(c) });
        line(format!("| {count} instances | {ns:.0} |"));
    }
    line(String::new());
    line("| portable linux64 build (in the FMUs) vs a native build | portable [ns] | native [ns] | portable / native |".into());
    line("|---|---|---|---|".into());
    for (id, what, p, n) in builds_compared() {
        line(format!("| {id} {what} | {p:.0} | {n:.0} | {:.3} |", p / n));
    }

    line(String::new());
    line("| handle check | ns |".into());
    line("|---|---|".into());
    let (lookup, cheapest) = handle_check(&benches[1]);
    line(format!(
        "| registry lookup of a live handle (the check every call makes) | {lookup:.2} |"
    ));
    line(format!(
        "| cheapest call, fmi2GetReal of 0 values through dlsym (SMC) | {cheapest:.2} |"
    ));
    line(String::new());
    line(format!(
        "The handle check is {:.0}% of the cheapest call.",
        100.0 * lookup / cheapest
    ));
    line(String::new());
    for l in instruction_counts(None) {
        line(l);
    }
    line(String::new());
    let baseline = std::env::var_os("SMC_FMU_BASELINE").map(std::path::PathBuf::from);
    for l in compare::report(baseline.as_deref()) {
        line(l);
    }
    line(String::new());
    let slp = std::env::var_os("SMC_FMU_SLP_LIBRARY").map(std::path::PathBuf::from);
    for l in compare::slp_report(slp.as_deref()) {
        line(l);
    }
    line(String::new());
    for t in targets_met(&md.clone()) {
        println!("{t}");
        md.push_str(&t);
        md.push('\n');
    }
    let mut out = String::new();
    writeln!(
        out,
        "Measured by `cargo bench` (benches/fmu_abi.rs) on {} core(s){}.\n",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
        cpu()
    )
    .unwrap();
    out.push_str(&md);
    std::fs::write(
        dl::fmu_dir().parent().unwrap().join("bench-results.md"),
        out,
    )
    .unwrap();
}
