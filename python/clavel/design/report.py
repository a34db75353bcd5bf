"""The report page of a design run (``clavel design ... --report PAGE.html``, docs/DESIGN.md,
"The report page"): the chosen design's full report (:func:`clavel.report.build_report`, the
same page ``clavel report`` writes for a robot file) with a section of its own, "The design
search", that holds

* the Pareto front as an SVG figure: the screened designs that pass the screening, in the plane
  of the first two objectives (for one objective: that objective against the size a + b),
  the non-dominated ones joined, the promoted designs ringed (feasible or not) and the chosen one
  starred;
* the table of the promoted designs (their fine-check metrics, the certified check, the motion
  figures, the verdict);
* the job: the region, the bounds, the search, the counts.

The summary at the top of the page gains the search's key numbers (designs screened, passing
the screening, promoted and feasible).
"""

from __future__ import annotations

import html
import math
from typing import Any, Callable, Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..view.style import sig
from .optimise import Evaluated, pareto_mask
from .pipeline import Promoted
from .problem import OBJECTIVES, VARIABLES, Problem

__all__ = ["design_report", "front_points", "SECTION_TITLE"]

F64 = NDArray[np.float64]

#: The title of the design section of the page.
SECTION_TITLE = "The design search"

#: Units and scales of the objectives as the page shows them.
_SHOWN: dict[str, tuple[str, float]] = {
    "gci": ("GCI over the region", 1.0), "worst_condition": ("worst condition number", 1.0),
    "measure_min": ("smallest singularity measure", 1.0), "size": ("size a + b (mm)", 1e3),
    "footprint": ("footprint R + a (mm)", 1e3), "usable_volume": ("certified usable volume (L)", 1e3),
    "peak_torque": ("peak arm torque (N m)", 1.0), "rms_torque": ("RMS arm torque (N m)", 1.0),
    "cycle_time": ("cycle time (s)", 1.0),
}


def _axes_of(problem: Problem, metrics: dict[str, F64]) -> tuple[str, str]:
    """The two objectives the front is drawn in (the first two computed for every design; one
    objective: it and the size)."""
    names = [o for o in problem.objectives if o in metrics]
    if not names:
        raise InputError(f"none of the objectives {', '.join(problem.objectives)} is in the screened metrics")
    if len(names) == 1:
        return names[0], "size" if names[0] != "size" else "gci"
    return names[0], names[1]


def front_points(problem: Problem, evaluated: Evaluated) -> tuple[tuple[str, str], F64, NDArray[np.bool_]]:
    """The front's plane: ((x objective, y objective), the screening-feasible designs' values
    (F, 2) in those objectives (as the page shows them: larger-is-better ones not negated), and
    which of them are non-dominated in the two (minimising each by its sense)."""
    x, y = _axes_of(problem, evaluated.metrics)
    feas = np.flatnonzero(evaluated.metrics["feasible"] > 0)
    vals = np.column_stack([np.asarray(evaluated.metrics[x], dtype=float)[feas],
                            np.asarray(evaluated.metrics[y], dtype=float)[feas]])
    finite = np.all(np.isfinite(vals), axis=1)
    vals = vals[finite]
    # Minimised: larger-is-better objectives negated.
    F = np.column_stack([-vals[:, k] if OBJECTIVES[o] == "max" else vals[:, k] for k, o in enumerate((x, y))])
    return (x, y), vals, pareto_mask(F) if len(F) else np.zeros(0, dtype=bool)


def _front_figure(problem: Problem, evaluated: Evaluated, promoted: Sequence[Promoted], chosen: Optional[int]) -> Any:
    from ..report import figures
    (x, y), vals, front = front_points(problem, evaluated)
    (xl, xs), (yl, ys) = _SHOWN[x], _SHOWN[y]
    with figures.style():
        fig = figures.new_figure(height=4.2)
        ax = fig.add_subplot()
        if len(vals):
            ax.scatter(vals[~front, 0] * xs, vals[~front, 1] * ys, s=6, c="0.72", lw=0,
                       label=f"passing the screening ({len(vals)})")
            f = vals[front]
            f = f[np.argsort(f[:, 0])]
            ax.plot(f[:, 0] * xs, f[:, 1] * ys, "-o", ms=3.5, c="C0", lw=1.2, label=f"Pareto front ({len(f)})")
        pm = [p for p in promoted if x in p.fine and y in p.fine]
        ok = [p for p in pm if p.feasible]
        bad = [p for p in pm if not p.feasible]
        if ok:
            ax.scatter([p.fine[x] * xs for p in ok], [p.fine[y] * ys for p in ok], s=60, facecolors="none",
                       edgecolors="C2", lw=1.4, label="promoted, feasible (fine check)")
        if bad:
            ax.scatter([p.fine[x] * xs for p in bad], [p.fine[y] * ys for p in bad], s=60, marker="x", c="C3",
                       lw=1.2, label="promoted, rejected")
        if chosen is not None and x in promoted[chosen].fine:
            c = promoted[chosen]
            ax.scatter([c.fine[x] * xs], [c.fine[y] * ys], s=160, marker="*", c="C1", edgecolors="k", lw=0.6,
                       zorder=5, label="chosen: this report's robot")
        ax.set_xlabel(f"{xl} ({'larger' if OBJECTIVES[x] == 'max' else 'smaller'} is better)")
        ax.set_ylabel(f"{yl} ({'larger' if OBJECTIVES[y] == 'max' else 'smaller'} is better)")
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.legend(loc="best", fontsize="small")
        fig.tight_layout()
    return fig


def _cell(v: Any, scale: float = 1.0, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    v = float(v) * scale
    return "-" if not math.isfinite(v) else html.escape(sig(v, digits))


def _promoted_table(problem: Problem, promoted: Sequence[Promoted], chosen: Optional[int]) -> str:
    head = ["#", "R mm", "r mm", "a mm", "b mm", "GCI", "worst cond", "measure", "a+b mm", "certified",
            "usable L", "cycle s", "peak N m", "RMS N m", "verdict"]
    rows = []
    for k, p in enumerate(promoted):
        r = p.row(problem)
        mark = " (chosen)" if k == chosen else ""
        verdict = "feasible" if p.feasible else f"rejected: {p.reason}"
        rows.append([f"{k + 1}{mark}", *(_cell(r[v], 1e3, 5) for v in VARIABLES), _cell(r["gci"]),
                     _cell(r["worst_condition"]), _cell(r["measure_min"]), _cell(r["size"], 1e3, 5),
                     _cell(r["certified"]), _cell(r.get("usable_volume"), 1e3), _cell(r["cycle_time"]),
                     _cell(r["peak_torque"]), _cell(r["rms_torque"]), html.escape(verdict)])
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="design-promoted"><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>'


def _job_text(problem: Problem, evaluated: Evaluated) -> str:
    reg = problem.region
    if reg.shape == "box":
        hx, hy = reg.half_widths
        where = f"a box {sig(2 * hx * 1e3, 4)} mm x {sig(2 * hy * 1e3, 4)} mm"
    else:
        where = f"an upright {'bed disc and height' if reg.shape == 'bed' else 'cylinder'} of radius " \
                f"{sig(reg.radius * 1e3, 4)} mm"
    bounds = "; ".join(f"{v.replace('_', ' ')} {sig(lo * 1e3, 4)}-{sig(hi * 1e3, 4)} mm"
                       for v, lo, hi in zip(VARIABLES, problem.lower, problem.upper))
    s = problem.search
    feas = int(np.count_nonzero(evaluated.metrics["feasible"] > 0))
    return (f"<p>The job: {html.escape(where)}, z from {sig(reg.z_min * 1e3, 4)} mm to {sig(reg.z_max * 1e3, 4)} mm, "
            f"condition number at most {sig(problem.condition_max, 4)} and singularity measure at least "
            f"{sig(problem.measure_min, 4)} over it (screened grown by {sig(problem.margin * 1e3, 3)} mm). "
            f"Variables: {html.escape(bounds)}. Objectives: {html.escape(', '.join(problem.objectives))}. "
            f"Search: {html.escape(s.method)} (seed {s.seed}), {s.screen_points} points per design at screening, "
            f"{s.fine_points} at the fine check. {len(evaluated)} designs evaluated, {feas} pass the screening.</p>")


def design_report(problem: Problem, evaluated: Evaluated, promoted: Sequence[Promoted], *,
                  chosen: Optional[int] = None, quick: bool = False,
                  progress: Optional[Callable[[str], None]] = None) -> Any:
    """The report page (:class:`clavel.report.Report`) of a design run: ``evaluated`` every
    screened design, ``promoted`` the checked candidates in order (as
    :func:`clavel.design.pipeline.run_design` returns them); ``chosen`` the index in
    ``promoted`` of the design whose full report the page is (default: the first feasible one).
    ``quick``: the full report's coarser grids. Raises :class:`InputError` when no promoted
    design is feasible and none is chosen."""
    from ..report import build_report
    if chosen is None:
        chosen = next((k for k, p in enumerate(promoted) if p.feasible), None)
        if chosen is None:
            raise InputError("no promoted design passes every check: there is no design to report")
    elif not 0 <= chosen < len(promoted):
        raise InputError(f"chosen must index the {len(promoted)} promoted designs, got {chosen}")
    robot = promoted[chosen].robot(problem)
    name = f"{problem.name}, design {chosen + 1}"

    def section(b: Any) -> tuple[str, str]:
        fig = _front_figure(problem, evaluated, promoted, chosen)
        (x, y), vals, front = front_points(problem, evaluated)
        caption = (f"The Pareto front of the screening in {_SHOWN[x][0]} and {_SHOWN[y][0]}: "
                   f"{int(front.sum())} non-dominated of {len(vals)} designs passing the screening; "
                   "the promoted designs at their fine-check values; the star is this report's robot.")
        body = (_job_text(problem, evaluated) + b.figure("design_front", fig, caption)
                + "<p>The promoted designs, checked in turn (the fine check over the finer points, the region "
                  "inside the certified envelope, the motion cycle):</p>"
                + _promoted_table(problem, promoted, chosen))
        feas = int(np.count_nonzero(evaluated.metrics["feasible"] > 0))
        b.key_number("designs screened (passing the screening)", f"{len(evaluated)} ({feas})")
        b.key_number("promoted designs feasible", f"{sum(p.feasible for p in promoted)} of {len(promoted)}",
                     "good" if any(p.feasible for p in promoted) else "bad")
        return SECTION_TITLE, body

    return build_report(robot, name, quick=quick, condition_max=problem.condition_max, progress=progress,
                        extra_sections=[section])
