"""The report in a printer's frame (a robot with a firmware's bed frame: ``--convention klipper``
or ``rrf``, or a printer.cfg / config.g): :class:`PrinterFrame`, found by :func:`printer_frame`,
and :func:`printer_section`, the section that states the results in the firmware's frame: the
bed's place, the workspace and the inscribed shapes as heights above the bed, the home pose in
the firmware's coordinates, and the values the firmware's config does not give, flagged as
assumed. The 3D figure draws its scale grid on the bed (:func:`clavel.report.build_report`'s
``bed_z``).

Positions go through the library's own conversion (:meth:`clavel.Delta.in_convention`): the
numbers are the ones ``clavel ik --convention ...`` takes and gives.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Optional

import numpy as np

from .. import analysis as an
from ..robot import Delta
from ..view.poses import home_pose

if TYPE_CHECKING:
    from .sections import ReportBuilder

__all__ = ["PrinterFrame", "printer_frame", "printer_section"]

MM = 1e3


@dataclass(frozen=True)
class PrinterFrame:
    """A firmware's bed frame for ``robot``: ``convention`` (its name, e.g. ``"klipper"``),
    ``title`` (e.g. "Klipper"), ``shoulder_height`` (m, the shoulders above the bed: the bed is
    the plane z = -shoulder_height of clavel's base frame) and ``assumed``: sentences naming the
    values the firmware's config does not give and the report assumed."""

    convention: str
    title: str
    shoulder_height: float
    assumed: tuple[str, ...] = field(default_factory=tuple)

    @property
    def bed_z(self) -> float:
        """The bed's height in clavel's base frame, m (z up from the shoulders' plane)."""
        return -float(self.shoulder_height)


def printer_frame(robot: Delta, convention: str, shoulder_height: Optional[float],
                  file_format: str = "toml") -> Optional[PrinterFrame]:
    """The bed frame of ``convention`` for ``robot`` (None for a frame that is not a bed's, such
    as clavel's own), with the shoulders ``shoulder_height`` m above the bed (required for a bed
    frame: an :class:`~clavel.errors.InputError` otherwise, from the conversion).
    ``file_format``: the robot file's (``"klipper"`` for a printer.cfg: Klipper gives only
    R - r, so R and r are flagged assumed)."""
    from ..conventions import convention as find

    conv = find(convention)
    if not conv.bed_frame:
        return None
    robot.in_convention(convention, shoulder_height=shoulder_height)  # a missing height fails here
    assert shoulder_height is not None
    assumed: list[str] = []
    if file_format == "klipper":
        assumed.append(f"base radius R = {robot.base_radius * MM:.6g} mm and platform radius r = "
                       f"{robot.platform_radius * MM:.6g} mm are assumed (R = 2 r): printer.cfg gives only their "
                       f"difference, shoulder_radius = R - r = {(robot.base_radius - robot.platform_radius) * MM:.6g} mm, "
                       "which is all the kinematics and the Jacobians depend on; sizes that use R or r alone (the "
                       "architectural check, the drawings' plates) are the assumption's")
    return PrinterFrame(conv.name, conv.title, float(shoulder_height), tuple(assumed))


def printer_section(frame: PrinterFrame) -> Callable[[ReportBuilder], Optional[tuple[str, str]]]:
    """The section "In the printer's frame" for :func:`clavel.report.build_report`'s
    ``extra_sections``."""

    def render(b: ReportBuilder) -> Optional[tuple[str, str]]:
        r = b.robot
        kl = r.in_convention(frame.convention, shoulder_height=frame.shoulder_height)
        h = frame.shoulder_height
        lo, hi = an.bounding_box(r, "below")
        rows = [("the bed", f"z = 0 in {frame.title}'s frame: {h * MM:.1f} mm below the shoulders' plane "
                            f"(clavel's z = {-h * MM:.1f} mm)"),
                ("the platform reaches (height above the bed)",
                 f"from {(lo[2] + h) * MM:.1f} mm to {(hi[2] + h) * MM:.1f} mm (the bounding box of the workspace)")]
        if lo[2] + h < 0:
            rows.append(("below the bed", f"the workspace reaches {-(lo[2] + h) * MM:.1f} mm below the bed: "
                                          "those positions are in the bed's way"))
        cyl = b.cylinder
        if cyl is not None and cyl.radius > 0:
            rows.append(("inscribed cylinder (height above the bed)",
                         f"radius {cyl.radius * MM:.1f} mm, from {(cyl.z_min + h) * MM:.1f} mm to "
                         f"{(cyl.z_max + h) * MM:.1f} mm"))
        p = home_pose(r)
        if np.isfinite(p).all():
            pos = np.asarray(kl.convention.p_to_position(np.asarray(p, dtype=np.float64), h), dtype=np.float64).reshape(3)
            rows.append((f"home pose in {frame.title}'s coordinates",
                         "(" + ", ".join(f"{v * MM:.2f}" for v in pos) + ") mm"))
        table = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)
        body = (f"<p>The results above are in clavel's base frame (origin at the base's centre, z up); here they "
                f"are in {html.escape(frame.title)}'s frame, whose origin is on the bed (the numbers "
                f"<code>clavel ik --convention {html.escape(frame.convention)}</code> takes). The 3D figure draws its "
                f"grid on the bed.</p><table>{table}</table>")
        if frame.assumed:
            body += "".join(f'<p class="note"><b>Assumed:</b> {html.escape(a)}.</p>' for a in frame.assumed)
        return ("In the printer's frame", body)

    return render
