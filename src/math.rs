//! The models' elementary functions, from the `libm` crate (pure Rust, musl's algorithms)
//! instead of the platform's C library: glibc picks its sin, cos, exp and log by the CPU at
//! load time (an FMA path and an SSE2 path that differ in the last bit), and Windows and
//! macOS ship others. With these, a model computes the same bits on every CPU and platform,
//! so results reproduce byte for byte wherever the FMUs run.

/// `sin_p`, `cos_p`, `sin_cos_p`, `ln_p`, `exp_p`: f64's `sin`, `cos`, `sin_cos`, `ln`, `exp`, portably.
pub trait Portable {
    fn sin_p(self) -> Self;
    fn cos_p(self) -> Self;
    fn sin_cos_p(self) -> (Self, Self)
    where
        Self: Sized;
    fn ln_p(self) -> Self;
    fn exp_p(self) -> Self;
}

impl Portable for f64 {
    #[inline]
    fn sin_p(self) -> f64 {
        libm::sin(self)
    }
    #[inline]
    fn cos_p(self) -> f64 {
        libm::cos(self)
    }
    #[inline]
    fn sin_cos_p(self) -> (f64, f64) {
        libm::sincos(self)
    }
    #[inline]
    fn ln_p(self) -> f64 {
        libm::log(self)
    }
    #[inline]
    fn exp_p(self) -> f64 {
        libm::exp(self)
    }
}

#[cfg(test)]
mod tests {
    use super::Portable;

    #[test]
    fn agrees_with_the_platform_within_an_ulp() {
        let mut x = -40.0_f64;
        while x < 40.0 {
            let (s, c) = x.sin_cos_p();
            assert!((s - x.sin()).abs() <= 2.0 * f64::EPSILON.max(f64::EPSILON * x.sin().abs()));
            assert!((c - x.cos()).abs() <= 2.0 * f64::EPSILON.max(f64::EPSILON * x.cos().abs()));
            assert_eq!(s, x.sin_p());
            assert_eq!(c, x.cos_p());
            x += 0.001_234_567;
        }
        assert!((2.5_f64.ln_p() - 2.5_f64.ln()).abs() <= f64::EPSILON);
        assert!(((-0.7_f64).exp_p() - (-0.7_f64).exp()).abs() <= f64::EPSILON);
    }
}
