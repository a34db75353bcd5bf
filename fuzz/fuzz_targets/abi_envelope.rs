//! The C ABI's envelope queries (`clavel_envelope_contains_f64`, `clavel_envelope_clip_f64`)
//! over caller-owned tables: any layout numbers and lengths (which must not make the library
//! read past the arrays or overflow), null and misaligned pointers, any points. Properties: a
//! status the header names; CLAVEL_BAD_INPUT for an inconsistent table or bad pointers, a
//! non-finite point; on a consistent table, `contains` is the core's `Table::contains`, `clip`
//! is CLAVEL_OUTSIDE_ENVELOPE exactly when p0 is outside and otherwise the core's point, which
//! is contained; outputs untouched on any status but CLAVEL_OK.
#![no_main]
use clavel::*;
use clavel_core::envelope::PIECES;
use clavel_fuzz::{point_in_piece, pointer, table, Input};
use libfuzzer_sys::fuzz_target;

const SENTINEL: u64 = 0x7ff4_dead_beef_0001;
const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;
const OUTSIDE: i32 = clavel_status::CLAVEL_OUTSIDE_ENVELOPE as i32;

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
    // Sometimes a field made inconsistent. The arrays stay as allocated (n values): a library
    // that trusted a larger len or layout would read past them (AddressSanitizer sees it).
    let mut consistent = true;
    match inp.byte() & 15 {
        0 => {
            env.len = inp.u64() as usize;
            consistent = env.len == n;
        }
        1 => {
            env.slabs = inp.u64() as usize;
            consistent = env.slabs == td.layout.slabs;
        }
        2 => {
            env.sectors = inp.u64() as usize;
            consistent = env.sectors == td.layout.sectors;
        }
        3 => {
            // A layout whose product wraps around to the real length.
            let s = 1usize << (1 + inp.below(62));
            env.slabs = s;
            env.sectors = (n / PIECES).wrapping_mul(usize::MAX / s + 1) / 4 * 4;
            consistent = env.slabs == td.layout.slabs && env.sectors == td.layout.sectors;
        }
        4 => {
            env.rin = std::ptr::null();
            consistent = false;
        }
        5 => {
            env.rout = unsafe { (td.rout.as_ptr() as *const u8).add(1 + inp.below(7)) }.cast();
            consistent = false;
        }
        _ => {}
    }
    let end = |inp: &mut Input| -> [f64; 3] {
        match inp.byte() & 3 {
            0 => [inp.raw_f64(), inp.raw_f64(), inp.raw_f64()],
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
                point_in_piece(&t, k, j, q, uvw, 1e-6).unwrap_or([0.0; 3])
            }
        }
    };
    let p0 = end(&mut inp);
    let p1 = end(&mut inp);
    let finite = |p: &[f64; 3]| p.iter().all(|x| x.is_finite());
    let valid = consistent && t.is_valid();
    // contains.
    let mut pin = p0;
    let mut inside: i32 = -7;
    let (ep, e_ok) = pointer(&mut inp, &mut env, &mut spare);
    let (pp, p_ok) = pointer(&mut inp, pin.as_mut_ptr(), &mut spare);
    let (ip, i_ok) = pointer(&mut inp, &mut inside, &mut spare);
    let s = unsafe { clavel_envelope_contains_f64(ep, pp, ip) };
    assert!((0..CLAVEL_STATUS_COUNT).contains(&s), "status {s}");
    let good = e_ok && p_ok && i_ok && valid && finite(&p0);
    if good {
        assert_eq!(s, 0, "contains on a valid table: status {s}");
        assert_eq!(inside, t.contains(p0) as i32, "contains({p0:?})");
    } else {
        assert_eq!(
            s, BAD,
            "contains with a bad argument: status {s} (env {env:?} ok {e_ok} p {p0:?} ok {p_ok} inside ok {i_ok} consistent {consistent} valid {valid}, layout {:?})",
            td.layout
        );
        assert_eq!(inside, -7, "contains wrote on failure");
    }
    // clip.
    let (mut a0, mut a1) = (p0, p1);
    let mut out = [f64::from_bits(SENTINEL); 3];
    let (ep, e_ok) = pointer(&mut inp, &mut env, &mut spare);
    let (q0, ok0) = pointer(&mut inp, a0.as_mut_ptr(), &mut spare);
    let (q1, ok1) = pointer(&mut inp, a1.as_mut_ptr(), &mut spare);
    let (op, o_ok) = pointer(&mut inp, out.as_mut_ptr(), &mut spare);
    let s = unsafe { clavel_envelope_clip_f64(ep, q0, q1, op) };
    assert!((0..CLAVEL_STATUS_COUNT).contains(&s), "status {s}");
    let good = e_ok && ok0 && ok1 && o_ok && valid && finite(&p0) && finite(&p1);
    if !good {
        assert_eq!(s, BAD, "clip with a bad argument: status {s}");
    } else if !t.contains(p0) {
        assert_eq!(s, OUTSIDE, "clip from outside: status {s}");
    } else {
        assert_eq!(s, 0, "clip on a valid table from inside: status {s}");
        assert!(t.contains(out), "clip's point {out:?} not contained");
        let want = t.clip(p0, p1).expect("core clip from inside");
        // The core's point; where the core broke its promise (a point not contained), the
        // start, as the ABI documents (the core's own target, core_envelope, flags that).
        let want = if t.contains(want) { want } else { p0 };
        assert_eq!(
            out.map(f64::to_bits),
            want.map(f64::to_bits),
            "clip({p0:?}, {p1:?}): ABI {out:?}, core {want:?}"
        );
    }
    if s != 0 {
        assert!(
            out.iter().all(|x| x.to_bits() == SENTINEL),
            "clip wrote on status {s}"
        );
    }
});
