//! Direct kinematics from the actuated angles alone.
//!
//! Moving each elbow B_i toward the centre by the platform radius turns the Delta into three
//! spheres of radius b centred at S_i = B_i - r u_i = (R - r + a cos theta1_i) u_i +
//! a sin theta1_i z, which all pass through the platform centre P (erratum 5:
//! the paper's eq. (29) is not this; it is [`crate::tripod`]). Their two common points are
//! the two assembly modes.

use crate::chain::{self, Chain};
use crate::error::{PoseError, Reason};
use crate::geometry::Geometry;
use crate::math::{add, all_finite, cross, dot, scale, sin_cos, sqrt, sub, Vec3};
use crate::REACH_TOLERANCE;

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
pub fn sphere_centres(g: &Geometry, theta1: [f64; 3]) -> [Vec3; 3] {
    let mut s = [[0.0; 3]; 3];
    for (leg, c) in s.iter_mut().enumerate() {
        let (sin1, cos1) = sin_cos(theta1[leg]);
        *c = sphere_centre(g, leg, cos1, sin1);
    }
    s
}

/// S_i = (R - r + a cos theta1) u_i + a sin theta1 z.
#[inline(always)]
pub(crate) fn sphere_centre(g: &Geometry, leg: usize, cos1: f64, sin1: f64) -> Vec3 {
    let (u, _) = g.leg_axes(leg);
    let radial = g.base_radius() - g.platform_radius() + g.upper_arm() * cos1;
    add(scale(radial, u), [0.0, 0.0, g.upper_arm() * sin1])
}

/// The intersection of three spheres of equal radius: the circumcentre of the centres'
/// triangle, the upward unit normal of its plane, the distance of the two solutions from that
/// plane, and a failure code (0, or a [`Reason`] code; the rest is then meaningless).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Intersection {
    pub circumcentre: Vec3,
    pub normal: Vec3,
    pub height: f64,
    /// |circumcentre - S_1|^2, for the distance by which the spheres miss.
    pub circumradius2: f64,
    pub code: u8,
}

/// Circumcentre relative to S_1: (|e1|^2 (e2 x n) + |e2|^2 (n x e1)) / (2 |n|^2), with
/// e1 = S_2 - S_1, e2 = S_3 - S_1, n = e1 x e2; height^2 = radius^2 - |circumcentre - S_1|^2,
/// clamped to 0 within the reach tolerance. Branch-free.
#[inline(always)]
pub(crate) fn intersect(centres: [Vec3; 3], radius: f64) -> Intersection {
    let [s1, s2, s3] = centres;
    let e1 = sub(s2, s1);
    let e2 = sub(s3, s1);
    let n = cross(e1, e2);
    let n2 = dot(n, n);
    let size2 = dot(e1, e1).max(dot(e2, e2));
    let rel = scale(
        1.0 / (2.0 * n2),
        add(
            scale(dot(e1, e1), cross(e2, n)),
            scale(dot(e2, e2), cross(n, e1)),
        ),
    );
    let r2 = dot(rel, rel);
    let h2_raw = radius * radius - r2;
    let up = if n[2] < 0.0 { -1.0 } else { 1.0 };
    let code = if n2 <= 1e-28 * size2 * size2 || n2.is_nan() {
        Reason::CollinearSphereCentres as u8
    } else if h2_raw < -REACH_TOLERANCE * (radius * radius) {
        Reason::ForearmsCannotMeet as u8
    } else {
        0
    };
    Intersection {
        circumcentre: add(s1, rel),
        normal: scale(up / sqrt(n2), n),
        height: sqrt(h2_raw.max(0.0)),
        circumradius2: r2,
        code,
    }
}

/// The platform position of an intersection in the given mode.
#[inline(always)]
pub(crate) fn solution(x: &Intersection, assembly: Assembly) -> Vec3 {
    let h = match assembly {
        Assembly::Below => -x.height,
        Assembly::Above => x.height,
    };
    add(x.circumcentre, scale(h, x.normal))
}

fn intersection(g: &Geometry, theta1: [f64; 3]) -> Result<Intersection, PoseError> {
    check_finite(theta1)?;
    let x = intersect(sphere_centres(g, theta1), g.forearm());
    match Reason::from_code(x.code) {
        None => Ok(x),
        Some(Reason::ForearmsCannotMeet) => Err(PoseError {
            reason: Reason::ForearmsCannotMeet,
            leg: None,
            by: sqrt(x.circumradius2) - g.forearm(),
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
/// mode.
pub fn position(g: &Geometry, theta1: [f64; 3], assembly: Assembly) -> Result<Vec3, PoseError> {
    Ok(solution(&intersection(g, theta1)?, assembly))
}

/// The full chain (platform position and passive angles) for actuated angles `theta1`.
pub fn chain(g: &Geometry, theta1: [f64; 3], assembly: Assembly) -> Result<Chain, PoseError> {
    let p = position(g, theta1, assembly)?;
    chain::from_actuated_and_position(g, theta1, p)
}

/// The assembly mode in which the platform position `p` lies for actuated angles `theta1`
/// (`Below` when p is on the plane of the sphere centres, where the two modes meet).
pub fn assembly_of(g: &Geometry, theta1: [f64; 3], p: Vec3) -> Result<Assembly, PoseError> {
    let x = intersection(g, theta1)?;
    if !all_finite(&p) {
        return Err(PoseError::pose(Reason::NonFiniteInput));
    }
    Ok(if dot(sub(p, x.circumcentre), x.normal) > 0.0 {
        Assembly::Above
    } else {
        Assembly::Below
    })
}
