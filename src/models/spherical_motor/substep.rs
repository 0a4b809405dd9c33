//! One RK4 substep of the plant, and its refinement where the motion is too fast for it:
//! near the coordinate singularity (beta -> 0 or pi) the rates grow like 1 / sin^2 beta,
//! and a fixed substep would step over the singularity or blow up.

use crate::dynamics::{self, Inertia, Singular};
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
    m: Inertia,
    b: f64,
    s: f64,
    c: f64,
    d: f64,
    v: &Vector3<f64>,
    f: &Vector3<f64>,
) -> Result<Vector3<f64>, SubstepError> {
    let (sd, cd) = dynamics::sin_cos_shifted(b, s, c, d);
    if !on_side(s, d, sd) {
        return Err(off_side(b, d));
    }
    Ok(dynamics::acceleration_sc(m, b + d, sd, cd, v, f)?)
}

/// One classic RK4 step of the state (q, dq) with constant generalized force `f`. The
/// stages' sin/cos of beta come from the first one's by a small shift. A stage or the end
/// on the other side of a multiple of pi (sin beta of the other sign) is the singularity
/// too: a trajectory through beta = 0 between stage points must not be stepped over.
pub fn rk4(
    m: Inertia,
    q: &Vector3<f64>,
    dq: &Vector3<f64>,
    f: &Vector3<f64>,
    dt: f64,
) -> Result<(Vector3<f64>, Vector3<f64>), SubstepError> {
    let h2 = 0.5 * dt;
    let b = q[1];
    let (s, c) = b.sin_cos();
    let stage = |d: f64, v: &Vector3<f64>| stage(m, b, s, c, d, v, f);
    let a1 = dynamics::acceleration_sc(m, b, s, c, dq, f)?;
    let (q2, v2) = (q + dq * h2, dq + a1 * h2);
    let a2 = stage(q2[1] - b, &v2)?;
    let (q3, v3) = (q + v2 * h2, dq + a2 * h2);
    let a3 = stage(q3[1] - b, &v3)?;
    let (q4, v4) = (q + v3 * dt, dq + a3 * dt);
    let a4 = stage(q4[1] - b, &v4)?;
    let s6 = dt / 6.0;
    let q_end = q + (dq + v2 * 2.0 + v3 * 2.0 + v4) * s6;
    // No sign test at the end: |d_end| <= MAX_MOVE |sin beta| < |sin beta|, and the
    // nearest multiple of pi is asin(|sin beta|) >= |sin beta| away, so an accepted end
    // cannot have crossed one.
    let d_end = q_end[1] - b;
    let dq_end = dq + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * s6;
    // Plain arithmetic on the six numbers (this runs every substep): NaN and infinities
    // fail every comparison below or make the sum NaN.
    let finite = (q_end.sum() + dq_end.sum()) * 0.0 == 0.0;
    let d = q_end - q;
    let turns = d[0].abs().max(d[1].abs()).max(d[2].abs());
    if !(finite && d_end.abs() <= MAX_MOVE * s.abs() && turns <= MAX_TURN) {
        return Err(SubstepError::TooFar { moved: d_end });
    }
    Ok((q_end, dq_end))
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
/// substeps (and doubling them again) until `dt` is covered.
#[inline]
pub fn advance(
    m: Inertia,
    q: &mut Vector3<f64>,
    dq: &mut Vector3<f64>,
    f: &Vector3<f64>,
    dt: f64,
    budget: &mut u32,
) -> Result<(), Failure> {
    let first = match rk4(m, q, dq, f, dt) {
        Ok(next) => Ok(next),
        Err(SubstepError::Singular(what)) => return Err(Failure::Singular { after: 0.0, what }),
        Err(SubstepError::TooFar { moved }) => Err(moved),
    };
    let Err(mut moved) = first.map(|(q1, dq1)| (*q, *dq) = (q1, dq1)) else {
        return Ok(());
    };
    let (mut done, mut h) = (0.0, 0.5 * dt);
    let shortest = dt * 0.5f64.powi(MAX_HALVINGS);
    while done < dt {
        let breakdown = |done, moved, q: &Vector3<f64>| Failure::Breakdown {
            after: done,
            sin_beta: q[1].sin(),
            moved,
        };
        if *budget == 0 || h < shortest {
            return Err(breakdown(done, moved, q));
        }
        *budget -= 1;
        let last = h >= dt - done;
        let h_now = if last { dt - done } else { h };
        match rk4(m, q, dq, f, h_now) {
            Ok((q1, dq1)) => {
                (*q, *dq) = (q1, dq1);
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
