//! The f64 ABI against the core (the same bits), round trips, and every status it can give.

use clavel::*;
use clavel_core::{fk, ik, Assembly, Branch, Geometry, Leg, Limits};
use std::mem::MaybeUninit;
use std::ptr;

const OK: i32 = clavel_status::CLAVEL_OK as i32;
const UNREACHABLE: i32 = clavel_status::CLAVEL_UNREACHABLE as i32;
const JOINT_LIMIT: i32 = clavel_status::CLAVEL_JOINT_LIMIT as i32;
const SINGULAR: i32 = clavel_status::CLAVEL_SINGULAR as i32;
const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;

fn paper(rr: f64, r: f64, a: f64, b: f64) -> clavel_robot_f64 {
    let mut out = MaybeUninit::<clavel_robot_f64>::uninit();
    assert_eq!(
        unsafe { clavel_paper_robot_f64(rr, r, a, b, out.as_mut_ptr()) },
        OK
    );
    unsafe { out.assume_init() }
}

fn ik(r: &clavel_robot_f64, p: [f64; 3], branch: u32) -> (i32, [f64; 3]) {
    let mut t = [f64::NAN; 3];
    let s = unsafe { clavel_ik_f64(r, p.as_ptr(), branch, t.as_mut_ptr()) };
    (s, t)
}

fn fk_(r: &clavel_robot_f64, t: [f64; 3], assembly: i32) -> (i32, [f64; 3]) {
    let mut p = [f64::NAN; 3];
    let s = unsafe { clavel_fk_f64(r, t.as_ptr(), assembly, p.as_mut_ptr()) };
    (s, p)
}

/// Poses on a grid inside the default robot's workspace.
fn poses() -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for i in -2..=2 {
        for j in -2..=2 {
            for k in 0..3 {
                v.push([0.1 * i as f64, 0.1 * j as f64, -0.55 - 0.1 * k as f64]);
            }
        }
    }
    v
}

#[test]
fn ik_and_leg_angle_are_the_cores_bits() {
    let r = paper(0.20, 0.05, 0.30, 0.80);
    let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
    for p in poses() {
        for branch in 0..8u32 {
            let core = ik::theta1(&g, p, Branch::from_index(branch as u8).unwrap());
            let (s, t) = ik(&r, p, branch);
            match core {
                Ok(c) => {
                    assert_eq!(s, OK);
                    assert_eq!(c.map(f64::to_bits), t.map(f64::to_bits));
                }
                Err(_) => assert_ne!(s, OK),
            }
        }
        let core = ik::theta1(&g, p, Branch::OUT).unwrap();
        for leg in 0..3 {
            let mut t = f64::NAN;
            let s = unsafe { clavel_leg_angle_f64(&r, leg, p[0], p[1], p[2], &mut t) };
            assert_eq!(s, OK);
            assert_eq!(t.to_bits(), core[leg as usize].to_bits());
        }
    }
}

#[test]
fn fk_of_ik_round_trips_and_matches_the_core() {
    let r = paper(0.20, 0.05, 0.30, 0.80);
    let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
    for p in poses() {
        let (s, t) = ik(&r, p, 0);
        assert_eq!(s, OK);
        let (s, q) = fk_(&r, t, 0);
        assert_eq!(s, OK);
        let core = fk::position(&g, t, Assembly::Below).unwrap();
        assert_eq!(q.map(f64::to_bits), core.map(f64::to_bits));
        for i in 0..3 {
            assert!((q[i] - p[i]).abs() < 1e-12, "{p:?} -> {q:?}");
        }
        // The other assembly mode is a different point (above the sphere centres' plane).
        let (s, above) = fk_(&r, t, 1);
        assert_eq!(s, OK);
        assert!(above[2] > q[2]);
    }
}

#[test]
fn from_legs_equals_paper_robot_and_limits_give_joint_limit() {
    let r = paper(0.20, 0.05, 0.30, 0.80);
    let mut from_legs = MaybeUninit::<clavel_robot_f64>::uninit();
    let s =
        unsafe { clavel_robot_from_legs_f64(r.legs.as_ptr(), ptr::null(), from_legs.as_mut_ptr()) };
    assert_eq!(s, OK);
    let from_legs = unsafe { from_legs.assume_init() };
    assert_eq!(from_legs, r);
    // An actuator range excluding the pose's angle on leg 1: a joint limit, and the core's.
    let p = [0.05, -0.02, -0.70];
    let (_, t) = ik(&r, p, 0);
    let mut limits = Limits::NONE;
    limits.actuator[1] = [t[1] + 0.01, t[1] + 1.0];
    let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80)
        .unwrap()
        .with_limits(limits)
        .unwrap();
    assert!(ik::theta1(&g, p, Branch::OUT).is_err());
    let mut lim = MaybeUninit::<clavel_limits_f64>::uninit();
    assert_eq!(unsafe { clavel_no_limits_f64(lim.as_mut_ptr()) }, OK);
    let mut lim = unsafe { lim.assume_init() };
    lim.actuator[1] = limits.actuator[1];
    let mut edited = r;
    edited.limits = lim;
    assert_eq!(unsafe { clavel_robot_update_f64(&mut edited) }, OK);
    assert_eq!(ik(&edited, p, 0).0, JOINT_LIMIT);
    assert_eq!(fk_(&edited, t, 0).0, JOINT_LIMIT);
    let mut theta = 0.0;
    let s = unsafe { clavel_leg_angle_f64(&edited, 1, p[0], p[1], p[2], &mut theta) };
    assert_eq!(s, JOINT_LIMIT);
    assert_eq!(theta, 0.0, "untouched on failure");
    // Leg 0 is not limited.
    let s = unsafe { clavel_leg_angle_f64(&edited, 0, p[0], p[1], p[2], &mut theta) };
    assert_eq!((s, theta.to_bits()), (OK, t[0].to_bits()));
}

#[test]
fn statuses() {
    let r = paper(0.20, 0.05, 0.30, 0.80);
    // Far away: unreachable, and the output untouched.
    let (s, t) = ik(&r, [0.0, 0.0, -5.0], 0);
    assert_eq!(s, UNREACHABLE);
    assert!(t.iter().all(|x| x.is_nan()));
    // Non-finite input, branch out of range, null pointers.
    assert_eq!(ik(&r, [f64::NAN, 0.0, -0.6], 0).0, BAD);
    assert_eq!(ik(&r, [0.0, 0.0, -0.6], 8).0, BAD);
    let mut t = [0.0; 3];
    assert_eq!(
        unsafe { clavel_ik_f64(ptr::null(), [0.0, 0.0, -0.6].as_ptr(), 0, t.as_mut_ptr()) },
        BAD
    );
    assert_eq!(
        unsafe { clavel_ik_f64(&r, ptr::null(), 0, t.as_mut_ptr()) },
        BAD
    );
    assert_eq!(
        unsafe { clavel_ik_f64(&r, [0.0, 0.0, -0.6].as_ptr(), 0, ptr::null_mut()) },
        BAD
    );
    let mut x = 0.0;
    assert_eq!(
        unsafe { clavel_leg_angle_f64(&r, 3, 0.0, 0.0, -0.6, &mut x) },
        BAD
    );
    assert_eq!(
        unsafe { clavel_leg_angle_f64(&r, -1, 0.0, 0.0, -0.6, &mut x) },
        BAD
    );
    assert_eq!(fk_(&r, [0.0; 3], 2).0, BAD);
    assert_eq!(fk_(&r, [f64::INFINITY, 0.0, 0.0], 0).0, BAD);
    // The forearms cannot meet: arms horizontal, the sphere centres on a circle of radius
    // R - r + a = 0.45 > b.
    let wide = paper(0.20, 0.05, 0.30, 0.40);
    assert_eq!(fk_(&wide, [0.0; 3], 0).0, UNREACHABLE);
    // A wrist on the shoulder axis of leg 0: y_0 is -axis = (0, 1, 0) through A_0 = (R, 0, 0);
    // the wrist C_0 = p + (r, 0, 0) is on it when p = (R - r, s, 0), and reachable (the
    // forearm's projection equal to the upper arm) when s^2 = b^2 - a^2.
    let (s, _) = ik(&r, [0.2 - 0.05, (0.8f64 * 0.8 - 0.3 * 0.3).sqrt(), 0.0], 0);
    assert_eq!(s, SINGULAR);
    // Bad constructors.
    let mut out = MaybeUninit::<clavel_robot_f64>::uninit();
    assert_eq!(
        unsafe { clavel_paper_robot_f64(-1.0, 0.05, 0.3, 0.8, out.as_mut_ptr()) },
        BAD
    );
    assert_eq!(
        unsafe { clavel_paper_robot_f64(f64::NAN, 0.05, 0.3, 0.8, out.as_mut_ptr()) },
        BAD
    );
    assert_eq!(
        unsafe { clavel_paper_robot_f64(0.2, 0.05, 0.3, 0.8, ptr::null_mut()) },
        BAD
    );
    let mut legs = r.legs;
    legs[2].axis = [0.0; 3];
    assert_eq!(
        unsafe { clavel_robot_from_legs_f64(legs.as_ptr(), ptr::null(), out.as_mut_ptr()) },
        BAD
    );
    // Every status has a name.
    for s in 0..CLAVEL_STATUS_COUNT {
        let name = unsafe { std::ffi::CStr::from_ptr(clavel_status_name(s)) };
        assert!(name.to_str().unwrap().starts_with("CLAVEL_"));
        assert_ne!(name.to_str().unwrap(), "CLAVEL_UNKNOWN_STATUS");
    }
    let _ = Leg::ideal(0.2, 0.05, 0.3, 0.8, 0.0);
}

#[test]
fn a_zero_filled_robot_is_bad_input() {
    let r: clavel_robot_f64 = unsafe { std::mem::zeroed() };
    let (s, _) = ik(&r, [0.0, 0.0, -0.6], 0);
    assert!(s == BAD || s == UNREACHABLE || s == SINGULAR, "{s}");
    let (s, p) = fk_(&r, [0.0; 3], 0);
    assert!(s != OK || p.iter().all(|x| x.is_finite()));
}

#[test]
fn jacobians_are_the_cores_and_map_rates() {
    let r = paper(0.20, 0.05, 0.30, 0.80);
    let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
    for p in poses() {
        let mut out = MaybeUninit::<clavel_pose_jacobians_f64>::uninit();
        let s = unsafe { clavel_jacobians_f64(&r, p.as_ptr(), 0, out.as_mut_ptr()) };
        assert_eq!(s, OK);
        let out = unsafe { out.assume_init() };
        let chain = ik::chain(&g, p, Branch::OUT).unwrap();
        let j = clavel_core::Jacobians::of(&g, &chain);
        assert_eq!(out.direct, j.direct);
        assert_eq!(out.inverse, j.inverse);
        assert_eq!(out.ik_jacobian, j.platform_to_joint().unwrap());
        assert_eq!(
            out.condition.to_bits(),
            j.platform_to_joint_condition().to_bits()
        );
        assert_eq!(out.measure.to_bits(), j.singularity_measure().to_bits());
        // d theta1/dp against central differences of clavel_ik_f64.
        let h = 1e-6;
        for c in 0..3 {
            let (mut a, mut b) = (p, p);
            a[c] -= h;
            b[c] += h;
            let (ta, tb) = (ik(&r, a, 0).1, ik(&r, b, 0).1);
            for leg in 0..3 {
                let fd = (tb[leg] - ta[leg]) / (2.0 * h);
                assert!((fd - out.ik_jacobian[leg][c]).abs() < 1e-6, "{fd}");
            }
        }
    }
    // Every leg stretched: on the axis at |C_i - A_i| = a + b, pushed 1e-13 beyond (inside
    // the reach tolerance, so the inverse kinematics clamps it to the stretched pose, where
    // J_theta is exactly singular).
    let z = -((1.1f64 * 1.1 - 0.15 * 0.15).sqrt() + 1e-13);
    let p = [0.0, 0.0, z];
    assert_eq!(ik(&r, p, 0).0, OK);
    let mut out = MaybeUninit::<clavel_pose_jacobians_f64>::uninit();
    let s = unsafe { clavel_jacobians_f64(&r, p.as_ptr(), 0, out.as_mut_ptr()) };
    assert_eq!(s, SINGULAR);
    assert_eq!(
        unsafe { clavel_jacobians_f64(&r, p.as_ptr(), 9, out.as_mut_ptr()) },
        BAD
    );
}

#[test]
fn segment_speed_is_the_cores() {
    let r = paper(0.20, 0.05, 0.30, 0.80);
    let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
    let (p0, p1) = ([-0.1, 0.05, -0.6], [0.12, -0.08, -0.75]);
    let (rate, accel) = ([2.0, 2.0, 3.0], [20.0, f64::INFINITY, 30.0]);
    let mut v = f64::NAN;
    let s = unsafe {
        clavel_segment_speed_f64(
            &r,
            p0.as_ptr(),
            p1.as_ptr(),
            rate.as_ptr(),
            accel.as_ptr(),
            0,
            &mut v,
        )
    };
    assert_eq!(s, OK);
    let core = clavel_core::segment::segment_speed(&g, p0, p1, rate, accel, Branch::OUT).unwrap();
    assert_eq!(v.to_bits(), core.to_bits());
    let far = [0.0, 0.0, -3.0];
    let s = unsafe {
        clavel_segment_speed_f64(
            &r,
            p0.as_ptr(),
            far.as_ptr(),
            rate.as_ptr(),
            accel.as_ptr(),
            0,
            &mut v,
        )
    };
    assert_eq!(s, UNREACHABLE);
    let zero = [0.0; 3];
    let s = unsafe {
        clavel_segment_speed_f64(
            &r,
            p0.as_ptr(),
            p1.as_ptr(),
            zero.as_ptr(),
            accel.as_ptr(),
            0,
            &mut v,
        )
    };
    assert_eq!(s, BAD);
}

#[test]
fn envelope_queries_are_the_cores() {
    use clavel_core::envelope::{Layout, Table};
    let layout = Layout {
        z0: -0.9,
        dz: 0.1,
        slabs: 4,
        sectors: 8,
    };
    let n = 4 * 8 * 2;
    let mut rin = vec![f64::INFINITY; n];
    let mut rout = vec![f64::NEG_INFINITY; n];
    for cell in 0..32 {
        rin[2 * cell] = 0.0;
        rout[2 * cell] = 0.1 + 0.01 * (cell % 5) as f64;
        if cell % 3 == 0 {
            rin[2 * cell + 1] = 0.2;
            rout[2 * cell + 1] = 0.25;
        }
    }
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let env = clavel_envelope_f64 {
        z0: -0.9,
        dz: 0.1,
        slabs: 4,
        sectors: 8,
        rin: rin.as_ptr(),
        rout: rout.as_ptr(),
        len: n,
    };
    let mut seed = 7u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut inside_count = 0;
    for _ in 0..2000 {
        let p = [0.6 * next() - 0.3, 0.6 * next() - 0.3, -0.95 + 0.6 * next()];
        let q = [0.6 * next() - 0.3, 0.6 * next() - 0.3, -0.95 + 0.6 * next()];
        let mut inside = -1;
        assert_eq!(
            unsafe { clavel_envelope_contains_f64(&env, p.as_ptr(), &mut inside) },
            OK
        );
        assert_eq!(inside == 1, t.contains(p));
        let mut out = [f64::NAN; 3];
        let s = unsafe { clavel_envelope_clip_f64(&env, p.as_ptr(), q.as_ptr(), out.as_mut_ptr()) };
        if t.contains(p) {
            inside_count += 1;
            assert_eq!(s, OK);
            assert_eq!(out, t.clip(p, q).unwrap());
            assert!(t.contains(out));
        } else {
            assert_eq!(s, clavel_status::CLAVEL_OUTSIDE_ENVELOPE as i32);
            assert!(out[0].is_nan());
        }
    }
    assert!(inside_count > 100, "{inside_count}");
    // Invalid tables.
    let p = [0.0, 0.0, -0.7];
    let mut inside = 0;
    for bad in [
        clavel_envelope_f64 { len: n - 1, ..env },
        clavel_envelope_f64 {
            sectors: 6,
            len: 4 * 6 * 2,
            ..env
        },
        clavel_envelope_f64 { dz: 0.0, ..env },
        clavel_envelope_f64 {
            rin: ptr::null(),
            ..env
        },
        clavel_envelope_f64 {
            slabs: usize::MAX,
            sectors: usize::MAX,
            ..env
        },
    ] {
        assert_eq!(
            unsafe { clavel_envelope_contains_f64(&bad, p.as_ptr(), &mut inside) },
            BAD
        );
    }
}
