//! The certified envelope: building its table and certificate (columns in parallel, the GIL
//! released, progress per wave of slabs), and the queries contains, clip and radius.

use clavel_core as core;
use core::certify::Bounds;
use core::envelope::{column, Layout, Leaf, Search, Sink, Table, PIECES};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::arrays::{branch_of, records, same_records, slice, triple, Floats};
use crate::geometry::Geometry;
use crate::pool::pool;

struct Leaves(Vec<Leaf>);

/// One slab's result: its index, each sector's pieces, its leaves.
type SlabResult = (usize, Vec<[[f64; 2]; PIECES]>, Vec<Leaf>);

impl Sink for Leaves {
    fn leaf(&mut self, leaf: Leaf) {
        self.0.push(leaf);
    }
}

/// The most cells (slabs x sectors) an envelope table may have: 2^20, a table of 1024 x 1024
/// (its radii take 32 MiB; the default is 48 x 48). A larger layout, or one whose cell count
/// does not fit in 64 bits, is a ValueError before anything is allocated.
pub(crate) const MAX_ENVELOPE_CELLS: usize = 1 << 20;

fn layout_of(z0: f64, dz: f64, slabs: usize, sectors: usize) -> PyResult<Layout> {
    let cells = slabs as u128 * sectors as u128;
    if cells > MAX_ENVELOPE_CELLS as u128 {
        return Err(PyValueError::new_err(format!(
            "envelope layout: {slabs} slabs x {sectors} sectors = {cells} cells: at most \
             {MAX_ENVELOPE_CELLS} cells (MAX_ENVELOPE_CELLS)"
        )));
    }
    let layout = Layout {
        z0,
        dz,
        slabs,
        sectors,
    };
    if !layout.is_valid() {
        return Err(PyValueError::new_err(
            "envelope layout: z0 and dz finite, dz > 0, slabs > 0 and sectors a positive multiple of 4",
        ));
    }
    Ok(layout)
}

/// Certifies every column of the layout. Returns a dict: `rin`, `rout` (slabs * sectors * 2, m,
/// [inf, -inf] for an unused piece) and the leaves as arrays `slab`, `sector` (uint32),
/// `blocks`, `block` (uint16, 3 per leaf), `level` (uint8), `path` (uint64), `leg_measure`,
/// `condition`, `t`, `t_upper` (float64). `progress(done, total)` is called with the GIL
/// after each wave of slabs.
#[pyfunction]
#[pyo3(signature = (g, branch, condition_max, measure_min, z0, dz, slabs, sectors, rho_max, max_level, progress=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn envelope_build<'py>(
    py: Python<'py>,
    g: &Geometry,
    branch: u8,
    condition_max: f64,
    measure_min: f64,
    z0: f64,
    dz: f64,
    slabs: usize,
    sectors: usize,
    rho_max: f64,
    max_level: u8,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let g = g.inner;
    let layout = layout_of(z0, dz, slabs, sectors)?;
    let search = Search {
        branch: branch_of(branch)?,
        bounds: Bounds {
            condition_max,
            measure_min,
        },
        rho_max,
        max_level: max_level.min(12),
    };
    let pool = pool()?;
    let wave = pool.current_num_threads().max(1);
    let mut rin = vec![f64::INFINITY; slabs * sectors * PIECES];
    let mut rout = vec![f64::NEG_INFINITY; slabs * sectors * PIECES];
    let mut leaves: Vec<Leaf> = Vec::new();
    let mut done = 0;
    while done < slabs {
        let m = wave.min(slabs - done);
        let parts: Vec<SlabResult> = py.detach(|| {
            pool.install(|| {
                (done..done + m)
                    .into_par_iter()
                    .map(|k| {
                        let mut sink = Leaves(Vec::new());
                        let pieces = (0..sectors)
                            .map(|j| column(&g, &layout, &search, k, j, &mut sink))
                            .collect();
                        (k, pieces, sink.0)
                    })
                    .collect()
            })
        });
        for (k, pieces, mut ls) in parts {
            for (j, p) in pieces.iter().enumerate() {
                for (q, piece) in p.iter().enumerate() {
                    rin[(k * sectors + j) * PIECES + q] = piece[0];
                    rout[(k * sectors + j) * PIECES + q] = piece[1];
                }
            }
            leaves.append(&mut ls);
        }
        done += m;
        if let Some(cb) = progress.as_ref() {
            cb.call1((done, slabs))?;
        }
        py.check_signals()?;
    }
    let d = PyDict::new(py);
    d.set_item("rin", PyArray1::from_vec(py, rin))?;
    d.set_item("rout", PyArray1::from_vec(py, rout))?;
    let col = |f: &dyn Fn(&Leaf) -> f64| leaves.iter().map(f).collect::<Vec<f64>>();
    d.set_item(
        "slab",
        PyArray1::from_vec(py, leaves.iter().map(|l| l.slab).collect()),
    )?;
    d.set_item(
        "sector",
        PyArray1::from_vec(py, leaves.iter().map(|l| l.sector).collect()),
    )?;
    d.set_item(
        "blocks",
        PyArray1::from_vec(py, leaves.iter().flat_map(|l| l.blocks).collect()),
    )?;
    d.set_item(
        "block",
        PyArray1::from_vec(py, leaves.iter().flat_map(|l| l.block).collect()),
    )?;
    d.set_item(
        "level",
        PyArray1::from_vec(py, leaves.iter().map(|l| l.level).collect()),
    )?;
    d.set_item(
        "path",
        PyArray1::from_vec(py, leaves.iter().map(|l| l.path).collect()),
    )?;
    d.set_item(
        "leg_measure",
        PyArray1::from_vec(py, col(&|l| l.bounds.leg_measure)),
    )?;
    d.set_item(
        "condition",
        PyArray1::from_vec(py, col(&|l| l.bounds.condition)),
    )?;
    d.set_item("t", PyArray1::from_vec(py, col(&|l| l.bounds.t)))?;
    d.set_item(
        "t_upper",
        PyArray1::from_vec(py, col(&|l| l.bounds.t_upper)),
    )?;
    Ok(d)
}

/// The table the query functions read: the layout checked and the radii matched to it.
fn table<'a>(
    (z0, dz, slabs, sectors): (f64, f64, usize, usize),
    rin: &'a Floats<'_>,
    rout: &'a Floats<'_>,
) -> PyResult<Table<'a>> {
    let t = Table {
        layout: layout_of(z0, dz, slabs, sectors)?,
        rin: slice(rin)?,
        rout: slice(rout)?,
    };
    if !t.is_valid() {
        return Err(PyValueError::new_err(
            "envelope table: rin and rout must hold slabs * sectors * 2 radii",
        ));
    }
    Ok(t)
}

/// Whether each point of `p` (3N, m) is in the envelope: N bytes, 1 or 0.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn envelope_contains<'py>(
    py: Python<'py>,
    z0: f64,
    dz: f64,
    slabs: usize,
    sectors: usize,
    rin: Floats<'py>,
    rout: Floats<'py>,
    p: Floats<'py>,
) -> PyResult<Bound<'py, PyArray1<u8>>> {
    let t = table((z0, dz, slabs, sectors), &rin, &rout)?;
    let p = slice(&p)?;
    let n = records("p", p, 3)?;
    let out: Vec<u8> = py.detach(|| (0..n).map(|i| t.contains(triple(p, i)) as u8).collect());
    Ok(PyArray1::from_vec(py, out))
}

/// The last certified point of each move p0[i] -> p1[i] (3N each, m): 3N floats (NaN where
/// p0[i] is not in the envelope).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn envelope_clip<'py>(
    py: Python<'py>,
    z0: f64,
    dz: f64,
    slabs: usize,
    sectors: usize,
    rin: Floats<'py>,
    rout: Floats<'py>,
    p0: Floats<'py>,
    p1: Floats<'py>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let t = table((z0, dz, slabs, sectors), &rin, &rout)?;
    let (p0, p1) = (slice(&p0)?, slice(&p1)?);
    let n = records("p0", p0, 3)?;
    same_records("p1", p1, 3, n, "p0")?;
    let out: Vec<f64> = py.detach(|| {
        (0..n)
            .flat_map(|i| {
                t.clip(triple(p0, i), triple(p1, i))
                    .unwrap_or([f64::NAN; 3])
            })
            .collect()
    });
    Ok(PyArray1::from_vec(py, out))
}

/// The largest disc radius (m) about the axis in the envelope at each height of `z` (N; NaN
/// outside the slabs).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn envelope_radius<'py>(
    py: Python<'py>,
    z0: f64,
    dz: f64,
    slabs: usize,
    sectors: usize,
    rin: Floats<'py>,
    rout: Floats<'py>,
    z: Floats<'py>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let t = table((z0, dz, slabs, sectors), &rin, &rout)?;
    let out: Vec<f64> = slice(&z)?
        .iter()
        .map(|z| t.radius(*z).unwrap_or(f64::NAN))
        .collect();
    Ok(PyArray1::from_vec(py, out))
}
