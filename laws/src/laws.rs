//! The switching functions, the control laws of docs/spec.md section 3, and the torque limit.

use super::sliding::Sliding;
use crate::fuzzy::Mamdani;
use crate::math::{clamp, Portable};
use nalgebra::Vector3;

/// sgn with sgn(0) = 0.
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// sat(x) = clamp(x, -1, 1).
pub fn sat(x: f64) -> f64 {
    clamp(x, -1.0, 1.0)
}

/// Clamps each axis to +-limit where the limit is > 0 (0 = unlimited).
pub fn limit(tau: Vector3<f64>, tau_max: &Vector3<f64>) -> Vector3<f64> {
    tau.zip_map(tau_max, |t, m| if m > 0.0 { clamp(t, -m, m) } else { t })
}

/// Conventional SMC: tau = tau_eq - K sgn(S).
pub fn smc(s: &Sliding, k: &Vector3<f64>) -> Vector3<f64> {
    s.tau_eq - k.component_mul(&s.s.map(sgn))
}

/// Boundary layer: tau = tau_eq - K sat(S / phi).
pub fn saturation(s: &Sliding, k: &Vector3<f64>, phi: &Vector3<f64>) -> Vector3<f64> {
    s.tau_eq - k.component_mul(&s.s.zip_map(phi, |x, p| sat(x / p)))
}

/// Parallel linear term: tau = tau_eq - Ka sgn(S) - Kb S.
pub fn pd_parallel(s: &Sliding, ka: &Vector3<f64>, kb: &Vector3<f64>) -> Vector3<f64> {
    s.tau_eq - ka.component_mul(&s.s.map(sgn)) - kb.component_mul(&s.s)
}

/// Super-twisting (a second-order sliding mode): tau = tau_eq - k1 |S|^(1/2) sgn(S) + v,
/// with v the integral of -k2 sgn(S) (`super_twisting_rate`).
pub fn super_twisting(s: &Sliding, k1: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    s.tau_eq - k1.component_mul(&s.s.map(|x| x.abs().sqrt_p() * sgn(x))) + v
}

/// dv/dt = -k2 sgn(S) of the super-twisting law.
pub fn super_twisting_rate(s: &Sliding, k2: &Vector3<f64>) -> Vector3<f64> {
    -k2.component_mul(&s.s.map(sgn))
}

/// Gains of the fuzzy law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyGains {
    pub ka: Vector3<f64>,
    pub kf: Vector3<f64>,
    pub ge: f64,
    pub gde: f64,
    pub use_equivalent: bool,
    pub resolution: usize,
}

/// Fuzzy term: tau = [use_equivalent] tau_eq - Ka sgn(S) + Kf F(Ge e, Gde de), per axis.
pub fn fuzzy(s: &Sliding, g: &FuzzyGains, engine: &Mamdani) -> Vector3<f64> {
    let f = Vector3::from_fn(|i, _| engine.infer(g.ge * s.e[i], g.gde * s.de[i], g.resolution));
    let eq = if g.use_equivalent {
        s.tau_eq
    } else {
        Vector3::zeros()
    };
    eq - g.ka.component_mul(&s.s.map(sgn)) + g.kf.component_mul(&f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::pd_like;

    fn sliding(e: f64, de: f64, s: f64) -> Sliding {
        Sliding {
            e: Vector3::repeat(e),
            de: Vector3::repeat(de),
            s: Vector3::repeat(s),
            tau_eq: Vector3::zeros(),
        }
    }

    #[test]
    fn sgn_of_zero_is_zero_and_sat_clamps() {
        assert_eq!(
            (sgn(0.0), sgn(-0.0), sgn(2.0), sgn(-1e-300)),
            (0.0, 0.0, 1.0, -1.0)
        );
        assert_eq!((sat(0.3), sat(4.0), sat(-4.0)), (0.3, 1.0, -1.0));
    }

    #[test]
    fn a_positive_error_gives_a_restoring_torque_in_every_law() {
        let s = sliding(0.05, 0.0, 0.25);
        let one = Vector3::repeat(1.0);
        assert!(smc(&s, &one).iter().all(|&t| t < 0.0));
        assert!(saturation(&s, &one, &Vector3::repeat(0.5))
            .iter()
            .all(|&t| t < 0.0));
        assert!(
            pd_parallel(&s, &Vector3::repeat(0.1), &Vector3::repeat(0.2))
                .iter()
                .all(|&t| t < 0.0)
        );
        let g = FuzzyGains {
            ka: Vector3::repeat(0.1),
            kf: Vector3::repeat(0.75),
            ge: 1.0,
            gde: 1.0,
            use_equivalent: false,
            resolution: 101,
        };
        assert!(fuzzy(&s, &g, &pd_like()).iter().all(|&t| t < 0.0));
    }

    #[test]
    fn saturation_is_linear_inside_the_boundary_layer() {
        let k = Vector3::repeat(2.0);
        let phi = Vector3::repeat(0.5);
        assert!(
            (saturation(&sliding(0.0, 0.0, 0.1), &k, &phi) - Vector3::repeat(-0.4)).norm() < 1e-15
        );
        assert_eq!(
            saturation(&sliding(0.0, 0.0, 3.0), &k, &phi),
            Vector3::repeat(-2.0)
        );
        assert_eq!(smc(&sliding(0.0, 0.0, 0.0), &k), Vector3::zeros());
    }

    #[test]
    fn torque_limit() {
        let t = Vector3::new(3.0, -3.0, 0.5);
        assert_eq!(
            limit(t, &Vector3::new(1.0, 1.0, 0.0)),
            Vector3::new(1.0, -1.0, 0.5)
        );
    }
}
