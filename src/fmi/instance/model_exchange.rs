//! Model Exchange: the importer's solver integrates the model's continuous states. Time,
//! states, derivatives, event indicators and the event updates at time instants, with the
//! same call checks, logging and values as the rest of the instance.

use super::{Check, Instance, Phase, Status};

/// The arrays a Model Exchange importer reads from the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    States,
    Nominals,
    Derivatives,
    Indicators,
}

/// What an event update tells the importer (fmi2EventInfo without the flags this FMU
/// never sets).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    pub terminate: bool,
    pub next_time: Option<f64>,
}

impl Instance {
    /// The model's event update at the current time. A stop logs why and reports
    /// terminateSimulation; the instance stays in Event Mode, as the standard's state
    /// machine has no other state for it (FMI 2.0 section 3.2.3, FMI 3.0 section 3.2): the
    /// importer should call Terminate, and every Event Mode call stays allowed meanwhile
    /// (an evaluation the model cannot make there returns Discard, as anywhere).
    pub(super) fn event_update(&mut self, func: &str) -> Check<EventInfo> {
        let u = self.model.event(&mut self.vars, self.time);
        self.dirty = true;
        if let Some(why) = u.stop {
            self.log(
                Status::Warning,
                "logStatusWarning",
                &format!("{func}: terminateSimulation at t = {}: {why}", self.time),
            );
            return Ok(EventInfo {
                terminate: true,
                next_time: None,
            });
        }
        self.event(|| {
            format!(
                "{func}: event at t = {}, next time event {:?}",
                self.time, u.next_time
            )
        });
        Ok(EventInfo {
            terminate: false,
            next_time: u.next_time,
        })
    }

    /// Checks the length of a state or indicator array against the model's count.
    fn count(&mut self, func: &str, what: &str, n: usize, want: usize) -> Check {
        if n == want {
            Ok(())
        } else {
            Err(self.error(func, &format!("{what} = {n}, but the model has {want}")))
        }
    }

    pub fn set_time(&mut self, func: &str, allowed: &[Phase], t: f64) -> Status {
        if let Err(s) = self.begin_with(func, allowed, || format!("time = {t}")) {
            return s;
        }
        if !t.is_finite() {
            return self.error(func, &format!("time = {t} is not a finite number"));
        }
        let tol = |x: f64| super::TIME_TOLERANCE * x.abs().max(1.0);
        if t < self.event_time - tol(self.event_time) {
            let why = match self.event_time == self.start_time {
                true => format!("it is before startTime = {}", self.start_time),
                false => format!("it is before the last event instant {}, whose discrete states cannot be undone", self.event_time),
            };
            return self.error(func, &format!("time = {t}: {why}"));
        }
        if let Err(e) = self.model.check_time(&self.vars, t) {
            return self.error(func, &format!("time = {t}: {e}"));
        }
        // Past the next time event the held discrete states stay those before it, as a
        // solver probing beyond the event (and then interpolating back) expects.
        self.time = t;
        self.dirty = true;
        // Past stopTime: a Warning, not the Error the standard asks for. Solvers step past
        // the last output point and interpolate back (fmpy's CVode does, by up to 1/50 of
        // the run), and an Error there would end every such run at its last interval.
        match self.stop_time.filter(|&s| t > s + tol(s)) {
            Some(stop) => {
                let msg = format!("{func}: time = {t} is after stopTime = {stop}: the values there are outside the experiment (a solver's step past its last output point)");
                self.log(Status::Warning, "logStatusWarning", &msg);
                Status::Warning
            }
            None => Status::Ok,
        }
    }

    pub fn set_states(&mut self, func: &str, allowed: &[Phase], x: &[f64]) -> Status {
        if let Err(s) = self.begin_with(func, allowed, || format!("x = {x:?}")) {
            return s;
        }
        if let Err(s) = self.count(func, "nx", x.len(), self.model.state_count()) {
            return s;
        }
        if let Err(e) = self.model.set_states(x) {
            return self.error(func, &e);
        }
        self.dirty = true;
        Status::Ok
    }

    /// The states, their nominals or derivatives, or the event indicators, into `out`.
    pub fn continuous(
        &mut self,
        func: &str,
        allowed: &[Phase],
        which: Quantity,
        out: &mut [f64],
    ) -> Status {
        if let Err(s) = self.begin(func, allowed) {
            return s;
        }
        // In Initialization Mode the states come from the parameters; later they are the
        // solver's, and the outputs need not be computed to give them.
        if self.phase == Phase::InitializationMode {
            if let Err(s) = self.refresh(func) {
                return s;
            }
        }
        let (want, what) = match which {
            Quantity::Indicators => (self.model.indicator_count(), "ni"),
            _ => (self.model.state_count(), "nx"),
        };
        if let Err(s) = self.count(func, what, out.len(), want) {
            return s;
        }
        match which {
            Quantity::States => self.model.states(out),
            Quantity::Nominals => self.model.nominals(out),
            Quantity::Indicators => self.model.indicators(&self.vars, out),
            Quantity::Derivatives => {
                if let Err(e) = self.model.derivatives(&self.vars, self.time, out) {
                    // FMI 2.0: Discard asks the solver for a smaller step.
                    let msg = format!("{func}: at t = {}: {e}", self.time);
                    self.log(Status::Discard, "logStatusDiscard", &msg);
                    return Status::Discard;
                }
            }
        }
        Status::Ok
    }

    /// How many states (`States`) or event indicators (`Indicators`) the model has.
    pub fn count_of(&mut self, func: &str, allowed: &[Phase], which: Quantity) -> Check<usize> {
        self.begin(func, allowed)?;
        Ok(match which {
            Quantity::Indicators => self.model.indicator_count(),
            _ => self.model.state_count(),
        })
    }

    pub fn enter_event_mode(&mut self, func: &str, allowed: &[Phase]) -> Status {
        if let Err(s) = self.begin(func, allowed) {
            return s;
        }
        self.phase = Phase::EventMode;
        self.event_time = self.time;
        Status::Ok
    }

    pub fn new_discrete_states(&mut self, func: &str, allowed: &[Phase]) -> Check<EventInfo> {
        self.begin(func, allowed)?;
        self.event_update(func)
    }

    pub fn enter_continuous_time_mode(&mut self, func: &str, allowed: &[Phase]) -> Status {
        if let Err(s) = self.begin(func, allowed) {
            return s;
        }
        self.phase = Phase::ContinuousTimeMode;
        Status::Ok
    }

    /// No step events: the importer need not enter Event Mode, nor terminate.
    pub fn completed_integrator_step(&mut self, func: &str, allowed: &[Phase]) -> Status {
        if let Err(s) = self.begin(func, allowed) {
            return s;
        }
        Status::Ok
    }
}
