//! What the batch kernels and their building blocks cost on this machine, in Rust alone (no
//! Python): nanoseconds per value of the elementary operations and per pose of each kernel, on
//! one thread, on every instruction set the processor runs (baseline, AVX2, AVX-512), each
//! compiled as the Python extension compiles its kernels.
//!
//!     cargo run --release -p clavel-core --features std --example kernel_costs [-- --json]
//!
//! The floor of a kernel is the cost of its unavoidable operations on the same instruction set:
//! its square roots, divisions and elementary-function polynomials per pose ([`COUNTS`], read
//! from the kernel's code; bench/README.md explains each count), each at the cost measured here
//! in a vectorised loop of that operation alone. With `--json` the output is one JSON object
//! (bench/run.py reads it); otherwise a table.

use clavel_core::batch::{self, Analysis};
use clavel_core::design::{self, ScreenSettings};
use clavel_core::linalg::cos_two_thirds_acos;
use clavel_core::math::{atan2, sin_cos_reduced};
use clavel_core::{Assembly, Branch, Geometry};
use std::hint::black_box;
use std::time::Instant;

/// An instruction set the loops are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Path {
    Baseline,
    Avx2,
    Avx512,
}

impl Path {
    fn name(self) -> &'static str {
        match self {
            Path::Baseline => "baseline",
            Path::Avx2 => "avx2",
            Path::Avx512 => "avx512",
        }
    }

    /// The paths this processor runs, narrowest first.
    fn supported() -> Vec<Path> {
        let mut paths = vec![Path::Baseline];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                paths.push(Path::Avx2);
            }
            if std::is_x86_feature_detected!("avx512f")
                && std::is_x86_feature_detected!("avx512dq")
                && std::is_x86_feature_detected!("avx512vl")
            {
                paths.push(Path::Avx512);
            }
        }
        paths
    }
}

/// Defines `$name(path, args)`: `$body` compiled for the baseline, with AVX2 and with AVX-512
/// (the features the Python extension enables), run on `path`.
macro_rules! on_paths {
    ($name:ident, ($($arg:ident: $ty:ty),*) $body:block) => {
        fn $name(path: Path, $($arg: $ty),*) {
            #[inline(always)]
            fn plain($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            fn avx2($($arg: $ty),*) {
                plain($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
            fn avx512($($arg: $ty),*) {
                plain($($arg),*)
            }
            match path {
                // SAFETY: `path` is one of `Path::supported()` (main).
                #[cfg(target_arch = "x86_64")]
                Path::Avx2 => unsafe { avx2($($arg),*) },
                // SAFETY: as above.
                #[cfg(target_arch = "x86_64")]
                Path::Avx512 => unsafe { avx512($($arg),*) },
                _ => plain($($arg),*),
            }
        }
    };
}

on_paths!(sqrt_loop, (_y: &[f64], x: &[f64], o: &mut [f64]) {
    for (o, x) in o.iter_mut().zip(x) {
        *o = x.abs().sqrt();
    }
});
on_paths!(div_loop, (y: &[f64], x: &[f64], o: &mut [f64]) {
    for ((o, x), y) in o.iter_mut().zip(x).zip(y) {
        *o = y / x;
    }
});
on_paths!(atan2_loop, (y: &[f64], x: &[f64], o: &mut [f64]) {
    for ((o, x), y) in o.iter_mut().zip(x).zip(y) {
        *o = atan2(*y, *x);
    }
});
on_paths!(sin_cos_loop, (y: &[f64], _x: &[f64], o: &mut [f64]) {
    for (o, y) in o.iter_mut().zip(y) {
        let (s, c) = sin_cos_reduced(*y);
        *o = s + c;
    }
});
on_paths!(eigen_poly_loop, (y: &[f64], _x: &[f64], o: &mut [f64]) {
    for (o, y) in o.iter_mut().zip(y) {
        *o = cos_two_thirds_acos(y.abs() * 0.25);
    }
});

on_paths!(ik_theta1, (g: &Geometry, p: &[f64], theta1: &mut [f64], status: &mut [u8]) {
    batch::ik_theta1(g, Branch::OUT, p, theta1, status)
});
on_paths!(ik_chain, (g: &Geometry, p: &[f64], theta: [&mut [f64]; 3], status: &mut [u8]) {
    batch::ik_chain(g, Branch::OUT, p, theta, status)
});
on_paths!(fk_position, (g: &Geometry, theta1: &[f64], p: &mut [f64], status: &mut [u8]) {
    batch::fk_position(g, Assembly::Below, theta1, p, status)
});
on_paths!(analyse, (g: &Geometry, p: &[f64], out: Analysis<'_>) {
    batch::analyse(g, Branch::OUT, 1e-6, p, out)
});
on_paths!(screen_lean, (g: &Geometry, soa: [&[f64]; 3], out: &mut f64) {
    let s = ScreenSettings {
        branch: Branch::OUT,
        tol: 1e-6,
        condition_max: 5.0,
        measure_min: 0.05,
    };
    // In slices of 1000 points, as a design search screens each design.
    for k in (0..soa[0].len()).step_by(1000) {
        let e = (k + 1000).min(soa[0].len());
        let r = design::screen_lean(g, &s, &soa[0][k..e], &soa[1][k..e], &soa[2][k..e]);
        *out += r.inverse_condition_sum;
    }
});

/// The elementary operations, in the order of [`Counts`].
const ELEMENTARY: [&str; 5] = ["sqrt", "division", "atan2", "sin_cos", "eigen_poly"];

/// Per pose, how many of each elementary operation a kernel cannot do without, read from its
/// code (bench/README.md, "The floor"): square roots, divisions (those outside atan2), atan2
/// (its polynomial and its one division), sine-cosine pairs (polynomials and reduction) and
/// the polynomial cos(2/3 acos u) of the closed-form eigenvalue.
type Counts = [u32; 5];

/// The counts of each kernel: key, label, counts.
const COUNTS: [(&str, &str, Counts); 5] = [
    // Per leg: rho = sqrt(b^2 - y^2), sqrt of the product of the reach margins; one atan2.
    ("ik", "(a) IK theta1", [6, 0, 3, 0, 0]),
    // Per leg: as (a), and |(cx, cz)| with its reciprocal; atan2 of theta1, theta2, theta3.
    ("chain", "(b) IK chain", [9, 3, 9, 0, 0]),
    // Three sine-cosine pairs; the sphere intersection: 1 / (2 |n|^2), |n| and its reciprocal,
    // the height's square root.
    ("fk", "(c) FK", [2, 2, 0, 3, 0]),
    // (b), then the condition number's closed form: per eigenvalue p = sqrt(p^2),
    // u = sqrt((1 + r) / 2), r = det / (2 p^3) and the polynomial; then sqrt(la lb) / denom;
    // and sigma_min(J_p) of the singularity measure: one more eigenvalue (p, u, r and the
    // polynomial), then |w . c_0| / (|r_1|^2 sqrt(lambda)).
    ("analyse", "(d) analysis", [17, 8, 9, 0, 3]),
    // The lean screening kernel (design::screen_lean): per leg S = sqrt(d^2 - K^2) and 1 / d^2;
    // the three 1 / J_theta_ii from one division; two closed-form eigenvalue problems (J_p J_p^T
    // and J J^T), each p = sqrt(p^2), r = det / (2 p^3), u = sqrt((1 + r) / 2), the polynomial,
    // 1 / lambda_max, the quadratic's square root and (det / lambda_max) / lambda_mid; then
    // sigma_min = sqrt(lambda_min) and 1 / kappa = sqrt(lambda_min / lambda_max).
    ("screen", "(e) screen", [11, 10, 0, 0, 2]),
];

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

type Loop = fn(Path, &[f64], &[f64], &mut [f64]);

/// ns per value of each elementary loop on `path`, over `out.len()` values, 200 times.
fn elementary(path: Path, y: &[f64], x: &[f64], out: &mut [f64]) -> [f64; 5] {
    let loops: [Loop; 5] = [
        sqrt_loop,
        div_loop,
        atan2_loop,
        sin_cos_loop,
        eigen_poly_loop,
    ];
    let reps = 200;
    loops.map(|f| {
        best(out.len() * reps, || {
            for _ in 0..reps {
                f(path, y, x, &mut *out);
                black_box(&mut *out);
            }
        })
    })
}

/// ns per pose of the five kernels on `path` over `p` (3N positions), whose theta1 feeds FK.
fn kernels(path: Path, g: &Geometry, p: &[f64]) -> [f64; 5] {
    let n = p.len() / 3;
    let (mut t1, mut t2, mut t3, mut q) = (
        vec![0.0; 3 * n],
        vec![0.0; 3 * n],
        vec![0.0; 3 * n],
        vec![0.0; 3 * n],
    );
    let (mut dp, mut dt, mut c, mut lm, mut mu) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let (mut kind, mut st) = (vec![0u8; n], vec![0u8; n]);
    let ik = best(n, || ik_theta1(path, g, p, &mut t1, &mut st));
    let theta1 = t1.clone();
    let chain = best(n, || {
        ik_chain(path, g, p, [&mut t1, &mut t2, &mut t3], &mut st)
    });
    let fk = best(n, || fk_position(path, g, &theta1, &mut q, &mut st));
    let analysis = best(n, || {
        analyse(
            path,
            g,
            p,
            Analysis {
                theta: [&mut t1, &mut t2, &mut t3],
                det_direct: &mut dp,
                det_inverse: &mut dt,
                condition: &mut c,
                leg_measure_min: &mut lm,
                measure: &mut mu,
                kind: &mut kind,
                status: &mut st,
            },
        )
    });
    let soa: [Vec<f64>; 3] = [0, 1, 2].map(|k| p.iter().skip(k).step_by(3).copied().collect());
    let mut sum = 0.0;
    let screen = best(n, || {
        screen_lean(path, g, [&soa[0], &soa[1], &soa[2]], &mut sum)
    });
    black_box(sum);
    [ik, chain, fk, analysis, screen]
}

/// ns per pose of moving each kernel's data alone: its input copied into each of its outputs
/// (the same arrays and sizes as [`kernels`], outputs preallocated), what the kernel's loads
/// and stores cost when the batch does not fit in the caches.
fn memory(p: &[f64]) -> [f64; 5] {
    let n = p.len() / 3;
    let (mut t1, mut t2, mut t3) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
    let (mut dp, mut dt, mut c, mut lm, mut mu) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let (mut kind, mut st) = (vec![0u8; n], vec![0u8; n]);
    let one = best(n, || {
        t1.copy_from_slice(p);
        st.fill(black_box(0));
    });
    let three = best(n, || {
        for t in [&mut t1, &mut t2, &mut t3] {
            t.copy_from_slice(p);
        }
        st.fill(black_box(0));
    });
    let analysis = best(n, || {
        for t in [&mut t1, &mut t2, &mut t3] {
            t.copy_from_slice(p);
        }
        for (k, o) in [&mut dp, &mut dt, &mut c, &mut lm, &mut mu]
            .into_iter()
            .enumerate()
        {
            o.copy_from_slice(&p[k * n / 4..k * n / 4 + n]);
        }
        kind.fill(black_box(0));
        st.fill(black_box(0));
    });
    black_box((&t1, &t2, &t3, &dp, &dt, &c, &lm, &kind, &st));
    // The screen writes no array: its input read once.
    let read = best(n, || {
        black_box(p.iter().sum::<f64>());
    });
    [one, three, one, analysis, read]
}

/// The floor of each kernel: its counts times the elementary costs.
fn floors(costs: &[f64; 5]) -> [f64; 5] {
    COUNTS.map(|(_, _, n)| n.iter().zip(costs).map(|(k, c)| *k as f64 * c).sum())
}

/// `{"a": 1.0, ...}` of names and numbers.
fn json_object<'a>(pairs: impl Iterator<Item = (&'a str, f64)>) -> String {
    let body: Vec<String> = pairs.map(|(k, v)| format!("\"{k}\": {v:.4}")).collect();
    format!("{{{}}}", body.join(", "))
}

fn main() {
    let json = std::env::args().any(|a| a == "--json");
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

    let paths = Path::supported();
    let results: Vec<(Path, [f64; 5], [f64; 5])> = paths
        .iter()
        .map(|&path| {
            let costs = elementary(path, &y, &x, &mut out);
            (path, costs, kernels(path, &g, &p))
        })
        .collect();
    let widest = *paths.last().expect("the baseline is always there");
    let moved = memory(&p);
    let keys = COUNTS.map(|(k, _, _)| k);

    if json {
        let counts: Vec<String> = COUNTS
            .iter()
            .map(|(key, _, c)| {
                let pairs = ELEMENTARY.iter().zip(c).map(|(e, k)| (*e, *k as f64));
                format!("\"{key}\": {}", json_object(pairs))
            })
            .collect();
        let per_path: Vec<String> = results
            .iter()
            .map(|(path, costs, kernel)| {
                format!(
                    "\"{}\": {{\"elementary_ns\": {}, \"kernel_ns\": {}, \"floor_ns\": {}}}",
                    path.name(),
                    json_object(ELEMENTARY.iter().copied().zip(costs.iter().copied())),
                    json_object(keys.iter().copied().zip(kernel.iter().copied())),
                    json_object(keys.iter().copied().zip(floors(costs))),
                )
            })
            .collect();
        println!(
            "{{\"poses\": {n}, \"widest\": \"{}\", \"counts\": {{{}}}, \"memory_ns\": {}, \
             \"paths\": {{{}}}}}",
            widest.name(),
            counts.join(", "),
            json_object(keys.iter().copied().zip(moved)),
            per_path.join(", ")
        );
        return;
    }

    println!("clavel-core on one thread; instruction sets: {}", {
        let names: Vec<&str> = paths.iter().map(|p| p.name()).collect();
        names.join(", ")
    });
    let head: String = results
        .iter()
        .map(|(p, _, _)| format!("{:>10}", p.name()))
        .collect();
    println!("\nelementary operations (ns per value, vectorised loops over 4096 values)");
    println!("  {:<16}{head}", "");
    for (k, name) in ELEMENTARY.iter().enumerate() {
        let cells: String = results
            .iter()
            .map(|(_, c, _)| format!("{:>10.2}", c[k]))
            .collect();
        println!("  {name:<16}{cells}");
    }
    println!("\nbatch kernels (ns per pose, {n} poses, outputs preallocated), and their floor");
    println!(
        "  {:<16}{head}{:>10}{:>10}{:>10}",
        "", "floor", "/ floor", "memory"
    );
    for (k, (_, label, _)) in COUNTS.iter().enumerate() {
        let cells: String = results
            .iter()
            .map(|(_, _, t)| format!("{:>10.1}", t[k]))
            .collect();
        let (_, costs, times) = results.last().expect("one path at least");
        let floor = floors(costs)[k];
        println!(
            "  {label:<16}{cells}{floor:>10.1}{:>9.2}x{:>10.1}",
            times[k] / floor,
            moved[k]
        );
    }
    println!(
        "\n(floor and ratio on {}; memory: the kernel's input copied into its outputs)",
        widest.name()
    );
}
