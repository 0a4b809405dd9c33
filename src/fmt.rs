//! Numbers in log messages: Rust's `{}` writes a tiny or huge f64 in full positional
//! form (5e-324 as 330 digits); `Num` writes the same shortest round-trip digits, in
//! exponent form outside [1e-4, 1e16).

use std::fmt;

/// An f64 as a message shows it: `{}` of `Num(x)`.
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let a = x.abs();
        if x.is_finite() && x != 0.0 && !(1e-4..1e16).contains(&a) {
            write!(f, "{x:e}")
        } else {
            write!(f, "{x}")
        }
    }
}

/// A slice of f64 as `[a, b, ...]` in `Num`'s form.
pub struct Nums<'a>(pub &'a [f64]);

impl fmt::Display for Nums<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[")?;
        for (i, x) in self.0.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(f, "{}", Num(*x))?;
        }
        write!(f, "]")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiny_and_huge_numbers_are_short_and_round_trip() {
        for (x, want) in [
            (-5e-324, "-5e-324"),
            (1e300, "1e300"),
            (2.5e-7, "2.5e-7"),
            (0.001, "0.001"),
            (1.5, "1.5"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
            (123456789.0, "123456789"),
        ] {
            let s = Num(x).to_string();
            assert_eq!(s, want);
            if x.is_finite() {
                assert_eq!(s.parse::<f64>().unwrap(), x);
            }
        }
        assert_eq!(Nums(&[1e-9, 2.0]).to_string(), "[1e-9, 2]");
    }
}
