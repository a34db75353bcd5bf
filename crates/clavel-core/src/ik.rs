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

use crate::chain::{empty_leg, leg_from_actuated, wrist_in_leg_frame, Chain, Knee, LegChain};
use crate::error::{PoseError, Reason};
use crate::geometry::Geometry;
use crate::math::{all_finite, atan2, sqrt, Vec3};
use crate::REACH_TOLERANCE;

/// The working mode of each leg. Index form: bit i set means leg i is knee in, so
/// `Branch::OUT` is 0 and `Branch::IN` is 7.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Branch(pub [Knee; 3]);

impl Branch {
    /// Every leg knee out: the usual working mode, and the default.
    pub const OUT: Branch = Branch([Knee::Out; 3]);
    /// Every leg knee in.
    pub const IN: Branch = Branch([Knee::In; 3]);

    /// The branch with this index (0 to 7), bit i set for leg i knee in.
    pub fn from_index(index: u8) -> Option<Branch> {
        if index > 7 {
            return None;
        }
        let knee = |i: u8| {
            if index >> i & 1 == 1 {
                Knee::In
            } else {
                Knee::Out
            }
        };
        Some(Branch([knee(0), knee(1), knee(2)]))
    }

    /// The index of this branch, 0 to 7.
    pub fn index(self) -> u8 {
        self.0
            .iter()
            .enumerate()
            .map(|(i, k)| if *k == Knee::In { 1u8 << i } else { 0 })
            .sum()
    }
}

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

/// One leg's inverse kinematics (see the module docs), branch-free.
#[inline(always)]
pub(crate) fn leg_raw(g: &Geometry, leg: usize, p: Vec3, sign: f64) -> LegRaw {
    let a = g.upper_arm();
    let b = g.forearm();
    let w = wrist_in_leg_frame(g, leg, p);
    let [x, y, z] = w;
    let tol_across = REACH_TOLERANCE * (b * b);
    let tol_plane = REACH_TOLERANCE * (g.reach() * g.reach());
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
    let inv_2a = g.inverse_double_upper_arm();
    let k = (d2 + a * a - rho2) * inv_2a;
    let s = sign * (sqrt(outer * inner) * inv_2a);
    // (x K - z S, z K + x S) has length d sqrt(K^2 + S^2) = d^2 when no clamp acted.
    let cx = x * k - z * s;
    let cz = z * k + x * s;
    let inv_h = 1.0 / sqrt(cx * cx + cz * cz);
    let q = d2 * inv_h;
    let code = if rho2_raw < -tol_across {
        Reason::ForearmTooShortAcrossY as u64
    } else if outer_raw < -tol_plane {
        Reason::TooFarInLegPlane as u64
    } else if inner_raw < -tol_plane {
        Reason::TooCloseInLegPlane as u64
    } else if d2 < f64::MIN_POSITIVE {
        Reason::WristOnShoulderAxis as u64
    } else {
        0
    };
    LegRaw {
        cx,
        cz,
        cos1: cx * inv_h,
        sin1: cz * inv_h,
        w,
        rho,
        sin2_rho: -s * q,
        cos2_rho: k * q - a,
        code,
    }
}

/// The error of a failed [`LegRaw`], with the distance by which the leg misses.
#[cold]
fn leg_error(g: &Geometry, leg: usize, raw: &LegRaw) -> PoseError {
    let (a, b) = (g.upper_arm(), g.forearm());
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

/// Solves one leg, or names why it cannot be solved.
#[inline]
fn solve_leg(g: &Geometry, leg: usize, p: Vec3, knee: Knee) -> Result<LegRaw, PoseError> {
    let raw = leg_raw(g, leg, p, knee_sign(knee));
    if raw.code == 0 {
        Ok(raw)
    } else {
        Err(leg_error(g, leg, &raw))
    }
}

/// The chain of one leg from its raw solution.
#[inline(always)]
pub(crate) fn leg_chain(g: &Geometry, leg: usize, s: &LegRaw) -> LegChain {
    leg_from_actuated(
        g,
        leg,
        atan2(s.cz, s.cx),
        s.cos1,
        s.sin1,
        s.w,
        s.rho,
        s.sin2_rho,
        s.cos2_rho,
    )
}

fn check_finite(p: Vec3) -> Result<(), PoseError> {
    if all_finite(&p) {
        Ok(())
    } else {
        Err(PoseError::pose(Reason::NonFiniteInput))
    }
}

/// The actuated angles theta1 (radians, in (-pi, pi]) that place the platform at `p` (m) on
/// `branch`. The first unreachable leg is reported.
pub fn theta1(g: &Geometry, p: Vec3, branch: Branch) -> Result<[f64; 3], PoseError> {
    check_finite(p)?;
    let mut out = [0.0; 3];
    for (leg, t) in out.iter_mut().enumerate() {
        let s = solve_leg(g, leg, p, branch.0[leg])?;
        *t = atan2(s.cz, s.cx);
    }
    Ok(out)
}

/// One leg's chain at platform position `p` with the given knee.
pub fn leg(g: &Geometry, leg: usize, p: Vec3, knee: Knee) -> Result<LegChain, PoseError> {
    check_finite(p)?;
    let s = solve_leg(g, leg, p, knee)?;
    Ok(leg_chain(g, leg, &s))
}

/// The full chain (theta1, theta2, theta3, elbows, forearm directions) at platform position
/// `p` (m) on `branch`.
pub fn chain(g: &Geometry, p: Vec3, branch: Branch) -> Result<Chain, PoseError> {
    check_finite(p)?;
    let mut legs = [empty_leg(); 3];
    for (i, out) in legs.iter_mut().enumerate() {
        *out = leg(g, i, p, branch.0[i])?;
    }
    Ok(Chain { p, legs })
}
