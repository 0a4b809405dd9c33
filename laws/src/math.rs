//! The models' elementary functions, from the `libm` crate (pure Rust, musl's algorithms)
//! instead of the platform's C library: glibc picks its sin, cos, exp and log by the CPU at
//! load time (an FMA path and an SSE2 path that differ in the last bit), and Windows and
//! macOS ship others. With these, a model computes the same bits on every CPU and platform,
//! so results reproduce byte for byte wherever the FMUs run.

/// `sin_p`, `cos_p`, `sin_cos_p`, `ln_p`, `exp_p`: f64's `sin`, `cos`, `sin_cos`, `ln`, `exp`, portably.
/// `sqrt_p`, `floor_p`, `ceil_p`: exact (correctly rounded) on every platform, and here
/// because `core` has no `sqrt`, `floor` or `ceil` of its own.
pub trait Portable {
    fn sqrt_p(self) -> Self;
    fn floor_p(self) -> Self;
    fn ceil_p(self) -> Self;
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
    fn sqrt_p(self) -> f64 {
        libm::sqrt(self)
    }
    #[inline]
    fn floor_p(self) -> f64 {
        libm::floor(self)
    }
    #[inline]
    fn ceil_p(self) -> f64 {
        libm::ceil(self)
    }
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

/// `f64::clamp` without its assertion that lo <= hi (core's panics, with formatting code
/// the firmware would carry): the same result wherever that holds, and no panic where not.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    let mut x = x;
    if x < lo {
        x = lo;
    }
    if x > hi {
        x = hi;
    }
    x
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
        // Exact operations: the same bits as the platform's.
        for x in [
            0.0,
            2.0,
            0.3,
            1e-310,
            7.5e300,
            -2.5,
            3.999_999,
            f64::INFINITY,
        ] {
            assert_eq!(x.abs().sqrt_p().to_bits(), x.abs().sqrt().to_bits());
            assert_eq!(x.floor_p().to_bits(), x.floor().to_bits());
            assert_eq!(x.ceil_p().to_bits(), x.ceil().to_bits());
        }
        assert!(((-0.7_f64).exp_p() - (-0.7_f64).exp()).abs() <= f64::EPSILON);
    }
}
