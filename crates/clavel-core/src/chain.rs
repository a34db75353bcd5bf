//! The closed chain of a pose: actuated and passive angles of every leg, elbow positions and
//! forearm directions, from which the Jacobians and the classification are read.

use crate::error::{PoseError, Reason};
use crate::geometry::{LegFrame, Model};
use crate::math::{add, atan2, cos, dot, norm, scale, sin, sqrt, Vec3};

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

/// Below `PROJECTION_EPS * b` the forearm's projection on the x_i z_i plane is taken as zero:
/// theta3 is 0 or pi, theta2 is undefined and reported as 0.
pub const PROJECTION_EPS: f64 = 1e-12;

/// Working mode of one leg, the sign of theta2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Knee {
    /// Knee out, theta2 in (-pi, 0): the elbow lies outside the line from shoulder to wrist.
    /// The usual working mode.
    Out,
    /// Knee in, theta2 in (0, pi).
    In,
}

/// One leg of a pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegChain {
    /// Actuated angle theta1_i, radians in (-pi, pi], from x_i toward z.
    pub theta1: f64,
    /// Passive angle theta2_i, radians in (-pi, pi]: upper arm to the forearm's projection on
    /// the x_i z_i plane. 0 where undefined (`sin_theta3 == 0`).
    pub theta2: f64,
    /// Passive angle theta3_i, radians in [0, pi]: y_i to the forearm.
    pub theta3: f64,
    /// sin theta2_i (0 where theta2 is undefined).
    pub sin_theta2: f64,
    /// sin theta3_i >= 0.
    pub sin_theta3: f64,
    /// sin(theta1_i + theta2_i): the forearm's projection's elevation (0 where undefined).
    pub sin_theta12: f64,
    /// Whether theta2 is defined (the forearm is not along y_i).
    pub theta2_defined: bool,
    /// The working mode, the sign of sin theta2 (`Out` on the boundary theta2 = 0 or pi).
    pub knee: Knee,
    /// Elbow B_i in the base frame, m.
    pub elbow: Vec3,
    /// Unit vector of the forearm, (C_i - B_i) / b, base frame: row i of J_p (eq. 10, 14).
    pub forearm_dir: Vec3,
    /// a sin theta2_i sin theta3_i = forearm_dir . dB_i/dtheta1_i, metres: entry i of J_theta
    /// (eq. 15, with the sign of erratum 2).
    pub inverse_jacobian: f64,
}

/// Every leg of a pose, and the platform position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain {
    /// Platform centre P, base frame, m.
    pub p: Vec3,
    /// The three legs, in leg order.
    pub legs: [LegChain; 3],
}

impl Chain {
    /// The actuated angles theta1, radians.
    pub fn theta1(&self) -> [f64; 3] {
        self.legs.map(|l| l.theta1)
    }
    /// The passive angles theta2, radians.
    pub fn theta2(&self) -> [f64; 3] {
        self.legs.map(|l| l.theta2)
    }
    /// The passive angles theta3, radians.
    pub fn theta3(&self) -> [f64; 3] {
        self.legs.map(|l| l.theta3)
    }
    /// The working mode of every leg.
    pub fn branch(&self) -> Branch {
        Branch(self.legs.map(|l| l.knee))
    }
}

/// The wrist C_i relative to the shoulder A_i in the leg frame (x_i, y_i, z_i):
/// `C_i - A_i = p + c_i - A_i` (eq. 4 and 21; the paper's robot: p + (r - R) u_i).
#[inline(always)]
pub(crate) fn wrist_in_leg_frame(g: &Model, leg: usize, p: Vec3) -> Vec3 {
    wrist_in(g.frame(leg), p)
}

/// [`wrist_in_leg_frame`] from the leg's frame.
#[inline(always)]
pub(crate) fn wrist_in(f: &LegFrame, p: Vec3) -> Vec3 {
    [
        dot(p, f.x) + f.offset[0],
        dot(p, f.y) + f.offset[1],
        dot(p, f.z) + f.offset[2],
    ]
}

/// Builds one leg from its actuated angle (as cos, sin) and its wrist `w = C_i - A_i` in the leg
/// frame. `sin2_rho` and `cos2_rho` are rho sin theta2 and rho cos theta2, rho = b sin theta3
/// (the forearm's projection on the x_i z_i plane), when the caller has them more accurately
/// than the differences below give them (the inverse kinematics does).
#[allow(clippy::too_many_arguments)]
pub(crate) fn leg_from_actuated(
    g: &Model,
    leg: usize,
    theta1: f64,
    cos1: f64,
    sin1: f64,
    w: Vec3,
    rho: f64,
    sin2_rho: f64,
    cos2_rho: f64,
) -> LegChain {
    let f = g.frame(leg);
    let (a, b) = (f.a, f.b);
    // The forearm's z_i component in the leg frame: w_z - a sin theta1.
    let fz = w[2] - a * sin1;
    let forearm_dir = forearm_direction(g, leg, w, cos1, sin1);
    // B_i = A_i + a (cos theta1 x_i + sin theta1 z_i).
    let elbow = add(f.shoulder, add(scale(a * cos1, f.x), scale(a * sin1, f.z)));
    let theta2_defined = rho > PROJECTION_EPS * b;
    let (theta2, sin_theta2, sin_theta12) = if theta2_defined {
        (atan2(sin2_rho, cos2_rho), sin2_rho / rho, fz / rho)
    } else {
        (0.0, 0.0, 0.0)
    };
    LegChain {
        theta1,
        theta2,
        theta3: atan2(rho, w[1]),
        sin_theta2,
        sin_theta3: rho / b,
        sin_theta12,
        theta2_defined,
        knee: if sin2_rho > 0.0 { Knee::In } else { Knee::Out },
        elbow,
        forearm_dir,
        inverse_jacobian: inverse_jacobian(g, leg, sin2_rho),
    }
}

/// The unit vector of forearm i, (C_i - B_i) / b in the base frame, from the wrist `w` in the
/// leg frame and the actuated angle (as cos, sin): row i of J_p.
#[inline(always)]
pub(crate) fn forearm_direction(g: &Model, leg: usize, w: Vec3, cos1: f64, sin1: f64) -> Vec3 {
    let f = g.frame(leg);
    // Forearm B_i C_i in the leg frame: w - a (cos theta1, 0, sin theta1).
    let fx = w[0] - f.a * cos1;
    let fy = w[1];
    let fz = w[2] - f.a * sin1;
    let inv_b = f.inv_b;
    [
        inv_b * (fx * f.x[0] + fy * f.y[0] + fz * f.z[0]),
        inv_b * (fx * f.x[1] + fy * f.y[1] + fz * f.z[1]),
        inv_b * (fx * f.x[2] + fy * f.y[2] + fz * f.z[2]),
    ]
}

/// J_theta_ii = b_hat . a (-sin theta1 x_i + cos theta1 z_i) = (a / b) rho sin theta2 (m), from
/// rho sin theta2.
#[inline(always)]
pub(crate) fn inverse_jacobian(g: &Model, leg: usize, sin2_rho: f64) -> f64 {
    let f = g.frame(leg);
    f.a * sin2_rho * f.inv_b
}

/// The leg's measure |sin theta2 sin theta3| of the distance to an inverse singularity, from
/// J_theta_ii.
#[inline(always)]
pub(crate) fn leg_measure(g: &Model, leg: usize, inverse_jacobian: f64) -> f64 {
    leg_measure_of(g.frame(leg).a, inverse_jacobian)
}

/// |J_theta_ii| / a_i = |sin theta2 sin theta3|, from the upper arm `a` (m) and J_theta_ii (m):
/// the one expression [`leg_measure`] and [`crate::Jacobians::leg_measures`] share (the same bits).
#[inline(always)]
pub(crate) fn leg_measure_of(a: f64, inverse_jacobian: f64) -> f64 {
    (inverse_jacobian * (1.0 / a)).abs()
}

/// The chain of a pose given both its actuated angles and its platform position, e.g. from the
/// direct kinematics. Fails with [`Reason::InconsistentPose`] when a leg's loop does not close,
/// `| |C_i - B_i| - b | > 1e-9 (a + b)`.
pub fn from_actuated_and_position(
    g: &Model,
    theta1: [f64; 3],
    p: Vec3,
) -> Result<Chain, PoseError> {
    if !crate::math::all_finite(&theta1) || !crate::math::all_finite(&p) {
        return Err(PoseError::pose(Reason::NonFiniteInput));
    }
    let mut legs = [empty_leg(); 3];
    for (leg, out) in legs.iter_mut().enumerate() {
        let (a, b) = (g.frame(leg).a, g.frame(leg).b);
        let (cos1, sin1) = (cos(theta1[leg]), sin(theta1[leg]));
        let w = wrist_in_leg_frame(g, leg, p);
        let fx = w[0] - a * cos1;
        let fz = w[2] - a * sin1;
        let len = norm([fx, w[1], fz]);
        if (len - b).abs() > 1e-9 * g.reach() {
            return Err(PoseError::leg(
                Reason::InconsistentPose,
                leg,
                (len - b).abs(),
            ));
        }
        let rho = sqrt(fx * fx + fz * fz);
        // rho sin theta2 = (cos1, sin1) x (fx, fz); rho cos theta2 = (cos1, sin1) . (fx, fz).
        let s2 = cos1 * fz - sin1 * fx;
        let c2 = cos1 * fx + sin1 * fz;
        // With an actuator range, the angle is named as the range names it.
        let wrapped = wrap_angle(theta1[leg]);
        let t = g.checks().actuator_angle(leg, wrapped).unwrap_or(wrapped);
        *out = leg_from_actuated(g, leg, t, cos1, sin1, w, rho, s2, c2);
    }
    Ok(Chain { p, legs })
}

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(x: f64) -> f64 {
    let wrapped = atan2(sin(x), cos(x));
    // atan2 gives [-pi, pi]; move -pi to pi.
    if wrapped <= -core::f64::consts::PI {
        core::f64::consts::PI
    } else {
        wrapped
    }
}

pub(crate) const fn empty_leg() -> LegChain {
    LegChain {
        theta1: 0.0,
        theta2: 0.0,
        theta3: 0.0,
        sin_theta2: 0.0,
        sin_theta3: 0.0,
        sin_theta12: 0.0,
        theta2_defined: false,
        knee: Knee::Out,
        elbow: [0.0; 3],
        forearm_dir: [0.0; 3],
        inverse_jacobian: 0.0,
    }
}
