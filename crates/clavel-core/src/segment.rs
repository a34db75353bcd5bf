//! The joint rates and accelerations along a straight move, and the largest feed rate that
//! keeps them within given limits (what a firmware's move planner asks before a move).
//!
//! Along the line p(s) = p0 + s u (u a unit vector, s arc length) leg i's loop
//! |C_i - B_i(theta1_i)|^2 = b_i^2, with f = C_i - B_i, gives
//!   f . (u - B' theta') = 0,                      so theta' = (f . u) / (f . B'),
//! and once more, with B'' = -(B_i - A_i) (the arm turns on a circle about A_i),
//!   |u - B' theta'|^2 + f . (B_i - A_i) theta'^2 - (f . B') theta'' = 0,
//! where B' = dB_i/dtheta1 = a_i (-sin theta1 x_i + cos theta1 z_i) and f . B' = b_i J_theta_ii
//! (J_theta_ii = a_i sin theta2_i sin theta3_i, eq. 15). theta' is row i of J_theta^-1 J_p
//! applied to u (eq. 13). At a constant feed rate v the joint rate is theta' v and the joint
//! acceleration theta'' v^2.
//!
//! [`segment_speed`] samples the move at [`SEGMENT_SAMPLES`] + 1 evenly spaced points (the ends
//! included) and, per interval between two samples, bounds |theta'| by the larger sampled
//! value plus half a step times the larger sampled |theta''|, and |theta''| by the larger
//! sampled value. It is exact at the samples and a first-order bound between them, not a
//! certificate: a move that leaves the workspace or nears a singularity between two samples
//! is caught only by the envelope ([`crate::envelope`]), which a planner checks first.

use crate::chain::{Branch, Chain};
use crate::error::{PoseError, Reason};
use crate::geometry::Model;
use crate::ik;
use crate::math::{dot, norm, scale, sub, Vec3};

/// The number of intervals [`segment_speed`] divides a move into (it samples one more point).
pub const SEGMENT_SAMPLES: usize = 32;

/// theta1' and theta1'' (per unit length along `u`, a unit vector) of every leg of `chain`:
/// 1/m and 1/m^2 in the robot's unit. `Err` ([`Reason::SingularJacobian`]) where J_theta is
/// singular.
pub fn joint_derivatives(
    g: &Model,
    chain: &Chain,
    u: Vec3,
) -> Result<([f64; 3], [f64; 3]), PoseError> {
    let mut d1 = [0.0; 3];
    let mut d2 = [0.0; 3];
    for (i, leg) in chain.legs.iter().enumerate() {
        let f = g.frame(i);
        // f . B' = b J_theta_ii.
        let fb = f.b * leg.inverse_jacobian;
        if fb.abs() <= 4.0 * f64::EPSILON * f.a * f.b || !fb.is_finite() {
            return Err(PoseError::leg(Reason::SingularJacobian, i, 0.0));
        }
        let fv = scale(f.b, leg.forearm_dir);
        // The arm e = B - A = a (cos x + sin z) and its derivative B' = a (-sin x + cos z).
        let e = sub(leg.elbow, f.shoulder);
        let (ex, ez) = (dot(e, f.x), dot(e, f.z));
        let db = sub(scale(ex, f.z), scale(ez, f.x));
        let t1 = dot(fv, u) / fb;
        let w = sub(u, scale(t1, db));
        let t2 = (dot(w, w) + dot(fv, e) * t1 * t1) / fb;
        d1[i] = t1;
        d2[i] = t2;
    }
    Ok((d1, d2))
}

/// The largest feed rate (robot length unit per second) along the straight move from `p0` to
/// `p1` on `branch` that keeps every joint rate |theta1_i'| v within `max_rate[i]` (rad/s)
/// and every joint acceleration |theta1_i''| v^2 within `max_accel[i]` (rad/s^2), by the
/// sampled bound of the module docs. A limit of `f64::INFINITY` is no limit; the result is
/// `f64::MAX` when no limit binds.
///
/// Errors: an unreachable sample or a joint limit (the first sample's reason, as
/// [`ik::chain`] gives it), [`Reason::SingularJacobian`] at a sample where J_theta is
/// singular, [`Reason::NonFiniteInput`] for non-finite ends, a zero-length move, or a limit
/// that is not positive (NaN, zero or negative).
pub fn segment_speed(
    g: &Model,
    p0: Vec3,
    p1: Vec3,
    max_rate: [f64; 3],
    max_accel: [f64; 3],
    branch: Branch,
) -> Result<f64, PoseError> {
    let bad = || PoseError::pose(Reason::NonFiniteInput);
    if !crate::math::all_finite(&p0) || !crate::math::all_finite(&p1) {
        return Err(bad());
    }
    if max_rate
        .iter()
        .chain(max_accel.iter())
        .any(|x| x.is_nan() || *x <= 0.0)
    {
        return Err(bad());
    }
    let d = sub(p1, p0);
    let length = norm(d);
    if !(length > 0.0 && length.is_finite()) {
        return Err(bad());
    }
    let u = scale(1.0 / length, d);
    let h = length / SEGMENT_SAMPLES as f64;
    let at = |k: usize| {
        let s = k as f64 / SEGMENT_SAMPLES as f64;
        [p0[0] + s * d[0], p0[1] + s * d[1], p0[2] + s * d[2]]
    };
    let sample = |k: usize| -> Result<([f64; 3], [f64; 3]), PoseError> {
        let p = if k == SEGMENT_SAMPLES { p1 } else { at(k) };
        let chain = ik::chain(g, p, branch)?;
        joint_derivatives(g, &chain, u)
    };
    let mut speed = f64::INFINITY;
    let mut prev = sample(0)?;
    for k in 1..=SEGMENT_SAMPLES {
        let next = sample(k)?;
        for i in 0..3 {
            let acc = prev.1[i].abs().max(next.1[i].abs());
            let rate = prev.0[i].abs().max(next.0[i].abs()) + 0.5 * h * acc;
            if rate > 0.0 {
                speed = speed.min(max_rate[i] / rate);
            }
            if acc > 0.0 {
                speed = speed.min(crate::math::sqrt(max_accel[i] / acc));
            }
        }
        prev = next;
    }
    Ok(if speed.is_finite() { speed } else { f64::MAX })
}
