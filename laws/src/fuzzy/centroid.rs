//! The discrete centroid in closed form for the common case of output sets that form a
//! symmetric triangular partition (each set's feet are its neighbours' peaks, the first
//! and last peaks are the universe's ends, the sets mirror about 0): between two peaks
//! the aggregate is at most four linear pieces, and over the grid points of a piece the
//! sums of mu and p mu are sums of integers 1, p, p^2 (exact) times two coefficients.
//!
//! Exact odd symmetry by construction: the half of the grid below 0 and the mirror image
//! of the half above it go through the same arithmetic (the right half as the left half
//! of the mirrored aggregate), so mirrored inputs swap the two results exactly.

use super::{bounded, Triangle, Variable, MAX_SETS};
use arrayvec::ArrayVec;

/// An output variable whose sets form a symmetric triangular partition.
#[derive(Clone, Debug, PartialEq)]
pub struct Partition {
    /// Peaks b_k, ascending; the universe is [b_0, b_last] with b_0 = -b_last.
    peaks: ArrayVec<f64, MAX_SETS>,
    /// The sets u = 0 is a member of (the centre point of grids with an odd count), with
    /// the degrees.
    at_centre: ArrayVec<(usize, f64), MAX_SETS>,
    /// The peaks' grid positions for the resolution the engine was made for.
    layout: Layout,
}

/// Relative tolerance of the shape test (the closed form assumes it exactly).
const SHAPE: f64 = 1e-12;

/// The peaks' positions on a grid of `points` points (index units), and the reciprocal
/// widths of the intervals between them.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Layout {
    points: usize,
    at: [f64; MAX_SETS],
    inv_width: [f64; MAX_SETS],
    /// The prefix sums at each peak (below the half of the grid).
    prefix: [Prefix; MAX_SETS],
}

impl Layout {
    fn new(peaks: &[f64], points: usize) -> Layout {
        let umin = peaks.first().copied().unwrap_or(0.0);
        let umax = peaks.last().copied().unwrap_or(0.0);
        let scale = (points - 1) as f64 / (umax - umin);
        let mut l = Layout {
            points,
            at: [0.0; MAX_SETS],
            inv_width: [0.0; MAX_SETS],
            prefix: [Prefix::at(0.0); MAX_SETS],
        };
        let half = 0.5 * (points - 1) as f64;
        for ((at, prefix), b) in l.at.iter_mut().zip(&mut l.prefix).zip(peaks) {
            *at = (b - umin) * scale;
            *prefix = Prefix::at(min(*at, half));
        }
        let widths = l.inv_width.iter_mut().zip(l.at.windows(2));
        for (w, pair) in widths.take(peaks.len().saturating_sub(1)) {
            if let [a, b] = *pair {
                *w = 1.0 / (b - a);
            }
        }
        l
    }
}

impl Partition {
    /// The partition the output sets of `v` form, if they do, laid out for a grid of
    /// `points` points.
    pub fn of(v: &Variable, points: usize) -> Option<Partition> {
        let s = &v.sets;
        let close = |x: f64, y: f64| (x - y).abs() <= SHAPE * (v.max - v.min);
        let n = s.len();
        let chained = s.windows(2).all(|w| match w {
            [t, u] => close(t.c, u.b) && close(u.a, t.b),
            _ => false,
        });
        let spans = match (s.first(), s.last()) {
            (Some(first), Some(last)) => n >= 2 && close(first.b, v.min) && close(last.b, v.max),
            _ => false,
        };
        let mirrored = close(v.min, -v.max)
            && s.iter()
                .zip(s.iter().rev())
                .all(|(t, u)| mirror(t, u, close));
        let peaks: ArrayVec<f64, MAX_SETS> = bounded(s.iter().map(|t| t.b));
        (chained && spans && mirrored).then(|| Partition {
            layout: Layout::new(&peaks, points.max(2)),
            peaks,
            at_centre: bounded(
                (s.iter().map(|t| t.membership(0.0)).enumerate()).filter(|&(_, mu)| mu > 0.0),
            ),
        })
    }

    /// sum(u mu(u)) / sum(mu(u)) over the `n`-point grid of the universe, for the
    /// aggregate of the sets clipped at `level` (max of the clipped sets); 0 if it is 0.
    pub fn centroid(&self, level: &[f64], n: usize) -> f64 {
        let points = n.max(2);
        let other;
        let layout = if points == self.layout.points {
            &self.layout
        } else {
            other = Layout::new(&self.peaks, points);
            &other
        };
        let last = self.peaks.len().saturating_sub(1);
        let umin = self.peaks.first().copied().unwrap_or(0.0);
        let du = (self.peaks.last().copied().unwrap_or(0.0) - umin) / (points - 1) as f64;
        let half = 0.5 * (points - 1) as f64;
        let level_at = |k: usize| level.get(k).copied().unwrap_or(0.0);
        let (dl, ml) = half_sums(layout, last, level_at, half);
        let (dr, mr) = half_sums(layout, last, |k| level_at(last.wrapping_sub(k)), half);
        // The centre point u = 0 (odd point counts) weighs in the denominator only.
        let centre = if points % 2 == 1 {
            let at = |&(k, mu): &(usize, f64)| min(mu, level_at(k));
            self.at_centre.iter().map(at).fold(0.0, max)
        } else {
            0.0
        };
        // sum u mu = umin sum mu + du sum p mu, the right half in mirrored coordinates.
        let (nl, nr) = (umin * dl + du * ml, umin * dr + du * mr);
        let den = (dl + dr) + centre;
        if den > 0.0 {
            (nl - nr) / den
        } else {
            0.0
        }
    }
}

/// (sum mu, sum p mu) over the grid points p < `half` of the aggregate with the levels
/// `level(k)` (k = 0..=last).
#[inline]
fn half_sums(l: &Layout, last: usize, level: impl Fn(usize) -> f64, half: f64) -> (f64, f64) {
    let mut sums = Sums::default();
    // (last < MAX_SETS: the bound only shows it to the compiler, which then drops the
    // index checks.)
    for k in 0..last.min(MAX_SETS - 1) {
        if l.at[k] >= half {
            break;
        }
        let (lk, lk1) = (level(k), level(k + 1));
        if lk != 0.0 || lk1 != 0.0 {
            let edges = Edges {
                p0: l.at[k],
                p1: l.at[k + 1],
                inv_w: l.inv_width[k],
                ends: (&l.prefix[k], &l.prefix[k + 1]),
            };
            edges.sums(lk, lk1, half, &mut sums);
        }
    }
    (sums.mu, sums.p_mu)
}

fn mirror(t: &Triangle, u: &Triangle, close: impl Fn(f64, f64) -> bool) -> bool {
    close(t.a, -u.c) && close(t.b, -u.b) && close(t.c, -u.a)
}

#[derive(Default)]
struct Sums {
    mu: f64,
    p_mu: f64,
}

/// The stretch between two neighbouring peaks at grid positions p0 < p1: the falling
/// edge F = (p1 - p) / w of set k and the rising edge R = (p - p0) / w of set k + 1.
struct Edges<'a> {
    p0: f64,
    p1: f64,
    inv_w: f64,
    /// The prefix sums at p0 and p1 (below `end`), made with the layout.
    ends: (&'a Prefix, &'a Prefix),
}

impl Edges<'_> {
    /// Adds the sums over the grid points in [p0, p1) below `end` of the aggregate of F
    /// clipped at lk and R clipped at lk1: four linear pieces (some may be empty) between
    /// five ascending boundaries, each piece's sums the difference of the prefix sums at
    /// its ends. No branches: the levels change with every input.
    #[inline(always)]
    fn sums(&self, lk: f64, lk1: f64, end: f64, sums: &mut Sums) {
        let (p0, p1) = (self.p0, self.p1);
        let w = p1 - p0;
        let iw = self.inv_w;
        // One set alone (the other's level 0: so at both ends of the fired sets), the same
        // pieces as below without the empty ones, one boundary to find instead of three.
        if lk1 == 0.0 {
            // Set k: its plateau until F = lk, then F down to p1.
            let mid = Prefix::at(min(p1 - lk * w, end));
            add(self.ends.0, &mid, lk, 0.0, sums);
            add(&mid, self.ends.1, p1 * iw, -iw, sums);
            return;
        }
        if lk == 0.0 {
            // Set k + 1: R up from p0 until R = lk1, then its plateau.
            let mid = Prefix::at(min(p0 + lk1 * w, end));
            add(self.ends.0, &mid, -p0 * iw, iw, sums);
            add(&mid, self.ends.1, lk1, 0.0, sums);
            return;
        }
        // Where the envelope passes from set k to set k + 1: F = R at the middle, or
        // where the lower level meets the other set's edge.
        let switch = if lk <= lk1 {
            p0 + min(lk, 0.5) * w
        } else {
            p1 - min(lk1, 0.5) * w
        };
        let plateau_k = min(p1 - lk * w, switch);
        let plateau_k1 = max(p0 + lk1 * w, switch);
        let inner = [plateau_k, switch, plateau_k1].map(|x| Prefix::at(min(x, end)));
        let at = [self.ends.0, &inner[0], &inner[1], &inner[2], self.ends.1];
        let lines = [(lk, 0.0), (p1 * iw, -iw), (-p0 * iw, iw), (lk1, 0.0)];
        for (j, (a, b)) in lines.into_iter().enumerate() {
            add(at[j], at[j + 1], a, b, sums);
        }
    }
}

/// Adds the sums of mu = a + b p over the integers p in [from, to) (prefix sums).
#[inline(always)]
fn add(from: &Prefix, to: &Prefix, a: f64, b: f64, sums: &mut Sums) {
    let (n, s1, s2) = (to.n - from.n, to.s1 - from.s1, to.s2 - from.s2);
    sums.mu += a * n + b * s1;
    sums.p_mu += a * s1 + b * s2;
}

/// Comparisons, not f64::min/max: no NaN reaches here, and those handle NaN at a cost.
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Count, sum and sum of squares of the integers 0 <= p < x (x >= 0): whole numbers below
/// 2^53 for the grids here (x < 2^17), so exact in f64 and their differences too.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Prefix {
    n: f64,
    s1: f64,
    s2: f64,
}

impl Prefix {
    #[inline]
    fn at(x: f64) -> Prefix {
        let n = ceil(x) as f64;
        Prefix {
            n,
            s1: n * (n - 1.0) * 0.5,
            s2: exact_sixth((n - 1.0) * n * (2.0 * n - 1.0)),
        }
    }
}

/// y / 6 for a multiple y of 6 below 2^53: the product with 1/6 is within an ulp, and
/// adding and subtracting 1.5 2^52 rounds it to the whole number it is.
#[inline(always)]
fn exact_sixth(y: f64) -> f64 {
    const ROUND: f64 = 6_755_399_441_055_744.0;
    (y * (1.0 / 6.0) + ROUND) - ROUND
}

/// Ceiling of x >= 0 (grid positions) without libm's ceil, which baseline x86-64 calls.
#[inline]
fn ceil(x: f64) -> i64 {
    let i = x as i64;
    i + ((i as f64) < x) as i64
}
