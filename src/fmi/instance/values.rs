//! Getting and setting variable values: value reference and type checks, what may be set
//! in which state, value checks, and bringing outputs up to date before they are read.

use super::{Check, Instance, Phase, Status};
use crate::fmt::Num;
use crate::model::{Causality, DynModel, ModelInfo, VarInfo, VarType, Variability, TIME};
use std::ops::Range;

/// One variable's checks in a form the hot path tests in a few instructions: its type,
/// whether it is a deferred output, and the phases in which it may be set at all and with
/// any finite value (a bit per phase code); 8 bytes, so an instance's table stays small.
/// Anything that fails goes the slow way, for the message.
#[derive(Clone, Copy, Debug)]
#[repr(align(8))] // 8 bytes: indexed by a shift
pub(super) struct Access {
    ty: VarType,
    /// A deferred output (`Model::deferred`): computed only when read.
    deferred: bool,
    /// An input: setting one tells the model (`Model::values_set`); a parameter does not.
    input: bool,
    settable: u16,
    /// The phases in which any finite number may be set (settable, with no declared
    /// range and no model check): the common case, tested first.
    free: u16,
}

const ALL_PHASES: [Phase; 9] = [
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::StepFailed,
    Phase::Terminated,
    Phase::Error,
    Phase::Fatal,
    Phase::ContinuousTimeMode,
    Phase::EventMode,
];

pub(super) fn access_table(info: &ModelInfo, model: &dyn DynModel) -> Vec<Access> {
    let bit = |p: Phase| 1u16 << (p as u8);
    info.variables
        .iter()
        .map(|v| {
            let state = info.states.contains(&v.vr);
            let settable = ALL_PHASES
                .iter()
                .filter(|&&p| settable_in(v, state, p))
                .fold(0, |m, &p| m | bit(p));
            // A continuous state set by value goes to the model too (`set_states_by_value`).
            let plain = v.min.is_none() && v.max.is_none() && !model.checks(v.vr) && !state;
            Access {
                ty: v.ty,
                deferred: model.deferred().contains(&v.vr),
                input: v.causality == Causality::Input,
                settable,
                free: if plain { settable } else { 0 },
            }
        })
        .collect()
}

/// `Instance::free_reals` from the access table.
pub(super) fn free_reals(access: &[Access]) -> Vec<u16> {
    let real = |a: &Access| if a.ty == VarType::Real { a.free } else { 0 };
    access.iter().map(real).collect()
}

/// Whether variable `v` (a continuous state of Model Exchange if `state`) may be set in
/// `phase`.
fn settable_in(v: &VarInfo, state: bool, phase: Phase) -> bool {
    match (v.causality, phase) {
        (Causality::Input, _) => true,
        // FMI 2.0.1 and later: a continuous state by fmi2SetReal, as fmi2SetContinuousStates.
        // FMI 3.0.2 errata: in Event Mode too (a continuous state with reinit = false).
        (_, Phase::ContinuousTimeMode | Phase::EventMode) if state => true,
        (Causality::Parameter, Phase::Instantiated | Phase::InitializationMode) => {
            v.variability != Variability::Constant
        }
        // Model Exchange: parameters change only at event instants.
        (Causality::Parameter, Phase::ContinuousTimeMode) => false,
        (Causality::Parameter, _) => v.variability == Variability::Tunable,
        _ => false,
    }
}

impl Instance {
    /// Whether value `x` may go to `vr` of type `ty` now, by the precomputed checks and the
    /// model's own (false: the slow path says why).
    #[inline]
    fn quick_set_ok(&self, vr: u32, ty: VarType, x: f64) -> bool {
        let bit = 1u16 << (self.phase as u8);
        let in_range = |v: &VarInfo| {
            x.is_finite() && v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m)
        };
        self.access.get(vr as usize).is_some_and(|a| {
            a.ty == ty && a.settable & bit != 0 && in_range(&self.info.variables[vr as usize])
        }) && self.model.check(vr as usize, x).is_ok()
    }

    /// A value the first test did not pass: a variable with a range or a model check, or
    /// a refusal (out of line, so that the common loop stays small).
    #[cold]
    #[inline(never)]
    fn set_checked(&mut self, func: &str, ty: VarType, vr: u32, x: Result<f64, String>) -> Check {
        match x {
            Ok(x) if self.quick_set_ok(vr, ty, x) => Ok(()),
            x => Err(self.set_refused(func, ty, vr, x)),
        }
    }

    /// The error of a set of `vr` that the quick checks refused: the first check that
    /// fails, in the order type, settability, the C value, the value's range and rules.
    fn set_refused(
        &mut self,
        func: &str,
        ty: VarType,
        vr: u32,
        value: Result<f64, String>,
    ) -> Status {
        let v = match self.variable(func, vr, ty) {
            Ok(v) => v,
            Err(s) => return s,
        };
        let checked = self
            .settable(v)
            .and(value)
            .and_then(|x| self.check_value(v, x));
        match checked {
            Err(e) => self.error(func, &e),
            Ok(()) => self.fatal(
                func,
                "internal error: a value refused by the quick checks passed the full ones",
            ),
        }
    }

    fn variable(&mut self, func: &str, vr: u32, ty: VarType) -> Check<&'static VarInfo> {
        let info = self.info;
        let time =
            (self.rules.time_is_a_variable && vr as usize == info.time_vr()).then_some(&TIME);
        match info.variable(vr as usize).or(time) {
            Some(v) if v.ty == ty => Ok(v),
            Some(v) => {
                let name = self.rules.type_name;
                Err(self.error(
                    func,
                    &format!(
                        "value reference {vr} is '{}', a {} variable, not {}",
                        v.name,
                        name(v.ty),
                        name(ty)
                    ),
                ))
            }
            None => Err(self.error(
                func,
                &format!(
                    "value reference {vr} is not a variable of {}",
                    info.identifier
                ),
            )),
        }
    }

    /// Brings every output up to date before they are read.
    pub(super) fn refresh(&mut self, func: &str) -> Check {
        self.refresh_for(func, true)
    }

    /// Brings the outputs up to date before they are read, the deferred ones too if
    /// `deferred` (some of them are read).
    pub(super) fn refresh_for(&mut self, func: &str, deferred: bool) -> Check {
        let time = if self.phase == Phase::InitializationMode {
            self.start_time
        } else {
            self.time
        };
        if self.dirty {
            let r = if self.phase == Phase::InitializationMode {
                self.model.initialize(&mut self.vars, time)
            } else {
                self.model.update_outputs(&mut self.vars, time)
            };
            match r.and_then(|()| self.finite(&self.computed)) {
                Ok(()) => {
                    self.dirty = false;
                    self.deferred_stale = true;
                }
                Err(e) => {
                    return Err(self.error(func, &format!("could not compute the outputs: {e}")))
                }
            }
        }
        if deferred && self.deferred_stale {
            let r = self.model.update_deferred(&mut self.vars, time);
            match r.and_then(|()| self.finite(&self.computed_deferred)) {
                Ok(()) => self.deferred_stale = false,
                Err(e) => {
                    return Err(self.error(func, &format!("could not compute the outputs: {e}")))
                }
            }
        }
        Ok(())
    }

    /// Before initialization only start values can be read (FMI 3.0, 2.3.2): a computed
    /// variable, or time, has none yet.
    fn start_values_only(&mut self, func: &str, vrs: impl Iterator<Item = u32>) -> Check {
        let info = self.info;
        let no_start = |vr: u32| {
            info.variable(vr as usize)
                .is_none_or(|v| v.causality.is_computed())
        };
        match vrs.into_iter().find(|&vr| no_start(vr)) {
            None => Ok(()),
            Some(vr) => {
                let name = info.variable(vr as usize).map_or("time", |v| v.name);
                Err(self.error(func, &format!("'{name}' has no start value: it is computed, and can be read from {}EnterInitializationMode on", self.rules.prefix)))
            }
        }
    }

    /// Why one of `vrs` has no value at the current state (a `Model::partial` variable
    /// left NaN), if one has none.
    pub(super) fn defined(&self, vrs: impl Iterator<Item = u32>) -> Result<(), String> {
        let mut vrs = vrs.filter(|&vr| self.partial.contains(&(vr as usize)));
        match vrs.find(|&vr| self.vars.get(vr as usize).is_nan()) {
            None => Ok(()),
            Some(vr) => {
                let time = self.time;
                Err(format!(
                    "'{}' has no value at the current state (t = {time}): {}",
                    self.info.variables[vr as usize].name,
                    self.model.why_undefined(&self.vars, time)
                ))
            }
        }
    }

    /// After the outputs are brought up to date for a read of `vrs`: Discard (logged) if
    /// one of them has no value at this state; the values are then not to be used.
    fn undefined_among(&self, func: &str, vrs: impl Iterator<Item = u32>) -> Check {
        if self.partial.is_empty() {
            return Ok(());
        }
        self.defined(vrs).map_err(|e| {
            self.log(Status::Discard, "logStatusDiscard", &format!("{func}: {e}"));
            Status::Discard
        })
    }

    /// Whether any of `vrs` is a deferred output (never, for a model without any).
    fn any_deferred(&self, mut vrs: impl Iterator<Item = u32>) -> bool {
        let deferred = |vr: u32| self.access.get(vr as usize).is_some_and(|a| a.deferred);
        !self.computed_deferred.is_empty() && vrs.any(deferred)
    }

    /// No computed Real value may be NaN or infinite: a model whose arithmetic overflows
    /// (from finite, in-range inputs) reports it instead of handing it out with fmi2OK.
    pub(super) fn finite(&self, computed: &[Range<usize>]) -> Result<(), String> {
        let values = self.vars.values();
        let run_finite = |r: &Range<usize>| values[r.clone()].iter().all(|x| x.is_finite());
        if computed.iter().all(run_finite) {
            return Ok(());
        }
        let mut vrs = computed.iter().flat_map(|r| r.clone());
        match vrs.find(|&vr| !self.vars.get(vr).is_finite()) {
            None => Ok(()),
            Some(vr) => Err(format!(
                "'{}' = {} is not a finite number: the inputs and parameters drive the model out of floating-point range",
                self.info.variables[vr].name,
                self.vars.get(vr)
            )),
        }
    }

    /// Reads the variables `vrs` (value references of the variable table) of type `ty`
    /// into `put(i, value)`, after checking them all and bringing the outputs up to date.
    /// Integers and Booleans come as f64 (exact); the front converts to its C type.
    pub fn get<I>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: I,
        mut put: impl FnMut(usize, f64),
    ) -> Status
    where
        I: Iterator<Item = u32> + Clone,
    {
        let args = || format!("vr = {:?}", vrs.clone().collect::<Vec<_>>());
        if let Err(s) = self.begin_with(func, self.rules.get, args) {
            return s;
        }
        for vr in vrs.clone() {
            let known = self.access.get(vr as usize).is_some_and(|a| a.ty == ty);
            if !known {
                // The slow way: the independent variable, or the message.
                if let Err(s) = self.variable(func, vr, ty) {
                    return s;
                }
            }
        }
        if self.phase == Phase::Instantiated {
            if let Err(s) = self.start_values_only(func, vrs.clone()) {
                return s;
            }
            for (i, vr) in vrs.enumerate() {
                put(i, self.vars.get(vr as usize));
            }
            return Status::Ok;
        }
        let deferred = self.any_deferred(vrs.clone());
        if let Err(s) = self.refresh_for(func, deferred) {
            return s;
        }
        let undefined = self.undefined_among(func, vrs.clone()).err();
        let time = self.info.time_vr();
        for (i, vr) in vrs.enumerate() {
            let vr = vr as usize;
            put(
                i,
                if vr == time {
                    self.time
                } else {
                    self.vars.get(vr)
                },
            );
        }
        undefined.unwrap_or(Status::Ok)
    }

    /// Why variable `v` may not be set in the current phase, if it may not.
    fn settable(&self, v: &VarInfo) -> Result<(), String> {
        if settable_in(v, self.info.states.contains(&v.vr), self.phase) {
            return Ok(());
        }
        Err(match v.causality {
            Causality::Parameter if v.variability == Variability::Fixed => {
                format!(
                    "'{}' is a fixed parameter: it can be set only before {}ExitInitializationMode",
                    v.name, self.rules.prefix
                )
            }
            c => format!("'{}' has causality {c:?} and cannot be set", v.name),
        })
    }

    /// Checks a value for variable `v`: finite, declared range, then the model's own check.
    fn check_value(&self, v: &VarInfo, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!("'{}' = {} is not a finite number", v.name, Num(x)));
        }
        if let Some(min) = v.min {
            if x < min {
                return Err(format!(
                    "'{}' = {} is below its minimum {} ({})",
                    v.name,
                    Num(x),
                    Num(min),
                    v.description
                ));
            }
        }
        if let Some(max) = v.max {
            if x > max {
                return Err(format!(
                    "'{}' = {} is above its maximum {} ({})",
                    v.name,
                    Num(x),
                    Num(max),
                    v.description
                ));
            }
        }
        self.model
            .check(v.vr, x)
            .map_err(|e| format!("'{}' = {}: {e}", v.name, Num(x)))
    }

    /// Whether this call may take a fast path: allowed in this phase and not traced
    /// (anything else goes the general way, which logs and says what is wrong).
    #[inline]
    fn plain_call(&self, allowed: &[Phase]) -> bool {
        allowed.contains(&self.phase) && !self.tracing()
    }

    /// `set` for Real values in a slice (fmi2SetReal): the common case, every value free
    /// (see `Access`), in one tight loop; anything else takes `set`.
    pub fn set_reals(&mut self, func: &str, vrs: &[u32], values: &[f64]) -> Status {
        let bit = 1u16 << (self.phase as u8);
        let free = |&vr: &u32| {
            self.free_reals
                .get(vr as usize)
                .is_some_and(|&m| m & bit != 0)
        };
        // Two short loops (values, then variables) rather than one with both tests.
        let quick = self.plain_call(self.rules.set)
            && vrs.len() == values.len()
            && values.iter().all(|x| x.is_finite())
            && vrs.iter().all(free);
        if !quick {
            return self.set(func, VarType::Real, vrs.iter().copied(), |i| Ok(values[i]));
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            self.vars.set(vr as usize, x);
        }
        if !vrs.is_empty() {
            self.dirty = true;
            if vrs.iter().any(|&vr| self.access[vr as usize].input) {
                self.model.values_set();
            }
        }
        Status::Ok
    }

    /// `get` for Real values into a slice (fmi2GetReal), the common case: variables of
    /// the table, of type Real; anything else takes `get`.
    pub fn get_reals(&mut self, func: &str, vrs: &[u32], out: &mut [f64]) -> Status {
        let real = |&vr: &u32| {
            let a = self.access.get(vr as usize);
            a.is_some_and(|a| a.ty == VarType::Real)
        };
        let quick = self.plain_call(self.rules.get)
            && self.phase != Phase::Instantiated
            && vrs.len() == out.len()
            && vrs.iter().all(real);
        if !quick {
            return self.get(func, VarType::Real, vrs.iter().copied(), |i, x| out[i] = x);
        }
        let deferred = self.any_deferred(vrs.iter().copied());
        if let Err(s) = self.refresh_for(func, deferred) {
            return s;
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.vars.get(vr as usize);
        }
        match deferred {
            true => self.undefined_among(func, vrs.iter().copied()).err(),
            false => None,
        }
        .unwrap_or(Status::Ok)
    }

    /// Writes the variables `vrs` of type `ty` from `value(i)` (an Err is a value the
    /// front's C type cannot hold, e.g. a Boolean that is neither 0 nor 1). Checks every
    /// value first and writes none unless all are good.
    pub fn set<I>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: I,
        value: impl Fn(usize) -> Result<f64, String>,
    ) -> Status
    where
        I: Iterator<Item = u32> + Clone,
    {
        let args = || {
            let values: Vec<String> = (0..vrs.clone().count())
                .map(|i| value(i).map_or_else(|e| e, |x| Num(x).to_string()))
                .collect();
            format!(
                "vr = {:?}, value = [{}]",
                vrs.clone().collect::<Vec<_>>(),
                values.join(", ")
            )
        };
        if let Err(s) = self.begin_with(func, self.rules.set, args) {
            return s;
        }
        let mut any = false;
        let bit = 1u16 << (self.phase as u8);
        let free = |access: &[Access], vr: u32, x: f64| {
            let a = access.get(vr as usize);
            a.is_some_and(|a| a.ty == ty && a.free & bit != 0) && x.is_finite()
        };
        for (i, vr) in vrs.clone().enumerate() {
            let x = value(i);
            if !matches!(x, Ok(x) if free(&self.access, vr, x)) {
                if let Err(s) = self.set_checked(func, ty, vr, x) {
                    return s;
                }
            }
            any = true;
        }
        if matches!(self.phase, Phase::ContinuousTimeMode | Phase::EventMode) {
            if let Err(s) = self.set_states_by_value(func, vrs.clone(), &value) {
                return s;
            }
        }
        let mut input = false;
        for (i, vr) in vrs.enumerate() {
            let x = value(i).expect("checked above");
            self.vars.set(vr as usize, x);
            input |= self.access.get(vr as usize).is_some_and(|a| a.input);
        }
        if any {
            self.dirty = true;
            if input {
                self.model.values_set();
            }
        }
        Status::Ok
    }

    /// The continuous states among `vrs` (checked values) written to the model.
    fn set_states_by_value(
        &mut self,
        func: &str,
        vrs: impl Iterator<Item = u32>,
        value: &impl Fn(usize) -> Result<f64, String>,
    ) -> Check {
        let states = self.info.states;
        let mut x = vec![0.0; states.len()];
        self.model.states(&mut x);
        let mut any = false;
        for (i, vr) in vrs.enumerate() {
            if let Some(k) = states.iter().position(|&s| s == vr as usize) {
                x[k] = value(i).expect("checked above");
                any = true;
            }
        }
        match any.then(|| self.model.set_states(&x)) {
            Some(Err(e)) => Err(self.error(func, &e)),
            _ => Ok(()),
        }
    }
}
