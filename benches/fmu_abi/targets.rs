//! The performance targets, and the same targets carried over to the machine that
//! runs the benchmark: they are absolute limits on a reference VM, beside what the
//! baseline a76c471 took there, so a limit is also a ratio to the baseline, which a run
//! that measures both builds can check on any machine.

/// One of the performance limits (set on a reference VM, where a76c471 was timed).
#[derive(Clone, Copy)]
pub struct Target {
    /// The path, as the before/now table names it.
    pub what: &'static str,
    pub unit: &'static str,
    pub limit: f64,
    /// What a76c471 took on the reference VM, where it was timed there.
    pub issue_before: Option<f64>,
}

const fn target(
    what: &'static str,
    unit: &'static str,
    limit: f64,
    issue_before: Option<f64>,
) -> Target {
    Target {
        what,
        unit,
        limit,
        issue_before,
    }
}

/// In the order the before/now table measures them: the plant, the four controllers'
/// full steps (SMC, SaturationSMC, PDParallelSMC, FuzzySMC), SetReal of 6, the closed
/// loops with SMC and FuzzySMC.
pub const TARGETS: [Target; 8] = [
    target(
        "SphericalMotor fmi2DoStep, h = 1 ms",
        "ns",
        550.0,
        Some(790.0),
    ),
    target(
        "SMC full step (set inputs + get outputs + doStep)",
        "ns",
        100.0,
        Some(175.0),
    ),
    target(
        "SaturationSMC full step (set inputs + get outputs + doStep)",
        "ns",
        100.0,
        None,
    ),
    target(
        "PDParallelSMC full step (set inputs + get outputs + doStep)",
        "ns",
        100.0,
        None,
    ),
    target(
        "FuzzySMC full step (set inputs + get outputs + doStep)",
        "ns",
        300.0,
        Some(735.0),
    ),
    target("fmi2SetReal of 6 inputs (SMC)", "ns", 15.0, Some(36.0)),
    target(
        "closed loop SphericalMotor + SMC, 8 s at 1 ms",
        "ms",
        5.5,
        None,
    ),
    target(
        "closed loop SphericalMotor + FuzzySMC, 8 s at 1 ms",
        "ms",
        7.5,
        None,
    ),
];

/// Each target scaled by how much slower or faster the baseline runs here than on the
/// issue's VM: per path where the issue timed the baseline on it, else by the geometric
/// mean of those paths' factors. `measured`: (target, now, baseline), one run.
pub fn scaled_targets(measured: &[(Target, f64, f64)], rev: &str) -> Vec<String> {
    let factors: Vec<f64> = measured
        .iter()
        .filter_map(|(t, _, b)| t.issue_before.map(|i| b / i))
        .collect();
    if factors.is_empty() {
        return Vec::new();
    }
    let machine = (factors.iter().map(|f| f.ln()).sum::<f64>() / factors.len() as f64).exp();
    let mut out = vec![
        format!("| target, carried to this machine by {rev}'s speed here | {rev} on the reference VM | {rev} here | limit there | limit here | now | verdict |"),
        "|---|---|---|---|---|---|---|".into(),
    ];
    for (t, n, b) in measured {
        let (factor, there) = match t.issue_before {
            Some(i) => (b / i, format!("{i} {}", t.unit)),
            None => (machine, "not given".into()),
        };
        let here = t.limit * factor;
        out.push(format!(
            "| {} | {there} | {b:.2} {u} | {} {u} | {here:.2} {u} | {n:.2} {u} | {} |",
            t.what,
            t.limit,
            if *n <= here { "met" } else { "NOT met" },
            u = t.unit,
        ));
    }
    out.push(String::new());
    out.push(format!(
        "{rev} runs here at {machine:.2} times its time on the reference VM (geometric mean over the {} paths timed there); a path not timed there is carried over by that factor.",
        factors.len()
    ));
    out
}
