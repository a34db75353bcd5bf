"""clavel.analysis._common's argument checks, through every public function: bad arguments are
input errors, never hangs or tracebacks."""

from __future__ import annotations

import pytest

import clavel
from clavel import analysis as A


def test_bad_arguments_are_input_errors_not_hangs_or_tracebacks(robot):
    # accuracy <= 0 made the cylinder's bisection loop forever; these must all be InputErrors.
    calls = [
        lambda: A.inscribed_cylinder(robot, slabs=0),
        lambda: A.inscribed_box(robot, sectors=6, square=True),
        lambda: A.inscribed_cylinder(robot, condition_max=float("nan")),
        lambda: A.inscribed_cylinder(robot, measure_min=0.0),
        lambda: A.envelope(robot, max_level=-1),
        lambda: A.envelope(robot, side="both"),
        lambda: A.workspace(robot, seed=-1),
        lambda: A.workspace(robot, cells=2),
        lambda: A.bounding_box(robot, cells=-3),
        lambda: A.horizontal_slice(robot, -0.7, n=2.5),
        lambda: A.horizontal_slice(robot, -0.7, n=(3,)),
        lambda: A.horizontal_slice(robot, -0.7, extent=(1, 2)),
        lambda: A.vertical_slice(robot, extent=((0, 1), (1, 0))),
        lambda: A.joint_space_map(robot, theta1_range=(1,)),
        lambda: A.condition18_postures(robot, samples=-1),
        lambda: A.condition20_postures(robot, samples=2),
        lambda: A.paper_claims(robot, n=1),
    ]
    sl = A.horizontal_slice(robot, -0.7, n=11)
    calls += [lambda: A.slice_boundary(robot, sl, accuracy=float("nan")),
              lambda: A.direct_locus(robot, sl, xtol=0.0),
              lambda: A.inverse_locus(robot, sl, xtol=-1.0)]
    for call in calls:
        with pytest.raises(clavel.InputError):
            call()
