"""The report's figures, drawn with matplotlib (the Agg backend, no display needed) and embedded
as SVG: text and lines stay vector, dense colour maps and point sets are rasterised inside the
SVG at :data:`RASTER_DPI` (:func:`svg_bytes`), so the figures stay sharp at the page's width.

Every figure function returns a matplotlib Figure. :func:`drawn` says what each axes of a figure
actually plots (finite colour-mesh cells, finite line and marker points), so a test can tell an
empty plot from a real one whatever its frame, colour bar and labels. Nothing here computes
kinematics: the poses come from :class:`clavel.Delta`, the colours and the conditioning scale
from :mod:`clavel.view.style` (the live view's).
"""

from __future__ import annotations

import io
from typing import TYPE_CHECKING, Any, Optional, Sequence, TypedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Rectangle  # noqa: E402
from matplotlib import patheffects  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter  # noqa: E402

from ..robot import MEASURE_MIN, Delta, Pose  # noqa: E402
from ..view.geometry import robot_points, sizes  # noqa: E402
from ..view.style import (BASE_COLOUR, BOX_COLOUR, CONDITION_CMAP, CONDITION_RANGE, CYLINDER_COLOUR,  # noqa: E402
                          LEG_COLOURS, NEAR_SINGULAR_COLOUR, PLATFORM_COLOUR)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.collections import QuadMesh
    from matplotlib.figure import Figure
    from matplotlib.typing import RcKeyType

    #: A 3D axes (mpl_toolkits.mplot3d's Axes3D: mpl_toolkits has no type information).
    Axes3D = Any

MM = 1e3
#: The resolution of the rasterised parts of the SVG figures.
RASTER_DPI = 200
#: The figures' width, inches: the page's text width at 100 px per inch.
PAGE_WIDTH_IN = 10.5

__all__ = ["svg_bytes", "png_bytes", "drawn", "posture_figure", "slices_figure", "draw_robot", "leg_legend_handles",
           "new_figure", "style", "robust_range", "shape_style", "LEG_COLOURS", "RASTER_DPI", "PAGE_WIDTH_IN"]

_STYLE: dict[RcKeyType, Any] = {"font.size": 10, "axes.titlesize": 10.5, "axes.labelsize": 10, "legend.fontsize": 9,
          "xtick.labelsize": 9, "ytick.labelsize": 9, "svg.hashsalt": "clavel", "axes.formatter.use_mathtext": False}


def _figure(width: float, height: float) -> Figure:
    with plt.rc_context(_STYLE):
        return plt.figure(figsize=(width, height))


def svg_bytes(fig: Figure) -> bytes:
    """The figure as SVG bytes (rasterised artists at :data:`RASTER_DPI`; and closes it). No
    date in the metadata: the same figure gives the same bytes."""
    buf = io.BytesIO()
    with plt.rc_context(_STYLE):
        fig.savefig(buf, format="svg", dpi=RASTER_DPI, bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    return buf.getvalue()


def png_bytes(fig: Figure, dpi: int = 110) -> bytes:
    """The figure as PNG bytes (and closes it)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


class Drawn(TypedDict):
    """What one axes draws (:func:`drawn`)."""

    title: str
    mesh_cells: int
    points: int
    lines: int
    near_regions: int
    #: The axes' y label.
    ylabel: str
    #: The heights (data y) of its level lines (a slice's ``levels``, the bed's line), in order.
    levels: list[float]


def drawn(fig: Figure) -> list[Drawn]:
    """What each plotting axes of ``fig`` draws (colour bars left out), one dict per axes:
    ``"title"``; ``"mesh_cells"``: finite cells of its colour meshes; ``"points"``: finite
    vertices of its lines and marker sets (2D and 3D); ``"lines"``: lines with at least two
    finite vertices; ``"near_regions"``: the hatched regions of poses near a singularity
    (:func:`slices_figure`). An all-NaN slice has 0 mesh cells however complete its frame looks."""
    out: list[Drawn] = []
    colorbar_axes = {getattr(getattr(a, "_colorbar", None), "ax", None) for a in fig.axes}
    for ax in fig.axes:
        if ax in colorbar_axes or getattr(ax, "_colorbar", None) is not None or ax.get_label() == "<colorbar>":
            continue
        cells = 0
        for coll in ax.collections:
            arr = coll.get_array() if hasattr(coll, "get_array") else None
            if arr is not None and type(coll).__name__ == "QuadMesh":
                a = np.ma.asarray(arr)
                cells += int(np.count_nonzero(np.isfinite(np.ma.filled(a.astype(float), np.nan))))
        points, lines = 0, 0
        for line in ax.get_lines():
            if hasattr(line, "get_data_3d"):
                xyz = np.asarray(line.get_data_3d(), dtype=float)
                finite = np.isfinite(xyz).all(axis=0)
            else:
                x, y = line.get_data()
                finite = np.isfinite(np.asarray(x, float)) & np.isfinite(np.asarray(y, float))
            n = int(np.count_nonzero(finite))
            points += n
            lines += int(n >= 2)
        for coll in ax.collections:
            if type(coll).__name__ in ("PathCollection", "Path3DCollection"):
                offs = np.asarray(getattr(coll, "_offsets3d", coll.get_offsets()), dtype=float)
                if offs.ndim == 2 and offs.shape[0] == 3 and hasattr(coll, "_offsets3d"):
                    offs = offs.T
                points += int(np.count_nonzero(np.isfinite(offs).all(axis=-1))) if offs.size else 0
        near = 0
        for coll in ax.collections:
            if coll.get_gid() == NEAR_SINGULAR_GID:
                near += sum(1 for path in coll.get_paths() if np.asarray(path.vertices).size)
        levels = [float(np.asarray(line.get_ydata(), dtype=float)[0]) for line in ax.get_lines()
                  if line.get_gid() == LEVEL_GID]
        out.append({"title": ax.get_title(), "mesh_cells": cells, "points": points, "lines": lines,
                    "near_regions": near, "ylabel": ax.get_ylabel(), "levels": levels})
    return out


# -- the robot in 3D --------------------------------------------------------------------------------
def draw_robot(ax: Axes3D, robot: Delta, pose: Pose, *, title: Optional[str] = None,
               highlight: Optional[set[int]] = None) -> None:
    """Draws one pose on a 3D axes: base and platform triangles, upper arms, the forearm
    parallelograms (two bars, offset along the shoulder axis), elbows; legs in the shared
    colours, at most four ticks per axis so that their labels stay apart."""
    pts = robot_points(robot, pose.p, pose.theta1)
    a, b, c, y = pts["A"] * MM, pts["B"] * MM, pts["C"] * MM, pts["Y"]
    base = np.vstack([a, a[:1]])
    plat = np.vstack([c, c[:1]])
    ax.plot(base[:, 0], base[:, 1], base[:, 2], color=BASE_COLOUR, lw=2.2)
    ax.plot(plat[:, 0], plat[:, 1], plat[:, 2], color=PLATFORM_COLOUR, lw=2.2)
    half = sizes(robot)["half_width"] * MM
    for i in range(3):
        colour = LEG_COLOURS[i]
        width = 3.2 if highlight and i in highlight else 2.2
        ax.plot(*zip(a[i], b[i]), color=colour, lw=width)
        for s in (-1.0, 1.0):
            ax.plot(*zip(b[i] + s * half * y[i], c[i] + s * half * y[i]), color=colour, lw=width * 0.55)
        ax.scatter(*b[i], color=colour, s=14, depthshade=False)
    ax.scatter(*(pts["P"] * MM), color="k", s=16, depthshade=False)
    allp = np.vstack([a, b, c])
    centre = 0.5 * (allp.max(0) + allp.min(0))
    span = max(float((allp.max(0) - allp.min(0)).max()), 1.0) * 0.55
    ax.set_xlim(centre[0] - span, centre[0] + span)
    ax.set_ylim(centre[1] - span, centre[1] + span)
    ax.set_zlim(centre[2] - span, centre[2] + span)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(nbins=3, steps=[1, 2, 2.5, 5, 10]))
    ax.tick_params(labelsize=8, pad=1)
    ax.set_xlabel("x (mm)", labelpad=2)
    ax.set_ylabel("y (mm)", labelpad=2)
    ax.set_zlabel("z (mm)", labelpad=2)
    if title:
        ax.set_title(title, fontsize=10)


def leg_legend_handles() -> list[Line2D]:
    """Legend entries: one per leg colour, the base and the platform."""
    return ([Line2D([], [], color=c, lw=2.5, label=f"leg {i + 1}") for i, c in enumerate(LEG_COLOURS)]
            + [Line2D([], [], color=BASE_COLOUR, lw=2.2, label="base"),
               Line2D([], [], color=PLATFORM_COLOUR, lw=2.2, label="platform")])


def posture_figure(robot: Delta, poses: Sequence[tuple[str, Pose, set[int]]]) -> Figure:
    """One 3D panel per (title, pose, legs to highlight), side by side across the page, with one
    legend of the leg colours under them."""
    n = max(len(poses), 1)
    fig = _figure(PAGE_WIDTH_IN, PAGE_WIDTH_IN / max(n, 2) + 0.9)
    with plt.rc_context(_STYLE):
        for k, (title, pose, legs) in enumerate(poses):
            ax = fig.add_subplot(1, n, k + 1, projection="3d")
            draw_robot(ax, robot, pose, title=title, highlight=legs)
            ax.view_init(elev=18, azim=-60)
        fig.legend(handles=leg_legend_handles(), loc="lower center", ncol=5, frameon=False,
                   bbox_to_anchor=(0.5, -0.02))
        fig.subplots_adjust(left=0.0, right=0.97, bottom=0.12, top=0.92, wspace=0.12)
    return fig


# -- slices -----------------------------------------------------------------------------------------
_OUTLINE: list[patheffects.AbstractPathEffect] = [patheffects.withStroke(linewidth=2.4, foreground="0.25")]


#: An inscribed shape's section on a slice, mm: ("circle", label, (cx, cy, r)) or
#: ("rect", label, (x0, y0, w, h)).
Shape = tuple[str, str, tuple[float, ...]]


class _PanelRequired(TypedDict):
    u: NDArray[np.floating[Any]]
    v: NDArray[np.floating[Any]]
    condition: NDArray[np.floating[Any]]
    xlabel: str
    ylabel: str
    title: str


class SlicePanel(_PanelRequired, total=False):
    """One panel of :func:`slices_figure`: ``u``, ``v`` (mm, 1-D), ``condition`` (nv, nu; NaN
    unreachable), the labels and title; optional ``measure`` (nv, nu; the singularity measure,
    NaN unreachable: nodes below :data:`clavel.MEASURE_MIN` are hatched), ``loci`` [(label,
    (m, 2) mm, colour)], ``shapes`` (:data:`Shape`) and ``levels`` [(label, v mm, colour)]:
    horizontal lines across the panel (a printer's bed on a vertical slice)."""

    measure: NDArray[np.floating[Any]]
    loci: Sequence[tuple[str, NDArray[np.floating[Any]], str]]
    shapes: Sequence[Shape]
    levels: Sequence[tuple[str, float, str]]


#: The gid of a panel's level lines (a slice's ``levels``: the bed), what :func:`drawn` reads.
LEVEL_GID = "level"
#: The colour of the bed's line.
BED_COLOUR = "#444444"

#: The gid of the hatched regions near a singularity (what :func:`drawn` counts).
NEAR_SINGULAR_GID = "near-singular"
#: Their legend entry.
NEAR_SINGULAR_LABEL = f"near a singularity (singularity measure below {MEASURE_MIN:g})"


def _near_singular(ax: Axes, u: NDArray[np.floating[Any]], v: NDArray[np.floating[Any]],
                   measure: NDArray[np.floating[Any]], handles: dict[str, Any]) -> None:
    """Hatches the nodes whose singularity measure is below MEASURE_MIN (the region between
    nodes split at the midpoints, as the colour mesh's cells are), whatever their colour."""
    mu = np.asarray(measure, dtype=float)
    with np.errstate(invalid="ignore"):
        near = np.isfinite(mu) & (mu < MEASURE_MIN)
    if not near.any() or len(u) < 2 or len(v) < 2:
        return
    with plt.rc_context({"hatch.color": NEAR_SINGULAR_COLOUR, "hatch.linewidth": 0.9}):
        cs = ax.contourf(u, v, near.astype(float), levels=[0.5, 1.5], colors="none", hatches=["////"])
    cs.set_gid(NEAR_SINGULAR_GID)
    cs.set_edgecolor(NEAR_SINGULAR_COLOUR)
    cs.set_linewidth(0.0)
    handles.setdefault("near", Patch(facecolor="none", edgecolor=NEAR_SINGULAR_COLOUR, hatch="////",
                                     label=NEAR_SINGULAR_LABEL))


def _condition_norm() -> LogNorm:
    return LogNorm(vmin=CONDITION_RANGE[0], vmax=CONDITION_RANGE[1], clip=True)


def shape_style(label: str) -> Any:
    """The line style of an inscribed shape in every figure and legend: the cylinder dashed, the
    box dash-dotted (whatever the section: a circle or a rectangle)."""
    return "--" if "cylinder" in label else (0, (5, 2, 1, 2))


def new_figure(width: float = PAGE_WIDTH_IN, height: float = 4.0) -> Figure:
    """An empty figure in the report's style (its font scale), ``width`` x ``height`` inches: at
    :data:`PAGE_WIDTH_IN` its text is the page's size when shown at the page's width."""
    return _figure(width, height)


def style() -> Any:
    """The report's matplotlib style, as a context manager (``with style(): ...``)."""
    return plt.rc_context(_STYLE)


def robust_range(values: NDArray[np.float64], percentile: float = 99.0) -> tuple[float, float, int]:
    """A colour range robust to a few extreme cells: (smallest finite value, the ``percentile``
    of the finite values, how many lie above it). (nan, nan, 0) without finite values."""
    v = np.asarray(values, dtype=float)
    finite = v[np.isfinite(v)]
    if not finite.size:
        return (float("nan"), float("nan"), 0)
    hi = float(np.percentile(finite, percentile))
    return (float(finite.min()), hi, int(np.count_nonzero(finite > hi)))


def _shape_patches(ax: Axes, shapes: Sequence[Shape], handles: dict[str, Any]) -> None:
    """Draws the inscribed shapes' sections: ("circle" | "rect", label, (x0, y0, w, h) or (cx, cy, r)) in mm."""
    for kind, label, geom in shapes:
        colour = CYLINDER_COLOUR if "cylinder" in label else BOX_COLOUR
        patch: Patch
        if kind == "circle":
            cx, cy, r = geom
            patch = Circle((cx, cy), r, fill=False, lw=1.6, ls=shape_style(label), ec=colour)
        else:
            x0, y0, w, h = geom
            patch = Rectangle((x0, y0), w, h, fill=False, lw=1.6, ls=shape_style(label), ec=colour)
        ax.add_patch(patch)
        handles.setdefault(label, Line2D([], [], color=colour, lw=1.6, ls=patch.get_linestyle(), label=label))


def slices_figure(panels: Sequence[SlicePanel], *, condition_max: Optional[float] = None,
                  columns: Optional[int] = None, panel_height: float = 3.6) -> Figure:
    """Slices side by side across the page, coloured by the condition number of J on one shared
    logarithmic scale (:data:`clavel.view.style.CONDITION_RANGE`), with one colour bar and one
    legend under the panels, outside the data.

    Each panel is a dict: ``u``, ``v`` (mm, 1-D), ``condition`` (nv, nu; NaN unreachable),
    ``xlabel``, ``ylabel``, ``title``; optional ``measure`` (nv, nu), the singularity measure:
    the nodes below :data:`clavel.MEASURE_MIN` are hatched, whatever their condition number (it
    stays small where every leg stretches together); ``loci``: [(label, (m, 2) mm, colour)] and
    ``shapes``: [("circle", label, (cx, cy, r)) or ("rect", label, (x0, y0, w, h))] in mm;
    ``levels``: [(label, v, colour)], horizontal lines at v mm (the bed on a vertical slice). With
    ``condition_max`` the bound of the usable workspace is drawn as a contour.
    """
    n = len(panels)
    cols = columns or n
    rows = int(np.ceil(n / cols))
    fig = _figure(PAGE_WIDTH_IN, rows * panel_height + 1.1)
    norm = _condition_norm()
    handles: dict[str, Any] = {}
    mesh: Optional[QuadMesh] = None
    with plt.rc_context(_STYLE):
        grid = fig.add_gridspec(rows, cols, left=0.07, right=0.88, bottom=0.2 if rows == 1 else 0.12, top=0.93,
                                wspace=0.28, hspace=0.35)
        for k, panel in enumerate(panels):
            ax = fig.add_subplot(grid[k // cols, k % cols])
            c = np.asarray(panel["condition"], dtype=float)
            c = np.where(np.isfinite(c), c, np.where(np.isnan(c), np.nan, CONDITION_RANGE[1]))
            mesh = ax.pcolormesh(panel["u"], panel["v"], np.ma.masked_invalid(c), shading="nearest",
                                 cmap=CONDITION_CMAP, norm=norm, rasterized=True)
            if condition_max is not None and np.isfinite(c).any():
                filled = np.where(np.isnan(c), CONDITION_RANGE[1] * 10, c)
                cs = ax.contour(panel["u"], panel["v"], filled, levels=[condition_max], colors="white",
                                linewidths=1.2, linestyles="-")
                cs.set_path_effects(_OUTLINE)
                if cs.allsegs and any(len(s) for s in cs.allsegs[0]):
                    handles.setdefault("usable", Line2D([], [], color="white", lw=1.2, path_effects=_OUTLINE,
                                                        label=f"usable limit (condition number {condition_max:g})"))
            if "measure" in panel:
                _near_singular(ax, panel["u"], panel["v"], panel["measure"], handles)
            for label, pts, colour in panel.get("loci", ()):
                pts = np.asarray(pts, dtype=float).reshape(-1, 2)
                if len(pts):
                    ax.plot(pts[:, 0], pts[:, 1], ".", ms=2.2, color=colour, rasterized=True)
                    handles.setdefault(label, Line2D([], [], ls="", marker="o", ms=5, color=colour, label=label))
            _shape_patches(ax, panel.get("shapes", ()), handles)
            for label, height, colour in panel.get("levels", ()):
                ax.axhline(float(height), color=colour, lw=1.6, ls="-", gid=LEVEL_GID)
                handles.setdefault(label, Line2D([], [], color=colour, lw=1.6, label=label))
            ax.set_xlabel(panel["xlabel"])
            ax.set_ylabel(panel["ylabel"])
            ax.set_aspect("equal")
            ax.set_title(panel["title"])
            ax.xaxis.set_major_locator(MaxNLocator(nbins=5))
            ax.yaxis.set_major_locator(MaxNLocator(nbins=5))
            ax.set_facecolor("white")
        assert mesh is not None  # there is a panel
        cax = fig.add_axes((0.905, 0.2 if rows == 1 else 0.12, 0.015, 0.73 if rows == 1 else 0.81))
        cb = fig.colorbar(mesh, cax=cax, extend="max")
        cb.set_label("condition number of J (log scale; 1 = isotropic)")
        cb.ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        cb.ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _pos: f"{value:g}"))
        cb.ax.yaxis.set_minor_formatter(NullFormatter())
        if handles:
            fig.legend(handles=list(handles.values()), loc="lower center", ncol=min(len(handles), 3), frameon=False,
                       bbox_to_anchor=(0.47, 0.0), markerscale=1.0)
    return fig


def envelope_figure(env: Any, cylinder: Any, box: Any, bed_z: Optional[float] = None) -> Figure:
    """The certified envelope seen from the side, in mm: per height slab, the polar radii its cells
    reach (the band between the smallest and the largest outer radius over the directions, its
    inner edge where the axis is out) and the largest disc about the axis, with the cylinder and
    the box cut from it. With ``bed_z`` (a printer's bed, m in the base frame) the heights are
    above the bed and the bed is drawn at 0; else they are the base frame's z."""
    fig = _figure(7.0, 3.6)
    ax = fig.add_subplot(1, 1, 1)
    mm = 1000.0
    off = 0.0 if bed_z is None else -float(bed_z)  # m added to a base-frame z
    z = env.z0 + off + (np.arange(env.slabs + 1)) * env.dz
    ok = env.rout > env.rin
    outer = np.where(ok, env.rout, np.nan)
    inner = np.where(ok, env.rin, np.nan)
    used = ok.any(axis=(1, 2))
    r_max = np.where(used, np.nanmax(np.where(ok, outer, -np.inf), axis=(1, 2)), np.nan)
    r_min = np.where(used, np.nanmin(np.where(ok, inner, np.inf), axis=(1, 2)), np.nan)
    disc = np.where(used, env.slab_radii, np.nan)

    def steps(v: NDArray[np.floating[Any]]) -> NDArray[np.floating[Any]]:
        return np.repeat(v, 2)

    zz = np.repeat(z, 2)[1:-1] * mm
    ax.fill_betweenx(zz, steps(r_min) * mm, steps(r_max) * mm, color="#9ecae1", alpha=0.6, lw=0,
                     label="certified cells (over the directions)")
    ax.plot(steps(disc) * mm, zz, color="#08519c", lw=1.2, label="largest certified disc about z")
    if cylinder.radius > 0:
        ax.add_patch(Rectangle((0, (cylinder.z_min + off) * mm), cylinder.radius * mm,
                               (cylinder.z_max - cylinder.z_min) * mm,
                               fill=False, ec=CYLINDER_COLOUR, lw=1.6, ls=shape_style("cylinder"), label="cylinder"))
    if box.volume > 0:
        hx = float(np.hypot(*box.half_widths))
        ax.add_patch(Rectangle((0, (box.z_min + off) * mm), hx * mm, (box.z_max - box.z_min) * mm, fill=False,
                               ec=BOX_COLOUR, lw=1.6, ls=shape_style("box"), label="box (to its corner)"))
    if bed_z is not None:
        ax.axhline(0.0, color=BED_COLOUR, lw=1.6, gid=LEVEL_GID, label="the bed")
    ax.set_xlabel("polar radius (mm)")
    ax.set_ylabel("z (mm)" if bed_z is None else "height above the bed (mm)")
    ax.set_xlim(left=0)
    ax.legend(loc="lower right", fontsize="small")
    return fig
