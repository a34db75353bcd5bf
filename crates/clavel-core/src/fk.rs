//! Direct kinematics from the actuated angles alone.
//!
//! Moving each elbow B_i by minus its platform joint c_i turns the Delta into three spheres of
//! radii b_i centred at S_i = B_i - c_i = A_i - c_i + a_i (cos theta1_i x_i + sin theta1_i z_i),
//! which all pass through the platform centre P (for the paper's robot S_i = (R - r +
//! a cos theta1_i) u_i + a sin theta1_i z; erratum 5: the paper's eq. (29) is not this; it is
//! [`crate::tripod`]). Their two common points ([`crate::spheres`]) are the two assembly modes.

use crate::chain::{self, Chain};
use crate::error::{PoseError, Reason};
use crate::geometry::Model;
use crate::limits::forearm_in_leg_frame;
use crate::math::{add, all_finite, dot, scale, sin_cos, sqrt, sub, Vec3};
pub(crate) use crate::spheres::{intersect, Intersection};

/// Which of the two direct-kinematics solutions: on which side of the plane through the three
/// sphere centres the platform lies, that plane's normal oriented upward (n_z > 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Assembly {
    /// Below the plane of the sphere centres: the usual mode, and the default.
    Below,
    /// Above it.
    Above,
}

/// The sphere centres S_i for actuated angles `theta1`.
#[inline(always)]
pub fn sphere_centres(g: &Model, theta1: [f64; 3]) -> [Vec3; 3] {
    let mut s = [[0.0; 3]; 3];
    for (leg, c) in s.iter_mut().enumerate() {
        let (sin1, cos1) = sin_cos(theta1[leg]);
        *c = g.sphere_centre(leg, cos1, sin1);
    }
    s
}

/// The platform position of an intersection in the given mode.
#[inline(always)]
pub(crate) fn solution(x: &Intersection, assembly: Assembly) -> Vec3 {
    let h = match assembly {
        Assembly::Below => -x.height,
        Assembly::Above => x.height,
    };
    add(x.foot, scale(h, x.normal))
}

fn intersection(g: &Model, theta1: [f64; 3]) -> Result<Intersection, PoseError> {
    check_finite(theta1)?;
    let x = intersect(sphere_centres(g, theta1), g.forearms());
    match Reason::from_code(x.code) {
        None => Ok(x),
        Some(Reason::ForearmsCannotMeet) => Err(PoseError {
            reason: Reason::ForearmsCannotMeet,
            leg: None,
            by: sqrt(x.foot_distance2) - g.frame(0).b,
        }),
        Some(reason) => Err(PoseError::pose(reason)),
    }
}

fn check_finite(theta1: [f64; 3]) -> Result<(), PoseError> {
    if all_finite(&theta1) {
        Ok(())
    } else {
        Err(PoseError::pose(Reason::NonFiniteInput))
    }
}

/// The platform position p (m) for actuated angles `theta1` (radians) in the given assembly
/// mode. With joint limits, the first one violated is reported.
pub fn position(g: &Model, theta1: [f64; 3], assembly: Assembly) -> Result<Vec3, PoseError> {
    let p = solution(&intersection(g, theta1)?, assembly);
    if g.checks().active {
        check_limits(g, theta1, p)?;
    }
    Ok(p)
}

/// The joint limits at a pose of the direct kinematics: 0 or the [`Reason`] code of the first
/// limit violated, and the leg (legs in order; per leg the actuator, the elbow cone, the platform
/// cone, as the inverse kinematics). The actuated angles are absolute (not taken modulo 2 pi).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(crate) fn limit_code(g: &Model, theta1: [f64; 3], p: Vec3) -> (u64, usize) {
    let c = g.checks();
    // Leg by leg, as the inverse kinematics checks them: the actuator, then the cones.
    for leg in 0..3 {
        let [lo, hi] = c.actuator[leg];
        if !(theta1[leg] >= lo && theta1[leg] <= hi) {
            return (Reason::ActuatorLimit as u64, leg);
        }
        let f = g.frame(leg);
        let (sin1, cos1) = sin_cos(theta1[leg]);
        let forearm = forearm_in_leg_frame(f, chain::wrist_in_leg_frame(g, leg, p), cos1, sin1);
        let code = c.cones(leg, f.inv_b, forearm, cos1, sin1);
        if code != 0 {
            return (code, leg);
        }
    }
    (0, 0)
}

fn check_limits(g: &Model, theta1: [f64; 3], p: Vec3) -> Result<(), PoseError> {
    let (code, leg) = limit_code(g, theta1, p);
    if code == 0 {
        return Ok(());
    }
    let reason = Reason::from_code(code as u8).unwrap_or(Reason::ActuatorLimit);
    let c = g.checks();
    let by = match reason {
        Reason::ActuatorLimit => {
            let [lo, hi] = c.actuator[leg];
            (lo - theta1[leg]).max(theta1[leg] - hi)
        }
        _ => {
            let f = g.frame(leg);
            let (sin1, cos1) = sin_cos(theta1[leg]);
            let forearm = forearm_in_leg_frame(f, chain::wrist_in_leg_frame(g, leg, p), cos1, sin1);
            c.cone_miss(leg, reason, f.inv_b, forearm, cos1, sin1)
        }
    };
    Err(PoseError::leg(reason, leg, by))
}

/// The full chain (platform position and passive angles) for actuated angles `theta1`.
pub fn chain(g: &Model, theta1: [f64; 3], assembly: Assembly) -> Result<Chain, PoseError> {
    let p = position(g, theta1, assembly)?;
    chain::from_actuated_and_position(g, theta1, p)
}

/// The assembly mode in which the platform position `p` lies for actuated angles `theta1`
/// (`Below` when p is on the plane of the sphere centres, where the two modes meet).
pub fn assembly_of(g: &Model, theta1: [f64; 3], p: Vec3) -> Result<Assembly, PoseError> {
    let x = intersection(g, theta1)?;
    if !all_finite(&p) {
        return Err(PoseError::pose(Reason::NonFiniteInput));
    }
    Ok(if dot(sub(p, x.foot), x.normal) > 0.0 {
        Assembly::Above
    } else {
        Assembly::Below
    })
}
