//! A small, general Mamdani inference engine for two inputs and one output: triangular
//! membership functions, a complete rule table, AND = min, implication = min (clipping),
//! aggregation = max, centroid defuzzification on an evenly spaced grid.
//!
//! Evaluation allocates nothing and fires only the rules whose antecedents are both
//! non-zero (with the PD-like controller of docs/spec.md section 4: at most 2 x 2 = 4 of 21).

mod centroid;

use crate::math::{clamp, Portable};
use arrayvec::ArrayVec;
use centroid::Partition;

/// Most sets per variable the engine handles (stack arrays size).
pub const MAX_SETS: usize = 16;

/// The first N items, in place (no heap, and no panic where there are more).
fn bounded<T, const N: usize>(items: impl IntoIterator<Item = T>) -> ArrayVec<T, N> {
    let mut v = ArrayVec::new();
    for x in items {
        if v.try_push(x).is_err() {
            break;
        }
    }
    v
}

/// Longest stretch of the output grid aggregated in a stack buffer (the default resolution
/// needs at most 101); longer stretches are scanned point by point instead.
const SCAN: usize = 128;

/// Triangle with feet `a`, `c` and peak `b` (a < b < c).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Triangle {
    pub const fn new(a: f64, b: f64, c: f64) -> Triangle {
        Triangle { a, b, c }
    }
    /// Symmetric triangle of half-width `w` around `b`.
    pub const fn centred(b: f64, w: f64) -> Triangle {
        Triangle {
            a: b - w,
            b,
            c: b + w,
        }
    }
    pub fn membership(&self, x: f64) -> f64 {
        if x <= self.a || x >= self.c {
            0.0
        } else if x <= self.b {
            (x - self.a) / (self.b - self.a)
        } else {
            (self.c - x) / (self.c - self.b)
        }
    }
}

/// An output set clipped at `level`, with its slopes inverted for the centroid scan.
#[derive(Clone, Copy, Default)]
struct Clipped {
    a: f64,
    c: f64,
    up: f64,
    down: f64,
    level: f64,
}

impl Clipped {
    fn new(t: &Triangle, level: f64) -> Clipped {
        Clipped {
            a: t.a,
            c: t.c,
            up: 1.0 / (t.b - t.a),
            down: 1.0 / (t.c - t.b),
            level,
        }
    }
    /// min(level, triangle(x)), without branches: the rising and falling lines, the
    /// lower of the two, floored at 0 (outside the support one of them is negative).
    #[inline]
    fn at(&self, x: f64) -> f64 {
        ((x - self.a) * self.up)
            .min((self.c - x) * self.down)
            .max(0.0)
            .min(self.level)
    }
}

/// (sum u mu(u), sum mu(u)) over grid points first..=last. The two halves are summed
/// separately, each from its end inwards: on a symmetric grid a symmetric aggregate then
/// gives exactly opposite sums (F(0, 0) = 0 exactly, F odd to the last bit), and the two
/// independent sums also run faster.
#[inline]
fn centroid_sums(
    first: usize,
    last: usize,
    u: impl Fn(usize) -> f64,
    mu: impl Fn(usize) -> f64,
) -> (f64, f64) {
    let (mut num_lo, mut num_hi, mut den_lo, mut den_hi) = (0.0, 0.0, 0.0, 0.0);
    let (mut a, mut b) = (first, last);
    while a < b {
        let (ma, mb) = (mu(a), mu(b));
        num_lo += u(a) * ma;
        num_hi += u(b) * mb;
        den_lo += ma;
        den_hi += mb;
        a += 1;
        b -= 1;
    }
    let (mut num, mut den) = (num_lo + num_hi, den_lo + den_hi);
    if a == b {
        num += u(a) * mu(a);
        den += mu(a);
    }
    (num, den)
}

/// The sets of one variable: at most MAX_SETS, kept in place (no heap).
pub type Sets = ArrayVec<Triangle, MAX_SETS>;

/// A linguistic variable: a universe of discourse and its fuzzy sets.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub min: f64,
    pub max: f64,
    pub sets: Sets,
}

impl Variable {
    /// The variable with the sets `sets`; None if there are more than MAX_SETS.
    pub fn new(min: f64, max: f64, sets: &[Triangle]) -> Option<Variable> {
        let sets = Sets::try_from(sets).ok()?;
        Some(Variable { min, max, sets })
    }
}

/// The rule base as a table: `rules[j][i]` is the output set of the rule
/// "if x1 is set i and x2 is set j". Every combination has a rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Mamdani {
    x1: Variable,
    x2: Variable,
    output: Variable,
    /// How many rules each row of the table has (None: a row, or the table, longer than
    /// MAX_SETS, or a set index above 255: `validate` refuses the engine).
    row_lengths: Option<ArrayVec<u8, MAX_SETS>>,
    /// Output grid points for one resolution, made ahead so that evaluations need not
    /// compute them.
    grid: Grid,
    /// The output sets as a partition, whose centroid has a closed form (None: they are
    /// not one, and the aggregate is scanned point by point).
    partition: Option<Partition>,
    /// The inputs ready for evaluation, and the rule table flat (row j: x2 is set j).
    in1: Input,
    in2: Input,
    table: [u8; MAX_SETS * MAX_SETS],
}

/// Most output grid points kept precomputed (the default resolution needs 101); finer
/// grids compute their points as they go, with the same arithmetic.
const GRID: usize = SCAN;

/// The output grid of `points` points over [min, max], precomputed.
#[derive(Clone, Debug, Default, PartialEq)]
struct Grid {
    min: f64,
    max: f64,
    values: ArrayVec<f64, GRID>,
}

/// Grid point p of n over [umin, umax], as ((m - p) umin + p umax) / m with m = n - 1:
/// a symmetric universe gives an exactly symmetric grid.
#[inline]
fn grid_point(umin: f64, umax: f64, m: f64, inv_m: f64, p: usize) -> f64 {
    // (u32 -> f64 converts in one instruction, usize -> f64 does not.)
    let p = f64::from(p as u32);
    (umin * (m - p) + umax * p) * inv_m
}

/// A triangle with its slopes inverted, for fuzzification by products.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Ramp {
    a: f64,
    b: f64,
    c: f64,
    up: f64,
    down: f64,
}

impl Ramp {
    fn new(t: &Triangle) -> Ramp {
        Ramp {
            a: t.a,
            b: t.b,
            c: t.c,
            up: 1.0 / (t.b - t.a),
            down: 1.0 / (t.c - t.b),
        }
    }
    /// The lower of the rising and the falling line, floored at 0: no branches (the
    /// inputs change every call, and mispredicted branches cost more than the lines).
    #[inline]
    fn membership(&self, x: f64) -> f64 {
        let (rise, fall) = ((x - self.a) * self.up, (self.c - x) * self.down);
        let mu = if rise < fall { rise } else { fall };
        if mu > 0.0 {
            mu
        } else {
            0.0
        }
    }
}

/// An input variable ready for evaluation: its universe and its sets as ramps.
#[derive(Clone, Debug, PartialEq)]
struct Input {
    min: f64,
    max: f64,
    ramps: ArrayVec<Ramp, MAX_SETS>,
}

impl Input {
    fn new(v: &Variable) -> Input {
        Input {
            min: v.min,
            max: v.max,
            ramps: bounded(v.sets.iter().map(Ramp::new)),
        }
    }
    /// The non-zero memberships of `x` (clipped to the universe): the sets' indices in
    /// `set`, the degrees in `mu`, and how many. (Two arrays, not one of pairs: a pair
    /// takes 16 bytes, and the arrays are zeroed on every evaluation.)
    #[inline]
    fn fuzzify(&self, x: f64, set: &mut [u8; MAX_SETS], mu: &mut [f64; MAX_SETS]) -> usize {
        let x = clamp(x, self.min, self.max);
        let mut n = 0;
        for (i, r) in self.ramps.iter().enumerate() {
            let m = r.membership(x);
            if m > 0.0 {
                set[n % MAX_SETS] = i as u8;
                mu[n % MAX_SETS] = m;
                n += 1;
            }
        }
        n.min(MAX_SETS)
    }
}

impl Mamdani {
    /// The engine, with its output grid precomputed for `resolution` points (evaluations
    /// at other resolutions compute theirs as they go). `rules[j][i]` is the output set of
    /// the rule "if x1 is set i and x2 is set j"; `validate` checks the shape.
    pub fn new(
        x1: Variable,
        x2: Variable,
        output: Variable,
        rules: &[&[usize]],
        resolution: usize,
    ) -> Mamdani {
        let partition = Partition::of(&output, resolution);
        let mut table = [0u8; MAX_SETS * MAX_SETS];
        let mut lengths = ArrayVec::new();
        let mut at = 0;
        for row in rules {
            // Set indices fit in a byte (MAX_SETS); `validate` reports larger tables.
            let fits = lengths.try_push(row.len().min(255) as u8).is_ok()
                && row.len() <= MAX_SETS
                && row.iter().all(|&k| k < 256);
            if !fits {
                lengths.clear();
                break;
            }
            for (slot, &k) in table.iter_mut().skip(at).zip(row.iter()) {
                *slot = k as u8;
            }
            at += row.len();
        }
        let row_lengths = (lengths.len() == rules.len()).then_some(lengths);
        Mamdani {
            in1: Input::new(&x1),
            in2: Input::new(&x2),
            table,
            x1,
            x2,
            output,
            row_lengths,
            grid: Grid::default(),
            partition,
        }
        .with_grid(resolution)
    }

    fn with_grid(mut self, resolution: usize) -> Mamdani {
        let n = resolution.max(2);
        let m = (n - 1) as f64;
        let (umin, umax) = (self.output.min, self.output.max);
        let mut values = ArrayVec::new();
        if n <= GRID {
            for p in 0..n {
                // (n <= GRID: every point fits)
                let _ = values.try_push(grid_point(umin, umax, m, 1.0 / m, p));
            }
        }
        self.grid = Grid {
            min: umin,
            max: umax,
            values,
        };
        self
    }

    /// How many rules the table has.
    pub fn rule_count(&self) -> usize {
        let rows = self.row_lengths.as_ref();
        rows.map_or(0, |r| r.iter().map(|&n| n as usize).sum())
    }

    /// Checks the shape: set counts within MAX_SETS, a complete table of valid outputs.
    pub fn validate(&self) -> Result<(), &'static str> {
        for v in [&self.x1, &self.x2, &self.output] {
            if v.sets.is_empty() || v.min >= v.max || v.min.is_nan() || v.max.is_nan() {
                return Err("each variable needs 1..=16 sets and min < max");
            }
            if v.sets.iter().any(|t| !(t.a < t.b && t.b < t.c)) {
                return Err("every triangle needs a < b < c");
            }
        }
        let (width, outputs) = (self.x1.sets.len(), self.output.sets.len());
        let complete = self.row_lengths.as_ref().is_some_and(|rows| {
            rows.len() == self.x2.sets.len() && rows.iter().all(|&n| n as usize == width)
        }) && self.table[..]
            .iter()
            .take(self.rule_count())
            .all(|&k| (k as usize) < outputs);
        if complete {
            Ok(())
        } else {
            Err("the rule table must have one valid output set per input pair")
        }
    }

    /// Crisp output for inputs (x1, x2), clipped to their universes, with the centroid over
    /// `resolution` (>= 2) evenly spaced points of the output universe. 0 if no rule fires.
    pub fn infer(&self, x1: f64, x2: f64, resolution: usize) -> f64 {
        let ((mut s1, mut m1), (mut s2, mut m2)) = (
            ([0; MAX_SETS], [0.0; MAX_SETS]),
            ([0; MAX_SETS], [0.0; MAX_SETS]),
        );
        let n1 = self.in1.fuzzify(x1, &mut s1, &mut m1);
        let n2 = self.in2.fuzzify(x2, &mut s2, &mut m2);
        let width = self.in1.ramps.len();
        // Clip level of each output set: max over the fired rules of min(antecedents).
        let mut level = [0.0f64; MAX_SETS];
        for (&j, &mu2) in s2.iter().zip(&m2).take(n2) {
            for (&i, &mu1) in s1.iter().zip(&m1).take(n1) {
                let rule = self.table.get(j as usize * width + i as usize);
                let k = rule.copied().unwrap_or(0) as usize % MAX_SETS;
                let fire = if mu1 < mu2 { mu1 } else { mu2 };
                level[k] = if fire > level[k] { fire } else { level[k] };
            }
        }
        let fired = n1 > 0 && n2 > 0;
        if !fired {
            return 0.0;
        }
        if let Some(p) = &self.partition {
            let sets = level.get(..self.output.sets.len()).unwrap_or(&level);
            return p.centroid(sets, resolution);
        }
        self.scanned_centroid(&level, resolution)
    }

    /// The centroid of the aggregate of the output sets clipped at `level`, point by
    /// point over the grid (any output sets). Out of line: its buffers would otherwise
    /// enlarge every evaluation's stack frame.
    #[inline(never)]
    fn scanned_centroid(&self, level: &[f64; MAX_SETS], resolution: usize) -> f64 {
        // Only the clipped sets matter (at most one per fired rule), and the aggregate is
        // zero outside their supports: scan only there. Slopes are inverted once here, so
        // the scan multiplies instead of divides.
        let mut active = [Clipped::default(); MAX_SETS];
        let mut n_active = 0;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (s, &lk) in self.output.sets.iter().zip(level) {
            if let Some(slot) = active.get_mut(n_active).filter(|_| lk > 0.0) {
                *slot = Clipped::new(s, lk);
                n_active += 1;
                lo = lo.min(s.a);
                hi = hi.max(s.c);
            }
        }
        let active = active.get(..n_active).unwrap_or(&[]);
        let (umin, umax) = (self.output.min, self.output.max);
        let n = resolution.max(2);
        let m = (n - 1) as f64;
        let inv_m = 1.0 / m;
        let du = (umax - umin) * inv_m;
        let first = (((lo - umin) / du).floor_p().max(0.0)) as usize;
        let last = ((((hi - umin) / du).ceil_p()) as usize).min(n - 1);
        let cached = self.grid.values.len() == n && self.grid.min == umin && self.grid.max == umax;
        let grid = |p: usize| {
            if cached {
                self.grid.values.get(p).copied().unwrap_or(0.0)
            } else {
                grid_point(umin, umax, m, inv_m, p)
            }
        };
        let span = last + 1 - first;
        let (num, den) = if span <= SCAN {
            // Aggregate set by set over each set's own stretch of the grid (a point lies in
            // the support of at most two neighbouring sets), then sum.
            let mut us = [0.0f64; SCAN];
            for (p, u) in (first..=last).zip(us.iter_mut()) {
                *u = grid(p);
            }
            let mut agg = [0.0f64; SCAN];
            for s in active {
                let from = (((s.a - umin) / du).ceil_p().max(first as f64)) as usize;
                let to = ((((s.c - umin) / du).floor_p()) as usize).min(last);
                let stretch = agg.iter_mut().zip(&us).skip(from.wrapping_sub(first));
                for (x, &u) in stretch.take((to + 1).saturating_sub(from)) {
                    *x = x.max(s.at(u));
                }
            }
            let at =
                |v: &[f64; SCAN], p: usize| v.get(p.wrapping_sub(first)).copied().unwrap_or(0.0);
            centroid_sums(first, last, |p| at(&us, p), |p| at(&agg, p))
        } else {
            centroid_sums(first, last, grid, |p| {
                active.iter().fold(0.0f64, |mu, s| mu.max(s.at(grid(p))))
            })
        };
        if den > 0.0 {
            num / den
        } else {
            0.0
        }
    }
}

/// Over what the centroid of the PD-like controller's output runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputSupport {
    /// The output universe [-1.5, 1.5], which cuts the NB and PB triangles in half
    /// (docs/spec.md section 4; the reading the paper's Table 2 agrees with inside).
    Universe,
    /// The sets' whole supports, [-2, 2]: NB and PB are full triangles (the reading of
    /// the paper's worked example, whose centre of gravity is a full PB's, 1.5).
    FullSets,
}

/// The PD-like fuzzy controller of docs/spec.md section 4: e in [-0.1, 0.1] (7 sets), de in
/// [-1, 1] (3 sets), output in [-1.5, 1.5] (7 sets), 21 rules.
pub fn pd_like() -> Mamdani {
    pd_like_with(OutputSupport::Universe)
}

/// `pd_like` with the centroid over `support` (the paper's two readings, docs/spec.md
/// section 4 and tests/fuzzy_paper.rs).
pub fn pd_like_with(support: OutputSupport) -> Mamdani {
    // Centres -0.1 + k/30, written (k - 3)/30 so that they are exactly symmetric about 0.
    let e_sets = bounded((0..7).map(|k| Triangle::centred((k as f64 - 3.0) / 30.0, 1.0 / 30.0)));
    let de_sets = bounded([
        Triangle::new(-2.0, -1.0, -0.2),
        Triangle::new(-0.8, 0.0, 0.8),
        Triangle::new(0.2, 1.0, 2.0),
    ]);
    let out_sets = bounded((0..7).map(|k| Triangle::centred(-1.5 + 0.5 * k as f64, 0.5)));
    // Sets in ascending order: e NB..PB = 0..6, de N Z P = 0..2, output NB..PB = 0..6.
    // The spec's table (docs/spec.md section 4) lists e from PB down to NB; here each row runs from e = NB up to PB.
    const NB: usize = 0;
    const NM: usize = 1;
    const NS: usize = 2;
    const Z: usize = 3;
    const PS: usize = 4;
    const PM: usize = 5;
    const PB: usize = 6;
    let rules: [&[usize]; 3] = [
        &[PB, PB, PB, PB, PM, PS, Z], // de = N
        &[PB, PM, PS, Z, NS, NM, NB], // de = Z
        &[Z, NS, NM, NB, NB, NB, NB], // de = P
    ];
    Mamdani::new(
        Variable {
            min: -0.1,
            max: 0.1,
            sets: e_sets,
        },
        Variable {
            min: -1.0,
            max: 1.0,
            sets: de_sets,
        },
        Variable {
            min: if support == OutputSupport::Universe {
                -1.5
            } else {
                -2.0
            },
            max: if support == OutputSupport::Universe {
                1.5
            } else {
                2.0
            },
            sets: out_sets,
        },
        &rules,
        101,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pd_like_engine_is_well_formed() {
        assert_eq!(pd_like().validate(), Ok(()));
        assert_eq!(pd_like().rule_count(), 21);
    }

    #[test]
    fn spec_membership_check() {
        let f = pd_like();
        let (e, de) = (-0.06664, -0.6);
        assert!((f.x1.sets[1].membership(e) - 1.0).abs() < 1e-3); // NM ~ 1
        assert_eq!(f.x1.sets[0].membership(e), 0.0); // NB = 0
        assert!((f.x2.sets[0].membership(de) - 0.5).abs() < 1e-12); // N = 0.5
    }

    #[test]
    fn odd_symmetry_and_zero_at_origin() {
        let f = pd_like();
        assert_eq!(f.infer(0.0, 0.0, 101), 0.0);
        for i in -12..=12 {
            for j in -12..=12 {
                let (e, de) = (i as f64 * 0.011, j as f64 * 0.1);
                let (a, b) = (f.infer(e, de, 101), f.infer(-e, -de, 101));
                // Exactly, to the last bit.
                assert_eq!(b, -a, "F({e}, {de}) = {a}, F(-e, -de) = {b}");
            }
        }
    }

    #[test]
    fn negative_feedback_and_saturation_of_the_universes() {
        let f = pd_like();
        // A large positive error at rest: the strongest negative output the centroid gives.
        let big = f.infer(0.1, 0.0, 101);
        assert!(big < -1.0, "{big}");
        // Inputs beyond the universes are clipped to them.
        assert_eq!(f.infer(5.0, 0.0, 101), big);
        assert_eq!(f.infer(0.3, 7.0, 101), f.infer(0.1, 1.0, 101));
        assert!(f.infer(-0.05, 0.0, 101) > 0.0);
    }

    #[test]
    fn at_most_four_rules_fire() {
        let f = pd_like();
        let (mut set, mut mu) = ([0; MAX_SETS], [0.0; MAX_SETS]);
        for k in -100..=100 {
            assert!(f.in1.fuzzify(k as f64 * 0.001, &mut set, &mut mu) <= 2);
            assert!(f.in2.fuzzify(k as f64 * 0.01, &mut set, &mut mu) <= 2);
        }
    }

    #[test]
    fn the_closed_form_centroid_equals_the_scan() {
        let f = pd_like();
        assert!(
            f.partition.is_some(),
            "the PD-like output sets are a partition"
        );
        let mut scan = f.clone();
        scan.partition = None;
        let mut worst = 0.0f64;
        for resolution in [2, 3, 4, 57, 100, 101, 1001] {
            for i in -60..=60 {
                for j in -30..=30 {
                    let (e, de) = (i as f64 * 0.00191, j as f64 * 0.0373);
                    let (a, b) = (f.infer(e, de, resolution), scan.infer(e, de, resolution));
                    worst = worst.max((a - b).abs());
                    assert!(
                        (a - b).abs() < 1e-13,
                        "F({e}, {de}) at {resolution}: {a} vs {b}"
                    );
                    assert_eq!(f.infer(-e, -de, resolution), -a, "odd at {resolution}");
                }
            }
        }
        assert!(
            worst > 0.0,
            "the two methods differ in rounding, as they should"
        );
    }

    #[test]
    fn output_sets_that_are_no_partition_are_scanned() {
        let f = pd_like();
        let mut out = f.output.clone();
        out.sets[3] = Triangle::new(-0.4, 0.1, 0.5);
        assert!(Partition::of(&out, 101).is_none());
        out.sets[3] = Triangle::centred(0.0, 0.5);
        assert!(Partition::of(&out, 101).is_some());
        out.min = -1.6;
        assert!(
            Partition::of(&out, 101).is_none(),
            "the peaks must span the universe"
        );
    }

    #[test]
    fn no_rule_fired_gives_zero() {
        // An engine whose input sets do not cover the whole universe.
        let f = pd_like();
        let x1 = Variable {
            sets: [Triangle::new(0.05, 0.07, 0.09); 7].into_iter().collect(),
            ..f.x1.clone()
        };
        let rules: [&[usize]; 3] = [&[3; 7], &[3; 7], &[3; 7]];
        let f = Mamdani::new(x1, f.x2, f.output, &rules, 101);
        assert_eq!(f.infer(-0.05, 0.0, 101), 0.0);
    }

    #[test]
    fn centroid_converges_with_resolution() {
        let f = pd_like();
        let a = f.infer(0.03, -0.3, 10001);
        let b = f.infer(0.03, -0.3, 100001);
        assert!((a - b).abs() < 1e-4);
        assert!((f.infer(0.03, -0.3, 101) - b).abs() < 0.02);
    }
}
