//! Python bindings of clavel-core: convert arrays, release the GIL, call the core, convert
//! back. Nothing else lives here: the Python package `clavel` (python/clavel) shapes the
//! arrays, names the options and raises clavel's exceptions.
//!
//! Every batch function takes flat float64 arrays of 3 N values (N poses of 3 coordinates; in
//! any memory layout, copied once when not aligned and contiguous: `arrays::Floats`) and returns
//! flat arrays plus a `status` byte per pose (0 = success, otherwise `PoseError::code`: reason
//! in the low nibble, leg + 1 in the high nibble) and, where a constraint can be missed, `miss`:
//! by how much, metres. The values of a failed pose are NaN.
//!
//! One module per concept: `arrays` (argument conversion, per-pose flags, outputs filled in
//! place), `pool` (threads and the split into parallel tasks), `kernels` (run-time dispatch of
//! the core's batch kernels), `geometry` (the Geometry class), `kinematics` (IK, FK, chain,
//! assembly mode, tripod), `jacobians` (Jacobians, maps, intermediate, classification),
//! `analysis` (per-pose analysis, grid maps), `envelope` (the certified envelope and its queries), `design` (screening many designs), `status` (status bytes in words). A new binding
//! goes in the module of its concept and is registered below.

use clavel_core as core;
use pyo3::prelude::*;

mod analysis;
mod arrays;
mod design;
mod envelope;
mod geometry;
mod jacobians;
mod kernels;
mod kinematics;
mod pool;
mod status;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<geometry::Geometry>()?;
    m.add_function(wrap_pyfunction!(geometry::ideal_leg, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::ik_theta1, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::ik_chain, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::fk_position, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::fk_chain, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::assembly_mode, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::tripod_position, m)?)?;
    m.add_function(wrap_pyfunction!(jacobians::jacobians, m)?)?;
    m.add_function(wrap_pyfunction!(jacobians::apply_map, m)?)?;
    m.add_function(wrap_pyfunction!(jacobians::intermediate, m)?)?;
    m.add_function(wrap_pyfunction!(jacobians::classify, m)?)?;
    m.add_function(wrap_pyfunction!(status::describe_status, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::analyse, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::map_grid, m)?)?;
    m.add_function(wrap_pyfunction!(envelope::envelope_build, m)?)?;
    m.add_function(wrap_pyfunction!(envelope::envelope_contains, m)?)?;
    m.add_function(wrap_pyfunction!(envelope::envelope_clip, m)?)?;
    m.add_function(wrap_pyfunction!(envelope::envelope_radius, m)?)?;
    m.add_function(wrap_pyfunction!(design::design_screen, m)?)?;
    m.add_function(wrap_pyfunction!(pool::set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(pool::get_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(kernels::set_simd, m)?)?;
    m.add_function(wrap_pyfunction!(kernels::simd_paths, m)?)?;
    m.add("SIMD", kernels::current().name())?;
    m.add("BATCH_CHUNK", core::batch::CHUNK)?;
    m.add("SIN_COS_POLY_LIMIT", core::math::SIN_COS_POLY_LIMIT)?;
    m.add("MAX_THREADS", pool::MAX_THREADS)?;
    m.add("MAX_GRID_NODES", analysis::MAX_GRID_NODES)?;
    m.add("MAX_ENVELOPE_CELLS", envelope::MAX_ENVELOPE_CELLS)?;
    m.add("REACH_TOLERANCE", core::REACH_TOLERANCE)?;
    m.add("DEFAULT_TOLERANCE", core::DEFAULT_TOLERANCE)?;
    m.add("MEASURE_MIN", core::MEASURE_MIN)?;
    m.add("PROJECTION_EPS", core::chain::PROJECTION_EPS)?;
    m.add("DEFAULT_LEG_ANGLES", core::geometry::DEFAULT_LEG_ANGLES)?;
    m.add("LENGTH_RANGE", core::geometry::LENGTH_RANGE)?;
    m.add("ENVELOPE_PIECES", core::envelope::PIECES)?;
    m.add("CERTIFY_SLACK", core::certify::SLACK)?;
    m.add("DEFAULT_MEASURE_MIN", core::certify::DEFAULT_MEASURE_MIN)?;
    m.add("ENVELOPE_PAD", core::envelope::PAD)?;
    m.add("ENVELOPE_QUERY_MARGIN", core::envelope::QUERY_MARGIN)?;
    Ok(())
}
