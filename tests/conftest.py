"""Shared fixtures: a few robots and a sampler of random reachable poses.

The sampler draws actuated angles and runs the direct kinematics, so every sample is a pose the
robot can actually take (reachable on every branch: reachability of p does not depend on the
branch). The numpy seed is fixed, so every run draws the same poses.
"""

from __future__ import annotations

import atexit
import math
import shutil
import tempfile
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import settings
from hypothesis.configuration import set_hypothesis_home_dir

import clavel
import reference as ref

# Hypothesis: no example database and its cache outside the repository, so a test run leaves
# no files behind; derandomised, so every run draws the same examples (a property test that
# failed once fails every time, and one that passed keeps passing).
_HYPOTHESIS_HOME = tempfile.mkdtemp(prefix="clavel-hypothesis-")
atexit.register(shutil.rmtree, _HYPOTHESIS_HOME, ignore_errors=True)
set_hypothesis_home_dir(_HYPOTHESIS_HOME)
settings.register_profile("clavel", database=None, deadline=None, derandomize=True)
settings.load_profile("clavel")

SEED = 20240613

# name -> a function building the robot. The presets come from clavel.preset.
ROBOTS = {
    "default": lambda: clavel.preset("default"),
    "desktop": lambda: clavel.preset("desktop"),
    "long-arm": lambda: clavel.preset("long-arm"),
    # Non-default leg angles (radians), not 120 degrees apart.
    "skewed-legs": lambda: clavel.Delta(base_radius=0.2, platform_radius=0.05, upper_arm=0.3, forearm=0.8,
                                        leg_angles=(0.3, 2.2, 4.0)),
    # A platform larger than the base: r > R.
    "big-platform": lambda: clavel.Delta(base_radius=0.08, platform_radius=0.14, upper_arm=0.3, forearm=0.7),
}


@pytest.fixture(params=sorted(ROBOTS), ids=sorted(ROBOTS))
def robot(request) -> clavel.Delta:
    """Each of the test robots in turn."""
    return ROBOTS[request.param]()


@pytest.fixture
def default_robot() -> clavel.Delta:
    return clavel.preset("default")


@pytest.fixture
def skewed_robot() -> clavel.Delta:
    return ROBOTS["skewed-legs"]()


@pytest.fixture
def big_platform_robot() -> clavel.Delta:
    return ROBOTS["big-platform"]()


@dataclass
class Samples:
    """Reachable poses: actuated angles, platform positions, and the assembly they came from."""

    theta1: np.ndarray
    p: np.ndarray
    assembly: str


def sample_reachable(robot: clavel.Delta, n: int, seed: int = SEED, assembly: str = "below",
                     theta_range: tuple[float, float] = (-math.pi, math.pi), min_leg_measure: float = 0.0,
                     min_det: float = 0.0) -> Samples:
    """``n`` random reachable poses of ``robot``: theta1 uniform in ``theta_range`` (each leg),
    p = fk(theta1, assembly); poses whose direct kinematics fails are redrawn.

    ``min_leg_measure`` and ``min_det`` keep only poses at that distance from the singularities,
    measured with the independent model of ``reference`` (|sin theta2 sin theta3| of every leg,
    |det| of the unit forearm vectors).
    """
    rng = np.random.default_rng(seed)
    thetas, ps, have = [], [], 0
    for _ in range(1000):
        th = rng.uniform(theta_range[0], theta_range[1], size=(4 * n + 64, 3))
        p, status = robot.fk(th, assembly, return_status=True)
        keep = status == 0
        if min_leg_measure > 0 or min_det > 0:
            with np.errstate(invalid="ignore"):
                t2, t3 = ref.passive_angles(robot, th, p)
                measure = np.abs(np.sin(t2) * np.sin(t3)).min(-1)
                det = np.abs(np.linalg.det(ref.forearm_dirs(robot, th, p)))
            keep &= (measure > min_leg_measure) & (det > min_det)
        thetas.append(th[keep])
        ps.append(p[keep])
        have += int(keep.sum())
        if have >= n:
            break
    else:  # pragma: no cover - a robot with (almost) no workspace
        raise RuntimeError(f"could not sample {n} poses of {robot!r}")
    return Samples(theta1=np.concatenate(thetas)[:n], p=np.concatenate(ps)[:n], assembly=assembly)


@pytest.fixture
def sample_poses():
    """The sampler :func:`sample_reachable` (a fixture, so tests need not import conftest)."""
    return sample_reachable
