//! The f32 envelope queries against the f64 ones (the core's `Table`): on tables written by
//! `clavel_envelope_to_f32`, whatever `clavel_envelope_contains_f32` accepts the f64 query
//! accepts, over random points and points placed within a few units in the last place of every
//! kind of cell boundary (slab planes, sector rays, inner and outer radii, the axis); the f32
//! query refuses only points near a boundary; `clip` in f32 returns a point both precisions
//! contain, near the f64 clip's; and every bad table or input is a status.

use clavel::envelope32::{round_down, round_up};
use clavel::*;
use clavel_core::envelope::{diamond, ray, Layout, Table};
use std::ptr;

const OK: i32 = clavel_status::CLAVEL_OK as i32;
const BAD: i32 = clavel_status::CLAVEL_BAD_INPUT as i32;
const OUTSIDE: i32 = clavel_status::CLAVEL_OUTSIDE_ENVELOPE as i32;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    fn index(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

/// An f64 table with awkward numbers (none a float): `slabs` x `sectors` cells, each with a
/// solid piece from the axis or from an inner radius, some with a second piece, some empty.
struct Env64 {
    layout: Layout,
    rin: Vec<f64>,
    rout: Vec<f64>,
}

impl Env64 {
    fn new(seed: u64, z0: f64, dz: f64, slabs: usize, sectors: usize, scale: f64) -> Env64 {
        let mut r = Rng(seed);
        let n = slabs * sectors * 2;
        let mut rin = vec![f64::INFINITY; n];
        let mut rout = vec![f64::NEG_INFINITY; n];
        for cell in 0..slabs * sectors {
            match cell % 7 {
                0 => {} // empty
                1 | 2 => {
                    rin[2 * cell] = scale * r.range(0.01, 0.05);
                    rout[2 * cell] = scale * r.range(0.06, 0.1);
                    rin[2 * cell + 1] = scale * r.range(0.12, 0.15);
                    rout[2 * cell + 1] = scale * r.range(0.16, 0.3);
                }
                _ => {
                    rin[2 * cell] = 0.0;
                    rout[2 * cell] = scale * r.range(0.1, 0.3);
                }
            }
        }
        Env64 {
            layout: Layout {
                z0,
                dz,
                slabs,
                sectors,
            },
            rin,
            rout,
        }
    }
    fn table(&self) -> Table<'_> {
        Table {
            layout: self.layout,
            rin: &self.rin,
            rout: &self.rout,
        }
    }
    fn c(&self) -> clavel_envelope_f64 {
        clavel_envelope_f64 {
            z0: self.layout.z0,
            dz: self.layout.dz,
            slabs: self.layout.slabs,
            sectors: self.layout.sectors,
            rin: self.rin.as_ptr(),
            rout: self.rout.as_ptr(),
            len: self.rin.len(),
        }
    }
}

/// The f32 table of `e`, written by `clavel_envelope_to_f32`, with its arrays.
fn to_f32(e: &Env64) -> (clavel_envelope_f32, Vec<f32>, Vec<f32>) {
    let n = e.rin.len();
    let (mut rin, mut rout) = (vec![f32::NAN; n], vec![f32::NAN; n]);
    let c = e.c();
    let mut out = std::mem::MaybeUninit::uninit();
    let s = unsafe {
        clavel_envelope_to_f32(&c, rin.as_mut_ptr(), rout.as_mut_ptr(), n, out.as_mut_ptr())
    };
    assert_eq!(s, OK);
    let t = unsafe { out.assume_init() };
    (t, rin, rout)
}

fn contains32(t: &clavel_envelope_f32, p: [f32; 3]) -> bool {
    let mut inside = -1;
    assert_eq!(
        unsafe { clavel_envelope_contains_f32(t, p.as_ptr(), &mut inside) },
        OK
    );
    assert!(inside == 0 || inside == 1);
    inside == 1
}

fn widen(p: [f32; 3]) -> [f64; 3] {
    p.map(f64::from)
}

/// A point near a boundary of `e`'s cells: a slab plane, a sector ray, a piece's radius or
/// the axis, moved off it by a few units in the last place of f32 (or not at all).
fn near_boundary(r: &mut Rng, e: &Env64) -> [f32; 3] {
    let l = e.layout;
    let k = r.index(l.slabs);
    let j = r.index(l.sectors);
    let cell = k * l.sectors + j;
    let ulps =
        |r: &mut Rng, x: f64| x * (1.0 + (r.range(-8.0, 8.0)).round() * f32::EPSILON as f64 / 2.0);
    let mut z = l.z0 + l.dz * (k as f64 + r.next());
    let w = 4.0 / l.sectors as f64;
    let mut d = w * (j as f64 + r.next());
    let piece = 2 * cell + r.index(2);
    let (a, b) = (e.rin[piece], e.rout[piece]);
    let mut rad = if a <= b {
        r.range(a, b)
    } else {
        r.range(0.0, 0.3)
    };
    match r.index(5) {
        0 => {
            let edge = l.z0 + l.dz * (k as f64 + (r.index(2) as f64));
            z = ulps(r, edge)
        }
        1 => d = w * (j as f64) + (r.range(-8.0, 8.0)).round() * 1e-7,
        2 if a <= b => {
            let edge = if r.next() < 0.5 { a } else { b };
            rad = ulps(r, edge)
        }
        3 => rad = r.range(0.0, 1e-6) * 10f64.powi(-(r.index(30) as i32)),
        _ => {
            // All at once: a corner.
            z = ulps(r, l.z0 + l.dz * k as f64);
            d = w * (j as f64);
            if a <= b {
                rad = ulps(r, b);
            }
        }
    }
    let u = ray(d);
    [(rad * u[0]) as f32, (rad * u[1]) as f32, z as f32]
}

/// Whether `q` is within `tol` (m) of a boundary of its f64 cell: a slab plane, a sector's
/// edge ray, a piece's inner or outer circle.
fn near_a_boundary(e: &Env64, q: [f64; 3], tol: f64) -> bool {
    let l = e.layout;
    let tz = (q[2] - l.z0) / l.dz;
    if (tz - tz.round()).abs() * l.dz < tol {
        return true;
    }
    let (k, j) = (
        (tz.floor().max(0.0) as usize).min(l.slabs - 1),
        l.sector(q[0], q[1]),
    );
    let w = 4.0 / l.sectors as f64;
    for d in [w * j as f64, w * (j + 1) as f64] {
        let u = ray(d);
        if (u[0] * q[1] - u[1] * q[0]).abs() < tol {
            return true;
        }
    }
    let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
    (0..2).any(|p| {
        let i = (k * l.sectors + j) * 2 + p;
        let (a, b) = (e.rin[i], e.rout[i]);
        a <= b && ((r - a).abs() < tol || (r - b).abs() < tol)
    })
}

#[test]
fn conversion_brackets_every_piece() {
    let e = Env64::new(3, -0.912_345_678_9, 0.031_7, 9, 36, 1.0);
    let (t, rin, rout) = to_f32(&e);
    assert_eq!(t.z0, e.layout.z0 as f32);
    assert_eq!(t.dz, e.layout.dz as f32);
    assert_eq!((t.slabs, t.sectors, t.len), (9, 36, e.rin.len()));
    assert_eq!((t.rin, t.rout), (rin.as_ptr(), rout.as_ptr()));
    for i in 0..rin.len() {
        if e.rin[i] <= e.rout[i] {
            assert!(rin[i] as f64 >= e.rin[i] && (rin[i] as f64) < e.rin[i] + 1e-7);
            assert!(rout[i] as f64 <= e.rout[i] && (rout[i] as f64) > e.rout[i] - 1e-7);
        } else {
            assert_eq!((rin[i], rout[i]), (f32::INFINITY, f32::NEG_INFINITY));
        }
    }
    // Pieces the f64 query cannot use stay unused; a negative inner radius is its magnitude.
    assert_eq!(
        clavel::envelope32::conservative_piece(-0.5, 1.0),
        [0.5, round_down(1.0)]
    );
    assert_eq!(
        clavel::envelope32::conservative_piece(-2.0, -1.0),
        [f32::INFINITY, f32::NEG_INFINITY]
    );
    assert_eq!(
        clavel::envelope32::conservative_piece(0.3, 0.2),
        [f32::INFINITY, f32::NEG_INFINITY]
    );
    assert!(round_up(0.1) as f64 > 0.1 && (round_down(0.1) as f64) < 0.1);
}

/// f32 contains => f64 contains, over random points and points near every kind of boundary,
/// on tables of metres, millimetres and micrometres; and the f32 query refuses only points
/// within about 1e-6 (relative) of a boundary.
#[test]
fn contains_f32_implies_contains_f64() {
    let cases = [
        Env64::new(11, -0.912_345_678_9, 0.031_7, 9, 36, 1.0),
        Env64::new(12, -912.345_678_9, 31.7, 7, 64, 1000.0),
        Env64::new(13, 1.234_567e-4, 3.3e-6, 5, 8, 1e-5),
        Env64::new(14, -0.65, 0.1, 3, 4, 1.0),
    ];
    let mut r = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut accepted, mut refused_far) = (0usize, 0usize);
    let mut total = 0usize;
    for e in &cases {
        let t64 = e.table();
        let (t32, _rin, _rout) = to_f32(e);
        let l = e.layout;
        let zr = [l.z0 - l.dz, l.z0 + l.dz * (l.slabs as f64 + 1.0)];
        let rmax = 0.35 * e.rout.iter().cloned().fold(0.0, f64::max) / 0.3;
        for i in 0..60_000 {
            let p = if i % 2 == 0 {
                [
                    r.range(-rmax, rmax) as f32,
                    r.range(-rmax, rmax) as f32,
                    r.range(zr[0], zr[1]) as f32,
                ]
            } else {
                near_boundary(&mut r, e)
            };
            let (a32, a64) = (contains32(&t32, p), t64.contains(widen(p)));
            total += 1;
            assert!(!a32 || a64, "f32 accepts {p:?}, f64 does not");
            if a32 {
                accepted += 1;
            }
            if a64 && !a32 && i % 2 == 0 {
                // A refusal far from every boundary would be a bug: measure the distance.
                let q = widen(p);
                let tz = (q[2] - l.z0) / l.dz;
                let dz_edge = (tz - tz.round()).abs();
                let u = diamond(q[0], q[1]) * l.sectors as f64 / 4.0;
                let du = (u - u.round()).abs();
                let r2 = q[0] * q[0] + q[1] * q[1];
                let k = (tz.floor() as usize).min(l.slabs - 1);
                let j = (u.floor() as usize).min(l.sectors - 1);
                let near_r = (0..2).any(|qq| {
                    let i = (k * l.sectors + j) * 2 + qq;
                    let (a, b) = (e.rin[i], e.rout[i]);
                    a <= b
                        && ((r2 / (a * a) - 1.0).abs() < 1e-5 || (r2 / (b * b) - 1.0).abs() < 1e-5)
                });
                if !(dz_edge < 1e-5 || du < 1e-4 || near_r) {
                    refused_far += 1;
                }
            }
        }
    }
    assert_eq!(refused_far, 0, "f32 refused points far from any boundary");
    assert!(accepted > total / 5, "{accepted} of {total}");
}

/// Extreme points: subnormal, tiny and huge coordinates, zeros of both signs, the axis.
#[test]
fn extreme_points() {
    let e = Env64::new(21, -0.9, 0.1, 4, 8, 1.0);
    let t64 = e.table();
    let (t32, _a, _b) = to_f32(&e);
    let vals = [
        0.0f32,
        -0.0,
        f32::from_bits(1),
        -f32::from_bits(1),
        1e-40,
        1e-30,
        -1e-20,
        1e-10,
        0.05,
        -0.2,
        1e19,
        -3e38,
        f32::MAX,
    ];
    let zs = [-0.9f32, -0.85, -0.8, -0.75, -0.5, -0.5000001, 1e30, -1e30];
    let mut n = 0;
    for &x in &vals {
        for &y in &vals {
            for &z in &zs {
                let p = [x, y, z];
                let a32 = contains32(&t32, p);
                assert!(!a32 || t64.contains(widen(p)), "{p:?}");
                n += a32 as usize;
            }
        }
    }
    assert!(n > 20, "{n}");
}

/// Adversarial tables: radii below 2^-50 and above 2^60, negative inner radii, and slabs
/// and sectors at the f32 limits.
#[test]
fn adversarial_tables() {
    let mut r = Rng(77);
    for case in 0..6 {
        let (slabs, sectors) = [(3, 4), (2, 65_536), (1, 4), (5, 12), (4, 8), (2, 4)][case];
        let mut e = Env64::new(100 + case as u64, -0.3, 0.2, slabs, sectors, 1.0);
        for i in 0..e.rin.len() {
            match r.index(6) {
                0 => e.rin[i] = 1e-20,
                1 => e.rout[i] = 1e25,
                2 => e.rin[i] = -e.rin[i].min(1.0),
                3 => {
                    e.rin[i] = 0.0;
                    e.rout[i] = 1e-17;
                }
                _ => {}
            }
        }
        let t64 = e.table();
        let (t32, _a, _b) = to_f32(&e);
        for _ in 0..20_000 {
            let scale = 10f64.powi(r.index(40) as i32 - 25);
            let d = r.range(0.0, 4.0);
            let u = ray(d);
            let rad = scale * r.next();
            let p = [
                (rad * u[0]) as f32,
                (rad * u[1]) as f32,
                r.range(-0.35, 0.15) as f32,
            ];
            assert!(!contains32(&t32, p) || t64.contains(widen(p)), "{p:?}");
        }
    }
}

/// clip in f32: the point is contained in both precisions; it lies on the move, no further
/// along it than the f64 clip's point by more than single precision, and no shorter by more
/// than the boundary band the f32 query refuses.
#[test]
fn clip_f32_against_f64() {
    let e = Env64::new(31, -0.912_345_678_9, 0.031_7, 9, 36, 1.0);
    let t64 = e.table();
    let (t32, _a, _b) = to_f32(&e);
    let mut r = Rng(5);
    let (mut done, mut worst_short, mut worst_long) = (0, 0.0f64, 0.0f64);
    for _ in 0..20_000 {
        let p0 = [
            r.range(-0.3, 0.3) as f32,
            r.range(-0.3, 0.3) as f32,
            r.range(-0.95, -0.6) as f32,
        ];
        let p1 = [
            r.range(-0.3, 0.3) as f32,
            r.range(-0.3, 0.3) as f32,
            r.range(-0.95, -0.6) as f32,
        ];
        let mut out = [f32::NAN; 3];
        let s =
            unsafe { clavel_envelope_clip_f32(&t32, p0.as_ptr(), p1.as_ptr(), out.as_mut_ptr()) };
        if !contains32(&t32, p0) {
            assert_eq!(s, OUTSIDE);
            assert!(out[0].is_nan());
            continue;
        }
        assert_eq!(s, OK);
        done += 1;
        assert!(
            contains32(&t32, out) && t64.contains(widen(out)),
            "{p0:?} {p1:?} {out:?}"
        );
        let (a, b) = (widen(p0), widen(p1));
        let q64 = t64.clip(a, b).unwrap();
        let dp = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let len2 = dp.iter().map(|v| v * v).sum::<f64>();
        let along = |q: [f64; 3]| (0..3).map(|i| (q[i] - a[i]) * dp[i]).sum::<f64>() / len2.sqrt();
        let o = widen(out);
        // On the move (to single precision).
        let s32 = along(o);
        let off: f64 = (0..3)
            .map(|i| (o[i] - a[i] - s32 * dp[i] / len2.sqrt()).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(off < 1e-6, "off the move by {off}");
        let d = s32 - along(q64);
        worst_long = worst_long.max(d);
        worst_short = worst_short.max(-d);
        if -d > 1e-6 {
            // Short of the f64 point only within the band the f32 query refuses: every point
            // between the two is within a few um of a cell boundary.
            for f in [0.1, 0.3, 0.5, 0.7, 0.9] {
                let m = [0, 1, 2].map(|i| o[i] + f * (q64[i] - o[i]));
                assert!(
                    near_a_boundary(&e, m, 4e-6),
                    "{p0:?} {p1:?}: {m:?} far from every boundary"
                );
            }
        }
    }
    assert!(done > 1000, "{done}");
    assert!(worst_long < 2e-6, "f32 clip beyond f64's by {worst_long} m");
    // Along a move nearly parallel to a boundary the band is long: measured 7.8e-5 m.
    assert!(
        worst_short < 2e-4,
        "f32 clip short of f64's by {worst_short} m"
    );
}

#[test]
fn bad_tables_and_inputs() {
    let e = Env64::new(41, -0.9, 0.1, 4, 8, 1.0);
    let (t, rin, _rout) = to_f32(&e);
    let p = [0.0f32, 0.0, -0.7];
    let q = [0.1f32, 0.0, -0.7];
    let mut inside = 7;
    let mut out = [f32::NAN; 3];
    for bad in [
        clavel_envelope_f32 {
            len: t.len - 1,
            ..t
        },
        clavel_envelope_f32 {
            sectors: 6,
            len: 4 * 6 * 2,
            ..t
        },
        clavel_envelope_f32 { dz: 0.0, ..t },
        clavel_envelope_f32 { dz: f32::NAN, ..t },
        clavel_envelope_f32 {
            z0: f32::INFINITY,
            ..t
        },
        clavel_envelope_f32 {
            z0: 3e38,
            dz: 1e38,
            ..t
        },
        clavel_envelope_f32 {
            rin: ptr::null(),
            ..t
        },
        clavel_envelope_f32 {
            rout: (rin.as_ptr() as usize + 1) as *const f32,
            ..t
        },
        clavel_envelope_f32 {
            slabs: usize::MAX,
            sectors: usize::MAX,
            ..t
        },
        clavel_envelope_f32 {
            slabs: 1,
            sectors: 1 << 17,
            len: 1 << 18,
            ..t
        },
    ] {
        assert_eq!(
            unsafe { clavel_envelope_contains_f32(&bad, p.as_ptr(), &mut inside) },
            BAD
        );
        assert_eq!(
            unsafe { clavel_envelope_clip_f32(&bad, p.as_ptr(), q.as_ptr(), out.as_mut_ptr()) },
            BAD
        );
    }
    assert_eq!(inside, 7);
    let nan = [f32::NAN, 0.0, -0.7];
    unsafe {
        assert_eq!(
            clavel_envelope_contains_f32(&t, nan.as_ptr(), &mut inside),
            BAD
        );
        assert_eq!(
            clavel_envelope_contains_f32(ptr::null(), p.as_ptr(), &mut inside),
            BAD
        );
        assert_eq!(
            clavel_envelope_contains_f32(&t, ptr::null(), &mut inside),
            BAD
        );
        assert_eq!(
            clavel_envelope_contains_f32(&t, p.as_ptr(), ptr::null_mut()),
            BAD
        );
        assert_eq!(
            clavel_envelope_clip_f32(&t, p.as_ptr(), nan.as_ptr(), out.as_mut_ptr()),
            BAD
        );
        assert_eq!(
            clavel_envelope_clip_f32(&t, p.as_ptr(), q.as_ptr(), ptr::null_mut()),
            BAD
        );
    }
    assert!(out[0].is_nan());
    // The conversion: bad f64 tables, a wrong length, null outputs, a layout f32 cannot hold.
    let c = e.c();
    let n = e.rin.len();
    let (mut a, mut b) = (vec![0f32; n], vec![0f32; n]);
    let mut o = std::mem::MaybeUninit::uninit();
    unsafe {
        let conv =
            |c: &clavel_envelope_f64,
             a: *mut f32,
             b: *mut f32,
             n: usize,
             o: *mut clavel_envelope_f32| { clavel_envelope_to_f32(c, a, b, n, o) };
        assert_eq!(
            conv(&c, a.as_mut_ptr(), b.as_mut_ptr(), n - 1, o.as_mut_ptr()),
            BAD
        );
        assert_eq!(
            conv(&c, ptr::null_mut(), b.as_mut_ptr(), n, o.as_mut_ptr()),
            BAD
        );
        assert_eq!(
            conv(&c, a.as_mut_ptr(), b.as_mut_ptr(), n, ptr::null_mut()),
            BAD
        );
        assert_eq!(
            conv(
                &clavel_envelope_f64 { dz: -1.0, ..c },
                a.as_mut_ptr(),
                b.as_mut_ptr(),
                n,
                o.as_mut_ptr()
            ),
            BAD
        );
        assert_eq!(
            conv(
                &clavel_envelope_f64 { z0: 1e300, ..c },
                a.as_mut_ptr(),
                b.as_mut_ptr(),
                n,
                o.as_mut_ptr()
            ),
            BAD
        );
        assert_eq!(
            conv(
                &clavel_envelope_f64 { dz: 1e-300, ..c },
                a.as_mut_ptr(),
                b.as_mut_ptr(),
                n,
                o.as_mut_ptr()
            ),
            BAD
        );
    }
    assert!(a.iter().all(|&v| v == 0.0));
}
