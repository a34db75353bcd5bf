//! Small vector helpers and the elementary functions the core uses: the square root (hardware
//! with `std`, `libm` without: correctly rounded either way), and atan2, sine and cosine as the
//! crate's own branch-free polynomials (`libm` only for |x| > 1e6 in sine and cosine), so every
//! build gives the same bits and the batch loops vectorise. Vectors are `[f64; 3]` in the base
//! frame unless a name says otherwise.

/// A 3-vector `[x, y, z]`.
pub type Vec3 = [f64; 3];
/// A 3x3 matrix, row-major: `m[row][column]`.
pub type Mat3 = [[f64; 3]; 3];

/// Square root, correctly rounded (the hardware instruction, which the compiler can vectorise,
/// with the `std` feature; `libm`'s otherwise: the same numbers either way).
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        std::primitive::f64::sqrt(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// atan(u) = u + u s P(s), s = u^2, on |u| <= tan(pi/8): coefficients of a degree-11 Chebyshev
/// interpolant (tools/atan_coefficients.py), relative error 3e-18 in exact arithmetic.
const ATAN_POLY: [f64; 12] = [
    -0.3333333333333333,
    0.19999999999999804,
    -0.14285714285659828,
    0.11111111105155447,
    -0.09090908753500877,
    0.07692296375032143,
    -0.06666424885738255,
    0.05878928997834775,
    -0.05230454270650244,
    0.04551593220626549,
    -0.034570561981427744,
    0.016285756855221028,
];
const TAN_PI_8: f64 = 0.41421356237309503;
const PI_HI: f64 = core::f64::consts::PI;
const PI_LO: f64 = 1.2246467991473532e-16;
const PI_2_HI: f64 = core::f64::consts::FRAC_PI_2;
const PI_2_LO: f64 = 6.123233995736766e-17;
const PI_4_HI: f64 = core::f64::consts::FRAC_PI_4;
const PI_4_LO: f64 = 3.061616997868383e-17;

/// The polynomial sum c_k s^k by Estrin's scheme: pairs, then pairs of pairs, so the chain of
/// dependent operations is about log2(degree) long instead of the degree (Horner), which lets
/// the vectorised loops run at the multipliers' throughput.
#[inline(always)]
fn estrin12(s: f64, c: &[f64; 12]) -> f64 {
    let s2 = s * s;
    let s4 = s2 * s2;
    let s8 = s4 * s4;
    let q0 = c[0] + c[1] * s;
    let q1 = c[2] + c[3] * s;
    let q2 = c[4] + c[5] * s;
    let q3 = c[6] + c[7] * s;
    let q4 = c[8] + c[9] * s;
    let q5 = c[10] + c[11] * s;
    let r0 = q0 + q1 * s2;
    let r1 = q2 + q3 * s2;
    let r2 = q4 + q5 * s2;
    (r0 + r1 * s4) + r2 * s8
}

/// [`estrin12`] for seven coefficients.
#[inline(always)]
fn estrin7(s: f64, c: &[f64; 7]) -> f64 {
    let s2 = s * s;
    let s4 = s2 * s2;
    let q0 = c[0] + c[1] * s;
    let q1 = c[2] + c[3] * s;
    let q2 = c[4] + c[5] * s;
    (q0 + q1 * s2) + (q2 + c[6] * s2) * s4
}

/// Four-quadrant arc tangent of `y / x`, in [-pi, pi], for finite arguments below 8.9e307 in
/// magnitude (|x| + |y| must not overflow). Outside that domain the result is unspecified (a
/// NaN argument can give a number): the core's callers check their inputs first.
///
/// Branch-free (selects only), so loops over it vectorise; within 3 units in the last place of
/// libm's atan2 (tests/math.rs). The same polynomial serves every build, so the
/// core gives the same bits with and without `std`. Reduction: t = min / max of |x|, |y| in
/// [0, 1]; above tan(pi/8), u = (t - 1) / (t + 1) and atan t = pi/4 + atan u; then the octant,
/// as one offset and one sign chosen beside the polynomial.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    let big = num > TAN_PI_8 * den;
    let (n, d) = if big {
        (num - den, num + den)
    } else {
        (num, den)
    };
    // 0 / 0 only when x = y = 0: atan2 is then 0 (or pi by the sign of x, below).
    let u = if d == 0.0 { 0.0 } else { n / d };
    let s = u * u;
    let r = u + u * (s * estrin12(s, &ATAN_POLY));
    // The result is c + sigma t with t = atan(num / den) = base + r in [0, pi/4]: c = pi/2 when
    // swapped, else pi when x < 0, else 0; sigma = -1 when exactly one of the two holds. The
    // offsets are chosen off the polynomial's chain, so only four additions follow it.
    let negative_x = x.is_sign_negative();
    let (base_hi, base_lo) = if big { (PI_4_HI, PI_4_LO) } else { (0.0, 0.0) };
    let (c_hi, c_lo) = if swap {
        (PI_2_HI, PI_2_LO)
    } else if negative_x {
        (PI_HI, PI_LO)
    } else {
        (0.0, 0.0)
    };
    let t = base_hi + (r + base_lo);
    let t = if swap != negative_x { -t } else { t };
    let v = c_hi + (t + c_lo);
    if y.is_sign_negative() {
        -v
    } else {
        v
    }
}

/// [`atan2`] for one value at a time: the same bits, without a branch. Compiled alone, atan2's
/// selects become branches, and the octant of the poses a caller sends is rarely predictable: a
/// mispredicted branch costs more than the polynomial. In loops that vectorise, atan2's selects
/// are blends, cheaper than the products this one chooses by; so each has its place.
#[inline(always)]
pub fn atan2_scalar(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    // Every choice below is arithmetic with 0 or 1 (exact: the same values as atan2's selects)
    // or a sign bit, not a branch. (LLVM turns atan2's selects into branches in scalar code;
    // products it keeps.)
    let big = f64::from(u8::from(num > TAN_PI_8 * den));
    let n = num - den * big;
    let d = den + num * big;
    // d = 0 only when x = y = 0 (then n = 0): u = 0 / 1, and atan2 is 0 (or pi by the sign of
    // x, below). Otherwise d + 0 = d.
    let u = n / (d + f64::from(u8::from(d == 0.0)));
    let s = u * u;
    let r = u + u * (s * estrin12(s, &ATAN_POLY));
    // The result is c + sigma t with t = atan(num / den) = base + r in [0, pi/4]: c = pi/2 when
    // swapped, else pi when x < 0, else 0; sigma = -1 when exactly one of the two holds. The
    // offsets are chosen off the polynomial's chain, so only four additions follow it.
    let negative_x = x.is_sign_negative();
    let (sw, nx) = (
        f64::from(u8::from(swap)),
        f64::from(u8::from(negative_x & !swap)),
    );
    let t = PI_4_HI * big + (r + PI_4_LO * big);
    let t = negate_if(swap != negative_x, t);
    let v = (PI_2_HI * sw + PI_HI * nx) + (t + (PI_2_LO * sw + PI_LO * nx));
    negate_if(y.is_sign_negative(), v)
}

/// `-v` if `cond`, else `v`, by the sign bit (no branch).
#[inline(always)]
fn negate_if(cond: bool, v: f64) -> f64 {
    f64::from_bits(v.to_bits() ^ (u64::from(cond) << 63))
}

/// sin x = x + x s S(s) and cos x = 1 - s/2 + s^2 C(s), s = x^2, on |x| <= pi/4 (degree-6
/// Chebyshev interpolants, tools/atan_coefficients.py; relative errors 6e-18 and 1e-18).
const SIN_POLY: [f64; 7] = [
    -0.16666666666666666,
    0.008333333333333331,
    -0.00019841269841265065,
    2.7557319219339167e-06,
    -2.5052106232447578e-08,
    1.6058531618986147e-10,
    -7.586697117706918e-13,
];
const COS_POLY: [f64; 7] = [
    0.041666666666666664,
    -0.0013888888888888887,
    2.4801587301584645e-05,
    -2.7557319221402824e-07,
    2.087675579108042e-09,
    -1.1470460887609959e-11,
    4.7458719020432915e-14,
];
// pi/2 in three pieces (30, 30 and 53 bits): k * PIO2_1 and k * PIO2_2 are exact for
// |k| < 2^23, so x - k pi/2 is accurate for |x| <= SIN_COS_POLY_LIMIT.
const PIO2_1: f64 = 1.570796325802803;
const PIO2_2: f64 = 9.920935791635221e-10;
const PIO2_3: f64 = 5.170182981794105e-19;
const TWO_OVER_PI: f64 = core::f64::consts::FRAC_2_PI;
/// Above this |x| (radians) [`sin_cos`] hands over to `libm`.
pub const SIN_COS_POLY_LIMIT: f64 = 1e6;

/// (sin x, cos x) for |x| <= [`SIN_COS_POLY_LIMIT`], branch-free: reduction by the nearest
/// multiple k of pi/2, both polynomials, and the quadrant k mod 4 from k's integer bits.
#[inline(always)]
pub fn sin_cos_reduced(x: f64) -> (f64, f64) {
    // x 2/pi + 1.5 2^52 rounds x 2/pi to the nearest integer k (ties to even, as
    // round_half_even) and holds 2^51 + k in its mantissa: its two low bits are k mod 4.
    const SHIFT: f64 = 6755399441055744.0;
    let shifted = x * TWO_OVER_PI + SHIFT;
    let k = shifted - SHIFT;
    let q = shifted.to_bits() & 3;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let s = r * r;
    let sin_r = r + r * (s * estrin7(s, &SIN_POLY));
    let cos_r = 1.0 - 0.5 * s + s * s * estrin7(s, &COS_POLY);
    // Quadrants 1 and 3 swap sine and cosine; sine changes sign in quadrants 2 and 3, cosine in
    // 1 and 2: sign bits from bit 1 of q and of q + 1.
    let (a, b) = if q & 1 == 1 {
        (cos_r, sin_r)
    } else {
        (sin_r, cos_r)
    };
    let sn = f64::from_bits(a.to_bits() ^ ((q & 2) << 62));
    let cs = f64::from_bits(b.to_bits() ^ (((q + 1) & 2) << 62));
    (sn, cs)
}

/// (sin x, cos x) for any finite x: [`sin_cos_reduced`] up to [`SIN_COS_POLY_LIMIT`], `libm`
/// beyond (where the short reduction would lose accuracy).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= SIN_COS_POLY_LIMIT {
        sin_cos_reduced(x)
    } else {
        (libm::sin(x), libm::cos(x))
    }
}

/// Sine (see [`sin_cos`]).
#[inline]
pub fn sin(x: f64) -> f64 {
    sin_cos(x).0
}
/// Cosine (see [`sin_cos`]).
#[inline]
pub fn cos(x: f64) -> f64 {
    sin_cos(x).1
}

/// `a . b`
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// `a x b`
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// `a - b`
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// `a + b`
#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// `s a`
#[inline]
pub fn scale(s: f64, a: Vec3) -> Vec3 {
    [s * a[0], s * a[1], s * a[2]]
}
/// `|a|`
#[inline]
pub fn norm(a: Vec3) -> f64 {
    sqrt(dot(a, a))
}
/// True when every component is finite.
#[inline]
pub fn all_finite(a: &[f64]) -> bool {
    a.iter().all(|x| x.is_finite())
}
