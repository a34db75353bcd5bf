"""An independent checker of clavel's envelope certificates, for the tests.

It reads only the robot's legs (shoulder A_i, actuator axis k_i, zero direction, lengths a_i,
b_i, platform joint c_i), the envelope's table and the certificate's leaves, and re-proves every
leaf with its own interval arithmetic (numpy, every operation rounded outward with
``np.nextafter``), vectorised over all leaves:

1. the leaf's cell (radius, diamond-angle and height ranges) from its column, block and octree
   path, and a box in x, y, z that contains it (corners of the cell's rays, padded);
2. per leg over that box: the wrist w = C_i - A_i in the leg frame (x_i = zero direction,
   y_i = -k_i, z_i = x_i x y_i), rho^2 = b^2 - y^2 > 0, outer = (a + rho)^2 - d^2 > 0,
   inner = d^2 - (a - rho)^2 > 0, the leg measure sqrt(outer inner) / (2ab) >= measure_min,
   the knee-out elbow angle, the forearm's unit vector u_i, the arm's direction e_i and tangent
   t_i, and J_theta_ii^2 = outer inner / (4 b^2);
3. N = U U^T and D^2 = diag(J_theta_ii^2) over the box by the mean-value form about the box's
   centre (the gradients are checked against finite differences in the tests), intersected with
   the direct enclosures;
4. lambda_min(N - mu^2 I) > 0, lambda_min(N - t D^2) > 0 and lambda_min(T D^2 - N) > 0 with
   the leaf's own witnesses t, T (T / t <= condition_max^2), each by Weyl's inequality about the
   midpoint matrix, whose smallest eigenvalue (numpy's eigvalsh, lowered by a margin) is proven
   by Sylvester's criterion in interval arithmetic;
5. coverage: for every piece [rin, rout] of the table, the leaves of its column cover every
   block's part of rin <= rho < rout (each octree node there is a leaf or has all its children
   that meet it covered).

It does not check joint limits (the robots it is used on have none) and rejects a certificate
that has any.
"""

from __future__ import annotations

import collections

import numpy as np

UP, DOWN = np.inf, -np.inf


def _dn(x):
    return np.nextafter(x, DOWN)


def _up(x):
    return np.nextafter(x, UP)


class I:
    """An interval array: lo, hi of equal shapes."""

    __slots__ = ("lo", "hi")

    def __init__(self, lo, hi=None):
        lo = np.asarray(lo, float)
        self.lo = lo
        self.hi = lo if hi is None else np.asarray(hi, float)

    def __add__(self, o):
        o = o if isinstance(o, I) else I(o)
        return I(_dn(self.lo + o.lo), _up(self.hi + o.hi))

    __radd__ = __add__

    def __sub__(self, o):
        o = o if isinstance(o, I) else I(o)
        return I(_dn(self.lo - o.hi), _up(self.hi - o.lo))

    def __rsub__(self, o):
        return I(o) - self

    def __neg__(self):
        return I(-self.hi, -self.lo)

    def __mul__(self, o):
        o = o if isinstance(o, I) else I(o)
        p = np.stack([self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi])
        return I(_dn(p.min(0)), _up(p.max(0)))

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = o if isinstance(o, I) else I(o)
        bad = (o.lo <= 0) & (o.hi >= 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            p = np.stack([self.lo / o.lo, self.lo / o.hi, self.hi / o.lo, self.hi / o.hi])
        lo, hi = _dn(p.min(0)), _up(p.max(0))
        return I(np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi))

    def sqr(self):
        lo2, hi2 = self.lo * self.lo, self.hi * self.hi
        lo = np.where(self.lo >= 0, lo2, np.where(self.hi <= 0, hi2, 0.0))
        hi = np.maximum(lo2, hi2)
        return I(np.maximum(_dn(lo), 0.0), _up(hi))

    def sqrt(self):
        bad = ~(self.lo >= 0)
        lo = np.sqrt(np.where(bad, 0.0, self.lo))
        return I(np.where(bad, -np.inf, np.maximum(_dn(lo), 0.0)), _up(np.sqrt(np.maximum(self.hi, 0.0))))

    def meet(self, o):
        lo, hi = np.maximum(self.lo, o.lo), np.minimum(self.hi, o.hi)
        empty = lo > hi
        return I(np.where(empty, self.lo, lo), np.where(empty, self.hi, hi))

    def clip(self, a, b):
        return self.meet(I(np.full_like(self.lo, a), np.full_like(self.hi, b)))

    @property
    def mid(self):
        return 0.5 * self.lo + 0.5 * self.hi

    @property
    def rad(self):
        m = self.mid
        return _up(np.maximum(self.hi - m, m - self.lo))


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def ray(d):
    d = np.mod(d, 4.0)
    q = np.floor(d)
    f = d - q
    x = np.select([q == 0, q == 1, q == 2], [1 - f, -f, -(1 - f)], f)
    y = np.select([q == 0, q == 1, q == 2], [f, 1 - f, -f], -(1 - f))
    n = np.hypot(x, y)
    return x / n, y / n


def leaf_cells(env):
    """(rho, d, z) ranges (N, 2) of every leaf, recomputed from its column, block and path."""
    c = env.certificate
    n = len(c.slab)
    z0 = env.z0 + env.dz * c.slab.astype(float)
    d0 = 4.0 * c.sector.astype(float) / env.sectors
    col = [(np.zeros(n), np.full(n, env.rho_max)), (d0, d0 + 4.0 / env.sectors), (z0, z0 + env.dz)]
    out = []
    for k in range(3):
        nb = c.blocks[:, k].astype(float)
        ib = c.block[:, k].astype(float)
        lo, hi = col[k]
        w = (hi - lo) / nb
        a = np.where(ib == 0, lo, lo + w * ib)
        b = np.where(ib + 1 == nb, hi, lo + w * (ib + 1))
        for level in range(int(c.level.max(initial=0))):
            active = c.level > level
            bit = (c.path.astype(np.uint64) >> np.uint64(3 * level + k)) & np.uint64(1)
            m = 0.5 * a + 0.5 * b
            a = np.where(active & (bit == 1), m, a)
            b = np.where(active & (bit == 0), m, b)
        out.append(np.stack([a, b], -1))
    return out


def boxes(env):
    """A box (lo (N, 3), hi (N, 3)) containing each leaf's cell."""
    rho, d, z = leaf_cells(env)
    pad_d = 4e-12
    xs, ys = [], []
    for dd in (d[:, 0] - pad_d, d[:, 1] + pad_d):
        ux, uy = ray(dd)
        for r in (np.maximum(rho[:, 0], 0.0), rho[:, 1]):
            xs.append(r * ux)
            ys.append(r * uy)
    xs, ys = np.stack(xs), np.stack(ys)
    pad = 1e-12 * rho[:, 1] + 1e-300
    pz = 1e-12 * (np.abs(z).max(1) + (z[:, 1] - z[:, 0]))
    lo = np.stack([xs.min(0) - pad, ys.min(0) - pad, z[:, 0] - pz], -1)
    hi = np.stack([xs.max(0) + pad, ys.max(0) + pad, z[:, 1] + pz], -1)
    return lo, hi


def _legs(robot):
    out = []
    for leg in robot.legs:
        k = np.asarray(leg.axis, float)
        k = k / np.linalg.norm(k)
        x = np.asarray(leg.zero_direction, float)
        x = x / np.linalg.norm(x)
        y = -k
        z = np.cross(x, y)
        a, b = float(leg.upper_arm), float(leg.forearm)
        off = np.asarray(leg.platform_joint, float) - np.asarray(leg.shoulder, float)
        out.append((x, y, z, a, b, np.array([off @ x, off @ y, off @ z])))
    return out


def _leg(frame, p):
    """Per-leg enclosures over the boxes p (3 intervals): dict, or None where unreachable."""
    x_, y_, z_, a, b, off = frame
    w = [p[0] * e_[0] + p[1] * e_[1] + p[2] * e_[2] + off[k] for k, e_ in enumerate((x_, y_, z_))]
    x, y, z = w
    rho2 = (b - y) * (b + y)
    rho = rho2.sqrt()
    d2 = x.sqr() + z.sqr()
    outer = (a + rho).sqr() - d2
    inner = d2 - (a - rho).sqr()
    ok = (rho2.lo > 0) & (outer.lo > 0) & (inner.lo > 0)
    oi = outer * inner
    root = oi.sqrt()
    measure = root / I(_dn(2 * a * b), _up(2 * a * b))
    s = root / (2.0 * a)  # knee out
    kk = (x.sqr() + y.sqr() + z.sqr() + I(a * a) - I(b * b)) / (2.0 * a)
    cos1 = ((x * kk - z * s) / d2).clip(-1, 1)
    sin1 = ((z * kk + x * s) / d2).clip(-1, 1)
    inv_b = I(_dn(1.0 / b), _up(1.0 / b))
    f = [x - a * cos1, y, z - a * sin1]
    u = [(f[0] * x_[m] + f[1] * y_[m] + f[2] * z_[m]) * inv_b for m in range(3)]
    e = [cos1 * x_[m] + sin1 * z_[m] for m in range(3)]
    t = [cos1 * z_[m] - sin1 * x_[m] for m in range(3)]
    ut = -(s * inv_b)
    jt2 = oi / I(2.0 * b).sqr()
    return dict(ok=ok, u=u, e=e, t=t, ut=ut, jt2=jt2, measure=measure, a=a, inv_b=inv_b)


def gradients(legs):
    """grad N_01, N_02, N_12 and grad J_theta_ii^2 (lists of 3 intervals each) from the legs'
    enclosures (the formulas of the module docs, step 3)."""
    def gt(i, v):
        li = legs[i]
        k = dot(li["t"], v) / li["ut"]
        return [(v[m] - li["u"][m] * k) * li["inv_b"] for m in range(3)]

    g_off = []
    for i, j in ((0, 1), (0, 2), (1, 2)):
        ga, gb = gt(i, legs[j]["u"]), gt(j, legs[i]["u"])
        g_off.append([ga[m] + gb[m] for m in range(3)])
    g_jt2 = []
    for li in legs:
        ue = dot(li["u"], li["e"])
        inv_ut = I(1.0) / li["ut"]
        a = li["a"]
        g_ut = [(li["t"][m] - li["u"][m] * inv_ut) * li["inv_b"] - ue * li["u"][m] * inv_ut / a for m in range(3)]
        k = li["ut"] * (2.0 * a * a)
        g_jt2.append([g * k for g in g_ut])
    return g_off, g_jt2


def _sylvester_pd(d, o):
    """Interval Sylvester test on point matrices (arrays (N,) of diag d[3] and off o[3])."""
    d0, d1, d2 = (I(v) for v in d)
    o01, o02, o12 = (I(v) for v in o)
    m2 = d0 * d1 - o01.sqr()
    c0 = d1 * d2 - o12.sqr()
    c1 = o01 * d2 - o12 * o02
    c2 = o01 * o12 - d1 * o02
    det = d0 * c0 - o01 * c1 + o02 * c2
    return (d0.lo > 0) & (m2.lo > 0) & (det.lo > 0)


def proven_min_eig(d, o):
    """A proven lower bound (N,) of the smallest eigenvalue of the symmetric float matrices."""
    n = len(d[0])
    m = np.zeros((n, 3, 3))
    for i in range(3):
        m[:, i, i] = d[i]
    for q, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
        m[:, i, j] = m[:, j, i] = o[q]
    finite = np.isfinite(m).all(axis=(1, 2))
    m = np.where(finite[:, None, None], m, 0.0)
    est = np.linalg.eigvalsh(m)[:, 0]
    norm = np.abs(m).sum(2).max(1)
    s = est - 1e-12 * norm
    proven = _sylvester_pd([d[i] - s for i in range(3)], o) & finite
    return np.where(proven, s, -np.inf)


def min_eig(alpha, beta, sigma, mv):
    """The checker's lower bound of lambda_min(diag(alpha + beta D^2) + sigma offdiag N)."""
    jt2, off, jt2_c, off_c, g_jt2, g_off, h = mv
    # Entrywise Weyl about the midpoint.
    dg = [jt2[i] * beta + alpha for i in range(3)]
    og = [off[q] * sigma for q in range(3)]
    rows = [dg[0].rad + og[0].rad + og[1].rad, og[0].rad + dg[1].rad + og[2].rad, og[1].rad + og[2].rad + dg[2].rad]
    r = np.max(rows, 0)
    entrywise = proven_min_eig([v.mid for v in dg], [v.mid for v in og]) - r * (1 + 1e-12)
    # Weyl about the centre with the gradients.
    dc = [jt2_c[i] * beta + alpha for i in range(3)]
    oc = [off_c[q] * sigma for q in range(3)]
    e = np.max([dc[i].rad + oc[i].rad + oc[(i + 1) % 3].rad for i in range(3)], 0)
    for k in range(3):
        gd = [g_jt2[i][k] * beta for i in range(3)]
        go = [g_off[q][k] * sigma for q in range(3)]
        fro = np.sqrt(sum(v.mid ** 2 for v in gd) + 2 * sum(v.mid ** 2 for v in go)) * (1 + 1e-12)
        rr = np.max([gd[0].rad + go[0].rad + go[1].rad, go[0].rad + gd[1].rad + go[2].rad,
                     go[1].rad + go[2].rad + gd[2].rad], 0)
        e = e + h[:, k] * (fro + 2 * rr)
    centred = proven_min_eig([v.mid for v in dc], [v.mid for v in oc]) - e * (1 + 1e-12)
    return np.maximum(entrywise, centred)


def verify_leaves(robot, env):
    """A bool array (N,): each leaf re-proven."""
    if robot.limits is not None:
        raise ValueError("the checker does not check joint limits")
    with np.errstate(all="ignore"):
        return _verify_leaves(robot, env)


def _verify_leaves(robot, env):
    c = env.certificate
    lo, hi = boxes(env)
    mid = 0.5 * lo + 0.5 * hi
    p = [I(lo[:, k], hi[:, k]) for k in range(3)]
    pc = [I(mid[:, k]) for k in range(3)]
    frames = _legs(robot)
    legs = [_leg(f, p) for f in frames]
    cen = [_leg(f, pc) for f in frames]
    ok = np.ones(len(c.slab), bool)
    mu = env.measure_min
    for li, ci in zip(legs, cen):
        ok &= li["ok"] & ci["ok"] & (li["measure"].lo >= mu)
    dp = [p[k] - I(mid[:, k]) for k in range(3)]
    h = np.stack([np.maximum(np.abs(v.lo), np.abs(v.hi)) for v in dp], -1)
    g_off, g_jt2 = gradients(legs)
    pairs = ((0, 1), (0, 2), (1, 2))
    off_c = [dot(cen[i]["u"], cen[j]["u"]) for i, j in pairs]
    off = [dot(legs[i]["u"], legs[j]["u"]).meet(off_c[q] + dot(g_off[q], dp)) for q, (i, j) in enumerate(pairs)]
    jt2_c = [ci["jt2"] for ci in cen]
    jt2 = [legs[i]["jt2"].meet(jt2_c[i] + dot(g_jt2[i], dp)) for i in range(3)]
    mv = (jt2, off, jt2_c, off_c, g_jt2, g_off, h)
    kappa = env.condition_max
    ok &= min_eig(1.0 - mu * mu, 0.0, 1.0, mv) > 0
    ok &= c.t_upper <= kappa * kappa * c.t * (1 + 1e-15)
    ok &= min_eig(1.0, -c.t, 1.0, mv) > 0
    ok &= min_eig(-1.0, c.t_upper, -1.0, mv) > 0
    return ok


def verify_coverage(env):
    """The list of (slab, sector, piece) whose piece the leaves do not cover."""
    c = env.certificate
    rho, _, _ = leaf_cells(env)
    leaves = collections.defaultdict(set)
    inner = collections.defaultdict(set)
    blocks = {}
    for i in range(len(c.slab)):
        col = (int(c.slab[i]), int(c.sector[i]))
        bl = tuple(int(v) for v in c.block[i])
        bs = tuple(int(v) for v in c.blocks[i])
        if blocks.setdefault(col, bs) != bs:
            return [col + (-1,)]
        lvl, path = int(c.level[i]), int(c.path[i])
        leaves[col].add((bl, lvl, path))
        for l2 in range(lvl):
            inner[col].add((bl, l2, path & ((1 << (3 * l2)) - 1)))
    bad = []
    for k in range(env.slabs):
        for j in range(env.sectors):
            for q in range(env.rin.shape[2]):
                rin, rout = env.rin[k, j, q], env.rout[k, j, q]
                if not rout > rin:
                    continue
                col = (k, j)
                if col not in blocks:
                    bad.append((k, j, q))
                    continue
                nb = blocks[col]
                w = env.rho_max / nb[0]

                def covered(bl, lvl, path, r0, r1):
                    if r1 <= rin or r0 >= rout:
                        return True
                    if (bl, lvl, path) in leaves[col]:
                        return True
                    if (bl, lvl, path) not in inner[col] or lvl >= 30:
                        return False
                    m = 0.5 * r0 + 0.5 * r1
                    for child in range(8):
                        a, b = (m, r1) if child & 1 else (r0, m)
                        if not covered(bl, lvl + 1, path | (child << (3 * lvl)), a, b):
                            return False
                    return True

                for ir in range(nb[0]):
                    r0 = 0.0 if ir == 0 else w * ir
                    r1 = env.rho_max if ir + 1 == nb[0] else w * (ir + 1)
                    if r1 <= rin or r0 >= rout:
                        continue
                    if not all(covered((ir, idd, iz), 0, 0, r0, r1)
                               for idd in range(nb[1]) for iz in range(nb[2])):
                        bad.append((k, j, q))
                        break
    return bad
