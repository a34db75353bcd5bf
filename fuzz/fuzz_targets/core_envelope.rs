//! The certified envelope's queries (`Table::contains`, `Table::clip`) on arbitrary tables and
//! moves: no panic, and the properties of [`clavel_fuzz::envelope_properties`].
#![no_main]
use clavel_core::envelope::Layout;
use clavel_fuzz::{envelope_properties, layout_ok, point_in_piece, table, Input};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    // Arbitrary layout sizes first: is_valid must answer for any numbers (no overflow).
    let wild = Layout {
        z0: inp.raw_f64(),
        dz: inp.raw_f64(),
        slabs: inp.u64() as usize,
        sectors: inp.u64() as usize,
    };
    let _ = wild.is_valid();
    // And a table over it with arrays of any length: the length check must not overflow.
    let none: [f64; 0] = [];
    let _ = clavel_core::envelope::Table {
        layout: wild,
        rin: &none,
        rout: &none,
    }
    .is_valid();
    let td = table(&mut inp);
    let t = td.table();
    // Ends: arbitrary bits, or points inside a piece of a cell.
    let end = |inp: &mut Input| -> [f64; 3] {
        if inp.byte() & 1 == 0 {
            return [inp.raw_f64(), inp.raw_f64(), inp.raw_f64()];
        }
        let (k, j, q) = (
            inp.below(t.layout.slabs),
            inp.below(t.layout.sectors),
            inp.below(clavel_core::envelope::PIECES),
        );
        let uvw = [inp.unit(), inp.unit(), inp.unit()];
        match point_in_piece(&t, k, j, q, uvw, 1e-6) {
            Some(p) => {
                if t.is_valid() && layout_ok(&t) {
                    // Well inside a piece is contained.
                    assert!(t.contains(p), "{p:?} well inside cell ({k}, {j}) piece {q}");
                }
                p
            }
            None => [
                inp.range(-2.0, 2.0),
                inp.range(-2.0, 2.0),
                inp.range(-2.0, 2.0),
            ],
        }
    };
    let p0 = end(&mut inp);
    let p1 = end(&mut inp);
    envelope_properties(&td, p0, p1);
});
