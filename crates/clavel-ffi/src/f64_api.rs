//! The `f64` functions: the main core's code path, the same bits as the Python API.

use crate::abi::{self, code, finite, get, read, writable, write};
use crate::clavel_status::*;
use crate::types::*;
use clavel_core::limits::Checks;
use clavel_core::math::Vec3;
use clavel_core::{
    fk, ik, segment, Assembly, Branch, Geometry, Jacobians, Knee, Limits, PoseError,
};
use core::ffi::{c_int, c_uint};

/// Fills `out` with the paper's robot: legs at 0, 120 and 240 degrees counter-clockwise from
/// +x, shoulder A_i at `base_radius` R from the centre, platform joint at `platform_radius` r,
/// upper arm `upper_arm` a, forearm `forearm` b, no joint limits.
///
/// Returns `CLAVEL_BAD_INPUT` (and leaves `out` untouched) for a non-finite or non-positive
/// length, lengths outside the core's range, or dimensions with which the legs cannot be
/// assembled.
///
/// # Safety
/// A non-null `out` must point to a writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_paper_robot_f64(
    base_radius: f64,
    platform_radius: f64,
    upper_arm: f64,
    forearm: f64,
    out: *mut clavel_robot_f64,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    match Geometry::with_default_legs(base_radius, platform_radius, upper_arm, forearm) {
        Ok(g) => {
            *out = abi::c_robot(&g);
            code(CLAVEL_OK)
        }
        Err(e) => code(abi::geometry_status(e)),
    }
}

/// Fills `limits` with "no limits": actuator ranges `[-INFINITY, INFINITY]`, cones of pi,
/// the default joint axes (elbow (0, 0, -1) in the arm's frame, platform (0, 0, 1)).
///
/// # Safety
/// A non-null `limits` must point to a writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_no_limits_f64(limits: *mut clavel_limits_f64) -> c_int {
    if !writable(limits) {
        return code(CLAVEL_BAD_INPUT);
    }
    *limits = abi::c_limits(&Limits::NONE);
    code(CLAVEL_OK)
}

/// Fills `out` with the robot of three general legs (`legs[0..3]`) and joint limits
/// (`limits`, or none when `limits` is NULL).
///
/// Returns `CLAVEL_BAD_INPUT` (and leaves `out` untouched) for a non-finite value, a
/// non-positive length, a zero axis or zero direction, a zero direction not perpendicular to
/// its axis, legs that cannot be assembled, or invalid limits (an empty range, a cone <= 0).
///
/// # Safety
/// Non-null pointers must point to readable (`legs`: three) structs.
#[no_mangle]
pub unsafe extern "C" fn clavel_robot_from_legs_f64(
    legs: *const clavel_leg_f64,
    limits: *const clavel_limits_f64,
    out: *mut clavel_robot_f64,
) -> c_int {
    let Some(legs) = read::<clavel_leg_f64, 3>(legs) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let limits = if limits.is_null() {
        abi::c_limits(&Limits::NONE)
    } else {
        match get(limits) {
            Some(l) => *l,
            None => return code(CLAVEL_BAD_INPUT),
        }
    };
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    match abi::geometry(&legs, &limits) {
        Ok(g) => {
            *out = abi::c_robot(&g);
            code(CLAVEL_OK)
        }
        Err(s) => code(s),
    }
}

/// Re-derives `robot`'s derived fields from its `legs` and `limits` (after the caller edited
/// them), validating them as `clavel_robot_from_legs_f64` does. On `CLAVEL_BAD_INPUT` the
/// robot is left untouched.
///
/// # Safety
/// A non-null `robot` must point to a readable and writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_robot_update_f64(robot: *mut clavel_robot_f64) -> c_int {
    let Some(r) = get(robot.cast_const()) else {
        return code(CLAVEL_BAD_INPUT);
    };
    match abi::geometry(&r.legs, &r.limits) {
        Ok(g) => {
            *robot = abi::c_robot(&g);
            code(CLAVEL_OK)
        }
        Err(s) => code(s),
    }
}

/// The knee of leg `leg` on branch `branch` (bit `leg` set: knee in).
#[inline(always)]
fn knee(branch: c_uint, leg: usize) -> Knee {
    if branch >> leg & 1 == 1 {
        Knee::In
    } else {
        Knee::Out
    }
}

/// Inverse kinematics: the actuated angles `theta1[0..3]` (radians, in (-pi, pi], or as the
/// actuator's range names them) that place the platform at `p[0..3]` on `branch` (bit i set:
/// leg i knee in; 0: every knee out; 0 to 7).
///
/// Statuses: `CLAVEL_UNREACHABLE` (a leg cannot reach), `CLAVEL_JOINT_LIMIT`,
/// `CLAVEL_SINGULAR` (a wrist on its shoulder axis), `CLAVEL_BAD_INPUT`. The legs are solved
/// in order and the first failure is the status; `theta1` is written only on `CLAVEL_OK`.
///
/// # Safety
/// Non-null pointers must point to a readable robot, 3 readable and 3 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn clavel_ik_f64(
    robot: *const clavel_robot_f64,
    p: *const f64,
    branch: c_uint,
    theta1: *mut f64,
) -> c_int {
    let (Some(r), Some(p)) = (get(robot), read::<f64, 3>(p)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if branch > 7 || !writable(theta1) {
        return code(CLAVEL_BAD_INPUT);
    }
    let solved = if r.checks.active == 0 {
        ik_legs(r, &Checks::NONE, p, branch)
    } else {
        ik_legs_limited(r, p, branch)
    };
    let out = match solved {
        Ok(out) => out,
        Err(e) => return code(abi::status_of(e)),
    };
    if !finite(&out) {
        return code(CLAVEL_BAD_INPUT);
    }
    write(theta1, out);
    code(CLAVEL_OK)
}

/// One leg's actuated angle (radians) at platform position (x, y, z), knee out: the shape of
/// Klipper's per-stepper callback. `leg` is 0, 1 or 2. Statuses as `clavel_ik_f64`;
/// `theta1` is written only on `CLAVEL_OK`.
///
/// # Safety
/// Non-null pointers must point to a readable robot and a writable double.
#[no_mangle]
pub unsafe extern "C" fn clavel_leg_angle_f64(
    robot: *const clavel_robot_f64,
    leg: c_int,
    x: f64,
    y: f64,
    z: f64,
    theta1: *mut f64,
) -> c_int {
    let Some(r) = get(robot) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if !(0..3).contains(&leg) || !writable(theta1) {
        return code(CLAVEL_BAD_INPUT);
    }
    let leg = leg as usize;
    let p = [x, y, z];
    let solved = if r.checks.active == 0 {
        ik::leg_theta1(
            abi::frame_ref(&r.frames[leg]),
            &Checks::NONE,
            leg,
            p,
            Knee::Out,
        )
    } else {
        leg_angle_limited(r, leg, p)
    };
    match solved {
        Ok(v) if v.is_finite() => {
            *theta1 = v;
            code(CLAVEL_OK)
        }
        Ok(_) => code(CLAVEL_BAD_INPUT),
        Err(e) => code(abi::status_of(e)),
    }
}

/// The three legs' theta1 at `p` on `branch`, with the limit checks `c`.
#[inline(always)]
fn ik_legs(r: &clavel_robot_f64, c: &Checks, p: Vec3, branch: c_uint) -> Result<Vec3, PoseError> {
    let mut out = [0.0; 3];
    for (leg, t) in out.iter_mut().enumerate() {
        let f = abi::frame_ref(&r.frames[leg]);
        *t = ik::leg_theta1(f, c, leg, p, knee(branch, leg))?;
    }
    Ok(out)
}

// The paths of a robot with limits are functions of their own: inlined, their copy of the
// checks (240 bytes) gave every call a large stack frame, and with `Checks::NONE` known the
// limit code of the usual path compiles away.

/// [`ik_legs`] for a robot with a limit active.
#[inline(never)]
fn ik_legs_limited(r: &clavel_robot_f64, p: Vec3, branch: c_uint) -> Result<Vec3, PoseError> {
    ik_legs(r, &abi::checks(&r.checks), p, branch)
}

/// `clavel_leg_angle_f64`'s solve for a robot with a limit active.
#[inline(never)]
fn leg_angle_limited(r: &clavel_robot_f64, leg: usize, p: Vec3) -> Result<f64, PoseError> {
    let f = abi::frame_ref(&r.frames[leg]);
    ik::leg_theta1(f, &abi::checks(&r.checks), leg, p, Knee::Out)
}

/// The assembly mode of `assembly` (0 below, 1 above).
pub(crate) fn assembly_of(assembly: c_int) -> Option<Assembly> {
    match assembly {
        0 => Some(Assembly::Below),
        1 => Some(Assembly::Above),
        _ => None,
    }
}

/// Direct kinematics: the platform position `p[0..3]` for actuated angles `theta1[0..3]`
/// (radians) in assembly mode `assembly` (0: the platform below the plane of the three sphere
/// centres, the usual mode; 1: above).
///
/// Statuses: `CLAVEL_UNREACHABLE` (the forearms cannot meet), `CLAVEL_SINGULAR` (collinear
/// sphere centres), `CLAVEL_JOINT_LIMIT` (the pose violates a joint limit; the actuated
/// angles are absolute), `CLAVEL_BAD_INPUT`. `p` is written only on `CLAVEL_OK`.
///
/// # Safety
/// Non-null pointers must point to a readable robot, 3 readable and 3 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn clavel_fk_f64(
    robot: *const clavel_robot_f64,
    theta1: *const f64,
    assembly: c_int,
    p: *mut f64,
) -> c_int {
    let (Some(r), Some(t)) = (get(robot), read::<f64, 3>(theta1)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some(mode) = assembly_of(assembly) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if !writable(p) {
        return code(CLAVEL_BAD_INPUT);
    }
    match fk::position(&abi::model(r), t, mode) {
        Ok(q) if finite(&q) => {
            write(p, q);
            code(CLAVEL_OK)
        }
        Ok(_) => code(CLAVEL_BAD_INPUT),
        Err(e) => code(abi::status_of(e)),
    }
}

/// The branch of `branch` (0 to 7).
#[inline(always)]
fn branch_of(branch: c_uint) -> Option<Branch> {
    if branch > 7 {
        None
    } else {
        Some(Branch([0, 1, 2].map(|leg| knee(branch, leg))))
    }
}

/// The Jacobians at platform position `p[0..3]` on `branch`: J_p, the diagonal of J_theta, the
/// inverse kinematics' Jacobian d theta1/dp = J_theta^-1 J_p, its 2-norm condition number and
/// the singularity measure (`clavel_pose_jacobians_f64`).
///
/// Statuses: those of `clavel_ik_f64`, and `CLAVEL_SINGULAR` where J_theta is singular (a leg
/// stretched or folded). A measure below `CLAVEL_MEASURE_MIN` is not an error: the caller
/// compares. `out` is written only on `CLAVEL_OK`.
///
/// # Safety
/// Non-null pointers must point to a readable robot, 3 readable doubles and a writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_jacobians_f64(
    robot: *const clavel_robot_f64,
    p: *const f64,
    branch: c_uint,
    out: *mut clavel_pose_jacobians_f64,
) -> c_int {
    let (Some(r), Some(p), Some(branch)) = (get(robot), read::<f64, 3>(p), branch_of(branch))
    else {
        return code(CLAVEL_BAD_INPUT);
    };
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let m = abi::model(r);
    let chain = match ik::chain(&m, p, branch) {
        Ok(c) => c,
        Err(e) => return code(abi::status_of(e)),
    };
    let j = Jacobians::of(&m, &chain);
    let ik_jacobian = match j.platform_to_joint() {
        Ok(x) => x,
        Err(e) => return code(abi::status_of(e)),
    };
    let result = clavel_pose_jacobians_f64 {
        direct: j.direct,
        inverse: j.inverse,
        ik_jacobian,
        condition: j.platform_to_joint_condition(),
        measure: j.singularity_measure(),
    };
    let all = result
        .direct
        .iter()
        .chain(result.ik_jacobian.iter())
        .all(finite)
        && finite(&result.inverse)
        && result.condition.is_finite()
        && result.measure.is_finite();
    if !all {
        return code(CLAVEL_SINGULAR);
    }
    *out = result;
    code(CLAVEL_OK)
}

/// The largest feed rate (length unit per second) along the straight move from `p0[0..3]` to
/// `p1[0..3]` on `branch` keeping every joint rate within `max_rate[i]` (rad/s) and every
/// joint acceleration at that constant feed rate within `max_accel[i]` (rad/s^2): what a
/// planner's move check calls. A limit of `INFINITY` is no limit; the speed is `DBL_MAX` when
/// none binds.
///
/// Sampled, not certified: the move is sampled at 33 evenly spaced points (the ends included),
/// exact there (the derivatives in closed form), and between two samples the rate is bounded
/// by the larger sampled rate plus half a step of the larger sampled second derivative (see
/// `clavel_core::segment`). Check the move against the certified envelope first.
///
/// Statuses: those of `clavel_ik_f64` at the first failing sample, `CLAVEL_SINGULAR` where
/// J_theta is singular at a sample, `CLAVEL_BAD_INPUT` for a zero-length move, non-finite ends,
/// or a limit that is NaN, zero or negative. `speed` is written only on `CLAVEL_OK`.
///
/// # Safety
/// Non-null pointers must point to a readable robot, 3 readable doubles each (`p0`, `p1`,
/// `max_rate`, `max_accel`) and a writable double.
#[no_mangle]
pub unsafe extern "C" fn clavel_segment_speed_f64(
    robot: *const clavel_robot_f64,
    p0: *const f64,
    p1: *const f64,
    max_rate: *const f64,
    max_accel: *const f64,
    branch: c_uint,
    speed: *mut f64,
) -> c_int {
    let (Some(r), Some(p0), Some(p1), Some(rate), Some(accel), Some(branch)) = (
        get(robot),
        read::<f64, 3>(p0),
        read::<f64, 3>(p1),
        read::<f64, 3>(max_rate),
        read::<f64, 3>(max_accel),
        branch_of(branch),
    ) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if !writable(speed) {
        return code(CLAVEL_BAD_INPUT);
    }
    match segment::segment_speed(&abi::model(r), p0, p1, rate, accel, branch) {
        Ok(v) if v.is_finite() && v >= 0.0 => {
            *speed = v;
            code(CLAVEL_OK)
        }
        Ok(_) => code(CLAVEL_BAD_INPUT),
        Err(e) => code(abi::status_of(e)),
    }
}

/// Whether platform position `p[0..3]` is inside the certified envelope `env`: `*inside` = 1
/// or 0 on `CLAVEL_OK`. `CLAVEL_BAD_INPUT` for a table whose layout or lengths are invalid
/// (`len` != slabs * sectors * 2, null arrays, dz <= 0, sectors not a multiple of 4) or a
/// non-finite `p`.
///
/// # Safety
/// Non-null pointers must point to a readable struct whose arrays hold `len` readable doubles,
/// 3 readable doubles and a writable int.
#[no_mangle]
pub unsafe extern "C" fn clavel_envelope_contains_f64(
    env: *const clavel_envelope_f64,
    p: *const f64,
    inside: *mut c_int,
) -> c_int {
    let (Some(e), Some(p)) = (get(env), read::<f64, 3>(p)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some(t) = abi::table(e) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if !finite(&p) || !writable(inside) {
        return code(CLAVEL_BAD_INPUT);
    }
    *inside = t.contains(p) as c_int;
    code(CLAVEL_OK)
}

/// The last point `out[0..3]` of the straight move from `p0` to `p1` up to which the move is
/// inside the certified envelope `env` (`p1` itself when the whole move is; the point is
/// always contained). `CLAVEL_OUTSIDE_ENVELOPE` when `p0` is not inside; `CLAVEL_BAD_INPUT` as
/// `clavel_envelope_contains_f64`. `out` is written only on `CLAVEL_OK`.
///
/// # Safety
/// As `clavel_envelope_contains_f64`, with 3 readable doubles each in `p0`, `p1` and 3
/// writable in `out`.
#[no_mangle]
pub unsafe extern "C" fn clavel_envelope_clip_f64(
    env: *const clavel_envelope_f64,
    p0: *const f64,
    p1: *const f64,
    out: *mut f64,
) -> c_int {
    let (Some(e), Some(p0), Some(p1)) = (get(env), read::<f64, 3>(p0), read::<f64, 3>(p1)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some(t) = abi::table(e) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if !finite(&p0) || !finite(&p1) || !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    if !t.contains(p0) {
        return code(CLAVEL_OUTSIDE_ENVELOPE);
    }
    match t.clip(p0, p1) {
        Some(q) if finite(&q) && t.contains(q) => {
            write(out, q);
            code(CLAVEL_OK)
        }
        // clip keeps its promise (a contained point); were it ever not kept, the start is the
        // last point known inside.
        _ => {
            write(out, p0);
            code(CLAVEL_OK)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn knee_bits() {
        assert_eq!(knee(0b010, 1), Knee::In);
        assert_eq!(knee(0b010, 0), Knee::Out);
        assert_eq!(
            Branch::from_index(5).unwrap().0,
            [0, 1, 2].map(|l| knee(5, l))
        );
    }
}
