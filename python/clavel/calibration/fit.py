"""The fit: :func:`calibrate` and its result, :class:`Calibration`.

The unknowns are the columns of the parameter set (deviations from the starting robot, SI
units) and the data kind's own parameters (an unknown frame, a bed plane). They are scaled
(:func:`~clavel.calibration.parameters.scales`), the gauge freedoms are removed
(:mod:`~clavel.calibration.gauge`), the identifiability is checked at the starting point
(:mod:`~clavel.calibration.identifiability`), and scipy.optimize.least_squares minimises
sum rho(r_k^2 / C^2) with the analytic Jacobian (:mod:`~clavel.calibration.residuals`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal, Optional, Sequence, Union, cast, overload

import numpy as np

from ..errors import InputError
from ..robot import Delta
from . import gauge as _gauge
from .data import Data, Distances, Positions, Probes
from .identifiability import (DEFAULT_RCOND, DEFAULT_RESOLUTION, Identifiability, IdentifiabilityError, analyse,
                              greedy_d_optimal, name_combination)
from .parameters import ELEMENTARY, ParameterSet, RobotModel, parameter_set, scales
from .klipper import KlipperSettings, klipper_settings
from .residuals import Evaluation, PositionsModel, ResidualModel, exp_so3, residual_model, robot_or_none

LOSSES = ("linear", "soft_l1", "huber", "cauchy")
DEFICIENT = ("refuse", "fix")


def _rho_prime(loss: str, z: np.ndarray) -> np.ndarray:
    """rho'(z) of scipy's losses, z = (r / C)^2: the weight of each residual in the normal equations."""
    if loss == "linear":
        return np.ones_like(z)
    if loss == "soft_l1":
        return 1.0 / np.sqrt(1.0 + z)
    if loss == "huber":
        return np.where(z <= 1.0, 1.0, 1.0 / np.sqrt(np.maximum(z, 1.0)))
    return 1.0 / (1.0 + z)  # cauchy


def _robust_sigma(r: np.ndarray) -> float:
    """1.4826 times the median absolute residual: the noise's standard deviation, robustly."""
    return float(1.4826 * np.median(np.abs(r))) if r.size else 0.0


@dataclass(frozen=True)
class Parameter:
    """One fitted column: ``name``, ``unit`` (``"m"``, ``"rad"`` or ``"1"``), ``value`` (the
    fitted deviation from the starting robot, or the frame/plane value), ``std_error`` (one
    standard deviation, same unit) and ``start`` (the starting value)."""

    name: str
    unit: str
    value: float
    std_error: float
    start: float = 0.0


@dataclass(frozen=True)
class Residuals:
    """Residuals at some parameters: ``values`` (m_res,) m (model minus measurement), and per
    point ``per_point`` (N,) m (the size |r| of each point's residual) with ``rows`` naming them."""

    values: np.ndarray
    per_point: np.ndarray
    rows: tuple[str, ...]

    @property
    def rms(self) -> float:
        """sqrt(mean(per_point^2)), m."""
        return float(np.sqrt(np.mean(self.per_point ** 2)))

    @property
    def max(self) -> float:
        """The largest per-point residual, m."""
        return float(np.max(self.per_point))

    @property
    def worst(self) -> str:
        """The row of the largest residual."""
        return self.rows[int(np.argmax(self.per_point))]


@dataclass
class Calibration:
    """The result of :func:`calibrate`.

    ``robot``: the calibrated robot (:class:`~clavel.Delta`, nominal the starting robot's);
    ``start``: the starting robot; ``parameters``: the fitted columns (:class:`Parameter`,
    deviations from the starting robot with standard errors); ``frame``: the data kind's own
    parameters (the frame x = R p + t, the bed plane), also :class:`Parameter`;
    ``covariance``: of the columns, SI units, (m, m); ``before``/``after``:
    :class:`Residuals` at the start and at the fit; ``sigma``: the noise's standard deviation
    used for the error bars (m; estimated from the residuals unless given); ``outliers``: the
    rows whose residual exceeds 4 sigma (per component); ``gauges``: the gauge freedoms removed
    (sentences); ``fixed``: the undetermined combinations held at their starting values (with
    ``deficient="fix"``); ``identifiability``: :class:`~clavel.calibration.identifiability.Identifiability`
    at the solution; ``kind``, ``loss``, ``f_scale``, ``nfev``, ``message``: how it was solved.
    """

    robot: Delta
    start: Delta
    parameter_set: ParameterSet
    parameters: list[Parameter]
    frame: list[Parameter]
    covariance: np.ndarray
    before: Residuals
    after: Residuals
    sigma: float
    outliers: list[str]
    gauges: list[str]
    fixed: list[str]
    identifiability: Identifiability
    kind: str
    loss: str
    f_scale: Optional[float]
    nfev: int
    message: str
    deviations: np.ndarray
    _problem: "_Problem" = field(repr=False, default=None)  # type: ignore[assignment]

    def parameter(self, name: str) -> Parameter:
        """The fitted column or frame parameter called ``name``."""
        for p in self.parameters + self.frame:
            if p.name == name:
                return p
        raise KeyError(name)

    def robot_toml(self, units: Sequence[str] = ("mm", "deg"), name: Optional[str] = None, *,
                   shoulder_height: Optional[float] = None) -> str:
        """The calibrated robot as a robot file (docs/ROBOT-FILES.md), text; with
        ``shoulder_height`` (m, the shoulders' height above the bed of a firmware's frame) its
        ``[firmware] shoulder_height``, so that the bed-frame commands need no option."""
        from .writer import dumps_calibrated

        return dumps_calibrated(self.robot, units=units, name=name, comment=self.summary_lines()[:3],
                                shoulder_height=shoulder_height)

    def klipper(self, *, shoulder_height_mm: Optional[float] = None,
                position_endstop_mm: Optional[Sequence[float]] = None) -> KlipperSettings:
        """The Klipper settings of the calibrated robot and what Klipper cannot express
        (:func:`clavel.calibration.klipper.klipper_settings`)."""
        return klipper_settings(self, shoulder_height_mm=shoulder_height_mm, position_endstop_mm=position_endstop_mm)

    def suggest(self, k: int = 5, candidates: Optional[np.ndarray] = None) -> "Suggestion":
        """Where to measure next: :func:`suggest_measurements` at this result."""
        return suggest_measurements(self, k=k, candidates=candidates)

    @property
    def frame_rotation_start(self) -> Optional[np.ndarray]:
        """For positions in an unknown frame: the starting rotation R0 (3, 3) of x = R p + t (a
        Kabsch alignment of the starting robot's positions to the measured ones); else None.
        The fitted rotation is R = Exp(rho) R0, rho the ``frame.rotation.*`` parameters."""
        res = self._problem.res if self._problem is not None else None
        if isinstance(res, PositionsModel) and res.unknown:
            return np.array(res.r0)
        return None

    @property
    def frame_rotation(self) -> Optional[np.ndarray]:
        """For positions in an unknown frame: the fitted rotation R (3, 3) of x = R p + t; else None."""
        r0 = self.frame_rotation_start
        if r0 is None:
            return None
        rho = np.array([p.value for p in self.frame if p.name.startswith("frame.rotation.")])
        return np.asarray(exp_so3(rho) @ r0)

    def notes(self) -> list[str]:
        """What the numbers mean, in plain words: conditional error bars, what probe data cannot
        improve."""
        out = []
        if self.fixed:
            out.append(f"the standard errors are conditional on the {len(self.fixed)} held combination(s) "
                       f"being exactly at their starting values: if those are off, the fitted values are "
                       f"off too, by more than their error bars say")
        if self.kind == "probe":
            out.append("probe heights fix the bed plane as the firmware sees it (the height and tilt of the "
                       "printing surface); they cannot improve the robot's scale away from the bed: heights "
                       "well above it are no better than before; measure a printed test object or use a "
                       "tracker for that")
        return out

    def summary_lines(self) -> list[str]:
        mm = 1e3
        lines = [f"calibration from {len(self.after.per_point)} {self.kind} points, {len(self.parameters)} parameters, "
                 f"loss {self.loss}",
                 f"residual RMS {mm * self.before.rms:.4g} mm before, {mm * self.after.rms:.4g} mm after "
                 f"(max {mm * self.before.max:.4g} -> {mm * self.after.max:.4g} mm)",
                 f"noise sigma {mm * self.sigma:.3g} mm; condition number {self.identifiability.condition:.3g}"]
        return lines

    def summary(self) -> str:
        """A readable summary: residuals, the parameters with their error bars (mm, degrees),
        the gauges removed, the combinations fixed, the outliers."""
        out = self.summary_lines()
        out.append("")
        out.append(f"{'parameter':<34}{'start':>14}{'fitted':>14}{'std error':>12}  unit")
        for p in self.parameters + self.frame:
            f = 1e3 if p.unit == "m" else (180.0 / math.pi if p.unit == "rad" else 1.0)
            u = {"m": "mm", "rad": "deg", "1": ""}[p.unit]
            base = _absolute(self.start, p.name)
            start = (base if base is not None else p.start) * f
            value = (p.value + (base or 0.0)) * f
            out.append(f"{p.name:<34}{start:>14.6f}{value:>14.6f}{p.std_error * f:>12.6f}  {u}")
        if self.gauges:
            out.append("")
            out.append("gauge freedoms removed (the robot nearest the starting one is returned):")
            out += [f"  {g}" for g in self.gauges]
        r0, rot = self.frame_rotation_start, self.frame_rotation
        if r0 is not None and rot is not None:
            out.append("")
            out.append("instrument frame x = R p + t: starting rotation R0 (aligning the starting robot's "
                       "positions) and fitted R = Exp(rho) R0:")
            for a, b in zip(r0, rot):
                out.append("  [" + " ".join(f"{v:>10.6f}" for v in a) + "]    [" + " ".join(f"{v:>10.6f}" for v in b) + "]")
        if self.fixed:
            out.append("")
            out.append("undetermined by these data, held at their starting values:")
            out += [f"  {g}" for g in self.fixed]
        for note in self.notes():
            out.append("")
            out.append(f"note: {note}")
        if self.outliers:
            out.append("")
            out.append(f"outliers (residual over 4 sigma): {len(self.outliers)}: {', '.join(self.outliers[:10])}"
                       + (" ..." if len(self.outliers) > 10 else ""))
        return "\n".join(out) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """The result as plain data (SI units), for JSON."""
        def par(p: Parameter) -> dict[str, Any]:
            base = _absolute(self.start, p.name)
            d: dict[str, Any] = {"name": p.name, "unit": p.unit, "deviation": p.value, "std_error": p.std_error}
            if base is not None:
                d["start"], d["value"] = base, base + p.value
            return d

        return {
            "kind": self.kind, "loss": self.loss, "f_scale": self.f_scale, "points": len(self.after.per_point),
            "parameters": [par(p) for p in self.parameters], "frame": [par(p) for p in self.frame],
            "residuals_m": {"before": {"rms": self.before.rms, "max": self.before.max},
                            "after": {"rms": self.after.rms, "max": self.after.max},
                            "per_point_before": self.before.per_point.tolist(),
                            "per_point_after": self.after.per_point.tolist(), "rows": list(self.after.rows)},
            "sigma_m": self.sigma, "outliers": self.outliers, "gauges": self.gauges, "fixed": self.fixed,
            "condition": self.identifiability.condition, "nfev": self.nfev, "message": self.message,
            "standard_errors": "conditional on the held combinations" if self.fixed else "unconditional",
            "notes": self.notes(),
            "frame_rotation_start": None if (r0 := self.frame_rotation_start) is None else r0.tolist(),
            "frame_rotation": None if (rot := self.frame_rotation) is None else rot.tolist(),
        }


def _absolute(start: Delta, name: str) -> Optional[float]:
    """The starting robot's value of a column that is a length (upper arm, forearm), else None."""
    if name.startswith("leg") and name.endswith((".upper_arm", ".forearm")):
        leg = start.legs[int(name[3]) - 1]
        return leg.upper_arm if name.endswith("upper_arm") else leg.forearm
    return None


class _Problem:
    """The scaled, gauge-free least-squares problem: unknowns v, with the scaled columns and
    kind parameters u = T v (T orthonormal, (m + n_f, n_v)), z = s_z u[:m], f = f0 + s_f u[m:]."""

    def __init__(self, start: Delta, data: Data, pset: ParameterSet, commanded_by: Optional[Delta]) -> None:
        self.start, self.data, self.pset = start, data, pset
        self.commanded_by = start if commanded_by is None else commanded_by
        self.model = RobotModel(start)
        self.res: ResidualModel = residual_model(data, start, commanded_by)
        length = start.upper_arm
        self.s_z = scales(pset.names, length)
        self.s_f = self.res.f_scales(length)
        self.m, self.nf = len(pset), len(self.res.names)
        elem = scales(ELEMENTARY, length)
        Z, self.gauges = _gauge.gauge_directions(self.model, pset, self.s_z, elem, self.res.base_free,
                                                 self.res.base_note)
        Nz = _gauge.orthogonal_complement(Z, self.m)
        self.T_gauge = np.zeros((self.m + self.nf, Nz.shape[1] + self.nf))
        self.T_gauge[:self.m, :Nz.shape[1]] = Nz
        self.T_gauge[self.m:, Nz.shape[1]:] = np.eye(self.nf)
        self.T = self.T_gauge
        self.names = tuple(pset.names) + tuple(self.res.names)
        #: (v's bytes, evaluate's result at v) of the last evaluation.
        self._cache: tuple[Optional[bytes], Optional[tuple[Evaluation, Optional[np.ndarray]]]] = (None, None)

    def unpack(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(z (m,), f (n_f,), dev (36,)) of v, SI units."""
        u = self.T @ v
        z = self.s_z * u[:self.m]
        f = self.res.f0 + self.s_f * u[self.m:]
        return z, f, self.pset.matrix @ z

    @overload
    def evaluate(self, v: np.ndarray, jac: Literal[True] = ...) -> tuple[Evaluation, np.ndarray]: ...

    @overload
    def evaluate(self, v: np.ndarray, jac: bool) -> tuple[Evaluation, Optional[np.ndarray]]: ...

    def evaluate(self, v: np.ndarray, jac: bool = True) -> tuple[Evaluation, Optional[np.ndarray]]:
        """(the residual model's evaluation, J_u or None without ``jac``) at v; with ``jac`` the
        Jacobian is always there."""
        key = v.tobytes()
        cached_key, cached = self._cache
        if cached_key == key and cached is not None and (cached[1] is not None or not jac):
            return cached
        z, f, dev = self.unpack(v)
        robot = robot_or_none(self.model, dev)
        ev = self.res.evaluate(self.model, robot, dev, f, jac=jac)
        J_u = None
        if jac:
            J_u = np.concatenate([(ev.jac_dev @ self.pset.matrix) * self.s_z, ev.jac_f * self.s_f], axis=1)
        out = (ev, J_u)
        self._cache = (key, out)
        return out

    def residuals(self, v: np.ndarray) -> np.ndarray:
        return self.evaluate(v, jac=False)[0].r

    def jacobian(self, v: np.ndarray) -> np.ndarray:
        return self.evaluate(v, jac=True)[1] @ self.T

    def fix(self, directions_v: np.ndarray) -> None:
        """Removes the directions (k, n_v) of the current v coordinates from the unknowns."""
        keep = _gauge.orthogonal_complement(np.asarray(directions_v).T, self.T.shape[1])
        self.T = self.T @ keep

    def residual_summary(self, ev: Evaluation) -> Residuals:
        return Residuals(ev.r.copy(), self.res.per_point(ev.r), self.data.rows)


def _identifiability(problem: _Problem, J_u: np.ndarray, T: np.ndarray, rcond: float) -> Identifiability:
    return analyse(1e3 * (J_u @ T), T, problem.names, rcond)  # mm of residual per scaled unit


def _check_points(problem: _Problem) -> None:
    n_res = len(problem.data) * problem.data.residuals_per_point
    n_unknown = problem.T.shape[1]
    if n_res < n_unknown:
        raise IdentifiabilityError(
            f"too few points: {len(problem.data)} {problem.data.kind} points give {n_res} residuals for "
            f"{n_unknown} unknowns ({problem.m} parameters, {problem.nf} of the {problem.data.kind} data's own, "
            f"less {problem.m + problem.nf - n_unknown} gauge freedoms); measure at least "
            f"{math.ceil(n_unknown / problem.data.residuals_per_point)} points, better three times as many",
            [f"{n_unknown - n_res} of the parameters"])


#: The largest residual, in reaches of the robot, a measurement may have at the start of a fit: a
#: point a million reaches away (1e300 m) is not a measurement of this robot, and its square
#: overflows in the fit (scipy's raw ValueError before). A unit mistake (mm read as m) is 1000.
MAX_RESIDUAL_REACHES = 1e6


def _check_residuals(problem: "_Problem", r: np.ndarray, robot: Delta) -> None:
    """Refuses, naming the row, a starting residual that is not finite or beyond
    :data:`MAX_RESIDUAL_REACHES` reaches of ``robot``."""
    k = problem.data.residuals_per_point
    per_point = np.abs(np.asarray(r, dtype=float)).reshape(-1, k)
    limit = MAX_RESIDUAL_REACHES * robot.reach
    with np.errstate(invalid="ignore"):
        bad = ~(np.isfinite(per_point) & (per_point <= limit)).all(axis=1)
    if bad.any():
        j = int(np.flatnonzero(bad)[0])
        worst = float(np.max(per_point[j]))
        raise InputError(f"{problem.data.rows[j]}: a residual of {worst:.3g} m at the starting robot, more than "
                         f"{MAX_RESIDUAL_REACHES:g} times its reach ({robot.reach:.3g} m): check this measurement "
                         f"and its units")


def _solve(problem: "_Problem", v0: np.ndarray, loss: str, f_scale: Optional[float], max_nfev: Optional[int],
           r0: np.ndarray) -> tuple[np.ndarray, int, str, Optional[float]]:
    """Runs least_squares from v0; for a robust loss without f_scale, C = 1.5 robust sigma of the
    residuals, refined over up to five rounds. Returns (v, nfev, message, C)."""
    n_v = len(v0)
    if n_v == 0:  # every parameter fixed: the robust scale is still the residuals' (None before: a TypeError)
        scale = f_scale if loss == "linear" or f_scale is not None else max(1.5 * _robust_sigma(r0), 1e-9)
        return v0, 0, "nothing to fit", scale

    def run(v_start: np.ndarray, scale: Optional[float]) -> Any:  # scipy's OptimizeResult
        robust = {} if loss == "linear" else {"loss": loss, "f_scale": scale}
        return _least_squares(problem.residuals, v_start, problem.jacobian, max_nfev, **robust)

    if loss == "linear" or f_scale is not None:
        sol = run(v0, f_scale)
        return sol.x, int(sol.nfev), str(sol.message), f_scale
    scale = max(1.5 * _robust_sigma(r0), 1e-9)
    x, nfev = v0, 0
    for _ in range(5):
        sol = run(x, scale)
        x, nfev = sol.x, nfev + sol.nfev
        new = max(1.5 * _robust_sigma(problem.residuals(x)), 1e-9)
        done = abs(new - scale) <= 0.1 * scale
        scale = new
        if done:
            break
    sol = run(x, scale)
    return sol.x, int(nfev + sol.nfev), str(sol.message), scale


#: The damped solve's damping, relative to the largest singular value of the starting
#: identification Jacobian (see :func:`_damped_solve`).
DAMPING = 1e-3


def _damped_solve(problem: "_Problem", J0: np.ndarray, max_nfev: Optional[int]) -> tuple[np.ndarray, int]:
    """The solution (and its evaluation count) of the least-squares problem with a prior that
    keeps v near 0 (the starting robot): residuals [r(v), lambda v], lambda = DAMPING times the
    largest singular value of the starting Jacobian J0 T (a Levenberg-Marquardt damping held
    fixed). A combination the data see with singular value s_k >> lambda moves where the data
    say (biased by (lambda / s_k)^2, i.e. not at all); one with s_k << lambda stays near its
    starting value instead of wandering. The weak combinations are found there; the reported fit
    is always undamped."""
    n_v = problem.T.shape[1]
    if n_v == 0:  # every combination held: nothing to damp
        return np.zeros(0), 0
    K0 = J0 @ problem.T
    lam = DAMPING * max(float(np.linalg.norm(K0, 2)) if K0.size else 0.0, 1e-300)
    eye = lam * np.eye(n_v)
    sol = _least_squares(lambda v: np.concatenate([problem.residuals(v), lam * v]), np.zeros(n_v),
                         lambda v: np.vstack([problem.jacobian(v), eye]), max_nfev)
    return np.asarray(sol.x), int(sol.nfev)


def _least_squares(fun: Any, v0: np.ndarray, jac: Any, max_nfev: Optional[int], **robust: Any) -> Any:
    """scipy.optimize.least_squares with the fit's settings (trust-region reflective, tolerances
    1e-12, 100 evaluations per unknown unless ``max_nfev``); scipy's own ValueError (non-finite
    residuals or Jacobian during the fit) becomes an InputError."""
    from scipy.optimize import least_squares

    try:
        return least_squares(fun, v0, jac=jac, method="trf", x_scale=1.0, max_nfev=max_nfev or 100 * max(len(v0), 1),
                             xtol=1e-12, ftol=1e-12, gtol=1e-12, **robust)
    except ValueError as e:
        raise InputError(f"the fit failed: {e} (the measurements may be of another robot, or hold values "
                         f"far outside its reach)") from None


def _outlier_hint(r: np.ndarray, sigma: float, loss: str) -> str:
    n = int((np.abs(r) > 4.0 * sigma).sum()) if math.isfinite(sigma) else 0
    if n == 0 or loss != "linear":
        return ""
    return (f". {n} residuals exceed 4 sigma: if they are outliers, a robust loss (loss='soft_l1', --loss soft_l1) "
            f"keeps them from spoiling the fit")


def _weak(problem: "_Problem", K: np.ndarray, sigma: float,
          resolution: float) -> tuple[np.ndarray, list[str], list[float]]:
    """The combinations (rows over v, their names, their standard errors in scaled units) whose
    standard error sigma / s_k exceeds ``resolution`` (m, as a scaled length)."""
    if K.shape[1] == 0 or not math.isfinite(sigma):
        return np.zeros((0, K.shape[1])), [], []
    _, s, vt = np.linalg.svd(K, full_matrices=K.shape[0] < K.shape[1])
    s_full = np.zeros(K.shape[1])
    s_full[:len(s)] = s
    with np.errstate(divide="ignore"):
        se = np.where(s_full > 0, sigma / np.maximum(s_full, 1e-300), np.inf) * 1e-3  # scaled units -> m-equivalent
    bad = np.flatnonzero(se > resolution)[::-1]  # the weakest first
    names = [name_combination(problem.T @ v, problem.names) for v in vt[bad]]
    return vt[bad], names, list(se[bad])


def calibrate(robot: Delta, data: Data, parameters: Union[str, Sequence[str], ParameterSet] = "full", *,
              loss: str = "linear", f_scale: Optional[float] = None, commanded_by: Optional[Delta] = None,
              deficient: str = "refuse", rcond: float = DEFAULT_RCOND, resolution: float = DEFAULT_RESOLUTION,
              sigma: Optional[float] = None, max_nfev: Optional[int] = None) -> Calibration:
    """Identifies the as-built parameters of ``robot`` from measurements.

    Parameters
    ----------
    robot : Delta
        The starting robot (the ideal one, or any prior as-built robot); the fitted parameters
        are deviations from its legs.
    data : Positions, Probes or Distances
        The measurements (:mod:`clavel.calibration.data`; :func:`~clavel.calibration.read_csv`).
    parameters : str or list
        ``"encoder"``, ``"klipper"``, ``"full"``, or explicit names
        (:mod:`clavel.calibration.parameters`).
    loss : str
        ``"linear"`` (least squares), or a robust loss ``"soft_l1"``, ``"huber"``, ``"cauchy"``
        (scipy.optimize.least_squares).
    f_scale : float, optional
        The robust loss's scale C (m): residuals beyond it count less. By default C = 1.5 times
        the residuals' robust standard deviation (1.4826 median |r|), refined over up to five
        rounds as the fit improves.
    commanded_by : Delta, optional
        The robot whose inverse kinematics commanded the positions of probe and distance data
        (default: ``robot``: the firmware's model when the data were taken).
    deficient : str
        What to do with combinations the data cannot determine (singular value below
        ``rcond`` times the largest): ``"refuse"`` raises
        :class:`~clavel.calibration.IdentifiabilityError` naming them; ``"fix"`` holds them at
        their starting values and says so in ``Calibration.fixed``.
    sigma : float, optional
        The measurement noise's standard deviation (m) for the error bars; by default estimated
        from the residuals.

    Returns
    -------
    Calibration
    """
    if not isinstance(robot, Delta):
        raise InputError(f"robot must be a clavel.Delta, got {type(robot).__name__}")
    if loss not in LOSSES:
        raise InputError(f"loss must be one of {', '.join(LOSSES)}, got {loss!r}")
    if deficient not in DEFICIENT:
        raise InputError(f"deficient must be 'refuse' or 'fix', got {deficient!r}")
    if f_scale is not None and not (math.isfinite(f_scale) and f_scale > 0):
        raise InputError(f"f_scale must be a positive length (m), got {f_scale!r}")
    if not (isinstance(resolution, (int, float)) and resolution > 0):
        raise InputError(f"resolution must be a positive length (m), got {resolution!r}")
    if sigma is not None and not (math.isfinite(sigma) and sigma > 0):
        raise InputError(f"sigma must be a positive length (m), got {sigma!r}")
    pset = parameter_set(parameters)
    problem = _Problem(robot, data, pset, commanded_by)
    _check_points(problem)
    n_v = problem.T.shape[1]
    v0 = np.zeros(n_v)
    ev0, J0 = problem.evaluate(v0)
    if ev0.failed.any():
        k = int(np.flatnonzero(ev0.failed)[0])
        raise InputError(f"{data.rows[k]}: the starting robot has no direct kinematics at these angles")
    _check_residuals(problem, ev0.r, robot)
    before = problem.residual_summary(ev0)
    ident0 = _identifiability(problem, J0, problem.T, rcond)
    fixed: list[str] = []
    if not ident0.ok:
        listed = "; ".join(ident0.undetermined)
        if deficient == "refuse":
            raise IdentifiabilityError(
                f"these {len(data)} {data.kind} points cannot determine {len(ident0.undetermined)} "
                f"combination(s) of the parameters: {listed}. Measure where the suggestions point "
                f"(clavel calibrate --suggest), fit fewer parameters, or hold these at their starting "
                f"values (deficient='fix', --deficient fix)", ident0.undetermined)
        K0 = J0 @ problem.T
        _, s, vt = np.linalg.svd(K0, full_matrices=K0.shape[0] < n_v)
        s_full = np.zeros(n_v)
        s_full[:len(s)] = s
        problem.fix(vt[s_full <= rcond * s_full.max()])
        fixed = list(ident0.undetermined)
        n_v = problem.T.shape[1]
        v0 = np.zeros(n_v)

    try:
        return _fit(problem, robot, data, pset, loss, f_scale, max_nfev, deficient, rcond, resolution, sigma,
                    v0, ev0, J0, before, fixed)
    except np.linalg.LinAlgError as e:  # a singular system met on the way: a named error, not numpy's
        raise IdentifiabilityError(
            f"the fit of {len(data)} {data.kind} points met a singular system ({e}): the data cannot carry "
            f"this parameter set from the starting robot; fit fewer parameters or measure where the "
            f"suggestions point (clavel calibrate --suggest)", [str(e)]) from None


def _fit(problem: _Problem, robot: Delta, data: Data, pset: ParameterSet, loss: str, f_scale: Optional[float],
         max_nfev: Optional[int], deficient: str, rcond: float, resolution: float, sigma: Optional[float],
         v0: np.ndarray, ev0: Evaluation, J0: np.ndarray, before: Residuals, fixed: list[str]) -> Calibration:
    """The solve, the rounds that hold weak combinations, and the statistics (see calibrate).

    Globalisation: every re-solve starts from the starting robot (v = 0), never from the
    previous solution (which the weak combinations may have carried far off); and when the first
    solve ends at a robot that cannot reach the data (its direct kinematics fails), the weak
    combinations are found at a damped solution (:func:`_damped_solve`) instead and held (or
    named, with ``deficient="refuse"``) before the undamped solve is repeated. With
    ``deficient="fix"`` the first solve is the damped one: the weak combinations are held from
    the start and the undamped solves see only what the data determine."""
    if deficient == "fix":
        # Weak combinations will be held: find them where the damping keeps them near the start
        # (a solve that let them wander would cost most of the evaluations, and could drift off).
        (sol_x, nfev), message, scale_used = _damped_solve(problem, J0, max_nfev), "", f_scale
        damped = True
        if loss != "linear" and f_scale is None:
            scale_used = max(1.5 * _robust_sigma(problem.residuals(sol_x)), 1e-9)
    else:
        sol_x, nfev, message, scale_used = _solve(problem, v0, loss, f_scale, max_nfev, ev0.r)
        damped = False
    polished = False
    rounds = 0
    while True:
        ev, J_u = problem.evaluate(sol_x)
        if ev.failed.any() and not damped:
            # Drifted off: the weak combinations where the data still hold the robot.
            damped = True
            sol_x, more = _damped_solve(problem, J0, max_nfev)
            nfev += more
            ev, J_u = problem.evaluate(sol_x)
        if ev.failed.any():
            k = int(np.flatnonzero(ev.failed)[0])
            raise IdentifiabilityError(
                f"{data.rows[k]}: the fit ends at a robot with no direct kinematics at these angles, even "
                f"held near the starting robot: the data may be of another robot or branch, or the "
                f"starting robot too far from the one measured", [data.rows[k]])
        weights = (_rho_prime(loss, (ev.r / scale_used) ** 2) if loss != "linear" else np.ones_like(ev.r))
        n_v = problem.T.shape[1]
        dof = float(weights.sum()) - n_v
        # The noise: given, or estimated: from the residuals' RMS for least squares, robustly
        # (1.4826 median |r|, corrected for the unknowns) for a robust loss and for the check below.
        robust = _robust_sigma(ev.r) * math.sqrt(len(ev.r) / max(len(ev.r) - n_v, 1))
        if sigma is not None:
            sig = float(sigma)
        elif loss == "linear":
            sig = math.sqrt(float((ev.r ** 2).sum()) / dof) if dof > 0 else float("nan")
        else:
            sig = robust
        # The statistical check: a combination known to no better than `resolution` (one standard
        # error, scaled units) is not determined by these data.
        Jv = J_u @ problem.T
        Kw = np.sqrt(weights)[:, None] * Jv
        sig_check = float(sigma) if sigma is not None else robust
        weak_v, weak_names, weak_se = _weak(problem, Kw, sig_check, resolution)
        if not weak_names or rounds == 3:
            if damped and not polished:
                # The reported fit is undamped: from the damped solution, where nothing is weak.
                polished = True
                sol_x, more, message, scale_used = _solve(problem, sol_x, loss, f_scale, max_nfev, ev0.r)
                nfev += more
                continue
            break
        rounds += 1
        listed = "; ".join(f"{w} (+- {1e3 * e:.3g} mm-equivalent)" for w, e in zip(weak_names, weak_se))
        if deficient == "refuse":
            raise IdentifiabilityError(
                f"these {len(data)} {data.kind} points determine {len(weak_names)} combination(s) of the "
                f"parameters no better than {1e3 * resolution:g} mm (one standard error, noise sigma "
                f"{1e3 * sig_check:.3g} mm): {listed}. Measure where the suggestions point (clavel calibrate "
                f"--suggest), fit fewer parameters, or hold these at their starting values (deficient='fix', "
                f"--deficient fix){_outlier_hint(ev.r, sig_check, loss)}", weak_names)
        keep = _gauge.orthogonal_complement(weak_v.T, problem.T.shape[1])
        problem.T = problem.T @ keep
        fixed += weak_names
        # From the starting robot again: the previous solution may have drifted along what is now held.
        sol_x, more, message, scale_used = _solve(problem, np.zeros(problem.T.shape[1]), loss, f_scale,
                                                  max_nfev, ev0.r)
        nfev += more
        damped = polished = False

    after = problem.residual_summary(ev)
    n_v = problem.T.shape[1]
    JtWJ = Jv.T @ (weights[:, None] * Jv)
    cov_v = sig ** 2 * np.linalg.pinv(JtWJ) if n_v else np.zeros((0, 0))
    cov_u = problem.T @ cov_v @ problem.T.T
    s_all = np.concatenate([problem.s_z, problem.s_f])
    cov_all = cov_u * s_all[:, None] * s_all[None, :]
    z, f, dev = problem.unpack(sol_x)
    se = np.sqrt(np.maximum(np.diag(cov_all), 0.0))
    params = [Parameter(n, u, float(z[j]), float(se[j])) for j, (n, u) in enumerate(zip(pset.names, pset.units))]
    frame = [Parameter(n, u, float(f[j]), float(se[problem.m + j]), float(problem.res.f0[j]))
             for j, (n, u) in enumerate(zip(problem.res.names, problem.res.units))]
    k = data.residuals_per_point
    big = np.abs(ev.r.reshape(-1, k)).max(axis=1) > 4.0 * sig if math.isfinite(sig) else np.zeros(len(data), bool)
    outliers = [data.rows[j] for j in np.flatnonzero(big)]
    ident = _identifiability(problem, J_u, problem.T, rcond)
    calibrated = problem.model.robot(dev, limits=True)
    return Calibration(robot=calibrated, start=robot, parameter_set=pset, parameters=params, frame=frame,
                       covariance=cov_all[:problem.m, :problem.m], before=before, after=after, sigma=sig,
                       outliers=outliers, gauges=list(problem.gauges), fixed=fixed, identifiability=ident,
                       kind=data.kind, loss=loss, f_scale=scale_used, nfev=int(nfev), message=str(message),
                       deviations=dev, _problem=problem)


# -- where to measure next ------------------------------------------------------------------------
@dataclass(frozen=True)
class Suggestion:
    """Poses that would best improve the conditioning, in the order chosen: ``positions`` (k, 3) m
    (for distances, ``second`` holds each pair's other end), ``theta1`` (k, 3) rad (of the
    calibrated robot; for probes and distances, of the commanding robot), ``sigma_min`` (k,)
    the smallest scaled singular value after each addition (mm per mm), ``sigma_min_now``."""

    positions: np.ndarray
    theta1: np.ndarray
    sigma_min: np.ndarray
    sigma_min_now: float
    second: Optional[np.ndarray] = None


#: The most nodes per axis of :func:`candidate_positions`' grid: 100 (10^6 nodes, each analysed).
MAX_GRID_N = 100


def candidate_positions(robot: Delta, n: int = 9, condition_max: float = 5.0) -> np.ndarray:
    """Candidate positions (C, 3) m: a grid of n x n x n over the box of the knee-out workspace
    below the base where the condition number of J_theta^-1 J_p stays within ``condition_max``
    (from a coarse map), kept where it does. ``n`` at most :data:`MAX_GRID_N` (an InputError
    before anything is allocated: ``--grid 100000`` asked for 7 PiB)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 2 <= n <= MAX_GRID_N:
        raise InputError(f"the grid's nodes per axis must be an integer 2..{MAX_GRID_N} (MAX_GRID_N), got {n!r}")
    reach = robot.reach
    g = robot.map_grid((-reach, reach, 25), (-reach, reach, 25), (-reach, 0.0, 25), condition_max=condition_max)
    lo, hi = (np.asarray(b) for b in g.usable_box)
    if not np.all(np.isfinite(lo)):
        lo, hi = (np.asarray(b) for b in g.reachable_box)
    axes = [np.linspace(a, b, n) for a, b in zip(lo, hi)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    an = robot.analyse(pts)
    keep = (an.status == 0) & (an.condition <= condition_max)
    kept: np.ndarray = pts[keep]
    return kept


def suggest_measurements(result: Calibration, k: int = 5, candidates: Optional[np.ndarray] = None) -> Suggestion:
    """The ``k`` poses that would best improve the conditioning of this calibration (greedy
    D-optimal over ``candidates``, positions (C, 3) m; by default :func:`candidate_positions` of
    the calibrated robot; probe candidates are their x, y on the fitted plane, by default those
    within the radius already probed; distance candidates are pairs of them). The coordinates
    are those of the fit's unknowns before any combination was fixed, so the undetermined ones
    are what the suggestions aim at first. The angles of a suggestion are those to record
    (positions: the calibrated robot's; probes and distances: the commanding robot's)."""
    problem: _Problem = result._problem
    z = np.array([p.value for p in result.parameters])
    f = np.array([p.value for p in result.frame])
    u = np.concatenate([z / problem.s_z, (f - problem.res.f0) / problem.s_f]) if problem.nf else z / problem.s_z
    v = problem.T_gauge.T @ u
    T_saved = problem.T
    problem.T = problem.T_gauge
    try:
        J_now = 1e3 * problem.jacobian(v)  # mm of residual per scaled unit, as the identifiability
        F = J_now.T @ J_now
        cand = candidate_positions(result.robot) if candidates is None else np.asarray(candidates, dtype=float)
        data = result._problem.data
        second = None
        trial: Data
        if isinstance(data, Positions):
            theta, status = result.robot.ik(cand, return_status=True)
            cand, theta = cand[status == 0], theta[status == 0]
            trial = Positions(theta, cand, frame=data.frame)
        elif isinstance(data, Probes):
            h, sx, sy = f
            cand = np.unique(np.round(cand[:, :2], 9), axis=0)
            if candidates is None:  # on the bed: within the radius already probed
                radius = np.linalg.norm(data.points[:, :2], axis=1).max()
                cand = cand[np.linalg.norm(cand, axis=1) <= radius * (1 + 1e-9)]
            cand = np.concatenate([cand, (h + sx * cand[:, 0] + sy * cand[:, 1])[:, None]], axis=1)
            theta, status = _commanding(problem).ik(cand, return_status=True)
            cand, theta = cand[status == 0], theta[status == 0]
            trial = Probes(cand)
        else:
            sub = cand[np.linspace(0, len(cand) - 1, min(len(cand), 30)).astype(int)]
            ia, ib = np.triu_indices(len(sub), 1)
            first, second = sub[ia], sub[ib]
            trial = Distances(first, second, np.linalg.norm(first - second, axis=1))
            cand = first
            theta = _commanding(problem).ik(first)
        trial_res = residual_model(trial, problem.start, _commanding(problem))
        if isinstance(data, Positions) and data.frame == "unknown":
            # Positions data have PositionsModel residuals.
            cast(PositionsModel, trial_res).r0 = cast(PositionsModel, problem.res).r0  # the same frame
        ev = trial_res.evaluate(problem.model, result.robot, result.deviations, f)
        J_c = np.concatenate([(ev.jac_dev @ problem.pset.matrix) * problem.s_z, ev.jac_f * problem.s_f], axis=1)
        J_c = 1e3 * (J_c @ problem.T_gauge).reshape(len(cand), data.residuals_per_point, -1)
        ok = ~ev.failed
        idx_ok = np.flatnonzero(ok)
        chosen, s_min = greedy_d_optimal(F, J_c[ok], k)
        picks = idx_ok[chosen]
        now = float(np.sqrt(max(np.linalg.eigvalsh(F)[0], 0.0))) if F.size else 0.0
        return Suggestion(positions=cand[picks], theta1=theta[picks], sigma_min=np.array(s_min), sigma_min_now=now,
                          second=None if second is None else second[picks])
    finally:
        problem.T = T_saved


def _commanding(problem: _Problem) -> Delta:
    return problem.commanded_by
