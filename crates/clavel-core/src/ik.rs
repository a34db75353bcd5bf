//! Inverse kinematics: actuated angles theta1 and passive angles theta2, theta3 of every leg
//! from the platform position p, on any of the 8 branches.
//!
//! Per leg, with the wrist C_i - A_i = (x, y, z) in the leg frame (eq. 4):
//! * across the shoulder axis: cos theta3 = y / b, so rho = b sin theta3 = sqrt(b^2 - y^2)
//!   is the forearm's projection on the x_i z_i plane (unreachable when |y| > b);
//! * in the x_i z_i plane the elbow B = a (cos theta1, sin theta1) is at distance rho from the
//!   wrist: x cos theta1 + z sin theta1 = K, K = (x^2 + y^2 + z^2 + a^2 - b^2) / (2a);
//! * with d^2 = x^2 + z^2 and S = +-sqrt(d^2 - K^2) (+ knee out, - knee in),
//!   cos theta1 = (x K - z S) / d^2, sin theta1 = (z K + x S) / d^2 (theta1 = atan2 of the
//!   two numerators: no division), and
//!   rho sin theta2 = -S, rho cos theta2 = K - a.
//!   4 a^2 (d^2 - K^2) = ((a + rho)^2 - d^2) (d^2 - (a - rho)^2): the two factors are the
//!   margins to the outer and inner reach limits. It also equals q - m^2 with
//!   q = (2 a rho)^2 and m = d^2 - a^2 - rho^2, which needs rho^2 alone. Away from the reach
//!   limits S comes from q - m^2 (one square root in series); near them from the margins,
//!   computed directly for accuracy (`FAST_OUTER` says where, and how accurate each is).
//!
//! No trigonometric call but one atan2 per leg for theta1 (two more for theta2 and theta3).

pub use crate::chain::Branch;
use crate::chain::{empty_leg, leg_from_actuated, wrist_in, Chain, Knee, LegChain};
use crate::consts::REACH_TOLERANCE;
use crate::error::{PoseError, Reason};
use crate::geometry::{LegFrame, Model};
use crate::limits::{forearm_in_leg_frame, Checks};
use crate::math::{all_finite, atan2_scalar, sqrt, Vec3};

/// Everything the inverse kinematics of one leg computes, without a branch: a failure is in
/// `code` (a [`Reason`] code, 0 for none), and the other fields are then meaningless. The
/// scalar functions below and the batch kernels ([`crate::batch`]) share it, so they give the
/// same bits.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LegRaw {
    /// (cos theta1, sin theta1) times h = |(cx, cz)| (about d^2): theta1 = atan2(cz, cx).
    pub cx: f64,
    pub cz: f64,
    pub cos1: f64,
    pub sin1: f64,
    /// The wrist C_i - A_i in the leg frame.
    pub w: Vec3,
    /// rho = b sin theta3, the forearm's projection on the x_i z_i plane.
    pub rho: f64,
    /// rho sin theta2 and rho cos theta2.
    pub sin2_rho: f64,
    pub cos2_rho: f64,
    /// (64 bits wide, like the float fields, so that vectorised loops computing it need no
    /// narrowing.)
    pub code: u64,
}

/// +1 for knee out, -1 for knee in: the sign of S = d sin(theta1 - atan2(z, x)).
#[inline(always)]
pub(crate) fn knee_sign(knee: Knee) -> f64 {
    match knee {
        Knee::Out => 1.0,
        Knee::In => -1.0,
    }
}

/// `yes` if `cond`, else `no`, by bit masks: both arguments are evaluated.
#[inline(always)]
fn pick(cond: bool, yes: u64, no: u64) -> u64 {
    no ^ ((yes ^ no) & (cond as u64).wrapping_neg())
}

/// The code [`leg_raw`] gives a pose near a reach limit, whose solution it leaves to
/// [`leg_raw_in`] (not a [`Reason`] code: those fit in a byte).
pub(crate) const NEAR_LIMIT: u64 = 0x100;

/// One leg's inverse kinematics (see the module docs) for the batch kernels, branch-free, so
/// that their loops over poses vectorise: the usual path alone. A pose near a reach limit
/// (rare) gets the code [`NEAR_LIMIT`] and meaningless fields; the kernel then solves it
/// again with [`leg_raw_in`], which gives the bits of the scalar functions for every pose.
#[inline(always)]
pub(crate) fn leg_raw(g: &Model, leg: usize, p: Vec3, sign: f64) -> LegRaw {
    let f = g.frame(leg);
    let pl = plane(f, p);
    let mut c = from_rho2(f, &pl, sign);
    c.code = pick(pl.fast, c.code, NEAR_LIMIT);
    finish(&c, f.a)
}

/// One leg's inverse kinematics from the leg's frame, for one pose: a branch picks the way to
/// S (see [`leg_core`]).
#[inline(always)]
pub(crate) fn leg_raw_in(f: &LegFrame, p: Vec3, sign: f64) -> LegRaw {
    finish(&leg_core(f, p, sign), f.a)
}

/// What theta1 needs of one leg's solution (the first half of [`leg_raw_in`]): the wrist,
/// rho^2, K, S, the scaled (cos theta1, sin theta1) = (cx, cz), d^2, |(cx, cz)|^2 and the failure
/// code.
#[derive(Clone, Copy, Debug)]
struct LegCore {
    cx: f64,
    cz: f64,
    w: Vec3,
    rho2: f64,
    k: f64,
    s: f64,
    d2: f64,
    h2: f64,
    code: u64,
}

/// Where S comes from rho^2 alone ([`leg_core`]). With phi the angle between the upper arm and
/// the forearm's projection (0 at the outer reach limit, pi at the inner one), m^2 / (2 a rho)^2
/// = cos^2 phi. The poses taken are those with cos^2 phi < `FAST_OUTER`, a margin to both limits
/// far above the reach tolerance and the rounding of q - m^2 (in f64 and in f32), and with
/// either cos phi > -0.9 (`FAST_INNER` = 0.9^2) or a forearm projection rho >= 2 a. Near the
/// inner limit the factored product is the more accurate only when rho is near a: it computes
/// the small margin d^2 - (a - rho)^2 from small terms. On the poses taken the error of S from
/// q - m^2 is within 3 times the factored product's (about 1 eps (a + rho) at cos phi = -0.9),
/// and below it towards the outer limit: crates/clavel-core/tools/s_accuracy.py measures both,
/// the test `s_accuracy` below asserts it.
pub(crate) const FAST_OUTER: f64 = 1.0 - 1.0 / 4096.0;
pub(crate) const FAST_INNER: f64 = 0.81;

/// The leg-plane quantities both ways to S share.
#[derive(Clone, Copy)]
struct Plane {
    w: Vec3,
    rho2_raw: f64,
    rho2: f64,
    d2: f64,
    k: f64,
    /// m^2 and q = (2 a rho)^2, m = d^2 - a^2 - rho^2 = 2 a rho cos phi.
    m2: f64,
    q: f64,
    /// Whether S comes from q - m^2 (see `FAST_OUTER`).
    fast: bool,
}

#[inline(always)]
fn plane(f: &LegFrame, p: Vec3) -> Plane {
    let (a, b) = (f.a, f.b);
    let w = wrist_in(f, p);
    let [x, y, z] = w;
    // Across y_i: rho^2 = b^2 - y^2 = (b - y)(b + y), clamped within the tolerance.
    let rho2_raw = (b - y) * (b + y);
    let rho2 = rho2_raw.max(0.0);
    let d2 = x * x + z * z;
    let a2 = a * a;
    let k = (d2 + a2 - rho2) * f.inv_2a;
    let m = d2 - a2 - rho2;
    let q = (4.0 * a2) * rho2;
    let m2 = m * m;
    // False when q = 0 (rho clamped) and for a NaN.
    let fast = (m2 < FAST_OUTER * q) & ((m >= 0.0) | (m2 < FAST_INNER * q) | (rho2 >= 4.0 * a2));
    Plane {
        w,
        rho2_raw,
        rho2,
        d2,
        k,
        m2,
        q,
        fast,
    }
}

/// The rest of [`LegCore`] from S: (cx, cz), h2 and the code of the axis test.
#[inline(always)]
fn with_s(pl: &Plane, s: f64, reach_code: u64) -> LegCore {
    let [x, _, z] = pl.w;
    let (k, d2) = (pl.k, pl.d2);
    // (x K - z S, z K + x S) has length d sqrt(K^2 + S^2) = d^2 when no clamp acted.
    let cx = x * k - z * s;
    let cz = z * k + x * s;
    let h2 = cx * cx + cz * cz;
    // The first failure picked by bit masks, without a branch: an `else if` chain leaves the
    // load of the leg's reach inside a branch, which LLVM cannot speculate (the frame is
    // indexed by leg), and the loops over poses then do not vectorise.
    let code = pick(
        reach_code != 0,
        reach_code,
        // On the axis, or so near it that |(cx, cz)|^2 (about d^4) underflows.
        pick(
            (d2 < f64::MIN_POSITIVE) | (h2 < f64::MIN_POSITIVE),
            Reason::WristOnShoulderAxis as u64,
            0,
        ),
    );
    LegCore {
        cx,
        cz,
        w: pl.w,
        rho2: pl.rho2,
        k,
        s,
        d2,
        h2,
        code,
    }
}

/// S^2 (2a)^2 = q - m^2: accurate away from both reach limits (the `fast` poses), where both
/// margins are positive, and it needs no rho (see `FAST_OUTER` for its accuracy).
#[inline(always)]
fn from_rho2(f: &LegFrame, pl: &Plane, sign: f64) -> LegCore {
    with_s(pl, sign * (sqrt(pl.q - pl.m2) * f.inv_2a), 0)
}

/// S from the two margins to the reach limits, computed directly: accurate near the limits
/// (the factored product; near the inner limit the small margin d^2 - (a - rho)^2 is computed
/// from small terms), with the reach tests and their tolerance.
#[inline(always)]
fn from_margins(f: &LegFrame, pl: &Plane, sign: f64) -> LegCore {
    let (a, b) = (f.a, f.b);
    let tol_across = REACH_TOLERANCE * (b * b);
    let tol_plane = REACH_TOLERANCE * (f.reach * f.reach);
    let rho = sqrt(pl.rho2);
    let d2 = pl.d2;
    // Margins to the outer and inner reach limits in the leg plane.
    let outer_raw = (a + rho) * (a + rho) - d2;
    let inner_raw = d2 - (a - rho) * (a - rho);
    let s = sign * (sqrt(outer_raw.max(0.0) * inner_raw.max(0.0)) * f.inv_2a);
    let code = pick(
        pl.rho2_raw < -tol_across,
        Reason::ForearmTooShortAcrossY as u64,
        pick(
            outer_raw < -tol_plane,
            Reason::TooFarInLegPlane as u64,
            pick(inner_raw < -tol_plane, Reason::TooCloseInLegPlane as u64, 0),
        ),
    );
    with_s(pl, s, code)
}

/// [`from_margins`] out of line, for the scalar path's rare poses near a limit. It takes the
/// pose, not the [`Plane`], and recomputes that (the same bits): passing the plane would make
/// the usual path store it in memory before its branch.
#[inline(never)]
#[cold]
fn near_limits(f: &LegFrame, p: Vec3, sign: f64) -> LegCore {
    from_margins(f, &plane(f, p), sign)
}

/// The first half of [`leg_raw_in`]: everything up to theta1 = atan2(cz, cx), for one pose.
/// A branch picks the way to S: the poses near a reach limit are rare, so it is predicted,
/// and the usual path has one square root.
#[inline(always)]
fn leg_core(f: &LegFrame, p: Vec3, sign: f64) -> LegCore {
    let pl = plane(f, p);
    if pl.fast {
        from_rho2(f, &pl, sign)
    } else {
        near_limits(f, p, sign)
    }
}

/// The second half of [`leg_raw_in`]: the unit (cos theta1, sin theta1) and rho (sin, cos)
/// theta2, from [`leg_core`]'s result and the upper arm `a`.
#[inline(always)]
fn finish(c: &LegCore, a: f64) -> LegRaw {
    let inv_h = 1.0 / sqrt(c.h2);
    let q = c.d2 * inv_h;
    LegRaw {
        cx: c.cx,
        cz: c.cz,
        cos1: c.cx * inv_h,
        sin1: c.cz * inv_h,
        w: c.w,
        rho: sqrt(c.rho2),
        sin2_rho: -c.s * q,
        cos2_rho: c.k * q - a,
        code: c.code,
    }
}

/// The error of a failed [`LegRaw`], with the distance by which the leg misses.
#[cold]
fn leg_error(f: &LegFrame, leg: usize, raw: &LegRaw) -> PoseError {
    let (a, b) = (f.a, f.b);
    let [x, y, z] = raw.w;
    let d = sqrt(x * x + z * z);
    let reason = Reason::from_code(raw.code as u8).unwrap_or(Reason::WristOnShoulderAxis);
    let by = match reason {
        Reason::ForearmTooShortAcrossY => y.abs() - b,
        Reason::TooFarInLegPlane => d - (a + raw.rho),
        Reason::TooCloseInLegPlane => (a - raw.rho).abs() - d,
        _ => 0.0,
    };
    PoseError::leg(reason, leg, by)
}

/// The joint limits of one solved leg: 0 or the [`Reason`] code of the first limit it violates,
/// and theta1 as the actuator's range names it (theta1 or theta1 +- 2 pi). `w` is the wrist in the leg frame, `(cos1, sin1)` the arm's direction (as in [`LegRaw`]).
#[inline(always)]
pub(crate) fn limit_code(
    g: &Model,
    leg: usize,
    w: Vec3,
    cos1: f64,
    sin1: f64,
    theta1: f64,
) -> (u64, f64) {
    limit_code_in(g.frame(leg), g.checks(), leg, w, cos1, sin1, theta1)
}

/// [`limit_code`] from the leg's frame and the limits.
#[inline(always)]
fn limit_code_in(
    f: &LegFrame,
    c: &Checks,
    leg: usize,
    w: Vec3,
    cos1: f64,
    sin1: f64,
    theta1: f64,
) -> (u64, f64) {
    match c.actuator_angle(leg, theta1) {
        None => (Reason::ActuatorLimit as u64, theta1),
        Some(t) => {
            let forearm = forearm_in_leg_frame(f, w, cos1, sin1);
            (c.cones(leg, f.inv_b, forearm, cos1, sin1), t)
        }
    }
}

/// The error of a leg that violates a joint limit, with the angle by which it does.
#[cold]
fn limit_error(
    f: &LegFrame,
    c: &Checks,
    leg: usize,
    raw: &LegRaw,
    code: u64,
    theta1: f64,
) -> PoseError {
    let reason = Reason::from_code(code as u8).unwrap_or(Reason::ActuatorLimit);
    let by = match reason {
        Reason::ActuatorLimit => c.actuator_miss(leg, theta1),
        _ => {
            let forearm = forearm_in_leg_frame(f, raw.w, raw.cos1, raw.sin1);
            c.cone_miss(leg, reason, f.inv_b, forearm, raw.cos1, raw.sin1)
        }
    };
    PoseError::leg(reason, leg, by)
}

/// Solves one leg, or names why it cannot be solved: the raw solution and theta1 (radians, in
/// (-pi, pi], or as the actuator's range names it).
#[inline(always)]
fn solve_leg(g: &Model, leg: usize, p: Vec3, knee: Knee) -> Result<(LegRaw, f64), PoseError> {
    solve_leg_in(g.frame(leg), g.checks(), leg, p, knee)
}

/// [`solve_leg`] from the leg's frame and the limits (`leg` indexes `c`).
#[inline(always)]
fn solve_leg_in(
    f: &LegFrame,
    c: &Checks,
    leg: usize,
    p: Vec3,
    knee: Knee,
) -> Result<(LegRaw, f64), PoseError> {
    let raw = leg_raw_in(f, p, knee_sign(knee));
    if raw.code != 0 {
        return Err(leg_error(f, leg, &raw));
    }
    let theta1 = atan2_scalar(raw.cz, raw.cx);
    if !c.active {
        return Ok((raw, theta1));
    }
    match limit_code_in(f, c, leg, raw.w, raw.cos1, raw.sin1, theta1) {
        (0, t) => Ok((raw, t)),
        (code, _) => Err(limit_error(f, c, leg, &raw, code, theta1)),
    }
}

/// One leg's actuated angle theta1 (radians, as [`theta1`] gives it) at platform position `p`
/// (m) with the given knee, from the leg's frame `f` and the limits `c` alone: the entry point
/// for callers that keep the derived frames themselves (the C ABI). [`theta1`], [`leg`] and
/// [`chain`] go through the same code, so the bits are the same. `leg` (0, 1 or 2) selects the
/// leg's entries of `c`; a larger value reads leg 2's.
#[inline(always)]
pub fn leg_theta1(
    f: &LegFrame,
    c: &Checks,
    leg: usize,
    p: Vec3,
    knee: Knee,
) -> Result<f64, PoseError> {
    check_finite(p)?;
    solve_theta1_in(f, c, leg.min(2), p, knee)
}

/// [`solve_leg_in`]'s theta1 alone: the second half of the solution ([`finish`]) is computed
/// only when a joint limit needs it (the same bits).
#[inline(always)]
fn solve_theta1_in(
    f: &LegFrame,
    c: &Checks,
    leg: usize,
    p: Vec3,
    knee: Knee,
) -> Result<f64, PoseError> {
    let core = leg_core(f, p, knee_sign(knee));
    if core.code != 0 {
        return Err(leg_error(f, leg, &finish(&core, f.a)));
    }
    let theta1 = atan2_scalar(core.cz, core.cx);
    if !c.active {
        return Ok(theta1);
    }
    let raw = finish(&core, f.a);
    match limit_code_in(f, c, leg, raw.w, raw.cos1, raw.sin1, theta1) {
        (0, t) => Ok(t),
        (code, _) => Err(limit_error(f, c, leg, &raw, code, theta1)),
    }
}

/// The chain of one leg from its raw solution and theta1.
#[inline(always)]
pub(crate) fn leg_chain(g: &Model, leg: usize, s: &LegRaw, theta1: f64) -> LegChain {
    leg_from_actuated(
        g, leg, theta1, s.cos1, s.sin1, s.w, s.rho, s.sin2_rho, s.cos2_rho,
    )
}

#[inline(always)]
fn check_finite(p: Vec3) -> Result<(), PoseError> {
    if all_finite(&p) {
        Ok(())
    } else {
        Err(PoseError::pose(Reason::NonFiniteInput))
    }
}

/// The actuated angles theta1 (radians, in (-pi, pi], or within the actuator's range when
/// one is set) that place the platform at `p` (m) on `branch`. The first unreachable leg, or
/// the first joint limit violated, is reported.
pub fn theta1(g: &Model, p: Vec3, branch: Branch) -> Result<[f64; 3], PoseError> {
    check_finite(p)?;
    let mut out = [0.0; 3];
    for (leg, t) in out.iter_mut().enumerate() {
        *t = solve_theta1_in(g.frame(leg), g.checks(), leg, p, branch.0[leg])?;
    }
    Ok(out)
}

/// One leg's chain at platform position `p` with the given knee.
pub fn leg(g: &Model, leg: usize, p: Vec3, knee: Knee) -> Result<LegChain, PoseError> {
    check_finite(p)?;
    let (s, theta1) = solve_leg(g, leg, p, knee)?;
    Ok(leg_chain(g, leg, &s, theta1))
}

/// The full chain (theta1, theta2, theta3, elbows, forearm directions) at platform position
/// `p` (m) on `branch`.
pub fn chain(g: &Model, p: Vec3, branch: Branch) -> Result<Chain, PoseError> {
    check_finite(p)?;
    let mut legs = [empty_leg(); 3];
    for (i, out) in legs.iter_mut().enumerate() {
        *out = leg(g, i, p, branch.0[i])?;
    }
    Ok(Chain { p, legs })
}

#[cfg(test)]
mod s_accuracy {
    //! The two ways to S against a reference in double-double arithmetic, from the same rounded
    //! inputs (a, rho^2, d^2): the choice of [`leg_core`] keeps, on every pose it sends to
    //! q - m^2, an error within 3 times the factored product's (plus 2 units of eps (a + rho)),
    //! over legs with rho / a from 0.3 to 5 and cos phi from the outer limit to the inner one.
    use super::*;

    /// a b as an unevaluated sum (exact).
    fn two_prod(a: f64, b: f64) -> (f64, f64) {
        let p = a * b;
        (p, libm::fma(a, b, -p))
    }

    /// a + b as an unevaluated sum (exact).
    fn two_sum(a: f64, b: f64) -> (f64, f64) {
        let s = a + b;
        let v = s - a;
        (s, (a - (s - v)) + (b - v))
    }

    fn dd_add(x: (f64, f64), y: (f64, f64)) -> (f64, f64) {
        let (s, e) = two_sum(x.0, y.0);
        two_sum(s, e + x.1 + y.1)
    }

    fn dd_mul(x: (f64, f64), y: (f64, f64)) -> (f64, f64) {
        let (p, e) = two_prod(x.0, y.0);
        two_sum(p, e + x.0 * y.1 + x.1 * y.0)
    }

    /// S = sqrt(4 a^2 rho^2 - (d^2 - a^2 - rho^2)^2) / (2a), the inputs taken as exact.
    fn s_reference(a: f64, rho2: f64, d2: f64) -> f64 {
        let a2 = two_prod(a, a);
        let m = dd_add(dd_add((d2, 0.0), (-a2.0, -a2.1)), (-rho2, 0.0));
        let q = dd_mul(dd_mul(a2, (4.0, 0.0)), (rho2, 0.0));
        let m2 = dd_mul(m, m);
        let p = dd_add(q, (-m2.0, -m2.1));
        if p.0 <= 0.0 {
            return 0.0;
        }
        // One Newton step on the double-double: within an ulp of the true root.
        let r = sqrt(p.0);
        let (rr, e) = two_prod(r, r);
        let r = r + ((p.0 - rr) - e + p.1) / (2.0 * r);
        r / (2.0 * a)
    }

    fn frame(a: f64, b: f64) -> LegFrame {
        LegFrame {
            x: [1.0, 0.0, 0.0],
            y: [0.0, 1.0, 0.0],
            z: [0.0, 0.0, 1.0],
            shoulder: [0.0; 3],
            offset: [0.0; 3],
            sphere_base: [0.0; 3],
            a,
            b,
            inv_2a: 1.0 / (2.0 * a),
            inv_b: 1.0 / b,
            reach: a + b,
        }
    }

    #[test]
    fn s_from_rho2_is_as_accurate_as_the_factored_product_where_it_is_used() {
        let mut seed = 0x5eed_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let cosines = [
            -0.999_999, -0.9999, -0.999, -0.99, -0.95, -0.9001, -0.9, -0.8999, -0.75, -0.5, 0.0,
            0.5, 0.9, 0.99, 0.999, 0.9998, 0.99987, 0.99988, 0.9999, 0.999_999,
        ];
        let (mut fast_seen, mut margins_seen) = (0, 0);
        for ratio in [
            0.3, 0.5, 0.8, 0.95, 1.0, 1.05, 1.3, 1.7, 1.9, 1.99, 2.01, 2.5, 3.0, 5.0,
        ] {
            for &c in &cosines {
                let (mut worst_fast, mut worst_margins) = (0.0f64, 0.0f64);
                let mut any_fast = false;
                for _ in 0..400 {
                    let a = 0.05 + 0.5 * next();
                    let b = a * (ratio + 0.5 + 2.0 * next());
                    let rho = a * ratio * (1.0 + 0.004 * (next() - 0.5));
                    let y = sqrt(b * b - rho * rho);
                    let cc = (c * (1.0 + 2e-6 * (next() - 0.5))).clamp(-1.0, 1.0);
                    let d = sqrt(a * a + rho * rho + 2.0 * a * rho * cc);
                    let psi = core::f64::consts::TAU * next();
                    let p = [d * libm::cos(psi), y, d * libm::sin(psi)];
                    let f = frame(a, b);
                    let pl = plane(&f, p);
                    let exact = s_reference(a, pl.rho2, pl.d2);
                    let unit = f64::EPSILON * (a + sqrt(pl.rho2));
                    let fast = from_rho2(&f, &pl, 1.0);
                    let margins = from_margins(&f, &pl, 1.0);
                    let chosen = leg_core(&f, p, 1.0);
                    let expected = if pl.fast { fast.s } else { margins.s };
                    assert_eq!(chosen.s.to_bits(), expected.to_bits());
                    worst_margins = worst_margins.max((margins.s - exact).abs() / unit);
                    if pl.fast {
                        any_fast = true;
                        fast_seen += 1;
                        worst_fast = worst_fast.max((fast.s - exact).abs() / unit);
                    } else {
                        margins_seen += 1;
                    }
                }
                if any_fast {
                    assert!(
                        worst_fast <= 3.0 * worst_margins + 2.0,
                        "rho/a {ratio}, cos phi {c}: S from rho^2 errs by {worst_fast:.1} \
                         units, the factored product by {worst_margins:.1}"
                    );
                }
            }
        }
        // Both ways are exercised.
        assert!(
            fast_seen > 50_000 && margins_seen > 10_000,
            "{fast_seen} {margins_seen}"
        );
    }
}
