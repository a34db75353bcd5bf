"""Side-by-side comparison of robots (``clavel compare``): every figure is the single-robot
analysis's own (:func:`clavel.analysis.workspace`, :func:`clavel.analysis.envelope`,
:func:`clavel.motion.sizing.cycle_sizing`), plus the global conditioning index and the worst
condition number of :func:`clavel.design.objectives.workspace_indices`.
"""

from __future__ import annotations

import math
from typing import Any, Optional, Sequence

from ..robot import Delta
from .objectives import workspace_indices

__all__ = ["compare_robot", "compare"]


def compare_robot(robot: Delta, name: str, *, condition_max: float = 5.0, measure_min: float = 0.05,
                  cells: int = 128, gci_cells: int = 64, slabs: int = 24, sectors: int = 24,
                  dynamics: Optional[object] = None) -> dict[str, Any]:
    """One robot's row (SI units; keys with their unit):

    ``name``; ``volume_m3``, ``volume_error_m3`` (the workspace below the base,
    :func:`clavel.analysis.workspace` with ``cells``); ``usable_volume_m3``,
    ``usable_volume_error_m3`` (the part with kappa <= ``condition_max``); ``condition_max``;
    ``gci`` and ``worst_condition`` (:func:`~clavel.design.objectives.workspace_indices` with
    ``gci_cells``, the worst over the nodes with singularity measure >= ``measure_min``);
    ``certified_volume_m3`` (the certified envelope, ``slabs`` x ``sectors``, kappa <=
    ``condition_max``, measure >= ``measure_min``), ``cylinder`` (radius_m, z_min_m, z_max_m,
    volume_m3) and ``box`` (x_m, y_m, z_min_m, z_max_m, volume_m3), the largest upright
    cylinder and box in it; with ``dynamics`` (:class:`~clavel.motion.DynamicParams`) the
    25 / 305 / 25 mm pick-and-place cycle as the report times it (jerk-limited law, 2 m/s,
    30 m/s^2, 1500 m/s^3, centred 40 % down the reachable z axis): ``cycle_time_s``,
    ``peak_torque_Nm`` and ``rms_torque_Nm`` (the largest over the three arms), or
    ``cycle_error`` when the cycle does not run; else those are None."""
    from .. import analysis as an
    w = an.workspace(robot, cells=cells, condition_max=condition_max)
    ix = workspace_indices(robot, cells=gci_cells, measure_min=measure_min)
    env = an.envelope(robot, condition_max=condition_max, measure_min=measure_min, slabs=slabs, sectors=sectors)
    cyl, box = env.cylinder(), env.box()
    row: dict[str, Any] = {
        "name": name, "volume_m3": w.volume, "volume_error_m3": w.volume_error,
        "usable_volume_m3": w.usable_volume, "usable_volume_error_m3": w.usable_volume_error,
        "condition_max": condition_max, "gci": ix.gci, "worst_condition": ix.worst_condition,
        "measure_min": measure_min, "certified_volume_m3": env.volume,
        "cylinder": {"radius_m": cyl.radius, "z_min_m": cyl.z_min, "z_max_m": cyl.z_max, "volume_m3": cyl.volume},
        "box": {"x_m": 2 * float(box.half_widths[0]), "y_m": 2 * float(box.half_widths[1]), "z_min_m": box.z_min,
                "z_max_m": box.z_max, "volume_m3": box.volume},
        "cycle_time_s": None, "peak_torque_Nm": None, "rms_torque_Nm": None,
    }
    if dynamics is not None:
        from ..errors import ClavelError
        from ..motion import JerkLimited, pick_and_place, timed
        from ..motion.params import DynamicParams
        from ..motion.report import default_cycle_centre
        from ..motion.sizing import cycle_sizing
        assert isinstance(dynamics, DynamicParams)
        tr = timed(pick_and_place(default_cycle_centre(robot)), JerkLimited(2.0, 30.0, 1500.0), 1e-3)
        try:
            size = cycle_sizing(robot, dynamics, tr)
        except ClavelError as e:
            row["cycle_error"] = str(e)
        else:
            row["cycle_time_s"] = size.cycle_time
            row["peak_torque_Nm"] = float(size.peak_torque.max())
            row["rms_torque_Nm"] = float(size.rms_torque.max())
    return row


def compare(robots: Sequence[tuple[Delta, str, Optional[object]]], **kwargs: Any) -> list[dict[str, Any]]:
    """The rows of :func:`compare_robot` for ``(robot, name, dynamics)`` triples."""
    return [compare_robot(r, n, dynamics=d, **kwargs) for r, n, d in robots]


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """The rows side by side, one column per robot, lengths in mm and volumes in litres."""
    def f(x: Any, scale: float = 1.0, fmt: str = ".4g") -> str:
        if x is None or (isinstance(x, float) and math.isnan(x)):
            return "-"
        return format(float(x) * scale, fmt)
    lines = [("robot", [r["name"] for r in rows])]
    lines += [
        ("volume (l)", [f(r["volume_m3"], 1e3) for r in rows]),
        ("usable volume (l)", [f(r["usable_volume_m3"], 1e3) for r in rows]),
        ("condition bound", [f(r["condition_max"]) for r in rows]),
        ("GCI", [f(r["gci"]) for r in rows]),
        ("worst condition", [f(r["worst_condition"]) for r in rows]),
        ("certified volume (l)", [f(r["certified_volume_m3"], 1e3) for r in rows]),
        ("cylinder radius (mm)", [f(r["cylinder"]["radius_m"], 1e3, ".1f") for r in rows]),
        ("cylinder height (mm)", [f(r["cylinder"]["z_max_m"] - r["cylinder"]["z_min_m"]
                                    if r["cylinder"]["radius_m"] > 0 else None, 1e3, ".1f") for r in rows]),
        ("box x y (mm)", [f"{f(r['box']['x_m'], 1e3, '.0f')} x {f(r['box']['y_m'], 1e3, '.0f')}" for r in rows]),
        ("box height (mm)", [f(r["box"]["z_max_m"] - r["box"]["z_min_m"] if r["box"]["volume_m3"] > 0 else None,
                               1e3, ".1f") for r in rows]),
        ("cycle time (s)", [f(r["cycle_time_s"], 1.0, ".3f") for r in rows]),
        ("peak torque (N m)", [f(r["peak_torque_Nm"], 1.0, ".3f") for r in rows]),
        ("RMS torque (N m)", [f(r["rms_torque_Nm"], 1.0, ".3f") for r in rows]),
    ]
    w0 = max(len(k) for k, _ in lines)
    widths = [max(len(v[i]) for _, v in lines) for i in range(len(rows))]
    return "\n".join(f"{k:<{w0}}  " + "  ".join(f"{v[i]:>{widths[i]}}" for i in range(len(rows)))
                     for k, v in lines) + "\n"
