//! What the batch kernels and their building blocks cost on this machine, in Rust alone (no
//! Python): nanoseconds per value of the elementary functions and per pose of each kernel, on
//! one thread, with AVX2 when the processor has it.
//!
//!     cargo run --release -p clavel-core --features std --example kernel_costs
//!
//! The elementary costs bound what the kernels can reach: exact inverse kinematics needs at least
//! two square roots and one division per leg, and every angle an arc tangent (see bench/README.md).

use clavel_core::batch::{self, Analysis};
use clavel_core::math::{atan2, sin_cos_reduced};
use clavel_core::{Assembly, Branch, Geometry};
use std::hint::black_box;
use std::time::Instant;

/// The best of 7 runs of `f`, in ns per item.
fn best(items: usize, mut f: impl FnMut()) -> f64 {
    f();
    (0..7)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_nanos() as f64 / items as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// Defines a loop `$name(y, x, out)` twice: as it is, and compiled with AVX2 (`$avx`), so that
/// the crate's inlined functions are widened as the Python extension widens them.
macro_rules! both {
    ($name:ident, $avx:ident, |$y:ident, $x:ident, $o:ident| $body:block) => {
        fn $name($y: &[f64], $x: &[f64], $o: &mut [f64]) $body
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx($y: &[f64], $x: &[f64], $o: &mut [f64]) $body
        #[cfg(not(target_arch = "x86_64"))]
        fn $avx($y: &[f64], $x: &[f64], $o: &mut [f64]) $body
    };
}

both!(sqrt_loop, sqrt_avx2, |_y, x, o| {
    for (o, x) in o.iter_mut().zip(x) {
        *o = x.abs().sqrt();
    }
});
both!(div_loop, div_avx2, |y, x, o| {
    for ((o, x), y) in o.iter_mut().zip(x).zip(y) {
        *o = y / x;
    }
});
both!(atan2_loop, atan2_avx2, |y, x, o| {
    for ((o, x), y) in o.iter_mut().zip(x).zip(y) {
        *o = atan2(*y, *x);
    }
});
both!(sin_cos_loop, sin_cos_avx2, |y, _x, o| {
    for (o, y) in o.iter_mut().zip(y) {
        let (s, c) = sin_cos_reduced(*y);
        *o = s + c;
    }
});

/// A kernel as it is, or compiled with AVX2 when `avx2` (checked by the caller).
macro_rules! kernel {
    ($name:ident, $avx:ident, ($($arg:ident: $ty:ty),*)) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx($($arg: $ty),*) {
            batch::$name($($arg),*)
        }

        fn $name(avx2: bool, $($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: `avx2` is true only when the processor supports AVX2 (main).
                return unsafe { $avx($($arg),*) };
            }
            let _ = avx2;
            batch::$name($($arg),*)
        }
    };
}

kernel!(ik_theta1, ik_theta1_avx2, (g: &Geometry, branch: Branch, p: &[f64], theta1: &mut [f64], status: &mut [u8]));
kernel!(ik_chain, ik_chain_avx2, (g: &Geometry, branch: Branch, p: &[f64], theta: [&mut [f64]; 3], status: &mut [u8]));
kernel!(fk_position, fk_position_avx2, (g: &Geometry, assembly: Assembly, theta1: &[f64], p: &mut [f64], status: &mut [u8]));
kernel!(analyse, analyse_avx2, (g: &Geometry, branch: Branch, tol: f64, p: &[f64], out: Analysis<'_>));

type Loop = fn(&[f64], &[f64], &mut [f64]);

/// ns per value of each elementary loop, over `out.len()` values, 200 times.
fn elementary(avx2: bool, y: &[f64], x: &[f64], out: &mut [f64]) -> Vec<(&'static str, f64)> {
    let loops: [(&str, Loop, Loop); 4] = [
        ("sqrt", sqrt_loop, |y, x, o| avx2_only(sqrt_avx2, y, x, o)),
        ("division", div_loop, |y, x, o| avx2_only(div_avx2, y, x, o)),
        ("atan2", atan2_loop, |y, x, o| {
            avx2_only(atan2_avx2, y, x, o)
        }),
        ("sin and cos", sin_cos_loop, |y, x, o| {
            avx2_only(sin_cos_avx2, y, x, o)
        }),
    ];
    let reps = 200;
    loops
        .into_iter()
        .map(|(name, plain, wide)| {
            let f = if avx2 { wide } else { plain };
            let t = best(out.len() * reps, || {
                for _ in 0..reps {
                    f(y, x, &mut *out);
                    black_box(&mut *out);
                }
            });
            (name, t)
        })
        .collect()
}

/// Calls an AVX2 loop; only reached when the processor has AVX2 (main checks).
fn avx2_only(f: unsafe fn(&[f64], &[f64], &mut [f64]), y: &[f64], x: &[f64], o: &mut [f64]) {
    // SAFETY: `elementary` picks these loops only when the processor supports AVX2.
    unsafe { f(y, x, o) }
}

/// ns per pose of the four kernels over `p` (3N positions), whose theta1 feeds FK.
fn kernels(avx2: bool, g: &Geometry, p: &[f64]) -> [(&'static str, f64); 4] {
    let n = p.len() / 3;
    let (mut t1, mut t2, mut t3, mut q) = (
        vec![0.0; 3 * n],
        vec![0.0; 3 * n],
        vec![0.0; 3 * n],
        vec![0.0; 3 * n],
    );
    let (mut dp, mut dt, mut c, mut lm) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut kind, mut st) = (vec![0u8; n], vec![0u8; n]);
    let ik = best(n, || ik_theta1(avx2, g, Branch::OUT, p, &mut t1, &mut st));
    let theta1 = t1.clone();
    let chain = best(n, || {
        ik_chain(
            avx2,
            g,
            Branch::OUT,
            p,
            [&mut t1, &mut t2, &mut t3],
            &mut st,
        )
    });
    let fk = best(n, || {
        fk_position(avx2, g, Assembly::Below, &theta1, &mut q, &mut st)
    });
    let analysis = best(n, || {
        analyse(
            avx2,
            g,
            Branch::OUT,
            1e-6,
            p,
            Analysis {
                theta: [&mut t1, &mut t2, &mut t3],
                det_direct: &mut dp,
                det_inverse: &mut dt,
                condition: &mut c,
                leg_measure_min: &mut lm,
                kind: &mut kind,
                status: &mut st,
            },
        )
    });
    [
        ("(a) IK theta1", ik),
        ("(b) IK chain", chain),
        ("(c) FK", fk),
        ("(d) analysis", analysis),
    ]
}

fn main() {
    // A fixed pseudo-random sample: positions in the default robot's central workspace.
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let g = Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8).expect("the default robot");
    let n = 1_000_000;
    let p: Vec<f64> = (0..n)
        .flat_map(|_| {
            [
                0.4 * (uniform() - 0.5),
                0.4 * (uniform() - 0.5),
                -0.6 - 0.3 * uniform(),
            ]
        })
        .collect();
    let x: Vec<f64> = (0..4096).map(|_| 4.0 * uniform() - 2.0).collect();
    let y: Vec<f64> = (0..4096).map(|_| 4.0 * uniform() - 2.0).collect();
    let mut out = vec![0.0; 4096];

    #[cfg(target_arch = "x86_64")]
    let avx2 = std::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let avx2 = false;
    let costs = elementary(avx2, &y, &x, &mut out);
    let kernel_costs = kernels(avx2, &g, &p);
    println!(
        "clavel-core on one thread, {}",
        if avx2 {
            "AVX2"
        } else {
            "baseline instruction set"
        }
    );
    println!("\nelementary functions (ns per value, vectorised loops over 4096 values)");
    for (name, t) in costs {
        println!("  {name:<14}{t:>7.2}");
    }
    println!("\nbatch kernels (ns per pose, {n} poses, outputs preallocated)");
    for (name, t) in kernel_costs {
        println!("  {name:<14}{t:>7.1}");
    }
}
