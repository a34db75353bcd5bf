//! The virtual tripod A_i C_i of the paper's section 5: the platform position from the three
//! lengths c_i = |A_i C_i|, by the closed form of eqs. (29)-(30).
//!
//! This is NOT the Delta's direct kinematics from theta1 (erratum 5): c_i depends
//! on the passive angles through eq. (31). It is the direct kinematics of the tripod whose legs
//! run from A_i to C_i, and it is where the architectural singularity r = R shows (e2 = 0).
//!
//! With k_i = (R - r) cos phi_i, s_i = (R - r) sin phi_i (phi counter-clockwise), the sphere
//! |p - (k_i, s_i, 0)| = c_i. Subtracting sphere 3 from spheres 1 and 2:
//!   e2 p_x - e3 p_y = f1 - e1,   e5 p_x - e6 p_y = f2 - e4,
//! so p_y = (e2 f2 - e2 e4 - e5 f1 + e1 e5) / (e3 e5 - e2 e6), p_x = (f1 - e1 + e3 p_y) / e2,
//! p_z = -+sqrt(e8 - p_x^2 - p_y^2 + 2 k3 p_x + 2 s3 p_y). The e's and f's are those of eq. (30);
//! the printed (29), written for clockwise phi (erratum 1, 4), has the opposite
//! sign on every s_i term, hence on e3 and e6.

use crate::consts::REACH_TOLERANCE;
use crate::error::{PoseError, Reason};
use crate::fk::Assembly;
use crate::geometry::Geometry;
use crate::math::{all_finite, sqrt, Vec3};

/// The platform position (m) of the virtual tripod with leg lengths `c` (m), eq. (29)-(30).
///
/// Fails with [`Reason::ClosedFormDegenerate`] where eq. (32) holds (e2 = 0 or
/// e2 e6 - e3 e5 = 0: always at r = R), [`Reason::ForearmsCannotMeet`] when the three
/// spheres do not meet, and [`Reason::NonFiniteInput`] for lengths whose squares overflow.
pub fn position_from_lengths(
    g: &Geometry,
    c: [f64; 3],
    assembly: Assembly,
) -> Result<Vec3, PoseError> {
    let ideal = g.ideal().ok_or(PoseError::pose(Reason::NotIdealLegs))?;
    if !all_finite(&c) {
        return Err(PoseError::pose(Reason::NonFiniteInput));
    }
    let d = ideal.base_radius - ideal.platform_radius;
    let dirs = ideal.leg_angles.map(crate::math::sin_cos);
    let [k1, k2, k3] = [0, 1, 2].map(|i| d * dirs[i].1);
    let [s1, s2, s3] = [0, 1, 2].map(|i| d * dirs[i].0);
    let e1 = k3 * k3 - k1 * k1 + s3 * s3 - s1 * s1;
    let e2 = 2.0 * k1 - 2.0 * k3;
    let e3 = 2.0 * s3 - 2.0 * s1;
    let e4 = k3 * k3 - k2 * k2 + s3 * s3 - s2 * s2;
    let e5 = 2.0 * k2 - 2.0 * k3;
    let e6 = 2.0 * s3 - 2.0 * s2;
    let e7 = k3 * k3 + s3 * s3;
    let e8 = c[2] * c[2] - e7;
    let f1 = c[2] * c[2] - c[0] * c[0];
    let f2 = c[2] * c[2] - c[1] * c[1];
    // Lengths on the scale of the platform offsets, for the degeneracy tests.
    let scale = ideal.base_radius.max(ideal.platform_radius);
    let det = e3 * e5 - e2 * e6;
    if e2.abs() <= 1e-12 * scale || det.abs() <= 1e-12 * scale * scale {
        return Err(PoseError::pose(Reason::ClosedFormDegenerate));
    }
    let py = (e2 * f2 - e2 * e4 - e5 * f1 + e1 * e5) / det;
    let px = (f1 - e1 + e3 * py) / e2;
    let rad = e8 - px * px - py * py + 2.0 * k3 * px + 2.0 * s3 * py;
    if rad < -REACH_TOLERANCE * (c[2] * c[2] + scale * scale) {
        return Err(PoseError {
            reason: Reason::ForearmsCannotMeet,
            leg: None,
            by: sqrt(-rad),
        });
    }
    let pz = sqrt(rad.max(0.0));
    let p = [
        px,
        py,
        match assembly {
            Assembly::Below => -pz,
            Assembly::Above => pz,
        },
    ];
    // Lengths so large that their squares overflow: no position to give, never an infinite one.
    if !all_finite(&p) {
        return Err(PoseError::pose(Reason::NonFiniteInput));
    }
    Ok(p)
}

/// The tripod lengths c_i = |p + (r - R) u_i| (eq. 21) at platform position `p`.
pub fn lengths(g: &Geometry, p: Vec3) -> [f64; 3] {
    [0, 1, 2].map(|i| {
        let w = crate::chain::wrist_in_leg_frame(g, i, p);
        sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    })
}
