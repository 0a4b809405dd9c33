//! FMI 2.0's state machines, Co-Simulation (section 4.2.4) and Model Exchange (section
//! 3.2.3): in which phases each group of functions may be called, and the standard's names
//! for the phases and types. In Model Exchange an event update that sets
//! terminateSimulation leaves the instance in Event Mode, where every Event Mode call stays
//! allowed (the importer should terminate); StepFailed is a Co-Simulation state.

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
pub const SETUP: &[Phase] = &[Instantiated];
pub const EXIT_INIT: &[Phase] = &[InitializationMode];
pub const TERMINATE: &[Phase] = &[StepComplete, StepFailed];
pub const GET: &[Phase] = &[
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
];
pub const SET: &[Phase] = &[Instantiated, InitializationMode, StepComplete];
pub const DO_STEP: &[Phase] = &[StepComplete];
pub const OUTPUT_DERIVATIVES: &[Phase] = &[StepComplete, StepFailed, Terminated, Error];
pub const STATUS: &[Phase] = &[StepComplete, StepFailed, Terminated];
pub const NONE: &[Phase] = &[];

fn phase_name(p: Phase) -> &'static str {
    match p {
        Instantiated => "Instantiated",
        InitializationMode => "InitializationMode",
        StepComplete => "StepComplete",
        StepFailed => "StepFailed",
        Terminated => "Terminated",
        Error => "Error",
        Fatal => "Fatal",
        ContinuousTimeMode => "ContinuousTimeMode",
        EventMode => "EventMode",
    }
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

const CO_SIMULATION: Rules = Rules {
    prefix: "fmi2",
    free_state_fn: "fmi2FreeFMUstate",
    state_size_fn: "fmi2SerializedFMUstateSize",
    time_is_a_variable: false,
    phase_name,
    type_name,
    any: ANY_BUT_FATAL,
    setup: SETUP,
    exit_init: EXIT_INIT,
    terminate: TERMINATE,
    get: GET,
    set: SET,
    do_step: DO_STEP,
    model_exchange: false,
    partial_step: Status::Discard,
    logging_on_is_all: false,
};

pub static RULES: Rules = CO_SIMULATION;

/// Model Exchange.
pub mod me {
    use super::*;

    pub const ANY_BUT_FATAL: &[Phase] = &[
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        StepFailed,
        Terminated,
        Error,
    ];
    pub const GET: &[Phase] = &[
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        StepFailed,
        Terminated,
        Error,
    ];
    pub const SET: &[Phase] = &[
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
    ];
    pub const TERMINATE: &[Phase] = &[EventMode, ContinuousTimeMode, StepFailed];
    /// fmi2SetTime (and FMI 3.0's fmi3SetContinuousStates, fmi3CompletedIntegratorStep):
    /// Continuous-Time Mode only (Event Mode too for an FMU without
    /// continuous states, which this Model Exchange FMU is not).
    pub const SET_TIME: &[Phase] = &[ContinuousTimeMode];
    pub const CONTINUOUS_TIME: &[Phase] = &[ContinuousTimeMode];
    pub const ENTER_EVENT: &[Phase] = &[EventMode, ContinuousTimeMode];
    pub const EVENT: &[Phase] = &[EventMode];
    /// States, derivatives and event indicators.
    pub const EVALUATE: &[Phase] = GET;
    /// The nominals (and FMI 3.0's numbers of states and event indicators).
    pub const NOMINALS: &[Phase] = &[
        Instantiated,
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        StepFailed,
        Terminated,
        Error,
    ];

    pub static RULES: Rules = Rules {
        any: ANY_BUT_FATAL,
        terminate: TERMINATE,
        get: GET,
        set: SET,
        do_step: NONE,
        model_exchange: true,
        ..CO_SIMULATION
    };
}
