//! The hostile importer: every packaged FMU's shared library dlopened and called the way
//! careless or malicious importers call it, through FMI 2.0 and (groups "fmi3 ...") FMI 3.0.
//! Each case must give the status the standard requires and exactly one logged message,
//! and never crash. A summary of the
//! cases goes to target/hostile-summary.txt (scripts/test.sh prints it).

mod common;
#[path = "hostile/fmi3.rs"]
mod fmi3;
#[path = "hostile/fmi3_me.rs"]
mod fmi3_me;
#[path = "hostile/fmi3_standard.rs"]
mod fmi3_standard;
#[path = "hostile/handles.rs"]
mod handles;
#[path = "hostile/model_exchange.rs"]
mod model_exchange;
#[path = "hostile/review.rs"]
mod review;
#[path = "hostile/review4.rs"]
mod review4;
#[path = "hostile/sequence.rs"]
mod sequence;
#[path = "hostile/standard.rs"]
mod standard;
#[path = "hostile/states.rs"]
mod states;
#[path = "hostile/support.rs"]
mod support;
#[path = "hostile/threads.rs"]
mod threads;
#[path = "hostile/values.rs"]
mod values;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The groups, each run in a child process of its own so that a crash (a signal) or a
/// hang is counted for its group instead of ending the suite.
const GROUPS: &[(&str, fn())] = &[
    ("call sequence", sequence::every_function_in_every_state),
    ("NULL pointers", sequence::null_instance_and_null_arrays),
    (
        "value references and types",
        sequence::unknown_value_references_and_wrong_types,
    ),
    ("NaN, Inf and huge values", values::nan_inf_and_huge_values),
    ("non-finite results", values::no_non_finite_result_with_ok),
    (
        "time limits",
        values::every_call_returns_at_extreme_times_and_steps,
    ),
    ("singularity", values::the_singularity_is_never_stepped_over),
    (
        "deserialization",
        states::deserialize_refuses_truncated_flipped_foreign_and_random_buffers,
    ),
    ("stale FMU states", states::stale_state_handles_are_refused),
    (
        "GUIDs",
        handles::each_library_instantiates_only_its_own_model,
    ),
    (
        "stale instances",
        handles::stale_instance_handles_are_refused,
    ),
    (
        "RTLD_GLOBAL",
        handles::libraries_loaded_global_know_their_own_name,
    ),
    (
        "full handle tables",
        handles::full_handle_tables_refuse_with_a_message,
    ),
    (
        "threads",
        threads::eight_threads_give_the_single_threaded_results,
    ),
    (
        "ME call sequence",
        model_exchange::every_function_in_every_me_state,
    ),
    (
        "ME interfaces, NULLs, sizes and values",
        model_exchange::wrong_interface_null_arrays_sizes_and_values,
    ),
    ("fmi3 call sequence", fmi3::every_function_in_every_state),
    (
        "fmi3 NULL pointers and refused instantiation",
        fmi3::null_instance_null_arrays_and_refused_instantiation,
    ),
    (
        "fmi3 value references, types and array sizes",
        fmi3::value_references_types_and_array_sizes,
    ),
    ("fmi3 bad values and times", fmi3::bad_values_and_times),
    ("fmi3 stale handles", fmi3::stale_handles_are_refused),
    ("fmi3 state bytes", fmi3::state_bytes_from_both_versions),
    (
        "ME stops at the singularity",
        review::model_exchange_stops_at_the_singularity,
    ),
    (
        "crafted and cross-interface states",
        review::crafted_and_cross_interface_states_are_refused,
    ),
    ("SetReal on a state", review::set_real_on_a_continuous_state),
    (
        "fmi3 early return",
        review::fmi3_step_that_stops_returns_early,
    ),
    (
        "fmi3 dependencies, names, nValues",
        review::fmi3_initial_dependencies_names_and_n_values,
    ),
    (
        "ME outputs near the singularity",
        review4::outputs_near_the_singularity,
    ),
    ("fmi3 loggingOn = false", review4::logging_off_calls_nothing),
    ("ME time bounds", review4::model_exchange_time_bounds),
    (
        "fmi3 states set in Event Mode",
        review4::states_set_in_event_mode,
    ),
    (
        "fmi3 start values in Instantiated",
        review4::start_values_in_instantiated,
    ),
    (
        "fmi3 EvaluateDiscreteStates",
        review4::evaluate_discrete_states_is_ignored,
    ),
    (
        "unused hold intervals serialize",
        review4::unused_hold_intervals_serialize,
    ),
    (
        "fmi3 time dependencies",
        review4::time_among_the_dependencies,
    ),
    ("no zero tables", review4::libraries_hold_no_zero_tables),
    (
        "fmi3 ME call sequence",
        fmi3_me::every_function_in_every_me_state,
    ),
    (
        "fmi3 ME interfaces, NULLs, sizes and values",
        fmi3_me::wrong_interface_null_arrays_sizes_and_values,
    ),
];

/// A whole group may take this long before it counts as hung.
const GROUP_LIMIT: Duration = Duration::from_secs(300);

/// Child: runs one group, prints "RESULT <cases> <wrong>" and the wrong cases, and exits
/// (which also ends any thread left hanging by a timed-out case).
fn run_child(name: &str) -> ! {
    let Some((_, group)) = GROUPS.iter().find(|(n, _)| *n == name) else {
        eprintln!("no group '{name}'");
        std::process::exit(2);
    };
    let panicked = std::panic::catch_unwind(group).is_err();
    let (cases, wrong) = support::outcome();
    for w in &wrong {
        println!("WRONG {w}");
    }
    println!("RESULT {cases} {}", wrong.len() + panicked as usize);
    std::process::exit(if wrong.is_empty() && !panicked { 0 } else { 1 });
}

struct GroupResult {
    cases: usize,
    wrong: usize,
    crashed: bool,
    hung: bool,
}

fn run_parent_group(name: &str) -> GroupResult {
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--group", name])
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn the hostile child");
    let stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || std::io::read_to_string(stdout).unwrap_or_default());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > GROUP_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = reader.join().unwrap();
    for line in out.lines().filter(|l| l.starts_with("WRONG ")) {
        println!("  {name}: {}", &line[6..]);
    }
    let result = out.lines().find_map(|l| l.strip_prefix("RESULT "));
    let (cases, wrong) = result
        .and_then(|r| {
            let mut it = r.split(' ').map(|x| x.parse::<usize>().ok());
            Some((it.next()??, it.next()??))
        })
        .unwrap_or((0, 0));
    // A crash: the child died without reporting (a signal, an abort, a foreign exception).
    let crashed = status.is_some() && result.is_none();
    if crashed {
        println!(
            "  {name}: the child process crashed ({:?})",
            status.unwrap()
        );
    }
    GroupResult {
        cases,
        wrong,
        crashed,
        hung: status.is_none(),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--group") {
        run_child(&args[i + 1]);
    }
    if args.iter().any(|a| a == "--list") {
        return; // cargo test -- --list: no tests with names to list
    }
    let mut lines = Vec::new();
    let (mut passed, mut failed) = (0, 0);
    for (name, _) in GROUPS {
        let r = run_parent_group(name);
        let line = format!(
            "hostile {name}: {} cases, {} crashes, {} hangs, {} wrong",
            r.cases, r.crashed as usize, r.hung as usize, r.wrong
        );
        println!("{line}");
        lines.push(line);
        if r.crashed || r.hung || r.wrong > 0 || r.cases == 0 {
            failed += 1;
        } else {
            passed += 1;
        }
    }
    let path = common::dl::fmu_dir()
        .parent()
        .unwrap()
        .join("hostile-summary.txt");
    let _ = std::fs::write(&path, lines.join("\n") + "\n");
    println!("hostile groups: {passed} passed, {failed} failed");
    if failed > 0 {
        std::process::exit(1);
    }
}
