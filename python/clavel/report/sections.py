"""The report's sections and :func:`build_report` (re-exported by :mod:`clavel.report`).

Each section is a method of :class:`ReportBuilder`; a section from elsewhere (e.g. calibration)
is a function ``render(builder) -> (title, body_html) | None`` passed to :func:`build_report`
as ``extra_sections``: it may call :meth:`ReportBuilder.figure` to embed a matplotlib figure.
"""

from __future__ import annotations

import base64
import html as _html
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from .. import __version__
from .. import analysis as an
from ..robot import DEFAULT_TOLERANCE, MEASURE_MIN, Delta, Pose, branch_name
from ..view.poses import PLAIN_POSTURE_NAMES, home_pose
from ..view.readout import GRAVITY
from ..view.style import (BOX_COLOUR, CONDITION_SCALE_TEXT, CYLINDER_COLOUR, GRID_COLOUR, LEG_COLOURS,
                          TYPE1_COLOUR, TYPE2_COLOUR, WORKSPACE_COLOUR)
from . import figures
from .figures import Drawn, Shape, SlicePanel
from ._html import MM, esc, fixed, matrix, num, page, table, vec

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: The section titles, in order (the tests check each is present): plain words first, the
#: paper's terms in brackets.
SECTIONS = (
    "The robot",
    "Base and platform sizes (architectural check)",
    "Speeds and forces at the home pose (Jacobians)",
    "Postures where the robot loses control (singular postures)",
    "Where the platform can go (workspace)",
    "How well it moves, and where it loses control (conditioning and singular loci)",
    "The paper's claims for this robot",
)

#: The condition-number bound of the "usable workspace" the report shows by default.
DEFAULT_CONDITION_MAX = 5.0
#: The size budget of a report, bytes (the tests hold it, for the quick and the full report).
SIZE_BUDGET = 2_500_000
#: The size budget of its interactive 3D figure as embedded, bytes (viser's web client is about
#: 0.8 MB of it).
SCENE_BUDGET = 1_400_000

_GLOSSARY = (
    ("condition number of J",
     "how unevenly the robot moves: over all directions, the largest motor speed needed for a unit "
     "platform speed divided by the smallest. 1 is ideal (isotropic); it grows without bound near a "
     "singularity. J = J_theta^-1 J_p maps the platform's velocity to the motors' speeds."),
    ("singularity measure",
     f"how far the pose is from losing a direction or losing control, as a number from 0 (singular) to 1: "
     f"the smallest of each leg's |sin theta2 sin theta3| (0 when a leg is stretched, folded or along its "
     f"motor's axis) and of the smallest singular value of J_p (0 when the forearms are coplanar). Below "
     f"{MEASURE_MIN:g} the pose is near a singularity, which the maps hatch: the condition number alone can "
     f"miss it, for instance where every leg nears its full stretch together."),
    ("leg stretched or folded (type 1, inverse singularity, det J_theta = 0)",
     "a leg is straight or folded flat, or a forearm lies along its motor's axis: the platform "
     "cannot move in some direction. It happens where the workspace ends."),
    ("platform free with the motors locked (type 2, direct singularity, det J_p = 0)",
     "the forearms cannot resist some platform motion: the motors lose control of the platform. It "
     "happens inside the workspace."),
    ("knee out / knee in (branch)",
     "each elbow points away from or toward the robot's axis; every knee out is the usual working "
     "mode and the one analysed here (clavel's branch index 0)."),
    ("assembly below / above (assembly mode)",
     "for the same motor angles the platform can hang below the elbows' plane or sit above it."),
    ("virtual tripod (intermediate Jacobians)",
     "the paper's auxiliary mechanism of three legs from shoulder to wrist; its singularities are not "
     "all the robot's."),
    ("erratum n",
     "a misprint of the paper corrected by clavel, numbered in docs/CONVENTIONS.md."),
)

_PLAIN_CLAIMS = {
    "(16)": "The robot loses a direction of motion where its workspace ends.",
    "(17)": "A leg fully stretched or fully folded loses a direction of motion (at the bottom and the top of "
            "the workspace).",
    "(18)": "So does a forearm lying along its motor's axis.",
    "(19)": "All three forearms along their motors' axes: the motors would lose control of the platform.",
    "(19) needs r = R": "That needs a platform as large as the base.",
    "(20)": "Every forearm in the platform's plane: the motors lose control of the platform.",
    "(26)": "The virtual tripod loses a direction when a leg folds completely.",
    "(27)": "The virtual tripod is singular with the platform in the base plane.",
    "(28)": "A platform as large as the base makes the virtual tripod singular everywhere.",
    "intermediate = conventional": "Do the virtual tripod's singular poses coincide with the robot's own?",
    "type 1 on the boundary, type 2 inside": "Losing a direction happens at the workspace's edge; losing control "
                                             "of the platform happens inside it.",
}

_PAPER_ONLY = ("<p>The paper states this for its robot (equal legs on a circle); this robot is as built, "
               "with per-leg differences, so it is not reported here. The report of its nominal robot has it.</p>")


def _plain_branches(text: str) -> str:
    """"(branch 0)" in the analyses' texts -> the knees in words."""
    def words(m: re.Match[str]) -> str:
        knees = branch_name(int(m.group(1)))
        return "every knee out" if set(knees) == {"out"} else (
            "every knee in" if set(knees) == {"in"} else "knees " + ", ".join(knees))
    return re.sub(r"\bbranch (\d)\b", words, text)


def _yes_no(x: Optional[bool], neutral: bool = False) -> str:
    """yes / no / n/a, coloured good (green), bad (red) or neutral (grey; always when ``neutral``:
    a fact, neither good nor bad)."""
    if x is None:
        return '<span class="neutral">n/a</span>'
    if neutral:
        return f'<span class="neutral">{"yes" if x else "no"}</span>'
    return '<span class="yes">yes</span>' if x else '<span class="no">no</span>'


def _pct(x: object) -> str:
    return f"{100 * float(x):.2g} %" if isinstance(x, (int, float)) else esc(x)


def _why_not(c: an.ClaimRow) -> str:
    """Why a claim is not confirmed for this robot, from its measurements (plain text)."""
    n = c.numbers
    try:
        if c.condition == "(26)":
            return (f"a folded leg's c_i is |a - b| = {num(float(n['c_at_contracted']) * MM, 4)} mm, never 0 (the "
                    f"smallest over regular samples: {num(float(n['c_min_regular_samples']) * MM, 4)} mm), so "
                    f"(26) flags {_pct(n['folded_points_flagged'])} of the folded boundary points")
        if c.condition == "(27)":
            return (f"on the slice p_z = 0, {_pct(n['type2_fraction'])} of its {n['reachable_nodes']} reachable "
                    f"nodes are singular for the robot (smallest |det J_p| = {num(float(n['min_abs_det_direct']), 3)})")
        if c.condition == "intermediate = conventional":
            return (f"(26) flags {_pct(n['type1_flagged_by_26'])} of the {n['type1_poses']} type-1 poses and "
                    f"(26)-(28) together {_pct(n['type1_flagged_by_any'])}; (27)-(28) flag "
                    f"{_pct(n['type2_flagged_by_27_28'])} of the {n['type2_poses']} type-2 poses")
    except (KeyError, TypeError, ValueError):
        pass
    return "measured: " + "; ".join(f"{k.replace('_', ' ')} = {v if isinstance(v, str) else num(float(v), 4)}"
                                    for k, v in n.items())


def _swatches(items: Sequence[tuple[str, str]]) -> str:
    return ('<div class="legend note">' + "".join(f'<span class="sw" style="background:{c}"></span>{esc(t)}'
                                                  for c, t in items) + "</div>")


@dataclass
class Report:
    """The report: ``html`` (the whole file), ``figures`` (the SVG bytes of each figure by key),
    ``drawn`` (what each figure's axes plot, :func:`clavel.report.figures.drawn`, by key) and
    ``scene_html`` (the interactive 3D figure's own page, None if it could not be built)."""

    html: str
    figures: dict[str, bytes] = field(default_factory=dict)
    drawn: dict[str, list[Drawn]] = field(default_factory=dict)
    scene_html: Optional[str] = None

    def write(self, path: str | Path) -> Path:
        """Writes the HTML file; returns its path."""
        p = Path(path)
        p.write_text(self.html, encoding="utf-8")
        return p


class ReportBuilder:
    """Builds the sections of the report of ``robot`` (called ``name``); ``quick`` for coarser grids.
    :meth:`figure` embeds a figure, :meth:`section` adds a section."""

    def __init__(self, robot: Delta, name: str = "robot", progress: Callable[[str], None] | None = None,
                 quick: bool = False) -> None:
        self.robot = robot
        self.name = name
        self.quick = quick
        #: A printer's bed, m in the base frame (build_report's ``bed_z``), or None.
        self.bed_z: Optional[float] = None
        #: Sentences naming the values assumed (build_report's ``assumed``), shown in the robot's section.
        self.assumed: Sequence[str] = ()
        self.sections: list[tuple[str, str]] = []
        self.figures: dict[str, bytes] = {}
        self.drawn: dict[str, list[Drawn]] = {}
        self.scene_html: Optional[str] = None
        self.progress = progress or (lambda message: None)
        self.cylinder: Optional[an.Cylinder] = None
        self.envelope: Optional[an.Envelope] = None
        self.box: Optional[an.InscribedBox] = None
        #: The key numbers the page opens with: (what, value, verdict) with HTML text and verdict
        #: "good", "neutral" or "bad" (or "" for a plain number); a section from elsewhere may add
        #: its own (:meth:`key_number`).
        self.summary: list[tuple[str, str, str]] = []
        self.home_condition: Optional[float] = None

    def key_number(self, what: str, value: str, verdict: str = "") -> None:
        """Adds a line to the summary at the top of the page (``what`` and ``value`` are HTML;
        ``verdict``: "good", "neutral", "bad" or "")."""
        if verdict not in ("", "good", "neutral", "bad"):
            raise ValueError(f"verdict must be 'good', 'neutral', 'bad' or '', got {verdict!r}")
        self.summary.append((what, value, verdict))

    def section(self, title: str, body: str) -> None:
        """Adds a section (``body`` is HTML)."""
        self.sections.append((title, body))

    def figure(self, key: str, fig: Figure, caption: str, format: str = "svg") -> str:
        """Embeds a matplotlib figure under ``key`` as SVG (or ``format="png"``); returns its HTML."""
        if format not in ("svg", "png"):
            raise ValueError(f"format must be 'svg' or 'png', got {format!r}")
        self.drawn[key] = figures.drawn(fig)
        data = figures.svg_bytes(fig) if format == "svg" else figures.png_bytes(fig)
        self.figures[key] = data
        b64 = base64.b64encode(data).decode("ascii")
        mime = "image/svg+xml" if format == "svg" else "image/png"
        return (f'<figure><img alt="{esc(caption)}" data-figure="{esc(key)}" '
                f'src="data:{mime};base64,{b64}"><figcaption>{esc(caption)}</figcaption></figure>')

    # -- the model ----------------------------------------------------------------------------------
    def robot_section(self) -> None:
        r = self.robot
        legs = ", ".join(num(math.degrees(x), 6) for x in r.leg_angles)
        rows = [
            ["base radius (R)", f"{num(r.base_radius * MM, 6)} mm", "from the base centre to each motor's joint A_i"],
            ["platform radius (r)", f"{num(r.platform_radius * MM, 6)} mm",
             "from the platform centre to each forearm's joint C_i"],
            ["upper arm (a)", f"{num(r.upper_arm * MM, 6)} mm", "motor joint to elbow, |A_i B_i|"],
            ["forearm (b)", f"{num(r.forearm * MM, 6)} mm", "elbow to platform joint, the parallelogram's long side"],
            ["leg angles (phi_i)", f"{legs} deg", "counter-clockwise from +x seen from above"],
        ]
        body = table(["quantity (symbol)", "value", "meaning"], rows)
        if not r.is_ideal:
            body += ("<p>This robot is as built: the values above are its nominal robot's, and each leg "
                     "differs from them as below (base frame, mm; directions unitless).</p>")
            leg_rows = [[f'<span style="color:{LEG_COLOURS[i]}">&#9632;</span> {i + 1}', vec(leg.shoulder, scale=MM),
                         vec(leg.axis), vec(leg.zero_direction), num(leg.upper_arm * MM, 6), num(leg.forearm * MM, 6),
                         vec(leg.platform_joint, scale=MM)] for i, leg in enumerate(r.legs)]
            body += table(["leg", "shoulder A_i (mm)", "motor axis", "arm at theta1 = 0", "a_i (mm)", "b_i (mm)",
                           "platform joint c_i (mm)"], leg_rows)
        if r.limits is not None:
            lim = r.limits
            lim_rows = []
            for i in range(3):
                act = "none" if lim.actuator is None else (
                    f"{num(math.degrees(lim.actuator[i][0]), 6)} to {num(math.degrees(lim.actuator[i][1]), 6)} deg")

                def cone(c: Optional[Sequence[float]]) -> str:
                    return "none" if c is None or c[i] >= math.pi else f"{num(math.degrees(c[i]), 6)} deg"
                lim_rows.append([str(i + 1), act, cone(lim.elbow_cone), cone(lim.platform_cone)])
            body += "<p>Joint limits (every analysis below respects them):</p>"
            body += table(["leg", "motor range", "elbow cone", "platform cone"], lim_rows)
        body += (
            "<p>Frames and angles (docs/CONVENTIONS.md): the base frame has z up and the base plane at z = 0; "
            "the platform hangs below (p<sub>z</sub> &lt; 0). theta1 is the motor angle, from the leg's "
            "x<sub>i</sub> axis toward z (up positive); theta2 the elbow angle, from the upper arm to the "
            "forearm's projection on the x<sub>i</sub>z<sub>i</sub> plane; theta3 from the motor axis "
            "y<sub>i</sub> to the forearm. Every knee out (sin theta2 &lt; 0) is the working mode analysed "
            "below. J<sub>p</sub> (eq. 14) has the forearms' unit vectors as rows; J<sub>theta</sub> = a "
            "diag(sin theta2 sin theta3) (eq. 15, sign corrected: erratum 2); J<sub>p</sub> v = "
            "J<sub>theta</sub> theta1_dot. Singularity verdicts use the tolerance "
            f"{DEFAULT_TOLERANCE:g} on dimensionless measures.</p>")
        for note in self.assumed:  # values the robot's source does not give (clavel.report.printer)
            body += f'<p class="note assumed"><b>Assumed:</b> {esc(note)}.</p>'
        self.section(SECTIONS[0], body)

    def architectural_section(self) -> None:
        r = self.robot
        d = r.base_radius - r.platform_radius
        singular = r.is_architecturally_singular()
        phi = np.asarray(r.leg_angles)
        # det J^p = 8 (R - r)^2 p_z sum sin(phi_j - phi_i): its factor that the geometry fixes.
        legs_factor = math.sin(phi[1] - phi[0]) + math.sin(phi[2] - phi[1]) + math.sin(phi[0] - phi[2])
        e2 = 2 * d * (math.cos(phi[0]) - math.cos(phi[2]))
        body = (
            f"<p>A platform as large as the base (r = R, the paper's eq. 28) would make the robot's "
            f"virtual tripod singular in every pose. Here R - r = {num(d * MM, 6)} mm: it "
            f"<b>{'is' if singular else 'is not'}</b> ({'holds' if singular else 'does not hold'}).</p>"
            "<p class=\"note\">In the paper's terms (section 5): the virtual tripod's direct intermediate "
            "Jacobian has det J<sup>p</sup> = 8 (R - r)<sup>2</sup> p<sub>z</sub> (sin(phi2 - phi1) + "
            f"sin(phi3 - phi2) + sin(phi1 - phi3)), the leg factor being {num(legs_factor, 6)} here; its closed "
            f"form (eq. 29) divides by 2 (R - r)(cos phi1 - cos phi3), {num(e2 * MM, 6)} mm here. The robot's "
            "own J<sub>p</sub> and J<sub>theta</sub> need not be singular at r = R (erratum 6).</p>")
        self.section(SECTIONS[1], body)

    def jacobian_section(self) -> None:
        r = self.robot
        p = home_pose(r)
        if not np.isfinite(p).all():
            self.section(SECTIONS[2], "<p>No point of the z axis is reachable with every knee out.</p>")
            return
        pose = r.chain(p)
        j = r.jacobians(pose)
        s = r.singularity(pose)
        deg = np.degrees
        rows = [[f'<span style="color:{LEG_COLOURS[i]}">&#9632;</span> leg {i + 1}',
                 fixed(deg(pose.theta1[i]), 4, True), fixed(deg(pose.theta2[i]), 4, True),
                 fixed(deg(pose.theta3[i]), 4, True), fixed(np.diag(j.inverse)[i] * MM, 4, True)] for i in range(3)]
        body = (f"<p>The home pose: p = {vec(p, 3, MM)} mm, on the z axis halfway down the stretch of it the "
                "robot reaches with every knee out (the live view's home pose too).</p>")
        body += table(["leg", "motor theta1 (deg)", "elbow theta2 (deg)", "theta3 (deg)", "J_theta_ii (mm)"], rows)
        body += "<p>The direct Jacobian (dimensionless, base frame; row i is forearm i's unit vector):</p>"
        body += matrix(j.direct, name="J<sub>p</sub>")
        body += table(["quantity", "value"], [
            ["det J_p (zero: the motors lose control, type 2)", num(float(s.det_direct))],
            ["det J_theta (zero: a leg stretched or folded, type 1)", f"{num(float(s.det_inverse))} m^3"],
            ["condition number of J_p (2-norm)", num(float(s.direct_condition))],
            ["condition number of J = J_theta^-1 J_p (1 is isotropic)", num(float(s.platform_to_joint_condition))],
            ["smallest leg measure |sin theta2 sin theta3| (0 at type 1)", num(float(np.min(s.leg_measure)))],
            [f"singularity measure (0 singular, near a singularity below {MEASURE_MIN:g}; its smallest term)",
             f"{num(float(s.measure))} ({esc(str(s.measure_term))})"],
            ["classification", esc(s.summary())],
        ])
        self.home_condition = float(s.platform_to_joint_condition)
        v = np.array([0.1, 0.0, 0.0])
        rates = r.joint_rates(pose, v)
        load = 1.0 * GRAVITY
        tau = r.joint_torques(pose, [0.0, 0.0, load])
        body += (f"<p>Speeds: moving the platform at 0.1 m/s along x needs motor speeds theta1_dot = "
                 f"({', '.join(fixed(x, 4, True) for x in rates)}) rad/s. Forces: holding a 1 kg payload "
                 f"({num(load, 4)} N down) needs motor torques tau = ({', '.join(fixed(x, 4, True) for x in tau)}) "
                 "N m (tau = J_theta J_p^-T F with F the platform's push, here up).</p>")
        self.section(SECTIONS[2], body)

    # -- analyses -----------------------------------------------------------------------------------
    def postures_section(self) -> None:
        r = self.robot
        postures = an.named_postures(r)
        panels: list[tuple[str, Pose, set[int]]] = []
        rows: list[list[str]] = []
        for key, ps in postures.items():
            label = PLAIN_POSTURE_NAMES.get(key, ps.name)
            found = [(ps, label, ps.note)]
            if not ps.reachable and key == "forearms_in_platform_plane":
                # The paper's Fig 5 uses equal actuated angles; unequal ones may reach (20): a row
                # of its own, so that no row says both "reachable" and "no solution".
                others = an.condition20_postures(r)
                found = [(ps, f"{label}, as in the paper (equal motor angles)", ps.note)]
                if others:
                    found.append((others[0], f"{label}, with unequal motor angles",
                                  f"from the complete search of condition (20) ({len(others)} poses found)"))
            for shown, text, note in found:
                rows.append([esc(text), _yes_no(shown.reachable), esc(shown.kind or "-"),
                             "-" if shown.p is None else vec(shown.p, 2, MM)[1:-1], esc(_plain_branches(note))])
            shown = found[-1][0]
            if shown.reachable and shown.p is not None:
                pose = r.chain(shown.p, branch=int(shown.branch or 0))
                panels.append((f"{ps.name} ({ps.figure}, {ps.condition})", pose, set(range(3))))
        body = ("<p>The paper's three named postures (Figs. 3-5), found for this robot or shown out of reach. "
                "Class: inverse = a leg stretched or folded (type 1), direct = the motors lose control "
                "(type 2), combined = both.</p>")
        body += table(["posture", "reachable", "class", "p (mm)", "how found"], rows)
        if panels:
            body += self.figure("postures", figures.posture_figure(r, panels),
                                "The paper's singular postures for this robot (analogues of Figs 3-5); the legs in "
                                "the live view's colours.")
        self.section(SECTIONS[3], body)

    def workspace_section(self, condition_max: float, cells: int) -> None:
        r = self.robot
        self.progress("workspace volume")
        w = an.workspace(r, cells=cells, condition_max=condition_max)
        self.progress("certified envelope, cylinder and box")
        env = self.envelope = an.envelope(r, condition_max=condition_max, slabs=32, sectors=32)
        cyl = self.cylinder = an.inscribed_cylinder(r, env=env)
        box = self.box = an.inscribed_box(r, env=env)
        rows = [
            ["reachable volume (every knee out, below the base)",
             f"{num(w.volume, 5)} +- {num(w.volume_error, 2)} m^3"],
            [f"usable volume (condition number of J at most {condition_max:g})",
             f"{num(w.usable_volume, 5)} +- {num(w.usable_volume_error, 2)} m^3"],
            ["grid box (mm)", f"{vec(w.box_lo, 1, MM)} to {vec(w.box_hi, 1, MM)}"],
            [f"certified envelope (condition number at most {condition_max:g}, singularity measure at least "
             f"{env.measure_min:g})", f"{num(env.volume, 5)} m^3 in {env.slabs} x {env.sectors} cells, "
             f"{len(env.certificate)} proven boxes"],
            ["largest upright cylinder about z (inscribed cylinder)",
             f"radius {fixed(cyl.radius * MM, 2)} mm, z from {fixed(cyl.z_min * MM, 2)} to "
             f"{fixed(cyl.z_max * MM, 2)} mm, "
             f"{num(cyl.volume, 4)} m^3 (accuracy {num(cyl.accuracy * MM, 2)} mm)"],
            ["largest axis-aligned box centred on z (inscribed box)",
             f"{fixed(2 * box.half_widths[0] * MM, 2)} x {fixed(2 * box.half_widths[1] * MM, 2)} mm, z from "
             f"{fixed(box.z_min * MM, 2)} to {fixed(box.z_max * MM, 2)} mm, {num(box.volume, 4)} m^3"],
        ]
        body = table(["quantity", "value"], rows)
        self.key_number("reachable volume (every knee out)", f"{num(w.volume, 3)} m^3")
        self.key_number(f"usable volume (condition number at most {condition_max:g})",
                        f"{num(w.usable_volume, 3)} m^3 ({fixed(100 * w.usable_volume / w.volume, 0)} % of it)"
                        if w.volume > 0 else "none")
        self.key_number("inscribed cylinder (certified, for firmware limits)",
                        f"diameter {fixed(2 * cyl.radius * MM, 0)} mm, z from {fixed(cyl.z_min * MM, 0)} to "
                        f"{fixed(cyl.z_max * MM, 0)} mm" if cyl.radius > 0 else "none", "" if cyl.radius > 0 else "bad")
        self.key_number("inscribed box (certified)",
                        f"{fixed(2 * box.half_widths[0] * MM, 0)} x {fixed(2 * box.half_widths[1] * MM, 0)} x "
                        f"{fixed((box.z_max - box.z_min) * MM, 0)} mm, z from {fixed(box.z_min * MM, 0)} to "
                        f"{fixed(box.z_max * MM, 0)} mm" if box.volume > 0 else "none", "" if box.volume > 0 else "bad")
        body += ("<p class=\"note\">The volume is a mean over randomly shifted grids of "
                 f"{w.cells[0]} x {w.cells[1]} x {w.cells[2]} cells with its standard error. The cylinder and the "
                 "box are what firmware limits can use: every point inside them, as in the whole certified "
                 "envelope, is proven (interval arithmetic, docs/ANALYSIS.md) reachable with every knee out, "
                 f"away from singularities (singularity measure at least {env.measure_min:g}) and within the "
                 "condition bound.</p>")
        body += self.figure("envelope", figures.envelope_figure(env, cyl, box, bed_z=self.bed_z),
                            "The certified envelope from the side: the radii its cells reach at each height"
                            + (" above the bed (the bed's line at 0)" if self.bed_z is not None else "")
                            + ", the largest certified disc about the z axis, and the cylinder and box inside it.")
        body += self.scene_figure(cyl, box)
        self.section(SECTIONS[4], body)

    def scene_figure(self, cyl: an.Cylinder, box: an.InscribedBox) -> str:
        """The interactive 3D figure: the robot at the home pose in its workspace, with the
        inscribed cylinder and box (viser's offline page in an iframe; no network needed)."""
        r = self.robot
        p = home_pose(r)
        if not np.isfinite(p).all():
            return ""
        self.progress("interactive 3D figure")
        try:
            from ..view.layers import workspace_surface
            from ..view.scene import static_html

            page_html = static_html(r, p, r.ik(p), surface=workspace_surface(r, cells=36), cylinder=cyl, box=box,
                                    bed_z=self.bed_z)
            from ..view.scene import grid_step
        except ImportError as e:  # viser missing: the report stays complete without the 3D figure
            return f'<p class="note">The interactive 3D figure needs viser ({esc(e)}).</p>'
        self.scene_html = page_html
        lo, hi = an.bounding_box(r, "below")
        span = float(np.max(hi[:2] - lo[:2]))
        legend = _swatches([(c, f"leg {i + 1}") for i, c in enumerate(LEG_COLOURS)]
                           + [(WORKSPACE_COLOUR, "workspace boundary (its far side; its rim in the base plane "
                                                 "drawn)"),
                              (CYLINDER_COLOUR, "inscribed cylinder"), (BOX_COLOUR, "inscribed box"),
                              (GRID_COLOUR, f"scale: a grid of {grid_step(span) * MM:g} mm squares "
                                            + ("on the bed" if self.bed_z is not None else "under the workspace"))])
        return ('<figure><iframe class="scene3d" id="clavel-scene" title="the robot in its workspace, in 3D" '
                f'srcdoc="{_html.escape(page_html, quote=True)}"></iframe>'
                f"{legend}<figcaption>The robot at the home pose in its workspace (every knee out, below the "
                "base), in 3D: drag to turn, right-drag to pan, scroll to zoom. <code>clavel view</code> shows "
                "it live: drag the platform, set the motors, switch the layers.</figcaption></figure>")

    def slices_section(self, n: int, condition_max: float) -> None:
        r = self.robot
        lo, hi = an.bounding_box(r, "below")
        cyl, box = self.cylinder, self.box
        bed = self.bed_z is not None
        up = 0.0 if self.bed_z is None else -float(self.bed_z)  # m: a base-frame z plus this is above the bed
        quarters = np.linspace(lo[2], hi[2], 5)
        mid = 0.5 * (cyl.z_min + cyl.z_max) if cyl is not None and cyl.radius > 0 else float(quarters[2])
        zs = sorted({round(float(quarters[3]), 6), round(float(mid), 6), round(float(quarters[1]), 6)}, reverse=True)
        panels: list[SlicePanel] = []
        in_cylinder: list[NDArray[np.float64]] = []  # the condition numbers at the slices' nodes in it
        for z in zs:
            self.progress(f"slice z = {z * MM:.0f} mm")
            sl = an.horizontal_slice(r, float(z), n=n)
            if cyl is not None and cyl.radius > 0 and cyl.z_min <= z <= cyl.z_max:
                uu, vv = np.meshgrid(sl.u, sl.v)
                in_cylinder.append(sl.condition[np.hypot(uu, vv) <= cyl.radius])
            shapes: list[Shape] = []
            if cyl is not None and cyl.z_min <= z <= cyl.z_max:
                shapes.append(("circle", "inscribed cylinder", (0.0, 0.0, cyl.radius * MM)))
            if box is not None and box.z_min <= z <= box.z_max:
                hx, hy = box.half_widths[0] * MM, box.half_widths[1] * MM
                shapes.append(("rect", "inscribed box", (-hx, -hy, 2 * hx, 2 * hy)))
            panels.append({"u": sl.u * MM, "v": sl.v * MM, "condition": sl.condition, "measure": sl.measure,
                           "xlabel": "x (mm)", "ylabel": "y (mm)", "title": self._height_title(z),
                           "loci": self._loci(sl), "shapes": shapes})
        where = (f"{', '.join(fixed((z + up) * MM, 0) for z in zs)} mm above the bed (z = "
                 f"{', '.join(fixed(z * MM, 0) for z in zs)} mm in clavel's base frame)" if bed
                 else f"{', '.join(fixed(z * MM, 0) for z in zs)} mm")
        figs = self.figure("slices_z", figures.slices_figure(panels, condition_max=condition_max),
                           f"Horizontal slices at {where}, every knee out; "
                           "white: out of reach. Where the colour darkens the robot moves unevenly; the red edge is "
                           "where a leg stretches or folds (type 1), black points where the motors lose control "
                           f"(type 2); hatched: near a singularity (singularity measure below {MEASURE_MIN:g}), "
                           "whatever the colour.")
        self.progress("vertical slice")
        sl = an.vertical_slice(r, 0.0, n=n)
        if cyl is not None and cyl.radius > 0:
            uu, vv = np.meshgrid(sl.u, sl.v)
            in_cylinder.append(sl.condition[(np.abs(uu) <= cyl.radius) & (vv >= cyl.z_min) & (vv <= cyl.z_max)])
        if self.home_condition is not None:
            self.key_number("condition number of J = J_theta^-1 J_p at the home pose (1 is isotropic)",
                            num(self.home_condition, 3))
        if in_cylinder and np.concatenate(in_cylinder).size:
            worst = float(np.max(np.concatenate(in_cylinder)))
            self.key_number("worst condition number in the inscribed cylinder (at the slices' nodes in it)",
                            f"{num(worst, 3)} (bound {condition_max:g})", "good" if worst <= condition_max else "bad")
        shapes = []
        if cyl is not None and cyl.radius > 0:
            shapes.append(("rect", "inscribed cylinder", (-cyl.radius * MM, (cyl.z_min + up) * MM,
                                                          2 * cyl.radius * MM, (cyl.z_max - cyl.z_min) * MM)))
        if box is not None:
            hx = box.half_widths[0] * MM
            shapes.append(("rect", "inscribed box", (-hx, (box.z_min + up) * MM, 2 * hx,
                                                     (box.z_max - box.z_min) * MM)))
        loci = [(label, np.asarray(uv, dtype=np.float64).reshape(-1, 2) + np.array([0.0, up * MM]), colour)
                for label, uv, colour in self._loci(sl)]
        panel: SlicePanel = {"u": sl.u * MM, "v": (sl.v + up) * MM, "condition": sl.condition,
                             "measure": sl.measure, "xlabel": "x (mm)",
                             "ylabel": "height above the bed (mm)" if bed else "z (mm)",
                             "title": "vertical slice through the z axis (y = 0)",
                             "loci": loci, "shapes": shapes}
        if bed:
            panel["levels"] = [("the bed", 0.0, figures.BED_COLOUR)]
        figs += self.figure("slice_xz", figures.slices_figure([panel], condition_max=condition_max, panel_height=4.4),
                            "The plane y = 0, every knee out, on the same colour scale and with the same "
                            "hatching near a singularity"
                            + (f"; heights above the bed ({fixed(up * MM, 1)} mm below the shoulders' plane), "
                               "the bed's line at 0." if bed else "."))
        body = (f"<p>Colour: {esc(CONDITION_SCALE_TEXT)}. The white line is the usable limit (condition number "
                f"{condition_max:g}); dashed outlines are the inscribed cylinder and box where the slice cuts them. "
                f"Hatched: the poses near a singularity, whose singularity measure is below {MEASURE_MIN:g} "
                "(the smallest of the legs' |sin theta2 sin theta3| and of the smallest singular value of J_p; "
                "docs/CONVENTIONS.md), whatever their colour: the condition number stays small where every leg "
                "nears its stretch together, the measure does not. "
                "Red points: where a leg stretches or folds (the type-1 locus, det J_theta = 0, located on the "
                "slice's edge by bisection); black points: where the motors lose control of the platform (the type-2 "
                "locus, det J_p = 0, located by root finding between grid nodes of opposite sign).</p>") + figs
        self.section(SECTIONS[5], body)

    def _height_title(self, z: float) -> str:
        """A horizontal slice's name: its height above the bed for a printer's frame, else z (base frame)."""
        if self.bed_z is None:
            return f"z = {fixed(z * MM, 0)} mm"
        return f"{fixed((z - self.bed_z) * MM, 0)} mm above the bed"

    def _loci(self, sl: an.Slice) -> list[tuple[str, NDArray[np.float64], str]]:
        inv = an.inverse_locus(self.robot, sl)
        dirl = an.direct_locus(self.robot, sl)
        return [("a leg stretched or folded (type-1 locus)", inv.uv * MM, TYPE1_COLOUR),
                ("the motors lose control (type-2 locus)", dirl.uv * MM, TYPE2_COLOUR)]

    def claims_section(self) -> None:
        self.progress("the paper's claims")
        rows = an.paper_claims(self.robot)
        def cond(c: an.ClaimRow) -> str:
            return c.condition if c.condition.startswith("(") else f"({c.condition})"

        def reading(c: an.ClaimRow) -> str:
            text = esc(_plain_branches(c.note))
            if c.holds is False:
                text = f"<b>Not confirmed: {esc(_why_not(c))}.</b> {text}"
            return text

        body_rows = [[esc(_PLAIN_CLAIMS.get(c.condition, "")), f"{esc(c.statement)} <span class=\"note\">"
                      f"{esc(cond(c))}</span>", _yes_no(c.occurs, neutral=True), _yes_no(c.holds),
                      esc(_plain_branches(c.where_text)), reading(c)] for c in rows]
        body = ("<p>Each of the paper's conditions and claims, checked on this robot by measurement "
                "(slices and their loci, complete searches of conditions (18)-(20), random regular poses; "
                "docs/ANALYSIS.md). \"occurs\" (grey: a fact, neither good nor bad): the condition is met somewhere in "
                "reach; \"confirmed\": the paper's statement holds for this robot (green), does not (red, with why) "
                "or has nothing to test (n/a, grey).</p>")
        body += table(["in plain words", "the paper's statement (condition)", "occurs", "confirmed", "where",
                       "reading"], body_rows, cls="claims")
        confirmed = sum(c.holds is True for c in rows)
        failed = [c.condition for c in rows if c.holds is False]
        self.key_number("the paper's claims for this robot",
                        f"{confirmed} confirmed, {len(failed)} not confirmed"
                        + (f" ({esc('; '.join(failed))})" if failed else "")
                        + f", {len(rows) - confirmed - len(failed)} with nothing to test",
                        "bad" if failed else "good")
        self.section(SECTIONS[6], body)


def _robot_line(robot: Delta) -> str:
    """The robot in the report's units: R, r, a, b in mm and the leg angles in degrees."""
    legs = ", ".join(num(math.degrees(x), 4) for x in robot.leg_angles)
    return (f"R = {num(robot.base_radius * MM, 6)} mm, r = {num(robot.platform_radius * MM, 6)} mm, "
            f"a = {num(robot.upper_arm * MM, 6)} mm, b = {num(robot.forearm * MM, 6)} mm, legs at {legs} deg")


_VERDICT = {"good": "yes", "neutral": "neutral", "bad": "no", "": ""}


def _summary(b: ReportBuilder) -> str:
    """The key numbers, first on the page (what each section found, in its own words)."""
    if not b.summary:
        return ""
    rows = "".join(f'<tr><td>{what}</td><td><span class="{_VERDICT[verdict]}">{value}</span></td></tr>'
                   for what, value, verdict in b.summary)
    return (f'<div class="summary" id="summary"><h2>In short</h2><table><tbody>{rows}</tbody></table>'
            '<p class="note">Each number is explained in its section below.</p></div>')


def _glossary() -> str:
    items = "".join(f"<dt>{esc(t)}</dt><dd>{esc(d)}</dd>" for t, d in _GLOSSARY)
    return (f"<details class=\"glossary\"><summary><b>How to read this report</b>: the words it uses, the paper's terms in "
            f"brackets</summary><dl class=\"glossary\">{items}</dl></details>")


def build_report(robot: Delta, name: str = "robot", *, quick: bool = False,
                 condition_max: float = DEFAULT_CONDITION_MAX,
                 progress: Callable[[str], None] | None = None,
                 extra_sections: Sequence[Callable[[ReportBuilder], Optional[tuple[str, str]]]] = (),
                 bed_z: Optional[float] = None, assumed: Sequence[str] = ()) -> Report:
    """Builds the report of ``robot`` (called ``name`` in its title).

    ``quick``: coarser grids (for tests and previews; the numbers are then less accurate).
    ``condition_max``: the bound on the condition number of J = J_theta^-1 J_p that defines
    the usable workspace. ``progress(message)`` is called before each long step.
    ``extra_sections``: functions ``render(builder) -> (title, body_html)`` (or None to add
    nothing) whose sections follow the report's own (:class:`ReportBuilder`). ``bed_z``: a
    printer's bed, m in the base frame (:mod:`clavel.report.printer`): the 3D figure's grid is
    drawn on it. ``assumed``: sentences naming the robot's values its source does not give,
    flagged in the robot's section.
    """
    b = ReportBuilder(robot, name, progress, quick)
    b.bed_z = bed_z
    b.assumed = tuple(assumed)
    b.robot_section()
    if robot.is_ideal:
        b.architectural_section()
    else:
        b.section(SECTIONS[1], _PAPER_ONLY)
    b.jacobian_section()
    if robot.is_ideal:
        b.postures_section()
    else:
        b.section(SECTIONS[3], _PAPER_ONLY)
    b.workspace_section(condition_max, cells=48 if quick else 128)
    b.slices_section(n=81 if quick else 201, condition_max=condition_max)
    if robot.is_ideal:
        b.claims_section()
    else:
        b.section(SECTIONS[6], _PAPER_ONLY)
    for render in extra_sections:
        made = render(b)
        if made is not None:
            b.section(*made)
    note = (f"clavel {__version__}; {_robot_line(robot)}" if robot.is_ideal
            else f"clavel {__version__}; a robot as built, nominally {_robot_line(robot.nominal)}")
    return Report(html=page(f"clavel report: {name}", b.sections, _summary(b) + _glossary(), note), figures=b.figures,
                  drawn=b.drawn, scene_html=b.scene_html)
