//! The core's batch kernels, compiled three times: as they are (the baseline instruction set),
//! with AVX2, and with AVX-512 (F, DQ, VL), one of which is chosen at run time: by default the
//! widest the processor supports, or the one [`set_simd`] names (for tests and benchmarks).
//!
//! Enabling an instruction set widens the vector loops; it does not change a result: Rust never
//! fuses a multiply and an add on its own (AVX2 and AVX-512 make FMA available, and no kernel
//! asks for it), and every other operation the kernels use (+, -, *, /, sqrt, min, max,
//! comparisons, selects, bit operations) is exactly rounded or exact in every width. So every
//! path gives the same bits as the scalar functions, at any thread count; tests/test_simd.py
//! checks it on every path the machine can run.

use std::sync::atomic::{AtomicU8, Ordering};

use clavel_core::batch::{self, Analysis};
use clavel_core::map::{self, Grid, MapSettings, Summary};
use clavel_core::{Assembly, Branch, Geometry};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// An instruction set the kernels are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Simd {
    /// The target's baseline (SSE2 on x86-64).
    Baseline = 0,
    /// AVX2 (256-bit vectors).
    Avx2 = 1,
    /// AVX-512 F, DQ and VL (512-bit vectors).
    Avx512 = 2,
}

impl Simd {
    /// Every path, narrowest first.
    pub const ALL: [Simd; 3] = [Simd::Baseline, Simd::Avx2, Simd::Avx512];

    /// The name `SIMD` reports and [`set_simd`] takes.
    pub fn name(self) -> &'static str {
        match self {
            Simd::Baseline => "baseline",
            Simd::Avx2 => "avx2",
            Simd::Avx512 => "avx512",
        }
    }

    fn from_u8(v: u8) -> Simd {
        match v {
            1 => Simd::Avx2,
            2 => Simd::Avx512,
            _ => Simd::Baseline,
        }
    }

    /// Whether this processor can run the path.
    pub fn supported(self) -> bool {
        match self {
            Simd::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            // FMA with it: the design kernels are compiled for both (every AVX2 processor has it).
            Simd::Avx2 => {
                std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => {
                std::is_x86_feature_detected!("avx512f")
                    && std::is_x86_feature_detected!("fma")
                    && std::is_x86_feature_detected!("avx512dq")
                    && std::is_x86_feature_detected!("avx512vl")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest path this processor supports.
    pub fn best() -> Simd {
        *Simd::ALL
            .iter()
            .rev()
            .find(|s| s.supported())
            .unwrap_or(&Simd::Baseline)
    }
}

/// The path in use; `UNSET` until the first call, which picks [`Simd::best`].
static CURRENT: AtomicU8 = AtomicU8::new(UNSET);
const UNSET: u8 = u8::MAX;

/// The path the kernels run with now.
pub fn current() -> Simd {
    match CURRENT.load(Ordering::Relaxed) {
        UNSET => {
            let best = Simd::best();
            CURRENT.store(best as u8, Ordering::Relaxed);
            best
        }
        v => Simd::from_u8(v),
    }
}

/// The names of the paths this processor can run, narrowest first.
#[pyfunction]
pub(crate) fn simd_paths() -> Vec<&'static str> {
    Simd::ALL
        .iter()
        .filter(|s| s.supported())
        .map(|s| s.name())
        .collect()
}

/// Chooses the instruction set of the batch kernels: "baseline", "avx2" or "avx512", or None
/// for the widest this processor supports (the default). The results are the same bits on every
/// path; this is for tests and benchmarks. A name this processor cannot run is a RuntimeError
/// (and the path stays as it was), an unknown name a ValueError. Updates the module's `SIMD`.
#[pyfunction]
#[pyo3(pass_module, signature = (name=None))]
pub(crate) fn set_simd(module: &Bound<'_, PyModule>, name: Option<&str>) -> PyResult<()> {
    let path = match name {
        None => Simd::best(),
        Some(n) => {
            let path = Simd::ALL.iter().find(|s| s.name() == n).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "unknown instruction set {n:?}: expected one of \"baseline\", \"avx2\", \
                     \"avx512\" or None"
                ))
            })?;
            if !path.supported() {
                return Err(PyRuntimeError::new_err(format!(
                    "this processor cannot run the {n:?} kernels (it can run: {})",
                    simd_paths().join(", ")
                )));
            }
            *path
        }
    };
    CURRENT.store(path as u8, Ordering::Relaxed);
    module.setattr("SIMD", path.name())
}

/// Defines `$name`, which runs `batch::$name` (or `$module::$name`) on the current path, from
/// copies compiled with AVX2 and with AVX-512 beside the baseline one.
macro_rules! dispatch {
    ($module:ident :: $name:ident, $avx2:ident, $avx512:ident, ($($arg:ident: $ty:ty),*) $(-> $ret:ty)?) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2($($arg: $ty),*) $(-> $ret)? {
            $module::$name($($arg),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
        fn $avx512($($arg: $ty),*) $(-> $ret)? {
            $module::$name($($arg),*)
        }

        pub fn $name($($arg: $ty),*) $(-> $ret)? {
            match current() {
                // SAFETY: `current` is a path the processor supports: the default is checked
                // by `Simd::best`, and `set_simd` refuses the others.
                #[cfg(target_arch = "x86_64")]
                Simd::Avx512 => unsafe { $avx512($($arg),*) },
                #[cfg(target_arch = "x86_64")]
                Simd::Avx2 => unsafe { $avx2($($arg),*) },
                _ => $module::$name($($arg),*),
            }
        }
    };
}

dispatch!(batch::ik_theta1, ik_theta1_avx2, ik_theta1_avx512, (g: &Geometry, branch: Branch, p: &[f64], theta1: &mut [f64], status: &mut [u8]));
dispatch!(batch::ik_chain, ik_chain_avx2, ik_chain_avx512, (g: &Geometry, branch: Branch, p: &[f64], theta: [&mut [f64]; 3], status: &mut [u8]));
dispatch!(batch::fk_position, fk_position_avx2, fk_position_avx512, (g: &Geometry, assembly: Assembly, theta1: &[f64], p: &mut [f64], status: &mut [u8]));
dispatch!(batch::analyse, analyse_avx2, analyse_avx512, (g: &Geometry, branch: Branch, tol: f64, p: &[f64], out: Analysis<'_>));
dispatch!(map::summarise, summarise_avx2, summarise_avx512, (g: &Geometry, settings: &MapSettings, grid: &Grid, first: usize, count: usize, out: &mut Summary));
