//! Actuator: the torque the rotor feels, from the controller's command, per axis through a
//! torque limit, a pure delay, a slew-rate limit and one or two first-order lags
//! (`parasitic::actuator`), integrated exactly over each step.

use crate::fmt::Num;
use crate::model::{Model, ModelInfo, Restoring, StepResult, Vars};
use crate::parasitic::actuator::{clamp, Axis, Lag};
use crate::parasitic::delay::{DelayLine, Held};
use crate::tables::actuator as v;

/// More held commands than this in the delay line (delay / step) is refused: it bounds the
/// memory and the time of a step, and keeps a saved state within the snapshot's limit.
/// The XML's description of `delay` states it.
pub const MAX_HELD: usize = 1 << 18;

#[derive(Clone, Debug)]
pub struct Actuator {
    axes: [Axis; 3],
    line: DelayLine,
}

impl Actuator {
    fn lag(vars: &Vars) -> Lag {
        Lag {
            order: vars.int(v::ORDER) as u8,
            mu: vars.get(v::MU),
            rate: vars.get(v::RATE_LIMIT),
        }
    }

    /// The command as it enters the delay: clamped by the torque limit in force when it
    /// was given (a later change of the limit does not reach commands already given).
    fn limited(vars: &Vars) -> [f64; 3] {
        let tau: [f64; 3] = vars.vec3(v::TAU_CMD).into();
        tau.map(|x| clamp(x, vars.get(v::TAU_LIMIT)))
    }

    /// The limited command in force at `t`, `delay` late.
    fn command(&self, vars: &Vars, t: f64) -> [f64; 3] {
        if self.line.delay == 0.0 {
            Self::limited(vars)
        } else {
            self.line.at(t)
        }
    }
}

impl Model for Actuator {
    fn info() -> &'static ModelInfo {
        &v::INFO
    }

    fn new() -> Self {
        Actuator {
            axes: [Axis::default(); 3],
            line: DelayLine::new(0.0),
        }
    }

    fn equations() -> Vec<&'static str> {
        vec![
            "Per axis: the command tau_cmd, clamped to +-tau_limit (0 = none), is delayed by delay seconds: u(t) = tau_cmd(t - delay), with tau_cmd = 0 before the start time. r follows u at a slew rate of at most rate_limit (0 = r = u). The applied torque tau is r through order (1 or 2) first-order lags of time constant mu in series: mu x1' = r - x1, and for order 2 mu tau' = x1 - tau (1/(mu s + 1)^2, critically damped); mu = 0 is no lag.",
            "The actuator starts at rest with zero torque. The importer holds tau_cmd over each step; the delayed command switches at the step times plus delay. Between switches every piece has a closed form (a ramp or a constant through exponentials), so a step is integrated exactly, whatever its size.",
            "With mu = 0, rate_limit = 0 and delay = 0, tau is clamp(tau_cmd) at every communication point: the actuator is ideal. Since a chain of lags has a nonnegative impulse response of unit area, |tau| stays within tau_limit and |tau'| within rate_limit.",
        ]
    }

    fn check(&self, vr: usize, value: f64) -> Result<(), String> {
        if vr == v::DELAY && !(0.0..=1.0).contains(&value) {
            return Err("the delay must be in [0, 1] s".into());
        }
        Ok(())
    }

    fn checks(vr: usize) -> bool {
        vr == v::DELAY
    }

    fn initialize(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        self.axes = [Axis::at_rest(0.0); 3];
        self.line = DelayLine::new(vars.get(v::DELAY));
        // Room for a delay of 8 steps, so that a short delay's steps do not allocate.
        self.line.held.reserve(8);
        self.update_outputs(vars, time)
    }

    fn update_outputs(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        let lag = Self::lag(vars);
        let tau = if lag.mu == 0.0 && lag.rate == 0.0 {
            self.command(vars, time) // no state between command and output
        } else {
            self.axes.map(|a| a.y)
        };
        if tau.iter().any(|x| !x.is_finite()) {
            return Err(format!("the applied torque is not finite ({tau:?})"));
        }
        vars.set_vec3(v::TAU, &tau.into());
        Ok(())
    }

    fn step(&mut self, vars: &mut Vars, time: f64, h: f64) -> StepResult {
        // Checked on every step, before anything moves: the first step of a run that
        // would fill the line fails, not a step far into it. It also bounds the line: a
        // push keeps only the commands of the last delay / h + 2 steps, so held.len()
        // stays at most MAX_HELD whatever the importer's steps.
        if self.line.delay / h > (MAX_HELD - 2) as f64 {
            return StepResult::Failed(format!(
                "a delay of {} s over steps of {} s holds more than {} commands (delay / step must stay below {}): use a longer communication step or a shorter delay",
                Num(self.line.delay),
                Num(h),
                MAX_HELD,
                MAX_HELD - 2
            ));
        }
        let now = Self::limited(vars);
        self.line.push(time, h, now);
        let lag = Self::lag(vars);
        let (line, axes) = (&self.line, &mut self.axes);
        let mut from = time;
        for to in line.switches(time, time + h).chain([time + h]) {
            let u = if line.delay == 0.0 {
                now
            } else {
                line.at(from)
            };
            for (axis, u) in axes.iter_mut().zip(u) {
                axis.advance(&lag, u, to - from);
            }
            from = to;
        }
        if axes.iter().flat_map(|a| a.values()).any(|x| !x.is_finite()) {
            return StepResult::Failed(format!(
                "the actuator's state overflows at t = {time}: the commands are out of any physical range"
            ));
        }
        StepResult::Done
    }

    fn save(&self, out: &mut Vec<f64>) {
        out.extend(self.axes.iter().flat_map(|a| a.values()));
        out.push(self.line.delay);
        // 0: no step yet (the line's infinite step is not a finite number to save).
        out.push(if self.line.step.is_finite() {
            self.line.step
        } else {
            0.0
        });
        out.push(self.line.held.len() as f64);
        for h in &self.line.held {
            out.push(h.time);
            out.extend(h.value);
        }
    }

    fn restore(&mut self, data: &[f64]) -> Result<(), String> {
        if let Some(i) = data.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "actuator state value {i} is {}, not a finite number",
                data[i]
            ));
        }
        let n = data.get(11).copied().unwrap_or(-1.0);
        if data.len() < 12 || n < 0.0 || n.fract() != 0.0 || data.len() != 12 + 4 * n as usize {
            return Err(format!(
                "expected 12 actuator state values and 4 per held command, got {}",
                data.len()
            ));
        }
        if data[10] < 0.0 {
            return Err(format!(
                "the actuator state's step is {}, below 0",
                Num(data[10])
            ));
        }
        let held: Vec<Held> = data[12..]
            .chunks(4)
            .map(|c| Held {
                time: c[0],
                value: [c[1], c[2], c[3]],
            })
            .collect();
        if held.windows(2).any(|w| w[1].time <= w[0].time) || !(0.0..=1.0).contains(&data[9]) {
            return Err("the actuator state's delay line is out of order".into());
        }
        for (i, axis) in self.axes.iter_mut().enumerate() {
            let s = &data[3 * i..3 * i + 3];
            *axis = Axis {
                r: s[0],
                x1: s[1],
                y: s[2],
            };
        }
        self.line = DelayLine::new(data[9]);
        self.line.step = if data[10] > 0.0 {
            data[10]
        } else {
            f64::INFINITY
        };
        self.line.held = held.into();
        Ok(())
    }

    fn check_restored(&self, vars: &Vars, at: &Restoring) -> Result<(), String> {
        // The line takes its delay at exitInitializationMode: before it (and in the error
        // state, which may come before it), delay may be set to anything; the line is
        // rebuilt at initialization.
        if at.initialized && !at.failed && self.line.delay != vars.get(v::DELAY) {
            return Err("the saved actuator's delay line is not of its delay".into());
        }
        if self.line.held.back().is_some_and(|h| h.time > at.time) {
            return Err("the saved actuator holds a command from after its time".into());
        }
        Ok(())
    }
}
