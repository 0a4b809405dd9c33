//! Tracking error, sliding surfaces (PD and PID) and the model-based equivalent term.

use super::reference::Reference;
use crate::motor::{self, Inertia};
use nalgebra::Vector3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    /// S = de + lambda e
    Pd,
    /// S = de + lambda e + (lambda^2 / 4) integral(e)
    Pid,
}

/// Everything a law needs at one communication point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sliding {
    /// e = q - q_ref
    pub e: Vector3<f64>,
    /// de = dq - dq_ref
    pub de: Vector3<f64>,
    /// The sliding surface S.
    pub s: Vector3<f64>,
    /// tau_eq = H^(q) (ddq_ref - lambda de - [PID: lambda^2/4 e]) + B^ v1 + C^ v2
    pub tau_eq: Vector3<f64>,
}

/// Evaluates error, surface and equivalent term with the controller's model `model`.
/// `integral` is the integral of e (used by the PID surface only).
pub fn evaluate(
    surface: Surface,
    lambda: &Vector3<f64>,
    model: Inertia,
    q: &Vector3<f64>,
    dq: &Vector3<f64>,
    r: &Reference,
    integral: &Vector3<f64>,
) -> Sliding {
    let e = q - r.q;
    let de = dq - r.dq;
    let mut s = de + lambda.component_mul(&e);
    let mut ddq = r.ddq - lambda.component_mul(&de);
    if surface == Surface::Pid {
        let k = lambda.component_mul(lambda) / 4.0;
        s += k.component_mul(integral);
        ddq -= k.component_mul(&e);
    }
    let tau_eq = motor::inverse_dynamics(model, q[1], &ddq, dq);
    Sliding { e, de, s, tau_eq }
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: Inertia = Inertia {
        ia: 0.01,
        ic: 0.016,
    };

    fn reference() -> Reference {
        Reference {
            q: Vector3::new(1.0, 1.5, 1.0),
            dq: Vector3::new(0.1, 0.0, -0.1),
            ddq: Vector3::new(0.0, 0.2, 0.0),
        }
    }

    #[test]
    fn pd_and_pid_surfaces() {
        let lambda = Vector3::repeat(4.0);
        let (q, dq) = (Vector3::new(0.5, 1.0, 0.8), Vector3::new(0.2, 0.3, 0.0));
        let integral = Vector3::new(0.1, -0.2, 0.3);
        let pd = evaluate(Surface::Pd, &lambda, M, &q, &dq, &reference(), &integral);
        let pid = evaluate(Surface::Pid, &lambda, M, &q, &dq, &reference(), &integral);
        assert_eq!(pd.e, q - reference().q);
        assert_eq!(pd.s, pd.de + pd.e * 4.0);
        assert!((pid.s - (pd.s + integral * 4.0)).norm() < 1e-15);
        // The PID equivalent term also cancels the lambda^2/4 e part of dS/dt.
        let diff = pd.tau_eq - pid.tau_eq;
        let expected = motor::mass_matrix(M, q[1]) * (pd.e * 4.0);
        assert!((diff - expected).norm() < 1e-15);
    }

    #[test]
    fn the_equivalent_term_makes_the_surface_stationary_on_the_model() {
        // With tau = tau_eq on a plant equal to the model, dS/dt = 0: the plant's ddq
        // from H^-1 (tau - B v1 - C v2), by a general inverse.
        let lambda = Vector3::new(5.0, 3.0, 2.0);
        let (q, dq) = (Vector3::new(0.5, 1.0, 0.8), Vector3::new(0.2, 0.3, -0.4));
        let zero = Vector3::zeros();
        let s = evaluate(Surface::Pd, &lambda, M, &q, &dq, &reference(), &zero);
        let h = motor::mass_matrix(M, q[1]).try_inverse().unwrap();
        let ddq = h * (s.tau_eq - motor::velocity_terms(M, q[1], &dq));
        let ds = (ddq - reference().ddq) + lambda.component_mul(&s.de);
        assert!(ds.norm() < 1e-12, "{ds}");
    }
}
