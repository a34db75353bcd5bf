//! The `f64` functions: the main core's code path, the same bits as the Python API.

use crate::abi::{self, code, finite, get, read, writable, write};
use crate::clavel_status::*;
use crate::types::*;
use clavel_core::{fk, ik, Assembly, Geometry, Knee, Limits};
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
    let c = abi::checks(&r.checks);
    let mut out = [0.0; 3];
    for (leg, t) in out.iter_mut().enumerate() {
        match ik::leg_theta1(&abi::frame(&r.frames[leg]), &c, leg, p, knee(branch, leg)) {
            Ok(v) => *t = v,
            Err(e) => return code(abi::status_of(e)),
        }
    }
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
    let c = abi::checks(&r.checks);
    match ik::leg_theta1(&abi::frame(&r.frames[leg]), &c, leg, [x, y, z], Knee::Out) {
        Ok(v) if v.is_finite() => {
            *theta1 = v;
            code(CLAVEL_OK)
        }
        Ok(_) => code(CLAVEL_BAD_INPUT),
        Err(e) => code(abi::status_of(e)),
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use clavel_core::Branch;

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
