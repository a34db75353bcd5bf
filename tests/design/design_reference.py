"""An independent numpy inverse kinematics and condition number for the design tests."""

from __future__ import annotations

import numpy as np


def numpy_theta1(p: np.ndarray, R: float, r: float, a: float, b: float,
                 phis: tuple[float, float, float] = (0.0, 2 * np.pi / 3, 4 * np.pi / 3)) -> np.ndarray:
    """theta1 (N, 3) of the knee-out branch, NaN where a leg cannot reach, written from the
    paper's geometry (docs/CONVENTIONS.md), not from clavel: in leg i's frame (x_i along OA_i, z
    up) the wrist, shifted by the platform radius, is c = (u.p + r - R, v.p, p_z); the elbow
    a (cos t, 0, sin t) is at distance b from it: c_x cos t + c_z sin t = K with
    K = (|c|^2 + a^2 - b^2) / (2a). Knee out: the elbow on the outer side of the line from the
    shoulder to the wrist, c_x sin t - c_z cos t > 0, i.e. t = atan2(c_z, c_x) + acos(K / rho)."""
    p = np.asarray(p, dtype=float)
    out = np.empty(p.shape[:-1] + (3,))
    for i, phi in enumerate(phis):
        u = np.array([np.cos(phi), np.sin(phi)])
        v = np.array([-np.sin(phi), np.cos(phi)])
        cx = p[..., 0] * u[0] + p[..., 1] * u[1] + r - R
        cy = p[..., 0] * v[0] + p[..., 1] * v[1]
        cz = p[..., 2]
        K = (cx ** 2 + cy ** 2 + cz ** 2 + a ** 2 - b ** 2) / (2 * a)
        rho = np.hypot(cx, cz)
        with np.errstate(invalid="ignore"):
            out[..., i] = np.arctan2(cz, cx) + np.arccos(K / rho)
    return out


def numpy_condition(p: np.ndarray, R: float, r: float, a: float, b: float, h: float = 1e-6) -> np.ndarray:
    """The 2-norm condition number of d theta1 / d p (N,) by central finite differences of
    :func:`numpy_theta1` and numpy's SVD; NaN where some neighbour is unreachable."""
    J = np.empty(p.shape[:-1] + (3, 3))
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        J[..., :, k] = (numpy_theta1(p + e, R, r, a, b) - numpy_theta1(p - e, R, r, a, b)) / (2 * h)
    ok = np.isfinite(J).all(axis=(-1, -2))
    c = np.full(p.shape[:-1], np.nan)
    c[ok] = np.linalg.cond(J[ok])
    return c
