//! One RK4 substep of the plant, and its refinement where the motion is too fast for it:
//! near the coordinate singularity (beta -> 0 or pi) the rates grow like 1 / sin^2 beta,
//! and a fixed substep would step over the singularity or blow up.

use crate::dynamics::{self, Coefficients, Inertia, Singular};
use crate::math::Portable;
use crate::model::StepResult;
use nalgebra::Vector3;

/// The largest change of beta in one substep, relative to |sin beta|: far above what
/// ordinary motion does in a substep (140 rad/s at beta = pi/4 with 1e-4 s substeps), so
/// the fixed substeps are unchanged there; near beta = 0 it makes the substeps shrink.
pub const MAX_MOVE: f64 = 0.02;

/// The largest change of any angle in one substep [rad] (500 rad/s with 1e-4 s substeps):
/// at the centrifugal barrier near beta = 0, beta hardly moves while alpha and gamma spin
/// at ~1 / sin^2 beta.
pub const MAX_TURN: f64 = 0.05;

/// At most this many halvings of a substep.
const MAX_HALVINGS: i32 = 40;

/// Extra substeps one communication step may spend on refinement.
pub const REFINEMENT_BUDGET: u32 = 200_000;

/// Below this |sin beta| a substep that cannot be integrated is blamed on the coordinate
/// singularity (fmi2Discard), above it on the inputs (fmi2Error).
const NEAR_SINGULAR: f64 = 0.05;

/// |sin beta| above which the straight-line substep needs no test per stage: twice the
/// largest stage shift it takes (see `rk4_straight`).
const CLEAR: f64 = 2.0 * (dynamics::SERIES_RANGE + 2.0 * dynamics::NUDGE_RANGE);

/// Why an RK4 substep could not be taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SubstepError {
    Singular(Singular),
    /// Beta moved by `moved` rad, too far for one substep: pi or more at a stage (where
    /// the crossing of a singularity can no longer be told from the signs), or at the end
    /// more than MAX_MOVE |sin beta|; or the result is not finite.
    TooFar {
        moved: f64,
    },
}

impl From<Singular> for SubstepError {
    fn from(s: Singular) -> Self {
        SubstepError::Singular(s)
    }
}

/// Whether beta + d (sin = `sd`) is on the side of beta (sin = `s`) and less than pi away;
/// false for a NaN d.
#[inline(always)]
fn on_side(s: f64, d: f64, sd: f64) -> bool {
    d.abs() < std::f64::consts::PI && sd * s > 0.0
}

/// Why beta + d is not on the side of beta.
#[cold]
fn off_side(b: f64, d: f64) -> SubstepError {
    if d.is_nan() || d.abs() >= std::f64::consts::PI {
        SubstepError::TooFar { moved: d }
    } else {
        SubstepError::Singular(Singular {
            beta: b + d,
            from: Some(b),
        })
    }
}

/// The acceleration at an RK4 stage, beta + d, with rates `v`.
#[inline(always)]
fn stage(
    k: &Coefficients,
    b: Trig,
    d: f64,
    v: &Vector3<f64>,
    f: &Vector3<f64>,
) -> Result<Vector3<f64>, SubstepError> {
    let (sd, cd) = dynamics::sin_cos_shifted(b.angle, b.s, b.c, d);
    if !on_side(b.s, d, sd) {
        return Err(off_side(b.angle, d));
    }
    Ok(dynamics::acceleration_sc(k, b.angle + d, sd, cd, v, f)?)
}

/// beta with its sine and cosine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trig {
    pub angle: f64,
    pub s: f64,
    pub c: f64,
}

impl Trig {
    pub fn of(angle: f64) -> Trig {
        let (s, c) = angle.sin_cos_p();
        Trig { angle, s, c }
    }
}

/// One classic RK4 step of the state (q, dq) with constant generalized force `f`.
pub fn rk4(
    m: Inertia,
    q: &Vector3<f64>,
    dq: &Vector3<f64>,
    f: &Vector3<f64>,
    dt: f64,
) -> Result<(Vector3<f64>, Vector3<f64>), SubstepError> {
    rk4_from(&m.into(), q, dq, Trig::of(q[1]), f, dt).map(|(q, dq, _)| (q, dq))
}

/// `rk4` with beta's sine and cosine known (`b`), giving the end's too. The stages' and
/// the end's come from `b` by a small shift (sin_cos_shifted), so a communication step
/// calls sin_cos once however many substeps it takes. A stage or the end on the other
/// side of a multiple of pi (sin beta of the other sign) is the singularity too: a
/// trajectory through beta = 0 between stage points must not be stepped over.
#[inline]
pub fn rk4_from(
    k: &Coefficients,
    q: &Vector3<f64>,
    dq: &Vector3<f64>,
    b: Trig,
    f: &Vector3<f64>,
    dt: f64,
) -> Result<(Vector3<f64>, Vector3<f64>, Trig), SubstepError> {
    match rk4_straight(k, q, dq, b, f, dt) {
        Some(next) => Ok(next),
        None => rk4_checked(k, q, dq, b, f, dt),
    }
}

/// RK4 in one straight line for the usual substep: every test on the way is gathered
/// into one flag (no early exit, no call), so the four stages' work can overlap, and the
/// stage angles' sines come from sines known earlier by the tiny shifts the stage
/// accelerations add (stage 3 = stage 2 + a1 h2^2 / 2 ... , see below), which keeps the
/// trigonometry off the stages' dependency chain. None: an approximation or a test does
/// not hold, and `rk4_checked` takes the substep.
#[inline(always)]
fn rk4_straight(
    k: &Coefficients,
    q: &Vector3<f64>,
    dq: &Vector3<f64>,
    b: Trig,
    f: &Vector3<f64>,
    dt: f64,
) -> Option<(Vector3<f64>, Vector3<f64>, Trig)> {
    use dynamics::{sin_cos_nudged as nudge, sin_cos_series as series};
    let h2 = 0.5 * dt;
    let k2 = k.times(h2);
    let (s, c) = (b.s, b.c);
    // Stage angles: beta + dq h2 (stage 2), + (dq + a1 h2) h2 (3), + (dq + a2 h2) dt (4),
    // and the end beta + dq dt + (a1 + a2 + a3) h2 dt / 3. The parts dq h2 and dq dt do
    // not wait for any stage; the rest are the tiny nudges.
    let (d2, dx) = (dq[1] * h2, dq[1] * dt);
    let (s2, c2) = series(s, c, d2);
    let (sx, cx) = series(s, c, dx);
    let a1 = dynamics::acceleration_unchecked(&k2, s, c, dq, f);
    let v2 = dq + a1;
    let n3 = a1[1] * h2;
    let (s3, c3) = nudge(s2, c2, n3);
    let a2 = dynamics::acceleration_unchecked(&k2, s2, c2, &v2, f);
    let v3 = dq + a2;
    let n4 = a2[1] * dt;
    let (s4, c4) = nudge(sx, cx, n4);
    let a3 = dynamics::acceleration_unchecked(&k2, s3, c3, &v3, f);
    let v4 = dq + a3 * 2.0;
    let ne = (a1[1] + a2[1] + a3[1]) * (dt * (1.0 / 3.0));
    let (se, ce) = nudge(sx, cx, ne);
    let a4 = dynamics::acceleration_unchecked(&k2, s4, c4, &v4, f);
    let (d, q_end, dq_end) = combine(q, dq, [&v2, &v3, &v4], [&a1, &a2, &a3, &a4], dt);
    // Shifts within their series; then every stage angle is within SERIES_RANGE +
    // 2 NUDGE_RANGE of beta, so with |sin beta| >= CLEAR every stage's sine has beta's
    // sign and is far from singular (nearer the singularity, rk4_checked tests each).
    let small = |n: f64| n.abs() < dynamics::NUDGE_RANGE;
    let ok = (s.abs() >= CLEAR)
        & (dx.abs() < dynamics::SERIES_RANGE)
        & small(n3)
        & small(n4)
        & small(ne)
        & acceptable(&d, &q_end, &dq_end, s);
    let end = Trig {
        angle: q_end[1],
        s: se,
        c: ce,
    };
    ok.then_some((q_end, dq_end, end))
}

/// `rk4_from` with each test where it arises, to say what failed.
#[cold]
#[inline(never)]
fn rk4_checked(
    k: &Coefficients,
    q: &Vector3<f64>,
    dq: &Vector3<f64>,
    b: Trig,
    f: &Vector3<f64>,
    dt: f64,
) -> Result<(Vector3<f64>, Vector3<f64>, Trig), SubstepError> {
    let h2 = 0.5 * dt;
    // Accelerations come times h2 (k2): a dt is then 2 (a h2), exactly.
    let k2 = k.times(h2);
    let stage = |d: f64, v: &Vector3<f64>| stage(&k2, b, d, v, f);
    let a1 = dynamics::acceleration_sc(&k2, b.angle, b.s, b.c, dq, f)?;
    // Each stage's shift of beta straight from its rate (not as a difference of angles).
    let v2 = dq + a1;
    let a2 = stage(dq[1] * h2, &v2)?;
    let v3 = dq + a2;
    let a3 = stage(v2[1] * h2, &v3)?;
    let v4 = dq + a3 * 2.0;
    let a4 = stage(v3[1] * dt, &v4)?;
    let (d, q_end, dq_end) = combine(q, dq, [&v2, &v3, &v4], [&a1, &a2, &a3, &a4], dt);
    if !acceptable(&d, &q_end, &dq_end, b.s) {
        return Err(SubstepError::TooFar { moved: d[1] });
    }
    // No sign test at the end: |d| <= MAX_MOVE |sin beta| < |sin beta|, and the nearest
    // multiple of pi is asin(|sin beta|) >= |sin beta| away, so an accepted end cannot
    // have crossed one.
    let (s, c) = dynamics::sin_cos_shifted(b.angle, b.s, b.c, d[1]);
    let end = Trig {
        angle: q_end[1],
        s,
        c,
    };
    Ok((q_end, dq_end, end))
}

/// RK4's weighted sums: the angles' move dt / 6 (v1 + 2 v2 + 2 v3 + v4), the end state,
/// and the new rates with (a h2) / 3 = a dt / 6 (the stages' accelerations come times h2).
#[inline(always)]
fn combine(
    q: &Vector3<f64>,
    dq: &Vector3<f64>,
    v: [&Vector3<f64>; 3],
    a: [&Vector3<f64>; 4],
    dt: f64,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let d = (dq + v[0] * 2.0 + v[1] * 2.0 + v[2]) * (dt * (1.0 / 6.0));
    let dq_end = dq + (a[0] + a[1] * 2.0 + a[2] * 2.0 + a[3]) * (1.0 / 3.0);
    (d, q + d, dq_end)
}

/// Whether a substep's end is finite and moved no angle too far (beta: relative to
/// |sin beta| = |s|). Plain arithmetic on the six numbers (this runs every substep): NaN
/// and infinities fail every comparison or make the sum NaN.
#[inline(always)]
fn acceptable(d: &Vector3<f64>, q_end: &Vector3<f64>, dq_end: &Vector3<f64>, s: f64) -> bool {
    let finite = (q_end.sum() + dq_end.sum()) * 0.0 == 0.0;
    let turns = d[0].abs().max(d[1].abs()).max(d[2].abs());
    finite & (d[1].abs() <= MAX_MOVE * s.abs()) & (turns <= MAX_TURN)
}

/// Why a substep could not be completed; `after` is how far into it the state got.
pub enum Failure {
    Singular {
        after: f64,
        what: Singular,
    },
    Breakdown {
        after: f64,
        sin_beta: f64,
        moved: f64,
    },
}

impl Failure {
    /// The communication step's result for a substep that started at `at`.
    pub fn into_result(self, at: f64, tau: &Vector3<f64>) -> StepResult {
        match self {
            Failure::Singular { after, what } => StepResult::Stopped {
                time: at + after,
                reason: what.to_string(),
            },
            Failure::Breakdown { after, sin_beta, moved } if sin_beta.abs() < NEAR_SINGULAR => {
                StepResult::Stopped {
                    time: at + after,
                    reason: format!(
                        "near the coordinate singularity (|sin(beta)| = {:e}) the motion is too fast to integrate (beta would move by {moved:e} rad in the shortest substep)",
                        sin_beta.abs()
                    ),
                }
            }
            Failure::Breakdown { after, moved, .. } => StepResult::Failed(format!(
                "the state overflowed at t = {} (torque {tau:?}, beta would move by {moved:e} rad in the shortest substep): the inputs or parameters are out of any physical range",
                at + after
            )),
        }
    }
}

/// Advances (q, dq) over `dt`: one RK4 substep where it is accepted, else halving
/// substeps (and doubling them again) until `dt` is covered. `b` is beta's sine and
/// cosine before and after.
#[inline]
pub fn advance(
    k: &Coefficients,
    q: &mut Vector3<f64>,
    dq: &mut Vector3<f64>,
    b: &mut Trig,
    f: &Vector3<f64>,
    dt: f64,
    budget: &mut u32,
) -> Result<(), Failure> {
    let mut moved = match rk4_from(k, q, dq, *b, f, dt) {
        Ok((q1, dq1, b1)) => {
            (*q, *dq, *b) = (q1, dq1, b1);
            return Ok(());
        }
        Err(SubstepError::Singular(what)) => return Err(Failure::Singular { after: 0.0, what }),
        Err(SubstepError::TooFar { moved }) => moved,
    };
    let (mut done, mut h) = (0.0, 0.5 * dt);
    let shortest = dt * 0.5f64.powi(MAX_HALVINGS);
    while done < dt {
        let breakdown = |done, moved, q: &Vector3<f64>| Failure::Breakdown {
            after: done,
            sin_beta: q[1].sin_p(),
            moved,
        };
        if *budget == 0 || h < shortest {
            return Err(breakdown(done, moved, q));
        }
        *budget -= 1;
        let last = h >= dt - done;
        let h_now = if last { dt - done } else { h };
        // Refined substeps are rare: each starts from a fresh sin_cos.
        match rk4_from(k, q, dq, Trig::of(q[1]), f, h_now) {
            Ok((q1, dq1, b1)) => {
                (*q, *dq, *b) = (q1, dq1, b1);
                done = if last { dt } else { done + h_now };
                h = (2.0 * h).min(dt);
            }
            Err(SubstepError::TooFar { moved: d }) => {
                moved = d;
                h *= 0.5;
            }
            Err(SubstepError::Singular(what)) => {
                return Err(Failure::Singular { after: done, what })
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded states over the whole beta range, usual rates and torques.
    fn states() -> impl Iterator<Item = (Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..2000).map(move |_| {
            let mut v = |lo: f64, hi: f64| lo + (hi - lo) * next();
            (
                Vector3::new(v(-3.0, 3.0), v(0.05, 3.09), v(-3.0, 3.0)),
                Vector3::new(v(-8.0, 8.0), v(-8.0, 8.0), v(-8.0, 8.0)),
                Vector3::new(v(-0.5, 0.5), v(-0.5, 0.5), v(-0.5, 0.5)),
            )
        })
    }

    #[test]
    fn the_straight_line_substep_equals_the_checked_one_to_rounding() {
        let k = Coefficients::from(Inertia {
            ia: 0.01,
            ic: 0.016,
        });
        let mut straight = 0;
        for (q, dq, f) in states() {
            let b = Trig::of(q[1]);
            let checked = rk4_checked(&k, &q, &dq, b, &f, 1e-4).unwrap();
            let Some(fast) = rk4_straight(&k, &q, &dq, b, &f, 1e-4) else {
                continue;
            };
            straight += 1;
            assert!((fast.0 - checked.0).amax() < 1e-15, "{q} {dq}");
            assert!((fast.1 - checked.1).amax() < 1e-13, "{q} {dq}");
            let (s, c) = fast.0[1].sin_cos_p();
            assert!((fast.2.s - s).abs() < 1e-15 && (fast.2.c - c).abs() < 1e-15);
        }
        assert!(
            straight > 1900,
            "only {straight} of 2000 substeps took the straight path"
        );
    }

    #[test]
    fn the_straight_line_substep_refuses_what_it_cannot_take() {
        let k = Coefficients::from(Inertia {
            ia: 0.01,
            ic: 0.016,
        });
        let f = Vector3::zeros();
        // Fast enough that the angle's shift leaves the series' range; near the singularity.
        let fast = Vector3::new(0.0, 150.0, 0.0);
        assert!(rk4_straight(
            &k,
            &Vector3::new(0.0, 1.0, 0.0),
            &fast,
            Trig::of(1.0),
            &f,
            1e-4
        )
        .is_none());
        let q = Vector3::new(0.0, 1e-7, 0.0);
        assert!(rk4_straight(&k, &q, &Vector3::zeros(), Trig::of(q[1]), &f, 1e-4).is_none());
        assert!(rk4_from(&k, &q, &Vector3::zeros(), Trig::of(q[1]), &f, 1e-4).is_err());
    }
}
