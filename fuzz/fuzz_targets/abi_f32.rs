//! The C ABI's f32 functions: on robot structs of arbitrary bytes (the refusal thresholds
//! included), with null and misaligned pointers and any numbers, every status is one the header
//! names, CLAVEL_OK means finite outputs and any other status untouched outputs, bad arguments
//! give CLAVEL_BAD_INPUT; on robots built in both precisions from the same numbers, every f32
//! answer agrees with the f64 core within a bound from the pose's conditioning
//! ([`clavel_fuzz::f32_pair`]), and f32 answers only where f64 does.
#![no_main]
use clavel::*;
use clavel_core::Branch;
use clavel_fuzz::f32_pair;
use clavel_fuzz::{angles, pointer, position, Input};
use libfuzzer_sys::fuzz_target;

const SENTINEL: u32 = 0x7fa0_0001;
const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;

fn num(inp: &mut Input) -> f32 {
    match inp.byte() & 3 {
        0 => inp.raw_f32(),
        1 => (inp.byte() as i8) as f32 * 0.05,
        _ => inp.range(-2.0, 2.0) as f32,
    }
}

fn check(s: i32, out: &[f32]) {
    assert!((0..CLAVEL_STATUS_COUNT).contains(&s), "status {s}");
    if s == 0 {
        assert!(out.iter().all(|x| x.is_finite()), "OK with {out:?}");
    } else {
        assert!(
            out.iter().all(|x| x.to_bits() == SENTINEL),
            "status {s} but wrote {out:?}"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let mut spare = [0u64; 64];
    if inp.byte() & 1 == 0 {
        // Agreement with f64.
        let Some((r32, g)) = f32_pair::robots_pair(&mut inp) else {
            return;
        };
        let p = position(&mut inp, &g).map(|x| x as f32);
        let b = Branch::from_index(inp.byte() & 7).expect("0..7");
        f32_pair::ik(&r32, &g, p, b);
        f32_pair::leg_angles(&r32, p);
        f32_pair::jacobians(&r32, &g, p, b);
        let t = angles(&mut inp).map(|x| x as f32);
        f32_pair::fk(&r32, &g, t, (inp.byte() & 1) as i32);
        return;
    }
    // Arbitrary robots and arguments.
    let mut robot: clavel_robot_f32 = unsafe { std::mem::zeroed() };
    let size = std::mem::size_of::<clavel_robot_f32>();
    let bytes = unsafe {
        std::slice::from_raw_parts_mut((&mut robot as *mut clavel_robot_f32).cast::<u8>(), size)
    };
    if inp.byte() & 1 == 0 {
        for b in bytes.iter_mut() {
            *b = inp.byte();
        }
    } else {
        let d = [num(&mut inp), num(&mut inp), num(&mut inp), num(&mut inp)];
        let s = unsafe { clavel_paper_robot_f32(d[0], d[1], d[2], d[3], &mut robot) };
        assert!(s == 0 || s == BAD, "paper robot f32: {s}");
        for _ in 0..inp.below(4) {
            let at = (inp.u32() as usize) % size;
            bytes[at] = inp.byte();
        }
        if inp.byte() & 1 == 1 {
            let s = unsafe { clavel_robot_update_f32(&mut robot) };
            assert!(s == 0 || s == BAD, "update f32: {s}");
        }
    }
    let p = [num(&mut inp), num(&mut inp), num(&mut inp)];
    let branch = if inp.byte() & 7 == 0 {
        inp.u32()
    } else {
        (inp.byte() & 7) as u32
    };
    let sent = f32::from_bits(SENTINEL);
    // ik
    let (mut pin, mut t) = (p, [sent; 3]);
    let (rp, ok0) = pointer(&mut inp, &mut robot, &mut spare);
    let (pp, ok1) = pointer(&mut inp, pin.as_mut_ptr(), &mut spare);
    let (tp, ok2) = pointer(&mut inp, t.as_mut_ptr(), &mut spare);
    let s = unsafe { clavel_ik_f32(rp, pp, branch, tp) };
    check(s, &t);
    if !(ok0 && ok1 && ok2 && branch <= 7) {
        assert_eq!(s, BAD, "ik_f32 with a bad argument: {s}");
    }
    // leg angle
    let leg = if inp.byte() & 7 == 0 {
        inp.u32() as i32
    } else {
        inp.below(3) as i32
    };
    let mut t1 = sent;
    let (rp, ok0) = pointer(&mut inp, &mut robot, &mut spare);
    let (tp, ok1) = pointer(&mut inp, &mut t1, &mut spare);
    let s = unsafe { clavel_leg_angle_f32(rp, leg, p[0], p[1], p[2], tp) };
    check(s, &[t1]);
    if !(ok0 && ok1 && (0..3).contains(&leg)) {
        assert_eq!(s, BAD, "leg_angle_f32 with a bad argument: {s}");
    }
    // fk
    let th = [num(&mut inp), num(&mut inp), num(&mut inp)];
    let assembly = if inp.byte() & 7 == 0 {
        inp.u32() as i32
    } else {
        (inp.byte() & 1) as i32
    };
    let (mut tin, mut q) = (th, [sent; 3]);
    let (rp, ok0) = pointer(&mut inp, &mut robot, &mut spare);
    let (ip, ok1) = pointer(&mut inp, tin.as_mut_ptr(), &mut spare);
    let (op, ok2) = pointer(&mut inp, q.as_mut_ptr(), &mut spare);
    let s = unsafe { clavel_fk_f32(rp, ip, assembly, op) };
    check(s, &q);
    if !(ok0 && ok1 && ok2 && (0..2).contains(&assembly)) {
        assert_eq!(s, BAD, "fk_f32 with a bad argument: {s}");
    }
    // jacobians
    let mut j = clavel_pose_jacobians_f32 {
        direct: [[sent; 3]; 3],
        inverse: [sent; 3],
        ik_jacobian: [[sent; 3]; 3],
        condition: sent,
        measure: sent,
    };
    let mut pin = p;
    let (rp, ok0) = pointer(&mut inp, &mut robot, &mut spare);
    let (pp, ok1) = pointer(&mut inp, pin.as_mut_ptr(), &mut spare);
    let (jp, ok2) = pointer(&mut inp, &mut j, &mut spare);
    let s = unsafe { clavel_jacobians_f32(rp, pp, branch, jp) };
    let all: Vec<f32> = j
        .direct
        .iter()
        .chain(j.ik_jacobian.iter())
        .flatten()
        .chain(j.inverse.iter())
        .copied()
        .chain([j.condition, j.measure])
        .collect();
    check(s, &all);
    if !(ok0 && ok1 && ok2 && branch <= 7) {
        assert_eq!(s, BAD, "jacobians_f32 with a bad argument: {s}");
    }
    if s == 0 {
        assert!((0.0..=1.0).contains(&j.measure), "measure {}", j.measure);
    }
    // segment speed
    let p1 = [num(&mut inp), num(&mut inp), num(&mut inp)];
    let mut rate = [num(&mut inp).abs(), f32::INFINITY, num(&mut inp)];
    let mut accel = [num(&mut inp).abs(), num(&mut inp), f32::INFINITY];
    let (mut a0, mut a1, mut v) = (p, p1, sent);
    let (rp, ok0) = pointer(&mut inp, &mut robot, &mut spare);
    let (q0, ok1) = pointer(&mut inp, a0.as_mut_ptr(), &mut spare);
    let (q1, ok2) = pointer(&mut inp, a1.as_mut_ptr(), &mut spare);
    let (mr, ok3) = pointer(&mut inp, rate.as_mut_ptr(), &mut spare);
    let (ma, ok4) = pointer(&mut inp, accel.as_mut_ptr(), &mut spare);
    let (vp, ok5) = pointer(&mut inp, &mut v, &mut spare);
    let s = unsafe { clavel_segment_speed_f32(rp, q0, q1, mr, ma, branch, vp) };
    check(s, &[v]);
    if !(ok0 && ok1 && ok2 && ok3 && ok4 && ok5 && branch <= 7) {
        assert_eq!(s, BAD, "segment_speed_f32 with a bad argument: {s}");
    }
    if s == 0 {
        assert!(v >= 0.0, "speed {v}");
    }
});
