//! Jacobians (direct, inverse, intermediate), the velocity and force maps, and the singularity
//! classification with its columns.

use clavel_core as core;
use core::{ik, jacobian::Intermediate, singularity, Branch, Chain, Jacobians, PoseError};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{
    branch_of, finite, nan, put, records, same_records, slice, triple, Flags, Floats, Out, Status,
};
use crate::geometry::Geometry;

/// A pose is given by its platform position and either a branch (inverse kinematics) or its
/// actuated angles (the chain through both).
fn resolve(
    g: &core::Geometry,
    p: &[f64],
    i: usize,
    branch: Branch,
    theta1: Option<&[f64]>,
) -> Result<Chain, PoseError> {
    match theta1 {
        None => ik::chain(g, triple(p, i), branch),
        Some(t) => core::chain::from_actuated_and_position(g, triple(t, i), triple(p, i)),
    }
}

/// The number of poses of `p` (3 N values), with `theta1` (when given) checked to match.
fn poses(p: &[f64], theta1: Option<&[f64]>) -> PyResult<usize> {
    let n = records("p", p, 3)?;
    if let Some(t) = theta1 {
        same_records("theta1", t, 3, n, "p")?;
    }
    Ok(n)
}

/// J_p and the diagonal of J_theta: (direct[9N] row-major, inverse[3N], status).
#[pyfunction]
#[pyo3(signature = (g, p, branch, theta1=None))]
pub(crate) fn jacobians<'py>(
    py: Python<'py>,
    g: &Geometry,
    p: Floats<'py>,
    branch: u8,
    theta1: Option<Floats<'py>>,
) -> PyResult<(Out<'py>, Out<'py>, Status<'py>)> {
    let (g, p, branch) = (g.inner, slice(&p)?, branch_of(branch)?);
    let t = theta1.as_ref().map(slice).transpose()?;
    let n = poses(p, t)?;
    let (direct, inverse, flags) = py.detach(|| {
        let (mut direct, mut inverse) = (nan(9 * n), nan(3 * n));
        let mut flags = Flags::new(n);
        for i in 0..n {
            match resolve(&g, p, i, branch, t) {
                Ok(c) => {
                    let j = Jacobians::of(&g, &c);
                    for (r, row) in j.direct.iter().enumerate() {
                        direct[9 * i + 3 * r..9 * i + 3 * r + 3].copy_from_slice(row);
                    }
                    put(&mut inverse, i, j.inverse);
                }
                Err(e) => flags.record(i, &e),
            }
        }
        (direct, inverse, flags)
    });
    Ok((
        PyArray1::from_vec(py, direct),
        PyArray1::from_vec(py, inverse),
        PyArray1::from_vec(py, flags.status),
    ))
}

/// Applies one of the velocity or force maps at each pose: (y[3N], status).
/// `which`: "joint_rates", "platform_velocity", "joint_torques", "platform_force".
#[pyfunction]
#[pyo3(signature = (g, p, branch, which, x, theta1=None))]
pub(crate) fn apply_map<'py>(
    py: Python<'py>,
    g: &Geometry,
    p: Floats<'py>,
    branch: u8,
    which: &str,
    x: Floats<'py>,
    theta1: Option<Floats<'py>>,
) -> PyResult<(Out<'py>, Status<'py>)> {
    let (g, p, branch, x) = (g.inner, slice(&p)?, branch_of(branch)?, slice(&x)?);
    let t = theta1.as_ref().map(slice).transpose()?;
    let map: fn(&Jacobians, [f64; 3]) -> Result<[f64; 3], PoseError> = match which {
        "joint_rates" => Jacobians::joint_rates,
        "platform_velocity" => Jacobians::platform_velocity,
        "joint_torques" => Jacobians::joint_torques,
        "platform_force" => Jacobians::platform_force,
        other => return Err(PyValueError::new_err(format!("unknown map {other:?}"))),
    };
    let n = poses(p, t)?;
    same_records("x", x, 3, n, "p")?;
    let (y, flags) = py.detach(|| {
        let mut y = nan(3 * n);
        let mut flags = Flags::new(n);
        for i in 0..n {
            let result = resolve(&g, p, i, branch, t)
                .and_then(|c| map(&Jacobians::of(&g, &c), triple(x, i)))
                .and_then(finite);
            match result {
                Ok(v) => put(&mut y, i, v),
                Err(e) => flags.record(i, &e),
            }
        }
        (y, flags)
    });
    Ok((
        PyArray1::from_vec(py, y),
        PyArray1::from_vec(py, flags.status),
    ))
}

/// The intermediate Jacobians at p: (direct[9N], inverse[3N], legs[9N], lengths[3N], det[N]).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(crate) fn intermediate<'py>(
    py: Python<'py>,
    g: &Geometry,
    p: Floats<'py>,
) -> PyResult<(Out<'py>, Out<'py>, Out<'py>, Out<'py>, Out<'py>)> {
    let (g, p) = (g.inner, slice(&p)?);
    let n = records("p", p, 3)?;
    if g.ideal().is_none() {
        return Err(PyValueError::new_err(core::Reason::NotIdealLegs.describe()));
    }
    let (direct, inverse, legs, lengths, det) = py.detach(|| {
        let (mut direct, mut inverse, mut legs) = (nan(9 * n), nan(3 * n), nan(9 * n));
        let (mut lengths, mut det) = (nan(3 * n), nan(n));
        for i in 0..n {
            let Ok(m) = Intermediate::at(&g, triple(p, i)) else {
                continue;
            };
            for r in 0..3 {
                direct[9 * i + 3 * r..9 * i + 3 * r + 3].copy_from_slice(&m.direct[r]);
                legs[9 * i + 3 * r..9 * i + 3 * r + 3].copy_from_slice(&m.legs[r]);
            }
            put(&mut inverse, i, m.inverse);
            put(&mut lengths, i, m.lengths);
            det[i] = m.det_direct();
        }
        (direct, inverse, legs, lengths, det)
    });
    Ok((
        PyArray1::from_vec(py, direct),
        PyArray1::from_vec(py, inverse),
        PyArray1::from_vec(py, legs),
        PyArray1::from_vec(py, lengths),
        PyArray1::from_vec(py, det),
    ))
}

/// The classification and its measures at each pose, as a dict of flat arrays.
#[pyfunction]
#[pyo3(signature = (g, p, branch, tol, theta1=None))]
pub(crate) fn classify<'py>(
    py: Python<'py>,
    g: &Geometry,
    p: Floats<'py>,
    branch: u8,
    tol: f64,
    theta1: Option<Floats<'py>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (g, p, branch) = (g.inner, slice(&p)?, branch_of(branch)?);
    let t = theta1.as_ref().map(slice).transpose()?;
    let n = poses(p, t)?;
    let columns = py.detach(|| {
        let mut c = Columns::new(n);
        for i in 0..n {
            match resolve(&g, p, i, branch, t) {
                Ok(chain) => c.fill(i, &singularity::classify(&g, &chain, tol)),
                Err(e) => c.status[i] = e.code(),
            }
        }
        c
    });
    columns.into_dict(py)
}

/// Structure-of-arrays form of [`singularity::Classification`].
struct Columns {
    kind: Vec<u8>,
    status: Vec<u8>,
    per_leg_f: [Vec<f64>; 2], // leg_measure, tripod_lengths
    per_leg_b: [Vec<u8>; 4],  // leg_inverse, cond17, cond18, cond26
    per_pose_b: [Vec<u8>; 4], // cond19, cond20, cond27, cond28
    per_pose_f: [Vec<f64>; 7], // det_direct, det_inverse, direct_sigma_min, direct_condition,
                              // platform_to_joint_condition, det_intermediate_direct, measure
}

const LEG_F: [&str; 2] = ["leg_measure", "tripod_lengths"];
const LEG_B: [&str; 4] = ["leg_inverse", "cond17", "cond18", "cond26"];
const POSE_B: [&str; 4] = ["cond19", "cond20", "cond27", "cond28"];
const POSE_F: [&str; 7] = [
    "det_direct",
    "det_inverse",
    "direct_sigma_min",
    "direct_condition",
    "platform_to_joint_condition",
    "det_intermediate_direct",
    "measure",
];

impl Columns {
    fn new(n: usize) -> Columns {
        Columns {
            kind: vec![0; n],
            status: vec![0; n],
            per_leg_f: [nan(3 * n), nan(3 * n)],
            per_leg_b: [0; 4].map(|_| vec![0; 3 * n]),
            per_pose_b: [0; 4].map(|_| vec![0; n]),
            per_pose_f: [0; 7].map(|_| nan(n)),
        }
    }
    fn fill(&mut self, i: usize, c: &singularity::Classification) {
        self.kind[i] = c.kind as u8;
        put(&mut self.per_leg_f[0], i, c.leg_measure);
        put(&mut self.per_leg_f[1], i, c.tripod_lengths);
        for (col, v) in self
            .per_leg_b
            .iter_mut()
            .zip([c.leg_inverse, c.cond17, c.cond18, c.cond26])
        {
            col[3 * i..3 * i + 3].copy_from_slice(&v.map(u8::from));
        }
        for (col, v) in self
            .per_pose_b
            .iter_mut()
            .zip([c.cond19, c.cond20, c.cond27, c.cond28])
        {
            col[i] = v as u8;
        }
        let f = [
            c.det_direct,
            c.det_inverse,
            c.direct_sigma_min,
            c.direct_condition,
            c.platform_to_joint_condition,
            c.det_intermediate_direct,
            c.measure,
        ];
        for (col, v) in self.per_pose_f.iter_mut().zip(f) {
            col[i] = v;
        }
    }
    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("kind", PyArray1::from_vec(py, self.kind))?;
        d.set_item("status", PyArray1::from_vec(py, self.status))?;
        for (name, v) in LEG_F.iter().zip(self.per_leg_f) {
            d.set_item(*name, PyArray1::from_vec(py, v))?;
        }
        for (name, v) in LEG_B.iter().zip(self.per_leg_b) {
            d.set_item(*name, PyArray1::from_vec(py, v))?;
        }
        for (name, v) in POSE_B.iter().zip(self.per_pose_b) {
            d.set_item(*name, PyArray1::from_vec(py, v))?;
        }
        for (name, v) in POSE_F.iter().zip(self.per_pose_f) {
            d.set_item(*name, PyArray1::from_vec(py, v))?;
        }
        Ok(d)
    }
}
