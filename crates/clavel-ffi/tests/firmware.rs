//! The firmware constructors against the Python package's converters (reference values written
//! by `python/clavel/firmware/*`, which convert in decimal arithmetic: an independent route),
//! bit for bit.

#![allow(clippy::approx_constant)]

use clavel::*;
use std::mem::MaybeUninit;

pub struct Leg {
    shoulder: [f64; 3],
    axis: [f64; 3],
    zero_direction: [f64; 3],
    upper_arm: f64,
    forearm: f64,
    platform_joint: [f64; 3],
}

const fn leg(
    shoulder: [f64; 3],
    axis: [f64; 3],
    zero_direction: [f64; 3],
    upper_arm: f64,
    forearm: f64,
    platform_joint: [f64; 3],
) -> Leg {
    Leg {
        shoulder,
        axis,
        zero_direction,
        upper_arm,
        forearm,
        platform_joint,
    }
}

// Written by the Python package (from_klipper, from_rrf, tutorial_robot, deg_to_rad): the
// reference values as printed, not the constants they are near (hence approx_constant).
pub const KLIPPER: [Leg; 3] = [
    leg(
        [0.0678, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 0.0],
        0.17,
        0.32,
        [0.0339, 0.0, 0.0],
    ),
    leg(
        [-0.03441110100873575, 0.05841845707793544, 0.0],
        [0.8616291604415257, 0.5075383629607042, 0.0],
        [-0.5075383629607042, 0.8616291604415257, 0.0],
        0.1702,
        0.32,
        [-0.017205550504367874, 0.02920922853896772, 0.0],
    ),
    leg(
        [-0.03389999999999998, -0.05871652237658495, 0.0],
        [-0.8660254037844388, 0.49999999999999967, 0.0],
        [-0.49999999999999967, -0.8660254037844388, 0.0],
        0.1699,
        0.3201,
        [-0.01694999999999999, -0.029358261188292475, 0.0],
    ),
];
pub const KLIPPER_R: [Leg; 3] = [
    leg(
        [0.0751, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 0.0],
        0.17,
        0.32,
        [0.0412, 0.0, 0.0],
    ),
    leg(
        [-0.03755000000000001, 0.06503850782421133, 0.0],
        [0.8660254037844386, 0.5000000000000001, 0.0],
        [-0.5000000000000001, 0.8660254037844386, 0.0],
        0.17,
        0.32,
        [-0.020600000000000004, 0.03568024663591887, 0.0],
    ),
    leg(
        [-0.03754999999999997, -0.06503850782421136, 0.0],
        [-0.8660254037844388, 0.49999999999999967, 0.0],
        [-0.49999999999999967, -0.8660254037844388, 0.0],
        0.17,
        0.32,
        [-0.020599999999999986, -0.03568024663591888, 0.0],
    ),
];
pub const RRF: [Leg; 3] = [
    leg(
        [0.085, 0.0, 0.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 0.0],
        0.18,
        0.3,
        [0.0425, 0.0, 0.0],
    ),
    leg(
        [-0.04288484802427663, 0.0733886218015756, 0.0],
        [0.8633955506067718, 0.5045276238150191, 0.0],
        [-0.5045276238150191, 0.8633955506067718, 0.0],
        0.18,
        0.3,
        [-0.021442424012138316, 0.0366943109007878, 0.0],
    ),
    leg(
        [-0.042756695463570006, -0.0734633581660649, 0.0003],
        [-0.8642748019537047, 0.5030199466302353, 0.0],
        [-0.5030199466302353, -0.8642748019537047, 0.0],
        0.1805,
        0.3,
        [-0.021378347731785003, -0.03673167908303245, 0.0],
    ),
];
pub const RRF_LIMITS: [f64; 2] = [-1.0471975511965979, 1.6580627893946132];

pub const TUTORIAL: [f64; 4] = [0.05179900012628944, 0.02500013268131458, 0.07, 0.1335];
pub const GRBL_RANGE: [f64; 2] = [-1.3177235852557188, -0.21380283336930536];

const OK: i32 = clavel_status::CLAVEL_OK as i32;
const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;

fn same_legs(r: &clavel_robot_f64, want: &[Leg; 3]) {
    for (got, w) in r.legs.iter().zip(want) {
        let g = [
            got.shoulder,
            got.axis,
            got.zero_direction,
            got.platform_joint,
        ];
        let e = [w.shoulder, w.axis, w.zero_direction, w.platform_joint];
        for (a, b) in g.iter().zip(e.iter()) {
            for k in 0..3 {
                assert_eq!(a[k].to_bits(), b[k].to_bits(), "{a:?} vs {b:?}");
            }
        }
        assert_eq!((got.upper_arm, got.forearm), (w.upper_arm, w.forearm));
    }
}

#[test]
fn klipper_as_the_python_package() {
    let mut r = MaybeUninit::<clavel_robot_f64>::uninit();
    let (u, l, a) = (
        [170.0, 170.2, 169.9],
        [320.0, 320.0, 320.1],
        [30.0, 150.5, 270.0],
    );
    let s = unsafe {
        clavel_klipper_robot_f64(
            33.9,
            u.as_ptr(),
            l.as_ptr(),
            a.as_ptr(),
            0.0,
            r.as_mut_ptr(),
        )
    };
    assert_eq!(s, OK);
    same_legs(unsafe { &r.assume_init() }, &KLIPPER);
    let (u, l, a) = ([170.0; 3], [320.0; 3], [30.0, 150.0, 270.0]);
    let s = unsafe {
        clavel_klipper_robot_f64(
            33.9,
            u.as_ptr(),
            l.as_ptr(),
            a.as_ptr(),
            0.0412,
            r.as_mut_ptr(),
        )
    };
    assert_eq!(s, OK);
    same_legs(unsafe { &r.assume_init() }, &KLIPPER_R);
    let s = unsafe {
        clavel_klipper_robot_f64(
            -1.0,
            u.as_ptr(),
            l.as_ptr(),
            a.as_ptr(),
            0.0,
            r.as_mut_ptr(),
        )
    };
    assert_eq!(s, BAD);
    let s = unsafe {
        clavel_klipper_robot_f64(
            33.9,
            std::ptr::null(),
            l.as_ptr(),
            a.as_ptr(),
            0.0,
            r.as_mut_ptr(),
        )
    };
    assert_eq!(s, BAD);
    let mut r32 = MaybeUninit::<clavel_robot_f32>::uninit();
    let s = unsafe {
        clavel_klipper_robot_f32(
            33.9,
            u.as_ptr(),
            l.as_ptr(),
            a.as_ptr(),
            0.0412,
            r32.as_mut_ptr(),
        )
    };
    assert_eq!(s, OK);
    assert_eq!(unsafe { r32.assume_init() }.legs[0].upper_arm, 0.17f32);
}

#[test]
fn rrf_as_the_python_package() {
    let mut r = MaybeUninit::<clavel_robot_f64>::uninit();
    let (u, l, h, c, a) = (
        [180.0, 180.0, 180.5],
        [300.0; 3],
        [250.0, 250.0, 250.3],
        [0.0, 0.3, -0.2],
        [-60.0, 95.0],
    );
    let s = unsafe {
        clavel_rrf_robot_f64(
            42.5,
            u.as_ptr(),
            l.as_ptr(),
            h.as_ptr(),
            c.as_ptr(),
            a.as_ptr(),
            0.0,
            r.as_mut_ptr(),
        )
    };
    assert_eq!(s, OK);
    let r = unsafe { r.assume_init() };
    same_legs(&r, &RRF);
    for leg in 0..3 {
        assert_eq!(r.limits.actuator[leg], RRF_LIMITS);
    }
}

#[test]
fn tutorial_and_grblhal_as_the_python_package() {
    let mut r = MaybeUninit::<clavel_robot_f64>::uninit();
    let s = unsafe { clavel_fluidnc_robot_f64(70.0, 179.437, 133.5, 86.603, r.as_mut_ptr()) };
    assert_eq!(s, OK);
    let mut p = MaybeUninit::<clavel_robot_f64>::uninit();
    let [rr, r_, a, b] = TUTORIAL;
    assert_eq!(
        unsafe { clavel_paper_robot_f64(rr, r_, a, b, p.as_mut_ptr()) },
        OK
    );
    assert_eq!(unsafe { r.assume_init() }, unsafe { p.assume_init() });
    let settings = [133.5, 70.0, 179.437, 86.603];
    let s = unsafe { clavel_grblhal_robot_f64(settings.as_ptr(), 12.25, 75.5, r.as_mut_ptr()) };
    assert_eq!(s, OK);
    let g = unsafe { r.assume_init() };
    assert_eq!(g.limits.actuator[2], GRBL_RANGE);
    let s = unsafe { clavel_grblhal_robot_f64(settings.as_ptr(), 12.25, 0.0, r.as_mut_ptr()) };
    assert_eq!(s, OK);
    assert_eq!(
        unsafe { r.assume_init() }.limits.actuator[0],
        [f64::NEG_INFINITY, GRBL_RANGE[1]]
    );
    let s = unsafe { clavel_grblhal_robot_f64(settings.as_ptr(), f64::NAN, 0.0, r.as_mut_ptr()) };
    assert_eq!(s, OK);
    assert_eq!(unsafe { r.assume_init() }.checks.active, 0);
}

/// An f32 constructor refuses (CLAVEL_BAD_INPUT, nothing written) a robot whose f32 rounding is
/// no robot: an arm-angle range valid in f64 that rounds to the empty [0, 0] in f32 (a fuzz
/// finding: the constructor wrote it, and clavel_robot_update_f32 then refused it). The f64
/// twin builds it; a range f32 keeps still builds, and update accepts what the constructor
/// wrote.
#[test]
fn f32_constructors_refuse_what_f32_cannot_hold() {
    let (u, l, h, c) = (
        [170.0, 171.0, 170.0],
        [320.0, 320.0, 321.5],
        [412.9, 413.4, 412.9],
        [0.5, 0.0, 0.0],
    );
    let build = |a: [f64; 2]| {
        let mut r64 = MaybeUninit::<clavel_robot_f64>::uninit();
        let mut r32 = MaybeUninit::<clavel_robot_f32>::uninit();
        let s64 = unsafe {
            clavel_rrf_robot_f64(
                33.9,
                u.as_ptr(),
                l.as_ptr(),
                h.as_ptr(),
                c.as_ptr(),
                a.as_ptr(),
                0.0,
                r64.as_mut_ptr(),
            )
        };
        // A sentinel in the output: it must stay on a refusal.
        unsafe { std::ptr::write_bytes(r32.as_mut_ptr(), 0x5a, 1) };
        let s32 = unsafe {
            clavel_rrf_robot_f32(
                33.9,
                u.as_ptr(),
                l.as_ptr(),
                h.as_ptr(),
                c.as_ptr(),
                a.as_ptr(),
                0.0,
                r32.as_mut_ptr(),
            )
        };
        (s64, s32, unsafe { r32.assume_init() })
    };
    // 1e-44 degrees is about 1.7e-46 rad: below f32's least subnormal, so the range rounds to
    // [0, 0].
    let (s64, s32, r) = build([1e-44, 1.2e-44]);
    assert_eq!(s64, OK);
    assert_eq!(s32, BAD);
    assert_eq!(
        r.near_singular_angle.to_bits(),
        u32::from_ne_bytes([0x5a; 4])
    );
    let (s64, s32, mut r) = build([-60.0, 80.0]);
    assert_eq!((s64, s32), (OK, OK));
    assert_eq!(unsafe { clavel_robot_update_f32(&mut r) }, OK);
}
