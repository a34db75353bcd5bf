//! # clavel-core
//!
//! Exact kinematics of the rotary Delta robot (Clavel's Delta): inverse kinematics with every
//! branch and the passive angles, direct kinematics from the actuated angles (both assembly
//! modes), the inverse, direct and intermediate Jacobians of the paper "Delta robot:
//! inverse, direct, and intermediate Jacobians", velocity and force mapping, and singularity
//! classification.
//!
//! The crate is `no_std`, never allocates and never panics on any input: every failure is a
//! value ([`PoseError`], [`GeometryError`]). Conventions (frames, angle senses, branches) are
//! those of `docs/CONVENTIONS.md`; in short: base frame with z up and the base plane at z = 0,
//! leg angles counter-clockwise seen from +z, `theta1` measured from the leg's x_i axis toward z,
//! SI units throughout (metres, radians, seconds, newtons).
//!
//! The modules form layers, each importing only from those below it (no import cycle):
//! [`math`] and [`consts`] (elementary functions, shared bounds) import nothing; then [`error`],
//! [`linalg`] and [`interval`]; [`frame`] (a leg's derived frame), [`spheres`] and [`limits`];
//! the model, [`geometry`]; a leg's chain, [`chain`]; the algorithms [`ik`], [`fk`], [`tripod`],
//! [`jacobian`], [`singularity`], [`segment`]; the firmware subset written once for `f32` and
//! `f64` over [`real::Real`], [`generic`]; the batch kernels and maps, [`batch`] and [`map`]; and the
//! certified regions, [`certify`] and [`envelope`].
//!
//! ```
//! use clavel_core::{Geometry, Branch, Assembly, ik, fk};
//! let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
//! let chain = ik::chain(&g, [0.05, -0.02, -0.70], Branch::OUT).unwrap();
//! let p = fk::position(&g, chain.theta1(), Assembly::Below).unwrap();
//! assert!((p[0] - 0.05).abs() < 1e-12 && (p[2] + 0.70).abs() < 1e-12);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod batch;
pub mod certify;
pub mod chain;
pub mod consts;
pub mod design;
pub mod envelope;
pub mod error;
pub mod fk;
pub mod frame;
pub mod generic;
pub mod geometry;
pub mod ik;
pub mod interval;
pub mod jacobian;
pub mod limits;
pub mod linalg;
pub mod map;
pub mod math;
pub mod real;
pub mod segment;
pub mod singularity;
pub mod spheres;
pub mod tripod;

pub use chain::{Branch, Chain, Knee, LegChain};
pub use consts::REACH_TOLERANCE;
pub use error::{GeometryError, GeometryField, PoseError, Reason};
pub use fk::Assembly;
pub use geometry::{Geometry, Ideal, Leg, Model};
pub use jacobian::Jacobians;
pub use limits::Limits;
pub use singularity::{Classification, Kind, DEFAULT_TOLERANCE, MEASURE_MIN};
