//! What a model is to the FMI layer: a table of variables (generated from its XML), a
//! store of their values, and the `Model` trait with the model's pure logic. Nothing here
//! knows about C or FMI status codes.

/// Type of a scalar variable, as declared in the XML.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    /// Whether the model computes the variable's value (it is never set from outside).
    pub fn is_computed(self) -> bool {
        matches!(
            self,
            Causality::Output | Causality::Local | Causality::CalculatedParameter
        )
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// One row of a model's variable table. The value reference is the row's position.
#[derive(Debug)]
pub struct VarInfo {
    pub name: &'static str,
    pub vr: usize,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// Start value; Integer and Boolean (0/1) values are stored exactly as f64.
    pub start: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub unit: &'static str,
    pub description: &'static str,
}

#[derive(Debug)]
pub struct DefaultExperiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
}

/// Everything the FMI layer and the packager know about a model, from its XML.
#[derive(Debug)]
pub struct ModelInfo {
    pub identifier: &'static str,
    pub guid: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub variables: &'static [VarInfo],
    pub log_categories: &'static [(&'static str, &'static str)],
    /// (output vr, input vr) pairs from ModelStructure/Outputs.
    pub direct_feedthrough: &'static [(usize, usize)],
    /// Whether the model offers Model Exchange (FMI 2.0) beside Co-Simulation.
    pub model_exchange: bool,
    /// Model Exchange: the value references of the continuous states and of their
    /// derivatives, in the order of ModelStructure/Derivatives (the state vector's).
    pub states: &'static [usize],
    pub derivatives: &'static [usize],
    pub event_indicators: usize,
    pub default_experiment: DefaultExperiment,
    pub model_description_xml: &'static str,
}

impl ModelInfo {
    pub fn variable(&self, vr: usize) -> Option<&'static VarInfo> {
        self.variables.get(vr)
    }

    /// The value reference of the independent variable, time: one past the declared
    /// variables. FMI 2.0 leaves it implicit; FMI 3.0 declares it (see `TIME`).
    pub fn time_vr(&self) -> usize {
        self.variables.len()
    }
}

/// The independent variable of every model (its value is the instance's time, not held in
/// `Vars`).
pub static TIME: VarInfo = VarInfo {
    name: "time",
    vr: usize::MAX,
    ty: VarType::Real,
    causality: Causality::Independent,
    variability: Variability::Continuous,
    start: 0.0,
    min: None,
    max: None,
    unit: "s",
    description: "Simulation time",
};

/// The values of all variables of one instance, indexed by value reference.
/// Integers and Booleans are held exactly as f64 (every i32 is representable).
#[derive(Clone, Debug, PartialEq)]
pub struct Vars {
    values: Vec<f64>,
}

impl Vars {
    /// All variables at their start values.
    pub fn new(info: &ModelInfo) -> Self {
        Vars {
            values: info.variables.iter().map(|v| v.start).collect(),
        }
    }
    pub fn get(&self, vr: usize) -> f64 {
        self.values[vr]
    }
    pub fn set(&mut self, vr: usize, value: f64) {
        self.values[vr] = value;
    }
    pub fn int(&self, vr: usize) -> i32 {
        self.values[vr] as i32
    }
    pub fn bool(&self, vr: usize) -> bool {
        self.values[vr] != 0.0
    }
    pub fn vec3(&self, vrs: [usize; 3]) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(
            self.values[vrs[0]],
            self.values[vrs[1]],
            self.values[vrs[2]],
        )
    }
    pub fn set_vec3(&mut self, vrs: [usize; 3], v: &nalgebra::Vector3<f64>) {
        for (vr, x) in vrs.iter().zip(v.iter()) {
            self.values[*vr] = *x;
        }
    }
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Replaces all values; the caller has checked the length and types.
    pub fn replace(&mut self, values: &[f64]) {
        self.values.copy_from_slice(values);
    }
}

/// Where a saved state is restored: into an instance whose states an outside solver
/// integrates (`continuous`, Model Exchange) or not, past initialization or not, at `time`;
/// `failed`: in the error state, which an instance may reach before its initialization and
/// leaves only by a reset (its model then starts afresh).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Restoring {
    pub continuous: bool,
    pub initialized: bool,
    pub failed: bool,
    pub time: f64,
}

/// What an event update at a time instant gives (Model Exchange).
#[derive(Debug, PartialEq)]
pub struct EventUpdate {
    /// The next time at which the model's discrete states change, if any.
    pub next_time: Option<f64>,
    /// The model cannot go on from here; why.
    pub stop: Option<String>,
}

/// Result of advancing a model over one communication step.
#[derive(Debug, PartialEq)]
pub enum StepResult {
    Done,
    /// The step could not be completed; the model stopped at `time` (its last good state).
    Stopped {
        time: f64,
        reason: String,
    },
    /// The model cannot go on.
    Failed(String),
}

/// The pure logic of one model. Implementations read parameters and inputs from `Vars`
/// by the generated value-reference constants and write their outputs there.
pub trait Model: Clone + Send + 'static {
    /// The model's interface, generated from its XML.
    fn info() -> &'static ModelInfo;

    /// A fresh model in its start state.
    fn new() -> Self;

    /// The model's equations in words, one paragraph each, for its documentation.
    fn equations() -> Vec<&'static str>;

    /// Checks a value about to be written to variable `vr`, beyond the finiteness and
    /// min/max checks the FMI layer makes. Returns a message saying why it is refused.
    fn check(&self, _vr: usize, _value: f64) -> Result<(), String> {
        Ok(())
    }

    /// Whether `check` may refuse a value of `vr`. false lets the FMI layer's fast path
    /// skip the call; each model's tests check that such variables take any number.
    fn checks(_vr: usize) -> bool {
        true
    }

    /// Takes the initial state from the parameters at `time` (the start time). Called in
    /// initialization mode whenever an output is read after a change, and on leaving it.
    fn initialize(&mut self, vars: &mut Vars, time: f64) -> Result<(), String>;

    /// Recomputes the outputs from the internal state, the inputs and the parameters at
    /// `time`. Called before outputs are read whenever something changed.
    fn update_outputs(&mut self, vars: &mut Vars, time: f64) -> Result<(), String>;

    /// The importer has set values (inputs or tunable parameters) since the last step or
    /// initialization: the next `update_outputs` is at a communication point whose inputs
    /// are this point's, not those held over the last step. Only a model whose outputs
    /// depend on when its input was taken (a sampler) needs to know.
    fn values_set(&mut self) {}

    /// Outputs computed only when one of them is read (by `update_deferred`), not by
    /// every `update_outputs`: costly ones that an importer need not read every step.
    fn deferred() -> &'static [usize] {
        &[]
    }

    /// Computes the deferred outputs, after `update_outputs` at the same inputs and time.
    fn update_deferred(&mut self, _vars: &mut Vars, _time: f64) -> Result<(), String> {
        Ok(())
    }

    /// Deferred variables that some states leave without a value (the accelerations at a
    /// singularity): `update_deferred` sets them to NaN there, a read of one is refused
    /// with Discard (why: `why_undefined`) and the other variables still read.
    fn partial() -> &'static [usize] {
        &[]
    }

    /// Why the `partial` variables have no value at the current state and `time`.
    fn why_undefined(&self, _vars: &Vars, _time: f64) -> String {
        "not defined at this state".into()
    }

    /// Advances the internal state from `time` over `h`, inputs held.
    fn step(&mut self, vars: &mut Vars, time: f64, h: f64) -> StepResult;

    /// The internal state (what is not in `Vars`) as numbers, for FMU state serialization.
    fn save(&self, out: &mut Vec<f64>);

    /// Restores what `save` wrote. Refuses data of the wrong length or with invalid values.
    fn restore(&mut self, data: &[f64]) -> Result<(), String>;

    /// Whether a restored internal state fits the instance it goes into (`at`): a state
    /// that only event updates make (Model Exchange) is refused elsewhere.
    fn check_restored(&self, _vars: &Vars, _at: &Restoring) -> Result<(), String> {
        Ok(())
    }

    // ---- continuous time (Model Exchange): models that integrate their own states in
    // `step` may also hand them to an outside solver. The defaults are a model without.

    /// Number of continuous states.
    fn state_count() -> usize {
        0
    }
    /// Number of event indicators (functions whose sign change is an event).
    fn indicator_count() -> usize {
        0
    }
    /// The continuous states, in the order of the XML's ModelStructure/Derivatives.
    fn states(&self, _x: &mut [f64]) {}
    /// Sets the continuous states; refuses values the model cannot take.
    fn set_states(&mut self, _x: &[f64]) -> Result<(), String> {
        Err("this model has no continuous states".into())
    }
    /// The states' nominal magnitudes.
    fn nominals(&self, x: &mut [f64]) {
        x.fill(1.0);
    }
    /// The derivatives of the states at `time` with the inputs and parameters in `vars`.
    /// Err: the model cannot be evaluated there (the solver should try a smaller step).
    fn derivatives(&self, _vars: &Vars, _time: f64, _dx: &mut [f64]) -> Result<(), String> {
        Err("this model has no continuous states".into())
    }
    /// The event indicators at the current states.
    fn indicators(&self, _vars: &Vars, _z: &mut [f64]) {}
    /// Updates the discrete states at `time` (an event instant, or the start).
    fn event(&mut self, _vars: &mut Vars, _time: f64) -> EventUpdate {
        EventUpdate {
            next_time: None,
            stop: None,
        }
    }
    /// Why the continuous time may not be set to `time` (before the last event instant:
    /// discrete states cannot be undone), if it may not.
    fn check_time(&self, _vars: &Vars, _time: f64) -> Result<(), String> {
        Ok(())
    }
}

/// `Model` made object-safe, so that one FMI layer can hold any model.
pub trait DynModel {
    fn info(&self) -> &'static ModelInfo;
    fn check(&self, vr: usize, value: f64) -> Result<(), String>;
    fn checks(&self, vr: usize) -> bool;
    fn initialize(&mut self, vars: &mut Vars, time: f64) -> Result<(), String>;
    fn update_outputs(&mut self, vars: &mut Vars, time: f64) -> Result<(), String>;
    fn values_set(&mut self);
    fn deferred(&self) -> &'static [usize];
    fn update_deferred(&mut self, vars: &mut Vars, time: f64) -> Result<(), String>;
    fn partial(&self) -> &'static [usize];
    fn why_undefined(&self, vars: &Vars, time: f64) -> String;
    fn step(&mut self, vars: &mut Vars, time: f64, h: f64) -> StepResult;
    fn save(&self, out: &mut Vec<f64>);
    fn restore(&mut self, data: &[f64]) -> Result<(), String>;
    fn check_restored(&self, vars: &Vars, at: &Restoring) -> Result<(), String>;
    fn clone_box(&self) -> Box<dyn DynModel>;
    /// A fresh model of the same kind, in its start state.
    fn fresh(&self) -> Box<dyn DynModel>;
    fn state_count(&self) -> usize;
    fn indicator_count(&self) -> usize;
    fn states(&self, x: &mut [f64]);
    fn set_states(&mut self, x: &[f64]) -> Result<(), String>;
    fn nominals(&self, x: &mut [f64]);
    fn derivatives(&self, vars: &Vars, time: f64, dx: &mut [f64]) -> Result<(), String>;
    fn indicators(&self, vars: &Vars, z: &mut [f64]);
    fn event(&mut self, vars: &mut Vars, time: f64) -> EventUpdate;
    fn check_time(&self, vars: &Vars, time: f64) -> Result<(), String>;
}

impl<M: Model> DynModel for M {
    fn info(&self) -> &'static ModelInfo {
        M::info()
    }
    fn check(&self, vr: usize, value: f64) -> Result<(), String> {
        Model::check(self, vr, value)
    }
    fn checks(&self, vr: usize) -> bool {
        M::checks(vr)
    }
    fn initialize(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        Model::initialize(self, vars, time)
    }
    fn update_outputs(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        Model::update_outputs(self, vars, time)
    }
    fn values_set(&mut self) {
        Model::values_set(self)
    }
    fn deferred(&self) -> &'static [usize] {
        M::deferred()
    }
    fn update_deferred(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        Model::update_deferred(self, vars, time)
    }
    fn partial(&self) -> &'static [usize] {
        M::partial()
    }
    fn why_undefined(&self, vars: &Vars, time: f64) -> String {
        Model::why_undefined(self, vars, time)
    }
    fn step(&mut self, vars: &mut Vars, time: f64, h: f64) -> StepResult {
        Model::step(self, vars, time, h)
    }
    fn save(&self, out: &mut Vec<f64>) {
        Model::save(self, out)
    }
    fn restore(&mut self, data: &[f64]) -> Result<(), String> {
        Model::restore(self, data)
    }
    fn check_restored(&self, vars: &Vars, at: &Restoring) -> Result<(), String> {
        Model::check_restored(self, vars, at)
    }
    fn clone_box(&self) -> Box<dyn DynModel> {
        Box::new(self.clone())
    }
    fn fresh(&self) -> Box<dyn DynModel> {
        Box::new(M::new())
    }
    fn state_count(&self) -> usize {
        M::state_count()
    }
    fn indicator_count(&self) -> usize {
        M::indicator_count()
    }
    fn states(&self, x: &mut [f64]) {
        Model::states(self, x)
    }
    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        Model::set_states(self, x)
    }
    fn nominals(&self, x: &mut [f64]) {
        Model::nominals(self, x)
    }
    fn derivatives(&self, vars: &Vars, time: f64, dx: &mut [f64]) -> Result<(), String> {
        Model::derivatives(self, vars, time, dx)
    }
    fn indicators(&self, vars: &Vars, z: &mut [f64]) {
        Model::indicators(self, vars, z)
    }
    fn check_time(&self, vars: &Vars, time: f64) -> Result<(), String> {
        Model::check_time(self, vars, time)
    }
    fn event(&mut self, vars: &mut Vars, time: f64) -> EventUpdate {
        Model::event(self, vars, time)
    }
}
