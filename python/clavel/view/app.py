"""``clavel view``: the live view. A local viser server (Python) and its bundled web client (the
browser): the robot to scale, a handle on the platform to drag it (inverse kinematics on the
knees chosen per leg), sliders for the motor angles (direct kinematics in the assembly mode
chosen), presets (the home pose, the paper's named postures), live readouts computed by the
library (:mod:`clavel.view.readout`), and the layers (workspace boundary, a conditioning slice,
its singular loci, the inscribed cylinder and box) that can be switched on and off.

:class:`Viewer` holds the server and the state; :meth:`Viewer.move_to`, :meth:`Viewer.set_angles`
and :meth:`Viewer.go_to_preset` do from Python what the controls do in the browser.
"""

from __future__ import annotations

import functools
import json
import math
import threading
import time
from typing import TYPE_CHECKING, Any, Callable, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from .. import analysis as an
from ..errors import InputError
from ..robot import ArrayLike, BranchLike, Delta, branch_index
from .layers import slice_layer, workspace_surface
from .poses import PresetPose, home_pose, preset_poses
from .readout import NEAR_CONDITION, Readout, fixed, fk_readout, ik_readout, readout_html
from .scene import HIDE_NOTICE_CSS, Layers, RobotDrawing, configure_lighting, quiet as _quiet, set_camera, xyz
from .style import (BOX_COLOUR, CONDITION_RANGE, CYLINDER_COLOUR, LEG_COLOURS, TYPE1_COLOUR, TYPE2_COLOUR,
                    WORKSPACE_COLOUR, condition_rgba)

if TYPE_CHECKING:  # imported by Viewer itself (the module docs of clavel.view)
    import viser

__all__ = ["Viewer", "LAYER_LABELS", "DRAG_SETTLE_S", "DRAG_PANEL_S"]

#: The layers' checkbox labels, by layer name.
LAYER_LABELS = {
    "workspace": "workspace boundary",
    "slice": "conditioning slice",
    "loci": "singular loci on the slice",
    "cylinder": "inscribed cylinder",
    "box": "inscribed box",
    "grid": "scale grid",
}


def _swatch(colour: str, label: str) -> str:
    return (f'<span style="white-space:nowrap;margin-right:.7em"><span style="display:inline-block;width:.9em;'
            f'height:.9em;background:{colour};border-radius:2px;vertical-align:middle;margin-right:.3em"></span>'
            f"{label}</span>")


def _colour_bar_html() -> str:
    """The shared conditioning scale as an HTML gradient with its ticks."""
    fr = np.linspace(0, 1, 11)
    lo, hi = CONDITION_RANGE
    stops = ", ".join(f"rgb({c[0]},{c[1]},{c[2]}) {100 * f:.0f}%"
                      for f, c in zip(fr, condition_rgba(lo * (hi / lo) ** fr)))
    return ('<div style="font-size:0.8em;padding:0 0.6em">'
            '<div>slice colour: condition number of J (1 = isotropic)</div>'
            f'<div style="height:.8em;background:linear-gradient(to right, {stops});border-radius:2px"></div>'
            '<div style="display:flex;justify-content:space-between"><span>1</span><span>10</span>'
            f"<span>{hi:g}+</span></div></div>")


class Viewer:
    """The live view of ``robot`` (called ``name``), served on ``host``:``port`` (0: a free
    port).

    ``payload_kg``: the initial payload of the torque readout; ``near_condition``: the
    condition number above which a regular pose is marked near a singularity; ``cells``: the
    grid of the workspace boundary surface; ``slice_n``: nodes per axis of the slice. The
    constructor returns once the robot, its first readout and the panel are served; the slice
    and the workspace boundary (:meth:`wait_for_scene`, about 2 s), then the inscribed cylinder
    and box (``inscribed``, a few seconds more; :meth:`wait_for_layers`) are computed in a
    background thread and appear when ready (``background=False``: all before the constructor
    returns). The background waits, so as not to slow a browser loading the view on the same
    machine, until a browser has connected and 1 s more, or ``layers_wait`` s without one.
    :attr:`url` is the address to open; :meth:`stop`
    ends the server.

    ``light_drag``: while the platform is dragged, the translucent layers and the slice
    (:attr:`Layers.DRAG_HIDDEN <clavel.view.scene.Layers.DRAG_HIDDEN>`) are hidden and each
    drag position's updates reach the browser as one batch, so that the drawn pose keeps up
    with the pointer where WebGL runs in software; the layers come back when the drag ends (or
    :data:`DRAG_SETTLE_S` after its last position). False: the whole scene throughout (what the
    view did before; bench/view.py compares the two).
    """

    def __init__(self, robot: Delta, name: str = "robot", *, host: str = "127.0.0.1", port: int = 8080,
                 payload_kg: float = 1.0, near_condition: float = NEAR_CONDITION, cells: int = 56,
                 slice_n: int = 121, inscribed: bool = True, background: bool = True,
                 convention: Optional[str] = None, shoulder_height: Optional[float] = None,
                 light_drag: bool = True, layers_wait: float = 8.0) -> None:
        import viser

        from .scene import check_host, free_port

        t0 = time.perf_counter()
        #: How long the start-up's phases took, s, by name: the constructor's ("server",
        #: "first_solve", "robot", "panel", "grid", "readout"; "total" the constructor's
        #: whole), then the background's ("slice", "workspace"): what bench/view.py reports.
        self.timings: dict[str, float] = {}

        def lap(name: str) -> None:
            self.timings[name] = time.perf_counter() - t0 - sum(self.timings.values())

        check_host(host)  # once, before viser (which retries a bad host on every port)
        #: The firmware's frame the readout also gives the platform in (``convention``, e.g.
        #: "klipper", with the shoulders ``shoulder_height`` m above the bed), or None.
        self.frame = None if convention in (None, "clavel") else robot.in_convention(convention, shoulder_height)
        self.robot = robot
        self.name = name
        self.near_condition = float(near_condition)
        self.slice_n = int(slice_n)
        self._lock = threading.RLock()
        self._drag_lock = threading.Lock()
        self._drag_pending: Optional[NDArray[np.float64]] = None
        #: How many drag positions were solved and shown (the others were replaced by newer ones).
        self.drags_shown = 0
        self.light_drag = bool(light_drag)
        self._last_drag = -math.inf  # time.monotonic() of the last drag event (light_drag)
        self._dragging = False  # whether the scene is the drag's lighter one
        self._drag_wake = threading.Event()
        self._panel_at = -math.inf  # time.monotonic() of the panel's last refresh in a drag
        self.panel_stale = False
        self._layers_ready = threading.Event()
        self._scene_ready = threading.Event()
        self._stopped = threading.Event()
        #: The inscribed cylinder and box once computed (:class:`clavel.analysis.Cylinder`, ...).
        self.cylinder: Optional[an.Cylinder] = None
        self.box: Optional[an.InscribedBox] = None
        self.server = _quiet(viser.ViserServer, host=host, port=port or free_port(host), verbose=False,
                             label=f"clavel: {name}")
        self.host = host
        self.port = int(self.server.get_port())
        lap("server")
        self.presets: list[PresetPose] = preset_poses(robot)
        home = home_pose(robot)
        if not np.isfinite(home).all():
            home = self._any_reachable()
        self._home = home
        scene = self.server.scene
        scene.set_up_direction("+z")
        configure_lighting(scene)
        set_camera(self.server.initial_camera, robot)
        first = ik_readout(robot, home, 0, payload_kg, self.near_condition)
        if first.p is None or first.theta1 is None:  # no reachable pose found to start from
            _quiet(self.server.stop)
            raise InputError(f"the view found no reachable pose of {name} to start from: {first.message}")
        self.readout: Readout = first
        self.last_pose: Readout = first
        lap("first_solve")
        self.drawing = RobotDrawing(scene, robot, first.p, first.theta1)
        self.handle = scene.add_transform_controls("/platform_handle", scale=0.3 * robot.reach, disable_rotations=True,
                                                   position=xyz(first.p), depth_test=False)
        self.layers = Layers(scene, robot)
        lap("robot")
        self._build_gui(payload_kg)
        lap("panel")
        bed = self.frame is not None and bool(self.frame.convention.bed_frame)
        self.grid_step = self.layers.set_grid(-float(shoulder_height) if bed and shoulder_height is not None else None,
                                              "the bed" if bed else None)
        lap("grid")
        self._show(first, source=None)
        lap("readout")
        self.timings["total"] = time.perf_counter() - t0
        # The slice, the workspace boundary and the inscribed shapes come after the first readout
        # (a browser that opens the view shows the robot and its readout while they are computed:
        # about 2 s of the start-up before, docs/VIEW.md).
        if background:
            client_seen = threading.Event()
            self.server.on_client_connect(lambda _client: client_seen.set())
            threading.Thread(target=self._build_layers, args=(cells, inscribed, client_seen, float(layers_wait)),
                             daemon=True, name="clavel-view-layers").start()
        else:
            self._build_layers(cells, inscribed)

    def _build_layers(self, cells: int, inscribed: bool, client_seen: Optional[threading.Event] = None,
                      wait: float = 0.0) -> None:
        """The slice and the workspace boundary (:meth:`wait_for_scene`), then the inscribed
        cylinder and box (:meth:`wait_for_layers`); after ``client_seen`` and 1 s more, or
        ``wait`` s without it."""
        if client_seen is not None and client_seen.wait(wait):
            self._stopped.wait(1.0)  # the browser shows its first readout meanwhile
        t = time.perf_counter()
        try:
            if not self._stopped.is_set():
                layer = slice_layer(self.robot, float(self.slice_z.value) * 1e-3, n=self.slice_n)
                with self._lock:
                    if not self.layers.handles["slice"] and not self._stopped.is_set():  # else the panel set one
                        self.layers.set_slice(layer)
                self.timings["slice"] = time.perf_counter() - t
            if not self._stopped.is_set():
                surface = workspace_surface(self.robot, cells=cells)
                with self._lock:
                    if not self._stopped.is_set():
                        self.layers.set_workspace(surface)
                self.timings["workspace"] = time.perf_counter() - t - self.timings["slice"]
        except Exception as e:  # noqa: BLE001 - shown in the panel, the view keeps running
            if not self._stopped.is_set():
                self.layer_status.content = f"Workspace boundary or slice: not available ({type(e).__name__}: {e})"
        finally:
            self._scene_ready.set()
        if not inscribed:
            if not self._stopped.is_set():
                self.layer_status.content = "Inscribed cylinder and box: not computed."
            self._layers_ready.set()
        else:
            self._inscribed()

    # -- setup --------------------------------------------------------------------------------------
    def _any_reachable(self) -> NDArray[np.float64]:
        lo, hi = an.bounding_box(self.robot)
        rng = np.random.default_rng(0)
        pts = rng.uniform(lo, hi, size=(20000, 3))
        _, st = self.robot.ik(pts, return_status=True)
        ok = pts[st == 0]
        found: NDArray[np.float64] = ok[0] if len(ok) else 0.5 * (lo + hi)
        return found

    def _build_gui(self, payload_kg: float) -> None:
        # The readout is the first pose's, reachable (__init__): it has the pose.
        assert self.readout.p is not None and self.readout.theta1 is not None
        gui = self.server.gui
        r = self.robot
        built = "as built (per-leg geometry)" if not r.is_ideal else "the paper's geometry"
        legend = "".join(_swatch(c, f"leg {i + 1}") for i, c in enumerate(LEG_COLOURS))
        layers = "".join(_swatch(c, t) for c, t in ((WORKSPACE_COLOUR, "workspace"),
                                                     (TYPE1_COLOUR, "type 1 locus"),
                                                     (TYPE2_COLOUR, "type 2 locus"),
                                                     (CYLINDER_COLOUR, "cylinder"), (BOX_COLOUR, "box")))
        # The style hides viser's notice "Software WebGL rendering detected" (by its id; only it),
        # which would cover the top left of the 3D view on a machine without a GPU.
        self.intro = gui.add_html(f"<style>{HIDE_NOTICE_CSS} {_PANEL_CSS}</style>"
                                  f'<div style="font-size:0.85em;padding:0 0.6em"><b>{self.name}</b>, {built}: drag '
                                  "the platform's arrows, type a target or set the motors.</div>")
        # The panel fits a 1400 x 900 window with the readout and the target open: the other
        # groups start folded (a click on a title opens it).
        with gui.add_folder("Colours", expand_by_default=False):
            self.legend = gui.add_html(f'<div id="clavel-legend" style="font-size:0.85em;padding:0 0.6em">'
                                       f"<div>{legend}</div><div>{layers}</div></div>")
        with gui.add_folder("Readout"):
            self.readout_html = gui.add_html(readout_html(self.readout, LEG_COLOURS))
        # A form: the typed target is solved when it is committed (Enter in a box, or the button),
        # not at each keystroke (typing 900 would solve 9, then 90, then 900).
        # In a firmware's frame the target is typed in its coordinates (the numbers its G-code and
        # ``clavel ik --convention`` take), and the labels say so.
        with gui.add_form("Move the platform (inverse kinematics)"
                          + ("" if self.frame is None else f", in {self.frame.convention.title}'s frame")
                          ) as self.target_form:
            p = self._to_frame(self.readout.p) * 1e3
            where = "mm" if self.frame is None else f"mm, {self.frame.convention.title}"
            self.target = [gui.add_number(f"target {axis} ({where})", float(round(v, 3)), step=1.0)
                           for axis, v in zip("xyz", p)]
            self.target_button = gui.add_button("move to the target (or Enter)")
        with gui.add_folder("Knees (the inverse kinematics' branch)", expand_by_default=False):
            self.knees = [gui.add_dropdown(f"knee, leg {i + 1}", ("out", "in"), initial_value="out") for i in range(3)]
        with gui.add_folder("Set the motors (direct kinematics)", expand_by_default=False):
            self.motors = [gui.add_slider(f"theta1, leg {i + 1} (deg)", -180.0, 180.0, 0.1,
                                          float(round(math.degrees(self.readout.theta1[i]), 1))) for i in range(3)]
            self.assembly = gui.add_dropdown("assembly mode", ("below", "above"),
                                             initial_value=self.readout.assembly or "below")
        with gui.add_folder("Presets", expand_by_default=False):
            self.preset_buttons: list[viser.GuiButtonHandle] = []
            for k, ps in enumerate(self.presets):
                b = gui.add_button(ps.label, disabled=not ps.reachable,
                                   hint=None if ps.reachable else f"out of reach: {ps.note}")
                b.on_click(functools.partial(self._on_preset, index=k))
                self.preset_buttons.append(b)
            if not self.robot.is_ideal:
                gui.add_markdown("The paper's named postures are its robot's; this robot is as built.")
        with gui.add_folder("Load, marks and layers", expand_by_default=False):
            self.payload = gui.add_number("payload (kg)", float(payload_kg), min=0.0, step=0.1)
            self.near = gui.add_number("near-singular above cond.", float(self.near_condition), min=1.0, step=1.0)
            self.layer_boxes: dict[str, viser.GuiCheckboxHandle] = {}
            for key, label in LAYER_LABELS.items():
                cb = gui.add_checkbox(label, True)
                cb.on_update(functools.partial(self._on_layer, key=key))
                self.layer_boxes[key] = cb
            lo, hi = an.bounding_box(self.robot)
            z_lo, z_hi = float(math.floor(lo[2] * 1e3)), float(math.ceil(hi[2] * 1e3))
            self.slice_z = gui.add_slider("slice height z (mm)", z_lo, z_hi, 1.0,
                                          float(np.clip(round(slice_height(self.robot, self.readout.p) * 1e3), z_lo, z_hi)))
            self.slice_z.on_update(self._on_slice)
            gui.add_html(_colour_bar_html())
            self.layer_status = gui.add_markdown("Inscribed cylinder and box: computing...")
        # Each control a browser can set, with the check of its values and its last valid value
        # (see _accept).
        z_lo, z_hi = float(self.slice_z.min), float(self.slice_z.max)
        self._checks: list[tuple[Any, Callable[[object], bool]]] = [
            *((h, _number_within(-_MAX_MM, _MAX_MM)) for h in self.target),
            *((h, _one_of("out", "in")) for h in self.knees),
            *((h, _number_within(-180.0, 180.0)) for h in self.motors),
            (self.assembly, _one_of("below", "above")), (self.payload, _number_within(0.0, 1e6)),
            (self.near, _number_within(1.0, math.inf)), (self.slice_z, _number_within(z_lo, z_hi)),
            *((h, lambda v: isinstance(v, bool)) for h in self.layer_boxes.values()),
        ]
        self._check_of = {id(h): check for h, check in self._checks}
        self._valid: dict[int, object] = {id(h): h.value for h, _ in self._checks}
        self.target_form.on_submit(self._on_target)
        #: Whether a typed target is also solved when its box loses focus (a page script run
        #: through viser's private API, which a viser upgrade may remove: then Enter and the
        #: button still solve it, and the form says so).
        self.focus_out = _run_in_browsers(self.server,
                                          _FOCUS_OUT_JS.replace("__LABEL__", json.dumps(self.target_button.label)))
        if not self.focus_out:
            with self.target_form:
                self.focus_note = gui.add_markdown("Press Enter or the button to solve the target (leaving a box does not, "
                                                   "with this version of viser).")
        self.target_button.on_click(lambda _event: self.target_form.submit())
        for knee in self.knees:
            knee.on_update(self._on_knee)
        for motor in self.motors:
            motor.on_update(self._on_motor)
        self.assembly.on_update(self._on_motor)
        self.payload.on_update(self._on_load)
        self.near.on_update(self._on_load)
        self.handle.on_update(self._on_drag)

    def _inscribed(self, delay: float = 0.0) -> None:
        # A view stopped at once (``clavel view --duration 0``) skips the computation.
        if self._stopped.wait(delay):
            self._layers_ready.set()
            return
        try:
            env = an.envelope(self.robot, condition_max=None, slabs=32, sectors=32)
            cyl = an.inscribed_cylinder(self.robot, env=env)
            box = an.inscribed_box(self.robot, env=env)
            with self._lock:
                if self._stopped.is_set():
                    return
                self.layers.set_cylinder(cyl.radius, cyl.z_min, cyl.z_max)
                self.layers.set_box(box.half_widths, box.z_min, box.z_max)
                self.cylinder, self.box = cyl, box
                self.layer_status.content = (
                    f"Inscribed cylinder: radius {cyl.radius * 1e3:.1f} mm, z {cyl.z_min * 1e3:.1f} to "
                    f"{cyl.z_max * 1e3:.1f} mm. Box: {2 * box.half_widths[0] * 1e3:.1f} x "
                    f"{2 * box.half_widths[1] * 1e3:.1f} mm, z {box.z_min * 1e3:.1f} to {box.z_max * 1e3:.1f} mm.")
        except Exception as e:  # noqa: BLE001 - shown in the panel, the view keeps running
            if not self._stopped.is_set():
                self.layer_status.content = f"Inscribed cylinder and box: not available ({type(e).__name__}: {e})"
        finally:
            self._layers_ready.set()

    def _set_slice(self, z: float) -> None:
        self.layers.set_slice(slice_layer(self.robot, z, n=self.slice_n))

    # -- what the controls do -----------------------------------------------------------------------
    def _accept(self, handles: Sequence[Any]) -> bool:
        """Whether every control of ``handles`` holds a value its check accepts. A browser sends the
        values itself, so a crafted message can set a dropdown to an option it does not offer (a
        knee "sideways", which made every later move fail) or a number to NaN or a string; such a
        control is set back to its last valid value (for every client) and the event ignored, so
        the view keeps working. Valid values are remembered."""
        ok = True
        for h in handles:
            value = h.value
            if self._check_of[id(h)](value):
                self._valid[id(h)] = value
            else:
                ok = False
                h.value = self._valid[id(h)]  # the server's own assignment: an event without a client
        return ok

    def _remember(self) -> None:
        """Records the controls' values that pass their checks as their last valid ones (after the
        server has set them in step with a pose)."""
        for h, check in self._checks:
            if check(h.value):
                self._valid[id(h)] = h.value

    def _branch(self) -> int:
        return branch_index(tuple(h.value for h in self.knees))

    def _show(self, r: Readout, source: Optional[str], panel: bool = True) -> None:
        """Shows a readout; draws the robot where it is reachable, else marks the target; syncs the
        controls that were not its source (their callbacks see a server event and ignore it).
        ``panel`` False (a drag's position between two of the panel's refreshes): the scene only;
        the panel follows at the next refresh or when the drag ends (:attr:`panel_stale`)."""
        self.readout = r
        #: Whether the panel (readout, fields, sliders) shows an older pose than the scene: only
        #: during a drag, between two refreshes.
        self.panel_stale = not panel
        if r.reachable:
            # A reachable readout has its pose (readout._pose_readout sets all of it).
            assert r.p is not None and r.theta1 is not None and r.knees is not None
            self.last_pose = r
            self.drawing.update(r.p, r.theta1)
            self.drawing.show_target(None)
            if source != "drag":
                self.handle.position = xyz(r.p)
            if not panel:
                return
            # The controls' values are set through viser's value property; its type stubs show it
            # read-only (the setter does not follow the getter), hence the ignores.
            if source != "target":
                for number, v in zip(self.target, self._to_frame(r.p) * 1e3):
                    number.value = float(round(v, 3))  # type: ignore[misc]  # viser's value setter
            if source != "motors":
                self._sync_motors(r)
            for knee, k in zip(self.knees, r.knees):
                knee.value = k  # type: ignore[misc]  # viser's value setter
        elif r.mode == "ik":
            self.drawing.show_target(r.target)
            if not panel:
                return
            # The sliders are the pose still drawn, whatever was solved in between.
            self._sync_motors(self.last_pose)
        elif not panel:
            return
        self.readout_html.content = (readout_html(r, LEG_COLOURS) + self._target_html(r)
                                     + self._frame_html(self.last_pose))
        self._remember()

    def _target_html(self, r: Readout) -> str:
        """An unreachable target of ``r`` in the firmware's frame, mm, as it was typed ("" without
        a frame, or for a pose or motor angles)."""
        if self.frame is None or r.reachable or r.mode != "ik":
            return ""
        pos = self._to_frame(r.target)
        return (f'<div id="clavel-frame-target" style="font-size:0.85em;padding:0 0.6em">target in '
                f"{self.frame.convention.title}'s frame (mm): {', '.join(fixed(v * 1e3, 1) for v in pos)}</div>")

    def _frame_html(self, r: Readout) -> str:
        """The platform of ``r`` (the pose drawn) in the firmware's frame, mm ("" without one)."""
        if self.frame is None or r.p is None:
            return ""
        pos = np.asarray(self.frame.convention.p_to_position(np.asarray(r.p, dtype=np.float64),
                                                             self.frame.shoulder_height), dtype=np.float64).reshape(3)
        title = self.frame.convention.title
        return (f'<div id="clavel-frame-position" style="font-size:0.85em;padding:0 0.6em">platform in {title}\'s '
                f"frame (mm): {', '.join(fixed(v * 1e3, 1) for v in pos)}"
                + (" (z up from the bed)" if self.frame.convention.bed_frame else "") + "</div>")

    def _sync_motors(self, r: Readout) -> None:
        """The motor sliders and the assembly mode to the pose of ``r`` (a reachable readout)."""
        assert r.theta1 is not None
        for motor, v in zip(self.motors, r.theta1):
            degrees = float(np.clip(round(math.degrees(math.remainder(v, 2 * math.pi)), 1), -180.0, 180.0))
            if motor.value != degrees:
                motor.value = degrees  # type: ignore[misc]  # viser's value setter
        if self.assembly.value != (r.assembly or "below"):
            self.assembly.value = r.assembly or "below"  # type: ignore[misc]  # viser's value setter

    def move_to(self, p: ArrayLike, knees: Optional[BranchLike] = None, source: Optional[str] = None) -> Readout:
        """Solves the platform at ``p`` (3,) m on ``knees`` (default: the panel's), shows it, and
        returns the readout (the robot stays at its last pose if ``p`` is out of reach)."""
        with self._lock:
            if knees is not None:
                for knee, k in zip(self.knees, _knees(knees)):
                    knee.value = k  # type: ignore[misc]  # viser's value setter
            return self._move(p, source)

    def _move(self, p: ArrayLike, source: Optional[str], panel: bool = True) -> Readout:
        with self._lock:
            r = ik_readout(self.robot, p, self._branch(), float(self.payload.value), float(self.near.value))
            self._show(r, source, panel)
            return r

    def set_angles(self, theta1: ArrayLike, assembly: Optional[str] = None,
                   source: Optional[str] = None) -> Readout:
        """Solves the motor angles ``theta1`` (3,) rad in ``assembly`` (default: the panel's),
        shows the pose and returns the readout."""
        with self._lock:
            if assembly is not None:
                self.assembly.value = assembly  # type: ignore[misc]  # viser's value setter
            r = fk_readout(self.robot, theta1, self.assembly.value, float(self.payload.value), float(self.near.value))
            self._show(r, source)
            return r

    def go_to_preset(self, index: int) -> Readout:
        """Moves to preset ``index`` of :attr:`presets` on its knees."""
        ps = self.presets[index]
        if not ps.reachable:
            raise ValueError(f"preset {ps.label!r} is out of reach: {ps.note}")
        assert ps.p is not None and ps.branch is not None  # a reachable preset has both
        from ..robot import branch_name

        return self.move_to(ps.p, knees=branch_name(int(ps.branch)))

    # -- callbacks (client events only: a server-side assignment has no client) ----------------------
    def _on_drag(self, event: viser.TransformControlsEvent) -> None:
        if event.client is None:
            return
        try:
            p = np.asarray(event.target.position, float)
        except (TypeError, ValueError):
            return
        if p.shape != (3,) or not (np.isfinite(p).all() and np.abs(p).max() <= _MAX_MM * 1e-3):
            return  # a crafted message: the platform stays where it was
        ended = getattr(event, "phase", "update") == "end"
        if self.light_drag and not ended:
            self._drag_event()
        # Coalesced: a drag sends positions faster than a machine without a GPU draws them; the
        # newest waits while one is being solved and shown, and the ones it replaced are
        # dropped, so the picture follows the mouse instead of lagging behind a queue.
        with self._drag_lock:
            busy = self._drag_pending is not None
            self._drag_pending = p
        if not busy:
            while True:
                with self._drag_lock:
                    target = self._drag_pending
                assert target is not None
                if self.light_drag:
                    # One batch per position, applied and drawn at once by the browser; the panel
                    # (whose redraw costs a browser without a GPU as much as the scene) every
                    # DRAG_PANEL_S, and at the drag's end.
                    now = time.monotonic()
                    panel = not self._dragging or now - self._panel_at >= DRAG_PANEL_S
                    with self.server.atomic():
                        self._move(target, "drag", panel)
                    if panel:
                        self._panel_at = now
                else:
                    self.move_to(target, source="drag")
                self.drags_shown += 1
                with self._drag_lock:
                    if self._drag_pending is target:
                        self._drag_pending = None
                        break
        if self.light_drag and ended:
            self._end_drag()

    def _drag_event(self) -> None:
        """A drag position arrived: the scene becomes the drag's lighter one
        (:meth:`Layers.lighten <clavel.view.scene.Layers.lighten>`) until the drag ends
        (:meth:`_end_drag`) or :data:`DRAG_SETTLE_S` pass without a position (a release the
        browser did not report: its tab closed mid-drag), when a thread ends it."""
        with self._drag_lock:
            self._last_drag = time.monotonic()
            if self._dragging:
                return
            self._dragging = True
            self.layers.lighten(True)
        threading.Thread(target=self._end_when_still, daemon=True, name="clavel-view-drag").start()

    def _end_when_still(self) -> None:
        while True:
            with self._drag_lock:
                if not self._dragging:
                    return
                left = self._last_drag + DRAG_SETTLE_S - time.monotonic()
                self._drag_wake.clear()
            if left <= 0 or self._stopped.is_set():
                self._end_drag()
                return
            self._drag_wake.wait(left)

    def _end_drag(self) -> None:
        """The drag is over: the panel to the pose drawn, every layer as its switch says."""
        with self._drag_lock:
            if not self._dragging:
                return
            self._dragging = False
            self._drag_wake.set()
            with self._lock, self.server.atomic():
                if self.panel_stale:
                    self._show(self.readout, "drag")
                self.layers.lighten(False)

    def _on_target(self, event: viser.GuiEvent[viser.GuiFormHandle]) -> None:
        # The form's commit: Enter in a box (the client's) or the button (form.submit(), no client).
        if not self._accept(self.target):
            return
        self.move_to(self._from_frame(np.array([h.value for h in self.target], float) * 1e-3), source="target")

    def _to_frame(self, p: NDArray[np.float64]) -> NDArray[np.float64]:
        """clavel's p (m, base frame) -> the position the target form shows (m: the firmware's
        frame when the view runs in one, else p itself)."""
        q = np.asarray(p, dtype=np.float64).reshape(3)
        if self.frame is None:
            return q
        return np.asarray(self.frame.convention.p_to_position(q, self.frame.shoulder_height),
                          dtype=np.float64).reshape(3)

    def _from_frame(self, position: NDArray[np.float64]) -> NDArray[np.float64]:
        """The target form's position (m, the firmware's frame when the view runs in one) ->
        clavel's p (m, base frame)."""
        q = np.asarray(position, dtype=np.float64).reshape(3)
        if self.frame is None:
            return q
        return np.asarray(self.frame.convention.position_to_p(q, self.frame.shoulder_height),
                          dtype=np.float64).reshape(3)

    def _on_knee(self, event: viser.GuiEvent[viser.GuiDropdownHandle[str]]) -> None:
        if event.client is None or not self._accept(self.knees):
            return
        with self._lock:
            # The same platform position on the knees now chosen (the last target, or the last pose).
            r = self.readout
            last = self.last_pose.p
            assert last is not None  # the last pose shown is reachable
            self.move_to(r.target if r.mode == "ik" else last)

    def _on_motor(self, event: Union[viser.GuiEvent[viser.GuiSliderHandle[float]],
                                     viser.GuiEvent[viser.GuiDropdownHandle[str]]]) -> None:
        if event.client is None:
            return
        if not self._accept([*self.motors, self.assembly]):
            return
        self.set_angles(np.radians([h.value for h in self.motors]), source="motors")

    def _on_preset(self, event: viser.GuiEvent[viser.GuiButtonHandle], index: int) -> None:
        if event.client is None:
            return
        self.go_to_preset(index)

    def _on_load(self, event: viser.GuiEvent[viser.GuiNumberHandle[float]]) -> None:
        if event.client is None:
            return
        if not self._accept([self.payload, self.near]):
            return
        with self._lock:
            r = self.readout
            if r.mode == "ik":
                self.move_to(r.target, source="target")
            else:
                self.set_angles(r.target, source="motors")

    def _on_layer(self, event: viser.GuiEvent[viser.GuiCheckboxHandle], key: str) -> None:
        if not self._accept([self.layer_boxes[key]]):
            return
        with self._lock:
            self.layers.show(key, bool(self.layer_boxes[key].value))

    def _on_slice(self, event: viser.GuiEvent[viser.GuiSliderHandle[float]]) -> None:
        if event.client is None or not self._accept([self.slice_z]):
            return
        with self._lock:
            self._set_slice(float(self.slice_z.value) * 1e-3)

    # -- lifetime -----------------------------------------------------------------------------------
    @property
    def url(self) -> str:
        """The address of the view."""
        host = "127.0.0.1" if self.host in ("0.0.0.0", "") else self.host
        if ":" in host:  # an IPv6 address is bracketed in a URL
            host = f"[{host}]"
        return f"http://{host}:{self.port}/"

    def wait_for_scene(self, timeout: Optional[float] = None) -> bool:
        """Waits until the slice and the workspace boundary are drawn (computed after the first
        readout); True if they are."""
        return self._scene_ready.wait(timeout)

    def wait_for_layers(self, timeout: Optional[float] = None) -> bool:
        """Waits until every layer is drawn, the inscribed cylinder and box computed; True if
        they are."""
        return self._layers_ready.wait(timeout)

    def stop(self) -> None:
        """Stops the server (a background computation still running is dropped)."""
        with self._lock:
            self._stopped.set()
        _quiet(self.server.stop)


def slice_height(robot: Delta, p: ArrayLike) -> float:
    """The view's first slice height, m: below the platform ``p`` (3,) m by 15 % of the robot's
    reach, so that the slice does not cover the platform's drag handles, and within the
    workspace's height."""
    lo, hi = an.bounding_box(robot, "below")
    z = float(np.asarray(p, float).reshape(3)[2]) - 0.15 * robot.reach
    return float(np.clip(z, lo[2] + 0.02 * (hi[2] - lo[2]), hi[2]))


#: The panel's own style: buttons wrap their labels (the presets' are long) instead of cutting
#: them off.
_PANEL_CSS = (".mantine-Button-root { height: auto !important; min-height: 1.9em; padding-top: 0.3em; "
              "padding-bottom: 0.3em; } .mantine-Button-label { white-space: normal; text-align: left; "
              "line-height: 1.25; } .mantine-Button-inner { justify-content: flex-start; }")

#: The browser side of "a typed target is solved on focus out": when a number box of the target's
#: form loses focus with a value other than the one it had when it got it (or when Enter was
#: last pressed in it: Enter already submitted it), the form's button is clicked. viser's client
#: reports typing (each keystroke) and Enter to the server, not focus changes.
_FOCUS_OUT_JS = """
(() => {
  if (window.__clavelFocusOut) return;
  window.__clavelFocusOut = true;
  const label = __LABEL__;
  const buttonOf = (input) => {
    const form = input instanceof HTMLInputElement ? input.closest("form") : null;
    return form ? [...form.querySelectorAll("button")].find((b) => b.textContent.trim() === label) : undefined;
  };
  document.addEventListener("focusin", (e) => {
    if (buttonOf(e.target)) e.target.dataset.clavelValue = e.target.value;
  }, true);
  document.addEventListener("keydown", (e) => {
    if (e.key === "Enter" && buttonOf(e.target)) e.target.dataset.clavelValue = e.target.value;
  }, true);
  document.addEventListener("focusout", (e) => {
    const button = buttonOf(e.target);
    if (!button || e.relatedTarget === button || e.target.dataset.clavelValue === e.target.value) return;
    e.target.dataset.clavelValue = e.target.value;
    button.click();
  }, true);
})();
"""


def _run_in_browsers(server: viser.ViserServer, source: str) -> bool:
    """Runs ``source`` (JavaScript) in every browser that shows the view, now and later: viser's
    own message for it (the one that loads Plotly into its client), kept for new clients.
    viser (1.1) has no public API for it: the message and the GUI's message queue are private
    names (``viser._messages.RunJavascriptMessage``, ``server.gui._websock_interface``), checked
    here; False (nothing run) where a viser release no longer has them (the tests fail then,
    so that the change is seen)."""
    from viser import _messages

    message = getattr(_messages, "RunJavascriptMessage", None)
    queue = getattr(getattr(server.gui, "_websock_interface", None), "queue_message", None)
    if message is None or not callable(queue):
        return False
    try:
        queue(message(source=source))
    except TypeError:  # the message's fields changed
        return False
    return True


#: How long after a drag's last position the lighter scene of a drag stays without the
#: release being reported, s (viser's client reports the release: the layers come back at once).
DRAG_SETTLE_S = 0.5

#: How often the panel (readout, target fields, motor sliders) follows a drag, s: between two
#: refreshes only the scene moves (with ``light_drag``).
DRAG_PANEL_S = 0.25

#: The largest |coordinate| a browser may send for the platform, mm (a kilometre).
_MAX_MM = 1e6


def _number_within(lo: float, hi: float) -> Callable[[object], bool]:
    """A check of a control's value: a real number (not a bool) in [lo, hi] (NaN is not)."""
    def valid(v: object) -> bool:
        return (isinstance(v, (int, float)) and not isinstance(v, bool)
                and lo <= float(v) <= hi)  # NaN fails both comparisons
    return valid


def _one_of(*options: str) -> Callable[[object], bool]:
    """A check of a dropdown's value: one of its ``options``."""
    return lambda v: isinstance(v, str) and v in options


def _knees(knees: BranchLike) -> tuple[str, str, str]:
    from ..robot import branch_name

    return branch_name(branch_index(knees))
