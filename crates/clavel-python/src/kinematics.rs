//! Inverse and direct kinematics: theta1, the full chain, the assembly mode, the virtual
//! tripod.

use clavel_core as core;
use core::{fk, ik, tripod, Assembly, Branch};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::arrays::{
    assembly_of, branch_of, filled, finite, nan, put, records, same_records, slice, triple,
    write_misses, Flags, Floats, Out, Status,
};
use crate::geometry::Geometry;
use crate::kernels;
use crate::pool::run_tasks;

/// By how much the inverse kinematics of `p` misses (0 when it does not fail).
fn ik_miss(g: &core::Geometry, p: [f64; 3], branch: Branch) -> f64 {
    ik::theta1(g, p, branch).err().map_or(0.0, |e| e.by)
}

/// Inverse kinematics, theta1 only: (theta1[3N], status[N], miss[N]).
#[pyfunction]
pub(crate) fn ik_theta1<'py>(
    py: Python<'py>,
    g: &Geometry,
    p: Floats<'py>,
    branch: u8,
) -> PyResult<(Out<'py>, Status<'py>, Out<'py>)> {
    let (g, p, branch) = (g.inner, slice(&p)?, branch_of(branch)?);
    let n = records("p", p, 3)?;
    let ([theta, miss], [status]) = filled(py, [3 * n, n], [n], |[theta, miss], [status]| {
        run_tasks(n, [theta], [3], [&mut *status], |first, [t], [st]| {
            kernels::ik_theta1(&g, branch, &p[3 * first..3 * first + 3 * st.len()], t, st)
        })?;
        write_misses(status, miss, |i| ik_miss(&g, triple(p, i), branch));
        Ok(())
    })?;
    Ok((theta, status, miss))
}

/// The full chain from p: (theta1, theta2, theta3 [3N each], status, miss).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(crate) fn ik_chain<'py>(
    py: Python<'py>,
    g: &Geometry,
    p: Floats<'py>,
    branch: u8,
) -> PyResult<(Out<'py>, Out<'py>, Out<'py>, Status<'py>, Out<'py>)> {
    let (g, p, branch) = (g.inner, slice(&p)?, branch_of(branch)?);
    let n = records("p", p, 3)?;
    let ([t1, t2, t3, miss], [status]) = filled(
        py,
        [3 * n, 3 * n, 3 * n, n],
        [n],
        |[t1, t2, t3, miss], [status]| {
            run_tasks(
                n,
                [t1, t2, t3],
                [3, 3, 3],
                [&mut *status],
                |first, [a, b, c], [st]| {
                    kernels::ik_chain(
                        &g,
                        branch,
                        &p[3 * first..3 * first + 3 * st.len()],
                        [a, b, c],
                        st,
                    )
                },
            )?;
            write_misses(status, miss, |i| ik_miss(&g, triple(p, i), branch));
            Ok(())
        },
    )?;
    Ok((t1, t2, t3, status, miss))
}

/// Direct kinematics: (p[3N], status, miss).
#[pyfunction]
pub(crate) fn fk_position<'py>(
    py: Python<'py>,
    g: &Geometry,
    theta1: Floats<'py>,
    above: bool,
) -> PyResult<(Out<'py>, Status<'py>, Out<'py>)> {
    let (g, t) = (g.inner, slice(&theta1)?);
    let n = records("theta1", t, 3)?;
    let assembly = assembly_of(above);
    let ([p, miss], [status]) = filled(py, [3 * n, n], [n], |[p, miss], [status]| {
        run_tasks(n, [p], [3], [&mut *status], |first, [q], [st]| {
            kernels::fk_position(&g, assembly, &t[3 * first..3 * first + 3 * st.len()], q, st)
        })?;
        write_misses(status, miss, |i| {
            fk::position(&g, triple(t, i), assembly)
                .err()
                .map_or(0.0, |e| e.by)
        });
        Ok(())
    })?;
    Ok((p, status, miss))
}

/// Direct kinematics with the passive angles: (p, theta2, theta3, branch index[N], status, miss).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(crate) fn fk_chain<'py>(
    py: Python<'py>,
    g: &Geometry,
    theta1: Floats<'py>,
    above: bool,
) -> PyResult<(
    Out<'py>,
    Out<'py>,
    Out<'py>,
    Status<'py>,
    Status<'py>,
    Out<'py>,
)> {
    let (g, t) = (g.inner, slice(&theta1)?);
    let n = records("theta1", t, 3)?;
    let (p, t2, t3, branches, flags) = py.detach(|| {
        let (mut p, mut t2, mut t3) = (nan(3 * n), nan(3 * n), nan(3 * n));
        let mut branches = vec![0u8; n];
        let mut flags = Flags::new(n);
        for (i, branch) in branches.iter_mut().enumerate() {
            match fk::chain(&g, triple(t, i), assembly_of(above)) {
                Ok(c) => {
                    put(&mut p, i, c.p);
                    put(&mut t2, i, c.theta2());
                    put(&mut t3, i, c.theta3());
                    *branch = c.branch().index();
                }
                Err(e) => flags.record(i, &e),
            }
        }
        (p, t2, t3, branches, flags)
    });
    Ok((
        PyArray1::from_vec(py, p),
        PyArray1::from_vec(py, t2),
        PyArray1::from_vec(py, t3),
        PyArray1::from_vec(py, branches),
        PyArray1::from_vec(py, flags.status),
        PyArray1::from_vec(py, flags.miss),
    ))
}

/// The assembly mode of (theta1, p): (above[N] as 0/1, status).
#[pyfunction]
pub(crate) fn assembly_mode<'py>(
    py: Python<'py>,
    g: &Geometry,
    theta1: Floats<'py>,
    p: Floats<'py>,
) -> PyResult<(Status<'py>, Status<'py>)> {
    let (g, t, p) = (g.inner, slice(&theta1)?, slice(&p)?);
    let n = records("theta1", t, 3)?;
    same_records("p", p, 3, n, "theta1")?;
    let (above, flags) = py.detach(|| {
        let mut above = vec![0u8; n];
        let mut flags = Flags::new(n);
        for (i, up) in above.iter_mut().enumerate() {
            match fk::assembly_of(&g, triple(t, i), triple(p, i)) {
                Ok(a) => *up = (a == Assembly::Above) as u8,
                Err(e) => flags.record(i, &e),
            }
        }
        (above, flags)
    });
    Ok((
        PyArray1::from_vec(py, above),
        PyArray1::from_vec(py, flags.status),
    ))
}

/// The virtual tripod's closed form (29)-(30): (p[3N], status, miss).
#[pyfunction]
pub(crate) fn tripod_position<'py>(
    py: Python<'py>,
    g: &Geometry,
    lengths: Floats<'py>,
    above: bool,
) -> PyResult<(Out<'py>, Status<'py>, Out<'py>)> {
    let (g, c) = (g.inner, slice(&lengths)?);
    let n = records("lengths", c, 3)?;
    let (p, flags) = py.detach(|| {
        let mut p = nan(3 * n);
        let mut flags = Flags::new(n);
        for i in 0..n {
            match tripod::position_from_lengths(&g, triple(c, i), assembly_of(above))
                .and_then(finite)
            {
                Ok(x) => put(&mut p, i, x),
                Err(e) => flags.record(i, &e),
            }
        }
        (p, flags)
    });
    Ok((
        PyArray1::from_vec(py, p),
        PyArray1::from_vec(py, flags.status),
        PyArray1::from_vec(py, flags.miss),
    ))
}
