//! Design screening: many candidate robots (the paper's geometry, R r a b per design, shared
//! leg angles and joint limits) over many required points in one call, the GIL released, the
//! designs spread over the thread pool. Each design's points are reduced by the core
//! (`clavel_core::design::screen`) on the instruction set `kernels` chose.

use clavel_core as core;
use core::design::{Screen, ScreenSettings};
use core::math::Vec3;
use core::{Geometry, Limits};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::arrays::{branch_of, slice, Floats};
use crate::kernels::{self, Simd};
use crate::pool::pool;

/// Joint limits as the Python side passes them: per leg (lo, hi), elbow cone, elbow axis,
/// platform cone, platform axis (those of `Geometry.with_limits`).
type LimitsTuple = ([[f64; 2]; 3], [f64; 3], [Vec3; 3], [f64; 3], [Vec3; 3]);

/// The points as the lean kernel reads them: x, y, z apart.
struct Soa {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

/// Which kernel screens a design.
#[derive(Clone, Copy)]
enum Kernel {
    /// The full analysis per point (`design::screen`), the reference.
    Full,
    /// The lean kernel in double precision (`design::screen_lean`).
    Lean,
    /// The lean kernel in single precision, doubtful points in double
    /// (`design::screen_lean_single`).
    Single,
}

/// The kernel of one design; `FMA`: the caller is compiled for fused multiply-adds (the single
/// kernel fuses then).
#[inline(always)]
fn kernel<const FMA: bool>(
    g: &Geometry,
    s: &ScreenSettings,
    p: &[f64],
    soa: &Soa,
    k: Kernel,
) -> Screen {
    match k {
        Kernel::Full => core::design::screen(g, s, p),
        Kernel::Lean => core::design::screen_lean(g, s, &soa.x, &soa.y, &soa.z),
        Kernel::Single => core::design::screen_lean_single::<FMA>(g, s, &soa.x, &soa.y, &soa.z),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn screen_avx2(g: &Geometry, s: &ScreenSettings, p: &[f64], soa: &Soa, k: Kernel) -> Screen {
    kernel::<true>(g, s, p, soa, k)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,fma")]
fn screen_avx512(g: &Geometry, s: &ScreenSettings, p: &[f64], soa: &Soa, k: Kernel) -> Screen {
    kernel::<true>(g, s, p, soa, k)
}

fn screen(g: &Geometry, s: &ScreenSettings, p: &[f64], soa: &Soa, k: Kernel) -> Screen {
    match kernels::current() {
        // SAFETY: `current` is a path the processor supports (checked by `Simd::best`, and
        // `set_simd` refuses the others); AVX2 and AVX-512 processors have FMA (`Simd::best`
        // checks it with AVX2).
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { screen_avx512(g, s, p, soa, k) },
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2 => unsafe { screen_avx2(g, s, p, soa, k) },
        _ => kernel::<false>(g, s, p, soa, k),
    }
}

/// Designs per parallel task.
const DESIGNS_PER_TASK: usize = 16;

/// Screens `designs` (4 D values: base radius R, platform radius r, upper arm a, forearm b per
/// design, m) over `points` (3 N, m). Returns a dict of arrays of D values: `reachable`,
/// `usable`, `clear` (uint64 counts of the N points: reachable within the limits; of those,
/// condition number <= `condition_max`; singularity measure >= `measure_min`), `gci` (mean
/// 1/kappa over the reachable points, NaN if none), `condition_worst`, `measure_min` (over the
/// reachable points; -inf / +inf if none), `geometry_ok` (uint8: 0 where the dimensions are not
/// a Delta robot, whose other values are then 0 / NaN).
///
/// `full` false (the default): the lean kernel `design::screen_lean` (closed-form IK through
/// cos/sin theta1, kappa from the eigenvalues of J J^T in closed form); true: the full analysis
/// per point (`design::screen` over `batch::analyse`), the reference the lean kernel is tested
/// against. `single` (with `full` false): the lean kernel in single precision
/// (`design::screen_lean_single`: the points rounding could decide redone in double; fused
/// multiply-adds on AVX2 and AVX-512, so its last bits depend on the instruction set).
#[pyfunction]
#[pyo3(signature = (designs, points, leg_angles, limits, branch, tol, condition_max, measure_min, full=false, single=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn design_screen<'py>(
    py: Python<'py>,
    designs: Floats<'py>,
    points: Floats<'py>,
    leg_angles: [f64; 3],
    limits: Option<LimitsTuple>,
    branch: u8,
    tol: f64,
    condition_max: f64,
    measure_min: f64,
    full: bool,
    single: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let which = match (full, single) {
        (true, false) => Kernel::Full,
        (false, false) => Kernel::Lean,
        (false, true) => Kernel::Single,
        (true, true) => {
            return Err(PyValueError::new_err(
                "full and single exclude each other: the full analysis is in double precision",
            ))
        }
    };
    let (d, p) = (slice(&designs)?, slice(&points)?);
    if d.len() % 4 != 0 || p.len() % 3 != 0 {
        return Err(PyValueError::new_err(
            "designs must hold 4 values per design and points 3 per point",
        ));
    }
    let settings = ScreenSettings {
        branch: branch_of(branch)?,
        tol,
        condition_max,
        measure_min,
    };
    let limits = limits.map(
        |(actuator, elbow_cone, elbow_axis, platform_cone, platform_axis)| Limits {
            actuator,
            elbow_cone,
            elbow_axis,
            platform_cone,
            platform_axis,
        },
    );
    let n = d.len() / 4;
    let soa = Soa {
        x: p.chunks_exact(3).map(|q| q[0]).collect(),
        y: p.chunks_exact(3).map(|q| q[1]).collect(),
        z: p.chunks_exact(3).map(|q| q[2]).collect(),
    };
    let soa = &soa;
    let pool = pool()?;
    let results: Vec<Option<Screen>> = py.detach(|| {
        pool.install(|| {
            (0..n)
                .into_par_iter()
                .with_min_len(DESIGNS_PER_TASK)
                .map(|k| {
                    let x = &d[4 * k..4 * k + 4];
                    let g = Geometry::new(x[0], x[1], x[2], x[3], leg_angles).ok()?;
                    let g = match limits {
                        Some(l) => g.with_limits(l).ok()?,
                        None => g,
                    };
                    Some(screen(&g, &settings, p, soa, which))
                })
                .collect()
        })
    });
    let column = |f: &dyn Fn(&Screen) -> f64, missing: f64| -> Vec<f64> {
        results
            .iter()
            .map(|r| r.as_ref().map_or(missing, f))
            .collect()
    };
    let count = |f: &dyn Fn(&Screen) -> u64| -> Vec<u64> {
        results.iter().map(|r| r.as_ref().map_or(0, f)).collect()
    };
    let out = PyDict::new(py);
    out.set_item("reachable", PyArray1::from_vec(py, count(&|s| s.reachable)))?;
    out.set_item("usable", PyArray1::from_vec(py, count(&|s| s.usable)))?;
    out.set_item("clear", PyArray1::from_vec(py, count(&|s| s.clear)))?;
    out.set_item(
        "gci",
        PyArray1::from_vec(py, column(&|s| s.conditioning_index(), f64::NAN)),
    )?;
    out.set_item(
        "condition_worst",
        PyArray1::from_vec(py, column(&|s| s.condition_worst, f64::NAN)),
    )?;
    out.set_item(
        "measure_min",
        PyArray1::from_vec(py, column(&|s| s.measure_min, f64::NAN)),
    )?;
    let ok: Vec<u8> = results.iter().map(|r| u8::from(r.is_some())).collect();
    out.set_item("geometry_ok", PyArray1::from_vec(py, ok))?;
    Ok(out)
}
