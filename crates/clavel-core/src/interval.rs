//! Interval arithmetic with outward rounding, for the certified workspace ([`crate::certify`]).
//!
//! An [`Interval`] `[lo, hi]` stands for every real number between its ends. Each operation
//! returns an interval that contains the exact result of the operation applied to every pair of
//! numbers in its arguments: the float result of each end is computed in the default rounding
//! (round to nearest, at most half an ulp off for `+ - * /` and `sqrt`, which IEEE 754 rounds
//! correctly) and then moved outward by |x| 2^-52 plus the smallest normal number (one to two
//! ulps), which more than covers that error. The enclosure is therefore rigorous, at a cost of
//! about two ulps per operation.
//!
//! Only what the certifier needs is here: sums, differences, products, squares, quotients by an
//! interval without zero, and square roots of non-negative intervals. An operation whose result
//! is not defined everywhere on its arguments (a quotient by an interval containing zero, the root
//! of an interval reaching below zero) returns [`Interval::EMPTY_ERROR`], the interval
//! `[-inf, inf]`, which no test ever accepts; NaN never appears in a result.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must fail every test: `!(x > 0.0)` says so.

use core::ops::{Add, Mul, Sub};

/// A closed interval `[lo, hi]` of reals, `lo <= hi` (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// The lower end.
    pub lo: f64,
    /// The upper end.
    pub hi: f64,
}

/// 2^-52: |x| 2^-52 is at least one ulp of x (and less than two).
const ULP_RATIO: f64 = f64::EPSILON;

/// A float below the real number whose round-to-nearest value is `x` (at most half an ulp of x
/// away): x - (|x| 2^-52 + the smallest normal), itself rounded to nearest, is below x by more
/// than half an ulp. Branch-free (two flops), unlike `next_down`. Infinite x gives NaN, which
/// [`Interval::new`] turns into [`Interval::EMPTY_ERROR`].
#[inline(always)]
fn down(x: f64) -> f64 {
    x - (x.abs() * ULP_RATIO + f64::MIN_POSITIVE)
}

/// The mirror of [`down`].
#[inline(always)]
fn up(x: f64) -> f64 {
    x + (x.abs() * ULP_RATIO + f64::MIN_POSITIVE)
}

impl Interval {
    /// What an undefined operation gives: every real, so that no bound derived from it holds.
    pub const EMPTY_ERROR: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// `[lo, hi]` (the caller guarantees `lo <= hi`); NaN ends make it [`Self::EMPTY_ERROR`].
    #[inline(always)]
    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo.is_nan() || hi.is_nan() {
            Interval::EMPTY_ERROR
        } else {
            Interval { lo, hi }
        }
    }

    /// The single number `x` (exact: no widening).
    #[inline(always)]
    pub const fn point(x: f64) -> Interval {
        Interval { lo: x, hi: x }
    }

    /// The midpoint (a float inside the interval).
    #[inline(always)]
    pub fn mid(self) -> f64 {
        0.5 * self.lo + 0.5 * self.hi
    }

    /// Whether every number of the interval is > 0.
    #[inline(always)]
    pub fn positive(self) -> bool {
        self.lo > 0.0
    }

    /// The interval of `-x`.
    #[inline(always)]
    pub fn negated(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }

    /// The interval of `s * x` for the float `s`.
    #[inline(always)]
    pub fn scale(self, s: f64) -> Interval {
        self.mul(Interval::point(s))
    }

    /// The interval of `x^2` (non-negative; tighter than `x * x` when the interval holds 0).
    #[inline(always)]
    pub fn sqr(self) -> Interval {
        if self.lo >= 0.0 {
            Interval::new(down(self.lo * self.lo).max(0.0), up(self.hi * self.hi))
        } else if self.hi <= 0.0 {
            Interval::new(down(self.hi * self.hi).max(0.0), up(self.lo * self.lo))
        } else {
            let m = self.lo.abs().max(self.hi);
            Interval::new(0.0, up(m * m))
        }
    }

    /// The interval of `sqrt(x)`, or [`Self::EMPTY_ERROR`] when `x` reaches below zero.
    #[inline(always)]
    pub fn sqrt(self) -> Interval {
        if !(self.lo >= 0.0) {
            return Interval::EMPTY_ERROR;
        }
        Interval::new(
            down(crate::math::sqrt(self.lo)).max(0.0),
            up(crate::math::sqrt(self.hi)),
        )
    }

    /// The intersection with `o`, both enclosing the same quantity; `self` if they do not meet
    /// (which exact arithmetic excludes).
    #[inline(always)]
    pub fn intersect(self, o: Interval) -> Interval {
        self.clamp_to(o.lo, o.hi)
    }

    /// The intersection with `[lo, hi]`, for a quantity known to lie there (a cosine in
    /// [-1, 1]); the interval itself if the two do not meet (which exact arithmetic excludes).
    #[inline(always)]
    pub fn clamp_to(self, lo: f64, hi: f64) -> Interval {
        let (l, h) = (self.lo.max(lo), self.hi.min(hi));
        if l <= h {
            Interval { lo: l, hi: h }
        } else {
            self
        }
    }
}

impl core::ops::Add for Interval {
    type Output = Interval;

    /// The interval of `x + y`.
    #[inline(always)]
    fn add(self, o: Interval) -> Interval {
        Interval::new(down(self.lo + o.lo), up(self.hi + o.hi))
    }
}

impl core::ops::Sub for Interval {
    type Output = Interval;

    /// The interval of `x - y`.
    #[inline(always)]
    fn sub(self, o: Interval) -> Interval {
        Interval::new(down(self.lo - o.hi), up(self.hi - o.lo))
    }
}

impl core::ops::Mul for Interval {
    type Output = Interval;

    /// The interval of `x * y`.
    #[inline(always)]
    fn mul(self, o: Interval) -> Interval {
        let (a, b, c, d) = (
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        );
        if a.is_nan() || b.is_nan() || c.is_nan() || d.is_nan() {
            return Interval::EMPTY_ERROR;
        }
        Interval::new(down(a.min(b).min(c.min(d))), up(a.max(b).max(c.max(d))))
    }
}

impl core::ops::Div for Interval {
    type Output = Interval;

    /// The interval of `x / y, or [`Interval::EMPTY_ERROR`] when y may be zero`.
    #[inline(always)]
    fn div(self, o: Interval) -> Interval {
        if !(o.lo > 0.0 || o.hi < 0.0) {
            return Interval::EMPTY_ERROR;
        }
        let (a, b, c, d) = (
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        );
        if a.is_nan() || b.is_nan() || c.is_nan() || d.is_nan() {
            return Interval::EMPTY_ERROR;
        }
        Interval::new(down(a.min(b).min(c.min(d))), up(a.max(b).max(c.max(d))))
    }
}

/// A 3-vector of intervals.
pub type IVec3 = [Interval; 3];

/// The interval of the dot product `a . b`.
#[inline(always)]
pub fn dot(a: &IVec3, b: &IVec3) -> Interval {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

/// The interval of `a . v` for a float vector `a`.
#[inline(always)]
pub fn dot_f(a: [f64; 3], v: &IVec3) -> Interval {
    v[0].scale(a[0]).add(v[1].scale(a[1])).add(v[2].scale(a[2]))
}

/// Whether every symmetric matrix with diagonal in `d` and off-diagonal entries (0,1), (0,2),
/// (1,2) in `o` is positive definite: Sylvester's criterion, the three leading principal minors
/// bounded below by interval arithmetic and required to exceed `floor` (>= 0). Sharp for point
/// matrices; for wide intervals the minors lose to cancellation: see [`min_eigenvalue_bound`].
#[inline(always)]
pub fn positive_definite(d: [Interval; 3], o: [Interval; 3], floor: f64) -> bool {
    let [d0, d1, d2] = d;
    let [o01, o02, o12] = o;
    if !(d0.lo > floor) {
        return false;
    }
    let m2 = d0.mul(d1).sub(o01.sqr());
    if !(m2.lo > floor) {
        return false;
    }
    // det = d0 (d1 d2 - o12^2) - o01 (o01 d2 - o12 o02) + o02 (o01 o12 - d1 o02)
    let c0 = d1.mul(d2).sub(o12.sqr());
    let c1 = o01.mul(d2).sub(o12.mul(o02));
    let c2 = o01.mul(o12).sub(d1.mul(o02));
    let det = d0.mul(c0).sub(o01.mul(c1)).add(o02.mul(c2));
    det.lo > floor
}

/// A lower bound of the smallest eigenvalue of every symmetric matrix with diagonal in `d` and
/// off-diagonal entries (0,1), (0,2), (1,2) in `o` (-inf when none is found).
///
/// Weyl's inequality: with M the matrix of midpoints and E = A - M, lambda_min(A) >=
/// lambda_min(M) - ||E||_2, and ||E||_2 <= ||E||_inf (E is symmetric) <= the largest row sum of
/// the entries' radii. lambda_min(M) is estimated in floats (singular values of M + c I, c the
/// row-sum norm of M) and then proven: s just below the estimate is a lower bound because M - s I
/// passes Sylvester's criterion on point intervals, where it is sharp.
pub fn min_eigenvalue_bound(d: [Interval; 3], o: [Interval; 3]) -> f64 {
    let md = d.map(Interval::mid);
    let mo = o.map(Interval::mid);
    let rad = |x: Interval, mid: f64| (x.hi - mid).max(mid - x.lo).next_up();
    let (rd, ro) = (
        [0, 1, 2].map(|i| rad(d[i], md[i])),
        [0, 1, 2].map(|i| rad(o[i], mo[i])),
    );
    let rows = [
        rd[0] + ro[0] + ro[1],
        ro[0] + rd[1] + ro[2],
        ro[1] + ro[2] + rd[2],
    ];
    let r = rows.iter().fold(0.0f64, |a, b| a.max(*b)) * (1.0 + 4.0 * f64::EPSILON);
    (proven_min_eigenvalue(md, mo) - r).next_down()
}

/// A proven lower bound of the smallest eigenvalue of the symmetric float matrix with diagonal
/// `d` and off-diagonal entries (0,1), (0,2), (1,2) `o` (-inf when none is found): an estimate
/// ([`symmetric_eigen_extremes`]) lowered until the shifted matrix passes Sylvester's criterion
/// on point intervals, where it is sharp.
pub fn proven_min_eigenvalue(d: [f64; 3], o: [f64; 3]) -> f64 {
    let m = [[d[0], o[0], o[1]], [o[0], d[1], o[2]], [o[1], o[2], d[2]]];
    let norm = (0..3)
        .map(|i| m[i].iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0f64, f64::max);
    if !norm.is_finite() {
        return f64::NEG_INFINITY;
    }
    let estimate = symmetric_eigen_extremes(&m).0;
    let mut s = estimate - 1e-13 * norm;
    let mut step = 1e-11 * norm;
    for _ in 0..6 {
        let dd = d.map(|v| Interval::point(v).sub(Interval::point(s)));
        if positive_definite(dd, o.map(Interval::point), 0.0) {
            return s;
        }
        s -= step;
        step *= 30.0;
    }
    f64::NEG_INFINITY
}

/// The Frobenius norm of the symmetric matrix with diagonal `d` and off-diagonal entries `o`,
/// rounded up.
pub fn frobenius_up(d: [f64; 3], o: [f64; 3]) -> f64 {
    let s =
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + 2.0 * (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    (crate::math::sqrt(s) * (1.0 + 8.0 * f64::EPSILON)).next_up()
}

/// The smallest and largest eigenvalues of the symmetric 3x3 matrix `m`, in floats, by the
/// trigonometric solution of the characteristic cubic: with q = tr(m)/3, p = |m - q I|_F / sqrt 6
/// and r = det(m - q I) / (2 p^3), lambda = q + 2 p cos(phi + 2 pi k / 3), phi = acos(r) / 3.
/// An estimate (absolute error a few ulps of |m|, up to sqrt(eps) |m| where eigenvalues nearly
/// coincide); callers that need a bound prove it ([`min_eigenvalue_bound`]).
pub fn symmetric_eigen_extremes(m: &[[f64; 3]; 3]) -> (f64, f64) {
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let (d0, d1, d2) = (m[0][0] - q, m[1][1] - q, m[2][2] - q);
    let (o01, o02, o12) = (m[0][1], m[0][2], m[1][2]);
    let p2 = (d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (o01 * o01 + o02 * o02 + o12 * o12)) / 6.0;
    if !(p2 > 0.0) {
        return (q, q);
    }
    let p = crate::math::sqrt(p2);
    let det =
        d0 * (d1 * d2 - o12 * o12) - o01 * (o01 * d2 - o12 * o02) + o02 * (o01 * o12 - d1 * o02);
    let r = (0.5 * det / (p * p2)).clamp(-1.0, 1.0);
    let phi = crate::math::atan2(crate::math::sqrt((1.0 - r) * (1.0 + r)), r) / 3.0;
    let big = q + 2.0 * p * crate::math::cos(phi);
    let small = q + 2.0 * p * crate::math::cos(phi + 2.0 * core::f64::consts::FRAC_PI_3);
    (small, big)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::ops::Div;

    #[test]
    fn encloses_exact_results() {
        let x = Interval::new(-1.5, 2.0);
        let y = Interval::new(0.25, 3.0);
        let p = x.mul(y);
        assert!(p.lo <= -4.5 && p.hi >= 6.0);
        let q = x.div(y);
        assert!(q.lo <= -6.0 && q.hi >= 8.0);
        let s = x.sqr();
        assert_eq!(s.lo, 0.0);
        assert!(s.hi >= 4.0);
        // 0.1 + 0.2 is not 0.3 in floats: the enclosure holds the real sum.
        let t = Interval::point(0.1).add(Interval::point(0.2));
        assert!(t.lo < t.hi);
        assert!(x.div(Interval::new(-1.0, 1.0)) == Interval::EMPTY_ERROR);
        assert!(x.sqrt() == Interval::EMPTY_ERROR);
        let r = Interval::new(2.0, 2.0).sqrt();
        assert!(r.lo * r.lo <= 2.0 && r.hi * r.hi >= 2.0);
    }

    #[test]
    fn sylvester_decides_definiteness() {
        let p = Interval::point;
        assert!(positive_definite([p(1.0); 3], [p(0.0); 3], 0.0));
        // [[1, .9, .9], [.9, 1, .9], [.9, .9, 1]] is PD (eigenvalues 2.8, .1, .1).
        assert!(positive_definite([p(1.0); 3], [p(0.9); 3], 0.0));
        // [[1, 1, 0], [1, 1, 0], [0, 0, 1]] is singular.
        assert!(!positive_definite(
            [p(1.0); 3],
            [p(1.0), p(0.0), p(0.0)],
            0.0
        ));
        // A wide interval: some member is indefinite.
        let w = Interval::new(0.0, 1.2);
        assert!(!positive_definite([p(1.0); 3], [w, p(0.0), p(0.0)], 0.0));
    }

    #[test]
    fn weyl_bound_is_below_every_member() {
        let p = Interval::point;
        // Point matrix with eigenvalues 2.8, 0.1, 0.1: the bound is just below 0.1 (a double
        // eigenvalue: the estimate is good to about sqrt(eps) of the norm).
        let b = min_eigenvalue_bound([p(1.0); 3], [p(0.9); 3]);
        assert!(b <= 0.1 && b > 0.1 - 1e-6, "{b}");
        // Off-diagonals in [0.85, 0.95]: members reach 1 - 0.95 = 0.05 (all equal to 0.95);
        // the bound must not exceed it.
        let w = Interval::new(0.85, 0.95);
        let b = min_eigenvalue_bound([p(1.0); 3], [w; 3]);
        assert!(b <= 0.05, "{b}");
        // An indefinite member: the bound is negative.
        let b = min_eigenvalue_bound([p(1.0); 3], [Interval::new(0.0, 1.2), p(0.0), p(0.0)]);
        assert!(b < 0.0);
    }
}
