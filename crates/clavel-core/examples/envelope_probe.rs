use clavel_core::certify::Bounds;
use clavel_core::envelope::{column, Discard, Layout, Search, Table, PIECES};
use clavel_core::{Branch, Geometry};
use std::time::Instant;

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (rr, r, a, b) = (args[0], args[1], args[2], args[3]);
    let (slabs, sectors, kappa) = (args[4] as usize, args[5] as usize, args[6]);
    let (z0, z1) = (args[7], args[8]);
    let g = Geometry::with_default_legs(rr, r, a, b).unwrap();
    let layout = Layout {
        z0,
        dz: (z1 - z0) / slabs as f64,
        slabs,
        sectors,
    };
    let search = Search {
        branch: Branch::OUT,
        bounds: Bounds {
            condition_max: kappa,
            measure_min: 0.05,
        },
        rho_max: args[10],
        max_level: args[9] as u8,
    };
    let t = Instant::now();
    let mut sink = Discard(0);
    let n = slabs * sectors * PIECES;
    let (mut rin, mut rout) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
    let mut vol = 0.0;
    for k in 0..slabs {
        for j in 0..sectors {
            let p = column(&g, &layout, &search, k, j, &mut sink);
            for q in 0..PIECES {
                rin[(k * sectors + j) * PIECES + q] = p[q][0];
                rout[(k * sectors + j) * PIECES + q] = p[q][1];
                if p[q][1] > p[q][0] {
                    vol += (p[q][1] * p[q][1] - p[q][0] * p[q][0])
                        * 0.5
                        * (2.0 * std::f64::consts::PI / sectors as f64)
                        * layout.dz;
                }
            }
        }
    }
    println!(
        "time {:.2}s leaves {} volume(approx) {:.6}",
        t.elapsed().as_secs_f64(),
        sink.0,
        vol
    );
    let table = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    for k in (0..slabs).step_by((slabs / 12).max(1)) {
        let z = layout.z0 + (k as f64 + 0.5) * layout.dz;
        let rs: Vec<String> = (0..sectors)
            .step_by(sectors / 4)
            .map(|j| {
                let i = (k * sectors + j) * 2;
                format!(
                    "{:.3}-{:.3},{:.3}-{:.3}",
                    rin[i],
                    rout[i],
                    rin[i + 1],
                    rout[i + 1]
                )
            })
            .collect();
        println!(
            "z {:.3} radius {:.3} {}",
            z,
            table.radius(z).unwrap(),
            rs.join(" ")
        );
    }
}
