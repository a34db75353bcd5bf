//! Robots from firmware parameter sets (Klipper, RepRapFirmware, FluidNC, grblHAL), converted as
//! `python/clavel/firmware/*` converts them: the settings (mm, degrees) as the decimals they
//! stand for (a double's shortest decimal), scaled to metres and radians and rounded once.
//! The robot is in clavel's base frame (metres), as the Python API's `from_klipper`, `from_rrf`,
//! `from_fluidnc`, `from_grblhal` give it; a firmware's own positions map to it as
//! `docs/CONVENTIONS.md` says (e.g. Klipper's: turned by -30 degrees, z from the shoulders).
//!
//! Exactness: millimetres to metres and the sums of two decimals (R = r + shoulder_radius, a
//! stepper angle - 30) are exact decimal arithmetic rounded once (the decimal is parsed by
//! `core`'s correctly rounded parser); degrees to radians and a triangle's side to its inradius
//! are double-double products rounded once (correctly rounded but in a near-tie, below 1e-30
//! relative).

use crate::abi::{self, code, read, writable};
use crate::clavel_status::{self, *};
use crate::types::*;
use clavel_core::{Geometry, Leg, Limits};
use core::ffi::c_int;
use core::fmt::Write;

/// A decimal m 10^e (m >= 0) and its sign.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Decimal {
    negative: bool,
    m: u128,
    e: i32,
}

struct Buf {
    b: [u8; 96],
    n: usize,
}

impl Write for Buf {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let bytes = s.as_bytes();
        if self.n + bytes.len() > self.b.len() {
            return Err(core::fmt::Error);
        }
        self.b[self.n..self.n + bytes.len()].copy_from_slice(bytes);
        self.n += bytes.len();
        Ok(())
    }
}

impl Decimal {
    /// The shortest decimal of a finite double (what Python's `repr` writes).
    fn of(x: f64) -> Option<Decimal> {
        if !x.is_finite() {
            return None;
        }
        let mut buf = Buf { b: [0; 96], n: 0 };
        // `{:e}` writes the shortest round-trip digits: d.ddddde[-]x.
        write!(buf, "{:e}", x.abs()).ok()?;
        let s = core::str::from_utf8(&buf.b[..buf.n]).ok()?;
        let (mant, exp) = s.split_once('e')?;
        let exp: i32 = exp.parse().ok()?;
        let (int, frac) = mant.split_once('.').unwrap_or((mant, ""));
        let mut m: u128 = 0;
        for c in int.bytes().chain(frac.bytes()) {
            m = m.checked_mul(10)?.checked_add(u128::from(c - b'0'))?;
        }
        Some(Decimal {
            negative: x.is_sign_negative() && m != 0,
            m,
            e: exp - frac.len() as i32,
        })
    }

    /// An integer.
    fn int(v: i64) -> Decimal {
        Decimal {
            negative: v < 0,
            m: v.unsigned_abs() as u128,
            e: 0,
        }
    }

    /// Times 10^k.
    fn scale(self, k: i32) -> Decimal {
        Decimal {
            e: self.e + k,
            ..self
        }
    }

    /// The exact sum, or `None` when the exponents are too far apart for 128 bits.
    fn add(self, o: Decimal) -> Option<Decimal> {
        let e = self.e.min(o.e);
        let up = |d: Decimal| -> Option<i128> {
            let k = u32::try_from(d.e - e).ok()?;
            let m = i128::try_from(d.m.checked_mul(10u128.checked_pow(k)?)?).ok()?;
            Some(if d.negative { -m } else { m })
        };
        let s = up(self)?.checked_add(up(o)?)?;
        Some(Decimal {
            negative: s < 0,
            m: s.unsigned_abs(),
            e,
        })
    }

    /// The nearest double (core's parser is correctly rounded).
    fn to_f64(self) -> Option<f64> {
        let mut buf = Buf { b: [0; 96], n: 0 };
        write!(
            buf,
            "{}{}e{}",
            if self.negative { "-" } else { "" },
            self.m,
            self.e
        )
        .ok()?;
        core::str::from_utf8(&buf.b[..buf.n]).ok()?.parse().ok()
    }

    /// The decimal as a double-double (hi + lo), to about 2^-104 relative.
    fn to_dd(self) -> Option<(f64, f64)> {
        // m in double-double (exact below 2^106), then times or divided by 10^|e| in steps of
        // 10^22 at most (exact doubles).
        let hi = self.m as f64;
        let rest = self.m as i128 - hi as i128;
        let mut x = (hi, rest as f64);
        let mut e = self.e;
        while e != 0 {
            let k = e.clamp(-22, 22);
            let p = libm::pow(10.0, f64::from(k.abs()));
            x = if k > 0 {
                dd_mul_d(x, p)
            } else {
                dd_div_d(x, p)
            };
            e -= k;
        }
        let s = if self.negative { -1.0 } else { 1.0 };
        Some((s * x.0, s * x.1)).filter(|v| v.0.is_finite())
    }
}

/// a * b exactly as hi + lo.
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, libm::fma(a, b, -p))
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn dd_mul_d(x: (f64, f64), d: f64) -> (f64, f64) {
    let (p, e) = two_prod(x.0, d);
    two_sum(p, e + x.1 * d)
}

fn dd_mul(x: (f64, f64), y: (f64, f64)) -> (f64, f64) {
    let (p, e) = two_prod(x.0, y.0);
    two_sum(p, e + (x.0 * y.1 + x.1 * y.0))
}

fn dd_div_d(x: (f64, f64), d: f64) -> (f64, f64) {
    let q1 = x.0 / d;
    let (p, e) = two_prod(q1, d);
    let r = (x.0 - p - e) + x.1;
    two_sum(q1, r / d)
}

/// pi / 180 as a double-double.
const PI_180: (f64, f64) = (0.017453292519943295, 2.9486522708701687e-19);
/// 1 / (2000 sqrt 3) as a double-double: a triangle's side (mm) to its inradius (m).
const INRADIUS_PER_SIDE: (f64, f64) = (0.0002886751345948129, -1.6234605673881165e-20);

/// Degrees (a decimal) to radians, rounded once.
fn deg_to_rad(d: Decimal) -> Option<f64> {
    let x = dd_mul(d.to_dd()?, PI_180);
    Some(x.0 + x.1)
}

/// Millimetres (a double's decimal) to metres, rounded once.
fn mm_to_m(mm: f64) -> Option<f64> {
    Decimal::of(mm)?.scale(-3).to_f64()
}

/// A triangle's side (mm) to its inradius (m): side / (2000 sqrt 3), rounded once.
fn side_to_radius(side_mm: f64) -> Option<f64> {
    let x = dd_mul(Decimal::of(side_mm)?.to_dd()?, INRADIUS_PER_SIDE);
    Some(x.0 + x.1)
}

/// r and R of Klipper's / RRF's R - r (mm) and the platform radius (m; not positive or not
/// finite: the default, R - r in metres, so R = 2 r).
fn radii(difference_mm: f64, platform_radius: f64) -> Option<(f64, f64)> {
    let d = Decimal::of(difference_mm)?.scale(-3);
    let r = if platform_radius.is_finite() && platform_radius > 0.0 {
        platform_radius
    } else {
        d.to_f64()?
    };
    let big_r = Decimal::of(r)?.add(d)?.to_f64()?;
    Some((big_r, r))
}

fn finish(
    g: Result<Geometry, clavel_status>,
    out64: *mut clavel_robot_f64,
    out32: *mut clavel_robot_f32,
) -> c_int {
    match g {
        Ok(g) => {
            // SAFETY: the callers checked the one pointer that is not null.
            unsafe {
                if !out64.is_null() {
                    *out64 = abi::c_robot(&g);
                } else {
                    match abi::c_robot32_checked(&g) {
                        Ok(r) => *out32 = r,
                        Err(s) => return code(s),
                    }
                }
            }
            code(CLAVEL_OK)
        }
        Err(s) => code(s),
    }
}

fn build(legs: [Leg; 3], limits: Limits) -> Result<Geometry, clavel_status> {
    Geometry::from_legs(legs)
        .and_then(|g| g.with_limits(limits))
        .map_err(abi::geometry_status)
}

/// Klipper's rotary delta (all in mm and degrees as in printer.cfg).
fn klipper(
    shoulder_radius: f64,
    upper: [f64; 3],
    lower: [f64; 3],
    angles: [f64; 3],
    platform_radius: f64,
) -> Result<Geometry, clavel_status> {
    let bad = CLAVEL_BAD_INPUT;
    if shoulder_radius.is_nan() || shoulder_radius <= 0.0 {
        return Err(bad);
    }
    let (big_r, r) = radii(shoulder_radius, platform_radius).ok_or(bad)?;
    let mut legs = [Leg::ideal(1.0, 1.0, 1.0, 1.0, 0.0); 3];
    for i in 0..3 {
        let phi = deg_to_rad(
            Decimal::of(angles[i])
                .ok_or(bad)?
                .add(Decimal::int(-30))
                .ok_or(bad)?,
        )
        .ok_or(bad)?;
        let a = mm_to_m(upper[i]).ok_or(bad)?;
        let b = mm_to_m(lower[i]).ok_or(bad)?;
        legs[i] = Leg::ideal(big_r, r, a, b, phi);
    }
    build(legs, Limits::NONE)
}

/// RepRapFirmware's rotary delta (M669 K10: R, U, L, H, X/Y/Z, A, in mm and degrees).
#[allow(clippy::too_many_arguments)]
fn rrf(
    delta_radius: f64,
    arm: [f64; 3],
    rod: [f64; 3],
    bearing_height: [f64; 3],
    correction: [f64; 3],
    arm_angle: Option<[f64; 2]>,
    platform_radius: f64,
) -> Result<Geometry, clavel_status> {
    let bad = CLAVEL_BAD_INPUT;
    if delta_radius.is_nan() || delta_radius <= 0.0 {
        return Err(bad);
    }
    let (big_r, r) = radii(delta_radius, platform_radius).ok_or(bad)?;
    const TOWERS: [i64; 3] = [-150, -30, 90];
    let h0 = Decimal::of(bearing_height[0]).ok_or(bad)?;
    let mut legs = [Leg::ideal(1.0, 1.0, 1.0, 1.0, 0.0); 3];
    for i in 0..3 {
        let deg = Decimal::int(TOWERS[i])
            .add(Decimal::of(correction[i]).ok_or(bad)?)
            .and_then(|d| d.add(Decimal::int(150)))
            .ok_or(bad)?;
        let phi = deg_to_rad(deg).ok_or(bad)?;
        let a = mm_to_m(arm[i]).ok_or(bad)?;
        let b = mm_to_m(rod[i]).ok_or(bad)?;
        let h = Decimal::of(bearing_height[i]).ok_or(bad)?;
        let neg_h0 = Decimal {
            negative: !h0.negative && h0.m != 0,
            ..h0
        };
        let rise = h.add(neg_h0).ok_or(bad)?.scale(-3).to_f64().ok_or(bad)?;
        let mut leg = Leg::ideal(big_r, r, a, b, phi);
        if rise != 0.0 {
            leg.shoulder[2] = rise;
        }
        legs[i] = leg;
    }
    let mut limits = Limits::NONE;
    if let Some([lo, hi]) = arm_angle {
        let lo = deg_to_rad(Decimal::of(lo).ok_or(bad)?).ok_or(bad)?;
        let hi = deg_to_rad(Decimal::of(hi).ok_or(bad)?).ok_or(bad)?;
        limits.actuator = [[lo, hi]; 3];
    }
    build(legs, limits)
}

/// The tutorial's (f, e, rf, re) in mm (FluidNC's and grblHAL's parameters).
fn tutorial(f: f64, e: f64, rf: f64, re: f64) -> Result<Geometry, clavel_status> {
    let bad = CLAVEL_BAD_INPUT;
    let big_r = side_to_radius(f).ok_or(bad)?;
    let r = side_to_radius(e).ok_or(bad)?;
    let a = mm_to_m(rf).ok_or(bad)?;
    let b = mm_to_m(re).ok_or(bad)?;
    Geometry::with_default_legs(big_r, r, a, b).map_err(abi::geometry_status)
}

/// grblHAL's settings $641 (forearm), $642 (upper arm), $643 (base triangle side), $644
/// (effector triangle side) in mm, and the travel check: when `home_angle_deg` ($646) is
/// finite every leg's actuator range is [-$648, -$646] in radians ($648 = 0: no lower end).
fn grblhal(s: [f64; 4], home_angle: f64, max_angle: f64) -> Result<Geometry, clavel_status> {
    let bad = CLAVEL_BAD_INPUT;
    let g = tutorial(s[2], s[3], s[1], s[0])?;
    if !home_angle.is_finite() {
        return Ok(g);
    }
    let neg = |x: f64| -> Option<f64> {
        let d = Decimal::of(x)?;
        deg_to_rad(Decimal {
            negative: !d.negative && d.m != 0,
            ..d
        })
    };
    let hi = neg(home_angle).ok_or(bad)?;
    let lo = if max_angle == 0.0 {
        f64::NEG_INFINITY
    } else {
        neg(max_angle).ok_or(bad)?
    };
    let mut limits = Limits::NONE;
    limits.actuator = [[lo, hi]; 3];
    g.with_limits(limits).map_err(abi::geometry_status)
}

/// The robot of Klipper's rotary delta settings, as `clavel.firmware.klipper.from_klipper`:
/// `shoulder_radius` (R - r, mm), per stepper (a, b, c) `upper_arm_length[3]`,
/// `lower_arm_length[3]` (mm) and `angle[3]` (degrees; Klipper's defaults 30, 150, 270), and the
/// platform radius r in metres (0 or less: the default, shoulder_radius / 1000, so R = 2 r).
/// The robot is in clavel's frame, metres (shoulder_height is the frame's z offset, not part of
/// it). `CLAVEL_BAD_INPUT` for settings that are not finite and positive or a robot that cannot
/// be built.
///
/// # Safety
/// Non-null pointers must point to readable arrays of the stated lengths and a writable robot.
#[no_mangle]
pub unsafe extern "C" fn clavel_klipper_robot_f64(
    shoulder_radius: f64,
    upper_arm_length: *const f64,
    lower_arm_length: *const f64,
    angle: *const f64,
    platform_radius: f64,
    out: *mut clavel_robot_f64,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let g = match (
        read::<f64, 3>(upper_arm_length),
        read::<f64, 3>(lower_arm_length),
        read::<f64, 3>(angle),
    ) {
        (Some(u), Some(l), Some(a)) => klipper(shoulder_radius, u, l, a, platform_radius),
        _ => Err(CLAVEL_BAD_INPUT),
    };
    finish(g, out, core::ptr::null_mut())
}

/// The robot of Klipper's rotary delta settings, as `clavel.firmware.klipper.from_klipper`:
/// `shoulder_radius` (R - r, mm), per stepper (a, b, c) `upper_arm_length[3]`,
/// `lower_arm_length[3]` (mm) and `angle[3]` (degrees; Klipper's defaults 30, 150, 270), and the
/// platform radius r in metres (0 or less: the default, shoulder_radius / 1000, so R = 2 r).
/// The robot is in clavel's frame, metres (shoulder_height is the frame's z offset, not part of
/// it). `CLAVEL_BAD_INPUT` for settings that are not finite and positive or a robot that cannot
/// be built.
///
/// The f32 robot: validated and derived in f64, rounded to f32.
///
/// # Safety
/// Non-null pointers must point to readable arrays of the stated lengths and a writable robot.
#[no_mangle]
pub unsafe extern "C" fn clavel_klipper_robot_f32(
    shoulder_radius: f64,
    upper_arm_length: *const f64,
    lower_arm_length: *const f64,
    angle: *const f64,
    platform_radius: f64,
    out: *mut clavel_robot_f32,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let g = match (
        read::<f64, 3>(upper_arm_length),
        read::<f64, 3>(lower_arm_length),
        read::<f64, 3>(angle),
    ) {
        (Some(u), Some(l), Some(a)) => klipper(shoulder_radius, u, l, a, platform_radius),
        _ => Err(CLAVEL_BAD_INPUT),
    };
    finish(g, core::ptr::null_mut(), out)
}

/// The robot of a RepRapFirmware rotary delta (M669 K10), as `clavel.firmware.rrf.from_rrf`:
/// `delta_radius` R (R - r, mm), per tower (A, B, C) `arm_length[3]` U, `rod_length[3]` L and
/// `bearing_height[3]` H (mm; a height other than tower A's moves that shoulder along z),
/// `tower_correction[3]` X, Y, Z (degrees), `arm_angle_limits[2]` A (min, max degrees: every
/// leg's actuator range; NULL: none), and the platform radius r in metres (0 or less: the
/// default, R / 1000). The robot is in clavel's frame, metres (tower A's bearing height is the
/// frame's z offset).
///
/// # Safety
/// Non-null pointers must point to readable arrays of the stated lengths and a writable robot.
#[no_mangle]
pub unsafe extern "C" fn clavel_rrf_robot_f64(
    delta_radius: f64,
    arm_length: *const f64,
    rod_length: *const f64,
    bearing_height: *const f64,
    tower_correction: *const f64,
    arm_angle_limits: *const f64,
    platform_radius: f64,
    out: *mut clavel_robot_f64,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let g = {
        let limits = if arm_angle_limits.is_null() {
            Some(None)
        } else {
            read::<f64, 2>(arm_angle_limits).map(Some)
        };
        match (
            read::<f64, 3>(arm_length),
            read::<f64, 3>(rod_length),
            read::<f64, 3>(bearing_height),
            read::<f64, 3>(tower_correction),
            limits,
        ) {
            (Some(u), Some(l), Some(h), Some(c), Some(a)) => {
                rrf(delta_radius, u, l, h, c, a, platform_radius)
            }
            _ => Err(CLAVEL_BAD_INPUT),
        }
    };
    finish(g, out, core::ptr::null_mut())
}

/// The robot of a RepRapFirmware rotary delta (M669 K10), as `clavel.firmware.rrf.from_rrf`:
/// `delta_radius` R (R - r, mm), per tower (A, B, C) `arm_length[3]` U, `rod_length[3]` L and
/// `bearing_height[3]` H (mm; a height other than tower A's moves that shoulder along z),
/// `tower_correction[3]` X, Y, Z (degrees), `arm_angle_limits[2]` A (min, max degrees: every
/// leg's actuator range; NULL: none), and the platform radius r in metres (0 or less: the
/// default, R / 1000). The robot is in clavel's frame, metres (tower A's bearing height is the
/// frame's z offset).
///
/// The f32 robot: validated and derived in f64, rounded to f32.
///
/// # Safety
/// Non-null pointers must point to readable arrays of the stated lengths and a writable robot.
#[no_mangle]
pub unsafe extern "C" fn clavel_rrf_robot_f32(
    delta_radius: f64,
    arm_length: *const f64,
    rod_length: *const f64,
    bearing_height: *const f64,
    tower_correction: *const f64,
    arm_angle_limits: *const f64,
    platform_radius: f64,
    out: *mut clavel_robot_f32,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let g = {
        let limits = if arm_angle_limits.is_null() {
            Some(None)
        } else {
            read::<f64, 2>(arm_angle_limits).map(Some)
        };
        match (
            read::<f64, 3>(arm_length),
            read::<f64, 3>(rod_length),
            read::<f64, 3>(bearing_height),
            read::<f64, 3>(tower_correction),
            limits,
        ) {
            (Some(u), Some(l), Some(h), Some(c), Some(a)) => {
                rrf(delta_radius, u, l, h, c, a, platform_radius)
            }
            _ => Err(CLAVEL_BAD_INPUT),
        }
    };
    finish(g, core::ptr::null_mut(), out)
}

/// The robot of FluidNC's parallel_delta settings (mm), as
/// `clavel.firmware.fluidnc.from_fluidnc`: R and r the inradii of the triangles of sides
/// `base_triangle_mm` and `end_effector_triangle_mm`, a = `crank_mm`, b = `linkage_mm`, the legs
/// at 0, 120, 240 degrees; metres.
///
/// # Safety
/// Non-null pointers must point to readable arrays of the stated lengths and a writable robot.
#[no_mangle]
pub unsafe extern "C" fn clavel_fluidnc_robot_f64(
    crank_mm: f64,
    base_triangle_mm: f64,
    linkage_mm: f64,
    end_effector_triangle_mm: f64,
    out: *mut clavel_robot_f64,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let g = tutorial(
        base_triangle_mm,
        end_effector_triangle_mm,
        crank_mm,
        linkage_mm,
    );
    finish(g, out, core::ptr::null_mut())
}

/// The robot of FluidNC's parallel_delta settings (mm), as
/// `clavel.firmware.fluidnc.from_fluidnc`: R and r the inradii of the triangles of sides
/// `base_triangle_mm` and `end_effector_triangle_mm`, a = `crank_mm`, b = `linkage_mm`, the legs
/// at 0, 120, 240 degrees; metres.
///
/// The f32 robot: validated and derived in f64, rounded to f32.
///
/// # Safety
/// Non-null pointers must point to readable arrays of the stated lengths and a writable robot.
#[no_mangle]
pub unsafe extern "C" fn clavel_fluidnc_robot_f32(
    crank_mm: f64,
    base_triangle_mm: f64,
    linkage_mm: f64,
    end_effector_triangle_mm: f64,
    out: *mut clavel_robot_f32,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let g = tutorial(
        base_triangle_mm,
        end_effector_triangle_mm,
        crank_mm,
        linkage_mm,
    );
    finish(g, core::ptr::null_mut(), out)
}

/// The robot of grblHAL's delta settings, as `clavel.firmware.grblhal.from_grblhal`:
/// `settings[4]` = $641 (forearm), $642 (upper arm), $643 (base triangle side), $644 (effector
/// triangle side), mm; `home_angle` $646 and `max_angle` $648 (degrees, down positive): with a
/// finite home angle every leg's actuator range is [-$648, -$646] in radians ($648 = 0: no
/// lower end); NAN: no range. Metres.
///
/// # Safety
/// Non-null pointers must point to readable arrays of the stated lengths and a writable robot.
#[no_mangle]
pub unsafe extern "C" fn clavel_grblhal_robot_f64(
    settings: *const f64,
    home_angle: f64,
    max_angle: f64,
    out: *mut clavel_robot_f64,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let g = match read::<f64, 4>(settings) {
        Some(s) => grblhal(s, home_angle, max_angle),
        None => Err(CLAVEL_BAD_INPUT),
    };
    finish(g, out, core::ptr::null_mut())
}

/// The robot of grblHAL's delta settings, as `clavel.firmware.grblhal.from_grblhal`:
/// `settings[4]` = $641 (forearm), $642 (upper arm), $643 (base triangle side), $644 (effector
/// triangle side), mm; `home_angle` $646 and `max_angle` $648 (degrees, down positive): with a
/// finite home angle every leg's actuator range is [-$648, -$646] in radians ($648 = 0: no
/// lower end); NAN: no range. Metres.
///
/// The f32 robot: validated and derived in f64, rounded to f32.
///
/// # Safety
/// Non-null pointers must point to readable arrays of the stated lengths and a writable robot.
#[no_mangle]
pub unsafe extern "C" fn clavel_grblhal_robot_f32(
    settings: *const f64,
    home_angle: f64,
    max_angle: f64,
    out: *mut clavel_robot_f32,
) -> c_int {
    if !writable(out) {
        return code(CLAVEL_BAD_INPUT);
    }
    let g = match read::<f64, 4>(settings) {
        Some(s) => grblhal(s, home_angle, max_angle),
        None => Err(CLAVEL_BAD_INPUT),
    };
    finish(g, core::ptr::null_mut(), out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals() {
        assert_eq!(
            Decimal::of(150.5),
            Some(Decimal {
                negative: false,
                m: 1505,
                e: -1
            })
        );
        assert_eq!(mm_to_m(0.1), Some(0.0001));
        assert_eq!(mm_to_m(300.0), Some(0.3));
        assert_eq!(
            Decimal::of(30.1)
                .unwrap()
                .add(Decimal::int(-30))
                .unwrap()
                .to_f64(),
            Some(0.1)
        );
        assert_eq!(
            deg_to_rad(Decimal::int(120)),
            Some(clavel_core::geometry::DEFAULT_LEG_ANGLES[1])
        );
        assert_eq!(
            deg_to_rad(Decimal::int(240)),
            Some(clavel_core::geometry::DEFAULT_LEG_ANGLES[2])
        );
        assert_eq!(deg_to_rad(Decimal::int(180)), Some(core::f64::consts::PI));
        assert_eq!(
            deg_to_rad(Decimal::int(90)),
            Some(core::f64::consts::FRAC_PI_2)
        );
    }
}
