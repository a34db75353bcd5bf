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
//!   margins to the outer and inner reach limits, computed directly for accuracy.
//!
//! No trigonometric call but one atan2 per leg for theta1 (two more for theta2 and theta3).

pub use crate::chain::Branch;
use crate::chain::{empty_leg, leg_from_actuated, wrist_in, Chain, Knee, LegChain};
use crate::consts::REACH_TOLERANCE;
use crate::error::{PoseError, Reason};
use crate::geometry::{LegFrame, Model};
use crate::limits::{forearm_in_leg_frame, Checks};
use crate::math::{all_finite, atan2, sqrt, Vec3};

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

/// One leg's inverse kinematics (see the module docs), branch-free.
#[inline(always)]
pub(crate) fn leg_raw(g: &Model, leg: usize, p: Vec3, sign: f64) -> LegRaw {
    leg_raw_in(g.frame(leg), p, sign)
}

/// [`leg_raw`] from the leg's frame.
#[inline(always)]
pub(crate) fn leg_raw_in(f: &LegFrame, p: Vec3, sign: f64) -> LegRaw {
    finish(&leg_core(f, p, sign), f.a)
}

/// What theta1 needs of one leg's solution (the first half of [`leg_raw_in`]): the wrist,
/// rho, K, S, the scaled (cos theta1, sin theta1) = (cx, cz), d^2, |(cx, cz)|^2 and the failure
/// code.
#[derive(Clone, Copy, Debug)]
struct LegCore {
    cx: f64,
    cz: f64,
    w: Vec3,
    rho: f64,
    k: f64,
    s: f64,
    d2: f64,
    h2: f64,
    code: u64,
}

/// The first half of [`leg_raw_in`]: everything up to theta1 = atan2(cz, cx).
#[inline(always)]
fn leg_core(f: &LegFrame, p: Vec3, sign: f64) -> LegCore {
    let (a, b) = (f.a, f.b);
    let w = wrist_in(f, p);
    let [x, y, z] = w;
    let tol_across = REACH_TOLERANCE * (b * b);
    let tol_plane = REACH_TOLERANCE * (f.reach * f.reach);
    // Across y_i: rho^2 = b^2 - y^2 = (b - y)(b + y), clamped within the tolerance.
    let rho2_raw = (b - y) * (b + y);
    let rho2 = rho2_raw.max(0.0);
    let rho = sqrt(rho2);
    let d2 = x * x + z * z;
    // Margins to the outer and inner reach limits in the leg plane.
    let outer_raw = (a + rho) * (a + rho) - d2;
    let inner_raw = d2 - (a - rho) * (a - rho);
    let outer = outer_raw.max(0.0);
    let inner = inner_raw.max(0.0);
    let inv_2a = f.inv_2a;
    let k = (d2 + a * a - rho2) * inv_2a;
    let s = sign * (sqrt(outer * inner) * inv_2a);
    // (x K - z S, z K + x S) has length d sqrt(K^2 + S^2) = d^2 when no clamp acted.
    let cx = x * k - z * s;
    let cz = z * k + x * s;
    let h2 = cx * cx + cz * cz;
    // Every test evaluated, then the first failure picked by bit masks, without a branch: an
    // `else if` chain leaves the load of the leg's reach inside a branch, which LLVM cannot
    // speculate (the frame is indexed by leg), and the loops over poses then do not vectorise.
    let code = pick(
        rho2_raw < -tol_across,
        Reason::ForearmTooShortAcrossY as u64,
        pick(
            outer_raw < -tol_plane,
            Reason::TooFarInLegPlane as u64,
            pick(
                inner_raw < -tol_plane,
                Reason::TooCloseInLegPlane as u64,
                // On the axis, or so near it that |(cx, cz)|^2 (about d^4) underflows.
                pick(
                    (d2 < f64::MIN_POSITIVE) | (h2 < f64::MIN_POSITIVE),
                    Reason::WristOnShoulderAxis as u64,
                    0,
                ),
            ),
        ),
    );
    LegCore {
        cx,
        cz,
        w,
        rho,
        k,
        s,
        d2,
        h2,
        code,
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
        rho: c.rho,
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
    let theta1 = atan2(raw.cz, raw.cx);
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
    let theta1 = atan2(core.cz, core.cx);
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
