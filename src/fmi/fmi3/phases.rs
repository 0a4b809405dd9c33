//! FMI 3.0's Co-Simulation state machine (section 4.2.1) as far as this FMU has it: no
//! Configuration, Event or Intermediate Update Mode (hasEventMode, providesIntermediateUpdate
//! false, no structural parameters). Step Mode is `StepComplete`; `StepFailed` is Step Mode
//! after a step discarded with terminateSimulation = true, where only getting values,
//! FMU states, fmi3Terminate and fmi3Reset remain.

use crate::fmi::instance::Phase::{self, *};
use crate::fmi::instance::{Rules, Status};
use crate::model::VarType;

pub const ANY_BUT_FATAL: &[Phase] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];
pub const ENTER_INIT: &[Phase] = &[Instantiated];
pub const EXIT_INIT: &[Phase] = &[InitializationMode];
pub const TERMINATE: &[Phase] = &[StepComplete, StepFailed];
/// Getting values: in Instantiated the start values (2.3.2), later any value.
pub const GET: &[Phase] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];
pub const SET: &[Phase] = &[Instantiated, InitializationMode, StepComplete];
pub const DO_STEP: &[Phase] = &[StepComplete];
/// The variable-dependency queries: whenever the model structure is fixed.
pub const DEPENDENCIES: &[Phase] = &[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
];
/// Configuration Mode could be entered from here, if the FMU had structural parameters.
pub const CONFIGURATION: &[Phase] = &[Instantiated, StepComplete];
/// Calls that need a mode this FMU never is in (Event Mode, Configuration Mode).
pub const NONE: &[Phase] = &[];

fn phase_name(p: Phase) -> &'static str {
    match p {
        Instantiated => "Instantiated",
        InitializationMode => "Initialization Mode",
        StepComplete => "Step Mode",
        StepFailed => "Step Mode after a step that stopped early (terminateSimulation = true)",
        Terminated => "Terminated",
        Error => "Error",
        Fatal => "Fatal",
        ContinuousTimeMode => "Continuous-Time Mode",
        EventMode => "Event Mode",
    }
}

pub fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

const CO_SIMULATION: Rules = Rules {
    prefix: "fmi3",
    free_state_fn: "fmi3FreeFMUState",
    state_size_fn: "fmi3SerializedFMUStateSize",
    time_is_a_variable: true,
    phase_name,
    type_name,
    any: ANY_BUT_FATAL,
    setup: ENTER_INIT,
    exit_init: EXIT_INIT,
    terminate: TERMINATE,
    get: GET,
    set: SET,
    do_step: DO_STEP,
    model_exchange: false,
    partial_step: Status::Ok,
    logging_on_is_all: true,
};

pub static RULES: Rules = CO_SIMULATION;

/// Model Exchange (section 3.2, and the common states of section 2.3): Event Mode after
/// Initialization Mode and every event update, Continuous-Time Mode between events.
/// An event update that sets terminateSimulation leaves the instance in Event Mode (the
/// importer should terminate); StepFailed is not reached in Model Exchange, and the lists
/// name it only for FMU states saved by earlier versions.
pub mod me {
    use super::*;
    // FMI 3.0's Model Exchange states allow the same calls as FMI 2.0's, but for
    // fmi3EnterEventMode (below).
    pub use crate::fmi::fmi2::phases::me::{
        ANY_BUT_FATAL, CONTINUOUS_TIME, EVALUATE, EVENT, SET, TERMINATE,
    };

    /// Getting values: in Instantiated the start values (2.3.2), later any value.
    pub const GET: &[Phase] = &[
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        StepFailed,
        Terminated,
        Error,
    ];
    /// fmi3GetNominalsOfContinuousStates: from Initialization Mode on (3.2, 2.3.3).
    pub const NOMINALS: &[Phase] = &[
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        StepFailed,
        Terminated,
        Error,
    ];
    /// fmi3GetNumberOfContinuousStates and ...EventIndicators: Instantiated and Event Mode
    /// (StepFailed is Event Mode too), where the model structure can change.
    pub const COUNTS: &[Phase] = &[Instantiated, EventMode, StepFailed];

    /// From Continuous-Time Mode (FMI 2.0 allows Event Mode too; FMI 3.0 does not).
    pub const ENTER_EVENT: &[Phase] = CONTINUOUS_TIME;
    /// The variable-dependency queries: whenever the model structure is fixed.
    pub const DEPENDENCIES: &[Phase] = &[
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        StepFailed,
        Terminated,
    ];

    fn phase_name(p: Phase) -> &'static str {
        match p {
            StepFailed => "Event Mode after an event update that set terminateSimulation",
            _ => super::phase_name(p),
        }
    }

    pub static RULES: Rules = Rules {
        phase_name,
        any: ANY_BUT_FATAL,
        terminate: TERMINATE,
        get: GET,
        set: SET,
        do_step: NONE,
        model_exchange: true,
        ..CO_SIMULATION
    };
}
