//! The C ABI's firmware constructors (Klipper, RepRapFirmware, FluidNC, grblHAL parameter sets,
//! f64 and f32) on any numbers (mostly in the millimetre and degree ranges of real printers, or
//! any bits) and null / misaligned pointers. Properties: CLAVEL_OK or CLAVEL_BAD_INPUT only; on
//! CLAVEL_BAD_INPUT the robot is untouched; an f32 robot only where the f64 one is built; a
//! robot built is accepted by `clavel_robot_update_*`, the f64 one as a fixed point (up to the
//! sign of a zero: the derived frames and no-limit checks come out as -0.0 or 0.0), and its IK at
//! any point gives a named status with finite angles.
#![no_main]
use clavel::*;
use clavel_fuzz::{pointer, Input};
use libfuzzer_sys::fuzz_target;

const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;

fn num(inp: &mut Input, lo: f64, hi: f64) -> f64 {
    match inp.byte() & 7 {
        0 => inp.raw_f64(),
        1 => 0.0,
        2 => -inp.range(lo, hi),
        _ => inp.range(lo, hi),
    }
}

fn three(inp: &mut Input, lo: f64, hi: f64) -> [f64; 3] {
    let a = num(inp, lo, hi);
    if inp.byte() & 1 == 0 {
        // Equal legs, as most printers have.
        [a; 3]
    } else {
        [a, num(inp, lo, hi), num(inp, lo, hi)]
    }
}

/// The struct's numbers as text, a zero's sign dropped.
fn text<T: std::fmt::Debug>(r: &T) -> String {
    format!("{r:?}")
        .replace("-0.0,", "0.0,")
        .replace("-0.0]", "0.0]")
}

fn bytes<T>(r: &mut T) -> &mut [u8] {
    unsafe { std::slice::from_raw_parts_mut((r as *mut T).cast::<u8>(), std::mem::size_of::<T>()) }
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let mut spare = [0u64; 64];
    let kind = inp.byte() % 4;
    let mut a = three(&mut inp, 50.0, 400.0);
    let mut b = three(&mut inp, 100.0, 900.0);
    let mut c = three(&mut inp, -30.0, 300.0);
    let mut d = three(&mut inp, -5.0, 5.0);
    let mut lim = [num(&mut inp, -90.0, 0.0), num(&mut inp, 0.0, 120.0)];
    let mut settings = [
        num(&mut inp, 100.0, 900.0),
        num(&mut inp, 50.0, 400.0),
        num(&mut inp, 100.0, 600.0),
        num(&mut inp, 20.0, 200.0),
    ];
    let x = [
        num(&mut inp, 20.0, 400.0),
        num(&mut inp, 0.0, 0.3),
        num(&mut inp, -60.0, 60.0),
        num(&mut inp, 50.0, 900.0),
    ];
    let mut r64: clavel_robot_f64 = unsafe { std::mem::zeroed() };
    let mut r32: clavel_robot_f32 = unsafe { std::mem::zeroed() };
    bytes(&mut r64).fill(0xa5);
    bytes(&mut r32).fill(0xa5);
    let (pa, oka) = pointer(&mut inp, a.as_mut_ptr(), &mut spare);
    let (pb, okb) = pointer(&mut inp, b.as_mut_ptr(), &mut spare);
    let (pc, okc) = pointer(&mut inp, c.as_mut_ptr(), &mut spare);
    let (pd, okd) = pointer(&mut inp, d.as_mut_ptr(), &mut spare);
    let (pl, _) = pointer(&mut inp, lim.as_mut_ptr(), &mut spare);
    let (ps, oks) = pointer(&mut inp, settings.as_mut_ptr(), &mut spare);
    let (o64, ok64) = pointer(&mut inp, &mut r64, &mut spare);
    let (o32, ok32) = pointer(&mut inp, &mut r32, &mut spare);
    let (s64, s32, args_ok) = unsafe {
        match kind {
            0 => (
                clavel_klipper_robot_f64(x[0], pa, pb, pc, x[1], o64),
                clavel_klipper_robot_f32(x[0], pa, pb, pc, x[1], o32),
                oka && okb && okc,
            ),
            1 => (
                clavel_rrf_robot_f64(x[0], pa, pb, pc, pd, pl, x[1], o64),
                clavel_rrf_robot_f32(x[0], pa, pb, pc, pd, pl, x[1], o32),
                // A null limits pointer is allowed (no range); a misaligned one is not.
                oka && okb && okc && okd,
            ),
            2 => (
                clavel_fluidnc_robot_f64(x[0], x[3], x[2].abs() * 10.0, x[1] * 1000.0, o64),
                clavel_fluidnc_robot_f32(x[0], x[3], x[2].abs() * 10.0, x[1] * 1000.0, o32),
                true,
            ),
            _ => (
                clavel_grblhal_robot_f64(ps, x[2], x[2] * 2.0, o64),
                clavel_grblhal_robot_f32(ps, x[2], x[2] * 2.0, o32),
                oks,
            ),
        }
    };
    for (s, ok) in [(s64, ok64), (s32, ok32)] {
        assert!(s == 0 || s == BAD, "firmware constructor status {s}");
        if !(ok && args_ok) {
            assert_eq!(s, BAD, "a bad pointer accepted");
        }
    }
    if s64 != 0 {
        assert!(
            bytes(&mut r64).iter().all(|x| *x == 0xa5),
            "f64 robot written on {s64}"
        );
    }
    if s32 != 0 {
        assert!(
            bytes(&mut r32).iter().all(|x| *x == 0xa5),
            "f32 robot written on {s32}"
        );
    }
    if s32 == 0 && ok64 {
        assert_eq!(s64, 0, "an f32 robot where no f64 one is built");
    }
    if s64 == 0 {
        let before = text(&r64);
        let s = unsafe { clavel_robot_update_f64(&mut r64) };
        assert_eq!(s, 0, "update refuses a constructor's robot: {before}");
        assert_eq!(text(&r64), before, "update changed a constructor's robot");
        let p = [
            inp.range(-0.5, 0.5),
            inp.range(-0.5, 0.5),
            inp.range(-1.0, 0.2),
        ];
        let mut t = [0.0; 3];
        let s = unsafe { clavel_ik_f64(&r64, p.as_ptr(), (inp.byte() & 7) as u32, t.as_mut_ptr()) };
        assert!((0..CLAVEL_STATUS_COUNT).contains(&s));
        if s == 0 {
            assert!(t.iter().all(|v| v.is_finite()));
        }
    }
    if s32 == 0 {
        // Accepted; not a fixed point: the constructor rounds what it derived from the exact
        // settings, the update derives from the rounded legs (both within rounding of each
        // other).
        let s = unsafe { clavel_robot_update_f32(&mut r32) };
        assert_eq!(
            s,
            0,
            "update_f32 refuses a constructor's robot: {:?} (kind {kind}, f64 {})",
            r32,
            text(&r64)
        );
    }
});
