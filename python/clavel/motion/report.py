"""The report's motion section: a pick-and-place cycle's torques and speeds, the motor sizing
table, and the worst-case maps over the usable workspace, as HTML with embedded PNG figures.

:func:`motion_section` returns ``(html, figures)``; ``clavel.report`` can place the HTML in its
page (it is one ``<section>``) and keep the PNG bytes of ``figures`` beside its own. The figures
are drawn in the report's style (:func:`clavel.report.figures.new_figure`: its font scale, at the
page's width) at :data:`FIGURE_DPI`, 1.6 times the page's pixels, so a browser never stretches them.
Speeds in one palette (:data:`SPEED_CMAP`), torques in another (:data:`TORQUE_CMAP`); the maps'
log scale is clipped at the :data:`CLIP_PERCENTILE` percentile (stated in each caption), since
a few nodes next to the usable limit, where the torques soar, would take the whole scale; their
colour bars are as tall as the maps. Legs whose curves coincide (2 and 3 on a cycle along x)
are said so in the legend and the caption.
"""

from __future__ import annotations

import base64
import html
from typing import TYPE_CHECKING, Any, Callable, Optional, Sequence

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..report._html import fixed, num
from ..report.figures import (LEG_COLOURS, MM, PAGE_WIDTH_IN, Shape, new_figure, png_bytes, robust_range,
                              style)
from ..report.sections import ReportBuilder
from ..robot import Delta
from .dynamics import InverseDynamics
from .params import DynamicParams
from .paths import pick_and_place
from .sizing import cycle_sizing, workspace_sizing
from .timelaw import JerkLimited, Trajectory, timed

if TYPE_CHECKING:
    from .drives import MotorCatalogue, MotorFit

__all__ = ["motion_section", "motion_page", "cycle_figure", "map_figure", "default_cycle_centre", "coinciding"]


def default_cycle_centre(robot: Delta) -> NDArray[np.float64]:
    """A centre for the pick-and-place cycle: 40 % of the way down the reachable stretch of the
    z axis below the base (m)."""
    zs = -np.linspace(0.02, 1.0, 197) * robot.reach
    axis = np.stack([np.zeros_like(zs), np.zeros_like(zs), zs], -1)
    _, st = robot.ik(axis, return_status=True)
    ok = np.flatnonzero(st == 0)
    if not ok.size:
        return np.array([0.0, 0.0, -0.5 * robot.reach])
    centre: NDArray[np.float64] = axis[ok[int(0.4 * (len(ok) - 1))]]
    return centre


def coinciding(curves: NDArray[np.float64], rtol: float = 1e-9) -> dict[int, int]:
    """The legs whose curve lies on an earlier leg's: ``{j: i}`` with i < j when columns i and j
    of ``curves`` (n, 3) differ nowhere by more than ``rtol`` times the largest magnitude."""
    c = np.asarray(curves, dtype=float)
    scale = float(np.max(np.abs(c))) if c.size else 0.0
    out: dict[int, int] = {}
    for j in range(c.shape[1]):
        for i in range(j):
            if i not in out and np.all(np.abs(c[:, j] - c[:, i]) <= rtol * max(scale, 1e-300)):
                out[j] = i
                break
    return out


#: The colour map of each quantity of the maps: speeds in blues, torques in reds (one palette
#: per quantity in every figure; the conditioning maps keep theirs, clavel.view.style).
SPEED_CMAP = "YlGnBu"
TORQUE_CMAP = "YlOrRd"
#: The percentile at which the maps' colour scale is clipped: a few edge cells next to the
#: usable limit, where the torques soar, would otherwise take the whole scale.
CLIP_PERCENTILE = 99.0
#: The resolution of the motion figures (PNG): 1.6 pixels per pixel of the page at its width.
FIGURE_DPI = 160


def _legend_label(i: int, same: Optional[int]) -> str:
    return f"leg {i + 1}" if same is None else f"leg {i + 1} (the same curve as leg {same + 1})"


def cycle_figure(trajectory: Trajectory, motion: InverseDynamics, fit: Optional["MotorFit"] = None) -> Figure:
    """Speed, joint rates and torques along a cycle (three panels sharing time), in the report's
    style at the page's width. A leg whose curve lies exactly on another's is drawn dashed over
    it and its legend entry says so. ``fit`` (:func:`clavel.motion.drives.fit_motors`): a fourth
    panel, the motor's torque-speed envelope with the cycle's (speed, torque) points at the
    motor, per leg."""
    fig = new_figure(PAGE_WIDTH_IN, 6.6 if fit is None else 9.6)
    with style():
        if fit is None:
            axes = fig.subplots(3, 1, sharex=True)
        else:
            grid = fig.add_gridspec(4, 1, height_ratios=[1.0, 1.0, 1.0, 1.5])
            first = fig.add_subplot(grid[0])
            axes = [first] + [fig.add_subplot(grid[k], sharex=first) for k in (1, 2)]
            for ax in axes[:2]:
                ax.tick_params(labelbottom=False)
            _envelope_panel(fig.add_subplot(grid[3]), fit)
        t = trajectory.t
        axes[0].plot(t, trajectory.speed, color="k")
        axes[0].set_ylabel("|v| (m/s)")
        sames = []
        for ax, data, unit in ((axes[1], motion.theta1_dot, r"$\dot\theta_1$ (rad/s)"),
                               (axes[2], motion.torque, "torque at the arm (N m)")):
            same = coinciding(data)
            sames.append(same)
            for i in range(3):
                ax.plot(t, data[:, i], color=LEG_COLOURS[i], label=_legend_label(i, same.get(i)),
                        linestyle="-" if i not in same else (0, (4, 4)), lw=1.4)
            ax.set_ylabel(unit)
        axes[2].set_xlabel("t (s)")
        for ax in axes:
            ax.grid(alpha=0.3)
        fig.align_ylabels(axes)
        if sames[0] == sames[1]:  # one legend above the panels, outside the data
            fig.legend(*axes[2].get_legend_handles_labels(), loc="upper center", ncol=3, frameon=False,
                       bbox_to_anchor=(0.5, 1.0))
            fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.95))
        else:  # the legs coincide in one panel only: each panel says which
            for ax in axes[1:]:
                ax.legend(loc="upper right", ncol=3, frameon=False)
            fig.tight_layout()
    return fig


def _envelope_panel(ax: Any, fit: "MotorFit") -> None:
    """The motor's peak envelope and rated torque, and the cycle's |speed|, |torque| points at
    the motor (rpm, N m), per leg."""
    from .drives import RPM

    motor = fit.motor
    peak, rated = motor.outline()
    ax.plot(peak[:, 0] / RPM, peak[:, 1], color="k", lw=1.4, label="peak envelope")
    ax.plot(rated[:, 0] / RPM, rated[:, 1], color="k", lw=1.0, linestyle=(0, (4, 3)), label="rated torque")
    speed, torque = np.abs(fit.torques.motor_speed) / RPM, np.abs(fit.torques.motor_torque)
    for i in range(3):
        ax.plot(speed[:, i], torque[:, i], ".", ms=2.0, color=LEG_COLOURS[i], label=f"leg {i + 1} (cycle)")
    ax.set_xlabel("motor speed (rpm)")
    ax.set_ylabel("motor torque (N m)")
    verdict = "fits" if fit.fits else "does not fit"
    ax.set_title(f"{motor.name} at {fit.ratio_text}:1: {verdict}, margin {100 * fit.margin:.0f} % "
                 f"({fit.limiting})")
    ax.set_xlim(0, motor.max_speed / RPM * 1.05)
    ax.set_ylim(0, max(motor.peak_torque, float(torque.max())) * 1.08)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", ncol=2, frameon=False)


def map_figure(x_mm: NDArray[np.float64], z_mm: NDArray[np.float64], values: NDArray[np.float64], *, label: str,
               title: str = "", xlabel: str = "x (mm)", ylabel: str = "z (mm)", cmap: str = TORQUE_CMAP,
               shapes: Sequence[Shape] = (), envelope: Optional[NDArray[np.float64]] = None,
               percentile: float = CLIP_PERCENTILE) -> Figure:
    """A slice of a sizing map at the page's width: log colour scale from the smallest value to
    the ``percentile`` of the values (above it: the darkest colour, the colour bar's arrow), NaN
    (not usable) white; its colour bar as tall as the map. ``shapes``: the inscribed shapes'
    sections (:func:`clavel.report.figures.slices_figure`'s), ``envelope`` (m, 2) mm: the
    certified envelope's outline in the slice, drawn as a line."""
    from matplotlib.colors import LogNorm
    from matplotlib.lines import Line2D
    from mpl_toolkits.axes_grid1 import make_axes_locatable  # type: ignore[import-untyped]

    from ..report.figures import _shape_patches

    fig = new_figure(PAGE_WIDTH_IN, 0.5 * PAGE_WIDTH_IN)
    with style():
        ax = fig.add_subplot(1, 1, 1)
        lo, hi, _ = robust_range(values[values > 0] if np.isfinite(values).any() else values, percentile)
        norm = LogNorm(vmin=lo, vmax=max(hi, lo * (1 + 1e-9)), clip=False) if np.isfinite(lo) and lo > 0 else None
        mesh = ax.pcolormesh(x_mm, z_mm, np.ma.masked_invalid(values), shading="nearest", cmap=cmap, norm=norm,
                             rasterized=True)
        handles: dict[str, Any] = {}
        if envelope is not None and len(envelope):
            ax.plot(envelope[:, 0], envelope[:, 1], color="#08519c", lw=1.4)
            handles["envelope"] = Line2D([], [], color="#08519c", lw=1.4, label="certified envelope")
        _shape_patches(ax, shapes, handles)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_aspect("equal")
        if title:
            ax.set_title(title)
        cax = make_axes_locatable(ax).append_axes("right", size="2.5%", pad=0.12)
        cb = fig.colorbar(mesh, cax=cax, extend="max")
        cb.set_label(label)
        if handles:
            ax.legend(handles=list(handles.values()), loc="upper right", frameon=True, framealpha=0.85)
    return fig


def _img(data: bytes, caption: str, key: str) -> str:
    b64 = base64.b64encode(data).decode("ascii")
    return (f'<figure><img alt="{html.escape(caption)}" data-figure="{key}" src="data:image/png;base64,{b64}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def _table(header: list[str], rows: Sequence[Sequence[object]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def motion_section(robot: Delta, params: DynamicParams, *, speed: float = 2.0, acceleration: float = 30.0,
                   jerk: float = 1500.0, corner_radius: float = 0.0, condition_max: Optional[float] = 5.0,
                   grid: int = 161, dt: float = 1e-3,
                   motors: Optional["MotorCatalogue"] = None) -> tuple[str, dict[str, bytes]]:
    """The HTML ``<section>`` on motion and sizing, and its figures (name -> PNG bytes, drawn
    at :data:`FIGURE_DPI`: 1.6 times the page's pixels at its width).

    The cycle: the 25 / 305 / 25 mm pick-and-place cycle centred at
    :func:`default_cycle_centre`, corners rounded at ``corner_radius`` (m; 0: sharp, the motion
    stops at each), timed by the
    jerk-limited law (``speed`` m/s, ``acceleration`` m/s^2, ``jerk`` m/s^3). The maps: the
    vertical slice y = 0 on a ``grid`` x ``grid`` grid, worst cases for ``speed`` and
    ``acceleration``. ``motors`` (:func:`clavel.motion.drives.load_motors`): the fit of each of its
    motors at each of its gear ratios to the cycle, and the first one's envelope in the cycle's
    figure."""
    return _motion_section(robot, params, [], speed=speed, acceleration=acceleration, jerk=jerk,
                           corner_radius=corner_radius, condition_max=condition_max, grid=grid, dt=dt, motors=motors)


def _motion_section(robot: Delta, params: DynamicParams, summary: list[tuple[str, str, str]], *,
                    speed: float = 2.0, acceleration: float = 30.0, jerk: float = 1500.0, corner_radius: float = 0.0,
                    condition_max: Optional[float] = 5.0, grid: int = 161, dt: float = 1e-3,
                    shapes: Sequence[Shape] = (), envelope: Optional[NDArray[np.float64]] = None,
                    motors: Optional["MotorCatalogue"] = None) -> tuple[str, dict[str, bytes]]:
    """:func:`motion_section`, appending its key numbers to ``summary`` ((what, value, verdict),
    :meth:`clavel.report.ReportBuilder.key_number`), the maps with the inscribed ``shapes`` and
    the ``envelope`` outline (mm) of the plane y = 0 drawn."""
    figures: dict[str, bytes] = {}
    centre = default_cycle_centre(robot)
    path = pick_and_place(centre, corner_radius=corner_radius)
    tr = timed(path, JerkLimited(speed, acceleration, jerk), dt)
    parts = [f"<p>The simplified dynamic model (docs/DYNAMICS.md): translating mass {params.moving_mass:.4g} kg, "
             f"inertia about each actuator axis {', '.join(f'{x:.4g}' for x in params.arm_inertia(np.array([leg.upper_arm for leg in robot.legs]), np.array([leg.forearm for leg in robot.legs])))} "
             f"kg m<sup>2</sup> (of which the drives {', '.join(f'{x:.4g}' for x in params.reflected_inertia)}), "
             f"gear ratio {', '.join(f'{x:g}' for x in params.gear_ratio)}.</p>"]
    try:
        size = cycle_sizing(robot, params, tr)
    except Exception as e:  # the cycle may not fit this robot: say so, keep the maps
        parts.append(f"<p>The pick-and-place cycle at {np.round(centre * MM, 1).tolist()} mm does not run: "
                     f"{html.escape(str(e))}</p>")
        size = None
        summary.append(("pick-and-place cycle", "does not run on this robot", "bad"))
    if size is not None:
        peak = max(float(r["peak_torque_Nm"]) for r in size.rows())
        summary.append(("pick-and-place cycle 25 / 305 / 25 mm (jerk-limited, "
                        f"v &le; {speed:g} m/s, a &le; {acceleration:g} m/s<sup>2</sup>)",
                        f"cycle time {size.cycle_time:.3f} s, peak torque at the arm {peak:.3g} N m", ""))
        parts.append(f"<p>Pick-and-place cycle 25 / 305 / 25 mm and back, centred at "
                     f"({', '.join(f'{x * MM:.1f}' for x in centre)}) mm, "
                     + (f"corners rounded at {corner_radius * MM:g} mm, " if corner_radius > 0 else
                        "sharp corners (the motion stops at each), ") +
                     f"jerk-limited law (v &le; {speed:g} m/s, a &le; {acceleration:g} m/s<sup>2</sup>, "
                     f"j &le; {jerk:g} m/s<sup>3</sup>): cycle time {size.cycle_time:.3f} s.</p>")
        rows = [[r["actuator"], f"{r['peak_torque_Nm']:.3f}", f"{r['rms_torque_Nm']:.3f}",
                 f"{r['peak_speed_rad_s']:.3f}", f"{r['peak_power_W']:.1f}", f"{r['motor_peak_torque_Nm']:.4f}",
                 f"{r['motor_rms_torque_Nm']:.4f}", f"{r['motor_peak_rpm']:.0f}"] for r in size.rows()]
        parts.append(_table(["actuator", "peak torque (N m)", "RMS torque (N m)", "peak speed (rad/s)",
                             "peak power (W)", "motor peak torque (N m)", "motor RMS torque (N m)",
                             "motor peak speed (rpm)"], rows))
        fits = None
        if motors is not None:
            from .drives import catalogue_fits
            fits = catalogue_fits(robot, params, tr, motors)
            parts.append("<p>Catalogue motors at the candidate gear ratios (motor side, with the motors file's joint "
                         "friction and gearbox efficiency): a motor fits when the cycle's (speed, torque) points lie "
                         "within its peak envelope, its RMS torque within the rated torque and its speed within the "
                         "maximum; the margin is what the tightest of the three leaves.</p>")
            parts.append(_table(["motor", "gear ratio", "fits", "margin (%)", "limiting", "peak use (%)",
                                 "RMS use (%)", "speed use (%)"],
                                [[f.motor.name, f"{f.ratio_text}:1", "yes" if f.fits else "no",
                                  f"{100 * f.margin:.1f}", f.limiting, f"{100 * f.uses['peak']:.1f}",
                                  f"{100 * f.uses['rms']:.1f}", f"{100 * f.uses['speed']:.1f}"] for f in fits]))
        figures["motion-cycle"] = png_bytes(cycle_figure(tr, size.motion, fits[0] if fits else None),
                                            dpi=FIGURE_DPI)
        same = coinciding(size.motion.torque)
        note = "".join(f"; leg {j + 1}'s curves lie exactly on leg {i + 1}'s (the cycle is symmetric about their "
                       "bisecting plane), drawn dashed over them" for j, i in same.items())
        parts.append(_img(figures["motion-cycle"], "Speed, joint rates and arm torques along the cycle" + note,
                          "motion-cycle"))
    reach = robot.reach
    x = np.linspace(-reach, reach, grid)
    z = np.linspace(-reach, 0.0, grid)
    X, Z = np.meshgrid(x, z)
    pts = np.stack([X, np.zeros_like(X), Z], -1)
    ws = workspace_sizing(robot, params, pts, speed=speed, acceleration=acceleration, condition_max=condition_max)
    if ws.usable.any():
        bound = "" if condition_max is None else f" (condition number at most {condition_max:g})"
        for key, values, label, title, cmap in (
                ("motion-speed-gain", ws.speed_gain, "joint speed per Cartesian speed (rad/s per m/s)",
                 "Largest joint speed per unit Cartesian speed (worst direction)", SPEED_CMAP),
                ("motion-payload-gain", ws.payload_gain, "torque per newton of payload (N m per N)",
                 "Largest torque per newton of payload weight", TORQUE_CMAP),
                ("motion-worst-torque", ws.worst_torque, "worst torque at the arm (N m)",
                 f"Worst torque for |v| \u2264 {speed:g} m/s, |a| \u2264 {acceleration:g} m/s\u00b2", TORQUE_CMAP)):
            lo, hi, above = robust_range(values, CLIP_PERCENTILE)
            figures[key] = png_bytes(map_figure(x * MM, z * MM, values, label=label, cmap=cmap, shapes=shapes,
                                                envelope=envelope), dpi=FIGURE_DPI)
            drawn = "; ".join(x for x in ("the certified envelope (its largest disc about z at each height)"
                                          if envelope is not None else "",
                                          "the inscribed cylinder (dashed) and box (dash-dotted)" if shapes else "")
                              if x)
            parts.append(_img(figures[key], f"{title}, in the plane y = 0. Coloured: the usable nodes{bound}, "
                              f"{grid} x {grid} nodes {fixed(2 * reach * MM / (grid - 1), 0)} mm apart; white: out of "
                              f"reach or beyond the bound. Log colour scale from {num(lo, 3)} to {num(hi, 3)}, the "
                              f"{CLIP_PERCENTILE:g}th percentile: the {above} nodes above it (up to "
                              f"{num(float(np.nanmax(values)), 3)}, next to the usable limit) take the darkest "
                              "colour" + (f". Drawn: {drawn}" if drawn else "") + ".", key))
        rows = []
        for name, text, unit in (("speed_gain", "joint speed per Cartesian speed", "rad/s per m/s"),
                                 ("worst_speed", f"joint speed at {speed:g} m/s", "rad/s"),
                                 ("payload_gain", "torque per newton of payload", "N m/N"),
                                 ("worst_torque", "worst torque", "N m")):
            value, where = ws.worst(name)
            rows.append([text, f"{value:.4g} {unit}", "(" + ", ".join(f"{c * MM:.0f}" for c in where) + ") mm"])
        parts.append("<p>Worst cases over the usable part of the slice (condition number "
                     f"&le; {condition_max:g}):</p>" + _table(["quantity", "largest", "at"], rows))
    else:
        parts.append("<p>No usable node in the slice y = 0.</p>")
    body = "".join(parts)
    return f'<section id="motion-and-motor-sizing"><h2>Motion and motor sizing</h2>{body}</section>', figures


def _overlays(builder: ReportBuilder) -> tuple[list[Shape], Optional[NDArray[np.float64]]]:
    """The inscribed cylinder's and box's sections by the plane y = 0 and the certified
    envelope's outline in it (its largest disc about z at each height, both sides), mm."""
    shapes: list[Shape] = []
    cyl, box, env = builder.cylinder, builder.box, builder.envelope
    if cyl is not None and cyl.radius > 0:
        shapes.append(("rect", "inscribed cylinder", (-cyl.radius * MM, cyl.z_min * MM, 2 * cyl.radius * MM,
                                                      (cyl.z_max - cyl.z_min) * MM)))
    if box is not None and box.volume > 0:
        hx = box.half_widths[0] * MM
        shapes.append(("rect", "inscribed box", (-hx, box.z_min * MM, 2 * hx, (box.z_max - box.z_min) * MM)))
    outline = None
    if env is not None:
        z = env.z0 + np.arange(env.slabs + 1) * env.dz
        r = np.where(env.slab_radii > 0, env.slab_radii, np.nan)
        zz, rr = np.repeat(z, 2)[1:-1], np.repeat(r, 2)
        if np.isfinite(rr).any():
            outline = np.concatenate([np.column_stack([rr, zz]), np.column_stack([-rr[::-1], zz[::-1]]),
                                      [[rr[0], zz[0]]]]) * MM
    return shapes, outline


def report_section(params: DynamicParams, **kwargs: Any) -> Callable[[ReportBuilder], tuple[str, str]]:
    """The motion and motor-sizing section for :func:`clavel.report.build_report`'s
    ``extra_sections``: ``build_report(robot, extra_sections=[report_section(params)])``.
    ``kwargs`` go to :func:`motion_section`."""
    def render(builder: ReportBuilder) -> tuple[str, str]:
        summary: list[tuple[str, str, str]] = []
        shapes, envelope = _overlays(builder)
        section, _ = _motion_section(builder.robot, params, summary, shapes=shapes, envelope=envelope, **kwargs)
        for what, value, verdict in summary:
            builder.key_number(what, value, verdict)
        # The report gives the section its own heading: keep the body.
        body = section.split("</h2>", 1)[1].rsplit("</section>", 1)[0]
        return "Motion and motor sizing", body
    return render


def motion_page(robot: Delta, params: DynamicParams, title: str = "robot", **kwargs: Any) -> str:
    """A self-contained HTML page holding :func:`motion_section` alone (figures embedded); the
    full report carries it too (:func:`report_section`). ``kwargs`` go to :func:`motion_section`."""
    section, _ = motion_section(robot, params, **kwargs)
    style = ("body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em}"
             "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.2em .5em;text-align:right}"
             "img{max-width:100%}")
    return (f"<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>clavel motion: {html.escape(title)}</title>"
            f"<style>{style}</style></head><body><h1>clavel: motion and motor sizing of {html.escape(title)}</h1>"
            f"{section}</body></html>\n")
