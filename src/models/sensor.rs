//! Sensor: what the controller measures of the rotor's q and dq at each communication
//! point (`parasitic::sensor`): quantized, noisy, delayed, the rate measured or estimated.

use crate::model::{Model, ModelInfo, StepResult, Vars};
use crate::parasitic::sensor::{Params, Sample, Sensor as Logic, Velocity};
use crate::tables::sensor as v;

#[derive(Clone, Debug)]
pub struct Sensor {
    logic: Logic,
    /// Values were set since the last step: a read reports a sample of this point's input
    /// (taken by the next step), not the last sample taken.
    fresh: bool,
    /// What the last sample taken reported.
    reported: Sample,
}

fn params(vars: &Vars) -> Params {
    Params {
        counts: vars.int(v::COUNTS) as u32,
        noise_q: vars.get(v::NOISE_Q),
        noise_dq: vars.get(v::NOISE_DQ),
        seed: vars.int(v::SEED) as u64,
        velocity: if vars.int(v::VELOCITY) == 1 {
            Velocity::Estimated
        } else {
            Velocity::Measured
        },
        filter: vars.get(v::FILTER),
    }
}

impl Sensor {
    /// Why sample n cannot be taken at `time`, if it cannot: a difference needs time to pass.
    fn unresolved(&self, vars: &Vars, time: f64) -> Option<String> {
        let estimated = vars.int(v::VELOCITY) == 1;
        (estimated && self.logic.n > 0 && time <= self.logic.last_t).then(|| {
            format!(
                "at t = {time} the sample time does not pass the last sample's ({}): the step is below the time's resolution, the rate cannot be estimated",
                self.logic.last_t
            )
        })
    }

    fn measure(&self, vars: &Vars, time: f64) -> (Sample, [f64; 3]) {
        let q = vars.vec3(v::Q).into();
        let dq = vars.vec3(v::DQ).into();
        self.logic.measure(&params(vars), q, dq, time)
    }
}

impl Model for Sensor {
    fn info() -> &'static ModelInfo {
        &v::INFO
    }

    fn new() -> Self {
        Sensor {
            logic: Logic::new(),
            fresh: false,
            reported: [0.0; 6],
        }
    }

    fn equations() -> Vec<&'static str> {
        vec![
            "The sensor samples at the communication points t_n (n = 0 at the start). Angle sample: quantize(q(t_n)) + noise_q N(seed, n, axis), quantize(x) = round(x / d) d with d = 2 pi / counts (counts = 0: no rounding); N is the splitmix64 Box-Muller normal of the plant's disturbance, so sample n's noise depends only on (seed, n).",
            "Rate sample: velocity = 0 gives dq(t_n) + noise_dq N(seed + 0x3C6EF372FE94F82B, n, axis); velocity = 1 gives the backward difference w_n = (q_n - q_(n-1)) / (t_n - t_(n-1)) of the angle samples through a first-order low-pass, f_n = f_(n-1) + a (w_n - f_(n-1)) with a = 1 - exp(-(t_n - t_(n-1)) / filter) (filter = 0: a = 1), starting from f_0 = 0 (at rest).",
            "Sample n reports the measurement of sample n - delay (before there is one, the first sample), held until the next communication point. With counts = 0, no noise, delay = 0 and velocity = 0 the sensor reports its input exactly.",
            "Which sample a read gives: sample n is of the input set at t_n, taken by the step from t_n. A read after that step and before any new input is set (an importer that sets inputs, steps, then reads outputs, as FMI engines do) reports sample n, the last one taken; a read after inputs are set at t_(n+1) reports sample n+1 of those inputs (a master that sets the rotor's new angles and reads at once). Either way the rate estimate differences samples of the inputs at their own times.",
        ]
    }

    fn checks(_vr: usize) -> bool {
        false
    }

    fn initialize(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        self.logic = Logic::new();
        self.fresh = false;
        self.logic.line.reserve(vars.int(v::DELAY) as usize); // no allocation in the steps
        self.update_outputs(vars, time)
    }

    fn values_set(&mut self) {
        self.fresh = true;
    }

    fn update_outputs(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        let out = if self.logic.n > 0 && !self.fresh {
            self.reported // the inputs are still those of the last sample
        } else {
            if let Some(why) = self.unresolved(vars, time) {
                return Err(why);
            }
            let (now, _) = self.measure(vars, time);
            self.logic.report(vars.int(v::DELAY) as usize, now)
        };
        if out.iter().any(|x| !x.is_finite()) {
            return Err(format!("the measurement is not finite ({out:?})"));
        }
        vars.set_vec3(v::Q_MEAS, &[out[0], out[1], out[2]].into());
        vars.set_vec3(v::DQ_MEAS, &[out[3], out[4], out[5]].into());
        Ok(())
    }

    fn step(&mut self, vars: &mut Vars, time: f64, _h: f64) -> StepResult {
        if let Some(why) = self.unresolved(vars, time) {
            return StepResult::Failed(why);
        }
        let (now, filtered) = self.measure(vars, time);
        if now.iter().any(|x| !x.is_finite()) {
            return StepResult::Failed(format!(
                "the measurement overflows at t = {time}: the angles are out of any physical range"
            ));
        }
        let delay = vars.int(v::DELAY) as usize;
        self.reported = self.logic.report(delay, now);
        self.logic.commit(delay, now, filtered, time);
        self.fresh = false;
        StepResult::Done
    }

    fn save(&self, out: &mut Vec<f64>) {
        let s = &self.logic;
        out.push(s.n as f64);
        out.extend(s.last_q);
        out.push(s.last_t);
        out.extend(s.filtered);
        out.extend(s.first);
        out.push(s.line.len() as f64);
        out.push(self.fresh as u8 as f64);
        out.extend(self.reported);
        s.line.iter().for_each(|m| out.extend(m));
    }

    fn restore(&mut self, data: &[f64]) -> Result<(), String> {
        if let Some(i) = data.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "sensor state value {i} is {}, not a finite number",
                data[i]
            ));
        }
        let whole = |x: f64| x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(53);
        let len = data.get(14).copied().unwrap_or(-1.0);
        if data.len() < 22 || !whole(data[0]) || !whole(len) || data.len() != 22 + 6 * len as usize
        {
            return Err(format!(
                "expected 22 sensor state values and 6 per delayed sample, got {}",
                data.len()
            ));
        }
        if !(data[15] == 0.0 || data[15] == 1.0) {
            return Err(format!(
                "the sensor's fresh flag is {}, not 0 or 1",
                data[15]
            ));
        }
        let mut s = Logic::new();
        s.n = data[0] as u64;
        s.last_q.copy_from_slice(&data[1..4]);
        s.last_t = data[4];
        s.filtered.copy_from_slice(&data[5..8]);
        s.first.copy_from_slice(&data[8..14]);
        s.line = data[22..]
            .chunks(6)
            .map(|c| <Sample>::try_from(c).expect("chunks of 6"))
            .collect();
        self.logic = s;
        self.fresh = data[15] == 1.0;
        self.reported.copy_from_slice(&data[16..22]);
        Ok(())
    }

    fn check_restored(&self, vars: &Vars, _at: &crate::model::Restoring) -> Result<(), String> {
        if self.logic.line.len() > vars.int(v::DELAY) as usize {
            return Err("the saved sensor holds more samples than its delay".into());
        }
        Ok(())
    }
}
