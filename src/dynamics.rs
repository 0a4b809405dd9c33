//! Rigid axisymmetric rotor in ZYZ Euler angles (docs/spec.md section 2): the matrices of
//! H(q) q'' + B(q) v1 + C(q) v2 = tau, kinetic energy and forward kinematics. Shared by the
//! plant and by the controllers' model-based (equivalent) term.

use crate::fmt::Num;
use crate::math::Portable;
use nalgebra::{Matrix3, Vector3};
pub use smc_laws::motor::{
    centrifugal_matrix, coriolis_matrix, inverse_dynamics, mass_matrix, velocity_terms,
    velocity_terms_sc, Inertia,
};

/// |sin beta| below which H is treated as singular.
pub const SINGULARITY_THRESHOLD: f64 = 1e-6;

/// The Euler angle beta is too close to 0 or pi (`from` None), or crosses a multiple of pi
/// within an integration step from beta = `from` (sin beta changes sign): H is singular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Singular {
    pub beta: f64,
    pub from: Option<f64>,
}

impl std::fmt::Display for Singular {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.from {
            None => write!(
                f,
                "the Euler angles are singular: |sin(beta)| = {:e} < {:e} at beta = {} rad",
                self.beta.sin_p().abs(),
                SINGULARITY_THRESHOLD,
                Num(self.beta)
            ),
            Some(b0) => write!(
                f,
                "the Euler angles are singular: beta crosses a multiple of pi (sin(beta) changes sign) between {} and {} rad",
                Num(b0),
                Num(self.beta)
            ),
        }
    }
}

/// Constants of the accelerations that depend on the inertia only: computed once per
/// communication step, so that the RK4 stages multiply where they would divide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    ic: f64,
    inv_ia: f64,
    inv_ic: f64,
    /// 2 (Ia - Ic) and Ic - Ia, of the velocity terms.
    two_a_minus_c: f64,
    c_minus_a: f64,
}

impl Coefficients {
    /// Coefficients whose accelerations come out multiplied by `h` (an RK4 stage needs
    /// a h, not a: the product is folded into the constants, off the dependency chain).
    pub fn times(self, h: f64) -> Coefficients {
        Coefficients {
            inv_ia: self.inv_ia * h,
            inv_ic: self.inv_ic * h,
            ..self
        }
    }
}

impl From<Inertia> for Coefficients {
    fn from(m: Inertia) -> Self {
        Coefficients {
            ic: m.ic,
            inv_ia: 1.0 / m.ia,
            inv_ic: 1.0 / m.ic,
            two_a_minus_c: 2.0 * (m.ia - m.ic),
            c_minus_a: m.ic - m.ia,
        }
    }
}

/// q'' = H^-1 (tau - B v1 - C v2), with H inverted in closed form (det H = Ia^2 Ic s^2).
pub fn acceleration(
    m: Inertia,
    q: &Vector3<f64>,
    dq: &Vector3<f64>,
    tau: &Vector3<f64>,
) -> Result<Vector3<f64>, Singular> {
    let (s, c) = q[1].sin_cos_p();
    acceleration_sc(&m.into(), q[1], s, c, dq, tau)
}

/// `acceleration` at beta with s = sin beta, c = cos beta already known. With r = tau -
/// B v1 - C v2, the inverse of H = [[Ia s^2 + Ic c^2, 0, Ic c], [0, Ia, 0], [Ic c, 0, Ic]]
/// gives a'' = (r1 - c r3) / (Ia s^2), b'' = r2 / Ia, g'' = r3 / Ic - c a'': one
/// division, on a branch of the stage's dependency chain that runs beside the others.
#[inline]
pub fn acceleration_sc(
    k: &Coefficients,
    beta: f64,
    s: f64,
    c: f64,
    dq: &Vector3<f64>,
    tau: &Vector3<f64>,
) -> Result<Vector3<f64>, Singular> {
    if s.abs() < SINGULARITY_THRESHOLD {
        return Err(Singular { beta, from: None });
    }
    Ok(acceleration_unchecked(k, s, c, dq, tau))
}

/// `acceleration_sc` without the singularity test, for callers that test it themselves.
#[inline(always)]
pub fn acceleration_unchecked(
    k: &Coefficients,
    s: f64,
    c: f64,
    dq: &Vector3<f64>,
    tau: &Vector3<f64>,
) -> Vector3<f64> {
    // Common factors taken out: 27 operations instead of 33 (this runs four times per
    // RK4 substep).
    let (da, db, dg) = (dq[0], dq[1], dq[2]);
    let (ics, sc) = (k.ic * s, s * c);
    let ics_dg = ics * dg;
    let r0 = tau[0] - db * ((sc * k.two_a_minus_c) * da - ics_dg);
    let r1 = tau[1] - da * (ics_dg + (sc * k.c_minus_a) * da);
    let r2 = tau[2] + (ics * da) * db;
    // g'' = r3 / Ic - c a'' expanded, so that it does not wait for a''.
    let w = k.inv_ia / (s * s);
    let cw = c * w;
    Vector3::new(
        r0 * w - cw * r2,
        r1 * k.inv_ia,
        r2 * (k.inv_ic + c * cw) - cw * r0,
    )
}

/// The shifts `sin_cos_series` is exact to rounding for.
pub const SERIES_RANGE: f64 = 0.01;

/// (sin, cos) of beta + d from (sin beta, cos beta): by the addition theorem with the
/// Taylor series of sin d and cos d (`sin_cos_series`), which is much cheaper than a new
/// sin_cos; larger d calls sin_cos.
#[inline]
pub fn sin_cos_shifted(beta: f64, s: f64, c: f64, d: f64) -> (f64, f64) {
    if d.abs() >= SERIES_RANGE {
        return sin_cos_far(beta + d);
    }
    sin_cos_series(s, c, d)
}

/// (sin, cos) of beta + d from s = sin beta, c = cos beta by the series of sin d and
/// cos d (truncation below 1e-17 for |d| < SERIES_RANGE; meaningless beyond).
#[inline(always)]
pub fn sin_cos_series(s: f64, c: f64, d: f64) -> (f64, f64) {
    // The series in Estrin's form (powers d^2, d^4 first, then two short Horner pieces
    // side by side): each RK4 stage waits for this, and the nested form's chain of eight
    // dependent operations is five here. Products with reciprocals, no divisions.
    const I6: f64 = 1.0 / 6.0;
    const I24: f64 = 1.0 / 24.0;
    const I120: f64 = 1.0 / 120.0;
    const I720: f64 = 1.0 / 720.0;
    const I5040: f64 = 1.0 / 5040.0;
    let d2 = d * d;
    let d4 = d2 * d2;
    let sd = d * ((1.0 - d2 * I6) + d4 * (I120 - d2 * I5040));
    let cd = (1.0 - d2 * 0.5) + d4 * (I24 - d2 * I720);
    (s * cd + c * sd, c * cd - s * sd)
}

/// The shifts `sin_cos_nudged` is exact to rounding for: its series stops before d^3 / 6,
/// below 5e-18 here.
pub const NUDGE_RANGE: f64 = 3e-6;

/// (sin, cos) of beta + d for a tiny d (|d| < NUDGE_RANGE): sin d = d, cos d = 1 - d^2 / 2;
/// four operations deep where `sin_cos_series` is seven.
#[inline(always)]
pub fn sin_cos_nudged(s: f64, c: f64, d: f64) -> (f64, f64) {
    let h = 0.5 * (d * d);
    (s + (c * d - s * h), c - (s * d + c * h))
}

/// Out of line and cold: the hot stages then need not keep their registers across a call.
#[cold]
#[inline(never)]
fn sin_cos_far(x: f64) -> (f64, f64) {
    x.sin_cos_p()
}

/// Kinetic energy T = 1/2 Ia (b'^2 + a'^2 sin^2 b) + 1/2 Ic (g' + a' cos b)^2.
pub fn kinetic_energy(m: Inertia, q: &Vector3<f64>, dq: &Vector3<f64>) -> f64 {
    let (s, c) = q[1].sin_cos_p();
    kinetic_energy_sc(m, s, c, dq)
}

/// `kinetic_energy` with s = sin beta, c = cos beta already known.
pub fn kinetic_energy_sc(m: Inertia, s: f64, c: f64, dq: &Vector3<f64>) -> f64 {
    0.5 * m.ia * (dq[1] * dq[1] + dq[0] * dq[0] * s * s) + 0.5 * m.ic * (dq[2] + dq[0] * c).powi(2)
}

/// Forward kinematics R = Rz(alpha) Ry(beta) Rz(gamma).
pub fn rotation(q: &Vector3<f64>) -> Matrix3<f64> {
    rotation_sc(q.map(Portable::sin_cos_p).into())
}

/// `rotation` from the (sin, cos) of alpha, beta, gamma: the product written out.
pub fn rotation_sc(t: [(f64, f64); 3]) -> Matrix3<f64> {
    let [(sa, ca), (sb, cb), (sg, cg)] = t;
    let (ca_cb, sa_cb) = (ca * cb, sa * cb);
    Matrix3::new(
        ca_cb * cg - sa * sg,
        -ca_cb * sg - sa * cg,
        ca * sb,
        sa_cb * cg + ca * sg,
        -sa_cb * sg + ca * cg,
        sa * sb,
        -sb * cg,
        sb * sg,
        cb,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_singularity_message_writes_tiny_angles_short() {
        let crossing = Singular {
            beta: -1e-70,
            from: Some(1e-80),
        }
        .to_string();
        assert!(crossing.contains("1e-80 and -1e-70 rad"), "{crossing}");
        let near = Singular {
            beta: 3e-7,
            from: None,
        }
        .to_string();
        assert!(
            near.contains("at beta = 3e-7 rad") && near.len() < 120,
            "{near}"
        );
    }
    use nalgebra::Rotation3;

    const M: Inertia = Inertia {
        ia: 0.010,
        ic: 0.016,
    };

    #[test]
    fn mass_matrix_is_symmetric_positive_definite_away_from_singularity() {
        for k in 1..200 {
            let beta = k as f64 * std::f64::consts::PI / 200.0;
            let h = mass_matrix(M, beta);
            assert_eq!(h, h.transpose());
            let eig = h.symmetric_eigenvalues();
            assert!(
                eig.iter().all(|&l| l > 0.0),
                "beta {beta}: eigenvalues {eig}"
            );
            let det = M.ia * M.ia * M.ic * beta.sin_p().powi(2);
            assert!((h.determinant() - det).abs() < 1e-15);
        }
    }

    #[test]
    fn closed_form_acceleration_equals_general_solve() {
        let q = Vector3::new(0.3, 0.9, -1.2);
        let dq = Vector3::new(1.5, -0.7, 2.2);
        let tau = Vector3::new(0.1, -0.2, 0.05);
        let rhs = tau
            - coriolis_matrix(M, q[1]) * Vector3::new(dq[0] * dq[1], dq[0] * dq[2], dq[1] * dq[2])
            - centrifugal_matrix(M, q[1]) * dq.component_mul(&dq);
        let general = mass_matrix(M, q[1]).lu().solve(&rhs).unwrap();
        let closed = acceleration(M, &q, &dq, &tau).unwrap();
        assert!((general - closed).norm() < 1e-10 * general.norm());
    }

    #[test]
    fn equations_follow_from_the_lagrangian() {
        // tau = d/dt(dT/dq') - dT/dq, checked by finite differences of T along a motion.
        let q = Vector3::new(0.2, 0.8, 0.4);
        let dq = Vector3::new(0.9, -1.1, 0.6);
        let ddq = Vector3::new(0.3, 0.5, -0.4);
        let tau = mass_matrix(M, q[1]) * ddq + velocity_terms(M, q[1], &dq);
        let e = 1e-6;
        let dt_ddq = |q: &Vector3<f64>, dq: &Vector3<f64>, i: usize| {
            let mut p = *dq;
            p[i] += e;
            let mut n = *dq;
            n[i] -= e;
            (kinetic_energy(M, q, &p) - kinetic_energy(M, q, &n)) / (2.0 * e)
        };
        for i in 0..3 {
            let h = 1e-5;
            let d_dt = (dt_ddq(&(q + dq * h), &(dq + ddq * h), i)
                - dt_ddq(&(q - dq * h), &(dq - ddq * h), i))
                / (2.0 * h);
            let mut qp = q;
            qp[i] += e;
            let mut qn = q;
            qn[i] -= e;
            let dt_dq = (kinetic_energy(M, &qp, &dq) - kinetic_energy(M, &qn, &dq)) / (2.0 * e);
            assert!(
                (d_dt - dt_dq - tau[i]).abs() < 1e-6,
                "axis {i}: {} vs {}",
                d_dt - dt_dq,
                tau[i]
            );
        }
    }

    #[test]
    fn inverse_dynamics_is_h_ddq_plus_the_velocity_terms() {
        let (beta, ddq, dq) = (
            0.9,
            Vector3::new(0.3, -0.5, 0.7),
            Vector3::new(1.5, -0.7, 2.2),
        );
        let expected = mass_matrix(M, beta) * ddq + velocity_terms(M, beta, &dq);
        assert!((inverse_dynamics(M, beta, &ddq, &dq) - expected).norm() < 1e-15);
    }

    #[test]
    fn shifted_sin_cos_equals_sin_cos() {
        for k in -50..=50 {
            let beta = 0.7 + k as f64 * 0.13;
            let (s, c) = beta.sin_cos_p();
            for d in [0.0, 1e-9, -3e-5, 1e-4, 0.004, -0.0099, 0.02, -0.5] {
                let (s2, c2) = sin_cos_shifted(beta, s, c, d);
                let (s3, c3) = (beta + d).sin_cos_p();
                assert!(
                    (s2 - s3).abs() < 1e-15 && (c2 - c3).abs() < 1e-15,
                    "beta {beta} d {d}"
                );
            }
        }
    }

    #[test]
    fn singularity_is_reported() {
        let z = Vector3::zeros();
        assert!(acceleration(M, &Vector3::new(0.0, 1e-7, 0.0), &z, &z).is_err());
        assert!(acceleration(M, &Vector3::new(0.0, std::f64::consts::PI, 0.0), &z, &z).is_err());
        assert!(acceleration(M, &Vector3::new(0.0, 1e-5, 0.0), &z, &z).is_ok());
    }

    #[test]
    fn the_written_out_rotation_is_the_product_of_the_three() {
        let (z, y) = (Vector3::z_axis(), Vector3::y_axis());
        for q in [
            Vector3::new(0.4, 1.1, -0.3),
            Vector3::new(-2.9, 0.05, 3.1),
            Vector3::new(1e3, 3.0, -7.0),
        ] {
            let product = Rotation3::from_axis_angle(&z, q[0])
                * Rotation3::from_axis_angle(&y, q[1])
                * Rotation3::from_axis_angle(&z, q[2]);
            assert!((rotation(&q) - product.into_inner()).amax() < 1e-15, "{q}");
        }
    }

    #[test]
    fn rotation_is_zyz() {
        let q = Vector3::new(0.4, 1.1, -0.3);
        let r = rotation(&q);
        let (sa, ca) = q[0].sin_cos_p();
        let (sb, cb) = q[1].sin_cos_p();
        // The shaft (third column) of Rz Ry Rz depends on alpha and beta only.
        assert!((r.column(2) - Vector3::new(ca * sb, sa * sb, cb)).norm() < 1e-15);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
    }
}
