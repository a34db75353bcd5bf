//! # clavel-ffi: the C ABI of clavel-core
//!
//! The rotary Delta's exact kinematics for firmware: plain-old-data robot structs that C
//! allocates on the stack, functions that return an `int` status ([`clavel_status`]) and write
//! their results through pointers, in an `f64` and an `f32` variant. The header
//! `include/clavel.h` is generated from this crate by cbindgen (`cargo test -p clavel-ffi`
//! fails when the checked-in copy is stale; `CLAVEL_BLESS=1 cargo test -p clavel-ffi --test
//! header` rewrites it).
//!
//! Every function is pure, reentrant and allocation-free, with no global state: it reads only
//! its arguments. Every function survives arbitrary bytes in the robot struct and the inputs:
//! a null or misaligned pointer, a non-finite input, a leg or branch out of range, or a robot
//! whose derived data yield a non-finite result all return [`clavel_status::CLAVEL_BAD_INPUT`];
//! no function returns [`clavel_status::CLAVEL_OK`] with a non-finite output. On any status
//! other than `CLAVEL_OK` the outputs are left untouched.
//!
//! The `f64` functions compute with the main core (the same code path and the same bits as
//! the Python API). Lengths are in any one unit (the robot's); angles in radians.
//!
//! The crate is `no_std` (it uses `core` only). On targets with an operating system it links
//! `std` for the panic runtime of the final library; on bare-metal targets (`target_os =
//! "none"`, e.g. `thumbv7em-none-eabihf`) it brings its own panic handler, which no input
//! reaches.
#![no_std]
#![deny(missing_docs)]
#![allow(non_camel_case_types)]

#[cfg(not(target_os = "none"))]
extern crate std;

#[cfg(all(target_os = "none", not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

mod abi;
pub mod envelope32;
pub mod f32_api;
pub mod f64_api;
pub mod firmware;
pub mod types;

pub use f32_api::*;
pub use f64_api::*;
pub use firmware::*;
pub use types::*;

use core::ffi::c_int;

/// The status every function returns. The header names each value.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum clavel_status {
    /// Success: the outputs are written.
    CLAVEL_OK = 0,
    /// The pose cannot be reached (a leg cannot close its loop), or for the direct kinematics
    /// the forearms cannot meet.
    CLAVEL_UNREACHABLE = 1,
    /// The pose is reachable but violates a joint limit (actuator range, elbow or platform
    /// cone).
    CLAVEL_JOINT_LIMIT = 2,
    /// The answer is undefined at this pose: a wrist on its shoulder axis (theta1
    /// indeterminate), collinear sphere centres (direct kinematics), or a singular Jacobian to
    /// invert.
    CLAVEL_SINGULAR = 3,
    /// The pose is too close to a singularity for an answer of the stated accuracy (the f32
    /// functions, and the functions taking a measure threshold).
    CLAVEL_NEAR_SINGULAR = 4,
    /// A null or misaligned pointer, a non-finite input, a leg, branch or assembly out of
    /// range, invalid robot parameters, or a robot struct whose contents give a non-finite
    /// result.
    CLAVEL_BAD_INPUT = 5,
    /// The point (or a segment's start) is outside the certified envelope.
    CLAVEL_OUTSIDE_ENVELOPE = 6,
}

/// The number of status values (one more than the largest).
pub const CLAVEL_STATUS_COUNT: c_int = 7;

/// The singularity measure's default threshold (`clavel_core::MEASURE_MIN`): a pose whose
/// measure is below it is near a singularity.
pub const CLAVEL_MEASURE_MIN: f64 = 0.05;

const _: () = assert!(CLAVEL_MEASURE_MIN == clavel_core::MEASURE_MIN);

/// The default of `clavel_robot_f32.near_singular_measure`: the f32 direct kinematics,
/// Jacobians and segment speed refuse (`CLAVEL_NEAR_SINGULAR`) a pose whose singularity measure
/// is below it.
pub const CLAVEL_F32_MEASURE_MIN: f32 = 0.05;

/// The default of `clavel_robot_f32.near_singular_condition`: the same functions refuse a pose
/// where the condition number of d theta1/dp exceeds it. With the measure at 0.05, f32's
/// direct kinematics then stays within 1e-6 of the robot's length unit per metre of robot
/// (measured over the certified envelopes: docs/FFI.md).
pub const CLAVEL_F32_CONDITION_MAX: f32 = 10.0;

/// The default of `clavel_robot_f32.near_singular_angle` (radians): the f32 inverse kinematics
/// refuses a leg whose error estimate 2^-24 (|p| + reach) / |J_theta_ii| exceeds it. The
/// measured error is at most 1.6 times the estimate, so the answers kept are within 1 urad
/// (docs/FFI.md).
pub const CLAVEL_F32_ANGLE_MAX: f32 = 6.25e-7;

/// A static, NUL-terminated name of a status (`"CLAVEL_OK"`, ...); `"CLAVEL_UNKNOWN_STATUS"`
/// for a value that is none.
#[no_mangle]
pub extern "C" fn clavel_status_name(status: c_int) -> *const core::ffi::c_char {
    let s: &'static [u8] = match status {
        0 => b"CLAVEL_OK\0",
        1 => b"CLAVEL_UNREACHABLE\0",
        2 => b"CLAVEL_JOINT_LIMIT\0",
        3 => b"CLAVEL_SINGULAR\0",
        4 => b"CLAVEL_NEAR_SINGULAR\0",
        5 => b"CLAVEL_BAD_INPUT\0",
        6 => b"CLAVEL_OUTSIDE_ENVELOPE\0",
        _ => b"CLAVEL_UNKNOWN_STATUS\0",
    };
    s.as_ptr().cast()
}
