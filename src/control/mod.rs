//! The control code of docs/spec.md section 3, from the law crate (`smc-laws`, no_std, the
//! one copy the firmware shares): the reference generator, the tracking error and sliding
//! surfaces with the model-based equivalent term, and the laws.

pub use smc_laws::{laws, reference, sampled, sliding};

#[cfg(test)]
mod tests {
    use super::reference::Reference;
    use super::sliding::{evaluate, Surface};
    use crate::dynamics::{self, Inertia};
    use nalgebra::Vector3;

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
    fn the_equivalent_term_makes_the_surface_stationary_on_the_model() {
        // With tau = tau_eq on a plant equal to the model, dS/dt = 0.
        let lambda = Vector3::new(5.0, 3.0, 2.0);
        let (q, dq) = (Vector3::new(0.5, 1.0, 0.8), Vector3::new(0.2, 0.3, -0.4));
        let s = evaluate(
            Surface::Pd,
            &lambda,
            M,
            &q,
            &dq,
            &reference(),
            &Vector3::zeros(),
        );
        let ddq = dynamics::acceleration(M, &q, &dq, &s.tau_eq).unwrap();
        let ds = (ddq - reference().ddq) + lambda.component_mul(&s.de);
        assert!(ds.norm() < 1e-12, "{ds}");
    }
}
