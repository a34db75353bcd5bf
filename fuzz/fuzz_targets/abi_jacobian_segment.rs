//! The C ABI's `clavel_jacobians_f64` and `clavel_segment_speed_f64` on arbitrary input (robot
//! structs of any bytes or built by the constructors, any numbers, null and misaligned
//! pointers). Properties: a status the header names; on CLAVEL_OK finite outputs (the measure
//! in [0, 1], the speed positive unless a limit is so small that it underflows), otherwise untouched outputs; bad arguments give
//! CLAVEL_BAD_INPUT; on constructed robots the answers are the core's bit for bit
//! (`Jacobians`, `segment::segment_speed`), and the speed keeps the joint rates at both ends
//! within their limits (J u v <= max_rate, from the core's Jacobian, independently of the
//! sampling).
#![no_main]
// Loops over the three legs index several arrays at once.
#![allow(clippy::needless_range_loop)]
use clavel::*;
use clavel_core::{ik, segment, Branch, Geometry, Jacobians, Leg};
use clavel_fuzz::{pick_robot, pointer, position, Input};
use libfuzzer_sys::fuzz_target;

const SENTINEL: u64 = 0x7ff4_dead_beef_0001;
const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;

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
}

fn c_leg(l: &Leg) -> clavel_leg_f64 {
    clavel_leg_f64 {
        shoulder: l.shoulder,
        axis: l.axis,
        zero_direction: l.zero_direction,
        upper_arm: l.upper_arm,
        forearm: l.forearm,
        platform_joint: l.platform_joint,
    }
}

fn bits<const N: usize>(v: [f64; N]) -> [u64; N] {
    v.map(f64::to_bits)
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let mut spare = [0u64; 64];
    let mut robot: clavel_robot_f64 = unsafe { std::mem::zeroed() };
    let mut core: Option<Geometry> = None;
    if inp.byte() & 3 == 0 {
        let size = std::mem::size_of::<clavel_robot_f64>();
        let bytes = unsafe {
            std::slice::from_raw_parts_mut((&mut robot as *mut clavel_robot_f64).cast::<u8>(), size)
        };
        for b in bytes {
            *b = inp.byte();
        }
    } else {
        let g = *pick_robot(&mut inp);
        let legs = g.legs().map(|l| c_leg(&l));
        let l = g.limits();
        let limits = clavel_limits_f64 {
            actuator: l.actuator,
            elbow_cone: l.elbow_cone,
            elbow_axis: l.elbow_axis,
            platform_cone: l.platform_cone,
            platform_axis: l.platform_axis,
        };
        let s = unsafe { clavel_robot_from_legs_f64(legs.as_ptr(), &limits, &mut robot) };
        assert_eq!(s, 0, "from_legs of a core robot: {s}");
        core = Some(g);
    }
    // The Jacobians.
    let p = match (&core, inp.byte() & 3) {
        (Some(g), 0..=2) => position(&mut inp, g),
        _ => [num(&mut inp), num(&mut inp), num(&mut inp)],
    };
    let branch = if inp.byte() & 7 == 0 {
        inp.u32()
    } else {
        (inp.byte() & 7) as u32
    };
    let mut pin = p;
    let sentinel = f64::from_bits(SENTINEL);
    let mut jac = clavel_pose_jacobians_f64 {
        direct: [[sentinel; 3]; 3],
        inverse: [sentinel; 3],
        ik_jacobian: [[sentinel; 3]; 3],
        condition: sentinel,
        measure: sentinel,
    };
    let (rp, r_ok) = pointer(&mut inp, &mut robot, &mut spare);
    let (pp, p_ok) = pointer(&mut inp, pin.as_mut_ptr(), &mut spare);
    let (jp, j_ok) = pointer(&mut inp, &mut jac, &mut spare);
    let s = unsafe { clavel_jacobians_f64(rp, pp, branch, jp) };
    status_ok(s);
    let good = r_ok && p_ok && j_ok && branch <= 7;
    if !good {
        assert_eq!(s, BAD, "jacobians with a bad argument: {s}");
    }
    let all: Vec<f64> = jac
        .direct
        .iter()
        .chain(jac.ik_jacobian.iter())
        .flatten()
        .chain(jac.inverse.iter())
        .copied()
        .chain([jac.condition, jac.measure])
        .collect();
    if s == 0 {
        assert!(all.iter().all(|x| x.is_finite()), "OK with {jac:?}");
        assert!(
            (0.0..=1.0).contains(&jac.measure),
            "measure {}",
            jac.measure
        );
    } else {
        assert!(
            all.iter().all(|x| x.to_bits() == SENTINEL),
            "status {s} but wrote {jac:?}"
        );
    }
    if let (Some(g), true) = (&core, good) {
        let b = Branch::from_index(branch as u8).expect("0..7");
        if let Ok(chain) = ik::chain(g, p, b) {
            let j = Jacobians::of(g, &chain);
            match j.platform_to_joint() {
                Ok(m) if s == 0 => {
                    for i in 0..3 {
                        assert_eq!(bits(jac.direct[i]), bits(j.direct[i]), "J_p row {i}");
                        assert_eq!(bits(jac.ik_jacobian[i]), bits(m[i]), "J row {i}");
                    }
                    assert_eq!(bits(jac.inverse), bits(j.inverse), "J_theta");
                    assert_eq!(
                        jac.condition.to_bits(),
                        j.platform_to_joint_condition().to_bits()
                    );
                    assert_eq!(jac.measure.to_bits(), j.singularity_measure().to_bits());
                }
                Ok(_) => assert!(
                    s == clavel_status::CLAVEL_SINGULAR as i32,
                    "core has J at {p:?}, status {s}"
                ),
                Err(_) => assert_eq!(s, clavel_status::CLAVEL_SINGULAR as i32),
            }
        } else {
            assert_ne!(s, 0, "core cannot solve {p:?} but the ABI did");
        }
    }
    // The segment speed.
    let p0 = p;
    let p1 = match (&core, inp.byte() & 3) {
        (Some(g), 0..=2) => {
            // Mostly short moves from p (a step of up to a tenth of the robot's size).
            let h = 0.1 * clavel_fuzz::size(g) * inp.unit();
            [
                p0[0] + h * inp.range(-1.0, 1.0),
                p0[1] + h * inp.range(-1.0, 1.0),
                p0[2] + h * inp.range(-1.0, 1.0),
            ]
        }
        _ => [num(&mut inp), num(&mut inp), num(&mut inp)],
    };
    let limit = |inp: &mut Input| match inp.byte() & 7 {
        0 => num(inp),
        1 => f64::INFINITY,
        _ => libm::exp2(inp.range(-4.0, 12.0)),
    };
    let mut rate = [limit(&mut inp), limit(&mut inp), limit(&mut inp)];
    let mut accel = [limit(&mut inp), limit(&mut inp), limit(&mut inp)];
    let (mut a0, mut a1) = (p0, p1);
    let mut speed = sentinel;
    let (rp, r_ok) = pointer(&mut inp, &mut robot, &mut spare);
    let (q0, ok0) = pointer(&mut inp, a0.as_mut_ptr(), &mut spare);
    let (q1, ok1) = pointer(&mut inp, a1.as_mut_ptr(), &mut spare);
    let (mr, ok2) = pointer(&mut inp, rate.as_mut_ptr(), &mut spare);
    let (ma, ok3) = pointer(&mut inp, accel.as_mut_ptr(), &mut spare);
    let (sp, ok4) = pointer(&mut inp, &mut speed, &mut spare);
    let s = unsafe { clavel_segment_speed_f64(rp, q0, q1, mr, ma, branch, sp) };
    status_ok(s);
    let good = r_ok && ok0 && ok1 && ok2 && ok3 && ok4 && branch <= 7;
    if !good {
        assert_eq!(s, BAD, "segment_speed with a bad argument: {s}");
    }
    if s == 0 {
        // 0 only where a limit is so small that the speed underflows.
        let tiny = rate.iter().chain(accel.iter()).any(|x| *x < 1e-200);
        assert!(
            speed.is_finite() && speed >= 0.0 && (speed > 0.0 || tiny),
            "OK with speed {speed}: p0 {p0:?} p1 {p1:?} rate {rate:?} accel {accel:?}"
        );
    } else {
        assert_eq!(speed.to_bits(), SENTINEL, "status {s} but wrote {speed}");
    }
    if let (Some(g), true) = (&core, good) {
        let b = Branch::from_index(branch as u8).expect("0..7");
        match segment::segment_speed(g, p0, p1, rate, accel, b) {
            Ok(v) => {
                assert_eq!(s, 0, "core speed {v}, status {s}");
                assert_eq!(speed.to_bits(), v.to_bits(), "segment speed bits");
                // The joint rates at both ends within their limits at that speed.
                let d = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
                let len = clavel_fuzz::norm(d);
                let u = [d[0] / len, d[1] / len, d[2] / len];
                for end in [p0, p1] {
                    let chain = ik::chain(g, end, b).expect("an end of a move with a speed");
                    let m = Jacobians::of(g, &chain)
                        .platform_to_joint()
                        .expect("regular end");
                    for i in 0..3 {
                        // Up to rounding: relative 1e-12, and 16 eps of |J_i| |u| for the
                        // cancellation in J_i . u; not for subnormal limits, whose products
                        // keep no relative accuracy.
                        let r = clavel_fuzz::dot(m[i], u).abs() * speed;
                        let slack = 16.0 * f64::EPSILON * clavel_fuzz::norm(m[i]) * speed;
                        assert!(
                            rate[i] < 1e-200 || r <= rate[i] * (1.0 + 1e-12) + slack,
                            "joint {i} rate {r:e} > {:e} at {end:?} at speed {speed:e}",
                            rate[i]
                        );
                    }
                }
            }
            Err(e) => assert_ne!(s, 0, "core refuses ({e:?}), ABI gave {speed}"),
        }
    }
});
