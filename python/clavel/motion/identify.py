"""Identification of the dynamic parameters from measured joint motion and torques
(docs/DYNAMICS.md, "Identification").

The rigid-rod model (:mod:`clavel.motion.dynamics`) is linear in 14 combinations of the physical
parameters, its *base parameters* pi: tau = Y(theta, theta_dot, theta_ddot) pi, with the
regressor Y of shape (3 joints, 14) per sample. Per leg i (a_i, b_i the arm and forearm
lengths; alpha_i, gamma_i and c_i of the rods, :meth:`~clavel.motion.DynamicParams.forearm_coefficients`):

* ``I_i`` (kg m^2), the inertia about actuator axis i: upper_arm_inertia + (elbow_mass +
  alpha_i forearm_mass) a_i^2 + gear_ratio^2 (motor_inertia + gearbox_inertia);
* ``K_i`` (kg m), the first moment along the arm: upper_arm_mass com_along + (elbow_mass +
  (1 - c_i) forearm_mass) a_i;
* ``Kn_i`` (kg m), the first moment across the arm (along n_i): upper_arm_mass com_across;
* ``G_i`` (kg), the rods' coupling gamma_i forearm_mass (zero in the two-point model);

and per robot ``Mk`` (kg), the platform's inertial mass (platform + payload + sum beta_i
forearm_mass), and ``Mg`` (kg), the mass whose weight the platform carries (platform + payload +
sum c_i forearm_mass). The individual masses, inertias and the drive inertia cannot be told apart
from torques: only these combinations act (:func:`base_parameters` maps a
:class:`~clavel.motion.DynamicParams` to them). With the ``Y`` row of joint i:

    tau_i = I_i theta_ddot_i - K_i (g . n_i) + Kn_i (g . e_i) + G_i a_i (n_i . a)
            + [J_theta J_p^-T (Mk a - Mg g + sum_j G_j a_j (theta_ddot_j n_j - theta_dot_j^2 e_j))]_i

:func:`identify` solves the least-squares problem (numpy's SVD-based ``lstsq`` on the
column-scaled regressor), with standard errors from the residual variance (or from given
torque noise), and names the combinations the data do not determine (as the kinematic
calibration does, :mod:`clavel.calibration.identifiability`): those are not fitted but reported,
with a hint (more excitation, or ``known=`` values for them).

The data: joint angles, rates and accelerations (rad, rad/s, rad/s^2) and the torques at the arm
joints (N m, the gearbox output, as :func:`~clavel.motion.inverse_dynamics` gives them), each
``(N, 3)``; :func:`read_identification_csv` reads them from a CSV with the columns
``theta_1..3, theta_dot_1..3, theta_ddot_1..3, tau_1..3`` (an optional ``t`` and others are
ignored). Friction is not part of this model: identify from data whose friction has been
compensated, or expect it in the residuals.
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass
from typing import Mapping, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from .._files import read_text
from ..calibration.identifiability import IdentifiabilityError, name_combination
from ..errors import InputError
from ..limits import check_text
from ..robot import DEFAULT_TOLERANCE, ArrayLike, Delta
from .dynamics import _legs, platform_motion
from .params import STANDARD_GRAVITY, DynamicParams

__all__ = ["PARAMETER_NAMES", "FRICTION_NAMES", "PARAMETER_UNITS", "Identification", "IdentifiabilityError", "base_parameters",
           "regressor", "identify", "read_identification_csv", "parse_identification_csv", "CSV_COLUMNS"]

#: The base parameters' names, in the order of the regressor's columns.
PARAMETER_NAMES: tuple[str, ...] = tuple(
    [f"I_{i}" for i in (1, 2, 3)] + [f"K_{i}" for i in (1, 2, 3)] + [f"Kn_{i}" for i in (1, 2, 3)]
    + [f"G_{i}" for i in (1, 2, 3)] + ["Mk", "Mg"])
#: The friction parameters :func:`identify` adds with ``friction=True``: per joint viscous
#: (tau = Fv_i theta1_dot_i) and Coulomb (tau = Fc_i sign(theta1_dot_i)) friction at the arm joint.
FRICTION_NAMES: tuple[str, ...] = tuple([f"Fv_{i}" for i in (1, 2, 3)] + [f"Fc_{i}" for i in (1, 2, 3)])
#: Their units.
PARAMETER_UNITS: dict[str, str] = {**{f"I_{i}": "kg m^2" for i in (1, 2, 3)}, **{f"K_{i}": "kg m" for i in (1, 2, 3)},
                                   **{f"Kn_{i}": "kg m" for i in (1, 2, 3)}, **{f"G_{i}": "kg" for i in (1, 2, 3)},
                                   "Mk": "kg", "Mg": "kg", **{f"Fv_{i}": "N m s" for i in (1, 2, 3)},
                                   **{f"Fc_{i}": "N m" for i in (1, 2, 3)}}
#: The CSV's columns (rad, rad/s, rad/s^2, N m).
CSV_COLUMNS: tuple[str, ...] = tuple(f"{q}_{i}" for q in ("theta", "theta_dot", "theta_ddot", "tau") for i in (1, 2, 3))
#: The default bound on s_k / s_max (of the column-scaled regressor) below which a combination
#: counts as undetermined.
DEFAULT_RCOND = 1e-6


def base_parameters(robot: Delta, params: DynamicParams) -> NDArray[np.float64]:
    """The base parameters pi ``(14,)`` (:data:`PARAMETER_NAMES`, SI) of ``params`` on ``robot``."""
    if not isinstance(params, DynamicParams):
        raise InputError(f"params must be a clavel.motion.DynamicParams, got {params!r}")
    L = _legs(robot)
    return np.concatenate([params.arm_inertia(L.a, L.b), params.arm_moment(L.a), params.arm_moment_across,
                           params.forearm_coupling(L.b),
                           [params.moving_inertial_mass(L.b), params.moving_mass]])


def _gravity(gravity: ArrayLike) -> NDArray[np.float64]:
    given: object = gravity
    g = np.asarray(given, dtype=float) if not isinstance(given, str) else None
    if g is None or g.shape != (3,) or not np.isfinite(g).all():
        raise InputError(f"gravity must be three finite numbers (m/s^2, base frame), got {gravity!r}")
    return g


def regressor(robot: Delta, theta1: ArrayLike, theta1_dot: ArrayLike, theta1_ddot: ArrayLike,
              gravity: ArrayLike = (0.0, 0.0, -STANDARD_GRAVITY), assembly: str = "below", *,
              tol: float = DEFAULT_TOLERANCE) -> tuple[NDArray[np.float64], NDArray[np.uint8]]:
    """The regressor Y ``(N, 3, 14)`` at joint samples ``(N, 3)`` (rad, rad/s, rad/s^2) with
    ``gravity`` (m/s^2, base frame), the platform in ``assembly``: tau = Y pi
    (N m). Returns ``(Y, status (N,))``; failed samples (no assembly, singular) are NaN."""
    g = _gravity(gravity)
    m = platform_motion(robot, theta1, theta1_dot, theta1_ddot, assembly, tol=tol)
    th = np.atleast_2d(np.asarray(m.theta1, dtype=float))
    thd = np.atleast_2d(np.asarray(m.theta1_dot, dtype=float))
    thdd = np.atleast_2d(np.asarray(m.theta1_ddot, dtype=float))
    p = np.atleast_2d(np.asarray(m.p, dtype=float))
    acc = np.atleast_2d(np.asarray(m.a, dtype=float))
    status = np.atleast_1d(np.asarray(m.status, dtype=np.uint8))
    L = _legs(robot)
    n_s = th.shape[0]
    ok = status == 0
    th, thd, thdd, p, acc = (np.where(ok[:, None], x, 0.0) for x in (th, thd, thdd, p, acc))
    ct, st = np.cos(th)[..., None], np.sin(th)[..., None]
    e = ct * L.x + st * L.z                                  # (N, leg, 3)
    n = ct * L.z - st * L.x
    d = p[:, None, :] + L.cA - L.a[:, None] * e              # the forearms, |d_i| = b_i
    jp = d / L.b[:, None]                                    # rows of J_p
    jt = L.a * np.sum(d * n, axis=-1) / L.b                  # diag of J_theta
    # tau_i = J_theta_ii [J_p^-T F]_i: the map of a platform force F to the torques, (N, 3, 3).
    with np.errstate(divide="ignore", invalid="ignore"):
        jp_inv_t = np.linalg.inv(np.where(ok[:, None, None], jp, np.eye(3))).transpose(0, 2, 1)
    force_map = jt[..., None] * jp_inv_t
    Y = np.zeros((n_s, 3, 14))
    legs = np.arange(3)
    Y[:, legs, legs] = thdd                                   # I_i
    Y[:, legs, 3 + legs] = -np.einsum("k,nik->ni", g, n)      # K_i: -(g . n_i)
    Y[:, legs, 6 + legs] = np.einsum("k,nik->ni", g, e)       # Kn_i: g . e_i
    for j in range(3):                                        # G_j
        w = L.a[j] * (thdd[:, j, None] * n[:, j] - thd[:, j, None] ** 2 * e[:, j])
        Y[:, :, 9 + j] = np.einsum("nik,nk->ni", force_map, w)
        Y[:, j, 9 + j] += L.a[j] * np.sum(n[:, j] * acc, axis=-1)
    Y[:, :, 12] = np.einsum("nik,nk->ni", force_map, acc)     # Mk
    Y[:, :, 13] = -np.einsum("nik,k->ni", force_map, g)      # Mg
    Y[~ok] = np.nan
    return Y, status


@dataclass(frozen=True)
class Identification:
    """The result of :func:`identify`.

    ``names`` (the 14 base parameters, :data:`PARAMETER_NAMES`, then with ``friction=True`` the
    six of :data:`FRICTION_NAMES`), ``values`` and ``standard_errors`` ``(P,)`` (SI; a parameter
    given in ``known`` has its value and error 0), ``covariance`` ``(P, P)``; ``fitted``: which were estimated; ``sigma``: the torque noise
    used for the errors (N m, per joint ``(3,)``; estimated from the residuals unless given);
    ``residual_rms`` ``(3,)`` (N m per joint); ``samples`` (the samples used), ``dof`` (rows
    minus fitted parameters); ``singular_values`` of the column-scaled regressor (descending).
    """

    names: tuple[str, ...]
    values: NDArray[np.float64]
    standard_errors: NDArray[np.float64]
    covariance: NDArray[np.float64]
    fitted: NDArray[np.bool_]
    sigma: NDArray[np.float64]
    residual_rms: NDArray[np.float64]
    samples: int
    dof: int
    singular_values: NDArray[np.float64]

    def as_dict(self) -> dict[str, float]:
        """The values by name."""
        return {k: float(v) for k, v in zip(self.names, self.values)}

    def table(self) -> list[tuple[str, float, float, str]]:
        """(name, value, standard error, unit) per parameter."""
        return [(k, float(v), float(s), PARAMETER_UNITS[k]) for k, v, s in zip(self.names, self.values,
                                                                              self.standard_errors)]


def _data(x: ArrayLike, name: str, n: Optional[int]) -> NDArray[np.float64]:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numbers of shape (N, 3), got {type(x).__name__}") from None
    if a.ndim != 2 or a.shape[1] != 3 or (n is not None and a.shape[0] != n):
        want = "(N, 3)" if n is None else f"({n}, 3)"
        raise InputError(f"{name} must have shape {want}, got {a.shape}")
    bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
    if bad.size:
        raise InputError(f"{name} is not finite at sample {int(bad[0])} (of {a.shape[0]})")
    return a


def identify(robot: Delta, theta1: ArrayLike, theta1_dot: ArrayLike, theta1_ddot: ArrayLike, tau: ArrayLike, *,
             gravity: ArrayLike = (0.0, 0.0, -STANDARD_GRAVITY), known: Optional[Mapping[str, float]] = None,
             sigma: Optional[Union[float, Sequence[float]]] = None, assembly: str = "below",
             rcond: float = DEFAULT_RCOND, friction: bool = False) -> Identification:
    """The base parameters by least squares from samples ``(N, 3)`` of the joint motion (rad,
    rad/s, rad/s^2) and the arm torques ``tau`` (N m), with ``gravity`` (m/s^2, base frame).

    ``known``: base parameters held at given values (name -> SI value), e.g. ``{"G_1": 0.0,
    "G_2": 0.0, "G_3": 0.0}`` for the two-point model; ``sigma``: the torque noise (N m, one or
    one per joint) for the standard errors and weights (default: estimated from the residuals,
    per joint); ``rcond``: the bound on s_k / s_max below which a combination is undetermined;
    ``friction``: also fit viscous and Coulomb friction per joint (:data:`FRICTION_NAMES`;
    sign(0) = 0, so samples at rest carry no Coulomb term).
    Raises :class:`~clavel.calibration.identifiability.IdentifiabilityError` naming the
    undetermined combinations, and :class:`~clavel.errors.InputError` for bad data (shapes,
    non-finite values, too few samples, samples without an assembly or at a singularity).
    """
    th = _data(theta1, "theta1", None)
    n_s = th.shape[0]
    thd, thdd, tq = (_data(x, name, n_s) for x, name in ((theta1_dot, "theta1_dot"), (theta1_ddot, "theta1_ddot"),
                                                          (tau, "tau")))
    if not (isinstance(rcond, (int, float)) and not isinstance(rcond, bool) and 0 < rcond < 1):
        raise InputError(f"rcond must be a number in (0, 1), got {rcond!r}")
    all_names = PARAMETER_NAMES + (FRICTION_NAMES if friction else ())
    held = dict(known or {})
    for k, v in held.items():
        if k not in all_names:
            raise InputError(f"known: unknown parameter {k!r}; the parameters are {', '.join(all_names)}")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"known: {k} must be a finite number, got {v!r}")
    Y, status = regressor(robot, th, thd, thdd, gravity, assembly)
    if friction:
        Yf_ = np.zeros((n_s, 3, 6))
        legs = np.arange(3)
        Yf_[:, legs, legs] = thd
        Yf_[:, legs, 3 + legs] = np.sign(thd)
        Y = np.concatenate([Y, Yf_], axis=2)
    bad = np.flatnonzero(status != 0)
    if bad.size:
        from ..status import describe
        raise InputError(f"sample {int(bad[0])} of {n_s} cannot be used: {describe(int(status[bad[0]]))} "
                         f"({bad.size} such samples); remove them")
    fitted = np.array([k not in held for k in all_names])
    pi_known = np.array([float(held.get(k, 0.0)) for k in all_names])
    n_fit = int(fitted.sum())
    rows = 3 * n_s
    if rows <= n_fit:
        raise InputError(f"{n_s} samples give {rows} equations for {n_fit} parameters: give more samples")
    if sigma is None:
        weights = np.ones(3)
    else:
        sigma_given: object = sigma
        try:
            sg = np.broadcast_to(np.asarray(sigma_given, dtype=float), (3,)) if not isinstance(sigma_given, str) \
                else None
        except ValueError:
            sg = None
        if sg is None or not (np.isfinite(sg).all() and (sg > 0).all()):
            raise InputError(f"sigma must be one or three positive numbers (N m), got {sigma!r}")
        weights = 1.0 / sg
    target = tq - np.einsum("nij,j->ni", Y, pi_known)
    Yf = Y[:, :, fitted]
    dof = rows - n_fit
    # Weighted least squares on the column-scaled regressor; without a given sigma, a first pass
    # unweighted, then weighted by each joint's noise as its residuals estimate it.
    passes = 1 if sigma is not None else 2
    for k_pass in range(passes):
        A = (Yf * weights[None, :, None]).reshape(rows, n_fit)
        rhs = (target * weights).reshape(rows)
        scale = np.linalg.norm(A, axis=0)
        scale = np.where(scale > 0, scale, 1.0)
        As = A / scale
        _, s, vt = np.linalg.svd(As, full_matrices=False)
        weak = s <= rcond * s[0]
        if weak.any():
            names = [k for k, f in zip(all_names, fitted) if f]
            words = [name_combination(v / scale, names) for v in vt[weak]]
            raise IdentifiabilityError(
                f"the data do not determine {len(words)} combination(s) of the base parameters: "
                f"{'; '.join(words)}. Excite them (faster, larger and more varied motions) or hold them with "
                f"known values", words)
        x = np.linalg.lstsq(As, rhs, rcond=None)[0] / scale
        resid = target - np.einsum("nij,j->ni", Yf, x)
        if k_pass < passes - 1:
            sig = np.sqrt(np.sum(resid ** 2, axis=0) / (dof / 3))
            weights = 1.0 / np.where(sig > 0, sig, np.finfo(float).tiny)
    cov_fit = (vt.T / s ** 2) @ vt / np.outer(scale, scale)   # (A^T A)^-1 of the weighted problem
    values = pi_known.copy()
    values[fitted] = x
    cov = np.zeros((len(all_names), len(all_names)))
    cov[np.ix_(fitted, fitted)] = cov_fit
    return Identification(names=all_names, values=values, standard_errors=np.sqrt(np.diag(cov)),
                          covariance=cov, fitted=fitted, sigma=1.0 / weights,
                          residual_rms=np.sqrt(np.mean(resid ** 2, axis=0)), samples=n_s, dof=dof,
                          singular_values=s)


# -- the CSV ---------------------------------------------------------------------------------
def parse_identification_csv(text: str, path: str = "<string>") -> tuple[NDArray[np.float64], ...]:
    """``(theta1, theta1_dot, theta1_ddot, tau)``, each ``(N, 3)``, from CSV text with a header
    naming :data:`CSV_COLUMNS` (rad, rad/s, rad/s^2, N m; other columns ignored). Errors name the
    file, the line and the column. The text is held to :mod:`clavel.limits` (its size, lines and
    digits) first, as every reader's is."""
    check_text(text, path, "data")
    reader = csv.reader(io.StringIO(text))
    header: Optional[list[str]] = None
    line = 0
    rows: list[list[float]] = []
    while True:
        try:
            row = next(reader)
        except StopIteration:
            break
        except csv.Error as e:
            raise InputError(f"{path}:{reader.line_num}: malformed CSV: {e}") from None
        line = reader.line_num
        if not row or all(not c.strip() for c in row) or row[0].lstrip().startswith("#"):
            continue
        if header is None:
            header = [c.strip() for c in row]
            missing = [c for c in CSV_COLUMNS if c not in header]
            if missing:
                raise InputError(f"{path}:{line}: the header lacks the column(s) {', '.join(missing)}; it needs "
                                 f"{','.join(CSV_COLUMNS)} (rad, rad/s, rad/s^2, N m)")
            index = [header.index(c) for c in CSV_COLUMNS]
            continue
        if len(row) != len(header):
            raise InputError(f"{path}:{line}: {len(row)} fields, the header has {len(header)}")
        values = []
        for c, j in zip(CSV_COLUMNS, index):
            try:
                v = float(row[j])
            except ValueError:
                raise InputError(f"{path}:{line}: column {c}: not a number: {row[j].strip()!r}") from None
            if not math.isfinite(v):
                raise InputError(f"{path}:{line}: column {c}: not finite: {row[j].strip()!r}")
            values.append(v)
        rows.append(values)
    if header is None:
        raise InputError(f"{path}: no header: the first line must name the columns {','.join(CSV_COLUMNS)}")
    if not rows:
        raise InputError(f"{path}: no samples after the header")
    a = np.array(rows)
    return a[:, 0:3], a[:, 3:6], a[:, 6:9], a[:, 9:12]


def read_identification_csv(path: Union[str, "os.PathLike[str]"]) -> tuple[NDArray[np.float64], ...]:
    """:func:`parse_identification_csv` of a file."""
    try:
        text = read_text(path, kind="data")  # clavel.limits: the size before it is read
    except OSError as e:
        raise InputError(f"{os.fspath(path)}: cannot read: {e.strerror or e}") from None
    return parse_identification_csv(text, os.fspath(path))
