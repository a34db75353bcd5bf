//! How close the numeric properties come to their bounds: runs each over pseudo-random inputs
//! (a fixed seed, so the figures repeat) and prints the largest error over bound seen. A
//! property whose error exceeds its bound panics, as in the fuzz targets.
//!
//! `cargo run --release --example calibrate -- [N]` (N inputs per property, default 200000).
use clavel_core::Assembly;
use clavel_fuzz::{
    angles, branch, f32_pair, fk_then_ik, ik_then_fk, jacobian_vs_differences, pick_robot,
    position, some_position, Input,
};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let mut seed = 42u64;
    let mut buf = [0u8; 64];
    let (mut a, mut b, mut c) = (0.0f64, 0.0f64, [0.0f64; 3]);
    let (mut na, mut nb, mut nc) = (0usize, 0usize, 0usize);
    for _ in 0..n {
        for x in buf.iter_mut() {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *x = (seed >> 33) as u8;
        }
        let mut inp = Input::new(&buf);
        let g = pick_robot(&mut inp);
        let p = some_position(&mut inp, g);
        let br = branch(&mut inp);
        let r = ik_then_fk(g, p, br);
        na += (r > 0.0) as usize;
        a = a.max(r);
        let r = jacobian_vs_differences(g, p, br);
        nc += (r[0] > 0.0) as usize;
        for k in 0..3 {
            c[k] = c[k].max(r[k]);
        }
        let th = angles(&mut inp);
        let asm = if inp.byte() & 1 == 0 {
            Assembly::Below
        } else {
            Assembly::Above
        };
        let r = fk_then_ik(g, th, asm);
        nb += (r > 0.0) as usize;
        b = b.max(r);
    }
    // The f32 ABI against f64.
    let (mut f, mut nf) = ([0.0f64; 3], [0usize; 3]);
    for _ in 0..n {
        for x in buf.iter_mut() {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *x = (seed >> 33) as u8;
        }
        let mut inp = Input::new(&buf);
        let Some((r32, g)) = f32_pair::robots_pair(&mut inp) else {
            continue;
        };
        let p = position(&mut inp, &g).map(|x| x as f32);
        let br = branch(&mut inp);
        let t = angles(&mut inp).map(|x| x as f32);
        let asm = (inp.byte() & 1) as i32;
        let r = [
            f32_pair::ik(&r32, &g, p, br),
            f32_pair::fk(&r32, &g, t, asm),
            f32_pair::jacobians(&r32, &g, p, br),
        ];
        for k in 0..3 {
            nf[k] += (r[k] > 0.0) as usize;
            f[k] = f[k].max(r[k]);
        }
    }
    println!("inputs per property: {n}");
    println!("ik_then_fk: {na} checked, largest error / bound {a:.3e}");
    println!("fk_then_ik: {nb} checked, largest error / bound {b:.3e}");
    println!(
        "jacobian_vs_differences: {nc} checked, largest error / bound: J {:.3e}, J_v {:.3e}, \
         J_v J = I {:.3e}",
        c[0], c[1], c[2]
    );
    println!(
        "f32 vs f64: ik {} checked, {:.3e}; fk {} checked, {:.3e}; jacobians {} checked, {:.3e}",
        nf[0], f[0], nf[1], f[1], nf[2], f[2]
    );
}
