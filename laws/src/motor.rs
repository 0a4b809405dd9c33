//! The spherical motor's rigid axisymmetric rotor in ZYZ Euler angles (docs/spec.md section
//! 2): the matrices of H(q) q'' + B(q) v1 + C(q) v2 = tau and the inverse dynamics the
//! controllers' model-based (equivalent) term needs. The plant's forward dynamics, which
//! divide by H, live beside the plant in the FMU library.

use crate::math::Portable;
use nalgebra::{Matrix3, Vector3};

/// Principal moments of inertia: `ia` = Ixx = Iyy, `ic` = Izz.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    pub ia: f64,
    pub ic: f64,
}

/// Inertia matrix H(q); only beta enters.
pub fn mass_matrix(m: Inertia, beta: f64) -> Matrix3<f64> {
    let (s, c) = beta.sin_cos_p();
    Matrix3::new(
        m.ia * s * s + m.ic * c * c,
        0.0,
        m.ic * c,
        0.0,
        m.ia,
        0.0,
        m.ic * c,
        0.0,
        m.ic,
    )
}

/// Coriolis matrix B(q), multiplying v1 = [a'b', a'g', b'g'].
pub fn coriolis_matrix(m: Inertia, beta: f64) -> Matrix3<f64> {
    let (s, c) = beta.sin_cos_p();
    Matrix3::new(
        2.0 * (m.ia - m.ic) * s * c,
        0.0,
        -m.ic * s,
        0.0,
        m.ic * s,
        0.0,
        -m.ic * s,
        0.0,
        0.0,
    )
}

/// Centrifugal matrix C(q), multiplying v2 = [a'^2, b'^2, g'^2].
pub fn centrifugal_matrix(m: Inertia, beta: f64) -> Matrix3<f64> {
    let (s, c) = beta.sin_cos_p();
    Matrix3::new(
        0.0,
        0.0,
        0.0,
        (m.ic - m.ia) * s * c,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    )
}

/// B(q) v1 + C(q) v2, written out: the matrices are sparse and this runs in every RK4 stage.
pub fn velocity_terms(m: Inertia, beta: f64, dq: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = beta.sin_cos_p();
    velocity_terms_sc(m, s, c, dq)
}

/// tau = H(q) ddq + B(q) v1 + C(q) v2, with one sin_cos of beta for both terms.
pub fn inverse_dynamics(
    m: Inertia,
    beta: f64,
    ddq: &Vector3<f64>,
    dq: &Vector3<f64>,
) -> Vector3<f64> {
    let (s, c) = beta.sin_cos_p();
    let h13 = m.ic * c;
    let h_ddq = Vector3::new(
        (m.ia * s * s + m.ic * c * c) * ddq[0] + h13 * ddq[2],
        m.ia * ddq[1],
        h13 * ddq[0] + m.ic * ddq[2],
    );
    h_ddq + velocity_terms_sc(m, s, c, dq)
}

/// `velocity_terms` with s = sin beta, c = cos beta already known.
pub fn velocity_terms_sc(m: Inertia, s: f64, c: f64, dq: &Vector3<f64>) -> Vector3<f64> {
    let (da, db, dg) = (dq[0], dq[1], dq[2]);
    Vector3::new(
        2.0 * (m.ia - m.ic) * s * c * da * db - m.ic * s * db * dg,
        m.ic * s * da * dg + (m.ic - m.ia) * s * c * da * da,
        -m.ic * s * da * db,
    )
}
