//! A leg's derived frame, and the unit vectors it is built from: shared by the model (the
//! geometry builds the frames) and the joint limits (which read them), and kept below both so
//! that neither imports the other for it.

use crate::error::{GeometryError, GeometryField};
use crate::math::{norm, scale, Vec3};

/// One leg, derived once for the algorithms: the leg frame, the wrist offset in it, the sphere
/// centre's fixed part and the lengths with their reciprocals. `repr(C)`, every field an `f64`:
/// a C ABI may keep one in its own structs with the same layout.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct LegFrame {
    /// x_i: the upper arm's direction at theta1 = 0, base frame.
    pub x: Vec3,
    /// y_i = -k_i: the paper's shoulder axis, base frame.
    pub y: Vec3,
    /// z_i = x_i x y_i, base frame.
    pub z: Vec3,
    /// A_i, base frame, m.
    pub shoulder: Vec3,
    /// c_i - A_i in the leg frame, m: the wrist C_i - A_i is (p . x_i, p . y_i, p . z_i) plus it.
    pub offset: Vec3,
    /// A_i - c_i, base frame, m: the sphere centre of the direct kinematics is this plus
    /// a_i (cos theta1 x_i + sin theta1 z_i).
    pub sphere_base: Vec3,
    /// a_i, m.
    pub a: f64,
    /// b_i, m.
    pub b: f64,
    /// 1 / (2 a_i), 1/m.
    pub inv_2a: f64,
    /// 1 / b_i, 1/m.
    pub inv_b: f64,
    /// a_i + b_i, m.
    pub reach: f64,
}

/// A unit vector along `v`, or the error for `field` when `v` is not finite or zero (the
/// model's directions and the limits' axes).
pub(crate) fn unit(field: GeometryField, v: Vec3) -> Result<Vec3, GeometryError> {
    if !crate::math::all_finite(&v) {
        return Err(GeometryError::NotFinite { field });
    }
    // Scaled by its largest component first, so that tiny and huge vectors keep their bits.
    let big = v[0].abs().max(v[1].abs()).max(v[2].abs());
    if big == 0.0 || !big.is_finite() {
        return Err(GeometryError::ZeroVector { field });
    }
    let s = scale(1.0 / big, v);
    Ok(scale(1.0 / norm(s), s))
}
