//! The plain-old-data structs of the C ABI, in `f64` and `f32`. Every field is a number (or an
//! array of numbers), so any bytes are a value of the type: the functions validate what they
//! read instead of trusting it.

/// One leg as built (the core's `Leg`), in the unit of the robot's lengths.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_leg_f64 {
    /// A_i, the shoulder point on the actuator axis, base frame.
    pub shoulder: [f64; 3],
    /// k_i, the actuator axis (any length): theta1 is positive by the right-hand rule about it.
    pub axis: [f64; 3],
    /// The upper arm's direction at theta1 = 0 (any length, perpendicular to `axis`).
    pub zero_direction: [f64; 3],
    /// a_i, |A_i B_i|.
    pub upper_arm: f64,
    /// b_i, |B_i C_i| (the parallelogram's length).
    pub forearm: f64,
    /// c_i, the forearm's platform joint in the platform frame (C_i = p + c_i).
    pub platform_joint: [f64; 3],
}

/// Joint limits of the three legs (the core's `Limits`). No limit: an actuator range of
/// `[-INFINITY, INFINITY]`, a cone of pi or more.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_limits_f64 {
    /// Per leg: `[lo, hi]` of theta1, radians (absolute: a motor at 7 rad is not at 7 - 2 pi).
    pub actuator: [[f64; 2]; 3],
    /// Per leg: the largest angle between the forearm and the elbow joint's axis, radians.
    pub elbow_cone: [f64; 3],
    /// Per leg: the elbow joint's axis in the upper arm's frame (along the arm, along y_i,
    /// along the arm's direction of motion); default (0, 0, -1).
    pub elbow_axis: [[f64; 3]; 3],
    /// Per leg: the largest angle between the forearm seen from the platform and the platform
    /// joint's axis, radians.
    pub platform_cone: [f64; 3],
    /// Per leg: the platform joint's axis, platform frame; default (0, 0, 1).
    pub platform_axis: [[f64; 3]; 3],
}

/// One leg's derived frame (the core's `LegFrame`): filled by the constructors.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_frame_f64 {
    /// x_i, the upper arm's direction at theta1 = 0, base frame.
    pub x: [f64; 3],
    /// y_i = -k_i, base frame.
    pub y: [f64; 3],
    /// z_i = x_i x y_i, base frame.
    pub z: [f64; 3],
    /// A_i, base frame.
    pub shoulder: [f64; 3],
    /// c_i - A_i in the leg frame.
    pub offset: [f64; 3],
    /// A_i - c_i, base frame.
    pub sphere_base: [f64; 3],
    /// a_i.
    pub a: f64,
    /// b_i.
    pub b: f64,
    /// 1 / (2 a_i).
    pub inv_2a: f64,
    /// 1 / b_i.
    pub inv_b: f64,
    /// a_i + b_i.
    pub reach: f64,
}

/// The joint limits in the derived form the kinematics reads: filled by the constructors.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_checks_f64 {
    /// Non-zero when any limit is set.
    pub active: u32,
    /// Per leg: `[lo, hi]` of theta1, radians.
    pub actuator: [[f64; 2]; 3],
    /// Per leg: the elbow joint's unit axis in the upper arm's frame.
    pub elbow_axis: [[f64; 3]; 3],
    /// Per leg: the platform joint's unit axis in the leg's frame.
    pub platform_axis: [[f64; 3]; 3],
    /// Per leg: cos of the elbow cone (-INFINITY for none).
    pub elbow_cos: [f64; 3],
    /// Per leg: cos of the platform cone (-INFINITY for none).
    pub platform_cos: [f64; 3],
}

/// A robot: the general per-leg model and its joint limits as given, and the data derived
/// from them that every function reads. Allocate it anywhere (the stack is fine) and fill it
/// with a constructor (`clavel_paper_robot_f64`, `clavel_robot_from_legs_f64`, the firmware
/// constructors); after editing `legs` or `limits`, call `clavel_robot_update_f64` so that
/// the derived fields follow.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_robot_f64 {
    /// The three legs as given.
    pub legs: [clavel_leg_f64; 3],
    /// The joint limits as given.
    pub limits: clavel_limits_f64,
    /// Derived: the leg frames.
    pub frames: [clavel_frame_f64; 3],
    /// Derived: the joint limits as the kinematics reads them.
    pub checks: clavel_checks_f64,
    /// Derived: the largest a_i + b_i.
    pub reach: f64,
}

/// One leg as built (the core's `Leg`), in the unit of the robot's lengths.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_leg_f32 {
    /// A_i, the shoulder point on the actuator axis, base frame.
    pub shoulder: [f32; 3],
    /// k_i, the actuator axis (any length): theta1 is positive by the right-hand rule about it.
    pub axis: [f32; 3],
    /// The upper arm's direction at theta1 = 0 (any length, perpendicular to `axis`).
    pub zero_direction: [f32; 3],
    /// a_i, |A_i B_i|.
    pub upper_arm: f32,
    /// b_i, |B_i C_i| (the parallelogram's length).
    pub forearm: f32,
    /// c_i, the forearm's platform joint in the platform frame (C_i = p + c_i).
    pub platform_joint: [f32; 3],
}

/// Joint limits of the three legs (the core's `Limits`). No limit: an actuator range of
/// `[-INFINITY, INFINITY]`, a cone of pi or more.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_limits_f32 {
    /// Per leg: `[lo, hi]` of theta1, radians (absolute: a motor at 7 rad is not at 7 - 2 pi).
    pub actuator: [[f32; 2]; 3],
    /// Per leg: the largest angle between the forearm and the elbow joint's axis, radians.
    pub elbow_cone: [f32; 3],
    /// Per leg: the elbow joint's axis in the upper arm's frame (along the arm, along y_i,
    /// along the arm's direction of motion); default (0, 0, -1).
    pub elbow_axis: [[f32; 3]; 3],
    /// Per leg: the largest angle between the forearm seen from the platform and the platform
    /// joint's axis, radians.
    pub platform_cone: [f32; 3],
    /// Per leg: the platform joint's axis, platform frame; default (0, 0, 1).
    pub platform_axis: [[f32; 3]; 3],
}

/// One leg's derived frame (the core's `LegFrame`): filled by the constructors.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_frame_f32 {
    /// x_i, the upper arm's direction at theta1 = 0, base frame.
    pub x: [f32; 3],
    /// y_i = -k_i, base frame.
    pub y: [f32; 3],
    /// z_i = x_i x y_i, base frame.
    pub z: [f32; 3],
    /// A_i, base frame.
    pub shoulder: [f32; 3],
    /// c_i - A_i in the leg frame.
    pub offset: [f32; 3],
    /// A_i - c_i, base frame.
    pub sphere_base: [f32; 3],
    /// a_i.
    pub a: f32,
    /// b_i.
    pub b: f32,
    /// 1 / (2 a_i).
    pub inv_2a: f32,
    /// 1 / b_i.
    pub inv_b: f32,
    /// a_i + b_i.
    pub reach: f32,
}

/// The joint limits in the derived form the kinematics reads: filled by the constructors.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_checks_f32 {
    /// Non-zero when any limit is set.
    pub active: u32,
    /// Per leg: `[lo, hi]` of theta1, radians.
    pub actuator: [[f32; 2]; 3],
    /// Per leg: the elbow joint's unit axis in the upper arm's frame.
    pub elbow_axis: [[f32; 3]; 3],
    /// Per leg: the platform joint's unit axis in the leg's frame.
    pub platform_axis: [[f32; 3]; 3],
    /// Per leg: cos of the elbow cone (-INFINITY for none).
    pub elbow_cos: [f32; 3],
    /// Per leg: cos of the platform cone (-INFINITY for none).
    pub platform_cos: [f32; 3],
}

/// A robot: the general per-leg model and its joint limits as given, and the data derived
/// from them that every function reads. Allocate it anywhere (the stack is fine) and fill it
/// with a constructor (`clavel_paper_robot_f32`, `clavel_robot_from_legs_f32`, the firmware
/// constructors); after editing `legs` or `limits`, call `clavel_robot_update_f32` so that
/// the derived fields follow.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_robot_f32 {
    /// The three legs as given.
    pub legs: [clavel_leg_f32; 3],
    /// The joint limits as given.
    pub limits: clavel_limits_f32,
    /// Derived: the leg frames.
    pub frames: [clavel_frame_f32; 3],
    /// Derived: the joint limits as the kinematics reads them.
    pub checks: clavel_checks_f32,
    /// Derived: the largest a_i + b_i.
    pub reach: f32,
    /// The refusal threshold of the singularity measure for the direct kinematics, the
    /// Jacobians and the segment speed: `CLAVEL_NEAR_SINGULAR` where the measure is below it.
    /// Set by the constructors to `CLAVEL_F32_MEASURE_MIN`; 0 disables it.
    pub near_singular_measure: f32,
    /// The refusal threshold of the condition number of d theta1/dp for the same functions:
    /// `CLAVEL_NEAR_SINGULAR` above it. Set by the constructors to `CLAVEL_F32_CONDITION_MAX`;
    /// INFINITY disables it.
    pub near_singular_condition: f32,
    /// The refusal threshold of the inverse kinematics (and the leg angle), radians: leg i is
    /// refused (`CLAVEL_NEAR_SINGULAR`) when its error estimate 2^-24 (|p| + reach) / |J_theta_ii|
    /// (the float resolution of the pose through the leg's inverse Jacobian) exceeds it. Set by
    /// the constructors to `CLAVEL_F32_ANGLE_MAX`; INFINITY disables it.
    pub near_singular_angle: f32,
}

/// The Jacobians of a pose (`clavel_pose_jacobians_f64`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_pose_jacobians_f64 {
    /// J_p (eq. 14), dimensionless: row i is the unit vector of forearm i, base frame.
    pub direct: [[f64; 3]; 3],
    /// The diagonal of J_theta (eq. 15), a_i sin theta2_i sin theta3_i (length unit).
    pub inverse: [f64; 3],
    /// The inverse kinematics' Jacobian d theta1 / dp = J_theta^-1 J_p (1 / length unit):
    /// theta1_dot = ik_jacobian v.
    pub ik_jacobian: [[f64; 3]; 3],
    /// The 2-norm condition number of `ik_jacobian`.
    pub condition: f64,
    /// The singularity measure min(min_i |sin theta2_i sin theta3_i|, sigma_min(J_p)) in [0, 1]
    /// (near a singularity below `CLAVEL_MEASURE_MIN`).
    pub measure: f64,
}

/// A certified envelope table owned by the caller (the core's `Table`): `slabs` slabs of
/// height `dz` from `z0` up, `sectors` sectors of diamond angle (a positive multiple of 4),
/// and per cell (k, j) two radial pieces [rin, rout] at index ((k * sectors) + j) * 2 + q of
/// the arrays `rin` and `rout`, each of `len` = slabs * sectors * 2 values (an unused piece
/// has rin > rout). The envelope's JSON (`clavel workspace --envelope FILE`) has these fields.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct clavel_envelope_f64 {
    /// The bottom of slab 0.
    pub z0: f64,
    /// The slabs' height (> 0).
    pub dz: f64,
    /// The number of slabs.
    pub slabs: usize,
    /// The number of sectors, a positive multiple of 4.
    pub sectors: usize,
    /// Inner radii, `len` values.
    pub rin: *const f64,
    /// Outer radii, `len` values.
    pub rout: *const f64,
    /// The length of each array: slabs * sectors * 2.
    pub len: usize,
}

/// A certified envelope table in `f32`, owned by the caller: the layout and arrays of
/// `clavel_envelope_f64` in single precision, at most 2^20 slabs and 2^16 sectors. Write it
/// from the `f64` table with `clavel_envelope_to_f32` (or as `clavel.conformance` does): `z0`
/// and `dz` rounded to nearest, |rin| rounded up, rout rounded down, so that every `f32`
/// piece lies inside its `f64` piece and `clavel_envelope_contains_f32` accepts only points
/// that `clavel_envelope_contains_f64` accepts.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct clavel_envelope_f32 {
    /// The bottom of slab 0.
    pub z0: f32,
    /// The slabs' height (> 0).
    pub dz: f32,
    /// The number of slabs (1 to 2^20).
    pub slabs: usize,
    /// The number of sectors, a positive multiple of 4, at most 2^16.
    pub sectors: usize,
    /// Inner radii, `len` values.
    pub rin: *const f32,
    /// Outer radii, `len` values.
    pub rout: *const f32,
    /// The length of each array: slabs * sectors * 2.
    pub len: usize,
}

/// The Jacobians of a pose in `f32` (written by `clavel_jacobians_f32`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct clavel_pose_jacobians_f32 {
    /// J_p, row i the unit vector of forearm i.
    pub direct: [[f32; 3]; 3],
    /// The diagonal of J_theta.
    pub inverse: [f32; 3],
    /// d theta1 / dp = J_theta^-1 J_p.
    pub ik_jacobian: [[f32; 3]; 3],
    /// The 2-norm condition number of `ik_jacobian`.
    pub condition: f32,
    /// The singularity measure.
    pub measure: f32,
}
