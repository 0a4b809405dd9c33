//! One FMU instance, generic over the model: the FMI 2.0 Co-Simulation state machine,
//! the call and argument checks, stepping, FMU states and logging (variable access is in
//! `instance/values.rs`). Safe Rust: the C layer hands it slices and strings, and gets
//! back a `Status`.

mod values;

use super::state::{self, Snapshot};
use crate::model::{DynModel, ModelInfo, StepResult, VarType, Vars};

/// Mirrors fmi2Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// States of the FMI 2.0 Co-Simulation state machine that this FMU can be in. (There is
/// no asynchronous step, so stepInProgress and stepCanceled never occur.)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 0,
    InitializationMode = 1,
    StepComplete = 2,
    StepFailed = 3,
    Terminated = 4,
    Error = 5,
    Fatal = 6,
}

impl Phase {
    pub fn from_code(c: u8) -> Option<Phase> {
        use Phase::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
            Fatal,
        ]
        .into_iter()
        .find(|p| *p as u8 == c)
    }
    fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "InitializationMode",
            Phase::StepComplete => "StepComplete",
            Phase::StepFailed => "StepFailed",
            Phase::Terminated => "Terminated",
            Phase::Error => "Error",
            Phase::Fatal => "Fatal",
        }
    }
}

/// Phases in which each group of functions may be called (FMI 2.0, section 4.2.4).
pub mod allowed {
    use super::Phase::{self, *};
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
}

/// fmi2StatusKind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
}

impl StatusKind {
    pub fn from_code(c: i32) -> Option<StatusKind> {
        match c {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
}

/// The spacing of doubles at `x`.
pub fn ulp(x: f64) -> f64 {
    let a = x.abs();
    if a.is_finite() {
        f64::from_bits(a.to_bits() + 1) - a
    } else {
        f64::NAN
    }
}

/// Receives every message: (status, category, preformatted message).
pub type LogSink = Box<dyn Fn(Status, &str, &str)>;

/// Relative tolerance when comparing a communication point with the instance's time and
/// the end of a step with the stop time.
pub const TIME_TOLERANCE: f64 = 1e-9;

pub struct Instance {
    info: &'static ModelInfo,
    model: Box<dyn DynModel>,
    vars: Vars,
    phase: Phase,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Outputs are stale: recompute before the next read.
    dirty: bool,
    log_sink: LogSink,
    /// Enabled flag per declared log category, in XML order.
    log_enabled: Vec<bool>,
    /// Value references of the Real variables the model computes (outputs, locals,
    /// calculated parameters): checked for finiteness whenever they are recomputed.
    computed: Vec<usize>,
}

/// The result type of the checks inside one call: Err carries the status to return.
type Check<T = ()> = Result<T, Status>;

impl Instance {
    pub fn new(model: Box<dyn DynModel>, logging_on: bool, log_sink: LogSink) -> Instance {
        let info = model.info();
        let mut inst = Instance {
            info,
            vars: Vars::new(info),
            model,
            phase: Phase::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            dirty: true,
            log_sink,
            log_enabled: Vec::new(),
            computed: info
                .variables
                .iter()
                .filter(|v| v.ty == VarType::Real && v.causality.is_computed())
                .map(|v| v.vr)
                .collect(),
        };
        // loggingOn turns on every category but the per-call trace: importers built on the
        // FMI Library always pass fmi2True, and tracing every call costs more than the call.
        // fmi2SetDebugLogging turns logCalls on (by name, or with all categories).
        inst.log_enabled = info
            .log_categories
            .iter()
            .map(|(name, _)| (logging_on && *name != "logCalls") || name.starts_with("logStatus"))
            .collect();
        inst
    }

    pub fn info(&self) -> &'static ModelInfo {
        self.info
    }
    pub fn phase(&self) -> Phase {
        self.phase
    }
    pub fn time(&self) -> f64 {
        self.time
    }

    // ---- logging -------------------------------------------------------------------

    fn category_enabled(&self, category: &str) -> bool {
        self.info
            .log_categories
            .iter()
            .position(|(n, _)| *n == category)
            .is_some_and(|i| self.log_enabled[i])
    }

    /// Logs `message` under `category` if that category is enabled.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        if self.category_enabled(category) {
            (self.log_sink)(status, category, message);
        }
    }

    fn trace(&self, f: impl FnOnce() -> String) {
        if self.category_enabled("logCalls") {
            (self.log_sink)(Status::Ok, "logCalls", &f());
        }
    }

    fn event(&self, f: impl FnOnce() -> String) {
        if self.category_enabled("logEvents") {
            (self.log_sink)(Status::Ok, "logEvents", &f());
        }
    }

    /// Logs an error of function `func`, moves to the Error state and returns fmi2Error.
    pub fn error(&mut self, func: &str, message: &str) -> Status {
        self.log(
            Status::Error,
            "logStatusError",
            &format!("{func}: {message}"),
        );
        if self.phase != Phase::Fatal {
            self.phase = Phase::Error;
        }
        Status::Error
    }

    /// Logs a fatal error (an internal failure) and makes the instance unusable.
    pub fn fatal(&mut self, func: &str, message: &str) -> Status {
        self.log(
            Status::Fatal,
            "logStatusFatal",
            &format!("{func}: {message}"),
        );
        self.phase = Phase::Fatal;
        Status::Fatal
    }

    /// Every call starts here: the call-sequence check of the standard's state machine.
    pub fn begin(&mut self, func: &str, allowed: &[Phase]) -> Check {
        self.begin_with(func, allowed, String::new)
    }

    /// `begin`, with the call's arguments for the logCalls trace (formatted only when
    /// that category is on).
    pub fn begin_with(
        &mut self,
        func: &str,
        allowed: &[Phase],
        args: impl FnOnce() -> String,
    ) -> Check {
        self.trace(|| format!("{func}({}) in state {}", args(), self.phase.name()));
        if allowed.contains(&self.phase) {
            Ok(())
        } else if self.phase == Phase::Fatal {
            self.log(Status::Fatal, "logStatusFatal", &format!("{func}: the instance is in state Fatal after an internal error; only fmi2FreeInstance is allowed"));
            Err(Status::Fatal)
        } else {
            let phase = self.phase.name();
            Err(self.error(
                func,
                &format!("illegal call sequence: {func} is not allowed in state {phase}"),
            ))
        }
    }

    /// The call is part of the API but this FMU does not provide it (its flag is false).
    pub fn unsupported(&mut self, func: &str, allowed: &[Phase], what: &str) -> Status {
        if let Err(s) = self.begin(func, allowed) {
            return s;
        }
        self.error(
            func,
            &format!("{what} not supported by this FMU (see its capability flags)"),
        )
    }

    // ---- logging control -----------------------------------------------------------

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        const F: &str = "fmi2SetDebugLogging";
        if let Err(s) = self.begin(F, allowed::ANY_BUT_FATAL) {
            return s;
        }
        if categories.is_empty() {
            self.log_enabled.iter_mut().for_each(|e| *e = on);
            return Status::Ok;
        }
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match self.info.log_categories.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<&str> = self.info.log_categories.iter().map(|c| c.0).collect();
                    return self.error(
                        F,
                        &format!(
                            "unknown log category '{c}'; the categories are {}",
                            known.join(", ")
                        ),
                    );
                }
            }
        }
        idx.into_iter().for_each(|i| self.log_enabled[i] = on);
        Status::Ok
    }

    // ---- life cycle ----------------------------------------------------------------

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        const F: &str = "fmi2SetupExperiment";
        let args =
            || format!("tolerance = {tolerance:?}, startTime = {start}, stopTime = {stop:?}");
        if let Err(s) = self.begin_with(F, allowed::SETUP, args) {
            return s;
        }
        if !start.is_finite() {
            return self.error(F, &format!("startTime = {start} is not a finite number"));
        }
        if let Some(t) = tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return self.error(F, &format!("tolerance = {t} must be a finite number >= 0"));
            }
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return self.error(
                    F,
                    &format!("stopTime = {stop} must be finite and not before startTime = {start}"),
                );
            }
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.begin("fmi2EnterInitializationMode", allowed::SETUP) {
            return s;
        }
        self.time = self.start_time;
        self.phase = Phase::InitializationMode;
        self.dirty = true;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.begin(F, allowed::EXIT_INIT) {
            return s;
        }
        let r = self.model.initialize(&mut self.vars, self.start_time);
        if let Err(e) = r.and_then(|()| self.outputs_finite()) {
            return self.error(F, &format!("initialization failed: {e}"));
        }
        self.dirty = true;
        self.phase = Phase::StepComplete;
        self.event(|| format!("initialized at t = {}", self.time));
        Status::Ok
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.begin("fmi2Terminate", allowed::TERMINATE) {
            return s;
        }
        self.phase = Phase::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.begin("fmi2Reset", allowed::ANY_BUT_FATAL) {
            return s;
        }
        self.vars = Vars::new(self.info);
        self.model = self.model.fresh();
        self.phase = Phase::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.dirty = true;
        Status::Ok
    }

    // ---- stepping ----------------------------------------------------------------------

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        let args = || format!("currentCommunicationPoint = {t}, communicationStepSize = {h}");
        if let Err(s) = self.begin_with(F, allowed::DO_STEP, args) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            return self.error(
                F,
                &format!("communicationStepSize = {h} must be a finite number > 0"),
            );
        }
        let tol = TIME_TOLERANCE * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return self.error(
                F,
                &format!(
                    "currentCommunicationPoint = {t} does not match the FMU's time {}",
                    self.time
                ),
            );
        }
        let end = t + h;
        if !end.is_finite() {
            return self.error(
                F,
                &format!("the step from {t} by {h} ends at {end}, not a finite time"),
            );
        }
        if end <= t {
            return self.error(
                F,
                &format!(
                    "communicationStepSize = {h:e} does not advance the time {t} in double precision (the spacing of doubles there is {:e} s)",
                    ulp(t)
                ),
            );
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return self.error(
                    F,
                    &format!("the step from {t} by {h} ends after stopTime = {stop}"),
                );
            }
        }
        match self.model.step(&mut self.vars, t, h) {
            StepResult::Done => {
                self.time = t + h;
                self.dirty = true;
                Status::Ok
            }
            StepResult::Stopped { time, reason } => {
                self.time = time;
                self.dirty = true;
                self.phase = Phase::StepFailed;
                self.log(
                    Status::Discard,
                    "logStatusDiscard",
                    &format!("{F}: the step from {t} by {h} stopped at t = {time}: {reason}"),
                );
                Status::Discard
            }
            StepResult::Failed(reason) => self.error(F, &reason),
        }
    }

    pub fn get_status(&mut self, func: &str, kind: i32) -> Check<StatusValue> {
        self.begin(func, allowed::STATUS)?;
        let Some(k) = StatusKind::from_code(kind) else {
            return Err(self.error(func, &format!("{kind} is not an fmi2StatusKind")));
        };
        let value = match (func, k) {
            ("fmi2GetRealStatus", StatusKind::LastSuccessfulTime) => StatusValue::Real(self.time),
            ("fmi2GetBooleanStatus", StatusKind::Terminated) => {
                // After a discarded step the model cannot continue (a singularity).
                StatusValue::Boolean(self.phase == Phase::StepFailed)
            }
            _ => {
                self.log(
                    Status::Discard,
                    "logStatusDiscard",
                    &format!("{func}: status {k:?} is not available (this FMU has no asynchronous steps)"),
                );
                return Err(Status::Discard);
            }
        };
        Ok(value)
    }

    // ---- FMU state -------------------------------------------------------------------

    pub fn snapshot(&mut self, func: &str) -> Check<Snapshot> {
        self.begin(func, allowed::ANY_BUT_FATAL)?;
        Ok(Snapshot {
            identifier: self.info.identifier,
            phase: self.phase,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            dirty: self.dirty,
            vars: self.vars.clone(),
            model: self.model.clone_box(),
        })
    }

    /// Overwrites `target` with the current state, reusing its memory.
    pub fn snapshot_into(&mut self, func: &str, target: &mut Snapshot) -> Status {
        match self.snapshot(func) {
            Ok(s) => {
                *target = s;
                Status::Ok
            }
            Err(s) => s,
        }
    }

    pub fn restore(&mut self, s: &Snapshot) -> Status {
        const F: &str = "fmi2SetFMUstate";
        if let Err(st) = self.begin(F, allowed::ANY_BUT_FATAL) {
            return st;
        }
        if s.identifier != self.info.identifier {
            return self.error(
                F,
                &format!(
                    "the FMU state belongs to model {}, not {}",
                    s.identifier, self.info.identifier
                ),
            );
        }
        self.phase = s.phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.dirty = s.dirty;
        self.vars = s.vars.clone();
        self.model = s.model.clone_box();
        Status::Ok
    }

    pub fn serialize(&mut self, func: &str, s: &Snapshot) -> Check<Vec<u8>> {
        self.begin(func, allowed::ANY_BUT_FATAL)?;
        if s.identifier != self.info.identifier {
            return Err(self.error(
                func,
                &format!(
                    "the FMU state belongs to model {}, not {}",
                    s.identifier, self.info.identifier
                ),
            ));
        }
        let times = state::Times {
            time: s.time,
            start: s.start_time,
            stop: s.stop_time,
        };
        if let Err(e) = state::validate(self.info, s.model.as_ref(), &times, s.vars.values()) {
            return Err(self.error(
                func,
                &format!("this FMU state cannot be serialized, it could not be read back: {e}"),
            ));
        }
        Ok(state::serialize(self.info, s))
    }

    pub fn deserialize(&mut self, bytes: &[u8]) -> Check<Snapshot> {
        const F: &str = "fmi2DeSerializeFMUstate";
        self.begin(F, allowed::ANY_BUT_FATAL)?;
        let mut model = self.model.fresh();
        match state::deserialize(self.info, bytes, &mut model) {
            Ok(s) => Ok(s),
            Err(e) => Err(self.error(F, &format!("the serialized FMU state is invalid: {e}"))),
        }
    }
}

/// The value returned by one of the fmi2Get*Status functions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StatusValue {
    Real(f64),
    Boolean(bool),
}
