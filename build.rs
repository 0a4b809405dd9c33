//! Reads every `modelDescription/<Model>.xml` (the one hand-kept source of each model's
//! interface), checks it for the mistakes that would make code and XML disagree, and
//! generates the Rust variable tables and value-reference constants from it.

use serde::Deserialize;
use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;
use std::path::Path;

#[derive(Deserialize)]
struct Fmi {
    #[serde(rename = "@fmiVersion")]
    fmi_version: String,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description", default)]
    description: String,
    #[serde(rename = "@version", default)]
    version: String,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "ModelExchange", default)]
    model_exchange: Option<Ignored>,
    #[serde(rename = "UnitDefinitions", default)]
    unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Deserialize)]
struct Ignored {}

#[derive(Deserialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    provides_directional_derivative: bool,
    #[serde(rename = "@canInterpolateInputs", default)]
    can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously", default)]
    can_run_asynchronuously: bool,
}

#[derive(Deserialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    units: Vec<Unit>,
}

#[derive(Deserialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: String,
}

#[derive(Deserialize)]
struct LogCategories {
    #[serde(rename = "Category", default)]
    categories: Vec<Category>,
}

#[derive(Deserialize)]
struct Category {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description", default)]
    description: String,
}

#[derive(Deserialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: f64,
    #[serde(rename = "@stopTime")]
    stop_time: f64,
    #[serde(rename = "@stepSize")]
    step_size: f64,
}

#[derive(Deserialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    variables: Vec<ScalarVariable>,
}

#[derive(Deserialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@causality", default = "local")]
    causality: String,
    #[serde(rename = "@variability", default = "continuous")]
    variability: String,
    #[serde(rename = "@initial", default)]
    initial: Option<String>,
    #[serde(rename = "@description", default)]
    description: String,
    #[serde(rename = "$value")]
    kind: Kind,
}

fn local() -> String {
    "local".into()
}
fn continuous() -> String {
    "continuous".into()
}

#[derive(Deserialize)]
enum Kind {
    Real(Attributes),
    Integer(Attributes),
    Boolean(Attributes),
    String(Attributes),
}

#[derive(Deserialize)]
struct Attributes {
    #[serde(rename = "@start", default)]
    start: Option<String>,
    #[serde(rename = "@min", default)]
    min: Option<f64>,
    #[serde(rename = "@max", default)]
    max: Option<f64>,
    #[serde(rename = "@unit", default)]
    unit: Option<String>,
}

#[derive(Deserialize)]
struct ModelStructure {
    #[serde(rename = "Outputs", default)]
    outputs: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns", default)]
    initial_unknowns: Option<Unknowns>,
}

#[derive(Deserialize, Default)]
struct Unknowns {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<Unknown>,
}

#[derive(Deserialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies", default)]
    dependencies: Option<String>,
}

/// Log categories the FMI layer writes to; every model must declare them.
const REQUIRED_CATEGORIES: [&str; 6] = [
    "logEvents",
    "logCalls",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
];

fn fail(file: &str, msg: String) -> ! {
    panic!("modelDescription/{file}: {msg}");
}

fn parse_indices(file: &str, s: &Option<String>, n: usize) -> Vec<usize> {
    let Some(s) = s else { return Vec::new() };
    s.split_whitespace()
        .map(|t| match t.parse::<usize>() {
            Ok(i) if (1..=n).contains(&i) => i,
            _ => fail(file, format!("dependency index '{t}' is not in 1..={n}")),
        })
        .collect()
}

/// Rust constant name of a variable base name: `tau_max` -> `TAU_MAX`, `Ia_hat` -> `IA_HAT`.
fn const_name(base: &str) -> String {
    base.to_ascii_uppercase()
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

fn rust_f64(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else if x.is_nan() {
        "f64::NAN".into()
    } else if x > 0.0 {
        "f64::INFINITY".into()
    } else {
        "f64::NEG_INFINITY".into()
    }
}

fn opt_f64(x: Option<f64>) -> String {
    match x {
        Some(v) => format!("Some({})", rust_f64(v)),
        None => "None".into(),
    }
}

fn module_name(id: &str) -> String {
    // CamelCase -> snake_case, keeping acronyms together: PDParallelSMC -> pd_parallel_smc.
    let chars: Vec<char> = id.chars().collect();
    let mut out = String::new();
    for (i, &c) in chars.iter().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            let prev_lower = chars[i - 1].is_ascii_lowercase();
            let next_lower = chars.get(i + 1).is_some_and(|n| n.is_ascii_lowercase());
            if prev_lower || (next_lower && chars[i - 1].is_ascii_uppercase()) {
                out.push('_');
            }
        }
        out.push(c.to_ascii_lowercase());
    }
    out
}

fn generate(file: &str, path: &Path, out: &mut String) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(file, e.to_string()));
    let md: Fmi = quick_xml::de::from_str(&text).unwrap_or_else(|e| fail(file, e.to_string()));
    let id = &md.co_simulation.model_identifier;
    let stem = path.file_stem().unwrap().to_string_lossy();
    if md.fmi_version != "2.0" {
        fail(file, "fmiVersion must be 2.0".into());
    }
    if *id != stem || md.model_name != stem {
        fail(
            file,
            format!(
                "modelIdentifier '{id}' and modelName '{}' must equal the file name",
                md.model_name
            ),
        );
    }
    if md.model_exchange.is_some() {
        fail(
            file,
            "ModelExchange is not provided by this FMI layer".into(),
        );
    }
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
    let guid = &md.guid;
    let units: HashSet<&str> = md
        .unit_definitions
        .as_ref()
        .map(|u| u.units.iter().map(|u| u.name.as_str()).collect())
        .unwrap_or_default();
    let cats: Vec<&Category> = md.log_categories.categories.iter().collect();
    for req in REQUIRED_CATEGORIES {
        if !cats.iter().any(|c| c.name == req) {
            fail(file, format!("LogCategories must declare '{req}'"));
        }
    }
    let vars = &md.model_variables.variables;
    let n = vars.len();
    let mut names = HashSet::new();
    // base name -> (indices, vr) for the constants
    let mut groups: BTreeMap<String, Vec<(Vec<usize>, usize)>> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    let mut table = String::new();
    for (pos, v) in vars.iter().enumerate() {
        if v.value_reference as usize != pos {
            fail(file, format!("'{}' has valueReference {} but must be {pos}: value references are dense, in document order", v.name, v.value_reference));
        }
        if !names.insert(v.name.clone()) {
            fail(file, format!("duplicate variable name '{}'", v.name));
        }
        let (ty, a) = match &v.kind {
            Kind::Real(a) => ("Real", a),
            Kind::Integer(a) => ("Integer", a),
            Kind::Boolean(a) => ("Boolean", a),
            Kind::String(a) => ("String", a),
        };
        let causality = match v.causality.as_str() {
            "parameter" => "Parameter",
            "calculatedParameter" => "CalculatedParameter",
            "input" => "Input",
            "output" => "Output",
            "local" => "Local",
            "independent" => "Independent",
            c => fail(file, format!("'{}': unknown causality '{c}'", v.name)),
        };
        let variability = match v.variability.as_str() {
            "constant" => "Constant",
            "fixed" => "Fixed",
            "tunable" => "Tunable",
            "discrete" => "Discrete",
            "continuous" => "Continuous",
            c => fail(file, format!("'{}': unknown variability '{c}'", v.name)),
        };
        if ty == "String" {
            fail(
                file,
                format!(
                    "'{}': String variables are not supported by the FMI layer",
                    v.name
                ),
            );
        }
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
        let needs_start = matches!(causality, "Parameter" | "Input") || variability == "Constant";
        let start = match (&a.start, needs_start) {
            (Some(s), _) => s.clone(),
            (None, true) => fail(file, format!("'{}' needs a start value", v.name)),
            (None, false) => "0".into(),
        };
        if causality == "Output" && a.start.is_some() {
            fail(
                file,
                format!(
                    "'{}': calculated outputs must not have a start value",
                    v.name
                ),
            );
        }
        let start_value: f64 = match ty {
            "Boolean" => match start.as_str() {
                "true" | "1" => 1.0,
                "false" | "0" => 0.0,
                s => fail(file, format!("'{}': bad Boolean start '{s}'", v.name)),
            },
            "Integer" => start.parse::<i32>().map(f64::from).unwrap_or_else(|_| {
                fail(file, format!("'{}': bad Integer start '{start}'", v.name))
            }),
            _ => start
                .parse::<f64>()
                .unwrap_or_else(|_| fail(file, format!("'{}': bad Real start '{start}'", v.name))),
        };
        if a.min.is_some_and(|m| start_value < m) || a.max.is_some_and(|m| start_value > m) {
            fail(
                file,
                format!("'{}': start {start_value} is outside [min, max]", v.name),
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
        if !groups.contains_key(&base) {
            order.push(base.clone());
        }
        groups.entry(base).or_default().push((idx, pos));
        writeln!(
            table,
            "        VarInfo {{ name: {:?}, vr: {pos}, ty: VarType::{ty}, causality: Causality::{causality}, variability: Variability::{variability}, start: {}, min: {}, max: {}, unit: {:?}, description: {:?} }},",
            v.name,
            rust_f64(start_value),
            opt_f64(a.min),
            opt_f64(a.max),
            unit,
            v.description
        )
        .unwrap();
    }

    // ModelStructure must say exactly what the FMI 2.0 standard requires, in document order.
    let outputs: Vec<usize> = (1..=n)
        .filter(|&i| vars[i - 1].causality == "output")
        .collect();
    let ms_out = md.model_structure.outputs.unwrap_or_default().unknowns;
    if ms_out.iter().map(|u| u.index).collect::<Vec<_>>() != outputs {
        fail(
            file,
            "ModelStructure/Outputs must list every output, in order".into(),
        );
    }
    let mut direct_feedthrough = String::new();
    for u in &ms_out {
        for d in parse_indices(file, &u.dependencies, n) {
            if vars[d - 1].causality != "input" {
                fail(
                    file,
                    format!(
                        "output index {} may depend directly only on inputs, not on index {d}",
                        u.index
                    ),
                );
            }
            write!(direct_feedthrough, "({}, {}), ", u.index - 1, d - 1).unwrap();
        }
    }
    let initial_unknowns: Vec<usize> = (1..=n)
        .filter(|&i| {
            let v = &vars[i - 1];
            (v.causality == "output" && v.initial.as_deref().unwrap_or("calculated") != "exact")
                || v.causality == "calculatedParameter"
        })
        .collect();
    let ms_init = md
        .model_structure
        .initial_unknowns
        .unwrap_or_default()
        .unknowns;
    if ms_init.iter().map(|u| u.index).collect::<Vec<_>>() != initial_unknowns {
        fail(file, "ModelStructure/InitialUnknowns must list every calculated output and calculated parameter, in order".into());
    }
    for u in &ms_init {
        for d in parse_indices(file, &u.dependencies, n) {
            let k = &vars[d - 1];
            let exact = k.initial.as_deref() == Some("exact") || k.causality == "input";
            if !exact {
                fail(file, format!("initial unknown {} may depend only on inputs and exact parameters, not on index {d}", u.index));
            }
        }
    }

    let m = module_name(id);
    writeln!(out, "/// Generated from `modelDescription/{file}`.").unwrap();
    writeln!(out, "pub mod {m} {{").unwrap();
    writeln!(out, "    #![allow(dead_code)]").unwrap();
    writeln!(out, "    use crate::model::*;").unwrap();
    for base in &order {
        let g = &groups[base];
        let cname = const_name(base);
        let doc = format!("    /// Value reference(s) of `{base}`.");
        match g[0].0.len() {
            0 => writeln!(out, "{doc}\n    pub const {cname}: usize = {};", g[0].1).unwrap(),
            1 => {
                let vrs: Vec<String> = g.iter().map(|(_, vr)| vr.to_string()).collect();
                writeln!(
                    out,
                    "{doc}\n    pub const {cname}: [usize; {}] = [{}];",
                    g.len(),
                    vrs.join(", ")
                )
                .unwrap()
            }
            2 => {
                let rows = g.iter().map(|(i, _)| i[0]).max().unwrap();
                let cols = g.iter().map(|(i, _)| i[1]).max().unwrap();
                if rows * cols != g.len() {
                    fail(file, format!("'{base}' is not a full matrix"));
                }
                let mut s = String::new();
                for r in 1..=rows {
                    let row: Vec<String> = (1..=cols)
                        .map(|c| {
                            g.iter()
                                .find(|(i, _)| i[0] == r && i[1] == c)
                                .unwrap()
                                .1
                                .to_string()
                        })
                        .collect();
                    write!(s, "[{}], ", row.join(", ")).unwrap();
                }
                writeln!(
                    out,
                    "{doc}\n    pub const {cname}: [[usize; {cols}]; {rows}] = [{s}];"
                )
                .unwrap()
            }
            _ => fail(file, format!("'{base}': at most two array dimensions")),
        }
        // 1-D arrays must be numbered 1..n in order so that index i is element i.
        if g[0].0.len() == 1 && g.iter().enumerate().any(|(k, (i, _))| i[0] != k + 1) {
            fail(
                file,
                format!("'{base}' elements must be numbered 1..n in order"),
            );
        }
    }
    let mut cat_table = String::new();
    for c in &cats {
        write!(cat_table, "({:?}, {:?}), ", c.name, c.description).unwrap();
    }
    let de = &md.default_experiment;
    let xml_path = path.canonicalize().unwrap();
    writeln!(
        out,
        r#"    pub static INFO: ModelInfo = ModelInfo {{
        identifier: {id:?},
        guid: {guid:?},
        description: {desc:?},
        version: {version:?},
        variables: &[
{table}        ],
        log_categories: &[{cat_table}],
        direct_feedthrough: &[{direct_feedthrough}],
        default_experiment: DefaultExperiment {{ start: {start}, stop: {stop}, step: {step} }},
        model_description_xml: include_str!({xml:?}),
    }};
}}
"#,
        desc = md.description,
        version = md.version,
        start = rust_f64(de.start_time),
        stop = rust_f64(de.stop_time),
        step = rust_f64(de.step_size),
        xml = xml_path.to_string_lossy(),
    )
    .unwrap();
}

fn main() {
    println!("cargo:rerun-if-changed=modelDescription");
    let dir = Path::new("modelDescription");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("modelDescription/ folder")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    let mut out =
        String::from("// @generated by build.rs from modelDescription/*.xml; do not edit.\n\n");
    for p in &files {
        println!("cargo:rerun-if-changed={}", p.display());
        let file = p.file_name().unwrap().to_string_lossy().to_string();
        generate(&file, p, &mut out);
    }
    let dest = Path::new(&std::env::var("OUT_DIR").unwrap()).join("model_tables.rs");
    std::fs::write(dest, out).unwrap();
}
