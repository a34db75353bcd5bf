//! Conversions between Python's arguments and the core's types: flat float64 arrays in,
//! branch and assembly codes, per-pose status and miss, and new numpy arrays filled in place.

use clavel_core::{Assembly, Branch, PoseError};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

pub(crate) type Out<'py> = Bound<'py, PyArray1<f64>>;
pub(crate) type Status<'py> = Bound<'py, PyArray1<u8>>;

/// A float64 array argument, readable as one slice: the caller's array itself when it is
/// aligned and contiguous, otherwise a contiguous copy made once, on extraction (numpy's copy,
/// so the values are the same bits). numpy hands over misaligned arrays (a float64 view of a
/// byte buffer at an odd offset) and strided ones; every batch argument comes through here, so
/// each of them is computed.
pub(crate) struct Floats<'py>(PyReadonlyArray1<'py, f64>);

impl<'a, 'py> FromPyObject<'a, 'py> for Floats<'py> {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let given: PyReadonlyArray1<'py, f64> = obj.extract().map_err(|_| not_floats(&obj))?;
        if given.as_slice().is_ok() {
            return Ok(Floats(given));
        }
        let copy = PyArray1::<f64>::zeros(obj.py(), given.len(), false);
        given.copy_to(&copy)?;
        Ok(Floats(copy.readonly()))
    }
}

/// The TypeError for an argument that is not a 1-D float64 array: what it is instead (pyo3 adds
/// the argument's name).
fn not_floats(obj: &Borrowed<'_, '_, PyAny>) -> PyErr {
    let what = match (obj.getattr("ndim"), obj.getattr("dtype")) {
        (Ok(ndim), Ok(dtype)) => format!("a {ndim}-D array of {dtype}"),
        _ => obj
            .get_type()
            .name()
            .map_or_else(|_| "another type".to_owned(), |n| n.to_string()),
    };
    PyTypeError::new_err(format!("expected a 1-D float64 array, got {what}"))
}

/// The number of records of `width` values in the flat array `name`: a ValueError naming it
/// when its length is not a whole number of records.
pub(crate) fn records(name: &str, s: &[f64], width: usize) -> PyResult<usize> {
    if !s.len().is_multiple_of(width) {
        return Err(PyValueError::new_err(format!(
            "{name}: {} values, not a multiple of {width} (N records of {width} values, flat)",
            s.len()
        )));
    }
    Ok(s.len() / width)
}

/// Checks that the flat array `name` holds `n` records of `width` values, as the array it goes
/// with (`of`) does: a ValueError naming both otherwise.
pub(crate) fn same_records(
    name: &str,
    s: &[f64],
    width: usize,
    n: usize,
    of: &str,
) -> PyResult<()> {
    let m = records(name, s, width)?;
    if m != n {
        return Err(PyValueError::new_err(format!(
            "{name}: {m} record{} of {width} values where {of} has {n}: they must match",
            if m == 1 { "" } else { "s" }
        )));
    }
    Ok(())
}

pub(crate) fn slice<'a>(a: &'a Floats<'_>) -> PyResult<&'a [f64]> {
    a.0.as_slice()
        .map_err(|_| PyValueError::new_err("internal: a copied array is not contiguous"))
}

pub(crate) fn triple(s: &[f64], i: usize) -> [f64; 3] {
    [s[3 * i], s[3 * i + 1], s[3 * i + 2]]
}

pub(crate) fn put(out: &mut [f64], i: usize, v: [f64; 3]) {
    out[3 * i..3 * i + 3].copy_from_slice(&v);
}

pub(crate) fn branch_of(index: u8) -> PyResult<Branch> {
    Branch::from_index(index).ok_or_else(|| PyValueError::new_err("branch index must be 0..7"))
}

pub(crate) fn assembly_of(above: bool) -> Assembly {
    if above {
        Assembly::Above
    } else {
        Assembly::Below
    }
}

/// `v` when every component is finite; otherwise the pose fails with
/// [`Reason::NonFiniteInput`](clavel_core::Reason): an input so large that the result
/// overflows (a length of 1e160 squared, a velocity of 1e308 m/s mapped) is no more usable than
/// an infinite one, and a result marked ok never holds NaN or infinity.
pub(crate) fn finite(v: [f64; 3]) -> Result<[f64; 3], PoseError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(PoseError::pose(clavel_core::Reason::NonFiniteInput))
    }
}

/// Per-pose status and miss, filled by [`record`].
pub(crate) struct Flags {
    pub(crate) status: Vec<u8>,
    pub(crate) miss: Vec<f64>,
}

impl Flags {
    pub(crate) fn new(n: usize) -> Flags {
        Flags {
            status: vec![0; n],
            miss: vec![0.0; n],
        }
    }
    pub(crate) fn record(&mut self, i: usize, e: &PoseError) {
        self.status[i] = e.code();
        self.miss[i] = e.by.max(0.0);
    }
}

/// New zeroed numpy arrays of `lens` floats and `byte_lens` bytes, filled by `work` on their
/// contents with the GIL released (an error of `work`, such as a thread pool that cannot be
/// built, is returned). numpy's allocator gives large arrays huge pages where the
/// system allows them, so a kernel's first writes fault once per 2 MiB rather than once per
/// 4 KiB page (the faults, not the arithmetic, were a fifth of a large batch's time).
#[allow(clippy::type_complexity)]
pub(crate) fn filled<'py, const K: usize, const J: usize>(
    py: Python<'py>,
    lens: [usize; K],
    byte_lens: [usize; J],
    work: impl FnOnce([&mut [f64]; K], [&mut [u8]; J]) -> PyResult<()> + Send,
) -> PyResult<(
    [Bound<'py, PyArray1<f64>>; K],
    [Bound<'py, PyArray1<u8>>; J],
)> {
    let floats = lens.map(|len| PyArray1::<f64>::zeros(py, len, false));
    let bytes = byte_lens.map(|len| PyArray1::<u8>::zeros(py, len, false));
    {
        let mut rf: Vec<_> = floats.iter().map(|a| a.readwrite()).collect();
        let mut rb: Vec<_> = bytes.iter().map(|a| a.readwrite()).collect();
        let not_contiguous = |_| {
            pyo3::exceptions::PyRuntimeError::new_err("internal: a new array is not contiguous")
        };
        let f: Vec<&mut [f64]> = rf
            .iter_mut()
            .map(|a| a.as_slice_mut().map_err(not_contiguous))
            .collect::<PyResult<_>>()?;
        let b: Vec<&mut [u8]> = rb
            .iter_mut()
            .map(|a| a.as_slice_mut().map_err(not_contiguous))
            .collect::<PyResult<_>>()?;
        let wrong = || pyo3::exceptions::PyRuntimeError::new_err("internal: output count");
        let f: [&mut [f64]; K] = f.try_into().map_err(|_| wrong())?;
        let b: [&mut [u8]; J] = b.try_into().map_err(|_| wrong())?;
        py.detach(|| work(f, b))?;
    }
    Ok((floats, bytes))
}

pub(crate) fn nan(n: usize) -> Vec<f64> {
    vec![f64::NAN; n]
}

/// Writes the miss distance of each failed pose (the scalar path says by how much) into `out`,
/// which is zero elsewhere.
pub(crate) fn write_misses(status: &[u8], out: &mut [f64], miss: impl Fn(usize) -> f64) {
    for (i, s) in status.iter().enumerate() {
        if *s != 0 {
            out[i] = miss(i).max(0.0);
        }
    }
}
