//! The `f32` functions: single-precision arithmetic throughout (the core's generic firmware
//! subset, `clavel_core::generic`, instantiated at `f32`), for microcontrollers whose FPU has
//! single precision only. The constructors validate in `f64` (once) and round the derived data.
//!
//! Where an `f32` answer could be off by more than the documented bound the functions return
//! `CLAVEL_NEAR_SINGULAR` instead (the thresholds are fields of `clavel_robot_f32`).

// `!(x >= y)` is deliberate: true for NaN, which must be refused.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::abi::{self, code, get, read, writable, write};
use crate::clavel_status::{self, *};
use crate::types::*;
use clavel_core::generic::{self, LegSolution, Model};
use clavel_core::real::Real;
use clavel_core::{Geometry, Limits, Reason};
use core::ffi::{c_int, c_uint};

fn finite<const N: usize>(v: &[f32; N]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// As `clavel_paper_robot_f64`, for the f32 robot: the lengths (as floats) are validated and
/// the robot derived in f64, then rounded to f32; the refusal thresholds get their defaults.
///
/// # Safety
/// A non-null `out` must point to a writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_paper_robot_f32(
    base_radius: f32,
    platform_radius: f32,
    upper_arm: f32,
    forearm: f32,
    out: *mut clavel_robot_f32,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    match Geometry::with_default_legs(
        base_radius.into(),
        platform_radius.into(),
        upper_arm.into(),
        forearm.into(),
    ) {
        Ok(g) => match abi::c_robot32_checked(&g) {
            Ok(r) => {
                *out = r;
                code(CLAVEL_OK)
            }
            Err(s) => code(s),
        },
        Err(e) => code(abi::geometry_status(e)),
    }
}

/// As `clavel_no_limits_f64`, in f32.
///
/// # Safety
/// A non-null `limits` must point to a writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_no_limits_f32(limits: *mut clavel_limits_f32) -> c_int {
    if !writable(limits) {
        return code(CLAVEL_BAD_INPUT);
    }
    *limits = abi::c_limits32(&Limits::NONE);
    code(CLAVEL_OK)
}

/// As `clavel_robot_from_legs_f64`, for the f32 robot (validated and derived in f64, rounded).
/// A zero direction within 1e-6 (|cos|) of perpendicular to its axis is taken as the f32
/// rounding of a perpendicular one: its component along the axis is removed first.
///
/// # Safety
/// Non-null pointers must point to readable (`legs`: three) structs and a writable one.
#[no_mangle]
pub unsafe extern "C" fn clavel_robot_from_legs_f32(
    legs: *const clavel_leg_f32,
    limits: *const clavel_limits_f32,
    out: *mut clavel_robot_f32,
) -> c_int {
    let Some(legs) = read::<clavel_leg_f32, 3>(legs) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let limits = if limits.is_null() {
        abi::c_limits(&Limits::NONE)
    } else {
        match get(limits) {
            Some(l) => abi::limits_widened(l),
            None => return code(CLAVEL_BAD_INPUT),
        }
    };
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    match abi::geometry(&abi::legs_widened(&legs), &limits) {
        Ok(g) => match abi::c_robot32_checked(&g) {
            Ok(r) => {
                *out = r;
                code(CLAVEL_OK)
            }
            Err(s) => code(s),
        },
        Err(s) => code(s),
    }
}

/// As `clavel_robot_update_f64`, for the f32 robot; the refusal thresholds are kept.
///
/// # Safety
/// A non-null `robot` must point to a readable and writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_robot_update_f32(robot: *mut clavel_robot_f32) -> c_int {
    let Some(r) = get(robot.cast_const()) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let legs = abi::legs_widened(&r.legs);
    match abi::geometry(&legs, &abi::limits_widened(&r.limits)) {
        Ok(g) => {
            let mut out = abi::c_robot32(&g);
            out.near_singular_measure = r.near_singular_measure;
            out.near_singular_condition = r.near_singular_condition;
            out.near_singular_angle = r.near_singular_angle;
            *robot = out;
            code(CLAVEL_OK)
        }
        Err(s) => code(s),
    }
}

/// The refusal thresholds of a robot: (measure, condition); NaN thresholds are bad input.
#[inline(always)]
fn thresholds(r: &clavel_robot_f32) -> Option<(f32, f32)> {
    let (m, c) = (r.near_singular_measure, r.near_singular_condition);
    if m.is_nan() || c.is_nan() {
        None
    } else {
        Some((m, c))
    }
}

/// 2^-24, the unit roundoff of f32.
const HALF_ULP: f32 = 1.0 / 16_777_216.0;

/// Whether a solved leg's f32 angle could be off by more than `angle_max` (radians): its
/// estimate 2^-24 (|p| + reach) / |J_theta_ii| exceeds it (or is not a number).
#[inline(always)]
fn leg_near_singular(
    l: &LegSolution<f32>,
    f: &generic::Frame<f32>,
    p: [f32; 3],
    reach: f32,
    angle_max: f32,
) -> bool {
    let size = Real::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) + reach;
    let estimate = HALF_ULP * size / l.inverse_jacobian(f).abs();
    !(estimate <= angle_max)
}

/// As `clavel_ik_f64`, in f32; also `CLAVEL_NEAR_SINGULAR` when a leg's error estimate
/// 2^-24 (|p| + reach) / |J_theta_ii| exceeds `robot->near_singular_angle` (there f32 cannot give
/// the angle to the documented bound).
///
/// # Safety
/// Non-null pointers must point to a readable robot, 3 readable and 3 writable floats.
#[no_mangle]
pub unsafe extern "C" fn clavel_ik_f32(
    robot: *const clavel_robot_f32,
    p: *const f32,
    branch: c_uint,
    theta1: *mut f32,
) -> c_int {
    let (Some(r), Some(p)) = (get(robot), read::<f32, 3>(p)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let angle_max = r.near_singular_angle;
    if angle_max.is_nan() || branch > 7 || !writable(theta1) {
        return code(CLAVEL_BAD_INPUT);
    }
    let c = abi::checks32(&r.checks);
    let mut out = [0.0f32; 3];
    for (leg, t) in out.iter_mut().enumerate() {
        let f = abi::frame32(&r.frames[leg]);
        match generic::leg(&f, &c, leg, p, generic::knee_of(branch, leg)) {
            Ok(l) if leg_near_singular(&l, &f, p, r.reach, angle_max) => {
                return code(CLAVEL_NEAR_SINGULAR)
            }
            Ok(l) => *t = l.theta1,
            Err(e) => return code(abi::status_of_reason(e)),
        }
    }
    if !finite(&out) {
        return code(CLAVEL_BAD_INPUT);
    }
    write(theta1, out);
    code(CLAVEL_OK)
}

/// As `clavel_leg_angle_f64`, in f32 (knee out), with the leg's refusal of `clavel_ik_f32`.
///
/// # Safety
/// Non-null pointers must point to a readable robot and a writable float.
#[no_mangle]
pub unsafe extern "C" fn clavel_leg_angle_f32(
    robot: *const clavel_robot_f32,
    leg: c_int,
    x: f32,
    y: f32,
    z: f32,
    theta1: *mut f32,
) -> c_int {
    let Some(r) = get(robot) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let angle_max = r.near_singular_angle;
    if angle_max.is_nan() || !(0..3).contains(&leg) || !writable(theta1) {
        return code(CLAVEL_BAD_INPUT);
    }
    let leg = leg as usize;
    let f = abi::frame32(&r.frames[leg]);
    let c = abi::checks32(&r.checks);
    match generic::leg(&f, &c, leg, [x, y, z], clavel_core::Knee::Out) {
        Ok(l) if leg_near_singular(&l, &f, [x, y, z], r.reach, angle_max) => {
            code(CLAVEL_NEAR_SINGULAR)
        }
        Ok(l) if l.theta1.is_finite() => {
            *theta1 = l.theta1;
            code(CLAVEL_OK)
        }
        Ok(_) => code(CLAVEL_BAD_INPUT),
        Err(e) => code(near_status(e)),
    }
}

/// The status of a failure of the f32 Jacobians: a J_theta singular at f32's resolution is near
/// singular (f32 cannot tell an exactly singular one from a nearly singular one).
fn near_status(r: Reason) -> clavel_status {
    match r {
        Reason::SingularJacobian => CLAVEL_NEAR_SINGULAR,
        r => abi::status_of_reason(r),
    }
}

/// The pose's legs on `branch` and whether it passes the refusal thresholds (measure and
/// condition): `Err(status)` otherwise.
fn checked_pose(
    m: &Model<f32>,
    p: [f32; 3],
    branch: c_uint,
    (measure_min, condition_max): (f32, f32),
) -> Result<([LegSolution<f32>; 3], generic::Jacobians<f32>), clavel_status> {
    let legs = generic::ik(m, p, branch).map_err(abi::status_of_reason)?;
    let j = generic::jacobians(m, &legs).map_err(near_status)?;
    if !(j.measure >= measure_min) || !(j.condition <= condition_max) {
        return Err(CLAVEL_NEAR_SINGULAR);
    }
    Ok((legs, j))
}

/// As `clavel_fk_f64`, in f32; also `CLAVEL_NEAR_SINGULAR` when at the answer the singularity
/// measure is below `robot->near_singular_measure` or the condition number of d theta1/dp
/// exceeds `robot->near_singular_condition` (the legs' knees at the answer taken as they are).
///
/// # Safety
/// Non-null pointers must point to a readable robot, 3 readable and 3 writable floats.
#[no_mangle]
pub unsafe extern "C" fn clavel_fk_f32(
    robot: *const clavel_robot_f32,
    theta1: *const f32,
    assembly: c_int,
    p: *mut f32,
) -> c_int {
    let (Some(r), Some(t)) = (get(robot), read::<f32, 3>(theta1)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some(th) = thresholds(r) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if !(0..=1).contains(&assembly) || !writable(p) {
        return code(CLAVEL_BAD_INPUT);
    }
    let m = abi::model32(r);
    let q = match generic::fk(&m, t, assembly == 1) {
        Ok(q) => q,
        Err(e) => return code(abi::status_of_reason(e)),
    };
    // The conditioning at the answer, on the branch the answer is on: the knee of each leg is
    // the side of its elbow, read from the forearm (theta2's sign).
    let mut branch = 0u32;
    for (i, f) in m.frames.iter().enumerate() {
        let w = [
            q[0] * f.x[0] + q[1] * f.x[1] + q[2] * f.x[2] + f.offset[0],
            q[0] * f.y[0] + q[1] * f.y[1] + q[2] * f.y[2] + f.offset[1],
            q[0] * f.z[0] + q[1] * f.z[1] + q[2] * f.z[2] + f.offset[2],
        ];
        let (s1, c1) = (Real::sin(t[i]), Real::cos(t[i]));
        let (fx, fz) = (w[0] - f.a * c1, w[2] - f.a * s1);
        // rho sin theta2 = (cos1, sin1) x (fx, fz) > 0: knee in.
        if c1 * fz - s1 * fx > 0.0 {
            branch |= 1 << i;
        }
    }
    let unlimited = generic::Model {
        checks: generic::Checks::none(),
        ..m
    };
    match checked_pose(&unlimited, q, branch, th) {
        Ok(_) => {}
        Err(CLAVEL_UNREACHABLE) | Err(CLAVEL_SINGULAR) => return code(CLAVEL_NEAR_SINGULAR),
        Err(s) => return code(s),
    }
    if !finite(&q) {
        return code(CLAVEL_BAD_INPUT);
    }
    write(p, q);
    code(CLAVEL_OK)
}

/// As `clavel_jacobians_f64`, in f32; `CLAVEL_NEAR_SINGULAR` (outputs untouched) by the
/// thresholds of `clavel_fk_f32`, and where J_theta is singular at f32's resolution (f32 cannot
/// tell an exactly singular pose from a nearly singular one: it never answers `CLAVEL_SINGULAR`
/// for a Jacobian).
///
/// # Safety
/// Non-null pointers must point to a readable robot, 3 readable floats and a writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_jacobians_f32(
    robot: *const clavel_robot_f32,
    p: *const f32,
    branch: c_uint,
    out: *mut clavel_pose_jacobians_f32,
) -> c_int {
    let (Some(r), Some(p)) = (get(robot), read::<f32, 3>(p)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some(th) = thresholds(r) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if branch > 7 || !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let m = abi::model32(r);
    let j = match checked_pose(&m, p, branch, th) {
        Ok((_, j)) => j,
        Err(s) => return code(s),
    };
    let result = clavel_pose_jacobians_f32 {
        direct: j.direct,
        inverse: j.inverse,
        ik_jacobian: j.ik_jacobian,
        condition: j.condition,
        measure: j.measure,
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
        return code(CLAVEL_NEAR_SINGULAR);
    }
    *out = result;
    code(CLAVEL_OK)
}

/// As `clavel_segment_speed_f64`, in f32; `CLAVEL_NEAR_SINGULAR` when a sample fails the
/// thresholds of `clavel_fk_f32`.
///
/// # Safety
/// As `clavel_segment_speed_f64`, with floats.
#[no_mangle]
pub unsafe extern "C" fn clavel_segment_speed_f32(
    robot: *const clavel_robot_f32,
    p0: *const f32,
    p1: *const f32,
    max_rate: *const f32,
    max_accel: *const f32,
    branch: c_uint,
    speed: *mut f32,
) -> c_int {
    let (Some(r), Some(p0), Some(p1), Some(rate), Some(accel)) = (
        get(robot),
        read::<f32, 3>(p0),
        read::<f32, 3>(p1),
        read::<f32, 3>(max_rate),
        read::<f32, 3>(max_accel),
    ) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some((measure_min, condition_max)) = thresholds(r) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if branch > 7 || !writable(speed) {
        return code(CLAVEL_BAD_INPUT);
    }
    let m = abi::model32(r);
    // Reason::SingularJacobian stands for "near singular" out of the closure.
    let mut near = false;
    let result =
        generic::segment_speed(
            &m,
            p0,
            p1,
            rate,
            accel,
            branch,
            |legs| match generic::jacobians(&m, legs) {
                Ok(j) if j.measure >= measure_min && j.condition <= condition_max => Ok(()),
                Ok(_) => {
                    near = true;
                    Err(Reason::SingularJacobian)
                }
                Err(e) => Err(e),
            },
        );
    match result {
        _ if near => code(CLAVEL_NEAR_SINGULAR),
        Ok(v) if v.is_finite() && v >= 0.0 => {
            *speed = v;
            code(CLAVEL_OK)
        }
        Ok(_) => code(CLAVEL_BAD_INPUT),
        Err(e) => code(near_status(e)),
    }
}

/// Writes the `f32` table of the `f64` envelope `env` into the caller's arrays `rin` and
/// `rout` (`len` floats each, `len` = `env->len`) and `*out` (pointing at them): `z0`, `dz`
/// rounded to nearest, each piece's |rin| rounded up and rout rounded down (a piece the `f64`
/// query cannot use becomes [+INFINITY, -INFINITY]), so that every `f32` piece lies inside
/// its `f64` piece. Computed in `f64` (once, on the host or in a slow path).
/// `CLAVEL_BAD_INPUT` for an invalid `env` (as `clavel_envelope_contains_f64`), a `len` other
/// than `env->len`, or a layout an `f32` table cannot hold (more than 2^20 slabs or 2^16
/// sectors, `z0` or the top not finite in `f32`, `dz` rounding to 0). Nothing is written
/// unless `CLAVEL_OK`.
///
/// # Safety
/// `env` as for `clavel_envelope_contains_f64`; non-null, aligned `rin` and `rout` must hold
/// `len` writable floats each (not overlapping the `f64` arrays), `out` a writable struct.
#[no_mangle]
pub unsafe extern "C" fn clavel_envelope_to_f32(
    env: *const clavel_envelope_f64,
    rin: *mut f32,
    rout: *mut f32,
    len: usize,
    out: *mut clavel_envelope_f32,
) -> c_int {
    let Some(e) = get(env) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some(t) = abi::table(e) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if len != e.len
        || !writable(rin)
        || !writable(rout)
        || !writable(out)
        || len > (isize::MAX as usize) / 4
    {
        return code(CLAVEL_BAD_INPUT);
    }
    let (z0, dz) = (t.layout.z0 as f32, t.layout.dz as f32);
    if !crate::envelope32::layout_valid(z0, dz, t.layout.slabs, t.layout.sectors) {
        return code(CLAVEL_BAD_INPUT);
    }
    let rin_out = core::slice::from_raw_parts_mut(rin, len);
    let rout_out = core::slice::from_raw_parts_mut(rout, len);
    if crate::envelope32::conservative_f32(&t, rin_out, rout_out).is_none() {
        return code(CLAVEL_BAD_INPUT);
    }
    *out = clavel_envelope_f32 {
        z0,
        dz,
        slabs: t.layout.slabs,
        sectors: t.layout.sectors,
        rin,
        rout,
        len,
    };
    code(CLAVEL_OK)
}

/// As `clavel_envelope_contains_f64`, in single precision on an `f32` table, and
/// conservative: `*inside` = 1 only where `clavel_envelope_contains_f64` on the `f64` table
/// the `f32` one was written from (`clavel_envelope_to_f32`) gives 1 as well; a point within
/// about 1e-6 (relative) of a cell's boundary may be refused (0) where the `f64` query
/// accepts it. `CLAVEL_BAD_INPUT` for an invalid table (as the `f64` query, and more than
/// 2^20 slabs or 2^16 sectors) or a non-finite `p`.
///
/// # Safety
/// Non-null pointers must point to a readable struct whose arrays hold `len` readable floats,
/// 3 readable floats and a writable int.
#[no_mangle]
pub unsafe extern "C" fn clavel_envelope_contains_f32(
    env: *const clavel_envelope_f32,
    p: *const f32,
    inside: *mut c_int,
) -> c_int {
    let (Some(e), Some(p)) = (get(env), read::<f32, 3>(p)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some(t) = abi::table32(e) else {
        return code(CLAVEL_BAD_INPUT);
    };
    if !finite(&p) || !writable(inside) {
        return code(CLAVEL_BAD_INPUT);
    }
    *inside = t.contains(p) as c_int;
    code(CLAVEL_OK)
}

/// As `clavel_envelope_clip_f64`, in single precision on an `f32` table: the last point
/// `out[0..3]` of the move from `p0` to `p1` up to which the move is inside the envelope, to
/// single precision (`p1` when the whole move is); the point is one that
/// `clavel_envelope_contains_f32`, and so `clavel_envelope_contains_f64`, accepts.
/// `CLAVEL_OUTSIDE_ENVELOPE` when `clavel_envelope_contains_f32` refuses `p0`;
/// `CLAVEL_BAD_INPUT` as `clavel_envelope_contains_f32`. `out` is written only on `CLAVEL_OK`.
///
/// # Safety
/// As `clavel_envelope_contains_f32`, with 3 readable floats each in `p0`, `p1` and 3
/// writable in `out`.
#[no_mangle]
pub unsafe extern "C" fn clavel_envelope_clip_f32(
    env: *const clavel_envelope_f32,
    p0: *const f32,
    p1: *const f32,
    out: *mut f32,
) -> c_int {
    let (Some(e), Some(p0), Some(p1)) = (get(env), read::<f32, 3>(p0), read::<f32, 3>(p1)) else {
        return code(CLAVEL_BAD_INPUT);
    };
    let Some(t) = abi::table32(e) else {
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
        // clip returns a contained point; were it ever not so, the start is the last point
        // known inside.
        _ => {
            write(out, p0);
            code(CLAVEL_OK)
        }
    }
}
