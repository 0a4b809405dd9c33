//! The plant for an outside solver (continuous time): states x = (q, dq), their
//! derivatives (dq, ddq) from the same equations the RK4 steps integrate, one event
//! indicator for the coordinate singularity, and the disturbance's hold boundaries as
//! time events at which its next value is drawn, the values the steps use.

use super::{disturbance, inertia, SphericalMotor};
use crate::disturbance::Disturbance;
use crate::dynamics::{self, Singular, SINGULARITY_THRESHOLD};
use crate::fmt::Num;
use crate::math::Portable;
use crate::model::{EventUpdate, Restoring, Vars};
use crate::tables::spherical_motor as v;
use nalgebra::Vector3;

/// The event indicator crosses zero at |sin beta| = this, twice the threshold below which
/// the accelerations are not defined: a solver locates the crossing to its tolerance, and
/// the states it stops at must still have defined derivatives and outputs.
pub const EVENT_THRESHOLD: f64 = 2.0 * SINGULARITY_THRESHOLD;

/// The held interval from its saved number (-1: none).
pub(super) fn held_from(x: f64) -> Result<Option<u64>, String> {
    if x == -1.0 {
        Ok(None)
    } else if x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(53) {
        Ok(Some(x as u64))
    } else {
        Err(format!(
            "the held disturbance interval {x} is not a whole number >= 0 (or -1)"
        ))
    }
}

/// beta at the last event update from its saved flag and value.
pub(super) fn event_beta_from(flag: f64, beta: f64) -> Result<Option<f64>, String> {
    match flag {
        0.0 if beta == 0.0 => Ok(None),
        1.0 if beta.sin_p().abs() > EVENT_THRESHOLD => Ok(Some(beta)),
        _ => Err(format!(
            "the last event's beta (flag {flag}, value {beta}) is not a saved event's: none (0, 0), or (1, beta) with |sin beta| above {EVENT_THRESHOLD:e}"
        )),
    }
}

impl SphericalMotor {
    /// The event data (held interval, beta at the last event) exist only in an instance
    /// whose event updates an outside solver makes, after initialization; the held
    /// interval is not later than that of the state's time.
    pub(super) fn check_event_data(&self, vars: &Vars, at: &Restoring) -> Result<(), String> {
        let has = self.held.is_some() || self.event_beta.is_some();
        if has && !(at.continuous && at.initialized) {
            let why = if at.continuous {
                "before initialization"
            } else {
                "in a Co-Simulation instance"
            };
            return Err(format!("it holds Model Exchange event data (held disturbance interval {:?}, beta at the last event {:?}), which no instance has {why}", self.held, self.event_beta));
        }
        self.check_not_before_held(vars, at.time)
            .map_err(|e| format!("at its time {}: {e}", at.time))
    }

    /// The held disturbance interval is never later than the one containing the time: an
    /// event update holds the interval of its instant, and time may not go back before
    /// that instant (it may run ahead of the next time event: a solver probing there).
    pub(super) fn check_not_before_held(&self, vars: &Vars, time: f64) -> Result<(), String> {
        let Some(k) = self.held else { return Ok(()) };
        let now = disturbance(vars).interval(time);
        if k > now {
            return Err(format!("the held disturbance interval {k} is later than that of the time ({now}): time cannot go back before the last event update"));
        }
        Ok(())
    }

    /// The disturbance interval in effect at `time`: the held one once an event update set
    /// it, else the one containing `time`.
    pub(super) fn interval(&self, d: &Disturbance, time: f64) -> u64 {
        self.held.unwrap_or_else(|| d.interval(time))
    }

    /// The disturbance torque in effect at `time`: the band-limited one is a function of
    /// time alone (no events), the held one that of `interval`.
    pub(super) fn disturbance_at(&self, d: &Disturbance, time: f64) -> Vector3<f64> {
        match d.wave() {
            Some(w) => w.at(time),
            None => d.value(self.interval(d, time)),
        }
    }

    pub(super) fn get_states(&self, x: &mut [f64]) {
        x[..3].copy_from_slice(self.q.as_slice());
        x[3..6].copy_from_slice(self.dq.as_slice());
    }

    pub(super) fn put_states(&mut self, x: &[f64]) -> Result<(), String> {
        if let Some(i) = x.iter().position(|x| !x.is_finite()) {
            return Err(format!("state {i} = {} is not a finite number", x[i]));
        }
        self.q = Vector3::from_column_slice(&x[..3]);
        self.dq = Vector3::from_column_slice(&x[3..6]);
        Ok(())
    }

    /// dx = (dq, ddq) with ddq = H^-1 (tau + tau_dist - B v1 - C v2).
    pub(super) fn rates(&self, vars: &Vars, time: f64, dx: &mut [f64]) -> Result<(), String> {
        let d = disturbance(vars);
        let ddq = self.accelerations(vars, &self.disturbance_at(&d, time))?;
        dx[..3].copy_from_slice(self.dq.as_slice());
        dx[3..6].copy_from_slice(ddq.as_slice());
        Ok(())
    }

    /// ddq with the input torque and the disturbance `dist`.
    pub(super) fn accelerations(
        &self,
        vars: &Vars,
        dist: &Vector3<f64>,
    ) -> Result<Vector3<f64>, String> {
        let (s, c) = self.q[1].sin_cos_p();
        self.accelerations_sc(vars, dist, s, c)
    }

    /// `accelerations` with s = sin beta, c = cos beta already known.
    pub(super) fn accelerations_sc(
        &self,
        vars: &Vars,
        dist: &Vector3<f64>,
        s: f64,
        c: f64,
    ) -> Result<Vector3<f64>, String> {
        let force = vars.vec3(v::TAU) + dist;
        let k = inertia(vars).into();
        let ddq = dynamics::acceleration_sc(&k, self.q[1], s, c, &self.dq, &force)
            .map_err(|s| format!("the derivatives are not defined there: {s}"))?;
        match ddq.iter().position(|a| !a.is_finite()) {
            Some(i) => Err(format!(
                "ddq[{}] = {} is not a finite number",
                i + 1,
                ddq[i]
            )),
            None => Ok(ddq),
        }
    }

    /// z = side sin beta - 2e-6, side the sign of sin beta at the last event update (of
    /// sin beta itself before the first): it turns negative where |sin beta| falls to
    /// 2e-6 and stays negative past the multiple of pi, so that a solver that only
    /// compares the signs at its steps sees the crossing too.
    pub(super) fn singularity_indicator(&self, z: &mut [f64]) {
        let s = self.q[1].sin_p();
        // unwrap_or, not map_or(s, sin): the optimizer may evaluate sin on the payload of
        // None (an undefined value, which valgrind reports) before selecting.
        let side = self.event_beta.unwrap_or(self.q[1]).sin_p().signum();
        z[0] = side * s - EVENT_THRESHOLD;
    }

    /// Why the motion cannot go on from beta at an event update: beta has crossed a
    /// multiple of pi since the last one, or is within the indicator's threshold of it.
    fn singular_at_event(&self) -> Option<String> {
        let beta = self.q[1];
        let s = beta.sin_p();
        if let Some(b0) = self.event_beta.filter(|b0| b0.sin_p() * s <= 0.0) {
            return Some(
                Singular {
                    beta,
                    from: Some(b0),
                }
                .to_string(),
            );
        }
        // At the indicator's zero, as located by the solver (within a relative 1e-3).
        (s.abs() <= EVENT_THRESHOLD * (1.0 + 1e-3)).then(|| {
            format!("the Euler angles are singular: beta reaches a multiple of pi (|sin(beta)| = {:e} at beta = {} rad, the event indicator's threshold {EVENT_THRESHOLD:e}): the motion cannot be continued in these coordinates", s.abs(), Num(beta))
        })
    }

    /// At an event instant (or the start): hold the disturbance interval of `time`, name
    /// the next boundary, stop at the singularity.
    pub(super) fn update_discrete(&mut self, vars: &mut Vars, time: f64) -> EventUpdate {
        let d = disturbance(vars);
        if let Some(why) = d.unresolved(time) {
            return EventUpdate {
                next_time: None,
                stop: Some(why),
            };
        }
        // Only the held kind has intervals: with the disturbance off or band-limited the
        // hold time means nothing, and its interval count could exceed any integer.
        let k = d.interval(time);
        self.held = d.is_held().then_some(k);
        let stop = self.singular_at_event();
        if stop.is_none() {
            self.event_beta = Some(self.q[1]);
        }
        let next_time = d.is_held().then(|| d.boundary(k + 1));
        EventUpdate { next_time, stop }
    }
}
