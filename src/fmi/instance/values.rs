//! Getting and setting variable values: value reference and type checks, what may be set
//! in which state, value checks, and bringing outputs up to date before they are read.

use super::{allowed, Check, Instance, Phase, Status};
use crate::model::{Causality, VarInfo, VarType, Variability};

impl Instance {
    fn variable(&mut self, func: &str, vr: u32, ty: VarType) -> Check<&'static VarInfo> {
        let info = self.info;
        match info.variable(vr as usize) {
            Some(v) if v.ty == ty => Ok(v),
            Some(v) => Err(self.error(
                func,
                &format!(
                    "value reference {vr} is '{}', a {:?} variable, not {ty:?}",
                    v.name, v.ty
                ),
            )),
            None => Err(self.error(
                func,
                &format!(
                    "value reference {vr} is not a variable of {}",
                    info.identifier
                ),
            )),
        }
    }

    /// Brings the outputs up to date before they are read.
    fn refresh(&mut self, func: &str) -> Check {
        if !self.dirty {
            return Ok(());
        }
        let r = if self.phase == Phase::InitializationMode {
            self.model.initialize(&mut self.vars, self.start_time)
        } else {
            self.model.update_outputs(&mut self.vars, self.time)
        };
        let r = r.and_then(|()| self.outputs_finite());
        match r {
            Ok(()) => {
                self.dirty = false;
                Ok(())
            }
            Err(e) => Err(self.error(func, &format!("could not compute the outputs: {e}"))),
        }
    }

    /// No computed Real value may be NaN or infinite: a model whose arithmetic overflows
    /// (from finite, in-range inputs) reports it instead of handing it out with fmi2OK.
    pub(super) fn outputs_finite(&self) -> Result<(), String> {
        match self
            .computed
            .iter()
            .find(|&&vr| !self.vars.get(vr).is_finite())
        {
            None => Ok(()),
            Some(&vr) => Err(format!(
                "'{}' = {} is not a finite number: the inputs and parameters drive the model out of floating-point range",
                self.info.variables[vr].name,
                self.vars.get(vr)
            )),
        }
    }

    fn get_values(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        mut put: impl FnMut(usize, f64),
    ) -> Status {
        if let Err(s) = self.begin_with(func, allowed::GET, || format!("vr = {vrs:?}")) {
            return s;
        }
        for &vr in vrs {
            if let Err(s) = self.variable(func, vr, ty) {
                return s;
            }
        }
        if let Err(s) = self.refresh(func) {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            put(i, self.vars.get(vr as usize));
        }
        Status::Ok
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Status {
        self.get_values("fmi2GetReal", VarType::Real, vrs, |i, x| values[i] = x)
    }
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.get_values("fmi2GetInteger", VarType::Integer, vrs, |i, x| {
            values[i] = x as i32
        })
    }
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> Status {
        self.get_values("fmi2GetBoolean", VarType::Boolean, vrs, |i, x| {
            values[i] = (x != 0.0) as i32
        })
    }
    /// No model has String variables: any value reference is unknown.
    pub fn get_string(&mut self, vrs: &[u32]) -> Status {
        self.get_values("fmi2GetString", VarType::String, vrs, |_, _| {})
    }

    /// Why variable `v` may not be set in the current phase, if it may not.
    fn settable(&self, v: &VarInfo) -> Result<(), String> {
        let ok = match (v.causality, self.phase) {
            (Causality::Input, _) => true,
            (Causality::Parameter, Phase::Instantiated | Phase::InitializationMode) => {
                v.variability != Variability::Constant
            }
            (Causality::Parameter, _) => v.variability == Variability::Tunable,
            _ => false,
        };
        if ok {
            return Ok(());
        }
        Err(match v.causality {
            Causality::Parameter if v.variability == Variability::Fixed => {
                format!("'{}' is a fixed parameter: it can be set only before fmi2ExitInitializationMode", v.name)
            }
            c => format!("'{}' has causality {c:?} and cannot be set", v.name),
        })
    }

    /// Checks a value for variable `v`: finite, declared range, then the model's own check.
    fn check_value(&self, v: &VarInfo, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            return Err(format!("'{}' = {x} is not a finite number", v.name));
        }
        if let Some(min) = v.min {
            if x < min {
                return Err(format!(
                    "'{}' = {x} is below its minimum {min} ({})",
                    v.name, v.description
                ));
            }
        }
        if let Some(max) = v.max {
            if x > max {
                return Err(format!(
                    "'{}' = {x} is above its maximum {max} ({})",
                    v.name, v.description
                ));
            }
        }
        self.model
            .check(v.vr, x)
            .map_err(|e| format!("'{}' = {x}: {e}", v.name))
    }

    /// Checks all values first and writes none unless all are good.
    fn set_values(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        value: impl Fn(usize) -> Result<f64, String>,
    ) -> Status {
        let args = || {
            let values: Vec<String> = (0..vrs.len())
                .map(|i| value(i).map_or_else(|e| e, |x| x.to_string()))
                .collect();
            format!("vr = {vrs:?}, value = [{}]", values.join(", "))
        };
        if let Err(s) = self.begin_with(func, allowed::SET, args) {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let v = match self.variable(func, vr, ty) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let checked = self
                .settable(v)
                .and_then(|()| value(i))
                .and_then(|x| self.check_value(v, x));
            if let Err(e) = checked {
                return self.error(func, &e);
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let x = value(i).expect("checked above");
            self.vars.set(vr as usize, x);
        }
        if !vrs.is_empty() {
            self.dirty = true;
        }
        Status::Ok
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_values("fmi2SetReal", VarType::Real, vrs, |i| Ok(values[i]))
    }
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_values("fmi2SetInteger", VarType::Integer, vrs, |i| {
            Ok(f64::from(values[i]))
        })
    }
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_values("fmi2SetBoolean", VarType::Boolean, vrs, |i| {
            match values[i] {
                0 => Ok(0.0),
                1 => Ok(1.0),
                b => Err(format!(
                    "{b} is not an fmi2Boolean (fmi2True = 1, fmi2False = 0)"
                )),
            }
        })
    }
    pub fn set_string(&mut self, vrs: &[u32]) -> Status {
        self.set_values("fmi2SetString", VarType::String, vrs, |_| {
            Err("no String variables".into())
        })
    }
}
