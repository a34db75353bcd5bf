//! The common points of three spheres of any radii: the geometric primitive of the direct
//! kinematics ([`crate::fk`]), kept apart so that the model ([`crate::geometry`]) can check that
//! a robot assembles without depending on the algorithms.

use crate::consts::REACH_TOLERANCE;
use crate::error::Reason;
use crate::math::{add, cross, dot, scale, sqrt, sub, Vec3};

/// The intersection of three spheres: the foot of the two solutions in the plane of the
/// centres, the upward unit normal of that plane, the distance of the two solutions from it,
/// and a failure code (0, or a [`Reason`] code; the rest is then meaningless).
#[derive(Clone, Copy, Debug)]
pub struct Intersection {
    /// The point of the centres' plane on the line through the two solutions.
    pub foot: Vec3,
    /// The unit normal of the centres' plane, oriented upward (n_z >= 0).
    pub normal: Vec3,
    /// The distance of either solution from the plane.
    pub height: f64,
    /// |foot - S_1|^2, for the distance by which the spheres miss.
    pub foot_distance2: f64,
    /// 0, or the [`Reason`] code of the failure.
    pub code: u8,
}

/// With e1 = S_2 - S_1, e2 = S_3 - S_1, n = e1 x e2, the foot relative to S_1 is the point q of
/// the plane with 2 q . e1 = |e1|^2 + r1^2 - r2^2 and 2 q . e2 = |e2|^2 + r1^2 - r3^2:
/// q = (alpha (e2 x n) + beta (n x e1)) / (2 |n|^2) (for equal radii, the circumcentre of the
/// centres); height^2 = r1^2 - |q|^2, clamped to 0 within the reach tolerance. Branch-free.
#[inline(always)]
pub fn intersect(centres: [Vec3; 3], radii: [f64; 3]) -> Intersection {
    let [s1, s2, s3] = centres;
    let [r1, r2, r3] = radii;
    let e1 = sub(s2, s1);
    let e2 = sub(s3, s1);
    let n = cross(e1, e2);
    let n2 = dot(n, n);
    let size2 = dot(e1, e1).max(dot(e2, e2));
    // r1^2 - r2^2 as a product: exactly 0 for equal radii.
    let alpha = dot(e1, e1) + (r1 - r2) * (r1 + r2);
    let beta = dot(e2, e2) + (r1 - r3) * (r1 + r3);
    let rel = scale(
        1.0 / (2.0 * n2),
        add(scale(alpha, cross(e2, n)), scale(beta, cross(n, e1))),
    );
    let q2 = dot(rel, rel);
    let h2_raw = r1 * r1 - q2;
    let up = if n[2] < 0.0 { -1.0 } else { 1.0 };
    let code = if n2 <= 1e-28 * size2 * size2 || n2.is_nan() {
        Reason::CollinearSphereCentres as u8
    } else if h2_raw < -REACH_TOLERANCE * (r1 * r1) {
        Reason::ForearmsCannotMeet as u8
    } else {
        0
    };
    Intersection {
        foot: add(s1, rel),
        normal: scale(up / sqrt(n2), n),
        height: sqrt(h2_raw.max(0.0)),
        foot_distance2: q2,
        code,
    }
}
