//! The C ABI's f64 functions (crate clavel-ffi, called as C calls them) on arbitrary input:
//! robot structs of arbitrary bytes, constructed robots with bytes overwritten, any numbers, any
//! leg / branch / assembly integers, null and misaligned pointers. Properties:
//! * every call returns a status named in the header (0 .. CLAVEL_STATUS_COUNT);
//! * on CLAVEL_OK every output is finite; on any other status the outputs are untouched;
//! * a null or misaligned pointer, a leg outside 0..2, a branch above 7 or an assembly other than
//!   0 / 1 is CLAVEL_BAD_INPUT;
//! * on a robot the constructors built, the answers are the core's, bit for bit, and the status
//!   is the core error's class (unreachable, joint limit, singular, bad input) as the header
//!   documents it.
#![no_main]
use clavel::*;
use clavel_core::{fk, ik, Assembly, Branch, Geometry, Knee, Reason};
use clavel_fuzz::{angles, pick_robot, pointer, position, Input};
use libfuzzer_sys::fuzz_target;

/// An output slot's bits before a call: a NaN pattern no function writes.
const SENTINEL: u64 = 0x7ff4_dead_beef_0001;

fn num(inp: &mut Input) -> f64 {
    match inp.byte() & 3 {
        0 => inp.raw_f64(),
        1 => (inp.byte() as i8) as f64 * 0.05,
        _ => inp.range(-2.0, 2.0),
    }
}

fn status_ok(s: i32) {
    assert!(
        (0..CLAVEL_STATUS_COUNT).contains(&s),
        "status {s} not in the header"
    );
    let name = unsafe { std::ffi::CStr::from_ptr(clavel_status_name(s)) };
    assert!(name.to_bytes().starts_with(b"CLAVEL_") && name.to_bytes() != b"CLAVEL_UNKNOWN_STATUS");
}

/// The header's status of a core error.
fn class(r: Reason) -> i32 {
    use clavel_status::*;
    (match r {
        Reason::ForearmTooShortAcrossY
        | Reason::TooFarInLegPlane
        | Reason::TooCloseInLegPlane
        | Reason::ForearmsCannotMeet => CLAVEL_UNREACHABLE,
        Reason::ActuatorLimit | Reason::ElbowConeLimit | Reason::PlatformConeLimit => {
            CLAVEL_JOINT_LIMIT
        }
        Reason::WristOnShoulderAxis
        | Reason::CollinearSphereCentres
        | Reason::SingularJacobian
        | Reason::ClosedFormDegenerate => CLAVEL_SINGULAR,
        _ => CLAVEL_BAD_INPUT,
    }) as i32
}

fn c_legs(g: &Geometry) -> [clavel_leg_f64; 3] {
    g.legs().map(|l| clavel_leg_f64 {
        shoulder: l.shoulder,
        axis: l.axis,
        zero_direction: l.zero_direction,
        upper_arm: l.upper_arm,
        forearm: l.forearm,
        platform_joint: l.platform_joint,
    })
}

fn c_limits(g: &Geometry) -> clavel_limits_f64 {
    let l = g.limits();
    clavel_limits_f64 {
        actuator: l.actuator,
        elbow_cone: l.elbow_cone,
        elbow_axis: l.elbow_axis,
        platform_cone: l.platform_cone,
        platform_axis: l.platform_axis,
    }
}

fn robot_bytes(r: &mut clavel_robot_f64) -> &mut [u8] {
    unsafe {
        std::slice::from_raw_parts_mut(
            (r as *mut clavel_robot_f64).cast::<u8>(),
            std::mem::size_of::<clavel_robot_f64>(),
        )
    }
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let mut spare = [0u64; 64];
    let mut robot: clavel_robot_f64 = unsafe { std::mem::zeroed() };
    // The core's robot when the struct is a constructor's (so the answers can be compared).
    let mut core: Option<Geometry> = None;
    match inp.byte() & 3 {
        0 => {
            for b in robot_bytes(&mut robot) {
                *b = inp.byte();
            }
        }
        1 => {
            let d = [num(&mut inp), num(&mut inp), num(&mut inp), num(&mut inp)];
            let (out, real) = pointer(&mut inp, &mut robot, &mut spare);
            let s = unsafe { clavel_paper_robot_f64(d[0], d[1], d[2], d[3], out) };
            status_ok(s);
            let want = Geometry::with_default_legs(d[0], d[1], d[2], d[3]);
            if !real {
                assert_eq!(s, CLAVEL_BAD_INPUT_CODE);
                return;
            }
            assert_eq!(s == 0, want.is_ok(), "paper robot {d:?}: status {s}");
            if s != 0 {
                assert_eq!(s, CLAVEL_BAD_INPUT_CODE);
                return;
            }
            core = want.ok();
        }
        mode => {
            let g = *pick_robot(&mut inp);
            let legs = c_legs(&g);
            let limits = c_limits(&g);
            let lim_ptr = if g.limits().any() || inp.byte() & 1 == 0 {
                &limits as *const clavel_limits_f64
            } else {
                std::ptr::null()
            };
            let s = unsafe { clavel_robot_from_legs_f64(legs.as_ptr(), lim_ptr, &mut robot) };
            assert_eq!(s, 0, "from_legs of a core robot: status {s}");
            if mode == 2 {
                core = Some(g);
            } else {
                // Overwrite some bytes, then maybe re-derive.
                let n = 1 + inp.below(8);
                let size = std::mem::size_of::<clavel_robot_f64>();
                for _ in 0..n {
                    let at = (inp.u32() as usize) % size;
                    robot_bytes(&mut robot)[at] = inp.byte();
                }
                if inp.byte() & 1 == 1 {
                    let before = robot_bytes(&mut robot).to_vec();
                    let s = unsafe { clavel_robot_update_f64(&mut robot) };
                    status_ok(s);
                    if s != 0 {
                        assert_eq!(s, CLAVEL_BAD_INPUT_CODE);
                        assert!(
                            before == robot_bytes(&mut robot),
                            "update changed a robot it refused"
                        );
                    }
                }
            }
        }
    }
    for _ in 0..3 {
        // Inverse kinematics.
        let p = match (&core, inp.byte() & 3) {
            (Some(g), 0 | 1) => position(&mut inp, g),
            _ => [num(&mut inp), num(&mut inp), num(&mut inp)],
        };
        let branch = if inp.byte() & 7 == 0 {
            inp.u32()
        } else {
            (inp.byte() & 7) as u32
        };
        let mut pin = p;
        let mut th = [f64::from_bits(SENTINEL); 3];
        let (rp, r_ok) = pointer(&mut inp, &mut robot, &mut spare);
        let (pp, p_ok) = pointer(&mut inp, pin.as_mut_ptr(), &mut spare);
        let (tp, t_ok) = pointer(&mut inp, th.as_mut_ptr(), &mut spare);
        let s = unsafe { clavel_ik_f64(rp, pp, branch, tp) };
        status_ok(s);
        if !(r_ok && p_ok && t_ok && branch <= 7) {
            assert_eq!(s, CLAVEL_BAD_INPUT_CODE, "ik with a bad argument: {s}");
        }
        check_out(s, &th);
        if let (Some(g), true) = (&core, r_ok && p_ok && t_ok && branch <= 7) {
            let b = Branch::from_index(branch as u8).expect("0..7");
            match ik::theta1(g, p, b) {
                Ok(want) => {
                    assert_eq!(s, 0, "ik {p:?} branch {branch}: core solves it, status {s}");
                    assert_eq!(th.map(f64::to_bits), want.map(f64::to_bits), "ik bits");
                }
                Err(e) => assert_eq!(s, class(e.reason), "ik {p:?}: core {e:?}, status {s}"),
            }
        }
        // One leg.
        let leg = if inp.byte() & 7 == 0 {
            inp.u32() as i32
        } else {
            inp.below(3) as i32
        };
        let mut t1 = f64::from_bits(SENTINEL);
        let (rp, r_ok) = pointer(&mut inp, &mut robot, &mut spare);
        let (tp, t_ok) = pointer(&mut inp, &mut t1, &mut spare);
        let s = unsafe { clavel_leg_angle_f64(rp, leg, p[0], p[1], p[2], tp) };
        status_ok(s);
        if !(r_ok && t_ok && (0..3).contains(&leg)) {
            assert_eq!(
                s, CLAVEL_BAD_INPUT_CODE,
                "leg_angle with a bad argument: {s}"
            );
        }
        check_out(s, &[t1]);
        if let (Some(g), true) = (&core, r_ok && t_ok && (0..3).contains(&leg)) {
            match ik::leg(g, leg as usize, p, Knee::Out) {
                Ok(want) => {
                    assert_eq!(s, 0, "leg_angle {p:?} leg {leg}: status {s}");
                    assert_eq!(t1.to_bits(), want.theta1.to_bits(), "leg_angle bits");
                }
                Err(e) => assert_eq!(s, class(e.reason), "leg_angle: core {e:?}, status {s}"),
            }
        }
        // Direct kinematics.
        let theta = match inp.byte() & 3 {
            0 => [num(&mut inp), num(&mut inp), num(&mut inp)],
            _ => angles(&mut inp),
        };
        let assembly = if inp.byte() & 7 == 0 {
            inp.u32() as i32
        } else {
            (inp.byte() & 1) as i32
        };
        let mut tin = theta;
        let mut q = [f64::from_bits(SENTINEL); 3];
        let (rp, r_ok) = pointer(&mut inp, &mut robot, &mut spare);
        let (ip, i_ok) = pointer(&mut inp, tin.as_mut_ptr(), &mut spare);
        let (op, o_ok) = pointer(&mut inp, q.as_mut_ptr(), &mut spare);
        let s = unsafe { clavel_fk_f64(rp, ip, assembly, op) };
        status_ok(s);
        if !(r_ok && i_ok && o_ok && (0..2).contains(&assembly)) {
            assert_eq!(s, CLAVEL_BAD_INPUT_CODE, "fk with a bad argument: {s}");
        }
        check_out(s, &q);
        if let (Some(g), true) = (&core, r_ok && i_ok && o_ok && (0..2).contains(&assembly)) {
            let mode = if assembly == 0 {
                Assembly::Below
            } else {
                Assembly::Above
            };
            match fk::position(g, theta, mode) {
                Ok(want) => {
                    assert_eq!(s, 0, "fk {theta:?}: core solves it, status {s}");
                    assert_eq!(q.map(f64::to_bits), want.map(f64::to_bits), "fk bits");
                }
                Err(e) => assert_eq!(s, class(e.reason), "fk {theta:?}: core {e:?}, status {s}"),
            }
        }
    }
});

const CLAVEL_BAD_INPUT_CODE: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;

/// Finite outputs on OK; untouched ones otherwise.
fn check_out(s: i32, out: &[f64]) {
    if s == 0 {
        assert!(out.iter().all(|x| x.is_finite()), "OK with {out:?}");
    } else {
        assert!(
            out.iter().all(|x| x.to_bits() == SENTINEL),
            "status {s} but wrote {out:?}"
        );
    }
}
