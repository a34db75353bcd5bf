//! Design screening: one candidate robot over many required points, reduced as it streams into a
//! [`Screen`] of fixed size (counts, the sum of 1/kappa, extrema), so that a sweep of many
//! designs x many points runs in constant memory. The per-point work is the full analysis of
//! [`crate::batch::analyse`] (inverse kinematics within the joint limits, J_p, J_theta, the
//! condition number of J = J_theta^-1 J_p and the singularity measure): nothing is recomputed
//! here, only reduced.
//!
//! The metrics over the required points (design problems, docs/DESIGN.md):
//!
//! * reachable fraction = reachable / count (reachable: status 0, within the joint limits);
//! * the region's conditioning index = (1/reachable) sum over reachable points of 1/kappa, the
//!   discrete form of Gosselin and Angeles' global conditioning index
//!   GCI = (integral of 1/kappa dV) / (integral of dV) over the sampled region (1/kappa = 0 at a
//!   type-1 singularity, where kappa is infinite);
//! * the worst (largest) condition number and the smallest singularity measure over the
//!   reachable points.

use crate::batch::{self, Analysis, CHUNK};
use crate::consts::REACH_TOLERANCE;
use crate::geometry::Geometry;
use crate::ik::{knee_sign, Branch};
use crate::linalg;
use crate::math::sin_cos;
use crate::real::Real;

/// What one design's screening reduces to. Extrema are over reachable points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Screen {
    /// Points evaluated.
    pub count: u64,
    /// Points reachable on the branch within the joint limits (status 0).
    pub reachable: u64,
    /// Reachable points whose condition number is at most the screening bound.
    pub usable: u64,
    /// Reachable points whose singularity measure is at least the screening bound.
    pub clear: u64,
    /// The sum of 1/kappa over the reachable points (0 for a type-1 point).
    pub inverse_condition_sum: f64,
    /// The largest condition number over the reachable points (-inf while none).
    pub condition_worst: f64,
    /// The smallest singularity measure over the reachable points (+inf while none).
    pub measure_min: f64,
}

impl Default for Screen {
    fn default() -> Self {
        Screen::new()
    }
}

impl Screen {
    /// The screen of no point.
    pub const fn new() -> Screen {
        Screen {
            count: 0,
            reachable: 0,
            usable: 0,
            clear: 0,
            inverse_condition_sum: 0.0,
            condition_worst: f64::NEG_INFINITY,
            measure_min: f64::INFINITY,
        }
    }

    /// The region's conditioning index: the mean of 1/kappa over the reachable points (NaN when
    /// none is reachable).
    pub fn conditioning_index(&self) -> f64 {
        if self.reachable == 0 {
            f64::NAN
        } else {
            self.inverse_condition_sum / self.reachable as f64
        }
    }

    /// The screen of the points of `self` and of `other` together (counts and sums added).
    pub fn merged(&self, other: &Screen) -> Screen {
        Screen {
            count: self.count + other.count,
            reachable: self.reachable + other.reachable,
            usable: self.usable + other.usable,
            clear: self.clear + other.clear,
            inverse_condition_sum: self.inverse_condition_sum + other.inverse_condition_sum,
            condition_worst: self.condition_worst.max(other.condition_worst),
            measure_min: self.measure_min.min(other.measure_min),
        }
    }
}

/// The bounds a point must meet to count as usable and clear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenSettings {
    /// The branch of the inverse kinematics.
    pub branch: Branch,
    /// The classification tolerance of [`crate::batch::analyse`].
    pub tol: f64,
    /// A point is usable when its condition number is at most this.
    pub condition_max: f64,
    /// A point is clear when its singularity measure is at least this.
    pub measure_min: f64,
}

/// Screens design `g` over the points `p` (3N, m, base frame), in chunks of [`CHUNK`] points
/// on the stack; points are reduced in their order, so the result does not depend on how a
/// caller splits the designs.
// Always inlined, so that a caller compiled for a wider instruction set widens it.
#[inline(always)]
pub fn screen(g: &Geometry, settings: &ScreenSettings, p: &[f64]) -> Screen {
    let n = p.len() / 3;
    let mut out = Screen::new();
    let mut start = 0;
    let (mut t1, mut t2, mut t3) = ([0.0; 3 * CHUNK], [0.0; 3 * CHUNK], [0.0; 3 * CHUNK]);
    let (mut dp, mut dt, mut cond, mut lm, mut mu) = (
        [0.0; CHUNK],
        [0.0; CHUNK],
        [0.0; CHUNK],
        [0.0; CHUNK],
        [0.0; CHUNK],
    );
    let (mut kind, mut status) = ([0u8; CHUNK], [0u8; CHUNK]);
    while start < n {
        let m = CHUNK.min(n - start);
        batch::analyse(
            g,
            settings.branch,
            settings.tol,
            &p[3 * start..3 * (start + m)],
            Analysis {
                theta: [&mut t1[..3 * m], &mut t2[..3 * m], &mut t3[..3 * m]],
                det_direct: &mut dp[..m],
                det_inverse: &mut dt[..m],
                condition: &mut cond[..m],
                leg_measure_min: &mut lm[..m],
                measure: &mut mu[..m],
                kind: &mut kind[..m],
                status: &mut status[..m],
            },
        );
        out.count += m as u64;
        for i in 0..m {
            if status[i] != 0 {
                continue;
            }
            out.reachable += 1;
            // 1/kappa, 0 where kappa is infinite (type 1).
            out.inverse_condition_sum += 1.0 / cond[i];
            out.condition_worst = out.condition_worst.max(cond[i]);
            out.measure_min = out.measure_min.min(mu[i]);
            out.usable += u64::from(cond[i] <= settings.condition_max);
            out.clear += u64::from(mu[i] >= settings.measure_min);
        }
        start += m;
    }
    out
}

/// Points per chunk of the lean kernel ([`screen_lean`]): a chunk's lanes stay in the L1 cache.
pub const LEAN_CHUNK: usize = 64;

/// The arithmetic the lean kernel is written in: `f64` ([`screen_lean`]) or `f32`
/// ([`screen_lean_single`], twice the lanes per instruction). The firmware's [`Real`] gives the
/// constants, conversions and comparisons; this adds what a vectorised kernel needs beyond it.
trait Lane: Real {
    const NAN: Self;
    /// The closed form's threshold at this precision (see [`extremes`] and
    /// [`extremes_minors`]): below `CLOSE_TOP` in 1 + r the two largest eigenvalues nearly
    /// coincide and a lane is not accurate.
    const CLOSE_TOP: Self;
    /// The square root, correctly rounded: the hardware instruction, which the compiler
    /// vectorises, with `std` (`Real::sqrt` is libm's on purpose); libm's otherwise.
    fn root(self) -> Self;
    fn clamp(self, lo: Self, hi: Self) -> Self;
    /// self * b + c rounded once (the processor's fused multiply-add; called only where the
    /// caller said it has one).
    fn fused(self, b: Self, c: Self) -> Self;
    /// cos(2/3 acos u) on 0 <= u <= 1, to this precision.
    fn cos_two_thirds_acos(u: Self) -> Self;
}

/// [`Lane`] for a primitive float: the closed form's threshold, the square root and fused
/// multiply-add (the standard library's hardware instructions with `std`, `libm`'s otherwise)
/// and the polynomial of the closed form.
macro_rules! lane {
    ($t:ident, $libm_sqrt:path, $libm_fma:path, $close_top:expr, $poly:path) => {
        impl Lane for $t {
            const NAN: $t = $t::NAN;
            const CLOSE_TOP: $t = $close_top;
            #[inline(always)]
            fn root(self) -> $t {
                #[cfg(feature = "std")]
                {
                    $t::sqrt(self)
                }
                #[cfg(not(feature = "std"))]
                {
                    $libm_sqrt(self)
                }
            }
            #[inline(always)]
            fn clamp(self, lo: $t, hi: $t) -> $t {
                $t::clamp(self, lo, hi)
            }
            #[inline(always)]
            fn fused(self, b: $t, c: $t) -> $t {
                #[cfg(feature = "std")]
                {
                    $t::mul_add(self, b, c)
                }
                #[cfg(not(feature = "std"))]
                {
                    $libm_fma(self, b, c)
                }
            }
            #[inline(always)]
            fn cos_two_thirds_acos(u: $t) -> $t {
                $poly(u)
            }
        }
    };
}

lane!(
    f64,
    libm::sqrt,
    libm::fma,
    CLOSE_TOP,
    linalg::cos_two_thirds_acos
);
// In single precision an error of eps in r moves lambda_max by about eps / sqrt(2 (1 + r))
// relative: this threshold keeps it within about 1.3e-5, inside the kernel's stated error.
lane!(f32, libm::sqrtf, libm::fmaf, 1e-5, cos_two_thirds_acos_f32);

/// cos(2/3 acos u) in single precision: the first 12 terms of [`linalg::COS_THIRD_ACOS`] (the
/// rest add at most 2e-8, a third of an ulp of the result), in pairs.
#[inline(always)]
fn cos_two_thirds_acos_f32(u: f32) -> f32 {
    let c = &linalg::COS_THIRD_ACOS;
    let x = 2.0 * u - 1.0;
    let x2 = x * x;
    let mut r = c[11] as f32 * x + c[10] as f32;
    for k in (0..5).rev() {
        r = r * x2 + (c[2 * k + 1] as f32 * x + c[2 * k] as f32);
    }
    r
}

/// a * b + c: fused where `FMA` (the caller's processor has the instruction), else a product
/// then a sum (the same bits as writing `a * b + c`).
#[inline(always)]
fn fm<T: Lane, const FMA: bool>(a: T, b: T, c: T) -> T {
    if FMA {
        a.fused(b, c)
    } else {
        a * b + c
    }
}

/// One leg of one design as the lean kernel reads it, derived once per design.
#[derive(Clone, Copy, Debug)]
struct LeanLeg<T> {
    /// The leg frame's axes (base frame) and the wrist offset in the leg frame.
    x: [T; 3],
    y: [T; 3],
    z: [T; 3],
    offset: [T; 3],
    a: T,
    a2_minus_b2: T,
    b2: T,
    inv_2a: T,
    inv_b: T,
    /// +1 knee out, -1 knee in.
    sign: T,
    /// J_theta_ii = coef * S (coef = -a / b).
    coef: T,
    /// Reach tolerances: across y_i (of b^2 - y^2) and in the leg plane (of d^2 - K^2).
    tol_across: T,
    tol_plane: T,
    /// The actuator range as cos(theta1 - mid) >= cos_half, (cos mid, sin mid); cos_half = -inf
    /// for a range of 2 pi or more.
    cos_mid: T,
    sin_mid: T,
    cos_half: T,
    /// The cones (see [`crate::limits::Checks`]); -inf cosines for none.
    elbow_axis: [T; 3],
    elbow_cos: T,
    platform_axis: [T; 3],
    platform_cos: T,
    /// |J_theta_ii| at most this is an inverse singularity (as [`crate::batch::analyse`]).
    tiny: T,
    /// The single-precision kernel's band around the reach tests, the width (m^2) within which
    /// rounding could decide them: [`SINGLE_BAND`] times the squared size of the leg and the
    /// points' extent. Kept as 1 / band, and 1 / ([`S_BAND_HALF_WIDTH`] band) for the test in
    /// the leg plane, to measure the margins in bands (see [`lean_leg_point`]); 0 in double.
    inv_band: T,
    inv_s_band: T,
}

/// The values of one leg in double precision (see [`LeanLeg`]), and the leg's size for
/// [`LeanLeg::inv_band`]: |offset| + a + b.
fn lean_leg(g: &Geometry, leg: usize, branch: Branch) -> (LeanLeg<f64>, f64) {
    let f = g.frame(leg);
    let c = g.checks();
    let (lo, hi) = if c.active {
        (c.actuator[leg][0], c.actuator[leg][1])
    } else {
        (f64::NEG_INFINITY, f64::INFINITY)
    };
    let width = hi - lo;
    // (Never NaN: the limits refuse NaN and empty ranges.)
    let full = width >= 2.0 * core::f64::consts::PI;
    let mid = if full { 0.0 } else { 0.5 * (lo + hi) };
    let (sin_mid, cos_mid) = sin_cos(mid);
    let cos_half = if full {
        f64::NEG_INFINITY
    } else {
        sin_cos(0.5 * width).1
    };
    let (elbow_cos, platform_cos) = if c.active {
        (c.elbow_cos[leg], c.platform_cos[leg])
    } else {
        (f64::NEG_INFINITY, f64::NEG_INFINITY)
    };
    let size = f.offset.iter().map(|o| o.abs()).sum::<f64>() + f.a + f.b;
    let l = LeanLeg {
        x: f.x,
        y: f.y,
        z: f.z,
        offset: f.offset,
        a: f.a,
        a2_minus_b2: f.a * f.a - f.b * f.b,
        b2: f.b * f.b,
        inv_2a: f.inv_2a,
        inv_b: f.inv_b,
        sign: knee_sign(branch.0[leg]),
        coef: -f.a * f.inv_b,
        tol_across: REACH_TOLERANCE * (f.b * f.b),
        tol_plane: REACH_TOLERANCE * (f.reach * f.reach),
        cos_mid,
        sin_mid,
        cos_half,
        elbow_axis: c.elbow_axis[leg],
        elbow_cos,
        platform_axis: c.platform_axis[leg],
        platform_cos,
        tiny: 4.0 * f64::EPSILON * f.a,
        inv_band: 0.0,
        inv_s_band: 0.0,
    };
    (l, size)
}

impl LeanLeg<f64> {
    /// The leg in single precision, with the band of points within `reach` (m) of the base
    /// frame's origin along each axis.
    fn single(&self, size: f64, reach: f64) -> LeanLeg<f32> {
        let v = |a: [f64; 3]| a.map(|x| x as f32);
        let s = |x: f64| x as f32;
        // A leg-frame coordinate is at most sqrt 3 reach + |offset|.
        let scale = 1.7320508075688772 * reach + size;
        LeanLeg {
            x: v(self.x),
            y: v(self.y),
            z: v(self.z),
            offset: v(self.offset),
            a: s(self.a),
            a2_minus_b2: s(self.a2_minus_b2),
            b2: s(self.b2),
            inv_2a: s(self.inv_2a),
            inv_b: s(self.inv_b),
            sign: s(self.sign),
            coef: s(self.coef),
            tol_across: s(self.tol_across),
            tol_plane: s(self.tol_plane),
            cos_mid: s(self.cos_mid),
            sin_mid: s(self.sin_mid),
            cos_half: s(self.cos_half),
            elbow_axis: v(self.elbow_axis),
            elbow_cos: s(self.elbow_cos),
            platform_axis: v(self.platform_axis),
            platform_cos: s(self.platform_cos),
            // An inverse singularity is decided in double (within the band of the reach test).
            tiny: s(self.tiny),
            inv_band: s(1.0 / (SINGLE_BAND * scale * scale)),
            inv_s_band: s(1.0 / (S_BAND_HALF_WIDTH * SINGLE_BAND * scale * scale)),
        }
    }
}

/// The single-precision kernel's bands, relative: 64 epsilon of f32 (7.6e-6) of the squared
/// size of a leg and of the points' extent around the reach tests, of 1 around the range and
/// cone tests.
const SINGLE_BAND: f64 = 64.0 * f32::EPSILON as f64;

/// How many bands above the reach test in d^2 - K^2 a point stays doubtful (see
/// [`lean_leg_point`]).
const SINGLE_S_BANDS: f64 = 32.0;

/// Half the width, in bands, of the doubtful interval of d^2 - K^2, [-1, SINGLE_S_BANDS] bands.
const S_BAND_HALF_WIDTH: f64 = 0.5 * (SINGLE_S_BANDS + 1.0);

/// The single-precision kernel's relative band around the condition and measure bounds at
/// kappa: 2e-3 + 4e-6 kappa = `[0] + [1] kappa`, twice the kernel's stated error.
const SINGLE_BOUND_BAND: [f64; 2] = [2e-3, 4e-6];

/// Below this lambda_mid / lambda_max (of J_p J_p^T or of J J^T) the single kernel's
/// deflation ([`extremes_deflated`]) is not accurate enough, and the point is redone in
/// double.
const SINGLE_MID_FLOOR: f64 = 1e-6;

/// The smaller of a and b; b if either is NaN (the comparison of NaN is false), so that a NaN
/// in the second place carries through.
#[inline(always)]
fn least<T: Lane>(a: T, b: T) -> T {
    if a < b {
        a
    } else {
        b
    }
}

/// One leg over one point, branch-free: whether it is reached within the limits, the unit
/// forearm (row of J_p, base frame), J_theta_ii and, in single precision, the leg's margin in
/// place of the verdict. Without `CONES` the elbow and platform cones are not tested (for a
/// design that has none: a sixth of the kernel's arithmetic).
///
/// The margin is the smallest of the leg's tests, each measured from its bound in units of the
/// band within which rounding in `f32` could decide it: 1 or more, every test passes whatever
/// the rounding; -1 or less (or NaN, a NaN point), one test fails whatever the rounding (the
/// leg is out, whatever its other tests); between, the point is in doubt, and redone in
/// double. The bands ([`LeanLeg::inv_band`]): one band around the reach test across the leg
/// plane (b^2 - y^2) and below d^2 = 0; [-1, [`SINGLE_S_BANDS`]] bands around the reach test in
/// the leg plane (d^2 - K^2, where S loses digits above it); [`SINGLE_BAND`] around the
/// range's and the cones' cosines. The range and the cones are taken from theta1, which keeps
/// its digits only where the reach tests are clear: where they are not, an angle test that
/// seems to fail clearly only puts the point in doubt.
#[inline(always)]
fn lean_leg_point<T: Lane, const CONES: bool, const FMA: bool, const SINGLE: bool>(
    l: &LeanLeg<T>,
    p: [T; 3],
) -> (bool, [T; 3], T, T) {
    let f = fm::<T, FMA>;
    let x = f(p[2], l.x[2], f(p[1], l.x[1], p[0] * l.x[0])) + l.offset[0];
    let y = f(p[2], l.y[2], f(p[1], l.y[1], p[0] * l.y[0])) + l.offset[1];
    let z = f(p[2], l.z[2], f(p[1], l.z[1], p[0] * l.z[0])) + l.offset[2];
    // rho^2 = b^2 - y^2; K = (x^2 + y^2 + z^2 + a^2 - b^2) / 2a; S^2 = d^2 - K^2.
    let rho2_raw = f(-y, y, l.b2);
    let d2 = f(z, z, x * x);
    let k = (f(y, y, d2) + l.a2_minus_b2) * l.inv_2a;
    let s2_raw = f(-k, k, d2);
    let s = l.sign * s2_raw.max(T::ZERO).root();
    // (cos theta1, sin theta1) = (x K - z S, z K + x S) / d^2, without atan2.
    let inv_d2 = T::ONE / d2;
    let cos1 = f(x, k, -(z * s)) * inv_d2;
    let sin1 = f(z, k, x * s) * inv_d2;
    // The forearm C_i - B_i in the leg frame.
    let fx = f(-l.a, cos1, x);
    let fz = f(-l.a, sin1, z);
    let range = f(sin1, l.sin_mid, cos1 * l.cos_mid);
    let mut ok = false;
    // Single precision: the reach tests' margin and the angle tests' (the range's and the
    // cones', from theta1), the cosines' margins in units of SINGLE_BAND.
    let (mut reach, mut angle) = (T::ZERO, T::ZERO);
    let inv_unit = T::from_f64(1.0 / SINGLE_BAND);
    if SINGLE {
        // Above the reach test's band in d^2 - K^2 too: S = sqrt(d^2 - K^2) keeps about eps
        // (d^2 + K^2) / (2 S^2) relative, which J_theta, the leg's measure and theta1 inherit;
        // beyond SINGLE_S_BANDS bands that is within the stated error.
        let s2 = s2_raw + l.tol_plane;
        let across = (rho2_raw + l.tol_across) * l.inv_band;
        let plane = f(
            s2,
            l.inv_s_band,
            T::from_f64(-(S_BAND_HALF_WIDTH - 1.0) / S_BAND_HALF_WIDTH),
        );
        // d^2 >= 0: at worst -1, in doubt (d^2 = 0 is a point on the shoulder's axis).
        let axis = f(d2, l.inv_band + l.inv_band, -T::ONE);
        reach = least(least(across, plane), axis);
        angle = (range - l.cos_half) * inv_unit;
    } else {
        ok = (rho2_raw >= -l.tol_across)
            & (s2_raw >= -l.tol_plane)
            & (d2 >= T::MIN_POSITIVE)
            & (range >= l.cos_half);
    }
    if CONES {
        let [ae, ay, an] = l.elbow_axis;
        let elbow =
            (fx * (ae * cos1 - an * sin1) + y * ay + fz * (ae * sin1 + an * cos1)) * l.inv_b;
        let [px, py, pz] = l.platform_axis;
        let platform = -(fx * px + y * py + fz * pz) * l.inv_b;
        if SINGLE {
            let cones = least(elbow - l.elbow_cos, platform - l.platform_cos) * inv_unit;
            angle = least(cones, angle);
        } else {
            ok &= (elbow >= l.elbow_cos) & (platform >= l.platform_cos);
        }
    }
    let mut margin = T::ZERO;
    if SINGLE {
        // theta1 keeps its digits only where the reach is clear (S, above): an angle test that
        // fails clearly rejects the leg only then, and is in doubt otherwise. A NaN point gives
        // NaN throughout: out. A point on the shoulder's axis (d^2 = 0) gives a NaN angle,
        // which gives way to the axis' margin of -1: in doubt.
        let reach_clear = reach > T::ONE;
        let angle = if (angle < -T::ONE) & !reach_clear {
            -T::ONE
        } else {
            angle
        };
        margin = least(angle, reach);
    }
    let u = [
        l.inv_b * f(fz, l.z[0], f(y, l.y[0], fx * l.x[0])),
        l.inv_b * f(fz, l.z[1], f(y, l.y[1], fx * l.x[1])),
        l.inv_b * f(fz, l.z[2], f(y, l.y[2], fx * l.x[2])),
    ];
    (ok, u, l.coef * s, margin)
}

/// Below this 1 + r (see [`extremes`]) the two largest eigenvalues nearly coincide.
const CLOSE_TOP: f64 = 1e-3;

/// Below this lambda_mid - lambda_min, relative to lambda_max (see [`extremes`]), the two
/// smallest eigenvalues nearly coincide.
const CLOSE_BOTTOM: f64 = 1e-6;

/// The largest and the smallest eigenvalue of a symmetric positive semi-definite 3x3 matrix `m`
/// (`[m00, m11, m22, m01, m02, m12]`) whose determinant is `det`, branch-free, without
/// iteration, and whether they are accurate.
///
/// With q = tr(m)/3, p = |m - q I|_F / sqrt 6 and r = det(m - q I) / (2 p^3), lambda_max =
/// q + 2 p cos(2/3 acos sqrt((1 + r)/2)) (the polynomial [`linalg::cos_two_thirds_acos`]),
/// accurate to a few ulps except where the two largest nearly coincide (1 + r < [`CLOSE_TOP`]:
/// an error of eps in r moves it by about eps p / sqrt(2 (1 + r))). The other two are the
/// roots of x^2 - (tr m - lambda_max) x + det / lambda_max: lambda_mid the larger,
/// lambda_min = det / (lambda_max lambda_mid). The absolute error of their sum, about
/// eps lambda_max, moves lambda_mid by about 2 eps lambda_max / (lambda_mid - lambda_min)
/// relative: within 2e-10 unless lambda_mid - lambda_min < [`CLOSE_BOTTOM`] lambda_max. Where
/// either pair is that close (or p = 0, or an entry is not finite) the flag is false and the
/// caller takes the accurate route of [`linalg`] (Jacobi where needed). Returns
/// (lambda_min / lambda_max, lambda_min, accurate). (The double kernel's route: the single
/// kernel takes [`extremes_minors`], whose quadratic keeps its digits in `f32`.)
#[inline(always)]
fn extremes<T: Lane, const FMA: bool>(m: &[T; 6], det: T) -> (T, T, bool) {
    let (trace, q, p, r) = closed_form::<T, FMA>(m);
    extremes_from::<T, FMA>(trace, q, p, r, det)
}

/// The closed form's (tr m, q, p, r) of a symmetric 3x3 matrix `m` (`[m00, m11, m22, m01, m02,
/// m12]`; see [`extremes`]).
#[inline(always)]
fn closed_form<T: Lane, const FMA: bool>(m: &[T; 6]) -> (T, T, T, T) {
    let f = fm::<T, FMA>;
    let third = T::from_f64(1.0 / 3.0);
    let sixth = T::from_f64(1.0 / 6.0);
    let two = T::from_f64(2.0);
    let [s00, s11, s22, s01, s02, s12] = *m;
    let trace = s00 + s11 + s22;
    let q = trace * third;
    let (d0, d1, d2) = (s00 - q, s11 - q, s22 - q);
    let off = f(s12, s12, f(s02, s02, s01 * s01));
    let p2 = (f(d2, d2, f(d1, d1, d0 * d0)) + two * off) * sixth;
    let p = p2.root();
    let dq = f(
        s02,
        f(s01, s12, -(d1 * s02)),
        f(
            d0,
            f(d1, d2, -(s12 * s12)),
            -(s01 * f(s01, d2, -(s12 * s02))),
        ),
    );
    // p = 0 (m = q I) gives NaN: flagged by the caller.
    let r = (T::from_f64(0.5) * dq / (p * p2)).clamp(-T::ONE, T::ONE);
    (trace, q, p, r)
}

/// The closed form's (p, r) of a Gram matrix of unit vectors, `[1, 1, 1, m01, m02, m12]`, given
/// by its off-diagonal entries: q = 1 and m - q I has a zero diagonal, so p^2 = (m01^2 + m02^2 +
/// m12^2) / 3 and det(m - q I) = 2 m01 m02 m12 (the diagonal of J_p J_p^T is 1 to rounding:
/// its rows are unit forearms).
#[inline(always)]
fn closed_form_unit<T: Lane, const FMA: bool>(m01: T, m02: T, m12: T) -> (T, T) {
    let f = fm::<T, FMA>;
    let p2 = f(m12, m12, f(m02, m02, m01 * m01)) * T::from_f64(1.0 / 3.0);
    let p = p2.root();
    // p = 0 (m = I) gives NaN: flagged by the caller.
    let r = (m01 * m02 * m12 / (p * p2)).clamp(-T::ONE, T::ONE);
    (p, r)
}

/// The closed form's largest eigenvalue, q + 2 p cos(2/3 acos sqrt((1 + r)/2)).
#[inline(always)]
fn largest<T: Lane, const FMA: bool>(q: T, p: T, r: T) -> T {
    fm::<T, FMA>(
        T::from_f64(2.0) * p,
        T::cos_two_thirds_acos(((T::ONE + r) * T::from_f64(0.5)).root()),
        q,
    )
}

/// [`extremes`] from the trace, q, p and r of the matrix and its determinant, as
/// (lambda_min / lambda_max, lambda_min, accurate): one division for 1 / lambda_max, one for
/// lambda_min = (det / lambda_max) / lambda_mid.
#[inline(always)]
fn extremes_from<T: Lane, const FMA: bool>(trace: T, q: T, p: T, r: T, det: T) -> (T, T, bool) {
    let f = fm::<T, FMA>;
    let half = T::from_f64(0.5);
    let top = largest::<T, FMA>(q, p, r);
    let inv_top = T::ONE / top;
    let rest = trace - top;
    let product = det * inv_top;
    let gap = f(rest, rest, -(T::from_f64(4.0) * product))
        .max(T::ZERO)
        .root();
    let mid = half * (rest + gap);
    let low = product / mid;
    // NaN fails the comparisons: flagged.
    let accurate =
        (T::ONE + r >= T::CLOSE_TOP) & (gap >= T::from_f64(CLOSE_BOTTOM) * top) & low.is_finite();
    (low * inv_top, low, accurate)
}

/// [`extremes`] of a Gram matrix of unit vectors, `[1, 1, 1, m01, m02, m12]` (see
/// [`closed_form_unit`]).
#[inline(always)]
fn extremes_unit<T: Lane, const FMA: bool>(m01: T, m02: T, m12: T, det: T) -> (T, T, bool) {
    let (p, r) = closed_form_unit::<T, FMA>(m01, m02, m12);
    extremes_from::<T, FMA>(T::from_f64(3.0), T::ONE, p, r, det)
}

/// A = D^-1 B D^-1 (`[a00, a11, a22, a01, a02, a12]`) from B's off-diagonal entries `b` (its
/// diagonal 1) and the three 1 / J_theta_ii `inv`.
#[inline(always)]
fn scaled_gram<T: Lane>(b: [T; 3], [i0, i1, i2]: [T; 3]) -> [T; 6] {
    [
        i0 * i0,
        i1 * i1,
        i2 * i2,
        b[0] * (i0 * i1),
        b[1] * (i0 * i2),
        b[2] * (i1 * i2),
    ]
}

/// The single kernel's lambda_min / lambda_max of a symmetric positive semi-definite 3x3 matrix
/// from its closed form's r and lambda_max (`top`), the sum of its principal 2x2 minors `c1`
/// and its determinant `det`, all scaled by `inv_trace` = 1 / tr m (so that no power of an
/// eigenvalue leaves the range of `f32`); and whether it is accurate.
///
/// The quadratic of the two smaller eigenvalues loses digits where they nearly coincide when
/// its coefficient lambda_mid + lambda_min is taken as tr m - lambda_max (an absolute error of
/// eps lambda_max). Here the coefficients come from c1 = lambda_max (lambda_mid + lambda_min) +
/// lambda_mid lambda_min, which the caller computes from the rows (|J_i x J_j|^2, a relative
/// error of a few eps): with t = lambda_max, S = c1 t - det = t^2 (lambda_mid + lambda_min)
/// (no cancellation: det <= S / 2) and H = sqrt(S^2 - 4 det t^3) = t^2 (lambda_mid -
/// lambda_min), lambda_min / lambda_max = 2 det / (S + H): one division, one square root.
/// Rounding of nu S^2 in S^2 - 4 det t^3 (nu a few eps) moves H by about nu S^2 / (2 H), and
/// lambda_min / lambda_max by as much relative to S: so the lane is flagged where H <
/// [`SINGLE_CLOSE_PAIR`] S (the two smaller eigenvalues within 0.2 % of each other; then
/// [`extremes_deflated`]), keeping that error within about 2e-4. It is flagged too where the
/// two largest nearly coincide (1 + r < [`Lane::CLOSE_TOP`]), or S^2 or the result is not
/// finite.
#[inline(always)]
fn extremes_minors<T: Lane, const FMA: bool>(
    r: T,
    top: T,
    inv_trace: T,
    c1: T,
    det: T,
) -> (T, bool) {
    let f = fm::<T, FMA>;
    let t = top * inv_trace;
    let c = c1 * inv_trace * inv_trace;
    let d = det * (inv_trace * inv_trace * inv_trace);
    let s = f(c, t, -d);
    let disc = f(s, s, -(T::from_f64(4.0) * d * (t * t * t)));
    let h = disc.max(T::ZERO).root();
    let ratio = (d + d) / (s + h);
    let accurate = (T::ONE + r >= T::CLOSE_TOP)
        & (h >= T::from_f64(SINGLE_CLOSE_PAIR) * s)
        & disc.is_finite()
        & ratio.is_finite();
    (ratio, accurate)
}

/// Below this H / S = (lambda_mid - lambda_min) / (lambda_mid + lambda_min) the two smaller
/// eigenvalues are too close for [`extremes_minors`]' quadratic.
const SINGLE_CLOSE_PAIR: f64 = 1e-3;

/// The extreme eigenvalues of the Gram matrix `m` = J J^T of the rows of `rows` (J), by
/// deflation, from `top`, the closed form's lambda_max of `m`, and det = det(J)^2; returned as
/// [`extremes`] returns them, (lambda_min / lambda_max, lambda_min, accurate). The single
/// kernel's route where [`extremes_minors`] flags a lane (two eigenvalues close), gathered
/// into whole vectors; it keeps its digits there:
///
/// * v, the unit eigenvector of lambda_max: the longest cross product of two rows of m - top I
///   (which are orthogonal to it). Rounding turns it by about eps lambda_max / (lambda_max -
///   lambda_k) towards the eigenvector of lambda_k, which moves the results below by the square
///   of that angle. Where the two largest eigenvalues nearly coincide (1 + r < CLOSE_TOP, `r`
///   the closed form's) m - top I is nearly of rank one, its rows nearly parallel, and their
///   cross products lose their digits: the lane is flagged.
/// * e1, e2 completing v to an orthonormal basis (branch-free, after Duff et al., "Building an
///   orthonormal basis, revisited", 2017).
/// * lambda_max = |v^T J|^2 (the Rayleigh quotient), and lambda_mid the larger eigenvalue of the
///   2x2 Gram matrix of e1^T J and e2^T J, whose discriminant is a sum of squares. Both are
///   computed from the rows of J, not from m: lambda_mid keeps about eps sqrt(lambda_max /
///   lambda_mid) relative, within eps kappa(J).
/// * lambda_min = det / (lambda_max lambda_mid).
///
/// Not accurate (flagged) there, where lambda_mid < `floor` lambda_max, or where v is not
/// defined (a multiple of the identity: all cross products 0) or an entry is not finite.
#[inline(always)]
fn extremes_deflated<T: Lane, const FMA: bool>(
    m: &[T; 6],
    rows: &[[T; 3]; 3],
    top: T,
    r: T,
    det: T,
    floor: T,
) -> (T, T, bool) {
    let f = fm::<T, FMA>;
    let [s00, s11, s22, s01, s02, s12] = *m;
    let r0 = [s00 - top, s01, s02];
    let r1 = [s01, s11 - top, s12];
    let r2 = [s02, s12, s22 - top];
    let cross = |a: [T; 3], b: [T; 3]| {
        [
            f(a[1], b[2], -(a[2] * b[1])),
            f(a[2], b[0], -(a[0] * b[2])),
            f(a[0], b[1], -(a[1] * b[0])),
        ]
    };
    let dot = |a: [T; 3], b: [T; 3]| f(a[2], b[2], f(a[1], b[1], a[0] * b[0]));
    let pick = |c: bool, a: [T; 3], b: [T; 3]| {
        [
            if c { a[0] } else { b[0] },
            if c { a[1] } else { b[1] },
            if c { a[2] } else { b[2] },
        ]
    };
    let (c01, c02, c12) = (cross(r0, r1), cross(r0, r2), cross(r1, r2));
    let (n01, n02, n12) = (dot(c01, c01), dot(c02, c02), dot(c12, c12));
    let first = n01 >= n02;
    let (c, n) = (pick(first, c01, c02), if first { n01 } else { n02 });
    let second = n >= n12;
    let (c, n) = (pick(second, c, c12), if second { n } else { n12 });
    let scale = T::ONE / n.root();
    let v = [c[0] * scale, c[1] * scale, c[2] * scale];
    // Duff et al.'s basis of v's complement, the sign taken from v_z.
    let sign = if v[2] >= T::ZERO { T::ONE } else { -T::ONE };
    let a = -T::ONE / (sign + v[2]);
    let b = v[0] * v[1] * a;
    let e1 = [f(sign * v[0] * v[0], a, T::ONE), sign * b, -(sign * v[0])];
    let e2 = [b, f(v[1] * v[1], a, sign), -v[1]];
    let project =
        |w: [T; 3]| [0, 1, 2].map(|k| f(w[2], rows[2][k], f(w[1], rows[1][k], w[0] * rows[0][k])));
    let (k0, k1, k2) = (project(v), project(e1), project(e2));
    let high = dot(k0, k0);
    let (g11, g22, g12) = (dot(k1, k1), dot(k2, k2), dot(k1, k2));
    let half = T::from_f64(0.5);
    let (mean, diff) = ((g11 + g22) * half, (g11 - g22) * half);
    let mid = mean + f(diff, diff, g12 * g12).root();
    let inv_high = T::ONE / high;
    let low = det * inv_high / mid;
    // NaN fails the comparisons: flagged.
    let accurate = (T::ONE + r >= T::CLOSE_TOP) & (mid >= floor * high) & low.is_finite();
    (low * inv_high, low, accurate)
}

/// Screens design `g` over the points (`x`, `y`, `z`: N each, m, base frame) with the lean
/// kernel: the same metrics as [`screen`] without the full analysis. Per point, branch-free and
/// in chunks of [`LEAN_CHUNK`] lanes the compiler vectorises:
///
/// * the inverse kinematics of each leg in closed form through the elbow's (cos, sin) theta1
///   (no atan2: the actuator range is tested as cos(theta1 - mid) >= cos(half width), the cones
///   as in [`crate::limits`] when the design has any), with the reach tolerances of
///   [`crate::ik`] applied to b^2 - y^2 and d^2 - K^2 (the reach test of the full kernel is on
///   the two margins (a +- rho)^2 - d^2, whose product is 4 a^2 (d^2 - K^2): the two agree
///   except within about 1e-12 reach of the boundary);
/// * the 2-norm condition number of J = J_theta^-1 J_p exactly, from the eigenvalues of
///   A = J J^T = D^-1 (J_p J_p^T) D^-1 (D = diag J_theta): lambda_max in closed form, then
///   lambda_mid from the quadratic of the other two (their sum tr A - lambda_max, their
///   product det(J)^2 / lambda_max), kappa = lambda_max sqrt(lambda_mid) / |det J|; infinite
///   where |J_theta_ii| <= 4 eps a_i, as in [`crate::batch::analyse`];
/// * the singularity measure min(min_i |sin theta2_i sin theta3_i|, sigma_min(J_p), 1) of
///   [`crate::jacobian::measure`], sigma_min(J_p) = |det J_p| / sqrt(lambda_max lambda_mid) of
///   J_p J_p^T the same way.
///
/// No fallback iteration: where the two largest eigenvalues nearly coincide (on a symmetric
/// robot's axis) the closed-form lambda_max keeps about 8 digits, and where lambda_mid <<
/// lambda_max the quadratic loses about eps lambda_max / lambda_mid relative; tests/design
/// compare with [`crate::batch::analyse`] point by point (kappa and the measure within 1e-6
/// relative for kappa <= 1e4). Points are reduced in their order into lane-wise partial sums, so
/// the result depends only on the points, not on how a caller splits the designs.
// Always inlined, so that a caller compiled for a wider instruction set widens it.
#[inline(always)]
pub fn screen_lean(
    g: &Geometry,
    settings: &ScreenSettings,
    x: &[f64],
    y: &[f64],
    z: &[f64],
) -> Screen {
    let legs = [0, 1, 2].map(|leg| lean_leg(g, leg, settings.branch).0);
    double_points::<false, LEAN_CHUNK>(&legs, settings, x, y, z)
}

/// [`screen_lean`] once its legs are derived, with or without the cones.
#[inline(always)]
fn double_points<const FMA: bool, const C: usize>(
    legs: &[LeanLeg<f64>; 3],
    settings: &ScreenSettings,
    x: &[f64],
    y: &[f64],
    z: &[f64],
) -> Screen {
    let mut out = if has_cones(legs) {
        lean_points::<f64, true, FMA, false, C>(legs, settings, x, y, z, &mut []).0
    } else {
        lean_points::<f64, false, FMA, false, C>(legs, settings, x, y, z, &mut []).0
    };
    out.count = x.len().min(y.len()).min(z.len()) as u64;
    out
}

fn has_cones<T: Lane>(legs: &[LeanLeg<T>; 3]) -> bool {
    legs.iter()
        .any(|l| l.elbow_cos > T::NEG_INFINITY || l.platform_cos > T::NEG_INFINITY)
}

/// The lean kernel in single precision: the same metrics as [`screen_lean`], in `f32` (twice the
/// lanes per instruction). The extreme eigenvalues come from a quadratic whose coefficients
/// are taken from the rows ([`extremes_minors`]), which keeps its digits in `f32` where
/// [`extremes`]' loses them; where the two smaller eigenvalues are within 0.2 % of each other
/// (or the two largest nearly coincide) from a deflation ([`extremes_deflated`]). Every point
/// whose answer rounding in `f32` could change is redone in double precision by
/// [`screen_lean`]'s arithmetic: a point within a band of a reach, range or cone test (7.6e-6
/// of (sqrt 3 max |coordinate| + |offset| + a + b)^2, tens of micrometres on a robot of a
/// metre, and up to 32 bands inside the reach in the leg plane, where S loses digits; 7.6e-6 in
/// the cosines), where the deflation too is not accurate (lambda_mid below 1e-6 lambda_max, or
/// a matrix too close to a multiple of the identity), or within 2e-3 + 4e-6 kappa relative of
/// the condition or measure bound ([`SINGLE_BOUND_BAND`]). So the counts (reachable, usable, clear) are those of
/// [`screen_lean`] except where the error of `f32` exceeds those bands (at no point of the
/// tests). Its stated error: kappa, 1/kappa and the measure within 1e-3 + 2e-6 kappa relative
/// (kappa <= 1e4; the tests assert at most half of it, point by point). Designs or points beyond
/// the range where `f32` keeps those bounds (a leg shorter than 1e-6 m, a size or a coordinate
/// beyond 1e6 m) take [`screen_lean`] whole.
///
/// `FMA`: the processor has fused multiply-adds (the caller compiled for them): products and
/// sums are fused, so the results depend on it in the last bits of `f32`.
#[inline(always)]
pub fn screen_lean_single<const FMA: bool>(
    g: &Geometry,
    settings: &ScreenSettings,
    x: &[f64],
    y: &[f64],
    z: &[f64],
) -> Screen {
    let n = x.len().min(y.len()).min(z.len());
    let wide = [0, 1, 2].map(|leg| lean_leg(g, leg, settings.branch));
    let double = wide.map(|w| w.0);
    let reach = x[..n]
        .iter()
        .chain(&y[..n])
        .chain(&z[..n])
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let size = wide.iter().fold(0.0f64, |m, w| m.max(w.1));
    let small = wide.iter().fold(f64::INFINITY, |m, w| {
        m.min(w.0.a).min(crate::math::sqrt(w.0.b2))
    });
    // (f64::max and min skip NaN: a NaN coordinate is an unreachable point to both kernels.)
    if !(reach <= 1e6 && size <= 1e6 && small >= 1e-6) {
        return double_points::<false, LEAN_CHUNK>(&double, settings, x, y, z);
    }
    let single = wide.map(|(l, s)| l.single(s, reach));
    let cones = has_cones(&single);
    // In segments: the single kernel over a segment notes the points to redo, the double one
    // screens them.
    let mut out = Screen::new();
    let mut redo = [0u16; SEGMENT];
    let (mut rx, mut ry, mut rz) = ([0.0; LEAN_CHUNK], [0.0; LEAN_CHUNK], [0.0; LEAN_CHUNK]);
    let mut start = 0;
    while start < n {
        let end = (start + SEGMENT).min(n);
        let (x, y, z) = (&x[start..end], &y[start..end], &z[start..end]);
        let (part, k) = if cones {
            lean_points::<f32, true, FMA, true, LEAN_CHUNK>(&single, settings, x, y, z, &mut redo)
        } else {
            lean_points::<f32, false, FMA, true, LEAN_CHUNK>(&single, settings, x, y, z, &mut redo)
        };
        out = out.merged(&part);
        // In chunks of 16 lanes: a few points do not cost a whole chunk.
        for group in redo[..k].chunks(LEAN_CHUNK) {
            for (j, &i) in group.iter().enumerate() {
                let i = usize::from(i);
                (rx[j], ry[j], rz[j]) = (x[i], y[i], z[i]);
            }
            let g = group.len();
            // Unfused: screen_lean's own arithmetic.
            let again = double_points::<false, 16>(&double, settings, &rx[..g], &ry[..g], &rz[..g]);
            out = out.merged(&again);
        }
        start = end;
    }
    out.count = n as u64;
    out
}

/// Points per segment of [`screen_lean_single`]: the points to redo in double are gathered per
/// segment.
const SEGMENT: usize = 16 * LEAN_CHUNK;

/// The lean kernel over the points in `T`, once its legs are derived, with or without the
/// cones, in chunks of `C` lanes (a multiple of 16); `SINGLE`: the indices of the points
/// rounding could decide are written to `redo` (as many as the points at most, which are fewer
/// than 2^16) and left out of the screen, and their number returned with it. The count is the
/// caller's to set.
#[inline(always)]
fn lean_points<T: Lane, const CONES: bool, const FMA: bool, const SINGLE: bool, const C: usize>(
    legs: &[LeanLeg<T>; 3],
    settings: &ScreenSettings,
    x: &[f64],
    y: &[f64],
    z: &[f64],
    redo: &mut [u16],
) -> (Screen, usize) {
    const {
        assert!(
            C.is_multiple_of(16),
            "the chunk is a whole number of accumulator widths"
        )
    };
    debug_assert!(!SINGLE || x.len() <= redo.len().min(1 << 16));
    let f = fm::<T, FMA>;
    let n = x.len().min(y.len()).min(z.len());
    let (inv_cmax, mmin) = (
        T::from_f64(1.0 / settings.condition_max),
        T::from_f64(settings.measure_min),
    );
    let inv_a = [T::ONE / legs[0].a, T::ONE / legs[1].a, T::ONE / legs[2].a];
    // Lane-wise partial sums over each chunk in `T` (at most C / W terms each), added
    // into double-precision totals per chunk; lane-wise minima throughout.
    const W: usize = 16;
    let (mut reached, mut usable, mut clear) = (0.0f64, 0.0f64, 0.0f64);
    let mut inverse_sum = 0.0f64;
    // The smallest 1/kappa (the worst kappa's reciprocal), and the smallest measure.
    let mut worst_acc = [T::INFINITY; W];
    let mut min_acc = [T::INFINITY; W];
    let mut redone = 0;
    let (mut reach, mut inv, mut kap, mut mu) =
        ([T::ZERO; C], [T::ZERO; C], [T::ZERO; C], [T::ZERO; C]);
    // The stages' arrays, every lane written in each chunk before it is read: set up once.
    let (mut px, mut py, mut pz) = ([T::ZERO; C], [T::ZERO; C], [T::ZERO; C]);
    let mut u = [[[T::ZERO; C]; 3]; 3];
    let mut jt = [[T::ZERO; C]; 3];
    let mut inv_jt = [[T::ZERO; C]; 3];
    let (mut minors_a, mut minors_b) = ([T::ZERO; C], [T::ZERO; C]);
    // The gathered lanes of the single kernel's deflation (written before they are read).
    let mut lane = [0usize; C];
    let (mut gb, mut gs) = ([[T::ZERO; C]; 3], [[T::ZERO; C]; 3]);
    let mut gu = [[[T::ZERO; C]; 3]; 3];
    let (mut gdp, mut gdj, mut glow, mut gratio) =
        ([T::ZERO; C], [T::ZERO; C], [T::ZERO; C], [T::ZERO; C]);
    let (mut gok_a, mut gok_b) = ([false; C], [false; C]);
    let mut bm = [[T::ZERO; C]; 3];
    let mut am = [[T::ZERO; C]; 6];
    let (mut det_p, mut det_j) = ([T::ZERO; C], [T::ZERO; C]);
    let mut low_b = [T::ZERO; C];
    let mut ratio_a = [T::ZERO; C];
    let (mut redo_b, mut redo_a) = ([false; C], [false; C]);
    let (mut sig, mut ik, mut legmin) = ([T::ZERO; C], [T::ZERO; C], [T::ZERO; C]);
    let mut doubt = [false; C];
    // Single precision: the legs' margins (see lean_leg_point).
    let mut margin = [[T::ZERO; C]; 3];
    let mut start = 0;
    while start < n {
        let m = C.min(n - start);
        for i in 0..m {
            (px[i], py[i], pz[i]) = (
                T::from_f64(x[start + i]),
                T::from_f64(y[start + i]),
                T::from_f64(z[start + i]),
            );
        }
        if m < C {
            // The tail of the last chunk is NaN: unreachable, so it adds nothing.
            px[m..].fill(T::NAN);
            py[m..].fill(T::NAN);
            pz[m..].fill(T::NAN);
        }
        // In stages, each a short loop over the chunk's lanes: the processor overlaps the
        // lanes of a short loop body, not those of one long chain of square roots and divisions.
        let mut ok = [true; C];
        let mut out = false;
        for (leg, l) in legs.iter().enumerate() {
            for i in 0..C {
                let (good, v, j, leg_margin) =
                    lean_leg_point::<T, CONES, FMA, SINGLE>(l, [px[i], py[i], pz[i]]);
                if SINGLE {
                    margin[leg][i] = leg_margin;
                } else {
                    ok[i] &= good;
                }
                u[leg][0][i] = v[0];
                u[leg][1][i] = v[1];
                u[leg][2][i] = v[2];
                jt[leg][i] = j;
            }
            // A chunk no lane of which leg 0 can reach (whatever the rounding, in single
            // precision) skips the other legs: the stages below add nothing for it.
            if leg == 0 {
                out = if SINGLE {
                    !margin[0].iter().any(|&v| v >= -T::ONE)
                } else {
                    !ok.iter().any(|&o| o)
                };
                if out {
                    break;
                }
            }
        }
        if SINGLE {
            // Reached whatever the rounding, or in doubt (redone in double); a point one of
            // whose legs is out whatever the rounding is out, whatever the others' doubts.
            // (The smallest margin, NaN if leg 0's is: all three are NaN or none.)
            for i in 0..C {
                let v = least(least(margin[2][i], margin[1][i]), margin[0][i]);
                ok[i] = (v > T::ONE) & !out;
                doubt[i] = (v >= -T::ONE) & !ok[i] & !out;
            }
        }
        'stages: {
            if !(ok.iter().any(|&o| o) || SINGLE && doubt.iter().any(|&d| d)) {
                // No point of the chunk reached: it adds nothing.
                break 'stages;
            }
            // B = J_p J_p^T (its diagonal 1: unit rows), det J_p, A = D^-1 B D^-1, det J.
            for i in 0..C {
                let u0 = [u[0][0][i], u[0][1][i], u[0][2][i]];
                let u1 = [u[1][0][i], u[1][1][i], u[1][2][i]];
                let u2 = [u[2][0][i], u[2][1][i], u[2][2][i]];
                let dot = |a: [T; 3], b: [T; 3]| f(a[2], b[2], f(a[1], b[1], a[0] * b[0]));
                // B's off-diagonal entries (m01, m02, m12).
                let b = [dot(u0, u1), dot(u0, u2), dot(u1, u2)];
                let c = [
                    f(u1[1], u2[2], -(u1[2] * u2[1])),
                    f(u1[2], u2[0], -(u1[0] * u2[2])),
                    f(u1[0], u2[1], -(u1[1] * u2[0])),
                ];
                let dp = dot(u0, c);
                // The three 1/J_theta_ii from one division.
                let (j0, j1, j2) = (jt[0][i], jt[1][i], jt[2][i]);
                let j01 = j0 * j1;
                let inv_all = T::ONE / (j01 * j2);
                let inv01 = inv_all * j2;
                let (i0, i1, i2) = (inv01 * j1, inv01 * j0, inv_all * j01);
                let a = scaled_gram(b, [i0, i1, i2]);
                for k in 0..3 {
                    bm[k][i] = b[k];
                }
                for k in 0..6 {
                    am[k][i] = a[k];
                }
                det_p[i] = dp;
                det_j[i] = dp * inv_all;
                if SINGLE {
                    (inv_jt[0][i], inv_jt[1][i], inv_jt[2][i]) = (i0, i1, i2);
                    // The principal 2x2 minors of B, |u_i x u_j|^2 (accurate from the rows).
                    let c01 = [
                        f(u0[1], u1[2], -(u0[2] * u1[1])),
                        f(u0[2], u1[0], -(u0[0] * u1[2])),
                        f(u0[0], u1[1], -(u0[1] * u1[0])),
                    ];
                    let c02 = [
                        f(u0[1], u2[2], -(u0[2] * u2[1])),
                        f(u0[2], u2[0], -(u0[0] * u2[2])),
                        f(u0[0], u2[1], -(u0[1] * u2[0])),
                    ];
                    let (n01, n02, n12) = (dot(c01, c01), dot(c02, c02), dot(c, c));
                    minors_b[i] = n01 + n02 + n12;
                    minors_a[i] = f(n12, a[1] * a[2], f(n02, a[0] * a[2], n01 * (a[0] * a[1])));
                }
            }
            // The extreme eigenvalues of B and of A.
            let mut any_redo = false;
            if SINGLE {
                for i in 0..C {
                    let (b01, b02, b12) = (bm[0][i], bm[1][i], bm[2][i]);
                    let (p, r) = closed_form_unit::<T, FMA>(b01, b02, b12);
                    let top = largest::<T, FMA>(T::ONE, p, r);
                    let third = T::from_f64(1.0 / 3.0);
                    let det = det_p[i] * det_p[i];
                    let (ratio, good) = extremes_minors::<T, FMA>(r, top, third, minors_b[i], det);
                    (low_b[i], redo_b[i]) = (ratio * top, !good);
                    any_redo |= !good & ok[i];
                }
                for i in 0..C {
                    let m = [am[0][i], am[1][i], am[2][i], am[3][i], am[4][i], am[5][i]];
                    let (trace, q, p, r) = closed_form::<T, FMA>(&m);
                    let top = largest::<T, FMA>(q, p, r);
                    let det = det_j[i] * det_j[i];
                    let (ratio, good) =
                        extremes_minors::<T, FMA>(r, top, T::ONE / trace, minors_a[i], det);
                    (ratio_a[i], redo_a[i]) = (ratio, !good);
                    any_redo |= !good & ok[i];
                }
            } else {
                for i in 0..C {
                    let (_, l, good) =
                        extremes_unit::<T, FMA>(bm[0][i], bm[1][i], bm[2][i], det_p[i] * det_p[i]);
                    (low_b[i], redo_b[i]) = (l, !good);
                    any_redo |= !good;
                }
                for i in 0..C {
                    let m = [am[0][i], am[1][i], am[2][i], am[3][i], am[4][i], am[5][i]];
                    let (ratio, _, good) = extremes::<T, FMA>(&m, det_j[i] * det_j[i]);
                    (ratio_a[i], redo_a[i]) = (ratio, !good);
                    any_redo |= !good;
                }
            }
            if SINGLE && any_redo {
                // Single precision: the reached lanes extremes_minors flags, by deflation,
                // gathered so that they fill whole vectors.
                let mut k = 0;
                for i in 0..m {
                    if (redo_a[i] | redo_b[i]) & ok[i] {
                        lane[k] = i;
                        for c in 0..3 {
                            gb[c][k] = bm[c][i];
                            gs[c][k] = inv_jt[c][i];
                            for leg in 0..3 {
                                gu[leg][c][k] = u[leg][c][i];
                            }
                        }
                        (gdp[k], gdj[k]) = (det_p[i], det_j[i]);
                        k += 1;
                    }
                }
                // Whole vectors of 8 lanes (those past k hold earlier lanes' values, ignored).
                for j in 0..k.next_multiple_of(8).min(C) {
                    let (b01, b02, b12) = (gb[0][j], gb[1][j], gb[2][j]);
                    let (p, r) = closed_form_unit::<T, FMA>(b01, b02, b12);
                    let top = largest::<T, FMA>(T::ONE, p, r);
                    let mb = [T::ONE, T::ONE, T::ONE, b01, b02, b12];
                    let rows = [0, 1, 2].map(|leg| [gu[leg][0][j], gu[leg][1][j], gu[leg][2][j]]);
                    let floor = T::from_f64(SINGLE_MID_FLOOR);
                    let (_, l, good) =
                        extremes_deflated::<T, FMA>(&mb, &rows, top, r, gdp[j] * gdp[j], floor);
                    (glow[j], gok_b[j]) = (l, good);
                    let ma = scaled_gram([b01, b02, b12], [gs[0][j], gs[1][j], gs[2][j]]);
                    let (_, q, p, r) = closed_form::<T, FMA>(&ma);
                    let top = largest::<T, FMA>(q, p, r);
                    let rows = [0, 1, 2].map(|leg| rows[leg].map(|v| v * gs[leg][j]));
                    let (ratio, _, good) =
                        extremes_deflated::<T, FMA>(&ma, &rows, top, r, gdj[j] * gdj[j], floor);
                    (gratio[j], gok_a[j]) = (ratio, good);
                }
                // Only the matrix extremes_minors flagged takes the deflation's result.
                for j in 0..k {
                    let i = lane[j];
                    if redo_b[i] {
                        (low_b[i], redo_b[i]) = (glow[j], !gok_b[j]);
                    }
                    if redo_a[i] {
                        (ratio_a[i], redo_a[i]) = (gratio[j], !gok_a[j]);
                    }
                }
            }
            for i in 0..C {
                let dp = det_p[i];
                let sigma = low_b[i].max(T::ZERO).root();
                let sigma = if dp == T::ZERO { T::ZERO } else { sigma };
                sig[i] = sigma;
                let (j0, j1, j2) = (jt[0][i], jt[1][i], jt[2][i]);
                let legm = (j0.abs() * inv_a[0])
                    .min(j1.abs() * inv_a[1])
                    .min(j2.abs() * inv_a[2]);
                legmin[i] = legm;
                let singular = (j0.abs() <= legs[0].tiny)
                    | (j1.abs() <= legs[1].tiny)
                    | (j2.abs() <= legs[2].tiny)
                    | (dp == T::ZERO);
                let inverse_kappa = ratio_a[i].root();
                let inverse_kappa = if singular { T::ZERO } else { inverse_kappa };
                ik[i] = inverse_kappa;
                redo_a[i] &= !singular;
            }
            if SINGLE {
                // Single precision: the points rounding could decide go to double (below);
                // a flagged closed form is one of them.
                for i in 0..C {
                    let measure = legmin[i].min(sig[i]).min(T::ONE);
                    // |v - bound| <= (2e-3 + 4e-6 kappa) bound, times 1/kappa (no division).
                    let k = ik[i];
                    let band = f(
                        T::from_f64(SINGLE_BOUND_BAND[0]),
                        k,
                        T::from_f64(SINGLE_BOUND_BAND[1]),
                    );
                    let near_bound = (k * (k - inv_cmax).abs() <= band * inv_cmax)
                        | (k * (measure - mmin).abs() <= band * mmin);
                    doubt[i] |= (ok[i] & (redo_a[i] | redo_b[i] | near_bound)) & (i < m);
                }
            } else if any_redo {
                // The rare lanes where the closed form is not accurate: the core's accurate route
                // (the closed form of linalg, or Jacobi), as batch::analyse takes it.
                for i in 0..C {
                    if (redo_a[i] || redo_b[i]) && ok[i] {
                        let rows = [0, 1, 2]
                            .map(|leg| [u[leg][0][i], u[leg][1][i], u[leg][2][i]].map(T::to_f64));
                        if redo_b[i] {
                            sig[i] = T::from_f64(linalg::smallest_singular_value(&rows));
                        }
                        if redo_a[i] {
                            let d = [jt[0][i], jt[1][i], jt[2][i]].map(T::to_f64);
                            ik[i] = T::from_f64(1.0 / linalg::row_scaled_condition(&rows, d));
                        }
                    }
                }
            }
            for i in 0..C {
                let good = ok[i] & !(SINGLE && doubt[i]);
                let measure = legmin[i].min(sig[i]).min(T::ONE);
                reach[i] = if good { T::ONE } else { T::ZERO };
                inv[i] = if good { ik[i] } else { T::ZERO };
                // 1/kappa for the extrema and the bound: kappa <= cmax is 1/kappa >= 1/cmax.
                kap[i] = if good { ik[i] } else { T::INFINITY };
                mu[i] = if good { measure } else { T::INFINITY };
            }
            if SINGLE && doubt.iter().any(|&d| d) {
                for (i, _) in doubt[..m].iter().enumerate().filter(|(_, &d)| d) {
                    redo[redone] = (start + i) as u16;
                    redone += 1;
                }
            }
            let (mut reach_acc, mut usable_acc, mut clear_acc, mut inv_acc) =
                ([T::ZERO; W], [T::ZERO; W], [T::ZERO; W], [T::ZERO; W]);
            for j in 0..C / W {
                for l in 0..W {
                    let i = j * W + l;
                    let counted = reach[i] > T::ZERO;
                    reach_acc[l] = reach_acc[l] + reach[i];
                    usable_acc[l] = usable_acc[l]
                        + if (kap[i] >= inv_cmax) & counted {
                            T::ONE
                        } else {
                            T::ZERO
                        };
                    clear_acc[l] = clear_acc[l]
                        + if (mu[i] >= mmin) & counted {
                            T::ONE
                        } else {
                            T::ZERO
                        };
                    inv_acc[l] = inv_acc[l] + inv[i];
                    worst_acc[l] = if kap[i] < worst_acc[l] {
                        kap[i]
                    } else {
                        worst_acc[l]
                    };
                    min_acc[l] = if mu[i] < min_acc[l] {
                        mu[i]
                    } else {
                        min_acc[l]
                    };
                }
            }
            for l in 0..W {
                reached += reach_acc[l].to_f64();
                usable += usable_acc[l].to_f64();
                clear += clear_acc[l].to_f64();
                inverse_sum += inv_acc[l].to_f64();
            }
        }
        start += m;
    }
    let mut out = Screen::new();
    (out.reachable, out.usable, out.clear) = (reached as u64, usable as u64, clear as u64);
    out.inverse_condition_sum = inverse_sum;
    let inverse_worst = worst_acc
        .iter()
        .fold(f64::INFINITY, |m, v| m.min(v.to_f64()));
    out.measure_min = min_acc.iter().fold(f64::INFINITY, |m, v| m.min(v.to_f64()));
    if out.reachable > 0 {
        out.condition_worst = 1.0 / inverse_worst;
    }
    (out, redone)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jacobian::Jacobians;
    use crate::Limits;

    #[test]
    fn screen_matches_the_pose_by_pose_analysis() {
        let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
        let mut p = [0.0; 3 * 150];
        for k in 0..150 {
            let t = k as f64 / 150.0;
            p[3 * k] = 0.6 * (t - 0.5);
            p[3 * k + 1] = 0.3 * (2.0 * t - 1.0) * (1.0 - t);
            p[3 * k + 2] = -0.2 - 0.9 * t;
        }
        let s = settings();
        let out = screen(&g, &s, &p);
        let (mut reach, mut sum, mut worst) = (0u64, 0.0, f64::NEG_INFINITY);
        for k in 0..150 {
            let q = [p[3 * k], p[3 * k + 1], p[3 * k + 2]];
            if let Ok(chain) = crate::ik::chain(&g, q, Branch::OUT) {
                let j = Jacobians::of(&g, &chain);
                let c = j.platform_to_joint_condition();
                reach += 1;
                sum += 1.0 / c;
                worst = worst.max(c);
            }
        }
        assert_eq!(out.count, 150);
        assert_eq!(out.reachable, reach);
        assert!(reach > 20 && reach < 150);
        assert!((out.inverse_condition_sum - sum).abs() <= 1e-12 * sum);
        assert!((out.condition_worst - worst).abs() <= 1e-12 * worst);
    }

    /// The full analysis of one point: (status, kappa, measure).
    fn analysed(g: &Geometry, branch: Branch, q: [f64; 3]) -> (u8, f64, f64) {
        let (mut t1, mut t2, mut t3) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let (mut dp, mut dt, mut c, mut lm, mut mu) = ([0.0], [0.0], [0.0], [0.0], [0.0]);
        let (mut kind, mut st) = ([0u8], [0u8]);
        batch::analyse(
            g,
            branch,
            crate::DEFAULT_TOLERANCE,
            &q,
            Analysis {
                theta: [&mut t1, &mut t2, &mut t3],
                det_direct: &mut dp,
                det_inverse: &mut dt,
                condition: &mut c,
                leg_measure_min: &mut lm,
                measure: &mut mu,
                kind: &mut kind,
                status: &mut st,
            },
        );
        (st[0], c[0], mu[0])
    }

    /// The tests' bounds: knee out, the default tolerance, kappa <= 5, measure >= 0.05.
    fn settings() -> ScreenSettings {
        ScreenSettings {
            branch: Branch::OUT,
            tol: crate::DEFAULT_TOLERANCE,
            condition_max: 5.0,
            measure_min: 0.05,
        }
    }

    /// A deterministic generator of numbers in [0, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The lean kernel, point by point (each point screened alone), against the full
    /// analysis of `batch::analyse`: the same reachability except within 1e-9 m of the
    /// boundary (some point 1e-9 m away along an axis has the other status), kappa and the
    /// measure within 1e-6 relative where kappa <= 1e4, 1/kappa within 1e-9 absolute everywhere.
    #[test]
    fn lean_kernel_matches_the_full_analysis_point_by_point() {
        let cases = kernel_cases();
        let s = settings();
        let mut rng = Lcg(20);
        let (mut reached, mut boundary) = (0, 0);
        for (g, branch) in cases {
            let s = ScreenSettings { branch, ..s };
            for k in 0..20000 {
                let q = if k == 0 {
                    [0.0, 0.0, -0.7] // on the axis: the two smallest eigenvalues coincide
                } else {
                    [
                        1.6 * rng.next() - 0.8,
                        1.6 * rng.next() - 0.8,
                        0.3 - 1.4 * rng.next(),
                    ]
                };
                let lean = screen_lean(&g, &s, &[q[0]], &[q[1]], &[q[2]]);
                let (status, kappa, measure) = analysed(&g, branch, q);
                assert_eq!(lean.count, 1);
                if (lean.reachable == 1) != (status == 0) {
                    let near = (0..6).any(|j| {
                        let mut r = q;
                        r[j / 2] += if j % 2 == 0 { 1e-9 } else { -1e-9 };
                        (analysed(&g, branch, r).0 == 0) == (lean.reachable == 1)
                    });
                    assert!(near, "reachability differs at {q:?} (status {status})");
                    boundary += 1;
                    continue;
                }
                if status != 0 {
                    continue;
                }
                reached += 1;
                let inv = lean.inverse_condition_sum;
                assert!(
                    (inv - 1.0 / kappa).abs() <= 1e-9,
                    "1/kappa {inv} vs {} at {q:?}",
                    1.0 / kappa
                );
                if kappa <= 1e4 {
                    let rel = (lean.condition_worst - kappa).abs() / kappa;
                    assert!(
                        rel <= 1e-6,
                        "kappa {} vs {kappa} at {q:?}",
                        lean.condition_worst
                    );
                    let rel = (lean.measure_min - measure).abs() / measure;
                    assert!(
                        rel <= 1e-6,
                        "measure {} vs {measure} at {q:?}",
                        lean.measure_min
                    );
                    assert_eq!(lean.usable, u64::from(kappa <= s.condition_max));
                    assert_eq!(lean.clear, u64::from(measure >= s.measure_min));
                }
            }
        }
        assert!(reached > 4000, "{reached} points reached");
        assert!(boundary < 10, "{boundary} points on the boundary");
    }

    /// The lean kernel over many points at once equals the full kernel's reduction.
    #[test]
    fn lean_kernel_reduces_as_the_full_one() {
        let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
        let mut rng = Lcg(7);
        let n = 1001; // not a whole number of chunks
        let (mut x, mut y, mut z, mut p) = ([0.0; 1001], [0.0; 1001], [0.0; 1001], [0.0; 3 * 1001]);
        for k in 0..n {
            x[k] = 0.8 * rng.next() - 0.4;
            y[k] = 0.8 * rng.next() - 0.4;
            z[k] = -0.3 - 0.8 * rng.next();
            p[3 * k..3 * k + 3].copy_from_slice(&[x[k], y[k], z[k]]);
        }
        let s = settings();
        let full = screen(&g, &s, &p);
        let lean = screen_lean(&g, &s, &x, &y, &z);
        assert_eq!(lean.count, full.count);
        assert_eq!(lean.reachable, full.reachable);
        assert_eq!(lean.usable, full.usable);
        assert_eq!(lean.clear, full.clear);
        assert!(full.reachable > 100 && full.reachable < 1001);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(lean.inverse_condition_sum, full.inverse_condition_sum) <= 1e-9);
        assert!(rel(lean.condition_worst, full.condition_worst) <= 1e-6);
        assert!(rel(lean.measure_min, full.measure_min) <= 1e-6);
        // No point: nothing reached.
        let none = screen_lean(&g, &s, &[], &[], &[]);
        assert_eq!((none.count, none.reachable), (0, 0));
        assert_eq!(none.condition_worst, f64::NEG_INFINITY);
    }

    /// Points in an order that puts the unreachable ones in whole chunks (by height, from the
    /// bottom: the first chunks below the reach of every leg), so that both kernels skip chunks
    /// after leg 0: the counts equal the full analysis' over the four robots, and the sums and
    /// extrema those of the same points shuffled (double: the same extrema, the sum to
    /// rounding; single: the same counts as double).
    #[test]
    fn chunks_out_of_reach_skip_the_other_legs_without_changing_the_result() {
        let s = settings();
        let mut rng = Lcg(13);
        let n = 3000;
        let mut q: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                [
                    1.2 * rng.next() - 0.6,
                    1.2 * rng.next() - 0.6,
                    -2.0 * rng.next(),
                ]
            })
            .collect();
        q.sort_by(|a, b| a[2].total_cmp(&b[2]));
        let split = |q: &[[f64; 3]]| -> [Vec<f64>; 3] {
            [0, 1, 2].map(|c| q.iter().map(|v| v[c]).collect())
        };
        let [x, y, z] = split(&q);
        // Shuffled by a fixed stride coprime to n.
        let shuffled: Vec<[f64; 3]> = (0..n).map(|k| q[(k * 1237) % n]).collect();
        let [xs, ys, zs] = split(&shuffled);
        for (g, branch) in kernel_cases() {
            let s = ScreenSettings { branch, ..s };
            let p: Vec<f64> = q.iter().flatten().copied().collect();
            let full = screen(&g, &s, &p);
            let lean = screen_lean(&g, &s, &x, &y, &z);
            let mixed = screen_lean(&g, &s, &xs, &ys, &zs);
            let single = screen_lean_single::<false>(&g, &s, &x, &y, &z);
            // Leg 0 rejects the first chunk whole, in both precisions (so that both skip the
            // other legs there); some points are reached.
            let (leg0, size) = lean_leg(&g, 0, branch);
            let reach = q.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            let leg0_single = leg0.single(size, reach);
            for k in 0..LEAN_CHUNK {
                let p = [x[k], y[k], z[k]];
                assert!(!lean_leg_point::<f64, true, false, false>(&leg0, p).0);
                let single =
                    lean_leg_point::<f32, true, false, true>(&leg0_single, p.map(|v| v as f32));
                assert!(single.3 < -1.0, "leg 0's margin {} at {p:?}", single.3);
            }
            assert!(full.reachable > 50, "{} reached", full.reachable);
            let counts = |v: &Screen| (v.count, v.reachable, v.usable, v.clear);
            assert_eq!(counts(&lean), counts(&full));
            assert_eq!(counts(&mixed), counts(&full));
            assert_eq!(counts(&single), counts(&full));
            assert_eq!(lean.condition_worst, mixed.condition_worst);
            assert_eq!(lean.measure_min, mixed.measure_min);
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
            assert!(rel(lean.inverse_condition_sum, mixed.inverse_condition_sum) <= 1e-12);
            assert!(rel(lean.inverse_condition_sum, full.inverse_condition_sum) <= 1e-9);
        }
    }

    /// The robots of the kernel tests: the paper's geometry, with actuator ranges, with cones,
    /// and with odd per-leg ranges (one wider than 2 pi, one beyond pi) on the knee-in branch.
    fn kernel_cases() -> [(Geometry, Branch); 4] {
        let d2r = core::f64::consts::PI / 180.0;
        let angles = [0.0, 120.0 * d2r, 240.0 * d2r];
        let mut limited = Limits::NONE;
        limited.actuator = [[-60.0 * d2r, 90.0 * d2r]; 3];
        let mut cones = limited;
        cones.elbow_cone = [50.0 * d2r; 3];
        cones.platform_cone = [55.0 * d2r; 3];
        // Odd per-leg ranges, one wider than 2 pi, one beyond pi.
        let mut odd = Limits::NONE;
        odd.actuator = [[-0.3, 7.0], [2.0, 4.5], [-3.0, -0.5]];
        [
            (
                Geometry::new(0.20, 0.05, 0.30, 0.80, angles).unwrap(),
                Branch::OUT,
            ),
            (
                Geometry::new(0.15, 0.04, 0.25, 0.60, angles)
                    .unwrap()
                    .with_limits(limited)
                    .unwrap(),
                Branch::OUT,
            ),
            (
                Geometry::new(0.12, 0.03, 0.35, 0.70, angles)
                    .unwrap()
                    .with_limits(cones)
                    .unwrap(),
                Branch::OUT,
            ),
            (
                Geometry::new(0.20, 0.06, 0.30, 0.90, angles)
                    .unwrap()
                    .with_limits(odd)
                    .unwrap(),
                Branch::IN,
            ),
        ]
    }

    /// Single against double on the point where some test of a leg is decided: each robot's
    /// boundary found by bisection along rays from a reachable point, then points 1e-7 m to
    /// 1e-2 m inside and outside it, where the reach and range bands and the loss of digits in
    /// S lie: the same counts, kappa and the measure within half the stated error.
    #[test]
    fn single_kernel_matches_the_double_one_near_the_boundary() {
        let s = settings();
        let mut rng = Lcg(77);
        let (mut compared, mut worst) = (0, 0.0f64);
        for (g, branch) in kernel_cases() {
            let s = ScreenSettings { branch, ..s };
            let reached =
                |q: [f64; 3]| screen_lean(&g, &s, &[q[0]], &[q[1]], &[q[2]]).reachable == 1;
            let start = (0..100)
                .map(|k| [0.01, 0.02, -0.3 - 0.01 * f64::from(k)])
                .find(|q| reached(*q))
                .expect("a reachable point near the axis");
            for _ in 0..60 {
                let (th, ph) = (
                    core::f64::consts::TAU * rng.next(),
                    core::f64::consts::PI * rng.next(),
                );
                let dir = [ph.sin() * th.cos(), ph.sin() * th.sin(), ph.cos()];
                let at = |t: f64| {
                    [
                        start[0] + t * dir[0],
                        start[1] + t * dir[1],
                        start[2] + t * dir[2],
                    ]
                };
                let (mut lo, mut hi) = (0.0, 2.0);
                if reached(at(hi)) {
                    continue;
                }
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if reached(at(mid)) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                for k in 0..=40 {
                    // 1e-7 .. 1e-2 m from the boundary, inside (even k) and outside (odd k).
                    let delta = 1e-7 * 10f64.powf(5.0 * f64::from(k / 2) / 20.0);
                    let q = at(if k % 2 == 0 { lo - delta } else { hi + delta });
                    let (xs, ys, zs) = ([q[0]], [q[1]], [q[2]]);
                    let d = screen_lean(&g, &s, &xs, &ys, &zs);
                    let f = screen_lean_single::<false>(&g, &s, &xs, &ys, &zs);
                    assert_eq!(
                        (f.reachable, f.usable, f.clear),
                        (d.reachable, d.usable, d.clear),
                        "counts at {q:?}"
                    );
                    let kappa = d.condition_worst;
                    if d.reachable == 1 && kappa <= 1e4 {
                        compared += 1;
                        let bound = 1e-3 + 2e-6 * kappa;
                        let rel = |a: f64, b: f64| (a - b).abs() / b;
                        worst = worst
                            .max(rel(f.condition_worst, kappa) / bound)
                            .max(rel(f.measure_min, d.measure_min) / bound);
                    }
                }
            }
        }
        assert!(compared > 1000, "{compared} points compared");
        assert!(worst < 0.5, "{worst}");
    }

    /// A leg whose actuator range ends where its reach ends: there theta1, which the range test
    /// takes from S, keeps few digits in `f32`, so a range test that seems to fail clearly must
    /// not reject a point whose reach is in doubt. Points just inside leg 0's outer reach (up
    /// to 1e-4 of it) around that angle, which the other legs reach: the single kernel's
    /// counts equal the double kernel's point by point and over all. (Rejecting on the range
    /// there lost a tenth of the reached points.)
    #[test]
    fn single_kernel_doubts_the_range_where_the_reach_is_in_doubt() {
        let d2r = core::f64::consts::PI / 180.0;
        let angles = [0.0, 120.0 * d2r, 240.0 * d2r];
        let free = Geometry::new(0.15, 0.04, 0.25, 0.60, angles).unwrap();
        let legs = [0, 1, 2].map(|k| lean_leg(&free, k, Branch::OUT).0);
        let l = legs[0];
        let (a, b) = (l.a, l.b2.sqrt());
        // The leg frame's (d cos phi, y, d sin phi) in the base frame.
        let point = |d: f64, y: f64, phi: f64| {
            let q = [
                d * phi.cos() - l.offset[0],
                y - l.offset[1],
                d * phi.sin() - l.offset[2],
            ];
            [0, 1, 2].map(|c| l.x[c] * q[0] + l.y[c] * q[1] + l.z[c] * q[2])
        };
        let mut rng = Lcg(9);
        // A point of leg 0's outer reach (its arm and forearm in line: theta1 = phi) that the
        // other two legs reach.
        let (y0, phi0) = (0..100_000)
            .map(|_| {
                let y = b * (1.8 * rng.next() - 0.9);
                (
                    y,
                    core::f64::consts::TAU * rng.next() - core::f64::consts::PI,
                )
            })
            .find(|&(y, phi)| {
                let p = point(a + (b * b - y * y).sqrt(), y, phi);
                legs[1..]
                    .iter()
                    .all(|leg| lean_leg_point::<f64, false, false, false>(leg, p).0)
            })
            .expect("a point of leg 0's reach that legs 1 and 2 reach");
        let mut limits = Limits::NONE;
        limits.actuator = [[phi0 - 1.0, phi0], [-4.0, 4.0], [-4.0, 4.0]];
        let g = free.with_limits(limits).unwrap();
        let s = settings();
        let n = 20_000;
        let (mut x, mut y, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut reached = 0;
        for k in 0..n {
            let yk = y0 + 0.02 * (2.0 * rng.next() - 1.0);
            let phi = phi0 + 0.002 * (2.0 * rng.next() - 1.0);
            let d = (a + (b * b - yk * yk).sqrt()) * (1.0 - 1e-4 * rng.next().powi(4));
            [x[k], y[k], z[k]] = point(d, yk, phi);
            let one = |v: &[f64]| [v[k]];
            let double = screen_lean(&g, &s, &one(&x), &one(&y), &one(&z));
            let single = screen_lean_single::<false>(&g, &s, &one(&x), &one(&y), &one(&z));
            assert_eq!(
                single.reachable,
                double.reachable,
                "at {:?}",
                [x[k], y[k], z[k]]
            );
            reached += double.reachable;
        }
        assert!(
            reached > 1000 && reached < n as u64 - 1000,
            "{reached} reached"
        );
        let double = screen_lean(&g, &s, &x, &y, &z);
        let single = screen_lean_single::<false>(&g, &s, &x, &y, &z);
        assert_eq!(
            (single.reachable, single.usable, single.clear),
            (double.reachable, double.usable, double.clear)
        );
    }

    /// The single-precision kernel against the double one, point by point (each point screened
    /// alone, so that every point's own values are compared) over the four robots of the test
    /// above: the same counts at every point; kappa and the measure within the stated error
    /// (1e-3 + 2e-6 kappa relative) where kappa <= 1e4, 1/kappa so everywhere, and within half
    /// of it at every point of the test. Then over many points at once (the redone points
    /// gathered per segment): the same counts as double, and the sum of 1/kappa within the sum
    /// of the points' bounds. Points beyond 1e6 m: the double kernel whole, to the bit.
    #[test]
    fn single_kernel_matches_the_double_one() {
        let cases = kernel_cases();
        let s = settings();
        let mut rng = Lcg(31);
        let (mut reached, mut worst) = (0, 0.0f64);
        for (g, branch) in cases {
            let s = ScreenSettings { branch, ..s };
            let n = 20000;
            let (mut x, mut y, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            for k in 0..n {
                let q = if k == 0 {
                    [0.0, 0.0, -0.7] // on the axis: the two smallest eigenvalues coincide
                } else {
                    [
                        1.6 * rng.next() - 0.8,
                        1.6 * rng.next() - 0.8,
                        0.3 - 1.4 * rng.next(),
                    ]
                };
                (x[k], y[k], z[k]) = (q[0], q[1], q[2]);
                let one = |v: &[f64]| [v[k]];
                let (xs, ys, zs) = (one(&x), one(&y), one(&z));
                let d = screen_lean(&g, &s, &xs, &ys, &zs);
                let f = screen_lean_single::<false>(&g, &s, &xs, &ys, &zs);
                assert_eq!(
                    (f.count, f.reachable, f.usable, f.clear),
                    (d.count, d.reachable, d.usable, d.clear),
                    "counts at {q:?}"
                );
                if d.reachable == 0 {
                    continue;
                }
                reached += 1;
                // 1/kappa within the bound too (1e-3 / kappa + 2e-6 absolute), kappa any.
                let inv = (f.inverse_condition_sum - d.inverse_condition_sum).abs();
                let allowed = 1e-3 * d.inverse_condition_sum + 2e-6;
                assert!(
                    inv <= allowed,
                    "1/kappa {} vs {} at {q:?}",
                    f.inverse_condition_sum,
                    d.inverse_condition_sum
                );
                let kappa = d.condition_worst;
                if kappa <= 1e4 {
                    let bound = 1e-3 + 2e-6 * kappa;
                    let rel = (f.condition_worst - kappa).abs() / kappa;
                    worst = worst.max(rel / bound);
                    assert!(
                        rel <= bound,
                        "kappa {} vs {kappa} at {q:?}",
                        f.condition_worst
                    );
                    let rel = (f.measure_min - d.measure_min).abs() / d.measure_min;
                    worst = worst.max(rel / bound);
                    assert!(
                        rel <= bound,
                        "measure {} vs {} at {q:?}",
                        f.measure_min,
                        d.measure_min
                    );
                }
            }
            let d = screen_lean(&g, &s, &x, &y, &z);
            let f = screen_lean_single::<false>(&g, &s, &x, &y, &z);
            assert_eq!(
                (f.count, f.reachable, f.usable, f.clear),
                (d.count, d.reachable, d.usable, d.clear)
            );
            let sum = (f.inverse_condition_sum - d.inverse_condition_sum).abs();
            let allowed = 1e-3 * d.inverse_condition_sum + 2e-6 * d.reachable as f64;
            assert!(sum <= allowed, "sum of 1/kappa {sum}");
        }
        assert!(reached > 4000, "{reached} points reached");
        // The tests' points use at most half the stated error.
        assert!(worst < 0.5, "{worst}");
        // Beyond the range of single precision: the double kernel.
        let g = kernel_cases()[0].0;
        let (x, y, z) = ([0.1, 1e7], [0.0, 0.0], [-0.7, -0.7]);
        assert_eq!(
            screen_lean_single::<false>(&g, &s, &x, &y, &z),
            screen_lean(&g, &s, &x, &y, &z)
        );
    }

    /// The single kernel's eigenvalue routes in `f32` against Jacobi in double
    /// ([`linalg::row_scaled_condition_jacobi`]) on the same rounded rows J = R diag(sqrt
    /// lambda), over spectra that defeat the double kernel's closed form in `f32`: two smaller
    /// eigenvalues equal, 1e-6 .. 1e-2 apart, or both far below the largest; the two largest
    /// equal. [`extremes_minors`] is within 2e-4 of lambda_min / lambda_max wherever it does not
    /// flag a lane, and it flags the pairs closer than 1e-3; [`extremes_deflated`] is within
    /// 2e-4 + 3e-7 kappa on every lane but where the two largest coincide, which it flags
    /// (the first by construction of its threshold, the second its eps sqrt(lambda_max /
    /// lambda_mid)).
    #[test]
    fn single_eigenvalue_routes_match_jacobi() {
        let spectra: [[f64; 3]; 9] = [
            [1.0, 0.3, 0.3],
            [1.0, 0.3, 0.3 * (1.0 - 1e-6)],
            [1.0, 0.3, 0.3 * (1.0 - 1e-4)],
            [1.0, 0.3, 0.3 * (1.0 - 1e-2)],
            [1.0, 1e-3, 1e-3],
            [1.0, 1e-3, 5e-4],
            [1.0, 1.0, 0.1],
            [1.0, 0.2, 0.01],
            [1.0, 0.05, 1e-5],
        ];
        let mut rng = Lcg(11);
        let (mut flagged, mut deflated_worst, mut minors_worst) = (0, 0.0f64, 0.0f64);
        for spectrum in spectra {
            for _ in 0..200 {
                // A random rotation (Gram-Schmidt of two random vectors), and a random scale.
                let mut random = || [0; 3].map(|_| 2.0 * rng.next() - 1.0);
                let unit = |v: [f64; 3]| {
                    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    v.map(|x| x / n)
                };
                let e0 = unit(random());
                let w = random();
                let along = w[0] * e0[0] + w[1] * e0[1] + w[2] * e0[2];
                let e1 = unit([0, 1, 2].map(|k| w[k] - along * e0[k]));
                let e2 = [
                    e0[1] * e1[2] - e0[2] * e1[1],
                    e0[2] * e1[0] - e0[0] * e1[2],
                    e0[0] * e1[1] - e0[1] * e1[0],
                ];
                let rot = [0, 1, 2].map(|i| [e0[i], e1[i], e2[i]]);
                let size = 10f64.powf(4.0 * rng.next() - 2.0);
                let rows32: [[f32; 3]; 3] = core::array::from_fn(|i| {
                    core::array::from_fn(|k| (rot[i][k] * (size * spectrum[k]).sqrt()) as f32)
                });
                let rows = rows32.map(|r| r.map(f64::from));
                let kappa = linalg::row_scaled_condition_jacobi(&rows, [1.0, 1.0, 1.0]);
                let truth = 1.0 / (kappa * kappa);
                // The kernel's inputs in f32, as lean_points forms them.
                let f = fm::<f32, false>;
                let dot = |a: [f32; 3], b: [f32; 3]| f(a[2], b[2], f(a[1], b[1], a[0] * b[0]));
                let cross = |a: [f32; 3], b: [f32; 3]| {
                    [
                        f(a[1], b[2], -(a[2] * b[1])),
                        f(a[2], b[0], -(a[0] * b[2])),
                        f(a[0], b[1], -(a[1] * b[0])),
                    ]
                };
                let [r0, r1, r2] = rows32;
                let m = [
                    dot(r0, r0),
                    dot(r1, r1),
                    dot(r2, r2),
                    dot(r0, r1),
                    dot(r0, r2),
                    dot(r1, r2),
                ];
                let c = cross(r1, r2);
                let det = dot(r0, c) * dot(r0, c);
                let c1 = dot(cross(r0, r1), cross(r0, r1))
                    + dot(cross(r0, r2), cross(r0, r2))
                    + dot(c, c);
                let (trace, q, p, r) = closed_form::<f32, false>(&m);
                let top = largest::<f32, false>(q, p, r);
                let (ratio, good) = extremes_minors::<f32, false>(r, top, 1.0 / trace, c1, det);
                let rel = |v: f32| (f64::from(v) - truth).abs() / truth;
                let close = spectrum[1] - spectrum[2] < 2e-3 * (spectrum[1] + spectrum[2]);
                if good {
                    minors_worst = minors_worst.max(rel(ratio) / 2e-4);
                    assert!(!close, "{spectrum:?}: a close pair not flagged");
                } else {
                    flagged += 1;
                }
                let floor = SINGLE_MID_FLOOR as f32;
                let (ratio, _, good) =
                    extremes_deflated::<f32, false>(&m, &rows32, top, r, det, floor);
                // The two largest equal: flagged (redone in double by the kernel).
                let top_pair = spectrum[0] == spectrum[1];
                assert_eq!(good, !top_pair, "{spectrum:?}: the deflation's flag");
                if good {
                    deflated_worst = deflated_worst.max(rel(ratio) / (2e-4 + 3e-7 * kappa));
                }
            }
        }
        assert!(
            minors_worst <= 1.0,
            "extremes_minors: {minors_worst} of 2e-4"
        );
        assert!(
            deflated_worst <= 1.0,
            "extremes_deflated: {deflated_worst} of its bound"
        );
        // The four pairs closer than 1e-3 and the equal top pair (1 + r = 0), and no other.
        assert_eq!(flagged, 5 * 200);
    }
}
