//! The serde model of a `modelDescription/<Model>.xml` (FMI 2.0), the one hand-kept source
//! of a model's interface. Included by build.rs; not part of the library.

use serde::Deserialize;

#[derive(Deserialize)]
pub struct Fmi {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(rename = "@description", default)]
    pub description: String,
    #[serde(rename = "@version", default)]
    pub version: String,
    #[serde(rename = "@author", default)]
    pub author: String,
    #[serde(rename = "@copyright", default)]
    pub copyright: String,
    #[serde(rename = "@license", default)]
    pub license: String,
    #[serde(rename = "@generationTool", default)]
    pub generation_tool: String,
    #[serde(rename = "CoSimulation")]
    pub co_simulation: CoSimulation,
    #[serde(rename = "@numberOfEventIndicators", default)]
    pub number_of_event_indicators: usize,
    #[serde(rename = "ModelExchange", default)]
    pub model_exchange: Option<ModelExchange>,
    #[serde(rename = "UnitDefinitions", default)]
    pub unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "LogCategories")]
    pub log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    pub default_experiment: DefaultExperiment,
    #[serde(rename = "VendorAnnotations", default)]
    pub vendor_annotations: Option<VendorAnnotations>,
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    pub model_structure: ModelStructure,
}

/// `<VendorAnnotations><Tool name="smc-fmu">`: which variables the event indicators are,
/// and which outputs and derivatives depend on time (FMI 2.0 has no variable to say it).
#[derive(Deserialize, Default)]
pub struct VendorAnnotations {
    #[serde(rename = "Tool", default)]
    pub tools: Vec<Tool>,
}

#[derive(Deserialize)]
pub struct Tool {
    #[serde(rename = "@name")]
    pub name: String,
    /// The schema allows one element in a Tool: everything is inside `<Interface>`.
    #[serde(rename = "Interface", default)]
    pub interface: ToolInterface,
}

#[derive(Deserialize, Default)]
pub struct ToolInterface {
    #[serde(rename = "EventIndicator", default)]
    pub event_indicators: Vec<EventIndicator>,
    #[serde(rename = "DependsOnTime", default)]
    pub depends_on_time: Vec<EventIndicator>,
}

/// A variable named by its value reference in the smc-fmu annotations.
#[derive(Deserialize)]
pub struct EventIndicator {
    #[serde(rename = "@valueReference")]
    pub value_reference: usize,
}

#[derive(Deserialize)]
pub struct ModelExchange {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
    #[serde(rename = "@completedIntegratorStepNotNeeded", default)]
    pub completed_integrator_step_not_needed: bool,
}

#[derive(Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(rename = "@needsExecutionTool", default)]
    pub needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess", default)]
    pub can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate", default)]
    pub can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
    #[serde(rename = "@canInterpolateInputs", default)]
    pub can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder", default)]
    pub max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously", default)]
    pub can_run_asynchronuously: bool,
}

#[derive(Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

#[derive(Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
}

#[derive(Deserialize)]
pub struct LogCategories {
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

#[derive(Deserialize)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@description", default)]
    pub description: String,
}

#[derive(Deserialize)]
pub struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    pub start_time: f64,
    #[serde(rename = "@stopTime")]
    pub stop_time: f64,
    #[serde(rename = "@stepSize")]
    pub step_size: f64,
}

#[derive(Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

#[derive(Deserialize)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(rename = "@causality", default = "local")]
    pub causality: String,
    #[serde(rename = "@variability", default = "continuous")]
    pub variability: String,
    #[serde(rename = "@initial", default)]
    pub initial: Option<String>,
    #[serde(rename = "@description", default)]
    pub description: String,
    #[serde(rename = "$value")]
    pub kind: Kind,
}

pub fn local() -> String {
    "local".into()
}
pub fn continuous() -> String {
    "continuous".into()
}

#[derive(Deserialize)]
pub enum Kind {
    Real(Attributes),
    Integer(Attributes),
    Boolean(Attributes),
    #[allow(dead_code)] // refused by the checks
    String(Attributes),
}

#[derive(Deserialize)]
pub struct Attributes {
    #[serde(rename = "@start", default)]
    pub start: Option<String>,
    #[serde(rename = "@min", default)]
    pub min: Option<f64>,
    #[serde(rename = "@max", default)]
    pub max: Option<f64>,
    #[serde(rename = "@unit", default)]
    pub unit: Option<String>,
    /// 1-based index of the state this variable is the derivative of.
    #[serde(rename = "@derivative", default)]
    pub derivative: Option<usize>,
}

#[derive(Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Outputs", default)]
    pub outputs: Option<Unknowns>,
    #[serde(rename = "Derivatives", default)]
    pub derivatives: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns", default)]
    pub initial_unknowns: Option<Unknowns>,
}

#[derive(Deserialize, Default)]
pub struct Unknowns {
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

#[derive(Deserialize)]
pub struct Unknown {
    #[serde(rename = "@index")]
    pub index: usize,
    #[serde(rename = "@dependencies", default)]
    pub dependencies: Option<String>,
}

/// Reads and parses one source file; Err carries the message.
pub fn parse(path: &std::path::Path) -> Result<(String, Fmi), String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let md = quick_xml::de::from_str(&text).map_err(|e| e.to_string())?;
    Ok((text, md))
}
