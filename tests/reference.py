"""An independent numpy model of the rotary Delta robot, for the tests.

Nothing here calls clavel's kinematics: only the robot's dimensions are read. The formulas are
the geometric definitions (PAPER-NOTES, "Symbols" and erratum 1): A_i = R u_i with
u_i = (cos phi_i, sin phi_i, 0), y_i = (-sin phi_i, cos phi_i, 0) the shoulder axis,
B_i = A_i + a (cos theta1_i u_i + sin theta1_i z), C_i = p + r u_i, |C_i - B_i| = b.
"""

from __future__ import annotations

import numpy as np

# Status reasons (clavel.status.Reason), spelled out here so that the tests do not read them
# from the library under test.
TOO_SHORT_ACROSS_Y = 1
TOO_FAR = 2
TOO_CLOSE = 3
WRIST_ON_AXIS = 4
CANNOT_MEET = 5
COLLINEAR = 6
SINGULAR_JACOBIAN = 8
CLOSED_FORM_DEGENERATE = 9

REASON_NAMES = {
    TOO_SHORT_ACROSS_Y: "forearm_too_short_across_y",
    TOO_FAR: "too_far_in_leg_plane",
    TOO_CLOSE: "too_close_in_leg_plane",
    WRIST_ON_AXIS: "wrist_on_shoulder_axis",
    CANNOT_MEET: "forearms_cannot_meet",
    COLLINEAR: "collinear_sphere_centres",
    SINGULAR_JACOBIAN: "singular_jacobian",
    CLOSED_FORM_DEGENERATE: "closed_form_degenerate",
}

EZ = np.array([0.0, 0.0, 1.0])


def dims(robot):
    """(R, r, a, b, phi[3])."""
    return (robot.base_radius, robot.platform_radius, robot.upper_arm, robot.forearm,
            np.asarray(robot.leg_angles, dtype=float))


def axes(robot):
    """u (3 legs, 3) and y (3 legs, 3): each leg's radial axis x_i and shoulder axis y_i."""
    phi = dims(robot)[4]
    u = np.stack([np.cos(phi), np.sin(phi), np.zeros(3)], axis=-1)
    y = np.stack([-np.sin(phi), np.cos(phi), np.zeros(3)], axis=-1)
    return u, y


def wrap(angle):
    """Angles wrapped to (-pi, pi]."""
    return np.angle(np.exp(1j * np.asarray(angle)))


def angle_diff(x, y):
    """|x - y| modulo 2 pi, elementwise."""
    return np.abs(wrap(np.asarray(x) - np.asarray(y)))


def wrist_leg_frame(robot, p):
    """C_i - A_i = p + (r - R) u_i in leg i's frame (x_i, y_i, z): shape (..., 3 legs, 3)."""
    R, r, *_ = dims(robot)
    u, y = axes(robot)
    p = np.asarray(p, dtype=float)[..., None, :]
    x = np.sum(p * u, -1) + r - R
    return np.stack([x, np.sum(p * y, -1), np.broadcast_to(p[..., 2], x.shape)], axis=-1)


def elbows(robot, theta1):
    """B_i, shape (..., 3 legs, 3)."""
    R, r, a, b, _ = dims(robot)
    u, _ = axes(robot)
    t = np.asarray(theta1, dtype=float)[..., None]
    return (R + a * np.cos(t)) * u + a * np.sin(t) * EZ


def platform_joints(robot, p):
    """C_i = p + r u_i, shape (..., 3 legs, 3)."""
    u, _ = axes(robot)
    return np.asarray(p, dtype=float)[..., None, :] + robot.platform_radius * u


def forearm_vectors(robot, theta1, p):
    """C_i - B_i, shape (..., 3 legs, 3)."""
    return platform_joints(robot, p) - elbows(robot, theta1)


def loop_residual(robot, theta1, p):
    """| |C_i - B_i| - b |, shape (..., 3): zero when theta1 and p close the loops."""
    return np.abs(np.linalg.norm(forearm_vectors(robot, theta1, p), axis=-1) - robot.forearm)


def passive_angles(robot, theta1, p):
    """theta2, theta3 (..., 3) from the definitions: theta3 = angle(forearm, y_i), theta2 = the
    angle from the upper arm to the forearm's projection on the x_i z_i plane."""
    u, y = axes(robot)
    f = forearm_vectors(robot, theta1, p)
    fx, fy, fz = np.sum(f * u, -1), np.sum(f * y, -1), f[..., 2]
    theta3 = np.arctan2(np.hypot(fx, fz), fy)
    theta2 = wrap(np.arctan2(fz, fx) - np.asarray(theta1))
    return theta2, theta3


def position_from_leg(robot, leg, theta1, theta2, theta3):
    """The platform position p at which leg ``leg`` (0-based) has the given angles:
    C_i - A_i = a (cos t1, 0, sin t1) + b (sin t3 cos(t1 + t2), cos t3, sin t3 sin(t1 + t2)) in
    the leg frame; p = A_i + (C_i - A_i) - r u_i. Broadcasts over the angles."""
    R, r, a, b, _ = dims(robot)
    u, y = axes(robot)
    t1, t2, t3 = (np.asarray(t, dtype=float) for t in (theta1, theta2, theta3))
    wx = a * np.cos(t1) + b * np.sin(t3) * np.cos(t1 + t2)
    wy = b * np.cos(t3)
    wz = a * np.sin(t1) + b * np.sin(t3) * np.sin(t1 + t2)
    return ((R - r + wx)[..., None] * u[leg] + wy[..., None] * y[leg] + wz[..., None] * EZ)


def ik_leg(robot, leg, p, knee_in=False):
    """theta1 of one leg at p by the elbow-circle construction (NaN where unreachable):
    the elbow lies on the circle of radius a about the shoulder in the x_i z_i plane and at
    distance rho = sqrt(b^2 - y^2) from the wrist's projection."""
    a, b = robot.upper_arm, robot.forearm
    w = wrist_leg_frame(robot, p)[..., leg, :]
    x, yy, z = w[..., 0], w[..., 1], w[..., 2]
    with np.errstate(invalid="ignore"):
        rho2 = b * b - yy * yy
        d2 = x * x + z * z
        d = np.sqrt(d2)
        # Angle at the shoulder between the wrist direction and the elbow (law of cosines).
        cosg = (a * a + d2 - rho2) / (2 * a * d)
        g = np.arccos(cosg)
        base = np.arctan2(z, x)
        # Knee out: the elbow on the side of W x E > 0 (see test_branches_are_knees).
        return wrap(base - g if knee_in else base + g)


def ik_failure(robot, p):
    """The first failing leg (1-based, 0 if none) and reason of the inverse kinematics at p, and
    the relative margin to the nearest reach boundary (to discard ambiguous samples)."""
    a, b = robot.upper_arm, robot.forearm
    w = wrist_leg_frame(robot, p)
    x, yy, z = w[..., 0], w[..., 1], w[..., 2]
    with np.errstate(invalid="ignore"):
        rho = np.sqrt(np.maximum(b * b - yy * yy, 0.0))
        d = np.hypot(x, z)
        code = np.where(np.abs(yy) > b, TOO_SHORT_ACROSS_Y,
                        np.where(d > a + rho, TOO_FAR, np.where(d < np.abs(a - rho), TOO_CLOSE, 0)))
        margin = np.minimum(np.abs(np.abs(yy) - b) / b,
                            np.minimum(np.abs(d - (a + rho)), np.abs(d - np.abs(a - rho))) / (a + b))
    bad = code != 0
    first = np.where(bad.any(-1), np.argmax(bad, axis=-1), -1)
    reason = np.where(first >= 0, np.take_along_axis(code, np.maximum(first, 0)[..., None], -1)[..., 0], 0)
    # The margin that decides: the first failing leg's, or the smallest of all if none fails.
    m = np.where(first >= 0, np.take_along_axis(margin, np.maximum(first, 0)[..., None], -1)[..., 0],
                 margin.min(-1))
    return first + 1, reason, m


def sphere_intersection(centres, radii):
    """Both common points of three spheres (centres (..., 3, 3), radii (..., 3)), lower and
    upper along the upward normal of the centres' plane, by trilateration in the frame of the
    centres (ex along S2 - S1, ey in the plane, ez = ex x ey with ez_z >= 0). NaN where they do
    not meet."""
    centres = np.asarray(centres, dtype=float)
    radii = np.broadcast_to(np.asarray(radii, dtype=float), centres.shape[:-1])
    s1, s2, s3 = centres[..., 0, :], centres[..., 1, :], centres[..., 2, :]
    r1, r2, r3 = radii[..., 0], radii[..., 1], radii[..., 2]
    d = np.linalg.norm(s2 - s1, axis=-1)
    ex = (s2 - s1) / d[..., None]
    i = np.sum(ex * (s3 - s1), -1)
    ey = s3 - s1 - i[..., None] * ex
    j = np.linalg.norm(ey, axis=-1)
    ey = ey / j[..., None]
    ez = np.cross(ex, ey)
    flip = np.where(ez[..., 2] < 0, -1.0, 1.0)[..., None]
    ez = ez * flip
    x = (r1 ** 2 - r2 ** 2 + d ** 2) / (2 * d)
    y = (r1 ** 2 - r3 ** 2 + i ** 2 + j ** 2) / (2 * j) - i * x / j
    with np.errstate(invalid="ignore"):
        h = np.sqrt(r1 ** 2 - x ** 2 - y ** 2)
    c = s1 + x[..., None] * ex + y[..., None] * ey
    return c - h[..., None] * ez, c + h[..., None] * ez


def fk(robot, theta1, assembly="below"):
    """Direct kinematics: the spheres of radius b about S_i = B_i - r u_i meet at p."""
    u, _ = axes(robot)
    centres = elbows(robot, theta1) - robot.platform_radius * u
    below, above = sphere_intersection(centres, robot.forearm)
    return below if assembly == "below" else above


def forearm_dirs(robot, theta1, p):
    """The unit forearm vectors b_hat_i (rows of J_p), (..., 3, 3)."""
    f = forearm_vectors(robot, theta1, p)
    return f / np.linalg.norm(f, axis=-1, keepdims=True)


def tripod_legs(robot, p):
    """c_i = p + (r - R) u_i, (..., 3, 3)."""
    u, _ = axes(robot)
    return np.asarray(p, dtype=float)[..., None, :] + (robot.platform_radius - robot.base_radius) * u


def tripod_position(robot, lengths, assembly="below"):
    """The virtual tripod's platform position: the spheres of radius c_i about (R - r) u_i."""
    u, _ = axes(robot)
    centres = np.broadcast_to((robot.base_radius - robot.platform_radius) * u,
                              np.shape(lengths)[:-1] + (3, 3))
    below, above = sphere_intersection(centres, lengths)
    return below if assembly == "below" else above


def fk_height2(robot, theta1):
    """b^2 - rho^2, rho the circumradius of the sphere centres: >= 0 exactly when the direct
    kinematics has a solution (the squared height of the platform over the centres' plane)."""
    u, _ = axes(robot)
    c = elbows(robot, theta1) - robot.platform_radius * u
    e1, e2 = c[..., 1, :] - c[..., 0, :], c[..., 2, :] - c[..., 0, :]
    n = np.cross(e1, e2)
    rel = (np.sum(e1 * e1, -1)[..., None] * np.cross(e2, n)
           + np.sum(e2 * e2, -1)[..., None] * np.cross(n, e1)) / (2 * np.sum(n * n, -1)[..., None])
    return robot.forearm ** 2 - np.sum(rel * rel, -1)


def certified_ok(robot, p, kappa, mu):
    """What a certified pose promises, by this model: reachable on the knee-out branch (the loops
    closed to 1e-9 m), every leg measure |sin theta2 sin theta3| >= mu, sigma_min(J_p) >= mu and
    the condition number of J_theta^-1 J_p <= kappa. p (N, 3) -> (N,) bool. (For the paper's
    robot without joint limits.)"""
    p = np.asarray(p, float)
    theta1 = np.stack([ik_leg(robot, i, p) for i in range(3)], -1)
    ok = np.all(np.isfinite(theta1), -1)
    t = np.where(ok[:, None], theta1, 0.0)
    u = forearm_dirs(robot, t, p)
    th2, th3 = passive_angles(robot, t, p)
    legm = np.abs(np.sin(th2) * np.sin(th3))
    jt = robot.upper_arm * np.sin(th2) * np.sin(th3)
    with np.errstate(divide="ignore", invalid="ignore"):
        j = u / jt[..., None]
        s = np.linalg.svd(np.where(ok[:, None, None], j, np.eye(3)), compute_uv=False)
        cond = s[:, 0] / s[:, 2]
        su = np.linalg.svd(np.where(ok[:, None, None], u, np.eye(3)), compute_uv=False)[:, 2]
    res = loop_residual(robot, t, p).max(-1)
    return ok & (res < 1e-9) & (legm.min(-1) >= mu) & (su >= mu) & (cond <= kappa)
