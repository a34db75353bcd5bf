//! The f32 ABI against the f64 ABI (within the documented bounds, 1 urad and 1e-6 m, wherever
//! it answers with its default thresholds), its
//! near-singular refusals, and arbitrary bytes as robots and inputs for every function.

use clavel::*;
use std::mem::MaybeUninit;

const OK: i32 = clavel_status::CLAVEL_OK as i32;
const NEAR: i32 = clavel_status::CLAVEL_NEAR_SINGULAR as i32;
const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;

fn robots() -> (clavel_robot_f64, clavel_robot_f32) {
    let mut a = MaybeUninit::uninit();
    let mut b = MaybeUninit::uninit();
    unsafe {
        assert_eq!(
            clavel_paper_robot_f64(0.2, 0.05, 0.3, 0.8, a.as_mut_ptr()),
            OK
        );
        assert_eq!(
            clavel_paper_robot_f32(0.2, 0.05, 0.3, 0.8, b.as_mut_ptr()),
            OK
        );
        (a.assume_init(), b.assume_init())
    }
}

fn rng(seed: &mut u64) -> u64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    *seed
}

fn unit(seed: &mut u64) -> f64 {
    (rng(seed) >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn f32_agrees_with_f64_where_it_answers() {
    let (r64, r32) = robots();
    let mut seed = 3u64;
    let (mut answered, mut refused) = (0, 0);
    for _ in 0..20000 {
        // Poses given in f32 and widened exactly, so both compute the same pose.
        let p32 = [
            (0.9 * unit(&mut seed) - 0.45) as f32,
            (0.9 * unit(&mut seed) - 0.45) as f32,
            (-0.3 - 0.8 * unit(&mut seed)) as f32,
        ];
        let p = p32.map(f64::from);
        let mut t64 = [0.0; 3];
        let s64 = unsafe { clavel_ik_f64(&r64, p.as_ptr(), 0, t64.as_mut_ptr()) };
        let mut t32 = [0.0f32; 3];
        let s32 = unsafe { clavel_ik_f32(&r32, p32.as_ptr(), 0, t32.as_mut_ptr()) };
        if s64 != OK {
            // (Within the f32 reach tolerance of the boundary f32 may still answer: not checked.)
            continue;
        }
        match s32 {
            OK => {
                answered += 1;
                for i in 0..3 {
                    let e = (f64::from(t32[i]) - t64[i]).abs();
                    assert!(e <= 1e-6, "{p:?}: {e}");
                }
                // FK of the f32 angles in f32 against FK of the same angles in f64.
                let mut q32 = [0.0f32; 3];
                let s = unsafe { clavel_fk_f32(&r32, t32.as_ptr(), 0, q32.as_mut_ptr()) };
                if s == OK {
                    let tw = t32.map(f64::from);
                    let mut q = [0.0; 3];
                    assert_eq!(
                        unsafe { clavel_fk_f64(&r64, tw.as_ptr(), 0, q.as_mut_ptr()) },
                        OK
                    );
                    for k in 0..3 {
                        assert!((f64::from(q32[k]) - q[k]).abs() <= 1e-6, "{q32:?} {q:?}");
                    }
                } else {
                    assert_eq!(s, NEAR);
                }
                for leg in 0..3 {
                    let mut x = 0.0f32;
                    let s =
                        unsafe { clavel_leg_angle_f32(&r32, leg, p32[0], p32[1], p32[2], &mut x) };
                    assert_eq!((s, x), (OK, t32[leg as usize]));
                }
            }
            NEAR => refused += 1,
            s => panic!("{p:?}: f64 OK, f32 {s}"),
        }
    }
    assert!(answered > 2000 && refused > 10, "{answered} {refused}");
}

#[test]
fn thresholds_are_data() {
    let (_, mut r32) = robots();
    // On the axis, every leg nearly stretched: the error estimate is over the threshold and
    // f32 refuses; with the threshold at INFINITY it answers.
    let z = -((1.1f64 * 1.1 - 0.15 * 0.15).sqrt() - 1e-4) as f32;
    let p = [0.0f32, 0.0, z];
    let mut t = [0.0f32; 3];
    assert_eq!(
        unsafe { clavel_ik_f32(&r32, p.as_ptr(), 0, t.as_mut_ptr()) },
        NEAR
    );
    r32.near_singular_angle = f32::INFINITY;
    assert_eq!(
        unsafe { clavel_ik_f32(&r32, p.as_ptr(), 0, t.as_mut_ptr()) },
        OK
    );
    r32.near_singular_angle = f32::NAN;
    assert_eq!(
        unsafe { clavel_ik_f32(&r32, p.as_ptr(), 0, t.as_mut_ptr()) },
        BAD
    );
    // The defaults are the header's.
    let (_, r) = robots();
    assert_eq!(r.near_singular_measure, CLAVEL_F32_MEASURE_MIN);
    assert_eq!(r.near_singular_condition, CLAVEL_F32_CONDITION_MAX);
    assert_eq!(r.near_singular_angle, CLAVEL_F32_ANGLE_MAX);
}

/// Every function on scrambled robots (random bytes, and a valid robot with random fields
/// replaced by special values) and scrambled inputs: a status in the named set, and finite
/// outputs on OK.
#[test]
fn arbitrary_bytes_give_a_status() {
    let (r64, r32) = robots();
    let specials = [
        0.0,
        -0.0,
        1e-300,
        -1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1.0,
        -1.0,
    ];
    let mut seed = 99u64;
    for round in 0..4000 {
        let mut a = r64;
        let mut b = r32;
        if round % 2 == 0 {
            let bytes = unsafe {
                std::slice::from_raw_parts_mut(
                    &mut a as *mut _ as *mut u8,
                    std::mem::size_of_val(&a),
                )
            };
            for x in bytes.iter_mut() {
                *x = rng(&mut seed) as u8;
            }
            let bytes = unsafe {
                std::slice::from_raw_parts_mut(
                    &mut b as *mut _ as *mut u8,
                    std::mem::size_of_val(&b),
                )
            };
            for x in bytes.iter_mut() {
                *x = rng(&mut seed) as u8;
            }
        } else {
            let n = std::mem::size_of_val(&a) / 8;
            let words = unsafe { std::slice::from_raw_parts_mut(&mut a as *mut _ as *mut f64, n) };
            for _ in 0..3 {
                words[(rng(&mut seed) as usize) % n] =
                    specials[(rng(&mut seed) as usize) % specials.len()];
            }
            let n = std::mem::size_of_val(&b) / 4;
            let words = unsafe { std::slice::from_raw_parts_mut(&mut b as *mut _ as *mut f32, n) };
            for _ in 0..3 {
                words[(rng(&mut seed) as usize) % n] =
                    specials[(rng(&mut seed) as usize) % specials.len()] as f32;
            }
        }
        let p = [
            unit(&mut seed) - 0.5,
            unit(&mut seed) - 0.5,
            -unit(&mut seed),
        ];
        let q = [
            unit(&mut seed) - 0.5,
            unit(&mut seed) - 0.5,
            -unit(&mut seed),
        ];
        let p32 = p.map(|x| x as f32);
        let q32 = q.map(|x| x as f32);
        let branch = (rng(&mut seed) % 9) as u32;
        let leg = (rng(&mut seed) % 4) as i32;
        let ok = |s: i32| (0..CLAVEL_STATUS_COUNT).contains(&s);
        unsafe {
            let mut t = [0.0; 3];
            let s = clavel_ik_f64(&a, p.as_ptr(), branch, t.as_mut_ptr());
            assert!(ok(s) && (s != OK || t.iter().all(|x| x.is_finite())));
            let s = clavel_fk_f64(&a, p.as_ptr(), (branch % 3) as i32, t.as_mut_ptr());
            assert!(ok(s) && (s != OK || t.iter().all(|x| x.is_finite())));
            let mut x = 0.0;
            let s = clavel_leg_angle_f64(&a, leg, p[0], p[1], p[2], &mut x);
            assert!(ok(s) && (s != OK || x.is_finite()));
            let mut j = MaybeUninit::<clavel_pose_jacobians_f64>::uninit();
            let s = clavel_jacobians_f64(&a, p.as_ptr(), branch, j.as_mut_ptr());
            assert!(ok(s));
            if s == OK {
                let j = j.assume_init();
                assert!(j.condition.is_finite() && j.measure.is_finite());
            }
            let lim = [1.0, 2.0, f64::INFINITY];
            let s = clavel_segment_speed_f64(
                &a,
                p.as_ptr(),
                q.as_ptr(),
                lim.as_ptr(),
                lim.as_ptr(),
                branch,
                &mut x,
            );
            assert!(ok(s) && (s != OK || x.is_finite()));
            let mut a2 = a;
            let s = clavel_robot_update_f64(&mut a2);
            assert!(ok(s));
            let mut t = [0.0f32; 3];
            let s = clavel_ik_f32(&b, p32.as_ptr(), branch, t.as_mut_ptr());
            assert!(ok(s) && (s != OK || t.iter().all(|x| x.is_finite())));
            let s = clavel_fk_f32(&b, p32.as_ptr(), (branch % 3) as i32, t.as_mut_ptr());
            assert!(ok(s) && (s != OK || t.iter().all(|x| x.is_finite())));
            let mut y = 0.0f32;
            let s = clavel_leg_angle_f32(&b, leg, p32[0], p32[1], p32[2], &mut y);
            assert!(ok(s) && (s != OK || y.is_finite()));
            let mut j = MaybeUninit::<clavel_pose_jacobians_f32>::uninit();
            let s = clavel_jacobians_f32(&b, p32.as_ptr(), branch, j.as_mut_ptr());
            assert!(ok(s));
            let lim = [1.0f32, 2.0, f32::INFINITY];
            let s = clavel_segment_speed_f32(
                &b,
                p32.as_ptr(),
                q32.as_ptr(),
                lim.as_ptr(),
                lim.as_ptr(),
                branch,
                &mut y,
            );
            assert!(ok(s) && (s != OK || y.is_finite()));
            let mut b2 = b;
            let s = clavel_robot_update_f32(&mut b2);
            assert!(ok(s));
        }
    }
}

/// An as-built robot rounded to f32 is accepted (its directions are then perpendicular only to
/// f32's rounding), and gives the f64 robot's answers to f32 accuracy; a direction far from
/// perpendicular is still refused.
#[test]
fn an_as_built_robot_rounded_to_f32_is_accepted() {
    let (r64, _) = robots();
    let mut legs64 = r64.legs;
    legs64[0].axis = [0.02, -1.0, 0.03];
    legs64[0].zero_direction = [1.0, 0.02, 0.0];
    legs64[1].upper_arm = 0.31;
    let mut a = MaybeUninit::<clavel_robot_f64>::uninit();
    assert_eq!(
        unsafe { clavel_robot_from_legs_f64(legs64.as_ptr(), std::ptr::null(), a.as_mut_ptr()) },
        OK
    );
    let a = unsafe { a.assume_init() };
    let legs32 = legs64.map(|l| clavel_leg_f32 {
        shoulder: l.shoulder.map(|x| x as f32),
        axis: l.axis.map(|x| x as f32),
        zero_direction: l.zero_direction.map(|x| x as f32),
        upper_arm: l.upper_arm as f32,
        forearm: l.forearm as f32,
        platform_joint: l.platform_joint.map(|x| x as f32),
    });
    let mut b = MaybeUninit::<clavel_robot_f32>::uninit();
    assert_eq!(
        unsafe { clavel_robot_from_legs_f32(legs32.as_ptr(), std::ptr::null(), b.as_mut_ptr()) },
        OK
    );
    let b = unsafe { b.assume_init() };
    let p = [0.05f32, -0.02, -0.7];
    let (mut t32, mut t64) = ([0.0f32; 3], [0.0; 3]);
    assert_eq!(
        unsafe { clavel_ik_f32(&b, p.as_ptr(), 0, t32.as_mut_ptr()) },
        OK
    );
    let pw = p.map(f64::from);
    assert_eq!(
        unsafe { clavel_ik_f64(&a, pw.as_ptr(), 0, t64.as_mut_ptr()) },
        OK
    );
    for i in 0..3 {
        // The f32 robot is the f64 one rounded (lengths off by up to 3e-8 m): 1e-6 rad.
        assert!((f64::from(t32[i]) - t64[i]).abs() < 1e-6, "{t32:?} {t64:?}");
    }
    let mut bad = legs32;
    let mut out = b;
    // 1e-2 of the axis in the zero direction: far from perpendicular.
    let (u, k) = (bad[2].zero_direction, bad[2].axis);
    bad[2].zero_direction = [0, 1, 2].map(|c| u[c] + 0.01 * k[c]);
    assert_eq!(
        unsafe { clavel_robot_from_legs_f32(bad.as_ptr(), std::ptr::null(), &mut out) },
        BAD
    );
}

/// At a pose where J_theta is singular to f32's resolution the f32 Jacobians answer
/// near-singular, never singular (f64 decides singularity).
#[test]
fn f32_jacobians_are_near_singular_at_a_stretched_pose() {
    let (_, r32) = robots();
    let z = -((1.1f64 * 1.1 - 0.15 * 0.15).sqrt() + 1e-13) as f32;
    let p = [0.0f32, 0.0, z];
    let mut j = MaybeUninit::<clavel_pose_jacobians_f32>::uninit();
    let s = unsafe { clavel_jacobians_f32(&r32, p.as_ptr(), 0, j.as_mut_ptr()) };
    assert_eq!(s, NEAR);
}
