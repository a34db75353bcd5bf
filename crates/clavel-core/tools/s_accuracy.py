"""How accurate the two ways to S of the inverse kinematics (crates/clavel-core/src/ik.rs) are.

Per leg, S^2 (2a)^2 = q - m^2 with q = (2 a rho)^2 and m = d^2 - a^2 - rho^2 = 2 a rho cos phi
(phi the angle between the upper arm and the forearm's projection on the leg plane; 0 at the
outer reach limit, pi at the inner one). The core computes S either from that difference (one
square root, rho^2 alone) or from the factored product of the margins to the two reach limits,
((a + rho)^2 - d^2) (d^2 - (a - rho)^2), which needs rho = sqrt(rho^2) too. This script
evaluates both in binary64, exactly as the core does, on legs with rho / a from 0.3 to 5 and
cos phi from the inner limit to the outer one, against S computed exactly (fractions) from the
same rounded inputs a, rho^2 and d^2, and prints the largest errors in units of
eps (a + rho), their ratio and which way the core takes there.

    python crates/clavel-core/tools/s_accuracy.py

The core's choice (`FAST_OUTER`, `FAST_INNER` in ik.rs): q - m^2 where cos^2 phi < 1 - 2^-12
and either cos phi > -0.9 or rho >= 2a. The factored product is the more accurate only near the
inner limit with rho near a, where it computes the small margin d^2 - (a - rho)^2 from small
terms. The unit test `ik::s_accuracy` asserts the outcome with a double-double reference.
"""

from __future__ import annotations

import math
import random
from fractions import Fraction

FAST_OUTER = 1.0 - 1.0 / 4096.0
FAST_INNER = 0.81
EPS = 2.0**-52


def both_ways(a: float, rho2: float, d2: float) -> tuple[float, float, bool]:
    """S from the factored product and from q - m^2 (binary64, the core's operations), and
    whether the core takes q - m^2."""
    rho = math.sqrt(rho2)
    outer = (a + rho) * (a + rho) - d2
    inner = d2 - (a - rho) * (a - rho)
    inv_2a = 1.0 / (2.0 * a)
    factored = math.sqrt(max(outer, 0.0) * max(inner, 0.0)) * inv_2a
    a2 = a * a
    m = d2 - a2 - rho2
    q = (4.0 * a2) * rho2
    m2 = m * m
    from_rho2 = math.sqrt(max(q - m2, 0.0)) * inv_2a
    fast = m2 < FAST_OUTER * q and (m >= 0.0 or m2 < FAST_INNER * q or rho2 >= 4.0 * a2)
    return factored, from_rho2, fast


def exact(a: float, rho2: float, d2: float) -> float:
    """S from the exact values of the rounded inputs, correctly rounded to within an ulp."""
    fa, fr, fd = Fraction(a), Fraction(rho2), Fraction(d2)
    p = 4 * fa * fa * fr - (fd - fa * fa - fr) ** 2
    if p <= 0:
        return 0.0
    s2 = p / (4 * fa * fa)
    g = Fraction(math.sqrt(float(s2)))
    g = (g + s2 / g) / 2  # one Newton step in exact arithmetic
    return float(g)


def main() -> None:
    rng = random.Random(3)
    cosines = [-0.999999, -0.9999, -0.999, -0.99, -0.95, -0.9, -0.75, -0.5, 0.0, 0.5, 0.9,
               0.99, 0.999, 0.9999]
    print(f"{'rho/a':>6} {'cos phi':>10} {'factored':>9} {'rho^2':>9} {'ratio':>6}  core takes")
    for ratio in [0.3, 0.5, 0.8, 0.95, 1.0, 1.05, 1.3, 1.7, 1.9, 2.0, 2.5, 3.0, 5.0]:
        for c in cosines:
            e_factored = e_rho2 = 0.0
            taken = set()
            for _ in range(300):
                a = rng.uniform(0.05, 0.3)
                rho = a * ratio * rng.uniform(0.998, 1.002)
                cc = max(-1.0, min(1.0, c * rng.uniform(1 - 1e-6, 1 + 1e-6)))
                d = math.sqrt(a * a + rho * rho + 2 * a * rho * cc)
                psi = rng.uniform(0.0, 2.0 * math.pi)
                x, z = d * math.cos(psi), d * math.sin(psi)
                rho2, d2 = rho * rho, x * x + z * z
                factored, from_rho2, fast = both_ways(a, rho2, d2)
                s = exact(a, rho2, d2)
                unit = EPS * (a + rho)
                e_factored = max(e_factored, abs(factored - s) / unit)
                e_rho2 = max(e_rho2, abs(from_rho2 - s) / unit)
                taken.add("rho^2" if fast else "factored")
            print(f"{ratio:6.2f} {c:+10.6f} {e_factored:9.1f} {e_rho2:9.1f} "
                  f"{e_rho2 / max(e_factored, 1e-3):6.2f}  {', '.join(sorted(taken))}")


if __name__ == "__main__":
    main()
