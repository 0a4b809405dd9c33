//! The FMI 3.0 interface of a checked model, derived from its FMI 2.0 source: the
//! modelDescription.xml the FMI 3.0 FMU ships, and the table the fmi3 front maps its value
//! references with. Each structured array of the source (`q[1]`..`q[3]`, `R[1,1]`..`R[3,3]`)
//! becomes one FMI 3.0 array variable whose value reference is that of its first element,
//! and whose elements are the source's elements in order (row-major). Included by build.rs.

use super::checks::{fail, initial_known, Checked, Var};
use quick_xml::escape::escape;
use std::fmt::Write as _;

/// One FMI 3.0 variable: the source elements `first..first + len`.
struct Array<'a> {
    first: usize,
    elems: &'a [Var],
    dims: Vec<usize>,
}

impl Array<'_> {
    fn head(&self) -> &Var {
        &self.elems[0]
    }
    /// The FMI 3.0 name: the source's base name (`q` of `q[1]`).
    fn base(&self) -> &str {
        &self.head().base
    }
    fn contains(&self, pos: usize) -> bool {
        (self.first..self.first + self.elems.len()).contains(&pos)
    }
}

fn arrays(m: &Checked) -> Vec<Array<'_>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < m.vars.len() {
        let base = &m.vars[i].base;
        let j = (i..m.vars.len())
            .find(|&k| m.vars[k].base != *base)
            .unwrap_or(m.vars.len());
        let elems = &m.vars[i..j];
        let dims = (0..elems[0].idx.len())
            .map(|d| elems.iter().map(|v| v.idx[d]).max().unwrap())
            .collect();
        out.push(Array {
            first: i,
            elems,
            dims,
        });
        i = j;
    }
    out
}

/// The description of an array, from its elements' ("Measured Euler angle (alpha)", ...):
/// what they have in common up to a ", " or " (" that starts the part naming the element,
/// then for a vector the elements' names: "Measured Euler angle (alpha, beta, gamma)".
fn description(a: &Array) -> String {
    let descs: Vec<&str> = a.elems.iter().map(|v| v.description.as_str()).collect();
    if a.elems.len() == 1 || descs.iter().all(|d| *d == descs[0]) {
        return descs[0].to_string();
    }
    let mut common = descs[0].len();
    for d in &descs[1..] {
        common = common.min(
            descs[0]
                .bytes()
                .zip(d.bytes())
                .take_while(|(x, y)| x == y)
                .count(),
        );
    }
    let prefix = &descs[0][..common];
    let cut = [", ", " ("]
        .iter()
        .filter_map(|sep| prefix.rfind(sep))
        .max()
        .unwrap_or(common);
    let head = descs[0][..cut].to_string();
    if a.dims.len() != 1 {
        return head;
    }
    let names: Vec<&str> = descs
        .iter()
        .map(|d| {
            d[cut..]
                .trim_start_matches([',', ' ', '('])
                .trim_end_matches(')')
        })
        .collect();
    format!("{head} ({})", names.join(", "))
}

/// What every element of an FMI 3.0 array shares, checked.
fn check_uniform(file: &str, a: &Array) {
    let h = a.head();
    let same = |v: &Var| {
        v.ty == h.ty
            && v.causality == h.causality
            && v.variability == h.variability
            && v.initial == h.initial
            && v.min == h.min
            && v.max == h.max
            && v.unit == h.unit
            && v.start.is_some() == h.start.is_some()
    };
    if !a.elems.iter().all(same) {
        fail(file, format!("the elements of '{}' must agree in type, causality, variability, initial, min, max, unit and whether they have a start value", a.base()));
    }
}

fn fmi3_type(ty: &str) -> &'static str {
    match ty {
        "Real" => "Float64",
        "Integer" => "Int32",
        _ => "Boolean",
    }
}

fn start_text(v: &Var) -> String {
    match v.ty {
        "Boolean" => (if v.start_value != 0.0 {
            "true"
        } else {
            "false"
        })
        .into(),
        _ => v.start.clone().unwrap_or_default(),
    }
}

/// `derivative`: the value reference of the array this one is the derivative of.
fn variable_xml(file: &str, a: &Array, derivative: Option<usize>) -> String {
    check_uniform(file, a);
    let h = a.head();
    let ty = fmi3_type(h.ty);
    let mut s = format!(
        "    <{ty} name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape(a.base()),
        a.first,
        h.causality,
        h.variability
    );
    if let Some(i) = &h.initial {
        write!(s, " initial=\"{i}\"").unwrap();
    }
    write!(s, " description=\"{}\"", escape(description(a))).unwrap();
    if !h.unit.is_empty() {
        write!(s, " unit=\"{}\"", escape(&h.unit)).unwrap();
    }
    if let Some(d) = derivative {
        write!(s, " derivative=\"{d}\"").unwrap();
    }
    // Int32 bounds are integers in FMI 3.0's schema; Float64 ones keep every digit.
    let number = |x: f64| {
        if h.ty == "Integer" {
            format!("{}", x as i64)
        } else {
            format!("{x:?}")
        }
    };
    if let Some(m) = h.min {
        write!(s, " min=\"{}\"", number(m)).unwrap();
    }
    if let Some(m) = h.max {
        write!(s, " max=\"{}\"", number(m)).unwrap();
    }
    if h.start.is_some() {
        let starts: Vec<String> = a.elems.iter().map(start_text).collect();
        write!(s, " start=\"{}\"", starts.join(" ")).unwrap();
    }
    if a.dims.is_empty() {
        s.push_str("/>\n");
    } else {
        s.push('>');
        for d in &a.dims {
            write!(s, "<Dimension start=\"{d}\"/>").unwrap();
        }
        writeln!(s, "</{ty}>").unwrap();
    }
    s
}

/// Whether the source's initial unknown at `pos` is one in FMI 3.0: every one with Model
/// Exchange; in a Co-Simulation-only FMU the outputs and calculated parameters (the state
/// derivatives are Model Exchange's).
fn initial_unknown(m: &Checked, pos: usize) -> bool {
    m.md.model_exchange.is_some()
        || matches!(
            m.vars[pos].causality.as_str(),
            "output" | "calculatedParameter"
        )
}

/// The array holding source position `pos`.
fn array_of<'a>(arrays: &'a [Array<'a>], pos: usize) -> &'a Array<'a> {
    arrays
        .iter()
        .find(|a| a.contains(pos))
        .expect("every position is in an array")
}

/// The FMI 3.0 value references of the arrays holding `positions`, in document order.
fn arrays_holding(arrays: &[Array], positions: &[usize]) -> Vec<usize> {
    arrays
        .iter()
        .filter(|b| positions.iter().any(|&i| b.contains(i)))
        .map(|b| b.first)
        .collect()
}

/// Model Exchange: per state-derivative array (in Derivatives order), the value references
/// of what it depends on (inputs and states).
fn derivative_arrays(m: &Checked, arrays: &[Array]) -> Vec<(usize, Vec<usize>)> {
    let st = &m.structure;
    let mut out: Vec<(usize, Vec<usize>)> = Vec::new();
    for (&d, deps) in st.derivatives.iter().zip(&st.derivative_dependencies) {
        let a = array_of(arrays, d);
        if out.last().map(|(vr, _)| *vr) != Some(a.first) {
            out.push((a.first, Vec::new()));
        }
        out.last_mut().unwrap().1.extend(deps);
        if m.depends_on_time.contains(&d) {
            out.last_mut().unwrap().1.push(time_position(m));
        }
    }
    out.into_iter()
        .map(|(vr, deps)| (vr, arrays_holding(arrays, &deps)))
        .collect()
}

/// The FMI 3.0 value references an output's elements depend on, in document order: the
/// inputs, and with Model Exchange the continuous states too (one ModelStructure serves
/// both interfaces, as in FMI 2.0).
fn output_dependencies(m: &Checked, arrays: &[Array], a: &Array) -> Vec<usize> {
    let table = if m.md.model_exchange.is_some() {
        m.structure.outputs.clone()
    } else {
        m.feedthrough()
    };
    let mut knowns: Vec<usize> = table
        .iter()
        .filter(|(o, _)| a.contains(*o))
        .flat_map(|(_, d)| d.iter().copied())
        .collect();
    if m.depends_on_time.iter().any(|&p| a.contains(p)) {
        knowns.push(time_position(m));
    }
    arrays_holding(arrays, &knowns)
}

/// The implicit time's position (the last variable), which FMI 3.0 declares.
fn time_position(m: &Checked) -> usize {
    m.vars.len() - 1
}

/// The FMI 3.0 value references an initial unknown's elements depend on in Initialization
/// Mode: the source's InitialUnknowns dependencies, or every initial known where it gives
/// none; in document order.
fn initial_dependencies(m: &Checked, arrays: &[Array], a: &Array) -> Vec<usize> {
    let st = &m.structure;
    let mut knowns: Vec<usize> = Vec::new();
    for (i, &p) in st.initial_unknowns.iter().enumerate() {
        if a.contains(p) {
            match &st.initial_dependencies[i] {
                Some(d) => knowns.extend(d),
                None => knowns.extend((0..m.vars.len()).filter(|&k| initial_known(&m.vars[k]))),
            }
        }
    }
    arrays_holding(arrays, &knowns)
}

/// The initial unknowns of the FMI 3.0 description, as arrays.
fn initial_arrays<'a>(file: &str, m: &Checked, arrays: &'a [Array<'a>]) -> Vec<&'a Array<'a>> {
    let mut out = Vec::new();
    for a in arrays {
        let n = (a.first..a.first + a.elems.len())
            .filter(|&p| m.structure.initial_unknowns.contains(&p) && initial_unknown(m, p))
            .count();
        if n > 0 && n != a.elems.len() {
            fail(
                file,
                format!(
                    "either every element of '{}' is an initial unknown or none",
                    a.base()
                ),
            );
        }
        if n > 0 {
            out.push(a);
        }
    }
    out
}

fn joined(v: &[usize], sep: &str) -> String {
    v.iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join(sep)
}

fn structure_xml(file: &str, m: &Checked, arrays: &[Array]) -> String {
    let mut s = String::from("  <ModelStructure>\n");
    for a in arrays.iter().filter(|a| a.head().causality == "output") {
        let deps: Vec<String> = output_dependencies(m, arrays, a)
            .iter()
            .map(|d| d.to_string())
            .collect();
        writeln!(
            s,
            "    <Output valueReference=\"{}\" dependencies=\"{}\"/>",
            a.first,
            deps.join(" ")
        )
        .unwrap();
    }
    for (vr, deps) in derivative_arrays(m, arrays) {
        let deps = joined(&deps, " ");
        writeln!(
            s,
            "    <ContinuousStateDerivative valueReference=\"{vr}\" dependencies=\"{deps}\"/>"
        )
        .unwrap();
    }
    for a in initial_arrays(file, m, arrays) {
        let deps = joined(&initial_dependencies(m, arrays, a), " ");
        writeln!(
            s,
            "    <InitialUnknown valueReference=\"{}\" dependencies=\"{deps}\"/>",
            a.first
        )
        .unwrap();
    }
    for &z in &m.event_indicators {
        let vr = array_of(arrays, z).first;
        writeln!(s, "    <EventIndicator valueReference=\"{vr}\"/>").unwrap();
    }
    s.push_str("  </ModelStructure>\n");
    s
}

/// A section of the source copied verbatim (UnitDefinitions has the same schema in 3.0).
fn section<'a>(text: &'a str, tag: &str) -> &'a str {
    let open = format!("<{tag}>");
    let close = format!("</{tag}>");
    match (text.find(&open), text.find(&close)) {
        (Some(a), Some(b)) => &text[a..b + close.len()],
        _ => "",
    }
}

fn header_xml(m: &Checked, text: &str) -> String {
    let md = &m.md;
    let cs = &md.co_simulation;
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    writeln!(
        s,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" description=\"{}\" author=\"{}\" copyright=\"{}\" license=\"{}\" generationTool=\"{} (from modelDescription/{}.xml)\" version=\"{}\" variableNamingConvention=\"structured\">",
        escape(&md.model_name), escape(&md.guid), escape(&md.description), escape(&md.author), escape(&md.copyright), escape(md.license.replace(crate::layout::LICENSE_2, crate::layout::LICENSE_3)), escape(&md.generation_tool), cs.model_identifier, escape(&md.version)
    )
    .unwrap();
    // Everything the fmi3 front does not provide is declared so (false / 0). The model
    // with continuous states (the plant) is the one whose step can stop early, at its
    // singularity (fmi3DoStep then returns early with terminateSimulation).
    let early = md.model_exchange.is_some();
    if let Some(me) = &md.model_exchange {
        writeln!(
            s,
            "  <ModelExchange modelIdentifier=\"{}\" needsExecutionTool=\"{}\" canBeInstantiatedOnlyOncePerProcess=\"{}\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"false\" providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\" needsCompletedIntegratorStep=\"{}\" providesEvaluateDiscreteStates=\"false\"/>",
            me.model_identifier, cs.needs_execution_tool, cs.can_be_instantiated_only_once_per_process, !me.completed_integrator_step_not_needed
        )
        .unwrap();
    }
    writeln!(
        s,
        "  <CoSimulation modelIdentifier=\"{}\" needsExecutionTool=\"{}\" canBeInstantiatedOnlyOncePerProcess=\"{}\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"false\" providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\" canHandleVariableCommunicationStepSize=\"{}\" maxOutputDerivativeOrder=\"0\" providesIntermediateUpdate=\"false\" mightReturnEarlyFromDoStep=\"{}\" canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"false\" providesEvaluateDiscreteStates=\"false\"/>",
        cs.model_identifier, cs.needs_execution_tool, cs.can_be_instantiated_only_once_per_process, cs.can_handle_variable_communication_step_size, early
    )
    .unwrap();
    let units = section(text, "UnitDefinitions");
    if !units.is_empty() {
        writeln!(s, "  {units}").unwrap();
    }
    s.push_str("  <LogCategories>\n");
    for c in &md.log_categories.categories {
        let d = c.description.replace("fmi2", "fmi3");
        writeln!(
            s,
            "    <Category name=\"{}\" description=\"{}\"/>",
            escape(&c.name),
            escape(&d)
        )
        .unwrap();
    }
    s.push_str("  </LogCategories>\n");
    let de = &md.default_experiment;
    writeln!(
        s,
        "  <DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\" stepSize=\"{:?}\"/>",
        de.start_time, de.stop_time, de.step_size
    )
    .unwrap();
    s
}

/// The FMI 3.0 modelDescription.xml of a checked model; `text` is its source.
pub fn xml(file: &str, m: &Checked, text: &str) -> String {
    let arrays = arrays(m);
    let mut s = header_xml(m, text);
    s.push_str("  <ModelVariables>\n");
    let me = m.md.model_exchange.is_some();
    for a in &arrays {
        let derivative = a.head().derivative.filter(|_| me);
        s.push_str(&variable_xml(
            file,
            a,
            derivative.map(|p| array_of(&arrays, p).first),
        ));
    }
    s.push_str("  </ModelVariables>\n");
    s.push_str(&structure_xml(file, m, &arrays));
    s.push_str("</fmiModelDescription>\n");
    s
}

/// The fmi3 front's table of one model: `pub static <MODEL>: Interface`; returns its name.
pub fn emit(m: &Checked, xml_path: &str, out: &mut String) -> String {
    let arrays = arrays(m);
    let id = &m.md.co_simulation.model_identifier;
    let mut vars = String::new();
    for a in &arrays {
        writeln!(
            vars,
            "        Variable {{ name: {:?}, vr: {}, len: {}, ty: VarType::{} }},",
            a.base(),
            a.first,
            a.elems.len(),
            a.head().ty
        )
        .unwrap();
    }
    let mut outputs = String::new();
    for a in arrays.iter().filter(|a| a.head().causality == "output") {
        let deps: Vec<String> = output_dependencies(m, &arrays, a)
            .iter()
            .map(|d| d.to_string())
            .collect();
        write!(outputs, "({}, &[{}]), ", a.first, deps.join(", ")).unwrap();
    }
    let mut derivatives = String::new();
    for (vr, deps) in derivative_arrays(m, &arrays) {
        write!(derivatives, "({vr}, &[{}]), ", joined(&deps, ", ")).unwrap();
    }
    let mut initial = String::new();
    for a in initial_arrays(xml_path, m, &arrays) {
        let deps = joined(&initial_dependencies(m, &arrays, a), ", ");
        write!(initial, "({}, &[{deps}]), ", a.first).unwrap();
    }
    let name = super::tables::module_name(id).to_ascii_uppercase();
    writeln!(
        out,
        "pub static {name}: Interface = Interface {{\n    identifier: {id:?},\n    variables: &[\n{vars}    ],\n    outputs: &[{outputs}],\n    derivatives: &[{derivatives}],\n    initial: &[{initial}],\n    model_description_xml: include_str!({xml_path:?}),\n}};\n"
    )
    .unwrap();
    name
}
