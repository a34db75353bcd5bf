"""Coefficients of the polynomial arc tangent in crates/clavel-core/src/math.rs.

On |u| <= tan(pi/8), atan(u) = u + u s g(s) with s = u^2 and g(s) = (atan(sqrt s)/sqrt s - 1)/s.
g is analytic on [0, tan(pi/8)^2] (its nearest singularity is at s = -1), so its Chebyshev
interpolant converges fast; degree 11 leaves an error far below one unit in the last place of
atan(u). The interpolant is converted to monomial coefficients (Horner form) and rounded to doubles.

    python crates/clavel-core/tools/atan_coefficients.py

It also prints the coefficients of cos(2/3 acos u) used by linalg.rs.
"""

import mpmath as mp

mp.mp.dps = 60
DEGREE = 11
S_MAX = mp.tan(mp.pi / 8) ** 2


def g(s):
    if s == 0:
        return mp.mpf(-1) / 3
    r = mp.sqrt(s)
    return (mp.atan(r) / r - 1) / s


def chebyshev_monomial(f, a, b, n):
    """Monomial coefficients (in s) of the degree-n Chebyshev interpolant of f on [a, b]."""
    nodes = [mp.cos(mp.pi * (k + mp.mpf(1) / 2) / (n + 1)) for k in range(n + 1)]
    xs = [(a + b) / 2 + (b - a) / 2 * t for t in nodes]
    # Solve the Vandermonde system at 60 digits (well-posed at this precision).
    A = mp.matrix([[x**j for j in range(n + 1)] for x in xs])
    y = mp.matrix([f(x) for x in xs])
    return list(mp.lu_solve(A, y))


coeffs = chebyshev_monomial(g, mp.mpf(0), S_MAX, DEGREE)
rounded = [float(c) for c in coeffs]
worst = mp.mpf(0)
for k in range(4001):
    u = mp.tan(mp.pi / 8) * k / 4000
    s = u * u
    poly = mp.mpf(0)
    for c in reversed(rounded):
        poly = poly * s + mp.mpf(c)
    approx = u + u * s * poly
    if u > 0:
        worst = max(worst, abs(approx - mp.atan(u)) / mp.atan(u))
print("max relative error of the rounded polynomial (exact arithmetic):", mp.nstr(worst, 3))
print("const ATAN_POLY: [f64; %d] = [" % len(rounded))
for c in rounded:
    print("    %r," % c)
print("];")


# Sine and cosine on |x| <= pi/4: sin x = x + x s S(s), cos x = 1 - s/2 + s^2 C(s), s = x^2.
def sin_g(s):
    if s == 0:
        return mp.mpf(-1) / 6
    r = mp.sqrt(s)
    return (mp.sin(r) / r - 1) / s


def cos_g(s):
    if s == 0:
        return mp.mpf(1) / 24
    return (mp.cos(mp.sqrt(s)) - 1 + s / 2) / (s * s)


S4 = (mp.pi / 4) ** 2
for name, f, deg in (("SIN_POLY", sin_g, 6), ("COS_POLY", cos_g, 6)):
    c = [float(x) for x in chebyshev_monomial(f, mp.mpf(0), S4, deg)]
    worst = mp.mpf(0)
    for k in range(1, 2001):
        x = mp.pi / 4 * k / 2000
        s = x * x
        poly = mp.mpf(0)
        for cc in reversed(c):
            poly = poly * s + mp.mpf(cc)
        if name == "SIN_POLY":
            approx, exact = x + x * s * poly, mp.sin(x)
        else:
            approx, exact = 1 - s / 2 + s * s * poly, mp.cos(x)
        worst = max(worst, abs(approx - exact) / abs(exact))
    print(name, "max relative error:", mp.nstr(worst, 3))
    print("const %s: [f64; %d] = [" % (name, len(c)))
    for cc in c:
        print("    %r," % cc)
    print("];")


# cos(2/3 acos u) on 0 <= u <= 1 (crates/clavel-core/src/linalg.rs, the largest eigenvalue of a
# symmetric 3x3 matrix): analytic on the interval (nearest singularity at u = -1), interpolated
# in x = 2u - 1 on [-1, 1] at degree 20, in powers of x.
def cos_third(u):
    return mp.cos(2 * mp.acos(u) / 3)


DEG_CT = 20
nodes = [mp.cos(mp.pi * (k + mp.mpf(1) / 2) / (DEG_CT + 1)) for k in range(DEG_CT + 1)]
A = mp.matrix([[x**j for j in range(DEG_CT + 1)] for x in nodes])
y = mp.matrix([cos_third((x + 1) / 2) for x in nodes])
ct = [float(v) for v in mp.lu_solve(A, y)]
worst = mp.mpf(0)
for k in range(2001):
    x = mp.mpf(-1) + mp.mpf(2) * k / 2000
    v = mp.mpf(0)
    for cc in reversed(ct):
        v = v * x + mp.mpf(cc)
    exact = cos_third((x + 1) / 2)
    worst = max(worst, abs(v - exact) / exact)
print("COS_THIRD_ACOS max relative error:", mp.nstr(worst, 3))
print("const COS_THIRD_ACOS: [f64; %d] = [" % len(ct))
for cc in ct:
    print("    %r," % cc)
print("];")
