//! Batch kernels: many poses at once, in chunks of [`CHUNK`] poses laid out as structures of
//! arrays, with branch-free inner loops the compiler vectorises (the square root is the hardware
//! instruction with the `std` feature; atan2, sine and cosine are the crate's own polynomials).
//! Each kernel gives, pose by pose, the same bits as the scalar function it names: both run the
//! same per-leg code. (The inverse kinematics' lanes take the usual way to S; the rare poses near
//! a reach limit are solved again one by one, by the scalar path: [`crate::ik`].)
//!
//! Inputs and outputs are flat row-major slices: positions and angle triples of `3 N` values,
//! per-pose scalars of `N`. `status[i]` is 0 or the [`crate::PoseError::code`] of pose i, whose
//! outputs are then NaN. No kernel allocates; parallelism belongs to the caller (split the slices
//! at whole poses). The chunk loops are written without closures, so that a caller compiled for
//! a wider instruction set inlines and widens all of them.

use crate::chain::{forearm_direction, inverse_jacobian, leg_measure, PROJECTION_EPS};
use crate::error::Reason;
use crate::fk::{self, Assembly};
use crate::geometry::Geometry;
use crate::ik::{self, knee_sign, Branch};
use crate::linalg;
use crate::math::{atan2, sin_cos_reduced, SIN_COS_POLY_LIMIT};
use crate::singularity::{self, Kind};

/// Poses per chunk: a chunk's scratch arrays stay in the L1 cache.
pub const CHUNK: usize = 64;

type Lanes = [f64; CHUNK];

/// The status byte of leg `leg` failing with `code` (0 stays 0).
#[inline(always)]
fn leg_status(code: u8, leg: usize) -> u8 {
    if code == 0 {
        0
    } else {
        code | ((leg as u8 + 1) << 4)
    }
}

/// Records leg `leg`'s failure codes (kept in 64-bit lanes beside the float lanes, so that the
/// loop computing them needs no narrowing) in the statuses of poses that have not failed yet.
#[inline(always)]
fn merge_status(codes: &[u64; CHUNK], leg: usize, m: usize, st: &mut [u8; CHUNK]) {
    for i in 0..m {
        st[i] = if st[i] == 0 {
            leg_status(codes[i] as u8, leg)
        } else {
            st[i]
        };
    }
}

/// A chunk of triples, de-interleaved; non-finite triples are replaced by zeros and flagged.
#[inline(always)]
fn load(src: &[f64], start: usize, m: usize, lanes: &mut [Lanes; 3], status: &mut [u8; CHUNK]) {
    // Zipped iterators over the chunk's slice, so that no index needs a bounds check (faster on
    // AVX-512 than indexing, as measured by kernel_costs).
    let [lx, ly, lz] = lanes;
    let rows = src[3 * start..3 * (start + m)].chunks_exact(3);
    for ((((v, x), y), z), s) in rows
        .zip(lx.iter_mut())
        .zip(ly.iter_mut())
        .zip(lz.iter_mut())
        .zip(status.iter_mut())
    {
        let finite = v[0].is_finite() & v[1].is_finite() & v[2].is_finite();
        *x = if finite { v[0] } else { 0.0 };
        *y = if finite { v[1] } else { 0.0 };
        *z = if finite { v[2] } else { 0.0 };
        *s = if finite {
            0
        } else {
            Reason::NonFiniteInput as u8
        };
    }
}

/// Writes a chunk of per-leg results, interleaved, NaN where the pose failed.
#[inline(always)]
fn store(lanes: &[Lanes; 3], status: &[u8; CHUNK], start: usize, m: usize, dst: &mut [f64]) {
    for i in 0..m {
        let ok = status[i] == 0;
        for (k, lane) in lanes.iter().enumerate() {
            dst[3 * (start + i) + k] = if ok { lane[i] } else { f64::NAN };
        }
    }
}

/// Writes a chunk of per-pose results, NaN where the pose failed.
#[inline(always)]
fn store_scalar(lane: &Lanes, status: &[u8; CHUNK], start: usize, m: usize, dst: &mut [f64]) {
    for i in 0..m {
        dst[start + i] = if status[i] == 0 { lane[i] } else { f64::NAN };
    }
}

/// Leg `leg`'s joint limits over a chunk of solved poses (those whose status is still 0):
/// theta1 as the actuator's range names it, and the failure codes merged into the statuses.
/// Only called when the robot has limits.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn limits_chunk(
    g: &Geometry,
    leg: usize,
    cos1: &Lanes,
    sin1: &Lanes,
    w: [&Lanes; 3],
    m: usize,
    t1: &mut Lanes,
    status: &mut [u8; CHUNK],
) {
    let mut codes = [0u64; CHUNK];
    for i in 0..m {
        if status[i] == 0 {
            let wrist = [w[0][i], w[1][i], w[2][i]];
            (codes[i], t1[i]) = ik::limit_code(g, leg, wrist, cos1[i], sin1[i], t1[i]);
        }
    }
    merge_status(&codes, leg, m, status);
}

/// One leg over a chunk, as the chain and the analysis need it: its raw solution in `raw`
/// ([`ik_leg_chunk`]), its angles theta1, theta2, theta3 (theta1 as the actuator's range names
/// it) and its failures, of reach and of the joint limits, merged into `status`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn solve_leg_chunk(
    g: &Geometry,
    leg: usize,
    branch: Branch,
    xyz: &[Lanes; 3],
    m: usize,
    raw: &mut [Lanes; 10],
    angles: [&mut Lanes; 3],
    status: &mut [u8; CHUNK],
) {
    let [t1, t2, t3] = angles;
    ik_leg_chunk(g, leg, knee_sign(branch.0[leg]), xyz, m, raw, status);
    leg_angles(g.frame(leg).b, raw, m, t1, t2, t3);
    if g.checks().active {
        let w = [&raw[5], &raw[6], &raw[7]];
        limits_chunk(g, leg, &raw[0], &raw[1], w, m, t1, status);
    }
}

/// Lane `i` of [`ik_leg_chunk`]'s outputs from one leg's raw solution.
#[inline(always)]
fn put_raw(out: &mut [Lanes; 10], codes: &mut [u64; CHUNK], i: usize, r: &ik::LegRaw) {
    out[0][i] = r.cos1;
    out[1][i] = r.sin1;
    out[2][i] = r.rho;
    out[3][i] = r.sin2_rho;
    out[4][i] = r.cos2_rho;
    out[5][i] = r.w[0];
    out[6][i] = r.w[1];
    out[7][i] = r.w[2];
    out[8][i] = r.cx;
    out[9][i] = r.cz;
    codes[i] = r.code;
}

/// Whether any of the first `m` lanes was left near a reach limit (a reduction without an
/// early exit, so that it vectorises).
#[inline(always)]
fn any_near_limit(codes: &[u64; CHUNK], m: usize) -> bool {
    codes[..m]
        .iter()
        .fold(false, |any, &c| any | (c == ik::NEAR_LIMIT))
}

/// Lane `i`'s pose, which [`ik::leg_raw`] left near a reach limit, solved on its own (the
/// scalar path, the same bits). Such poses are rare: the loops over the chunk stay vectorised.
#[inline(always)]
fn near_limit(g: &Geometry, leg: usize, xyz: &[Lanes; 3], i: usize, sign: f64) -> ik::LegRaw {
    ik::leg_raw_in(g.frame(leg), [xyz[0][i], xyz[1][i], xyz[2][i]], sign)
}

/// One leg's raw inverse kinematics over a chunk, in lanes: cos theta1, sin theta1, rho,
/// rho sin theta2, rho cos theta2, the wrist (x, y, z) in the leg frame, and the unnormalised
/// (cos theta1, sin theta1) of which theta1 is the atan2.
#[inline(always)]
fn ik_leg_chunk(
    g: &Geometry,
    leg: usize,
    sign: f64,
    xyz: &[Lanes; 3],
    m: usize,
    out: &mut [Lanes; 10],
    status: &mut [u8; CHUNK],
) {
    let mut codes = [0u64; CHUNK];
    // The index also addresses the ten output lanes, in put_raw.
    #[allow(clippy::needless_range_loop)]
    for i in 0..m {
        let r = ik::leg_raw(g, leg, [xyz[0][i], xyz[1][i], xyz[2][i]], sign);
        put_raw(out, &mut codes, i, &r);
    }
    if any_near_limit(&codes, m) {
        for i in 0..m {
            if codes[i] == ik::NEAR_LIMIT {
                let r = near_limit(g, leg, xyz, i, sign);
                put_raw(out, &mut codes, i, &r);
            }
        }
    }
    merge_status(&codes, leg, m, status);
}

/// Inverse kinematics, theta1 only: `p` (3N, m) to `theta1` (3N, rad) on `branch`, pose by
/// pose as [`ik::theta1`].
// Always inlined, so that a caller compiled for a wider instruction set (AVX2) widens it.
#[inline(always)]
pub fn ik_theta1(g: &Geometry, branch: Branch, p: &[f64], theta1: &mut [f64], status: &mut [u8]) {
    let n = status.len().min(p.len() / 3).min(theta1.len() / 3);
    let mut start = 0;
    while start < n {
        let m = CHUNK.min(n - start);
        let mut xyz = [[0.0; CHUNK]; 3];
        let mut st = [0u8; CHUNK];
        load(p, start, m, &mut xyz, &mut st);
        let mut t1 = [[0.0; CHUNK]; 3];
        for (leg, lane) in t1.iter_mut().enumerate() {
            let sign = knee_sign(branch.0[leg]);
            let (mut c1, mut s1) = ([0.0; CHUNK], [0.0; CHUNK]);
            let mut codes = [0u64; CHUNK];
            for i in 0..m {
                let r = ik::leg_raw(g, leg, [xyz[0][i], xyz[1][i], xyz[2][i]], sign);
                c1[i] = r.cx;
                s1[i] = r.cz;
                codes[i] = r.code;
            }
            if any_near_limit(&codes, m) {
                for i in 0..m {
                    if codes[i] == ik::NEAR_LIMIT {
                        let r = near_limit(g, leg, &xyz, i, sign);
                        c1[i] = r.cx;
                        s1[i] = r.cz;
                        codes[i] = r.code;
                    }
                }
            }
            merge_status(&codes, leg, m, &mut st);
            for i in 0..m {
                lane[i] = atan2(s1[i], c1[i]);
            }
            if g.checks().active {
                // The limits need the whole leg solution: solved again, for the lanes still ok.
                let mut codes = [0u64; CHUNK];
                for i in 0..m {
                    if st[i] == 0 {
                        let p = [xyz[0][i], xyz[1][i], xyz[2][i]];
                        let r = ik::leg_raw_in(g.frame(leg), p, sign);
                        (codes[i], lane[i]) = ik::limit_code(g, leg, r.w, r.cos1, r.sin1, lane[i]);
                    }
                }
                merge_status(&codes, leg, m, &mut st);
            }
        }
        store(&t1, &st, start, m, theta1);
        status[start..start + m].copy_from_slice(&st[..m]);
        start += m;
    }
}

/// The angles of one leg from its raw lanes: theta1, theta2 (0 where undefined, as
/// [`crate::chain::LegChain`]), theta3.
#[inline(always)]
fn leg_angles(b: f64, raw: &[Lanes; 10], m: usize, t1: &mut Lanes, t2: &mut Lanes, t3: &mut Lanes) {
    for i in 0..m {
        t1[i] = atan2(raw[9][i], raw[8][i]);
        let defined = raw[2][i] > PROJECTION_EPS * b;
        let theta2 = atan2(raw[3][i], raw[4][i]);
        t2[i] = if defined { theta2 } else { 0.0 };
        t3[i] = atan2(raw[2][i], raw[6][i]);
    }
}

/// Inverse kinematics with the passive angles: `p` (3N) to theta1, theta2, theta3 (3N each,
/// rad), pose by pose as [`ik::chain`].
// Always inlined, so that a caller compiled for a wider instruction set (AVX2) widens it.
#[inline(always)]
pub fn ik_chain(
    g: &Geometry,
    branch: Branch,
    p: &[f64],
    theta: [&mut [f64]; 3],
    status: &mut [u8],
) {
    let [theta1, theta2, theta3] = theta;
    let n = status.len().min(p.len() / 3);
    let mut start = 0;
    while start < n {
        let m = CHUNK.min(n - start);
        let mut xyz = [[0.0; CHUNK]; 3];
        let mut st = [0u8; CHUNK];
        load(p, start, m, &mut xyz, &mut st);
        let (mut t1, mut t2, mut t3) = ([[0.0; CHUNK]; 3], [[0.0; CHUNK]; 3], [[0.0; CHUNK]; 3]);
        let mut raw = [[0.0; CHUNK]; 10];
        for leg in 0..3 {
            let angles = [&mut t1[leg], &mut t2[leg], &mut t3[leg]];
            solve_leg_chunk(g, leg, branch, &xyz, m, &mut raw, angles, &mut st);
        }
        store(&t1, &st, start, m, theta1);
        store(&t2, &st, start, m, theta2);
        store(&t3, &st, start, m, theta3);
        status[start..start + m].copy_from_slice(&st[..m]);
        start += m;
    }
}

/// Direct kinematics: `theta1` (3N, rad) to `p` (3N, m) in `assembly`, pose by pose as
/// [`fk::position`].
// Always inlined, so that a caller compiled for a wider instruction set (AVX2) widens it.
#[inline(always)]
pub fn fk_position(
    g: &Geometry,
    assembly: Assembly,
    theta1: &[f64],
    p: &mut [f64],
    status: &mut [u8],
) {
    let n = status.len().min(theta1.len() / 3).min(p.len() / 3);
    let mut start = 0;
    while start < n {
        let m = CHUNK.min(n - start);
        let mut t = [[0.0; CHUNK]; 3];
        let mut st = [0u8; CHUNK];
        load(theta1, start, m, &mut t, &mut st);
        let input_ok = st;
        let mut out = [[0.0; CHUNK]; 3];
        let mut far = false;
        let radii = g.forearms();
        for i in 0..m {
            let mut centres = [[0.0; 3]; 3];
            for (leg, c) in centres.iter_mut().enumerate() {
                let (sin1, cos1) = sin_cos_reduced(t[leg][i]);
                *c = g.sphere_centre(leg, cos1, sin1);
            }
            let x = fk::intersect(centres, radii);
            let q = fk::solution(&x, assembly);
            for k in 0..3 {
                out[k][i] = q[k];
            }
            st[i] = if st[i] == 0 { x.code } else { st[i] };
            far |= t[0][i].abs() > SIN_COS_POLY_LIMIT
                || t[1][i].abs() > SIN_COS_POLY_LIMIT
                || t[2][i].abs() > SIN_COS_POLY_LIMIT;
        }
        if g.checks().active {
            for i in 0..m {
                if st[i] == 0 {
                    let q = [out[0][i], out[1][i], out[2][i]];
                    let (code, leg) = fk::limit_code(g, [t[0][i], t[1][i], t[2][i]], q);
                    st[i] = leg_status(code as u8, leg);
                }
            }
        }
        if far {
            // Angles beyond the polynomial's reduction range: the scalar path (libm, exact
            // reduction) decides those poses, whatever the polynomial made of them.
            for i in 0..m {
                if input_ok[i] == 0 && (0..3).any(|k| t[k][i].abs() > SIN_COS_POLY_LIMIT) {
                    match fk::position(g, [t[0][i], t[1][i], t[2][i]], assembly) {
                        Ok(q) => {
                            (0..3).for_each(|k| out[k][i] = q[k]);
                            st[i] = 0;
                        }
                        Err(e) => st[i] = e.code(),
                    }
                }
            }
        }
        store(&out, &st, start, m, p);
        status[start..start + m].copy_from_slice(&st[..m]);
        start += m;
    }
}

/// The full analysis of many poses given by their positions on one branch: what
/// [`ik::chain`], [`Jacobians`] and [`crate::singularity::classify`] give pose by pose, in
/// flat arrays.
pub struct Analysis<'a> {
    /// theta1, theta2, theta3 (3N each, rad).
    pub theta: [&'a mut [f64]; 3],
    /// det J_p (N).
    pub det_direct: &'a mut [f64],
    /// det J_theta (N, m^3).
    pub det_inverse: &'a mut [f64],
    /// 2-norm condition number of J = J_theta^-1 J_p (N; infinite at type 1).
    pub condition: &'a mut [f64],
    /// The smallest leg measure |sin theta2 sin theta3| (N).
    pub leg_measure_min: &'a mut [f64],
    /// The singularity measure min(leg_measure_min, sigma_min(J_p)) (N, in [0, 1]; see
    /// [`crate::singularity::measure`]), as [`crate::Jacobians::singularity_measure`] gives it.
    pub measure: &'a mut [f64],
    /// [`Kind`] as u8 (N; 255 where the pose failed).
    pub kind: &'a mut [u8],
    /// Status (N).
    pub status: &'a mut [u8],
}

/// Fills `out` for positions `p` (3N) on `branch`, classifying with tolerance `tol`.
// Always inlined, so that a caller compiled for a wider instruction set (AVX2) widens it.
#[inline(always)]
pub fn analyse(g: &Geometry, branch: Branch, tol: f64, p: &[f64], out: Analysis<'_>) {
    let Analysis {
        theta: [theta1, theta2, theta3],
        det_direct,
        det_inverse,
        condition,
        leg_measure_min,
        measure,
        kind,
        status,
    } = out;
    let n = status.len().min(p.len() / 3);
    // Scratch, reused by every chunk: each lane is written before it is read.
    let mut xyz = [[0.0; CHUNK]; 3];
    let mut st = [0u8; CHUNK];
    let (mut t1, mut t2, mut t3) = ([[0.0; CHUNK]; 3], [[0.0; CHUNK]; 3], [[0.0; CHUNK]; 3]);
    // Per leg: the forearm direction (3 lanes, row i of J_p) and J_theta_ii.
    let mut dir = [[[0.0; CHUNK]; 3]; 3];
    let mut jt = [[0.0; CHUNK]; 3];
    let mut raw = [[0.0; CHUNK]; 10];
    let (mut det_p, mut det_t, mut cond, mut leg_min) =
        ([0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK], [0.0; CHUNK]);
    let (mut sigma, mut mu) = ([0.0; CHUNK], [0.0; CHUNK]);
    let mut kinds = [0u8; CHUNK];
    let (mut redo, mut redo_sigma) = ([false; CHUNK], [false; CHUNK]);
    let tiny = [0, 1, 2].map(|leg| 4.0 * f64::EPSILON * g.frame(leg).a);
    let mut start = 0;
    while start < n {
        let m = CHUNK.min(n - start);
        load(p, start, m, &mut xyz, &mut st);
        for leg in 0..3 {
            let angles = [&mut t1[leg], &mut t2[leg], &mut t3[leg]];
            solve_leg_chunk(g, leg, branch, &xyz, m, &mut raw, angles, &mut st);
            for i in 0..m {
                let w = [raw[5][i], raw[6][i], raw[7][i]];
                let d = forearm_direction(g, leg, w, raw[0][i], raw[1][i]);
                dir[leg][0][i] = d[0];
                dir[leg][1][i] = d[1];
                dir[leg][2][i] = d[2];
                jt[leg][i] = inverse_jacobian(g, leg, raw[3][i]);
            }
        }
        for i in 0..m {
            let rows = rows_of(&dir, i);
            det_p[i] = linalg::det(&rows);
            det_t[i] = jt[0][i] * jt[1][i] * jt[2][i];
            let m0 = leg_measure(g, 0, jt[0][i]);
            let m1 = leg_measure(g, 1, jt[1][i]);
            let m2 = leg_measure(g, 2, jt[2][i]);
            leg_min[i] = m0.min(m1).min(m2);
            let inverse = m0 <= tol || m1 <= tol || m2 <= tol;
            let direct = det_p[i].abs() <= tol;
            kinds[i] = match (inverse, direct) {
                (false, false) => Kind::None as u8,
                (true, false) => Kind::Inverse as u8,
                (false, true) => Kind::Direct as u8,
                (true, true) => Kind::Combined as u8,
            };
        }
        // The condition number of J = J_theta^-1 J_p as Jacobians::platform_to_joint_condition
        // computes it (infinite where J_theta is singular): the closed form over every lane
        // without a branch, then Jacobi for the rare lanes where the closed form is not accurate.
        let mut any_redo = false;
        for i in 0..m {
            let rows = rows_of(&dir, i);
            let d = [jt[0][i], jt[1][i], jt[2][i]];
            let singular = d[0].abs() <= tiny[0] || d[1].abs() <= tiny[1] || d[2].abs() <= tiny[2];
            let (c, accurate) = linalg::row_scaled_condition_closed_form(&rows, d);
            cond[i] = if singular { f64::INFINITY } else { c };
            redo[i] = !singular && !accurate && st[i] == 0;
            any_redo |= redo[i];
        }
        if any_redo {
            for i in 0..m {
                if redo[i] {
                    let d = [jt[0][i], jt[1][i], jt[2][i]];
                    cond[i] = linalg::row_scaled_condition_jacobi(&rows_of(&dir, i), d);
                }
            }
        }
        // The singularity measure (crate::singularity::measure):
        //   mu = min( min_i |sin theta2_i sin theta3_i| , sigma_min(J_p) ),
        // sigma_min(J_p) = |det J_p| / sigma_max(adj J_p) as linalg::smallest_singular_value
        // computes it: the closed form over every lane, Jacobi for the lanes it flags.
        let mut any_redo_sigma = false;
        for i in 0..m {
            let (s, accurate) = linalg::smallest_singular_value_closed_form(&rows_of(&dir, i));
            sigma[i] = s;
            redo_sigma[i] = !accurate && st[i] == 0;
            any_redo_sigma |= redo_sigma[i];
        }
        if any_redo_sigma {
            for i in 0..m {
                if redo_sigma[i] {
                    sigma[i] = linalg::smallest_singular_value_jacobi(&rows_of(&dir, i));
                }
            }
        }
        for i in 0..m {
            mu[i] = singularity::measure(leg_min[i], sigma[i]);
        }
        store(&t1, &st, start, m, theta1);
        store(&t2, &st, start, m, theta2);
        store(&t3, &st, start, m, theta3);
        store_scalar(&det_p, &st, start, m, det_direct);
        store_scalar(&det_t, &st, start, m, det_inverse);
        store_scalar(&cond, &st, start, m, condition);
        store_scalar(&leg_min, &st, start, m, leg_measure_min);
        store_scalar(&mu, &st, start, m, measure);
        for i in 0..m {
            kind[start + i] = if st[i] == 0 { kinds[i] } else { 255 };
        }
        status[start..start + m].copy_from_slice(&st[..m]);
        start += m;
    }
}

/// J_p of lane `i`: its rows are the forearm directions.
#[inline(always)]
fn rows_of(dir: &[[Lanes; 3]; 3], i: usize) -> [[f64; 3]; 3] {
    [
        [dir[0][0][i], dir[0][1][i], dir[0][2][i]],
        [dir[1][0][i], dir[1][1][i], dir[1][2][i]],
        [dir[2][0][i], dir[2][1][i], dir[2][2][i]],
    ]
}
