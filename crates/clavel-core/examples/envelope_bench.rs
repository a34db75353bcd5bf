//! Timing of the certified envelope (bench/envelope.py runs it): the certificate of one robot on
//! one core, then `Table::contains` and `Table::clip` per call on random points and moves, next to
//! the scalar inverse kinematics (`ik::theta1`) of the same points as a baseline measured in the
//! same run.
//!
//! cargo run --release -p clavel-core --example envelope_bench -- R r a b slabs sectors kappa
//!     z0 z1 rho_max max_level
//! Prints one JSON object.

use clavel_core::certify::{Bounds, DEFAULT_MEASURE_MIN};
use clavel_core::envelope::{column, Discard, Layout, Search, Table, PIECES};
use clavel_core::{ik, Branch, Geometry};
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|v| v.parse().expect("numbers"))
        .collect();
    assert!(
        a.len() >= 11,
        "R r a b slabs sectors kappa z0 z1 rho_max max_level"
    );
    let g = Geometry::with_default_legs(a[0], a[1], a[2], a[3]).expect("a robot");
    let (slabs, sectors) = (a[4] as usize, a[5] as usize);
    let layout = Layout {
        z0: a[7],
        dz: (a[8] - a[7]) / slabs as f64,
        slabs,
        sectors,
    };
    let search = Search {
        branch: Branch::OUT,
        bounds: Bounds {
            condition_max: a[6],
            measure_min: DEFAULT_MEASURE_MIN,
        },
        rho_max: a[9],
        max_level: a[10] as u8,
    };
    let t0 = Instant::now();
    let mut sink = Discard(0);
    let n = slabs * sectors * PIECES;
    let (mut rin, mut rout) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
    for k in 0..slabs {
        for j in 0..sectors {
            let p = column(&g, &layout, &search, k, j, &mut sink);
            for (q, piece) in p.iter().enumerate() {
                rin[(k * sectors + j) * PIECES + q] = piece[0];
                rout[(k * sectors + j) * PIECES + q] = piece[1];
            }
        }
    }
    let certify_s = t0.elapsed().as_secs_f64();
    let table = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    // Random points in the layout's bounding cylinder, and moves between them.
    let mut seed = 0x9E3779B97F4A7C15u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let m = 1_000_000;
    let pts: Vec<[f64; 3]> = (0..m)
        .map(|_| {
            let r = 0.8 * a[9] * rnd().sqrt();
            let phi = 2.0 * std::f64::consts::PI * rnd();
            [r * phi.cos(), r * phi.sin(), a[7] + (a[8] - a[7]) * rnd()]
        })
        .collect();
    let inside: Vec<[f64; 3]> = pts.iter().copied().filter(|p| table.contains(*p)).collect();
    let time = |f: &dyn Fn() -> usize| {
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let t = Instant::now();
            black_box(f());
            best = best.min(t.elapsed().as_secs_f64());
        }
        best
    };
    let contains_s = time(&|| {
        pts.iter()
            .filter(|p| table.contains(black_box(**p)))
            .count()
    });
    let ik_s = time(&|| {
        pts.iter()
            .filter(|p| ik::theta1(&g, black_box(**p), Branch::OUT).is_ok())
            .count()
    });
    let k = inside.len().min(200_000);
    let clip_s = time(&|| {
        (0..k)
            .filter(|i| {
                let p1 = pts[(i * 7919 + 13) % m];
                table.clip(black_box(inside[*i]), black_box(p1)).is_some()
            })
            .count()
    });
    println!(
        "{{\"certify_s\": {certify_s:.3}, \"leaves\": {}, \"contains_ns\": {:.2}, \"ik_theta1_ns\": {:.2}, \"clip_ns\": {:.1}, \"clip_moves\": {k}, \"inside_fraction\": {:.4}}}",
        sink.0,
        contains_s / m as f64 * 1e9,
        ik_s / m as f64 * 1e9,
        clip_s / k.max(1) as f64 * 1e9,
        inside.len() as f64 / m as f64
    );
}
