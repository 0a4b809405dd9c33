//! A pure delay of a piecewise-constant signal: the commands an importer held over its
//! communication steps, kept with the times they started, read back `delay` seconds late.

use std::collections::VecDeque;

/// Switch times closer than this (relative to the time's magnitude, at least 1 s) are the
/// same instant: the importer's step times carry rounding, a delay of 2 h must still fall
/// on a step boundary.
const SAME_INSTANT: f64 = 1e-9;

/// ... but never more than this fraction of the communication step: far from t = 0 (or
/// with tiny steps) the relative bound alone would merge distinct steps' commands.
const STEP_FRACTION: f64 = 1e-3;

/// A held command and the time it started.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Held {
    pub time: f64,
    pub value: [f64; 3],
}

/// The commands since the oldest one a delayed read can still reach. Before the first one
/// the command was `before`.
#[derive(Clone, Debug, PartialEq)]
pub struct DelayLine {
    pub delay: f64,
    pub before: [f64; 3],
    pub held: VecDeque<Held>,
    /// The last communication step pushed (infinite before the first): it bounds the
    /// tolerance of "the same instant".
    pub step: f64,
}

impl DelayLine {
    pub fn new(delay: f64) -> DelayLine {
        DelayLine {
            delay,
            before: [0.0; 3],
            held: VecDeque::new(),
            step: f64::INFINITY,
        }
    }

    fn tolerance(&self, t: f64) -> f64 {
        (SAME_INSTANT * t.abs().max(1.0)).min(STEP_FRACTION * self.step)
    }

    /// Records `value`, held from `time` on over a step of `h`, and forgets what no read at
    /// or after `time` can reach.
    pub fn push(&mut self, time: f64, h: f64, value: [f64; 3]) {
        self.step = h;
        let tol = self.tolerance(time);
        while self.held.back().is_some_and(|h| h.time >= time - tol) {
            self.held.pop_back(); // a step redone from an earlier time replaces it
        }
        self.held.push_back(Held { time, value });
        let reach = time - self.delay + tol;
        while self.held.len() > 1 && self.held[1].time <= reach {
            self.held.pop_front();
        }
    }

    /// The delayed command in force at `t` (the input itself counts once its time is
    /// reached: read at a switch instant, the new value).
    pub fn at(&self, t: f64) -> [f64; 3] {
        let s = t - self.delay + self.tolerance(t);
        match self.held.partition_point(|h| h.time <= s) {
            0 => self.before,
            i => self.held[i - 1].value,
        }
    }

    /// The instants in (from, to) where the delayed command switches, in order.
    pub fn switches(&self, from: f64, to: f64) -> impl Iterator<Item = f64> + '_ {
        let (lo, hi) = (from + self.tolerance(from), to - self.tolerance(to));
        let first = self.held.partition_point(|h| h.time + self.delay <= lo);
        self.held
            .range(first..)
            .map(move |h| h.time + self.delay)
            .take_while(move |&s| s < hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_lag_by_the_delay_and_start_from_before() {
        let mut d = DelayLine::new(0.0025);
        d.push(0.0, 0.001, [0.5; 3]);
        d.push(0.001, 0.001, [1.0; 3]);
        assert_eq!(d.at(0.0024)[0], 0.0);
        assert_eq!(d.at(0.0026)[0], 0.5);
        assert_eq!(d.at(0.0035)[0], 1.0);
        for k in 2..10 {
            d.push(k as f64 * 1e-3, 1e-3, [k as f64; 3]);
        }
        assert_eq!(d.at(0.009)[0], 6.0);
        assert_eq!(d.at(0.0115)[0], 9.0);
        let s: Vec<f64> = d.switches(0.009, 0.010).collect();
        assert_eq!(s.len(), 1);
        assert!((s[0] - 0.0095).abs() < 1e-15);
    }

    #[test]
    fn a_delay_of_whole_steps_falls_on_the_boundaries() {
        let mut d = DelayLine::new(0.002);
        let mut t = 0.0;
        for k in 0..100 {
            d.push(t, 0.001, [k as f64; 3]);
            t += 0.001; // accumulates rounding
        }
        assert_eq!(d.at(t)[0], 98.0);
        assert_eq!(d.switches(t - 0.001, t).count(), 0);
        assert!(d.held.len() <= 4);
    }
}
