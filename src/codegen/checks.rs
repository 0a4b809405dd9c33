//! The checks that keep code and XML in agreement, and the checked model they produce:
//! one `Var` per ScalarVariable and the direct dependencies of the outputs. Included by
//! build.rs; a check that fails ends the build with the file and the reason.

use super::description::{Fmi, Kind};
use std::collections::HashSet;

/// Log categories the FMI layer writes to; every model must declare them.
const REQUIRED_CATEGORIES: [&str; 6] = [
    "logEvents",
    "logCalls",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
];

pub fn fail(file: &str, msg: String) -> ! {
    panic!("modelDescription/{file}: {msg}");
}

/// One checked ScalarVariable (value reference = position).
pub struct Var {
    pub name: String,
    /// The name without indices, and its 1-based indices (`R[1,3]` -> `R`, [1, 3]).
    pub base: String,
    pub idx: Vec<usize>,
    /// "Real", "Integer", "Boolean".
    pub ty: &'static str,
    /// As in the XML ("parameter", ...), and as the Rust enum variant ("Parameter", ...).
    pub causality: String,
    pub causality_rs: &'static str,
    pub variability: String,
    pub variability_rs: &'static str,
    pub initial: Option<String>,
    /// The start attribute as written, if any, and its value as f64.
    pub start: Option<String>,
    pub start_value: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub unit: String,
    pub description: String,
    /// 0-based position of the state this variable is the derivative of.
    pub derivative: Option<usize>,
}

/// FMI 2.0: "if no variable is defined as independent, it is implicitly present with name =
/// time and unit = s". The sources leave it implicit (libcosim's FMI Library logged an
/// error for an explicit one without start, in the engine test); FMI 3.0, where the
/// independent variable must be declared, gets it after the source's variables.
fn implicit_time(units: &HashSet<&str>) -> Var {
    Var {
        name: "time".into(),
        base: "time".into(),
        idx: Vec::new(),
        ty: "Real",
        causality: "independent".into(),
        causality_rs: "Independent",
        variability: "continuous".into(),
        variability_rs: "Continuous",
        initial: None,
        start: None,
        start_value: 0.0,
        min: None,
        max: None,
        unit: if units.contains("s") {
            "s".into()
        } else {
            String::new()
        },
        description: "Simulation time: the current communication point".into(),
        derivative: None,
    }
}

/// A model whose XML passed every check.
pub struct Checked {
    pub md: Fmi,
    /// The source's variables, then the implicit `time`.
    pub vars: Vec<Var>,
    pub structure: Structure,
    /// Model Exchange: the variables (0-based positions) that are the event indicators.
    pub event_indicators: Vec<usize>,
    /// The outputs and state derivatives that depend on time directly (the FMI 3.0
    /// description lists time among their dependencies).
    pub depends_on_time: Vec<usize>,
}

impl Checked {
    /// Per output, the inputs it depends on directly (the Co-Simulation view: states are
    /// not knowns there).
    pub fn feedthrough(&self) -> Vec<(usize, Vec<usize>)> {
        let inputs = |d: &Vec<usize>| {
            d.iter()
                .copied()
                .filter(|&k| self.vars[k].causality == "input")
                .collect()
        };
        self.structure
            .outputs
            .iter()
            .map(|(o, d)| (*o, inputs(d)))
            .collect()
    }
}

fn causality_rs(file: &str, name: &str, c: &str) -> &'static str {
    match c {
        "parameter" => "Parameter",
        "calculatedParameter" => "CalculatedParameter",
        "input" => "Input",
        "output" => "Output",
        "local" => "Local",
        "independent" => "Independent",
        c => fail(file, format!("'{name}': unknown causality '{c}'")),
    }
}

fn variability_rs(file: &str, name: &str, v: &str) -> &'static str {
    match v {
        "constant" => "Constant",
        "fixed" => "Fixed",
        "tunable" => "Tunable",
        "discrete" => "Discrete",
        "continuous" => "Continuous",
        v => fail(file, format!("'{name}': unknown variability '{v}'")),
    }
}

/// Splits a structured name `q[2]` / `R[1,3]` into base name and 1-based indices.
fn split_name(file: &str, name: &str) -> (String, Vec<usize>) {
    match name.find('[') {
        None => (name.to_string(), Vec::new()),
        Some(p) => {
            let inner = name[p + 1..]
                .strip_suffix(']')
                .unwrap_or_else(|| fail(file, format!("malformed array name '{name}'")));
            let idx = inner
                .split(',')
                .map(|t| {
                    t.trim()
                        .parse::<usize>()
                        .unwrap_or_else(|_| fail(file, format!("malformed index in '{name}'")))
                })
                .collect();
            (name[..p].to_string(), idx)
        }
    }
}

fn start_value(file: &str, name: &str, ty: &str, start: &str) -> f64 {
    match ty {
        "Boolean" => match start {
            "true" | "1" => 1.0,
            "false" | "0" => 0.0,
            s => fail(file, format!("'{name}': bad Boolean start '{s}'")),
        },
        "Integer" => start
            .parse::<i32>()
            .map(f64::from)
            .unwrap_or_else(|_| fail(file, format!("'{name}': bad Integer start '{start}'"))),
        _ => start
            .parse::<f64>()
            .unwrap_or_else(|_| fail(file, format!("'{name}': bad Real start '{start}'"))),
    }
}

/// Checks the model-level attributes: version, names, interface flags, log categories.
fn check_header(file: &str, stem: &str, md: &Fmi) {
    let id = &md.co_simulation.model_identifier;
    if md.fmi_version != "2.0" {
        fail(file, "fmiVersion must be 2.0".into());
    }
    if *id != stem || md.model_name != stem {
        let msg = format!(
            "modelIdentifier '{id}' and modelName '{}' must equal the file name",
            md.model_name
        );
        fail(file, msg);
    }
    check_authorship(file, md);
    check_model_exchange(file, md);
    let cs = &md.co_simulation;
    if !cs.can_get_and_set_fmu_state || !cs.can_serialize_fmu_state {
        fail(file, "the FMI layer implements FMU state: declare canGetAndSetFMUstate and canSerializeFMUstate".into());
    }
    if cs.provides_directional_derivative
        || cs.can_interpolate_inputs
        || cs.max_output_derivative_order != 0
        || cs.can_run_asynchronuously
    {
        fail(file, "directional derivatives, input interpolation, output derivatives and asynchronous steps are not supported: their flags must be false/0".into());
    }
    for req in REQUIRED_CATEGORIES {
        if !md.log_categories.categories.iter().any(|c| c.name == req) {
            fail(file, format!("LogCategories must declare '{req}'"));
        }
    }
}

/// Author, copyright, license, version and generation tool: the crate's (Cargo.toml and
/// LICENSE), so that an FMU says who made it, under which license, and from which release.
fn check_authorship(file: &str, md: &Fmi) {
    let version = env!("CARGO_PKG_VERSION");
    let want = [
        ("version", md.version.as_str(), version.to_string()),
        ("author", md.author.as_str(), author().to_string()),
        ("copyright", md.copyright.as_str(), copyright().to_string()),
        (
            "license",
            md.license.as_str(),
            format!(
                "{} (see {})",
                env!("CARGO_PKG_LICENSE"),
                crate::layout::LICENSE_2
            ),
        ),
        (
            "generationTool",
            md.generation_tool.as_str(),
            format!("smc-fmu {version}"),
        ),
    ];
    for (attr, got, want) in want {
        if got != want {
            fail(
                file,
                format!(
                    "{attr}=\"{got}\" must be \"{want}\" (the crate's, see Cargo.toml and LICENSE)"
                ),
            );
        }
    }
}

/// LICENSE's copyright line ("Copyright (c) <year> <holder>").
pub fn copyright() -> &'static str {
    let line = include_str!("../../LICENSE")
        .lines()
        .find(|l| l.starts_with("Copyright"));
    line.expect("LICENSE has a Copyright line")
}

/// The copyright holder of LICENSE.
pub fn author() -> &'static str {
    copyright().splitn(4, ' ').nth(3).unwrap_or_default()
}

/// The ModelExchange element, where there is one: the same identifier as Co-Simulation, the
/// FMU-state functions the layer implements, nothing it does not.
fn check_model_exchange(file: &str, md: &Fmi) {
    let Some(me) = &md.model_exchange else {
        if md.number_of_event_indicators != 0 {
            fail(
                file,
                "event indicators are declared only with ModelExchange".into(),
            );
        }
        return;
    };
    if me.model_identifier != md.co_simulation.model_identifier {
        fail(
            file,
            "ModelExchange and CoSimulation must have the same modelIdentifier".into(),
        );
    }
    if !me.can_get_and_set_fmu_state || !me.can_serialize_fmu_state {
        fail(
            file,
            "ModelExchange: declare canGetAndSetFMUstate and canSerializeFMUstate".into(),
        );
    }
    if me.provides_directional_derivative || !me.completed_integrator_step_not_needed {
        fail(file, "ModelExchange: no directional derivatives, and completedIntegratorStepNotNeeded (the model has no step events)".into());
    }
}

/// The value references of one list of `<VendorAnnotations><Tool name="smc-fmu"><Interface>`.
fn annotated(
    md: &Fmi,
    list: impl Fn(&super::description::ToolInterface) -> &Vec<super::description::EventIndicator>,
) -> Vec<usize> {
    md.vendor_annotations
        .iter()
        .flat_map(|a| &a.tools)
        .filter(|t| t.name == "smc-fmu")
        .flat_map(|t| list(&t.interface))
        .map(|e| e.value_reference)
        .collect()
}

/// The event indicators named in `<VendorAnnotations><Tool name="smc-fmu">`: as many as
/// numberOfEventIndicators, each a continuous Real that is not an input or a parameter.
fn check_event_indicators(file: &str, md: &Fmi, vars: &[Var]) -> Vec<usize> {
    let listed = annotated(md, |i| &i.event_indicators);
    if listed.len() != md.number_of_event_indicators {
        fail(file, format!("numberOfEventIndicators = {}, but VendorAnnotations/Tool smc-fmu names {} EventIndicator variables", md.number_of_event_indicators, listed.len()));
    }
    for &vr in &listed {
        let ok = vars.get(vr).is_some_and(|v| {
            v.ty == "Real"
                && v.variability == "continuous"
                && matches!(v.causality.as_str(), "local" | "output")
        });
        if !ok {
            fail(
                file,
                format!(
                    "event indicator valueReference {vr} must be a continuous Real local or output"
                ),
            );
        }
    }
    listed
}

/// Checks one ScalarVariable at position `pos` and returns it.
fn check_var(
    file: &str,
    pos: usize,
    v: &super::description::ScalarVariable,
    units: &HashSet<&str>,
) -> Var {
    if v.value_reference as usize != pos {
        fail(file, format!("'{}' has valueReference {} but must be {pos}: value references are dense, in document order", v.name, v.value_reference));
    }
    let (ty, a) = match &v.kind {
        Kind::Real(a) => ("Real", a),
        Kind::Integer(a) => ("Integer", a),
        Kind::Boolean(a) => ("Boolean", a),
        Kind::String(_) => fail(
            file,
            format!(
                "'{}': String variables are not supported by the FMI layer",
                v.name
            ),
        ),
    };
    let causality = causality_rs(file, &v.name, &v.causality);
    let variability = variability_rs(file, &v.name, &v.variability);
    if (causality == "Parameter") != matches!(variability, "Fixed" | "Tunable")
        && causality != "CalculatedParameter"
    {
        fail(
            file,
            format!(
                "'{}': parameters must be fixed or tunable and only parameters may be",
                v.name
            ),
        );
    }
    if causality == "Independent"
        && (ty != "Real" || variability != "Continuous" || a.start.is_some())
    {
        fail(
            file,
            format!(
                "'{}': the independent variable is a continuous Real without start",
                v.name
            ),
        );
    }
    let needs_start = matches!(causality, "Parameter" | "Input") || variability == "Constant";
    if needs_start && a.start.is_none() {
        fail(file, format!("'{}' needs a start value", v.name));
    }
    if causality == "Output" && a.start.is_some() {
        fail(
            file,
            format!(
                "'{}': calculated outputs must not have a start value",
                v.name
            ),
        );
    }
    let value = start_value(file, &v.name, ty, a.start.as_deref().unwrap_or("0"));
    if a.min.is_some_and(|m| value < m) || a.max.is_some_and(|m| value > m) {
        fail(
            file,
            format!("'{}': start {value} is outside [min, max]", v.name),
        );
    }
    let unit = a.unit.clone().unwrap_or_default();
    if !unit.is_empty() && !units.contains(unit.as_str()) {
        fail(
            file,
            format!("'{}': unit '{unit}' is not in UnitDefinitions", v.name),
        );
    }
    let (base, idx) = split_name(file, &v.name);
    Var {
        name: v.name.clone(),
        base,
        idx,
        ty,
        causality: v.causality.clone(),
        causality_rs: causality,
        variability: v.variability.clone(),
        variability_rs: variability,
        initial: v.initial.clone(),
        start: a.start.clone(),
        derivative: a.derivative.map(|d| d.wrapping_sub(1)),
        start_value: value,
        min: a.min,
        max: a.max,
        unit,
        description: v.description.clone(),
    }
}

fn parse_indices(file: &str, s: &Option<String>, n: usize) -> Vec<usize> {
    let Some(s) = s else {
        fail(
            file,
            "every Unknown of ModelStructure/Outputs must say its dependencies (\"\" for none)"
                .into(),
        );
    };
    s.split_whitespace()
        .map(|t| match t.parse::<usize>() {
            Ok(i) if (1..=n).contains(&i) => i - 1,
            _ => fail(file, format!("dependency index '{t}' is not in 1..={n}")),
        })
        .collect()
}

/// What ModelStructure says, checked.
pub struct Structure {
    /// Per output (0-based position): the knowns it depends on directly (inputs, and in
    /// Model Exchange continuous states).
    pub outputs: Vec<(usize, Vec<usize>)>,
    /// Model Exchange: the continuous states and their derivatives, in Derivatives order.
    pub states: Vec<usize>,
    pub derivatives: Vec<usize>,
    /// Per derivative (same order): the knowns (inputs, states) it depends on.
    pub derivative_dependencies: Vec<Vec<usize>>,
    /// 0-based positions of the initial unknowns.
    pub initial_unknowns: Vec<usize>,
    /// Per initial unknown (same order): the knowns it depends on, None if the source
    /// does not say (it then depends on all of them).
    pub initial_dependencies: Vec<Option<Vec<usize>>>,
}

fn unknowns(u: &Option<super::description::Unknowns>) -> &[super::description::Unknown] {
    u.as_ref().map(|u| &u.unknowns[..]).unwrap_or_default()
}

/// Every output, in order, depending only on knowns: inputs, and states if `states` given.
fn check_outputs(file: &str, md: &Fmi, vars: &[Var], states: &[usize]) -> Vec<(usize, Vec<usize>)> {
    let n = vars.len();
    let outputs: Vec<usize> = (0..n).filter(|&i| vars[i].causality == "output").collect();
    let ms_out = unknowns(&md.model_structure.outputs);
    if ms_out.iter().map(|u| u.index - 1).collect::<Vec<_>>() != outputs {
        fail(
            file,
            "ModelStructure/Outputs must list every output, in order".into(),
        );
    }
    let known = |k: usize| vars[k].causality == "input" || states.contains(&k);
    ms_out
        .iter()
        .map(|u| {
            let d = parse_indices(file, &u.dependencies, n);
            if let Some(k) = d.iter().find(|&&k| !known(k)) {
                fail(file, format!("output index {} may depend directly only on inputs (and in Model Exchange on states), not on index {}", u.index, k + 1));
            }
            (u.index - 1, d)
        })
        .collect()
}

/// Model Exchange: Derivatives lists every variable with a `derivative` attribute, in
/// document order; each is the derivative of a continuous Real; they depend on knowns.
fn check_derivatives(
    file: &str,
    md: &Fmi,
    vars: &[Var],
) -> (Vec<usize>, Vec<usize>, Vec<Vec<usize>>) {
    let n = vars.len();
    let with: Vec<usize> = (0..n).filter(|&i| vars[i].derivative.is_some()).collect();
    let listed = unknowns(&md.model_structure.derivatives);
    if md.model_exchange.is_none() {
        if !with.is_empty() || !listed.is_empty() {
            fail(
                file,
                "derivatives are declared only with ModelExchange".into(),
            );
        }
        return (Vec::new(), Vec::new(), Vec::new());
    }
    if listed.iter().map(|u| u.index - 1).collect::<Vec<_>>() != with {
        fail(file, "ModelStructure/Derivatives must list every variable with a derivative attribute, in order".into());
    }
    let states: Vec<usize> = with.iter().map(|&i| vars[i].derivative.unwrap()).collect();
    let mut deps = Vec::new();
    for (&der, &x) in with.iter().zip(&states) {
        let ok = x < n && vars[x].ty == "Real" && vars[x].variability == "continuous";
        if !ok || vars[der].ty != "Real" || vars[der].variability != "continuous" {
            fail(
                file,
                format!(
                    "'{}' must be the derivative of a continuous Real, and be one",
                    vars[der].name
                ),
            );
        }
    }
    for u in listed {
        let d = parse_indices(file, &u.dependencies, n);
        deps.push(d.clone());
        if let Some(k) = d
            .iter()
            .find(|&&k| vars[k].causality != "input" && !states.contains(&k))
        {
            fail(
                file,
                format!(
                    "derivative index {} may depend only on inputs and states, not on index {}",
                    u.index,
                    k + 1
                ),
            );
        }
    }
    (states, with, deps)
}

/// InitialUnknowns: every calculated output and calculated parameter, and in Model
/// Exchange every state derivative and calculated state, in document order.
fn check_initial_unknowns(
    file: &str,
    md: &Fmi,
    vars: &[Var],
    me: &(Vec<usize>, Vec<usize>, Vec<Vec<usize>>),
) -> (Vec<usize>, Vec<Option<Vec<usize>>>) {
    let calculated = |v: &Var| v.initial.as_deref().unwrap_or("calculated") != "exact";
    let expected: Vec<usize> = (0..vars.len())
        .filter(|&i| {
            let v = &vars[i];
            (v.causality == "output" && calculated(v))
                || v.causality == "calculatedParameter"
                || me.1.contains(&i)
                || (me.0.contains(&i) && calculated(v))
        })
        .collect();
    let ms_init = unknowns(&md.model_structure.initial_unknowns);
    if ms_init.iter().map(|u| u.index - 1).collect::<Vec<_>>() != expected {
        fail(file, "ModelStructure/InitialUnknowns must list every calculated output, calculated parameter, state derivative and calculated state, in order".into());
    }
    let mut dependencies = Vec::new();
    for u in ms_init {
        let deps = u
            .dependencies
            .is_some()
            .then(|| parse_indices(file, &u.dependencies, vars.len()));
        for &d in deps.iter().flatten() {
            if !initial_known(&vars[d]) {
                fail(file, format!("initial unknown {} may depend only on inputs and exact parameters, not on index {}", u.index, d + 1));
            }
        }
        dependencies.push(deps);
    }
    (expected, dependencies)
}

/// What is known in Initialization Mode: inputs and parameters set exactly.
pub fn initial_known(v: &Var) -> bool {
    v.initial.as_deref() == Some("exact") || v.causality == "input"
}

/// ModelStructure must say exactly what the FMI 2.0 standard requires, in document order.
fn check_structure(file: &str, md: &Fmi, vars: &[Var]) -> Structure {
    let me = check_derivatives(file, md, vars);
    let (initial_unknowns, initial_dependencies) = check_initial_unknowns(file, md, vars, &me);
    Structure {
        outputs: check_outputs(file, md, vars, &me.0),
        initial_unknowns,
        initial_dependencies,
        states: me.0,
        derivatives: me.1,
        derivative_dependencies: me.2,
    }
}

/// Array elements (`q[1]`...) must be numbered 1..n in order, matrices full and row-major,
/// each array's value references consecutive (FMI 3.0 serializes arrays row-major, and its
/// arrays are these elements in this order).
fn check_arrays(file: &str, vars: &[Var]) {
    let mut seen = HashSet::new();
    let mut i = 0;
    while i < vars.len() {
        let base = &vars[i].base;
        if !seen.insert(base.clone()) {
            fail(
                file,
                format!("the elements of '{base}' must be consecutive"),
            );
        }
        let j = (i..vars.len())
            .find(|&k| vars[k].base != *base)
            .unwrap_or(vars.len());
        let group = &vars[i..j];
        let dims = group[0].idx.len();
        if dims > 2 || group.iter().any(|v| v.idx.len() != dims) {
            fail(
                file,
                format!("'{base}': at most two array dimensions, the same for every element"),
            );
        }
        if dims > 0 {
            let shape: Vec<usize> = (0..dims)
                .map(|d| group.iter().map(|v| v.idx[d]).max().unwrap())
                .collect();
            let expected = row_major(&shape);
            if group.iter().map(|v| v.idx.clone()).collect::<Vec<_>>() != expected {
                fail(file, format!("'{base}' elements must be numbered from 1 in row-major order and fill the array"));
            }
        } else if group.len() > 1 {
            fail(file, format!("duplicate variable name '{base}'"));
        }
        i = j;
    }
}

/// The 1-based indices of an array of `shape`, row-major.
pub fn row_major(shape: &[usize]) -> Vec<Vec<usize>> {
    match shape {
        [n] => (1..=*n).map(|i| vec![i]).collect(),
        [r, c] => (1..=*r)
            .flat_map(|i| (1..=*c).map(move |j| vec![i, j]))
            .collect(),
        _ => Vec::new(),
    }
}

/// Every check of one file; `stem` is its file name without `.xml`.
pub fn check(file: &str, stem: &str, md: Fmi) -> Checked {
    check_header(file, stem, &md);
    let units: HashSet<&str> = md
        .unit_definitions
        .as_ref()
        .map(|u| u.units.iter().map(|u| u.name.as_str()).collect())
        .unwrap_or_default();
    let vars: Vec<Var> = md
        .model_variables
        .variables
        .iter()
        .enumerate()
        .map(|(pos, v)| check_var(file, pos, v, &units))
        .collect();
    if vars.iter().any(|v| v.causality == "independent") {
        fail(
            file,
            "the independent variable is implicit (time): do not declare one".into(),
        );
    }
    check_arrays(file, &vars);
    let structure = check_structure(file, &md, &vars);
    let event_indicators = check_event_indicators(file, &md, &vars);
    let depends_on_time = check_depends_on_time(file, &md, &structure);
    let mut vars = vars;
    vars.push(implicit_time(&units));
    Checked {
        md,
        vars,
        structure,
        event_indicators,
        depends_on_time,
    }
}

/// The variables `<DependsOnTime>` names: each an output or a state derivative.
fn check_depends_on_time(file: &str, md: &Fmi, st: &Structure) -> Vec<usize> {
    let listed = annotated(md, |i| &i.depends_on_time);
    for &vr in &listed {
        let output = st.outputs.iter().any(|(o, _)| *o == vr);
        if !(output || st.derivatives.contains(&vr)) {
            fail(
                file,
                format!(
                    "DependsOnTime valueReference {vr} must be an output or a state derivative"
                ),
            );
        }
    }
    listed
}
