//! What every function of the ABI shares: reading pointers (null and misaligned ones refused),
//! the statuses of the core's errors, and the conversions between the C structs and the core's
//! values.

use crate::clavel_status::{self, *};
use crate::types::*;
use clavel_core::envelope::{Layout, Table, PIECES};
use clavel_core::geometry::LegFrame;
use clavel_core::limits::Checks;
use clavel_core::{Geometry, GeometryError, Leg, Limits, Model, PoseError, Reason};
use core::ffi::c_int;

/// The status as the `int` the functions return.
#[inline(always)]
pub(crate) fn code(s: clavel_status) -> c_int {
    s as c_int
}

/// A shared reference from a C pointer, or `None` when it is null or misaligned.
///
/// # Safety
/// A non-null, aligned `ptr` must point to a readable `T` (the C caller's promise).
#[inline(always)]
pub(crate) unsafe fn get<'a, T>(ptr: *const T) -> Option<&'a T> {
    if ptr.is_null() || !(ptr as usize).is_multiple_of(core::mem::align_of::<T>()) {
        None
    } else {
        Some(&*ptr)
    }
}

/// `n` values from a C array pointer, or `None` when it is null or misaligned.
///
/// # Safety
/// A non-null, aligned `ptr` must point to `N` readable values.
#[inline(always)]
pub(crate) unsafe fn read<T: Copy, const N: usize>(ptr: *const T) -> Option<[T; N]> {
    if ptr.is_null() || !(ptr as usize).is_multiple_of(core::mem::align_of::<T>()) {
        None
    } else {
        Some(*ptr.cast::<[T; N]>())
    }
}

/// Writes `N` values through a C array pointer; false (nothing written) when it is null or
/// misaligned.
///
/// # Safety
/// A non-null, aligned `ptr` must point to `N` writable values.
#[inline(always)]
pub(crate) unsafe fn write<T: Copy, const N: usize>(ptr: *mut T, v: [T; N]) -> bool {
    if ptr.is_null() || !(ptr as usize).is_multiple_of(core::mem::align_of::<T>()) {
        false
    } else {
        *ptr.cast::<[T; N]>() = v;
        true
    }
}

/// Whether an output pointer can be written (not null, aligned).
#[inline(always)]
pub(crate) fn writable<T>(ptr: *mut T) -> bool {
    !ptr.is_null() && (ptr as usize).is_multiple_of(core::mem::align_of::<T>())
}

/// The status of a core error.
#[cold]
pub(crate) fn status_of(e: PoseError) -> clavel_status {
    match e.reason {
        Reason::ForearmTooShortAcrossY
        | Reason::TooFarInLegPlane
        | Reason::TooCloseInLegPlane
        | Reason::ForearmsCannotMeet => CLAVEL_UNREACHABLE,
        Reason::WristOnShoulderAxis
        | Reason::CollinearSphereCentres
        | Reason::SingularJacobian
        | Reason::ClosedFormDegenerate => CLAVEL_SINGULAR,
        Reason::ActuatorLimit | Reason::ElbowConeLimit | Reason::PlatformConeLimit => {
            CLAVEL_JOINT_LIMIT
        }
        Reason::NonFiniteInput | Reason::InconsistentPose | Reason::NotIdealLegs => {
            CLAVEL_BAD_INPUT
        }
    }
}

/// The status of a constructor's error (every one is bad input).
#[cold]
pub(crate) fn geometry_status(_: GeometryError) -> clavel_status {
    CLAVEL_BAD_INPUT
}

#[inline(always)]
pub(crate) fn finite<const N: usize>(v: &[f64; N]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The core's frame from the C struct's: a copy.
#[inline(always)]
pub(crate) fn frame(f: &clavel_frame_f64) -> LegFrame {
    *frame_ref(f)
}

// The C frame and the core's `LegFrame` are both `repr(C)` with the same f64 fields in the same
// order: the same layout, checked here field by field.
const _: () = {
    use core::mem::{align_of, offset_of, size_of};
    assert!(size_of::<clavel_frame_f64>() == size_of::<LegFrame>());
    assert!(align_of::<clavel_frame_f64>() == align_of::<LegFrame>());
    assert!(offset_of!(clavel_frame_f64, x) == offset_of!(LegFrame, x));
    assert!(offset_of!(clavel_frame_f64, y) == offset_of!(LegFrame, y));
    assert!(offset_of!(clavel_frame_f64, z) == offset_of!(LegFrame, z));
    assert!(offset_of!(clavel_frame_f64, shoulder) == offset_of!(LegFrame, shoulder));
    assert!(offset_of!(clavel_frame_f64, offset) == offset_of!(LegFrame, offset));
    assert!(offset_of!(clavel_frame_f64, sphere_base) == offset_of!(LegFrame, sphere_base));
    assert!(offset_of!(clavel_frame_f64, a) == offset_of!(LegFrame, a));
    assert!(offset_of!(clavel_frame_f64, b) == offset_of!(LegFrame, b));
    assert!(offset_of!(clavel_frame_f64, inv_2a) == offset_of!(LegFrame, inv_2a));
    assert!(offset_of!(clavel_frame_f64, inv_b) == offset_of!(LegFrame, inv_b));
    assert!(offset_of!(clavel_frame_f64, reach) == offset_of!(LegFrame, reach));
};

/// The C frame seen as the core's, without a copy (the per-call path of the inverse
/// kinematics).
#[inline(always)]
pub(crate) fn frame_ref(f: &clavel_frame_f64) -> &LegFrame {
    // SAFETY: the same layout (checked above), every field an f64 (any bits are a value).
    unsafe { &*(f as *const clavel_frame_f64).cast::<LegFrame>() }
}

/// The core's limit checks from the C struct's.
#[inline(always)]
pub(crate) fn checks(c: &clavel_checks_f64) -> Checks {
    if c.active == 0 {
        return Checks::NONE;
    }
    Checks {
        active: true,
        actuator: c.actuator,
        elbow_axis: c.elbow_axis,
        platform_axis: c.platform_axis,
        elbow_cos: c.elbow_cos,
        platform_cos: c.platform_cos,
    }
}

/// The core's model from the C struct's derived fields.
#[inline(always)]
pub(crate) fn model(r: &clavel_robot_f64) -> Model {
    Model {
        frames: [
            frame(&r.frames[0]),
            frame(&r.frames[1]),
            frame(&r.frames[2]),
        ],
        checks: checks(&r.checks),
        reach: r.reach,
    }
}

pub(crate) fn leg_of(l: &clavel_leg_f64) -> Leg {
    Leg {
        shoulder: l.shoulder,
        axis: l.axis,
        zero_direction: l.zero_direction,
        upper_arm: l.upper_arm,
        forearm: l.forearm,
        platform_joint: l.platform_joint,
    }
}

pub(crate) fn c_leg(l: &Leg) -> clavel_leg_f64 {
    clavel_leg_f64 {
        shoulder: l.shoulder,
        axis: l.axis,
        zero_direction: l.zero_direction,
        upper_arm: l.upper_arm,
        forearm: l.forearm,
        platform_joint: l.platform_joint,
    }
}

pub(crate) fn limits_of(l: &clavel_limits_f64) -> Limits {
    Limits {
        actuator: l.actuator,
        elbow_cone: l.elbow_cone,
        elbow_axis: l.elbow_axis,
        platform_cone: l.platform_cone,
        platform_axis: l.platform_axis,
    }
}

pub(crate) fn c_limits(l: &Limits) -> clavel_limits_f64 {
    clavel_limits_f64 {
        actuator: l.actuator,
        elbow_cone: l.elbow_cone,
        elbow_axis: l.elbow_axis,
        platform_cone: l.platform_cone,
        platform_axis: l.platform_axis,
    }
}

fn c_frame(f: &LegFrame) -> clavel_frame_f64 {
    clavel_frame_f64 {
        x: f.x,
        y: f.y,
        z: f.z,
        shoulder: f.shoulder,
        offset: f.offset,
        sphere_base: f.sphere_base,
        a: f.a,
        b: f.b,
        inv_2a: f.inv_2a,
        inv_b: f.inv_b,
        reach: f.reach,
    }
}

/// The C struct of a validated geometry.
pub(crate) fn c_robot(g: &Geometry) -> clavel_robot_f64 {
    let c = g.checks();
    clavel_robot_f64 {
        legs: g.legs().map(|l| c_leg(&l)),
        limits: c_limits(g.limits()),
        frames: [
            c_frame(g.frame(0)),
            c_frame(g.frame(1)),
            c_frame(g.frame(2)),
        ],
        checks: clavel_checks_f64 {
            active: c.active as u32,
            actuator: c.actuator,
            elbow_axis: c.elbow_axis,
            platform_axis: c.platform_axis,
            elbow_cos: c.elbow_cos,
            platform_cos: c.platform_cos,
        },
        reach: g.reach(),
    }
}

/// The geometry of the C struct's legs and limits, validated (as the core's constructors do).
pub(crate) fn geometry(
    legs: &[clavel_leg_f64; 3],
    limits: &clavel_limits_f64,
) -> Result<Geometry, clavel_status> {
    let g = Geometry::from_legs(legs.each_ref().map(leg_of)).map_err(geometry_status)?;
    g.with_limits(limits_of(limits)).map_err(geometry_status)
}

/// The core's table of a C envelope, or `None` when its layout or lengths are invalid.
///
/// # Safety
/// Non-null, aligned arrays must hold `len` readable doubles.
pub(crate) unsafe fn table<'a>(e: &clavel_envelope_f64) -> Option<Table<'a>> {
    let layout = Layout {
        z0: e.z0,
        dz: e.dz,
        slabs: e.slabs,
        sectors: e.sectors,
    };
    let n = e.slabs.checked_mul(e.sectors)?.checked_mul(PIECES)?;
    if n != e.len || n > (isize::MAX as usize) / 8 || !layout.is_valid() {
        return None;
    }
    let ok = |ptr: *const f64| !ptr.is_null() && (ptr as usize).is_multiple_of(8);
    if !ok(e.rin) || !ok(e.rout) {
        return None;
    }
    let t = Table {
        layout,
        rin: core::slice::from_raw_parts(e.rin, n),
        rout: core::slice::from_raw_parts(e.rout, n),
    };
    t.is_valid().then_some(t)
}

/// The `f32` table of a C envelope, or `None` when its layout or lengths are invalid.
///
/// # Safety
/// Non-null, aligned arrays must hold `len` readable floats.
pub(crate) unsafe fn table32<'a>(
    e: &clavel_envelope_f32,
) -> Option<crate::envelope32::Table32<'a>> {
    let n = e.slabs.checked_mul(e.sectors)?.checked_mul(PIECES)?;
    if n != e.len || n > (isize::MAX as usize) / 4 {
        return None;
    }
    let ok = |ptr: *const f32| !ptr.is_null() && (ptr as usize).is_multiple_of(4);
    if !ok(e.rin) || !ok(e.rout) {
        return None;
    }
    let t = crate::envelope32::Table32 {
        z0: e.z0,
        dz: e.dz,
        slabs: e.slabs,
        sectors: e.sectors,
        rin: core::slice::from_raw_parts(e.rin, n),
        rout: core::slice::from_raw_parts(e.rout, n),
    };
    t.is_valid().then_some(t)
}

// -- f32 ----------------------------------------------------------------------------------------

use clavel_core::generic;

/// The generic frame of the C struct's.
#[inline(always)]
pub(crate) fn frame32(f: &clavel_frame_f32) -> generic::Frame<f32> {
    generic::Frame {
        x: f.x,
        y: f.y,
        z: f.z,
        shoulder: f.shoulder,
        offset: f.offset,
        sphere_base: f.sphere_base,
        a: f.a,
        b: f.b,
        inv_2a: f.inv_2a,
        inv_b: f.inv_b,
        reach: f.reach,
    }
}

/// The generic checks of the C struct's.
#[inline(always)]
pub(crate) fn checks32(c: &clavel_checks_f32) -> generic::Checks<f32> {
    if c.active == 0 {
        return generic::Checks::none();
    }
    generic::Checks {
        active: true,
        actuator: c.actuator,
        elbow_axis: c.elbow_axis,
        platform_axis: c.platform_axis,
        elbow_cos: c.elbow_cos,
        platform_cos: c.platform_cos,
    }
}

/// The generic model of the C struct's derived fields.
#[inline(always)]
pub(crate) fn model32(r: &clavel_robot_f32) -> generic::Model<f32> {
    generic::Model {
        frames: [
            frame32(&r.frames[0]),
            frame32(&r.frames[1]),
            frame32(&r.frames[2]),
        ],
        checks: checks32(&r.checks),
        reach: r.reach,
    }
}

fn w3(v: [f32; 3]) -> [f64; 3] {
    v.map(f64::from)
}

fn n3(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// The largest |cos| between an f32 leg's zero direction and its axis taken as f32 rounding
/// of perpendicular directions (f32's unit roundoff is 6e-8; the core's own tolerance, 1e-9, is
/// below it).
pub(crate) const F32_PERPENDICULAR_TOLERANCE: f64 = 1e-6;

/// The f64 legs of the C struct's: widened exactly, then each zero direction's component along
/// its axis removed when it is within [`F32_PERPENDICULAR_TOLERANCE`] (the rounding of
/// perpendicular directions to f32), so that the core accepts them; a larger one is left for the
/// core to refuse.
pub(crate) fn legs_widened(legs: &[clavel_leg_f32; 3]) -> [clavel_leg_f64; 3] {
    legs.each_ref().map(|l| {
        let k = w3(l.axis);
        let mut u = w3(l.zero_direction);
        let kk = k[0] * k[0] + k[1] * k[1] + k[2] * k[2];
        let uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        let uk = u[0] * k[0] + u[1] * k[1] + u[2] * k[2];
        if kk > 0.0
            && uu > 0.0
            && (uk * uk) <= F32_PERPENDICULAR_TOLERANCE * F32_PERPENDICULAR_TOLERANCE * kk * uu
        {
            let c = uk / kk;
            u = [u[0] - c * k[0], u[1] - c * k[1], u[2] - c * k[2]];
        }
        clavel_leg_f64 {
            shoulder: w3(l.shoulder),
            axis: k,
            zero_direction: u,
            upper_arm: f64::from(l.upper_arm),
            forearm: f64::from(l.forearm),
            platform_joint: w3(l.platform_joint),
        }
    })
}

/// The f64 limits of the C struct's (exact; +-inf stay infinite).
pub(crate) fn limits_widened(l: &clavel_limits_f32) -> clavel_limits_f64 {
    clavel_limits_f64 {
        actuator: l.actuator.map(|r| r.map(f64::from)),
        elbow_cone: w3(l.elbow_cone),
        elbow_axis: l.elbow_axis.map(w3),
        platform_cone: w3(l.platform_cone),
        platform_axis: l.platform_axis.map(w3),
    }
}

/// The f32 limits of the core's, rounded.
pub(crate) fn c_limits32(l: &Limits) -> clavel_limits_f32 {
    clavel_limits_f32 {
        actuator: l.actuator.map(|r| r.map(|x| x as f32)),
        elbow_cone: n3(l.elbow_cone),
        elbow_axis: l.elbow_axis.map(n3),
        platform_cone: n3(l.platform_cone),
        platform_axis: l.platform_axis.map(n3),
    }
}

/// [`c_robot32`], validated as `clavel_robot_update_f32` validates a robot: its rounded legs and
/// limits, widened back, must still make a robot (a range such as [1e-39, 2e-39] rad, valid in
/// f64, rounds to the empty [0, 0]). `CLAVEL_BAD_INPUT` when they do not.
pub(crate) fn c_robot32_checked(g: &Geometry) -> Result<clavel_robot_f32, clavel_status> {
    let r = c_robot32(g);
    match geometry(&legs_widened(&r.legs), &limits_widened(&r.limits)) {
        Ok(_) => Ok(r),
        Err(_) => Err(CLAVEL_BAD_INPUT),
    }
}

/// The C f32 struct of a validated geometry: its f64 derived data rounded to f32 (the nearest
/// single-precision robot), with the default refusal thresholds.
pub(crate) fn c_robot32(g: &Geometry) -> clavel_robot_f32 {
    let m: generic::Model<f32> = generic::Model::from_core(g);
    let f = |f: &generic::Frame<f32>| clavel_frame_f32 {
        x: f.x,
        y: f.y,
        z: f.z,
        shoulder: f.shoulder,
        offset: f.offset,
        sphere_base: f.sphere_base,
        a: f.a,
        b: f.b,
        inv_2a: f.inv_2a,
        inv_b: f.inv_b,
        reach: f.reach,
    };
    let c = &m.checks;
    clavel_robot_f32 {
        legs: g.legs().map(|l| clavel_leg_f32 {
            shoulder: n3(l.shoulder),
            axis: n3(l.axis),
            zero_direction: n3(l.zero_direction),
            upper_arm: l.upper_arm as f32,
            forearm: l.forearm as f32,
            platform_joint: n3(l.platform_joint),
        }),
        limits: c_limits32(g.limits()),
        frames: [f(&m.frames[0]), f(&m.frames[1]), f(&m.frames[2])],
        checks: clavel_checks_f32 {
            active: c.active as u32,
            actuator: c.actuator,
            elbow_axis: c.elbow_axis,
            platform_axis: c.platform_axis,
            elbow_cos: c.elbow_cos,
            platform_cos: c.platform_cos,
        },
        reach: m.reach,
        near_singular_measure: crate::CLAVEL_F32_MEASURE_MIN,
        near_singular_condition: crate::CLAVEL_F32_CONDITION_MAX,
        near_singular_angle: crate::CLAVEL_F32_ANGLE_MAX,
    }
}

/// The status of a generic failure.
#[cold]
pub(crate) fn status_of_reason(r: Reason) -> clavel_status {
    status_of(PoseError::pose(r))
}
