//! The numeric bounds the model, its errors and the kinematics share. This module depends on
//! nothing, so that every other module (the errors' messages included) can read them.

/// The lengths a geometry accepts, metres: the kinematics square them and the condition number
/// takes their fourth and sixth powers, which must stay within the range of doubles (from a
/// nanometre-sized model to a kilometre-sized one there is room to spare). Coordinates of points
/// (shoulders, platform joints) must not exceed the upper bound in magnitude.
pub const LENGTH_RANGE: [f64; 2] = [1e-30, 1e30];

/// Relative tolerance within which a square-root or arc-cosine argument that rounding pushed
/// just past its domain is clamped to it. Beyond it the pose is reported unreachable; see
/// `docs/CONVENTIONS.md`, "Tolerances".
pub const REACH_TOLERANCE: f64 = 1e-12;
