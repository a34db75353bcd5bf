//! The per-pose analysis (angles, determinants, condition, kind) and the streamed grid map
//! with its summary.

use clavel_core as core;
use core::batch::Analysis;
use core::map::{Grid, MapSettings, Summary};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::arrays::{branch_of, filled, records, slice, Floats};
use crate::geometry::Geometry;
use crate::kernels;
use crate::pool::{pool, run_tasks, TASK};

/// The full per-pose analysis: a dict of flat arrays theta1, theta2, theta3 (3N), det_direct,
/// det_inverse, condition, leg_measure_min, measure (N), kind, status (N, uint8; kind 255 where
/// failed).
#[pyfunction]
pub(crate) fn analyse<'py>(
    py: Python<'py>,
    g: &Geometry,
    p: Floats<'py>,
    branch: u8,
    tol: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let (g, p, branch) = (g.inner, slice(&p)?, branch_of(branch)?);
    let n = records("p", p, 3)?;
    let names = [
        "theta1",
        "theta2",
        "theta3",
        "det_direct",
        "det_inverse",
        "condition",
        "leg_measure_min",
        "measure",
    ];
    let widths = [3, 3, 3, 1, 1, 1, 1, 1];
    let (cols, bytes) = filled(py, widths.map(|w| w * n), [n, n], |cols, [kind, status]| {
        run_tasks(
            n,
            cols,
            widths,
            [kind, status],
            |first, [a, b, c, d, e, f, h, mu], [k, st]| {
                kernels::analyse(
                    &g,
                    branch,
                    tol,
                    &p[3 * first..3 * first + 3 * st.len()],
                    Analysis {
                        theta: [a, b, c],
                        det_direct: d,
                        det_inverse: e,
                        condition: f,
                        leg_measure_min: h,
                        measure: mu,
                        kind: k,
                        status: st,
                    },
                );
            },
        )
    })?;
    let d = PyDict::new(py);
    for (name, v) in names.iter().zip(cols) {
        d.set_item(*name, v)?;
    }
    let [kind, status] = bytes;
    d.set_item("kind", kind)?;
    d.set_item("status", status)?;
    Ok(d)
}

/// The most nodes [`map_grid`] takes: 10^10, a cube of 2154 nodes a side (the map streams in
/// constant memory, so this bounds its time: about ten minutes on two cores). A larger grid,
/// and one whose node count does not fit in 64 bits (which wrapped before), is a ValueError.
pub(crate) const MAX_GRID_NODES: u64 = 10_000_000_000;

/// The grid's node count, checked against [`MAX_GRID_NODES`] (in 128 bits: no shape wraps), and
/// its origin and step checked finite.
fn checked_grid(origin: [f64; 3], step: [f64; 3], shape: [usize; 3]) -> PyResult<Grid> {
    let nodes = shape.iter().map(|&n| n as u128).product::<u128>();
    if nodes > u128::from(MAX_GRID_NODES) {
        return Err(PyValueError::new_err(format!(
            "a grid of {} x {} x {} = {nodes} nodes: at most {MAX_GRID_NODES} nodes \
             (MAX_GRID_NODES)",
            shape[0], shape[1], shape[2]
        )));
    }
    for (name, v) in [("origin", origin), ("step", step)] {
        if !v.iter().all(|x| x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "grid {name} must be finite, got {v:?}"
            )));
        }
    }
    Ok(Grid {
        origin,
        step,
        shape,
    })
}

/// The streamed map of a grid: origin, step (m) and shape (nodes along x, y, z), x fastest.
/// Evaluates `4 TASK threads` nodes per wave, then calls `progress(done, total)` (with the
/// GIL) and checks for KeyboardInterrupt. Returns the summary as a dict.
#[pyfunction]
#[pyo3(signature = (g, origin, step, shape, branch, tol, condition_max, progress=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn map_grid<'py>(
    py: Python<'py>,
    g: &Geometry,
    origin: [f64; 3],
    step: [f64; 3],
    shape: [usize; 3],
    branch: u8,
    tol: f64,
    condition_max: f64,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (g, branch) = (g.inner, branch_of(branch)?);
    let grid = checked_grid(origin, step, shape)?;
    let settings = MapSettings {
        branch,
        tol,
        condition_max,
    };
    let total = grid.len();
    let pool = pool()?;
    let wave = TASK * 4 * pool.current_num_threads();
    let mut summary = Summary::new();
    let mut done = 0;
    while done < total {
        let m = wave.min(total - done);
        let part = py.detach(|| {
            pool.install(|| {
                (0..m.div_ceil(TASK))
                    .into_par_iter()
                    .map(|k| {
                        let mut s = Summary::new();
                        let first = done + k * TASK;
                        let count = TASK.min(done + m - first);
                        kernels::summarise(&g, &settings, &grid, first, count, &mut s);
                        s
                    })
                    .reduce(Summary::new, |mut a, b| {
                        a.merge(&b);
                        a
                    })
            })
        });
        summary.merge(&part);
        done += m;
        if let Some(cb) = progress.as_ref() {
            cb.call1((done, total))?;
        }
        py.check_signals()?;
    }
    summary_dict(py, &summary)
}

fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("count", s.count)?;
    d.set_item("reachable", s.reachable)?;
    d.set_item("usable", s.usable)?;
    let statuses: Vec<(u8, u64)> = s
        .by_status
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .map(|(k, c)| (k as u8, *c))
        .collect();
    d.set_item("by_status", statuses)?;
    d.set_item("by_kind", s.by_kind.to_vec())?;
    d.set_item("reachable_min", s.reachable_min.to_vec())?;
    d.set_item("reachable_max", s.reachable_max.to_vec())?;
    d.set_item("usable_min", s.usable_min.to_vec())?;
    d.set_item("usable_max", s.usable_max.to_vec())?;
    d.set_item("det_direct_range", s.det_direct_range.to_vec())?;
    d.set_item("det_inverse_range", s.det_inverse_range.to_vec())?;
    d.set_item("condition_range", s.condition_range.to_vec())?;
    d.set_item("leg_measure_range", s.leg_measure_range.to_vec())?;
    d.set_item("measure_range", s.measure_range.to_vec())?;
    d.set_item("near_singular", s.near_singular)?;
    d.set_item("condition_histogram", s.condition_histogram.to_vec())?;
    d.set_item(
        "condition_bins_per_decade",
        clavel_core::map::CONDITION_BINS_PER_DECADE,
    )?;
    Ok(d)
}
