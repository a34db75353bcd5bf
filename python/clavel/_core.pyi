"""Type stubs of the compiled extension ``clavel._core`` (crates/clavel-python).

Batch functions take flat float64 arrays of 3 N values (another length, dtype or dimension is a
ValueError or TypeError naming the argument; arrays that go together must hold the same N) and
return flat arrays
(row-major), a uint8 ``status`` per pose (0 = ok; reason in the low nibble, leg + 1 in the
high nibble) and, where a constraint can be missed, ``miss`` (metres). Failed poses are NaN.
The GIL is released while the core computes.
"""

from typing import Any, Callable, Optional, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]

REACH_TOLERANCE: float
DEFAULT_TOLERANCE: float
MEASURE_MIN: float
#: The lengths a geometry accepts, metres [min, max] (a Rust array: a list of two).
LENGTH_RANGE: list[float]
PROJECTION_EPS: float
#: The default leg angles, rad (a list of three).
DEFAULT_LEG_ANGLES: list[float]

#: A 3-vector the core takes: any sequence of three numbers. It returns them as lists of three
#: (Rust arrays become Python lists).
Vec3 = Sequence[float]
Vec3Out = list[float]
#: A leg: (shoulder, axis, zero_direction, upper_arm, forearm, platform_joint), SI units.
LegTuple = tuple[Vec3, Vec3, Vec3, float, float, Vec3]
#: A leg as the core returns it (the vectors as lists of three).
LegOut = tuple[Vec3Out, Vec3Out, Vec3Out, float, float, Vec3Out]

class Geometry:
    """A validated geometry (m, rad): general legs, optional joint limits. Raises
    ValueError(field, message, leg) (leg 0-based or None)."""

    def __init__(
        self,
        base_radius: float,
        platform_radius: float,
        upper_arm: float,
        forearm: float,
        leg_angles: Sequence[float],
    ) -> None:
        """The paper's robot."""
    @staticmethod
    def from_legs(legs: Sequence[LegTuple]) -> "Geometry":
        """A robot of three general legs."""
    def with_limits(
        self,
        actuator: Sequence[Sequence[float]],
        elbow_cone: Sequence[float],
        elbow_axis: Sequence[Vec3],
        platform_cone: Sequence[float],
        platform_axis: Sequence[Vec3],
    ) -> "Geometry":
        """This geometry with joint limits (radians; per leg)."""
    @property
    def ideal(self) -> Optional[tuple[float, float, float, float, list[float]]]:
        """(R, r, a, b, leg angles) of the paper's robot, None for general legs."""
    @property
    def legs(self) -> list[LegOut]:
        """The three legs, as given."""
    def frame(self, leg: int) -> list[Vec3Out]:
        """Leg ``leg``'s (x_i, y_i, z_i), base frame."""
    @property
    def has_limits(self) -> bool: ...
    @property
    def reach(self) -> float:
        """The largest a_i + b_i, m."""
    def is_architecturally_singular(self, tol: float) -> bool: ...

def ideal_leg(base_radius: float, platform_radius: float, upper_arm: float, forearm: float, phi: float) -> LegOut:
    """The paper's leg at angle ``phi`` as the core builds it."""

def ik_theta1(g: Geometry, p: F64, branch: int) -> tuple[F64, U8, F64]:
    """(theta1 [3N] rad, status [N], miss [N] m)."""

def ik_chain(g: Geometry, p: F64, branch: int) -> tuple[F64, F64, F64, U8, F64]:
    """(theta1, theta2, theta3 [3N each] rad, status, miss)."""

def fk_position(g: Geometry, theta1: F64, above: bool) -> tuple[F64, U8, F64]:
    """(p [3N] m, status, miss)."""

def fk_chain(g: Geometry, theta1: F64, above: bool) -> tuple[F64, F64, F64, U8, U8, F64]:
    """(p, theta2, theta3 [3N each], branch index [N], status, miss)."""

def assembly_mode(g: Geometry, theta1: F64, p: F64) -> tuple[U8, U8]:
    """(above [N] 0/1, status)."""

def tripod_position(g: Geometry, lengths: F64, above: bool) -> tuple[F64, U8, F64]:
    """The virtual tripod's closed form (29)-(30): (p [3N], status, miss)."""

def jacobians(g: Geometry, p: F64, branch: int, theta1: Optional[F64] = None) -> tuple[F64, F64, U8]:
    """(J_p [9N] row-major, diag J_theta [3N] m, status)."""

def apply_map(
    g: Geometry, p: F64, branch: int, which: str, x: F64, theta1: Optional[F64] = None
) -> tuple[F64, U8]:
    """which: "joint_rates" | "platform_velocity" | "joint_torques" | "platform_force"."""

def intermediate(g: Geometry, p: F64) -> tuple[F64, F64, F64, F64, F64]:
    """(J^p [9N], diag J^c [3N], tripod leg vectors [9N], lengths [3N], det J^p [N])."""

def classify(
    g: Geometry, p: F64, branch: int, tol: float, theta1: Optional[F64] = None
) -> dict[str, npt.NDArray[np.generic]]:
    """Flat arrays: kind, status, leg_measure, tripod_lengths, leg_inverse, cond17, cond18,
    cond26 (3N); cond19, cond20, cond27, cond28, det_direct, det_inverse, direct_sigma_min,
    direct_condition, platform_to_joint_condition, det_intermediate_direct, measure (N)."""

def describe_status(code: int) -> Optional[tuple[str, int, str]]:
    """(reason name, leg 1-based or 0, sentence), None for 0 or an unknown code."""

SIMD: str
"""The instruction set the batch kernels run with now: "baseline", "avx2" or "avx512"."""

def set_simd(name: Optional[str] = None) -> None:
    """Chooses the kernels' instruction set ("baseline", "avx2", "avx512"; None: the widest the
    processor runs) and updates SIMD. The bits are the same on every path (for tests and
    benchmarks). RuntimeError for a path the processor cannot run, ValueError for another name."""

def simd_paths() -> list[str]:
    """The instruction sets this processor can run, narrowest first."""

BATCH_CHUNK: int
"""Poses per chunk of the batch kernels (their structure-of-arrays lanes), for tests."""

SIN_COS_POLY_LIMIT: float
"""Above this |angle| (rad) sine and cosine leave the core's polynomial for libm: the batch
direct kinematics hands such poses to the scalar path."""

MAX_THREADS: int
#: The most nodes :func:`map_grid` takes (10^10); a larger grid, or one whose node count does not
#: fit in 64 bits, is a ValueError before any work.
MAX_GRID_NODES: int
#: The most cells (slabs x sectors) of an envelope table (2^20); a larger layout is a ValueError
#: before anything is allocated.
MAX_ENVELOPE_CELLS: int

def set_num_threads(n: Optional[int] = None) -> None:
    """Threads the batch calls use: 1..MAX_THREADS, None or 0 for all cores; else ValueError."""

def get_num_threads() -> int:
    """The threads the batch calls use (without starting them)."""

def analyse(g: Geometry, p: F64, branch: int, tol: float) -> dict[str, npt.NDArray[np.generic]]:
    """Flat arrays theta1, theta2, theta3 (3N), det_direct, det_inverse, condition,
    leg_measure_min, measure (N), kind (N, uint8, 255 where failed), status (N)."""

class GridDict(TypedDict):
    """What :func:`map_grid` returns (Rust arrays as lists)."""

    count: int
    reachable: int
    usable: int
    #: (status byte, count) for every status that occurs.
    by_status: list[tuple[int, int]]
    #: Counts of the kinds none, inverse, direct, combined.
    by_kind: list[int]
    reachable_min: list[float]
    reachable_max: list[float]
    usable_min: list[float]
    usable_max: list[float]
    det_direct_range: list[float]
    det_inverse_range: list[float]
    condition_range: list[float]
    leg_measure_range: list[float]
    measure_range: list[float]
    #: Reachable nodes whose singularity measure is below MEASURE_MIN.
    near_singular: int
    condition_histogram: list[int]
    condition_bins_per_decade: int

def map_grid(
    g: Geometry,
    origin: Sequence[float],
    step: Sequence[float],
    shape: Sequence[int],
    branch: int,
    tol: float,
    condition_max: float,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> GridDict:
    """The streamed summary of the analysis over a grid (see clavel.GridSummary)."""

# Design screening (crates/clavel-python/src/design.rs; clavel.design.objectives.screen).
class ScreenDict(TypedDict):
    reachable: npt.NDArray[np.uint64]
    usable: npt.NDArray[np.uint64]
    clear: npt.NDArray[np.uint64]
    gci: npt.NDArray[np.float64]
    condition_worst: npt.NDArray[np.float64]
    measure_min: npt.NDArray[np.float64]
    geometry_ok: npt.NDArray[np.uint8]

def design_screen(
    designs: npt.NDArray[np.float64],
    points: npt.NDArray[np.float64],
    leg_angles: Sequence[float],
    limits: Optional[tuple[Any, Any, Any, Any, Any]],
    branch: int,
    tol: float,
    condition_max: float,
    measure_min: float,
    full: bool = False,
    single: bool = False,
) -> ScreenDict:
    """Screens D designs (4 D values R, r, a, b, m) over N points (3 N, m): per design the
    counts of reachable / usable / clear points, the mean 1/kappa, the worst kappa and the
    smallest singularity measure over the reachable points, and whether the geometry is valid.
    ``full``: the full analysis per point (the reference) instead of the lean kernel;
    ``single``: the lean kernel in single precision (the points rounding could decide redone in
    double; not with ``full``)."""

# The certified envelope (crates/clavel-python/src/envelope.rs; clavel.analysis.envelope).
ENVELOPE_PIECES: int
CERTIFY_SLACK: float
DEFAULT_MEASURE_MIN: float
ENVELOPE_PAD: float
ENVELOPE_QUERY_MARGIN: float

def envelope_build(
    g: Geometry,
    branch: int,
    condition_max: float,
    measure_min: float,
    z0: float,
    dz: float,
    slabs: int,
    sectors: int,
    rho_max: float,
    max_level: int,
    progress: Optional[Callable[[int, int], Any]] = None,
) -> dict[str, npt.NDArray[Any]]:
    """The certified table (rin, rout: slabs * sectors * 2, m) and its leaves (slab, sector,
    blocks, block, level, path, leg_measure, condition, t, t_upper)."""

def envelope_contains(z0: float, dz: float, slabs: int, sectors: int, rin: F64, rout: F64,
                      p: F64) -> U8:
    """1 or 0 per point of p (3N, m)."""

def envelope_clip(z0: float, dz: float, slabs: int, sectors: int, rin: F64, rout: F64, p0: F64,
                  p1: F64) -> F64:
    """The last certified point of each move (3N, m; NaN where p0 is outside)."""

def envelope_radius(z0: float, dz: float, slabs: int, sectors: int, rin: F64, rout: F64,
                    z: F64) -> F64:
    """The largest disc radius about the axis at each height (m; NaN outside the slabs)."""
