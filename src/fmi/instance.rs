//! One FMU instance, generic over the model and over the FMI version: the Co-Simulation
//! state machine, the call and argument checks, stepping, FMU states and logging
//! (variable access is in `instance/values.rs`). Which call is allowed in which state comes
//! from the front's `Rules` (fmi2/phases.rs, fmi3/phases.rs). Safe Rust: a front hands it
//! slices and strings, and gets back a `Status`.

mod model_exchange;
mod values;

pub use model_exchange::{EventInfo, Quantity};

use super::snapshot::{self, Snapshot};
use crate::model::{DynModel, ModelInfo, StepResult, VarInfo, VarType, Vars};
use std::ops::Range;

/// Mirrors fmi2Status and fmi3Status (the same codes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// States of the state machines that this FMU can be in, by FMI 2.0's names: Co-Simulation
/// (FMI 3.0 calls StepComplete Step Mode; StepFailed is Step Mode after a step that was
/// discarded with terminateSimulation) and, for Model Exchange, ContinuousTimeMode and
/// EventMode (StepFailed there: Event Mode after terminateSimulation). There is no
/// asynchronous step and no configuration mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated = 0,
    InitializationMode = 1,
    StepComplete = 2,
    StepFailed = 3,
    Terminated = 4,
    Error = 5,
    Fatal = 6,
    /// Model Exchange: between time instants the importer's solver integrates the states;
    /// at them, discrete states change.
    ContinuousTimeMode = 7,
    EventMode = 8,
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
            ContinuousTimeMode,
            EventMode,
        ]
        .into_iter()
        .find(|p| *p as u8 == c)
    }
}

/// Which phases allow which group of calls, and how a standard names things: each front
/// has one (`fmi2::phases::RULES`, `fmi3::phases::RULES`).
pub struct Rules {
    /// The function-name prefix, "fmi2" or "fmi3", for messages that name other functions.
    pub prefix: &'static str,
    /// fmi2FreeFMUstate / fmi3FreeFMUState and the state-size query, for messages.
    pub free_state_fn: &'static str,
    pub state_size_fn: &'static str,
    /// Whether the independent variable (time, the table's last row) has a value reference:
    /// FMI 3.0 declares it, in FMI 2.0 it is implicit.
    pub time_is_a_variable: bool,
    /// The standard's name of each phase, for messages.
    pub phase_name: fn(Phase) -> &'static str,
    /// The standard's name of each variable type (Real / Float64 ...), for messages.
    pub type_name: fn(VarType) -> &'static str,
    /// Debug logging, FMU states, reset.
    pub any: &'static [Phase],
    /// Setting up the experiment and entering initialization mode.
    pub setup: &'static [Phase],
    pub exit_init: &'static [Phase],
    pub terminate: &'static [Phase],
    pub get: &'static [Phase],
    pub set: &'static [Phase],
    pub do_step: &'static [Phase],
    /// Model Exchange (the importer integrates the states) rather than Co-Simulation: the
    /// phase after initialization is Event Mode, and an event update holds the discrete
    /// states from there on.
    pub model_exchange: bool,
    /// What a step that stops early returns. FMI 2.0: fmi2Discard, the slave computed only
    /// a subinterval (fmi2LastSuccessfulTime says which). FMI 3.0: fmi3Discard would mean
    /// "the FMU is in the same state as before the call", so the partial step is reported
    /// as fmi3DoStep describes it: OK with terminateSimulation and lastSuccessfulTime.
    pub partial_step: Status,
    /// FMI 3.0 (2.3.1): loggingOn = true enables every category, false every one, the
    /// status messages too (the callback is then never called). FMI 2.0 leaves status
    /// messages to the FMU: they stay on, and loggingOn leaves the per-call trace off.
    pub logging_on_is_all: bool,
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
    rules: &'static Rules,
    model: Box<dyn DynModel>,
    vars: Vars,
    phase: Phase,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Model Exchange: the last event instant (the start, or the last fmi?EnterEventMode);
    /// time cannot be set before it, the discrete states there cannot be undone.
    event_time: f64,
    /// Outputs are stale: recompute before the next read.
    dirty: bool,
    log_sink: LogSink,
    /// Enabled flag per declared log category, in XML order.
    log_enabled: Vec<bool>,
    /// Value references of the Real variables the model computes (outputs, locals,
    /// calculated parameters): checked for finiteness whenever they are recomputed.
    computed: Vec<Range<usize>>,
    /// The computed variables the model makes only when read (`Model::deferred`), and
    /// whether their values are older than the other outputs'.
    computed_deferred: Vec<Range<usize>>,
    deferred_stale: bool,
    /// The deferred variables some states leave undefined (NaN, `Model::partial`): not in
    /// `computed_deferred`, a read of one is refused with Discard.
    partial: &'static [usize],
    /// Per variable, what the checks of a get or set need, precomputed (values.rs).
    access: Vec<values::Access>,
    /// Per variable, the phases in which any finite Real may be set (0 for other types):
    /// `Access::free` of the Real variables, on its own for fmi2SetReal's loop.
    free_reals: Vec<u16>,
    /// Index of the logCalls category.
    calls: Option<usize>,
    /// FMI 3.0: the importer allows a step to return early (earlyReturnAllowed).
    early_return_allowed: bool,
}

/// The Real variables the model computes (outputs, locals, calculated parameters) whose
/// value reference passes `keep`, as runs of consecutive value references (a run is a
/// slice of the values, checked in one short loop).
fn computed_reals(info: &ModelInfo, keep: impl Fn(usize) -> bool) -> Vec<Range<usize>> {
    let computed = |v: &&VarInfo| v.ty == VarType::Real && v.causality.is_computed();
    let vrs = info.variables.iter().filter(computed).map(|v| v.vr);
    let mut runs: Vec<Range<usize>> = Vec::new();
    for vr in vrs.filter(|&vr| keep(vr)) {
        match runs.last_mut() {
            Some(r) if r.end == vr => r.end += 1,
            _ => runs.push(vr..vr + 1),
        }
    }
    runs
}

/// The result type of the checks inside one call: Err carries the status to return.
pub type Check<T = ()> = Result<T, Status>;

impl Instance {
    pub fn new(
        model: Box<dyn DynModel>,
        rules: &'static Rules,
        logging_on: bool,
        log_sink: LogSink,
    ) -> Instance {
        let info = model.info();
        let access = values::access_table(info, model.as_ref());
        let deferred = model.deferred();
        let partial = model.partial();
        let mut inst = Instance {
            info,
            rules,
            vars: Vars::new(info),
            model,
            phase: Phase::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            event_time: 0.0,
            dirty: true,
            log_sink,
            log_enabled: Vec::new(),
            computed: computed_reals(info, |vr| !deferred.contains(&vr)),
            computed_deferred: computed_reals(info, |vr| {
                deferred.contains(&vr) && !partial.contains(&vr)
            }),
            deferred_stale: true,
            partial,
            free_reals: values::free_reals(&access),
            access,
            calls: info.log_categories.iter().position(|c| c.0 == "logCalls"),
            early_return_allowed: false,
        };
        // loggingOn turns on every category but the per-call trace: importers built on the
        // FMI Library always pass fmi2True, and tracing every call costs more than the call.
        // fmi2SetDebugLogging turns logCalls on (by name, or with all categories).
        let strict = rules.logging_on_is_all;
        inst.log_enabled = info
            .log_categories
            .iter()
            .map(|(name, _)| match strict {
                true => logging_on,
                false => (logging_on && *name != "logCalls") || name.starts_with("logStatus"),
            })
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
    pub fn rules(&self) -> &'static Rules {
        self.rules
    }
    pub fn early_return_allowed(&self) -> bool {
        self.early_return_allowed
    }
    pub fn allow_early_return(&mut self, allowed: bool) {
        self.early_return_allowed = allowed;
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
        if self.tracing() {
            (self.log_sink)(Status::Ok, "logCalls", &f());
        }
    }

    /// Whether calls are traced (logCalls on). Checked on every call: the category's
    /// index is looked up once.
    #[inline]
    fn tracing(&self) -> bool {
        self.calls.is_some_and(|i| self.log_enabled[i])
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
        self.trace(|| {
            let phase = (self.rules.phase_name)(self.phase);
            format!("{func}({}) in state {phase}", args())
        });
        self.allowed_now(func, allowed)
    }

    /// The call-sequence check of `begin` without the trace (for a check that must come
    /// before the arguments' while the call's own `begin` follows).
    pub fn allowed_now(&mut self, func: &str, allowed: &[Phase]) -> Check {
        if allowed.contains(&self.phase) {
            return Ok(());
        }
        let phase = (self.rules.phase_name)(self.phase);
        if self.phase == Phase::Fatal {
            let free = format!("{}FreeInstance", self.rules.prefix);
            self.log(Status::Fatal, "logStatusFatal", &format!("{func}: the instance is in state {phase} after an internal error; only {free} is allowed"));
            Err(Status::Fatal)
        } else {
            Err(self.error(
                func,
                &format!("illegal call sequence: {func} is not allowed in state {phase}"),
            ))
        }
    }

    /// Refuses a function of the other interface type than the instance's (a step on a
    /// Model Exchange instance, derivatives of a Co-Simulation one).
    pub fn require_interface(&mut self, func: &str, model_exchange: bool) -> Check {
        if self.rules.model_exchange == model_exchange {
            return Ok(());
        }
        let (is, was) = if model_exchange {
            ("Model Exchange", "Co-Simulation")
        } else {
            ("Co-Simulation", "Model Exchange")
        };
        Err(self.error(
            func,
            &format!("{func} is a {is} function, but this instance was instantiated for {was}"),
        ))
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

    pub fn set_debug_logging(&mut self, func: &str, on: bool, categories: &[&str]) -> Status {
        if let Err(s) = self.begin(func, self.rules.any) {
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
                        func,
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
        func: &str,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        let args =
            || format!("tolerance = {tolerance:?}, startTime = {start}, stopTime = {stop:?}");
        if let Err(s) = self.begin_with(func, self.rules.setup, args) {
            return s;
        }
        if !start.is_finite() {
            return self.error(func, &format!("startTime = {start} is not a finite number"));
        }
        if let Some(t) = tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return self.error(
                    func,
                    &format!("tolerance = {t} must be a finite number >= 0"),
                );
            }
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return self.error(
                    func,
                    &format!("stopTime = {stop} must be finite and not before startTime = {start}"),
                );
            }
        }
        self.start_time = start;
        self.time = start;
        self.event_time = start;
        self.stop_time = stop;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self, func: &str) -> Status {
        if let Err(s) = self.begin(func, self.rules.setup) {
            return s;
        }
        self.time = self.start_time;
        self.event_time = self.start_time;
        self.phase = Phase::InitializationMode;
        self.dirty = true;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self, func: &str) -> Status {
        if let Err(s) = self.begin(func, self.rules.exit_init) {
            return s;
        }
        // Every output once, deferred or not, so that initialization fails where any fails.
        let t = self.start_time;
        let r = (self.model.initialize(&mut self.vars, t))
            .and_then(|()| self.model.update_deferred(&mut self.vars, t))
            .and_then(|()| self.finite(&self.computed))
            .and_then(|()| self.finite(&self.computed_deferred))
            .and_then(|()| self.defined(self.partial.iter().map(|&vr| vr as u32)));
        if let Err(e) = r {
            return self.error(func, &format!("initialization failed: {e}"));
        }
        self.dirty = true;
        if self.rules.model_exchange {
            // The discrete states of the start; a stop there is reported by the event
            // update the importer makes next (fmi2NewDiscreteStates).
            self.phase = Phase::EventMode;
            self.model.event(&mut self.vars, self.start_time);
        } else {
            self.phase = Phase::StepComplete;
        }
        self.event(|| format!("initialized at t = {}", self.time));
        Status::Ok
    }

    pub fn terminate(&mut self, func: &str) -> Status {
        if let Err(s) = self.begin(func, self.rules.terminate) {
            return s;
        }
        self.phase = Phase::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self, func: &str) -> Status {
        if let Err(s) = self.begin(func, self.rules.any) {
            return s;
        }
        self.vars = Vars::new(self.info);
        self.model = self.model.fresh();
        self.phase = Phase::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.event_time = 0.0;
        self.dirty = true;
        Status::Ok
    }

    // ---- stepping ----------------------------------------------------------------------

    pub fn do_step(&mut self, func: &str, t: f64, h: f64) -> Status {
        let args = || format!("currentCommunicationPoint = {t}, communicationStepSize = {h}");
        if let Err(s) = self.begin_with(func, self.rules.do_step, args) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            return self.error(
                func,
                &format!("communicationStepSize = {h} must be a finite number > 0"),
            );
        }
        let tol = TIME_TOLERANCE * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return self.error(
                func,
                &format!(
                    "currentCommunicationPoint = {t} does not match the FMU's time {}",
                    self.time
                ),
            );
        }
        let end = t + h;
        if !end.is_finite() {
            return self.error(
                func,
                &format!("the step from {t} by {h} ends at {end}, not a finite time"),
            );
        }
        if end <= t {
            return self.error(
                func,
                &format!(
                    "communicationStepSize = {h:e} does not advance the time {t} in double precision (the spacing of doubles there is {:e} s)",
                    ulp(t)
                ),
            );
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return self.error(
                    func,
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
                let message =
                    format!("{func}: the step from {t} by {h} stopped at t = {time}: {reason}");
                match self.rules.partial_step {
                    Status::Discard => self.log(Status::Discard, "logStatusDiscard", &message),
                    _ => self.log(
                        Status::Warning,
                        "logStatusWarning",
                        &format!(
                            "{message} (terminateSimulation = true, lastSuccessfulTime = {time})"
                        ),
                    ),
                }
                self.rules.partial_step
            }
            StepResult::Failed(reason) => self.error(func, &reason),
        }
    }

    // ---- FMU state -------------------------------------------------------------------

    pub fn snapshot(&mut self, func: &str) -> Check<Snapshot> {
        self.begin(func, self.rules.any)?;
        Ok(Snapshot {
            identifier: self.info.identifier,
            phase: self.phase,
            model_exchange: self.rules.model_exchange,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            event_time: self.event_time,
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

    pub fn restore(&mut self, func: &str, s: &Snapshot) -> Status {
        if let Err(st) = self.begin(func, self.rules.any) {
            return st;
        }
        if s.identifier != self.info.identifier {
            return self.error(
                func,
                &format!(
                    "the FMU state belongs to model {}, not {}",
                    s.identifier, self.info.identifier
                ),
            );
        }
        if let Err(e) = self.fits(s) {
            return self.error(func, &e);
        }
        self.phase = s.phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.event_time = s.event_time;
        self.dirty = s.dirty;
        // The snapshot's deferred outputs may be older than its other outputs.
        self.deferred_stale = true;
        self.vars = s.vars.clone();
        self.model = s.model.clone_box();
        Status::Ok
    }

    /// Why state `s` cannot go into this instance: taken from the other interface type, or
    /// in a state this instance does not have.
    fn fits(&self, s: &Snapshot) -> Result<(), String> {
        let kind = |me: bool| {
            if me {
                "Model Exchange"
            } else {
                "Co-Simulation"
            }
        };
        let mine = kind(self.rules.model_exchange);
        if s.model_exchange != self.rules.model_exchange {
            let theirs = kind(s.model_exchange);
            return Err(format!("the FMU state was taken from a {theirs} instance; this is a {mine} instance, whose states and events differ"));
        }
        if !self.rules.any.contains(&s.phase) {
            let phase = (self.rules.phase_name)(s.phase);
            return Err(format!(
                "the FMU state was taken in state {phase}, which a {mine} instance does not have"
            ));
        }
        Ok(())
    }

    pub fn serialize(&mut self, func: &str, s: &Snapshot) -> Check<Vec<u8>> {
        self.begin(func, self.rules.any)?;
        if s.identifier != self.info.identifier {
            return Err(self.error(
                func,
                &format!(
                    "the FMU state belongs to model {}, not {}",
                    s.identifier, self.info.identifier
                ),
            ));
        }
        let times = snapshot::Times {
            time: s.time,
            start: s.start_time,
            stop: s.stop_time,
            event: s.event_time,
        };
        if let Err(e) = snapshot::validate(self.info, s.model.as_ref(), &times, s.vars.values()) {
            return Err(self.error(
                func,
                &format!("this FMU state cannot be serialized, it could not be read back: {e}"),
            ));
        }
        Ok(snapshot::serialize(self.info, s))
    }

    pub fn deserialize(&mut self, func: &str, bytes: &[u8]) -> Check<Snapshot> {
        self.begin(func, self.rules.any)?;
        let mut model = self.model.fresh();
        match snapshot::deserialize(self.info, bytes, &mut model)
            .and_then(|s| self.fits(&s).map(|()| s))
        {
            Ok(s) => Ok(s),
            Err(e) => Err(self.error(func, &format!("the serialized FMU state is invalid: {e}"))),
        }
    }
}
