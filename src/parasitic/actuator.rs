//! One actuator axis: the delayed, limited command u goes through a slew-rate limiter (r
//! moves toward u at at most `rate` per second) and then one or two first-order lags of
//! time constant `mu`. Over an interval where u is constant every piece has a closed form,
//! so a step is integrated exactly, not by a time-stepping rule.
//!
//! Why the limiter comes before the lags: a chain of first-order lags has a nonnegative
//! impulse response of unit area, so the applied torque's magnitude stays within the
//! torque limit and its rate within the rate limit, and the dynamics stay linear.

use crate::math::Portable;

/// The parameters of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lag {
    /// 1 or 2 lags in series.
    pub order: u8,
    /// Time constant of each lag [s]; 0 = none (the output is r).
    pub mu: f64,
    /// Slew-rate limit of r [N.m/s]; 0 = unlimited (r = u).
    pub rate: f64,
}

/// The state of one axis: the limiter's output r and the lags' outputs x1 and y (for order
/// 1, x1 = y).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Axis {
    pub r: f64,
    pub x1: f64,
    pub y: f64,
}

impl Axis {
    /// All three at `value` (an actuator at rest holding `value`).
    pub fn at_rest(value: f64) -> Axis {
        Axis {
            r: value,
            x1: value,
            y: value,
        }
    }

    /// Advances the state over `t` seconds with the limiter's target `u` held.
    pub fn advance(&mut self, lag: &Lag, u: f64, t: f64) {
        if t <= 0.0 {
            return;
        }
        if lag.rate <= 0.0 {
            self.r = u;
            self.lags(lag, 0.0, t);
            return;
        }
        let gap = u - self.r;
        let ramp = gap.abs() / lag.rate; // time for r to reach u
        if ramp >= t {
            let slope = lag.rate * gap.signum();
            self.lags(lag, slope, t);
            self.r += slope * t;
            if (u - self.r) * gap <= 0.0 {
                self.r = u; // rounding carried r past u
            }
        } else {
            self.lags(lag, lag.rate * gap.signum(), ramp);
            self.r = u;
            self.lags(lag, 0.0, t - ramp);
        }
    }

    /// The lags over `t` seconds while r(s) = self.r + slope s (r itself not advanced).
    fn lags(&mut self, lag: &Lag, slope: f64, t: f64) {
        let r_end = self.r + slope * t;
        if lag.mu <= 0.0 {
            self.x1 = r_end;
            self.y = r_end;
            return;
        }
        let mu = lag.mu;
        let tau = t / mu;
        let decay = (-tau).exp_p();
        // Particular solutions for a ramp input: the lag trails it by slope * mu per stage.
        let a = self.x1 - (self.r - slope * mu);
        let x1 = r_end - slope * mu + a * decay;
        if lag.order <= 1 {
            self.x1 = x1;
            self.y = x1;
        } else {
            let b = self.y - (self.r - 2.0 * slope * mu);
            self.y = r_end - 2.0 * slope * mu + (b + a * tau) * decay;
            self.x1 = x1;
        }
    }

    /// The state's values, for the FMU state.
    pub fn values(&self) -> [f64; 3] {
        [self.r, self.x1, self.y]
    }
}

/// The torque limit: clamps to +-limit where limit > 0 (0 = unlimited).
pub fn clamp(x: f64, limit: f64) -> f64 {
    if limit > 0.0 {
        x.clamp(-limit, limit)
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lag(order: u8, mu: f64, rate: f64) -> Lag {
        Lag { order, mu, rate }
    }

    #[test]
    fn first_order_step_response_is_the_exponential() {
        let mut a = Axis::default();
        a.advance(&lag(1, 0.01, 0.0), 1.0, 0.01);
        assert!((a.y - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn second_order_step_response_is_the_critically_damped_one() {
        let mut a = Axis::default();
        a.advance(&lag(2, 0.01, 0.0), 1.0, 0.02);
        let tau = 2.0f64;
        assert!((a.y - (1.0 - (1.0 + tau) * (-tau).exp())).abs() < 1e-15);
    }

    #[test]
    fn splitting_an_interval_changes_nothing_but_rounding() {
        for l in [lag(1, 0.003, 50.0), lag(2, 0.002, 80.0), lag(2, 0.0, 30.0)] {
            let (mut one, mut many) = (Axis::at_rest(0.2), Axis::at_rest(0.2));
            one.advance(&l, -0.7, 0.05);
            for _ in 0..50 {
                many.advance(&l, -0.7, 0.001);
            }
            for (x, y) in one.values().iter().zip(many.values()) {
                assert!((x - y).abs() < 1e-12, "{l:?}: {:?} {:?}", one, many);
            }
        }
    }

    #[test]
    fn the_rate_limit_bounds_the_output_rate() {
        let l = lag(2, 0.001, 100.0);
        let mut a = Axis::default();
        let mut last = a.y;
        for k in 0..200 {
            let u = if (k / 20) % 2 == 0 { 1.0 } else { -1.0 };
            a.advance(&l, u, 1e-4);
            assert!((a.y - last).abs() <= 100.0 * 1e-4 * (1.0 + 1e-12));
            last = a.y;
        }
    }

    #[test]
    fn without_dynamics_the_output_is_the_command() {
        let mut a = Axis::default();
        a.advance(&lag(2, 0.0, 0.0), 0.37, 0.001);
        assert_eq!(a.values(), [0.37; 3]);
        assert_eq!(clamp(3.0, 2.0), 2.0);
        assert_eq!(clamp(-3.0, 0.0), -3.0);
    }
}
