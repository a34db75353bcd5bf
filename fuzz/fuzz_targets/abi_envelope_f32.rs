//! The C ABI's single-precision envelope (`clavel_envelope_to_f32`, `clavel_envelope_contains_f32`,
//! `clavel_envelope_clip_f32`) over tables of any numbers, with fields made inconsistent, null
//! and misaligned pointers, any points. Properties: a status the header names; CLAVEL_BAD_INPUT
//! for an invalid table, bad pointers or a non-finite point, with nothing written; the f32 table
//! of a valid f64 one has every usable piece inside its f64 piece; `contains_f32` accepts only
//! what the f64 `contains` accepts; `clip_f32` is CLAVEL_OUTSIDE_ENVELOPE exactly when
//! `contains_f32` refuses p0, and otherwise returns a point that both queries accept, within the
//! box of the move's ends.
#![no_main]
use clavel::*;
use clavel_core::envelope::PIECES;
use clavel_fuzz::{point_in_piece, pointer, table, Input};
use libfuzzer_sys::fuzz_target;

const SENTINEL: u32 = 0x7fa0_beef;
const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;
const OUTSIDE: i32 = clavel_status::CLAVEL_OUTSIDE_ENVELOPE as i32;

fn widen(p: [f32; 3]) -> [f64; 3] {
    p.map(f64::from)
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let mut spare = [0u64; 64];
    let td = table(&mut inp);
    let t = td.table();
    let n = td.rin.len();
    let mut env = clavel_envelope_f64 {
        z0: td.layout.z0,
        dz: td.layout.dz,
        slabs: td.layout.slabs,
        sectors: td.layout.sectors,
        rin: td.rin.as_ptr(),
        rout: td.rout.as_ptr(),
        len: n,
    };
    // The f32 table, into arrays of the real length (a wrong `len` must not be trusted).
    let mut rin32 = vec![f32::from_bits(SENTINEL); n];
    let mut rout32 = vec![f32::from_bits(SENTINEL); n];
    let mut env32: clavel_envelope_f32 = unsafe { std::mem::zeroed() };
    let untouched32 = |e: &clavel_envelope_f32| e.rin.is_null() && e.rout.is_null() && e.len == 0;
    let mut len = n;
    if inp.byte() & 7 == 0 {
        len = inp.u64() as usize;
    }
    let (ep, e_ok) = pointer(&mut inp, &mut env, &mut spare);
    let (op, o_ok) = pointer(&mut inp, &mut env32, &mut spare);
    let s = unsafe { clavel_envelope_to_f32(ep, rin32.as_mut_ptr(), rout32.as_mut_ptr(), len, op) };
    assert!(s == 0 || s == BAD, "to_f32 status {s}");
    let args_ok = e_ok && o_ok && len == n;
    if !(args_ok && t.is_valid()) {
        assert_eq!(
            s, BAD,
            "to_f32 of an invalid table or bad arguments: status {s}"
        );
    }
    if s != 0 {
        assert!(untouched32(&env32), "to_f32 wrote the struct on {s}");
        assert!(
            rin32.iter().chain(&rout32).all(|x| x.to_bits() == SENTINEL),
            "to_f32 wrote the arrays on {s}"
        );
        if args_ok && t.is_valid() {
            // Refused only for a layout that single precision cannot hold.
            let top = td.layout.z0 + td.layout.dz * td.layout.slabs as f64;
            let f32_max = f32::MAX as f64;
            assert!(
                td.layout.z0.abs().max(top.abs()) > 0.99 * f32_max || (td.layout.dz as f32) == 0.0,
                "to_f32 refused a valid table of layout {:?}",
                td.layout
            );
        }
        return;
    }
    assert_eq!(
        (env32.slabs, env32.sectors, env32.len),
        (td.layout.slabs, td.layout.sectors, n)
    );
    for i in 0..n {
        let (a, b) = (rin32[i], rout32[i]);
        if a <= b {
            // Inside the f64 piece: rin no smaller (as a radius, a negative one being 0), rout
            // no larger.
            let (a64, b64) = (td.rin[i], td.rout[i]);
            assert!(
                a64 <= b64,
                "piece {i}: f32 [{a}, {b}] from an empty f64 [{a64}, {b64}]"
            );
            assert!(
                f64::from(b) <= b64 && f64::from(a).max(0.0) >= a64.max(0.0),
                "piece {i}: f32 [{a}, {b}] not inside f64 [{a64}, {b64}]"
            );
        }
    }
    // Sometimes an f32 field made inconsistent (the arrays stay as allocated).
    let mut consistent = true;
    match inp.byte() & 15 {
        0 => {
            env32.len = inp.u64() as usize;
            consistent = env32.len == n;
        }
        1 => {
            env32.slabs = inp.u64() as usize;
            consistent = env32.slabs == td.layout.slabs;
        }
        2 => {
            env32.sectors = inp.u64() as usize;
            consistent = env32.sectors == td.layout.sectors;
        }
        3 => {
            env32.rin = std::ptr::null();
            consistent = false;
        }
        4 => {
            env32.rout = unsafe { (rout32.as_ptr() as *const u8).add(1 + inp.below(3)) }.cast();
            consistent = false;
        }
        _ => {}
    }
    let end = |inp: &mut Input| -> [f32; 3] {
        let p = match inp.byte() & 3 {
            0 => {
                return [
                    inp.raw_f64() as f32,
                    inp.raw_f64() as f32,
                    inp.raw_f64() as f32,
                ]
            }
            1 => [
                inp.range(-2.0, 2.0),
                inp.range(-2.0, 2.0),
                inp.range(-2.0, 2.0),
            ],
            _ => {
                let (k, j, q) = (
                    inp.below(t.layout.slabs),
                    inp.below(t.layout.sectors),
                    inp.below(PIECES),
                );
                let uvw = [inp.unit(), inp.unit(), inp.unit()];
                point_in_piece(&t, k, j, q, uvw, 1e-3).unwrap_or([0.0; 3])
            }
        };
        p.map(|x| x as f32)
    };
    let p0 = end(&mut inp);
    let p1 = end(&mut inp);
    let finite = |p: &[f32; 3]| p.iter().all(|x| x.is_finite());
    // contains.
    let mut pin = p0;
    let mut inside: i32 = -7;
    let (ep, e_ok) = pointer(&mut inp, &mut env32, &mut spare);
    let (pp, p_ok) = pointer(&mut inp, pin.as_mut_ptr(), &mut spare);
    let (ip, i_ok) = pointer(&mut inp, &mut inside, &mut spare);
    let s = unsafe { clavel_envelope_contains_f32(ep, pp, ip) };
    assert!((0..CLAVEL_STATUS_COUNT).contains(&s), "status {s}");
    let good = e_ok && p_ok && i_ok && consistent && finite(&p0);
    let mut in0 = None;
    if good {
        assert_eq!(s, 0, "contains_f32 on a valid table: status {s}");
        assert!(inside == 0 || inside == 1, "inside {inside}");
        if inside == 1 {
            assert!(
                t.contains(widen(p0)),
                "contains_f32({p0:?}) but not the f64 contains; layout {:?}, rin {:?}, rout {:?}",
                td.layout,
                td.rin,
                td.rout
            );
        }
        in0 = Some(inside == 1);
    } else {
        assert_eq!(s, BAD, "contains_f32 with a bad argument: status {s}");
        assert_eq!(inside, -7, "contains_f32 wrote on failure");
    }
    // clip.
    let (mut a0, mut a1) = (p0, p1);
    let mut out = [f32::from_bits(SENTINEL); 3];
    let (ep, e_ok) = pointer(&mut inp, &mut env32, &mut spare);
    let (q0, ok0) = pointer(&mut inp, a0.as_mut_ptr(), &mut spare);
    let (q1, ok1) = pointer(&mut inp, a1.as_mut_ptr(), &mut spare);
    let (qp, q_ok) = pointer(&mut inp, out.as_mut_ptr(), &mut spare);
    let s = unsafe { clavel_envelope_clip_f32(ep, q0, q1, qp) };
    assert!((0..CLAVEL_STATUS_COUNT).contains(&s), "status {s}");
    let good = e_ok && ok0 && ok1 && q_ok && consistent && finite(&p0) && finite(&p1);
    if !good {
        assert_eq!(s, BAD, "clip_f32 with a bad argument: status {s}");
    } else {
        // p0's membership by the f32 query (asked again where the contains call above had a bad
        // argument of its own).
        let starts_in = in0.unwrap_or_else(|| {
            let mut v = -7;
            let st = unsafe { clavel_envelope_contains_f32(&env32, p0.as_ptr(), &mut v) };
            assert_eq!(st, 0);
            v == 1
        });
        if !starts_in {
            assert_eq!(s, OUTSIDE, "clip_f32 from outside: status {s}");
        } else {
            assert_eq!(s, 0, "clip_f32 from inside: status {s}");
            let mut v = -7;
            let st = unsafe { clavel_envelope_contains_f32(&env32, out.as_ptr(), &mut v) };
            assert!(
                st == 0 && v == 1,
                "clip_f32's point {out:?} not contained by contains_f32"
            );
            assert!(
                t.contains(widen(out)),
                "clip_f32's point {out:?} not contained by the f64 contains"
            );
            for k in 0..3 {
                let (lo, hi) = (p0[k].min(p1[k]), p0[k].max(p1[k]));
                let m = 1e-5 * p0[k].abs().max(p1[k].abs());
                assert!(
                    out[k] >= lo - m && out[k] <= hi + m,
                    "clip_f32({p0:?}, {p1:?}) = {out:?} outside the move's box"
                );
            }
        }
    }
    if s != 0 {
        assert!(
            out.iter().all(|x| x.to_bits() == SENTINEL),
            "clip_f32 wrote on status {s}"
        );
    }
});
