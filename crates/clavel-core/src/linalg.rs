//! 3x3 linear algebra without allocation: determinant, solve with partial pivoting, and
//! singular values by one-sided Jacobi rotations (accurate to high relative precision, also for
//! the smallest singular value, unlike the eigenvalues of M^T M).

use crate::math::{cross, dot, sqrt, Mat3, Vec3};

/// Determinant, by the rule of Sarrus on rows.
#[inline]
pub fn det(m: &Mat3) -> f64 {
    dot(m[0], crate::math::cross(m[1], m[2]))
}

/// Transpose.
#[inline]
pub fn transpose(m: &Mat3) -> Mat3 {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

/// `m x`.
#[inline]
pub fn mul_vec(m: &Mat3, x: Vec3) -> Vec3 {
    [dot(m[0], x), dot(m[1], x), dot(m[2], x)]
}

/// `m n`.
pub fn mul(m: &Mat3, n: &Mat3) -> Mat3 {
    let nt = transpose(n);
    let mut out = [[0.0; 3]; 3];
    for (row, mrow) in out.iter_mut().zip(m.iter()) {
        for (entry, ncol) in row.iter_mut().zip(nt.iter()) {
            *entry = dot(*mrow, *ncol);
        }
    }
    out
}

/// Solves `m x = rhs` by Gaussian elimination with partial pivoting. `None` when a pivot is
/// below `4 eps` times the largest entry of `m` (numerically singular).
pub fn solve(m: &Mat3, rhs: Vec3) -> Option<Vec3> {
    let mut a = *m;
    let mut b = rhs;
    let largest = a
        .iter()
        .flat_map(|r| r.iter())
        .fold(0.0f64, |acc, x| acc.max(x.abs()));
    let tiny = 4.0 * f64::EPSILON * largest;
    if largest == 0.0 || largest.is_nan() {
        return None;
    }
    for col in 0..3 {
        let mut pivot = col;
        for row in col + 1..3 {
            if a[row][col].abs() > a[pivot][col].abs() {
                pivot = row;
            }
        }
        if a[pivot][col].abs() <= tiny || a[pivot][col].is_nan() {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..3 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let mut s = b[row];
        for k in row + 1..3 {
            s -= a[row][k] * x[k];
        }
        x[row] = s / a[row][row];
    }
    Some(x)
}

/// The inverse, column by column through [`solve`].
pub fn inverse(m: &Mat3) -> Option<Mat3> {
    let c0 = solve(m, [1.0, 0.0, 0.0])?;
    let c1 = solve(m, [0.0, 1.0, 0.0])?;
    let c2 = solve(m, [0.0, 0.0, 1.0])?;
    Some(transpose(&[c0, c1, c2]))
}

/// Singular values, largest first, by one-sided (Hestenes) Jacobi: rotate pairs of columns
/// until they are orthogonal to working precision; the column norms are then the singular
/// values. At most 30 sweeps (3x3 converges in about 4).
pub fn singular_values(m: &Mat3) -> [f64; 3] {
    let mut c = transpose(m); // c[j] is column j of m
    for _ in 0..30 {
        let mut rotated = false;
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let alpha = dot(c[p], c[p]);
            let beta = dot(c[q], c[q]);
            let gamma = dot(c[p], c[q]);
            if gamma == 0.0 || gamma.abs() <= f64::EPSILON * sqrt(alpha * beta) {
                continue;
            }
            rotated = true;
            let zeta = (beta - alpha) / (2.0 * gamma);
            let t = if zeta.abs() > 1e150 {
                0.5 / zeta
            } else {
                zeta.signum() / (zeta.abs() + sqrt(1.0 + zeta * zeta))
            };
            let cs = 1.0 / sqrt(1.0 + t * t);
            let sn = cs * t;
            let (cp, cq) = (c[p], c[q]);
            for k in 0..3 {
                c[p][k] = cs * cp[k] - sn * cq[k];
                c[q][k] = sn * cp[k] + cs * cq[k];
            }
        }
        if !rotated {
            break;
        }
    }
    let mut s = [
        sqrt(dot(c[0], c[0])),
        sqrt(dot(c[1], c[1])),
        sqrt(dot(c[2], c[2])),
    ];
    // Sort descending (three elements).
    if s[0] < s[1] {
        s.swap(0, 1);
    }
    if s[1] < s[2] {
        s.swap(1, 2);
    }
    if s[0] < s[1] {
        s.swap(0, 1);
    }
    s
}

/// cos(2/3 acos u) on 0 <= u <= 1 as sum c_k x^k, x = 2u - 1: the degree-20 Chebyshev
/// interpolant (tools/atan_coefficients.py), relative error 3e-17 in exact arithmetic. The
/// function is analytic on the interval (its nearest singularity is at u = -1).
pub(crate) const COS_THIRD_ACOS: [f64; 21] = [
    0.766044443118978,
    0.24740906632285303,
    -0.015509188436485825,
    0.0024663528150873242,
    -0.000504124691144835,
    0.00011642545293501027,
    -2.8919936186960174e-05,
    7.541078638709973e-06,
    -2.035870616467407e-06,
    5.641509722645278e-07,
    -1.5953922925486088e-07,
    4.586040644274523e-08,
    -1.3359161232354601e-08,
    3.929497315277594e-09,
    -1.1683704946540772e-09,
    3.5747834782780854e-10,
    -1.0797992429714718e-10,
    2.705229436148835e-11,
    -8.231560284516019e-12,
    5.079248309590645e-12,
    -1.571481703728569e-12,
];

/// cos(2/3 acos u) for 0 <= u <= 1 ([`COS_THIRD_ACOS`] by Estrin's scheme), branch-free: the
/// polynomial of [`largest_eigenvalue_psd`] (public so that the kernel_costs example can time it).
#[inline(always)]
pub fn cos_two_thirds_acos(u: f64) -> f64 {
    let c = &COS_THIRD_ACOS;
    let x = 2.0 * u - 1.0;
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let x16 = x8 * x8;
    let mut q = [0.0; 10];
    for (k, qk) in q.iter_mut().enumerate() {
        *qk = c[2 * k] + c[2 * k + 1] * x;
    }
    let r0 = q[0] + q[1] * x2;
    let r1 = q[2] + q[3] * x2;
    let r2 = q[4] + q[5] * x2;
    let r3 = q[6] + q[7] * x2;
    let r4 = q[8] + q[9] * x2;
    let t0 = r0 + r1 * x4;
    let t1 = r2 + r3 * x4;
    let t2 = r4 + c[20] * x4;
    (t0 + t1 * x8) + t2 * x16
}

/// Below this 1 + r (see [`largest_eigenvalue_psd`]) the two largest eigenvalues nearly
/// coincide and the closed form loses digits: an error of eps in r moves lambda_max by about
/// eps p / sqrt(2 (1 + r)), i.e. 2e-15 lambda_max at the threshold. Random poses of a Delta
/// come this close about once in 4000; poses on a symmetric robot's axis always do.
const CLOSE_TOP: f64 = 1e-3;

/// A symmetric 3x3 matrix by its upper triangle: `[s00, s11, s22, s01, s02, s12]`.
pub type Sym3 = [f64; 6];

/// The largest eigenvalue of a symmetric positive semi-definite 3x3 matrix, in closed form, and
/// whether the closed form is accurate there.
///
/// With q = tr(S)/3, p = |S - q I|_F / sqrt 6 and r = det(S - q I) / (2 p^3) in [-1, 1],
/// lambda_max = q + 2 p cos(acos(r)/3) = q + 2 p cos(2/3 acos(u)), u = sqrt((1 + r)/2)
/// (3 phi / 2 is in [0, pi/2], so u = cos(3 phi / 2)). Branch-free, two square roots and one
/// division. Accurate to a few ulps of lambda_max except where the two largest eigenvalues
/// nearly coincide (1 + r < [`CLOSE_TOP`]): the flag is then false (and for non-finite
/// input, or entries so small that p^3 leaves the normal range), and [`singular_values`] is
/// the route.
#[inline(always)]
pub fn largest_eigenvalue_psd(s: &Sym3) -> (f64, bool) {
    const THIRD: f64 = 1.0 / 3.0;
    const SIXTH: f64 = 1.0 / 6.0;
    let [s00, s11, s22, s01, s02, s12] = *s;
    let q = (s00 + s11 + s22) * THIRD;
    let (d0, d1, d2) = (s00 - q, s11 - q, s22 - q);
    let off = s01 * s01 + s02 * s02 + s12 * s12;
    let p2 = (d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off) * SIXTH;
    let p = sqrt(p2);
    let det =
        d0 * (d1 * d2 - s12 * s12) - s01 * (s01 * d2 - s12 * s02) + s02 * (s01 * s12 - d1 * s02);
    let p3 = p * p2;
    // p = 0: S = q I, every eigenvalue is q.
    let isotropic = p == 0.0;
    let r_raw = 0.5 * det / p3;
    // clamp keeps a NaN, which the flag below catches.
    let r = if isotropic {
        0.0
    } else {
        r_raw.clamp(-1.0, 1.0)
    };
    let u = sqrt((1.0 + r) * 0.5);
    let lambda = q + 2.0 * p * cos_two_thirds_acos(u);
    // NaN fails the comparisons: non-finite input is flagged too, and so is a p^3 below the
    // normal range, where r would keep only a few bits.
    let accurate =
        (isotropic || (1.0 + r >= CLOSE_TOP && p3 >= f64::MIN_POSITIVE)) && lambda.is_finite();
    (lambda, accurate)
}

/// The 2-norm condition number of J = diag(d)^-1 m (row i of m divided by d_i) in closed form,
/// without forming J, and whether the closed form is accurate there (see
/// [`row_scaled_condition`], which falls back when it is not).
///
/// With D = diag(d), E = diag((d_1 d_2)^2, (d_0 d_2)^2, (d_0 d_1)^2) and c_j the columns of
/// adj(m) (cross products of rows): (d_0 d_1 d_2)^2 J^T J = m^T E m and
/// det(m)^2 J^-1 J^-T has the eigenvalues of D C D, C_jk = c_j . c_k. So
/// kappa = sqrt(lambda_max(m^T E m) lambda_max(D C D)) / |d_0 d_1 d_2 det m|: no row is
/// divided, three divisions in all (one per eigenvalue and the last), no iteration, no branch,
/// so batch loops vectorise. Infinite when d_0 d_1 d_2 det m = 0.
///
/// det m is not r_0 . (r_1 x r_2) (Sarrus): where the rows are nearly parallel (sigma_2 of J
/// small too, for instance two nearly equal smallest singular values) the rounding error of
/// r_1 x r_2, of order eps |r_1| |r_2| in any direction, is not orthogonal to r_0 and costs
/// det m a relative eps sigma_1^2 / (sigma_2 sigma_3), up to eps kappa^2. Instead r_0 is first
/// projected off r_1, w = |r_1|^2 r_0 - (r_0 . r_1) r_1 (no division): w . (r_1 x r_2) =
/// |r_1|^2 det m exactly, and each rounding error then moves it by at most a few eps kappa
/// relative (|r_0 x r_1| <= sigma_1 sigma_2 bounds the error of the cross product times w, the
/// projection's error is a row perturbation of r_0 of eps |r_0|, and the angle between w and
/// r_1 x r_2 is that of r_0 and its distance to the plane of r_1, r_2).
///
/// Each row of m and its d_i are first scaled by the power of two that brings the row's largest
/// entry near 1 (J does not change), then d by the one that brings its largest entry near 1
/// (kappa does not change): the bits do not change either (scaling by 2^k commutes with
/// rounding), but |r_1|^2 and the fourth and sixth powers inside stay in range for rows of any
/// magnitudes from about 1e-300 to 1e300 (with one scale for all of m, rows of very different
/// magnitudes, with d_i to match, gave a kappa of 0 or infinity flagged accurate).
///
/// Where the flag is set the relative error is at most 16 eps kappa (measured against a
/// 50-digit SVD of the same doubles: at most 7.9 eps kappa, reached at kappa near 1 with a pair
/// of eigenvalues near the flag's threshold; under 0.6 eps kappa for kappa above 100).
#[inline(always)]
pub fn row_scaled_condition_closed_form(m: &Mat3, d: Vec3) -> (f64, bool) {
    let s0 = power_of_two_scale(max_abs(&m[0]));
    let s1 = power_of_two_scale(max_abs(&m[1]));
    let s2 = power_of_two_scale(max_abs(&m[2]));
    let m = [
        [m[0][0] * s0, m[0][1] * s0, m[0][2] * s0],
        [m[1][0] * s1, m[1][1] * s1, m[1][2] * s1],
        [m[2][0] * s2, m[2][1] * s2, m[2][2] * s2],
    ];
    let d = [d[0] * s0, d[1] * s1, d[2] * s2];
    let sd = power_of_two_scale(max_abs(&d));
    let d = [d[0] * sd, d[1] * sd, d[2] * sd];
    let [r0, r1, r2] = m;
    let e = [d[1] * d[2], d[0] * d[2], d[0] * d[1]];
    let e = [e[0] * e[0], e[1] * e[1], e[2] * e[2]];
    // Column sums sum_i e_i m_ij m_ik.
    let w = |j: usize, k: usize| e[0] * r0[j] * r0[k] + e[1] * r1[j] * r1[k] + e[2] * r2[j] * r2[k];
    let normal = [w(0, 0), w(1, 1), w(2, 2), w(0, 1), w(0, 2), w(1, 2)];
    let c = [cross(r1, r2), cross(r2, r0), cross(r0, r1)];
    let v = |j: usize, k: usize| d[j] * d[k] * dot(c[j], c[k]);
    let inverse = [v(0, 0), v(1, 1), v(2, 2), v(0, 1), v(0, 2), v(1, 2)];
    let (la, ok_a) = largest_eigenvalue_psd(&normal);
    let (lb, ok_b) = largest_eigenvalue_psd(&inverse);
    // |r_1|^2 det m, from r_0 projected off r_1 (see above).
    let n1 = dot(r1, r1);
    let g = dot(r0, r1);
    let w = [
        n1 * r0[0] - g * r1[0],
        n1 * r0[1] - g * r1[1],
        n1 * r0[2] - g * r1[2],
    ];
    let denom = (d[0] * d[1] * d[2] * dot(w, c[0])).abs();
    let k = sqrt(la * lb) * n1 / denom;
    if denom == 0.0 {
        (f64::INFINITY, true)
    } else {
        (k, ok_a && ok_b && k.is_finite())
    }
}

/// The largest |x_i| (NaN if any x_i is NaN).
#[inline(always)]
fn max_abs(x: &[f64]) -> f64 {
    let mut m = 0.0f64;
    let mut nan = false;
    for v in x {
        m = if v.abs() > m { v.abs() } else { m };
        nan |= v.is_nan();
    }
    if nan {
        f64::NAN
    } else {
        m
    }
}

/// 2^-e for x in [2^e, 2^(e+1)), from the exponent bits, so that x 2^-e is in [1, 2); 1 for
/// zero, subnormal, non-finite x and x >= 2^1023 (whose 2^-e is subnormal): those go on
/// unscaled.
#[inline(always)]
fn power_of_two_scale(x: f64) -> f64 {
    let biased = (x.to_bits() >> 52) & 0x7ff;
    if biased == 0 || biased >= 2046 {
        1.0
    } else {
        f64::from_bits((2046 - biased) << 52)
    }
}

/// The reciprocal of [`power_of_two_scale`]`(x)`, exactly: 2^e for x in [2^e, 2^(e+1)), and one
/// where that scale is one. Multiplying by it gives the same bits as dividing by the scale (both
/// are exact powers of two in the normal range, and both operations are correctly rounded).
#[inline(always)]
fn inverse_power_of_two_scale(x: f64) -> f64 {
    let biased = (x.to_bits() >> 52) & 0x7ff;
    if biased == 0 || biased >= 2046 {
        1.0
    } else {
        f64::from_bits(biased << 52)
    }
}

/// The 2-norm condition number of J = diag(d)^-1 m by [`singular_values`] of J formed
/// explicitly: the accurate route where [`row_scaled_condition_closed_form`] is not (relative
/// error measured at most 4 eps kappa, also with nearly parallel rows).
#[cold]
#[inline(never)]
pub fn row_scaled_condition_jacobi(m: &Mat3, d: Vec3) -> f64 {
    // Scaled by powers of two first (kappa does not change), so that J's Gram entries stay in
    // range.
    let sm = power_of_two_scale(max_abs(m.as_flattened()));
    let sd = power_of_two_scale(max_abs(&d));
    let mut j = *m;
    for (row, di) in j.iter_mut().zip(d) {
        for x in row.iter_mut() {
            *x = (*x * sm) / (di * sd);
        }
    }
    let sj = power_of_two_scale(max_abs(j.as_flattened()));
    for x in j.as_flattened_mut() {
        *x *= sj;
    }
    let s = singular_values(&j);
    if s[2] == 0.0 {
        f64::INFINITY
    } else {
        s[0] / s[2]
    }
}

/// The 2-norm condition number of J = diag(d)^-1 m (row i of m divided by d_i): the closed
/// form where it is accurate, Jacobi where it is not. Infinite when J is singular. Relative
/// error at most 16 eps kappa either way (tests/condition.rs).
#[inline(always)]
pub fn row_scaled_condition(m: &Mat3, d: Vec3) -> f64 {
    match row_scaled_condition_closed_form(m, d) {
        (k, true) => k,
        _ => row_scaled_condition_jacobi(m, d),
    }
}

/// The smallest singular value sigma_3 of `m` in closed form, and whether the closed form is
/// accurate there (see [`smallest_singular_value`], which falls back when it is not).
///
/// The singular values of adj(m) are sigma_1 sigma_2 >= sigma_1 sigma_3 >= sigma_2 sigma_3, so
///   sigma_3 = |det m| / sigma_max(adj m) = |det m| / sqrt(lambda_max(C)),
/// C_jk = c_j . c_k with c_j the columns of adj(m), the cross products of the rows (C is the
/// Gram matrix of adj(m)). lambda_max(C) comes from [`largest_eigenvalue_psd`] and det m, as in
/// [`row_scaled_condition_closed_form`], from r_0 projected off r_1: w = |r_1|^2 r_0 - (r_0 . r_1)
/// r_1, w . (r_1 x r_2) = |r_1|^2 det m. Branch-free, one division, no iteration. Unlike the
/// square root of the smallest eigenvalue of m m^T (whose absolute error eps |m|^2 becomes
/// sqrt(eps) |m| in sigma_3 near a singular m), both factors keep a small relative error: det m
/// a few eps kappa (kappa = sigma_1 / sigma_3) and sigma_max(adj m) a few eps sigma_1 / sigma_2
/// relative (adj m is known to about eps sigma_1^2 absolute). So sigma_3 is within a few
/// eps (sigma_1 + sigma_1 sigma_3 / sigma_2) <= a few eps sigma_1 absolutely, exactly 0 where
/// the computed det m is 0, and exactly 1 for m = I. Measured, on matrices with chosen singular
/// values, unit rows and nearly singular ones included: within 16 eps sigma_1 where the flag
/// is set (crates/clavel-core/tests/measure.rs; the Python suite checks it against a 50-digit
/// SVD).
///
/// m is first scaled by the power of two that brings its largest entry near 1 (sigma_3 scales
/// with it exactly), so the fourth powers inside C stay in range. The flag is false where the
/// closed form of lambda_max(C) is not accurate: its two largest eigenvalues nearly coincide
/// (sigma_2 near sigma_3, e.g. on the axis of a symmetric robot), and for non-finite input;
/// zero C (rank m <= 1) gives sigma_3 = 0, accurate.
#[inline(always)]
pub fn smallest_singular_value_closed_form(m: &Mat3) -> (f64, bool) {
    let s = power_of_two_scale(max_abs(m.as_flattened()));
    let [r0, r1, r2] = m.map(|row| row.map(|x| x * s));
    let c = [cross(r1, r2), cross(r2, r0), cross(r0, r1)];
    let v = |j: usize, k: usize| dot(c[j], c[k]);
    let gram = [v(0, 0), v(1, 1), v(2, 2), v(0, 1), v(0, 2), v(1, 2)];
    let (lambda, accurate) = largest_eigenvalue_psd(&gram);
    // |r_1|^2 det m, from r_0 projected off r_1 (see row_scaled_condition_closed_form).
    let n1 = dot(r1, r1);
    let g = dot(r0, r1);
    let w = [
        n1 * r0[0] - g * r1[0],
        n1 * r0[1] - g * r1[1],
        n1 * r0[2] - g * r1[2],
    ];
    let num = dot(w, c[0]).abs();
    // Undo the scale: times 1 / s, a power of two too (the same bits as dividing by s).
    let sigma = num / (n1 * sqrt(lambda)) * inverse_power_of_two_scale(max_abs(m.as_flattened()));
    if num == 0.0 {
        (0.0, true)
    } else {
        (sigma, accurate && sigma.is_finite())
    }
}

/// The smallest singular value of `m` by [`singular_values`] (Jacobi): the route where
/// [`smallest_singular_value_closed_form`] is not accurate.
#[cold]
#[inline(never)]
pub fn smallest_singular_value_jacobi(m: &Mat3) -> f64 {
    let s = power_of_two_scale(max_abs(m.as_flattened()));
    let scaled = m.map(|row| row.map(|x| x * s));
    singular_values(&scaled)[2] / s
}

/// The smallest singular value of `m`, the 2-norm distance from `m` to the nearest singular
/// matrix (Eckart-Young): the closed form where it is accurate, Jacobi where it is not. Within
/// 16 eps sigma_1 absolutely either way (tests/measure.rs).
#[inline(always)]
pub fn smallest_singular_value(m: &Mat3) -> f64 {
    match smallest_singular_value_closed_form(m) {
        (s, true) => s,
        _ => smallest_singular_value_jacobi(m),
    }
}

/// The 2-norm condition number |m| |m^-1| (infinite when det m = 0): [`row_scaled_condition`]
/// with unit scales. Relative error at most 16 eps times the condition number itself.
#[inline(always)]
pub fn condition_number(m: &Mat3) -> f64 {
    row_scaled_condition(m, [1.0, 1.0, 1.0])
}
