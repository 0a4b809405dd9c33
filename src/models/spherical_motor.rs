//! The plant: a 3-DOF spherical motor (docs/spec.md section 2), integrated with classic RK4 over
//! substeps no longer than `max_substep`, torque held over the communication step.

use crate::math::Portable;
mod outside_solver;
mod substep;

pub use substep::{rk4, SubstepError};

use crate::disturbance::{Disturbance, Kind};
use crate::dynamics::{self, Inertia};
use crate::model::{EventUpdate, Model, ModelInfo, Restoring, StepResult, Vars};
use crate::tables::spherical_motor as v;
use nalgebra::Vector3;

/// The outputs `update_deferred` computes (see there).
const DEFERRED: [usize; 20] = {
    let mut out = [0; 20];
    let mut k = 0;
    while k < 9 {
        out[k] = v::R[k / 3][k % 3];
        k += 1;
    }
    while k < 12 {
        out[k] = v::SHAFT[k - 9];
        out[k + 3] = v::TAU_DIST[k - 9];
        out[k + 6] = v::DDQ[k - 9];
        k += 1;
    }
    out[18] = v::ENERGY;
    out[19] = v::SINGULARITY_INDICATOR;
    out
};

/// More RK4 substeps than this in one communication step is refused rather than run for
/// hours (h = 1000 s at the default 1e-4 s substep).
pub const MAX_SUBSTEPS_PER_STEP: f64 = 1e7;

#[derive(Clone, Debug, PartialEq)]
pub struct SphericalMotor {
    q: Vector3<f64>,
    dq: Vector3<f64>,
    /// The disturbance's hold interval as an outside solver's event updates set it
    /// (continuous time, `outside_solver.rs`); None: the interval of the current time (steps).
    held: Option<u64>,
    /// beta at the last event update (continuous time): the side of the singularity the
    /// motion is on, which the event indicator's sign follows; None before the first.
    event_beta: Option<f64>,
}

fn inertia(vars: &Vars) -> Inertia {
    Inertia {
        ia: vars.get(v::IA),
        ic: vars.get(v::IC),
    }
}

fn disturbance(vars: &Vars) -> Disturbance {
    Disturbance {
        std: vars.get(v::DISTURBANCE_STD),
        hold: vars.get(v::DISTURBANCE_HOLD),
        seed: vars.int(v::DISTURBANCE_SEED) as u64,
        kind: Kind::from_int(vars.int(v::DISTURBANCE_KIND)),
        bandwidth: vars.get(v::DISTURBANCE_BANDWIDTH),
    }
}

/// The fewest equal substeps of `len` no longer than `max` (1e-12 slack for rounding, so
/// that 1e-3 / 1e-4 is 10 substeps, not 11).
pub fn substep_count(len: f64, max: f64) -> usize {
    let x = (len / max) * (1.0 - 1e-12);
    // The ceiling without libm's ceil (a call on baseline x86-64, in every step): x is
    // positive, or NaN (then 1 substep, as before), and far below 2^52 where it matters.
    let n = x as usize;
    (n + ((n as f64) < x) as usize).max(1)
}

impl Model for SphericalMotor {
    fn info() -> &'static ModelInfo {
        &v::INFO
    }

    fn new() -> Self {
        // At the start values of q0 and dq0 (not at beta = 0, where the accelerations are
        // not defined), so that even an uninitialized instance has outputs.
        let start = Vars::new(&v::INFO);
        SphericalMotor {
            q: start.vec3(v::Q0),
            dq: start.vec3(v::DQ0),
            held: None,
            event_beta: None,
        }
    }

    fn equations() -> Vec<&'static str> {
        vec![
            "The rotor is rigid and axisymmetric, with transverse inertia Ia = Ixx = Iyy and axial inertia Ic = Izz. Its orientation is q = (alpha, beta, gamma), ZYZ Euler angles: R = Rz(alpha) Ry(beta) Rz(gamma).",
            "Euler-Lagrange on T = 1/2 Ia (beta'^2 + alpha'^2 sin^2 beta) + 1/2 Ic (gamma' + alpha' cos beta)^2 gives H(q) q'' + B(q) [a'b', a'g', b'g'] + C(q) [a'^2, b'^2, g'^2] = tau + tau_dist, with s = sin beta, c = cos beta, H = [[Ia s^2 + Ic c^2, 0, Ic c], [0, Ia, 0], [Ic c, 0, Ic]], B = [[2 (Ia - Ic) s c, 0, -Ic s], [0, Ic s, 0], [-Ic s, 0, 0]], C = [[0, 0, 0], [(Ic - Ia) s c, 0, 0], [0, 0, 0]].",
            "det H = Ia^2 Ic sin^2 beta: where |sin beta| < 1e-6, or where beta crosses a multiple of pi within a substep, the Euler angles are singular and the step stops at the last good substep, whose state the outputs show: fmi2DoStep returns fmi2Discard and fmi2GetRealStatus(fmi2LastSuccessfulTime) gives its time; fmi3DoStep returns fmi3OK with terminateSimulation = true, lastSuccessfulTime that time, and earlyReturn = true where the importer allowed early return.",
            "Each communication step is integrated with classic RK4 in the fewest equal substeps no longer than max_substep, the torque tau held (zero-order hold). Any step size works; a step that would need more than 1e7 substeps is refused with fmi2Error.",
            "disturbance_kind = 0 (held, the default): the disturbance is piecewise constant on [kT, (k+1)T), T = disturbance_hold: tau_dist[i] = disturbance_std n(k, i), with n the Box-Muller normal from splitmix64 outputs 2j and 2j+1, j = 3k + i - 1, seeded with disturbance_seed. Substeps never straddle a boundary, so the result does not depend on the communication step.",
            "disturbance_kind = 1 (band-limited): tau_dist[i](t) = disturbance_std sqrt(2/8) sum_j sin(2 pi f_ij t + p_ij), 8 sines per axis with frequencies f_ij uniform in [0.1, 1) disturbance_bandwidth and phases p_ij uniform in [0, 2 pi), drawn from splitmix64 seeded with disturbance_seed + 0x5DEECE66D1CE4E5B (outputs 2m and 2m+1, m = 8 (i - 1) + j - 1); each axis' RMS is disturbance_std and it has no power at or above the bandwidth. The RK4 substeps sample it at their midpoints; Model Exchange evaluates it at the solver's times, with no events.",
            "Outputs: q and dq, the rotation matrix R, the shaft direction R e_z, the disturbance applied now, and the kinetic energy T; the accelerations ddq are a local variable.",
            "Model Exchange: the states are (q, dq) with derivatives (dq, ddq); with the held disturbance each hold boundary k T is a time event at which the disturbance of interval k is drawn; the event indicator side sin beta - 2e-6 (side the sign of sin beta at the last event update) marks the singularity: it turns negative at |sin beta| = 2e-6 and stays negative past a multiple of pi, so a solver that only compares signs sees it too; there the event update sets terminateSimulation.",
        ]
    }

    fn check(&self, vr: usize, value: f64) -> Result<(), String> {
        if Self::checks(vr) && value <= 0.0 {
            return Err("must be greater than 0".into());
        }
        Ok(())
    }

    fn checks(vr: usize) -> bool {
        [
            v::IA,
            v::IC,
            v::DISTURBANCE_HOLD,
            v::DISTURBANCE_BANDWIDTH,
            v::MAX_SUBSTEP,
        ]
        .contains(&vr)
    }

    fn initialize(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        self.q = vars.vec3(v::Q0);
        self.dq = vars.vec3(v::DQ0);
        (self.held, self.event_beta) = (None, None);
        self.update_outputs(vars, time)
    }

    fn update_outputs(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        vars.set_vec3(v::Q, &self.q);
        vars.set_vec3(v::DQ, &self.dq);
        match disturbance(vars).unresolved(time) {
            Some(why) => Err(why),
            None => Ok(()),
        }
    }

    /// R, the shaft, the disturbance, the energy, ddq and the event indicator: an importer that closes the loop
    /// over q and dq reads none of them.
    fn deferred() -> &'static [usize] {
        &DEFERRED
    }

    fn update_deferred(&mut self, vars: &mut Vars, time: f64) -> Result<(), String> {
        let m = inertia(vars);
        // One sin_cos per angle for R, the energy and the accelerations.
        let trig: [(f64, f64); 3] = self.q.map(Portable::sin_cos_p).into();
        let (sb, cb) = trig[1];
        let r = dynamics::rotation_sc(trig);
        for (i, row) in v::R.iter().enumerate() {
            for (j, &vr) in row.iter().enumerate() {
                vars.set(vr, r[(i, j)]);
            }
        }
        vars.set_vec3(v::SHAFT, &r.column(2).into_owned());
        // Resolved at `time`: update_outputs, which runs first, refuses it otherwise.
        let d = disturbance(vars);
        let dist = self.disturbance_at(&d, time);
        vars.set_vec3(v::TAU_DIST, &dist);
        let energy = dynamics::kinetic_energy_sc(m, sb, cb, &self.dq);
        if !energy.is_finite() {
            return Err(format!(
                "the kinetic energy overflows (dq = {:?})",
                self.dq.as_slice()
            ));
        }
        vars.set(v::ENERGY, energy);
        // The disturbance drawn once for both outputs (a Box-Muller draw per axis). At the
        // singularity ddq has no value (NaN: a read of it is refused, the rest still read).
        let ddq = self.accelerations_sc(vars, &dist, sb, cb);
        vars.set_vec3(v::DDQ, &ddq.unwrap_or(Vector3::repeat(f64::NAN)));
        let mut z = [0.0];
        self.singularity_indicator(&mut z);
        vars.set(v::SINGULARITY_INDICATOR, z[0]);
        Ok(())
    }

    fn partial() -> &'static [usize] {
        &v::DDQ
    }

    fn why_undefined(&self, vars: &Vars, time: f64) -> String {
        let d = disturbance(vars);
        match self.accelerations(vars, &self.disturbance_at(&d, time)) {
            Err(e) => e,
            Ok(_) => "defined".into(),
        }
    }

    fn step(&mut self, vars: &mut Vars, time: f64, h: f64) -> StepResult {
        let m = inertia(vars);
        let tau = vars.vec3(v::TAU);
        let d = disturbance(vars);
        let max_substep = vars.get(v::MAX_SUBSTEP);
        let end = time + h;
        let boundaries = if d.is_held() { h / d.hold } else { 0.0 };
        if h / max_substep + boundaries > MAX_SUBSTEPS_PER_STEP {
            return StepResult::Failed(format!(
                "a communication step of {h} s needs more than {MAX_SUBSTEPS_PER_STEP:e} substeps (max_substep = {max_substep} s, disturbance_hold = {} s)",
                d.hold
            ));
        }
        if let Some(why) = d.unresolved(end) {
            return StepResult::Failed(why);
        }
        let mut budget = substep::REFINEMENT_BUDGET;
        let k = m.into();
        // The one sin_cos of the step: the substeps carry beta's sine and cosine on.
        let mut trig = substep::Trig::of(self.q[1]);
        let mut t = time;
        // Segments end at disturbance boundaries, so no substep straddles one. Each makes
        // progress (boundaries are resolved, see above); the count bounds the loop anyway.
        let mut segments_left = boundaries as u64 + 2;
        while t < end {
            if segments_left == 0 {
                return StepResult::Failed(format!(
                    "internal limit: the step from {time} by {h} did not finish in {} hold segments",
                    boundaries as u64 + 2
                ));
            }
            segments_left -= 1;
            let (seg_end, dist) = if !d.is_held() {
                (end, Vector3::zeros())
            } else {
                let k = d.interval(t);
                let b = d.boundary(k + 1);
                let seg_end = if b < end - 1e-9 * d.hold { b } else { end };
                (seg_end, d.value(k))
            };
            if seg_end <= t {
                return StepResult::Failed(format!(
                    "the hold boundary after t = {t} does not lie after it in double precision (disturbance_hold = {} s)",
                    d.hold
                ));
            }
            let n = substep_count(seg_end - t, max_substep);
            let dt = (seg_end - t) / n as f64;
            // The band-limited disturbance is sampled at each substep's midpoint (an error
            // of dt^3 / 24 times its second derivative in the substep's impulse).
            let mut wave = d.wave().map(|w| w.phasors(t + 0.5 * dt, dt));
            let mut f = tau + dist;
            for i in 0..n {
                let at = t + i as f64 * dt;
                if let Some(p) = wave.as_mut() {
                    f = tau + p.value();
                    p.advance();
                }
                let r = substep::advance(
                    &k,
                    &mut self.q,
                    &mut self.dq,
                    &mut trig,
                    &f,
                    dt,
                    &mut budget,
                );
                if let Err(e) = r {
                    return e.into_result(at, &tau);
                }
            }
            t = seg_end;
        }
        StepResult::Done
    }

    fn save(&self, out: &mut Vec<f64>) {
        out.extend(self.q.iter().chain(self.dq.iter()));
        // The held interval (exact in f64: intervals stay below 2^40), -1 for none; then
        // whether there was an event update and beta there.
        out.push(self.held.map_or(-1.0, |k| k as f64));
        out.push(self.event_beta.is_some() as u8 as f64);
        out.push(self.event_beta.unwrap_or(0.0));
    }

    fn restore(&mut self, data: &[f64]) -> Result<(), String> {
        if data.len() != 9 {
            return Err(format!(
                "expected 9 state values (q, dq, held interval, event flag, beta at the event), got {}",
                data.len()
            ));
        }
        if let Some(i) = data.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "state value {i} is {}, not a finite number",
                data[i]
            ));
        }
        self.held = outside_solver::held_from(data[6])?;
        self.event_beta = outside_solver::event_beta_from(data[7], data[8])?;
        self.q = Vector3::from_column_slice(&data[..3]);
        self.dq = Vector3::from_column_slice(&data[3..6]);
        Ok(())
    }

    fn check_restored(&self, vars: &Vars, at: &Restoring) -> Result<(), String> {
        self.check_event_data(vars, at)
    }

    fn state_count() -> usize {
        6
    }
    fn indicator_count() -> usize {
        1
    }
    fn states(&self, x: &mut [f64]) {
        self.get_states(x)
    }
    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.put_states(x)
    }
    fn derivatives(&self, vars: &Vars, time: f64, dx: &mut [f64]) -> Result<(), String> {
        self.rates(vars, time, dx)
    }
    fn indicators(&self, _vars: &Vars, z: &mut [f64]) {
        self.singularity_indicator(z)
    }
    fn event(&mut self, vars: &mut Vars, time: f64) -> EventUpdate {
        self.update_discrete(vars, time)
    }
    fn check_time(&self, vars: &Vars, time: f64) -> Result<(), String> {
        self.check_not_before_held(vars, time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup(dq0: [f64; 3]) -> (SphericalMotor, Vars) {
        let mut vars = Vars::new(SphericalMotor::info());
        vars.set_vec3(v::DQ0, &Vector3::from(dq0));
        let mut m = SphericalMotor::new();
        m.initialize(&mut vars, 0.0).unwrap();
        m.update_deferred(&mut vars, 0.0).unwrap();
        (m, vars)
    }

    #[test]
    fn the_deferred_outputs_are_every_computed_variable_but_q_and_dq() {
        use crate::model::VarType;
        let mut deferred = DEFERRED.to_vec();
        deferred.sort();
        deferred.dedup();
        assert_eq!(deferred.len(), DEFERRED.len(), "no duplicates");
        let computed = SphericalMotor::info()
            .variables
            .iter()
            .filter(|x| x.ty == VarType::Real && x.causality.is_computed())
            .map(|x| x.vr)
            .filter(|vr| !v::Q.contains(vr) && !v::DQ.contains(vr));
        assert_eq!(computed.collect::<Vec<_>>(), deferred);
    }

    #[test]
    fn energy_is_conserved_without_torque() {
        let (mut m, mut vars) = setup([1.3, -0.8, 2.1]);
        let e0 = vars.get(v::ENERGY);
        let mut t = 0.0;
        for k in 0..10_000 {
            assert_eq!(m.step(&mut vars, t, 1e-3), StepResult::Done);
            t = (k + 1) as f64 * 1e-3;
        }
        m.update_outputs(&mut vars, t).unwrap();
        m.update_deferred(&mut vars, t).unwrap();
        let drift = (vars.get(v::ENERGY) - e0).abs() / e0;
        assert!(drift < 1e-9, "relative energy drift {drift:e} over 10 s");
    }

    #[test]
    fn substeps_are_the_fewest_not_longer_than_max() {
        assert_eq!(substep_count(1e-3, 1e-4), 10);
        assert_eq!(substep_count(1.05e-3, 1e-4), 11);
        assert_eq!(substep_count(1e-5, 1e-4), 1);
    }

    #[test]
    fn one_long_step_equals_many_short_ones() {
        let (mut a, mut va) = setup([0.5, 0.2, -0.3]);
        let (mut b, mut vb) = (a.clone(), va.clone());
        for vars in [&mut va, &mut vb] {
            vars.set_vec3(v::TAU, &Vector3::new(0.01, -0.02, 0.005));
        }
        assert_eq!(a.step(&mut va, 0.0, 0.01), StepResult::Done);
        for k in 0..10 {
            assert_eq!(b.step(&mut vb, k as f64 * 1e-3, 1e-3), StepResult::Done);
        }
        assert!((a.q - b.q).norm() < 1e-12 && (a.dq - b.dq).norm() < 1e-12);
    }

    #[test]
    fn the_band_limited_disturbance_moves_the_rotor_independently_of_the_step() {
        let (mut a, mut va) = setup([0.0; 3]);
        va.set(v::DISTURBANCE_STD, 0.3);
        va.set(v::DISTURBANCE_KIND, 1.0);
        let (mut b, mut vb) = (a.clone(), va.clone());
        assert_eq!(a.step(&mut va, 0.0, 0.05), StepResult::Done);
        for k in 0..50 {
            assert_eq!(b.step(&mut vb, k as f64 * 1e-3, 1e-3), StepResult::Done);
        }
        assert!((a.dq - b.dq).norm() < 1e-13, "{:?} {:?}", a.dq, b.dq);
        assert!(a.dq.norm() > 1e-3, "the disturbance acts: {:?}", a.dq);
        a.update_deferred(&mut va, 0.05).unwrap();
        let d = disturbance(&va);
        assert_eq!(va.vec3(v::TAU_DIST), d.wave().unwrap().at(0.05));
    }

    #[test]
    fn singularity_stops_the_step_at_the_last_good_substep() {
        let mut vars = Vars::new(SphericalMotor::info());
        vars.set(v::Q0[1], 0.01);
        vars.set(v::DQ0[1], -1.0);
        let mut m = SphericalMotor::new();
        m.initialize(&mut vars, 0.0).unwrap();
        match m.step(&mut vars, 0.0, 0.1) {
            StepResult::Stopped { time, reason } => {
                assert!(time > 0.009 && time < 0.0101, "stopped at {time}");
                assert!(reason.contains("singular"));
            }
            r => panic!("expected a stop, got {r:?}"),
        }
        assert!(m.q[1].sin_p().abs() >= 1e-6);
    }

    #[test]
    fn an_overflowing_state_is_an_error() {
        let (mut m, mut vars) = setup([0.0; 3]);
        vars.set_vec3(v::TAU, &Vector3::new(1e300, -1e300, 1e300));
        assert!(
            matches!(m.step(&mut vars, 0.0, 1e-3), StepResult::Failed(r) if r.contains("overflowed") || r.contains("runs away"))
        );
        assert!(
            m.q.iter().all(|x| x.is_finite()),
            "the last good state is kept"
        );
    }

    #[test]
    fn a_huge_initial_rate_is_refused() {
        let mut vars = Vars::new(SphericalMotor::info());
        vars.set(v::DQ0[0], 1e300);
        let mut m = SphericalMotor::new();
        m.initialize(&mut vars, 0.0).unwrap();
        assert!(
            m.update_deferred(&mut vars, 0.0).is_err(),
            "the energy overflows"
        );
        let r = m.step(&mut vars, 0.0, 1e-3);
        assert!(matches!(r, StepResult::Failed(_)), "{r:?}");
    }

    #[test]
    fn unresolved_hold_intervals_are_refused_for_outputs_too() {
        // Found by the api_sequence fuzzer: at t / hold beyond 2^40 the interval index
        // saturated and 3 k overflowed; now the outputs are refused as the step is.
        let mut vars = Vars::new(SphericalMotor::info());
        vars.set(v::DISTURBANCE_STD, 0.3);
        let mut m = SphericalMotor::new();
        let e = m.initialize(&mut vars, 1e300).unwrap_err();
        assert!(e.contains("2^40"), "{e}");
        assert!(m.initialize(&mut vars, 1e3).is_ok());
    }

    #[test]
    fn huge_steps_are_refused_not_run() {
        let (mut m, mut vars) = setup([0.0; 3]);
        assert!(matches!(m.step(&mut vars, 0.0, 1e9), StepResult::Failed(_)));
    }
}
