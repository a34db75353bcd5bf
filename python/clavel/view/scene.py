"""The robot and its layers in a viser scene: :class:`RobotDrawing` (the robot to scale, its legs
in the shared colours, redrawn by :meth:`RobotDrawing.update`), :class:`Layers` (the workspace
boundary, a conditioning slice with its singular loci, the inscribed cylinder and box, each a
node that can be shown or hidden), and :func:`static_html`, a self-contained HTML page of the
robot at a pose with its workspace (viser's own offline export, for the report).

Scene units are metres, base frame, z up: the numbers in the scene are the library's.
"""

from __future__ import annotations

import contextlib
import io
import math
import socket
from typing import TYPE_CHECKING, Any, Callable, Optional, TypeVar, Union

import numpy as np
from numpy.typing import NDArray

from ..robot import ArrayLike, Delta
from . import geometry as geo
from .layers import (SliceLayer, Surface, box_edges, box_mesh, cylinder_edges, cylinder_mesh,
                     workspace_surface)
from .style import (BASE_COLOUR, BOX_COLOUR, CYLINDER_COLOUR, GRID_COLOUR, LEG_COLOURS, PLATFORM_COLOUR, TYPE1_COLOUR,
                    TYPE2_COLOUR, UNREACHABLE_COLOUR, WORKSPACE_COLOUR, WORKSPACE_RIM_COLOUR, rgb)

if TYPE_CHECKING:  # viser is imported where a scene is made (the module docs of clavel.view)
    import viser
    from ..analysis import Cylinder, InscribedBox

__all__ = ["RobotDrawing", "Layers", "static_html", "set_camera", "configure_lighting", "free_port", "quiet"]


_T = TypeVar("_T")


def xyz(v: ArrayLike) -> tuple[float, float, float]:
    """A point (3,) as the three floats a scene node's position takes."""
    x, y, z = (float(c) for c in np.asarray(v).reshape(-1))
    return x, y, z


def quiet(fn: Callable[..., _T], *args: Any, **kwargs: Any) -> _T:
    """Calls ``fn`` with viser's console banner kept off stdout (clavel's stdout is for data)."""
    with contextlib.redirect_stdout(io.StringIO()):
        return fn(*args, **kwargs)


class RobotDrawing:
    """The robot drawn under ``root`` in ``scene`` (a viser ``SceneApi``): the base plate through
    the shoulders, the motors, the upper arms, the forearm parallelograms, the elbows, the
    platform plate through the wrists, and the platform centre p. Leg i's parts take
    ``LEG_COLOURS[i]``. :meth:`update` moves it to a pose; :meth:`show_target` marks a target
    the robot cannot reach."""

    def __init__(self, scene: viser.SceneApi, robot: Delta, p: ArrayLike, theta1: ArrayLike,
                 root: str = "/robot") -> None:
        self.scene = scene
        self.robot = robot
        self.root = root
        self.size = geo.sizes(robot)
        pts = geo.robot_points(robot, p, theta1)
        verts, faces = geo.disc(pts["A"], self.size["plate"])
        scene.add_mesh_simple(f"{root}/base", verts, faces, color=rgb(BASE_COLOUR), opacity=0.55, side="double")
        joints = np.array([leg.platform_joint for leg in robot.legs], dtype=float)
        pv, pf = geo.disc(joints, self.size["plate"])
        self.platform = scene.add_mesh_simple(f"{root}/platform", pv, pf, color=rgb(PLATFORM_COLOUR), side="double",
                                              position=tuple(pts["P"]))
        scene.add_icosphere(f"{root}/platform/centre", radius=self.size["joint"] * 0.9, color=(20, 20, 20),
                            position=(0.0, 0.0, -self.size["plate"]))
        # Each rod (the upper arm, the parallelogram's two bars and its two short sides) is rigid:
        # its mesh is sent once, along z from its origin, and a pose moves it (a position and an
        # orientation), so that a drag sends no geometry. The motors do not move. The rods'
        # tubes face outward and are drawn front faces only: in software WebGL, double-sided
        # they cost about a sixth more of a frame (docs/VIEW.md).
        segs = geo.leg_segments(robot, p, theta1)
        #: Per leg, its rods' meshes (arm, bar, bar, elbow side, wrist side) and their lengths, m.
        self.rods: list[list[viser.MeshHandle]] = []
        self.rod_lengths: list[NDArray[np.float64]] = []
        self.elbows: list[viser.IcosphereHandle] = []
        for i in range(3):
            colour = rgb(LEG_COLOURS[i])
            rods = np.concatenate([segs[i]["arm"], segs[i]["bars"]])
            lengths = np.linalg.norm(rods[:, 1] - rods[:, 0], axis=1)
            radii = [self.size["arm"]] + [self.size["bar"]] * 4
            handles = []
            for k, (rod, length, radius) in enumerate(zip(rods, lengths, radii)):
                v, f = geo.tubes(np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, length]]]), radius)
                position, wxyz = _rod_pose(rod)
                handles.append(scene.add_mesh_simple(f"{root}/leg{i + 1}/rod{k}", v, f, color=colour, side="front",
                                                     position=position, wxyz=wxyz))
            self.rods.append(handles)
            self.rod_lengths.append(lengths)
            mv, mf = geo.tubes(segs[i]["motor"], self.size["motor_radius"], sides=16)
            scene.add_mesh_simple(f"{root}/leg{i + 1}/motor", mv, mf, color=colour, side="double")
            self.elbows.append(scene.add_icosphere(f"{root}/leg{i + 1}_elbow", radius=self.size["joint"],
                                                   color=colour, position=tuple(pts["B"][i])))
        # The mark of a target out of reach: a sphere scaled to the robot (a 25th of its reach,
        # seen at a few metres), a line from the platform to it and a label, drawn over the scene
        # (the label) so that a target far outside the workspace stays visible.
        self.target = scene.add_icosphere(f"{root}/unreachable_target", radius=0.04 * robot.reach,
                                          color=rgb(UNREACHABLE_COLOUR), visible=False)
        self.target_line = scene.add_line_segments(f"{root}/unreachable_target_line", np.zeros((1, 2, 3)),
                                                   rgb(UNREACHABLE_COLOUR), thickness=3.0, thickness_units="screen",
                                                   visible=False)
        self.target_label = scene.add_label(f"{root}/unreachable_target_label", "target (out of reach)",
                                            visible=False, anchor="bottom-left", font_screen_scale=1.0)
        self._p = np.asarray(p, float).reshape(3)

    def update(self, p: ArrayLike, theta1: ArrayLike) -> None:
        """Redraws the robot with the platform at ``p`` (3,) m and the motors at ``theta1`` (3,) rad:
        the rods' and joints' poses only (no geometry is sent)."""
        pts = geo.robot_points(self.robot, p, theta1)
        segs = geo.leg_segments(self.robot, p, theta1)
        self._p = np.asarray(p, float).reshape(3)
        self.platform.position = xyz(pts["P"])
        for i in range(3):
            for h, rod in zip(self.rods[i], np.concatenate([segs[i]["arm"], segs[i]["bars"]])):
                h.position, h.wxyz = _rod_pose(rod)
            self.elbows[i].position = xyz(pts["B"][i])

    def rod_segments(self) -> list[NDArray[np.float64]]:
        """Per leg, its rods as drawn, (5, 2, 3) m: each rod's ends from its mesh's pose (the arm,
        the parallelogram's bars, its elbow and wrist sides, as :func:`geometry.leg_segments
        <clavel.view.geometry.leg_segments>`'s ``arm`` then ``bars``)."""
        out = []
        for handles, lengths in zip(self.rods, self.rod_lengths):
            ends = []
            for h, length in zip(handles, lengths):
                start = np.asarray(h.position, float)
                ends.append([start, start + _rotate(np.asarray(h.wxyz, float), np.array([0.0, 0.0, length]))])
            out.append(np.array(ends))
        return out

    def show_target(self, p: Optional[NDArray[np.float64]]) -> None:
        """Marks ``p`` (3,) m as a target out of reach, with a line from the platform (where it
        is drawn) to it; None hides the mark."""
        marks = (self.target, self.target_line, self.target_label)
        if p is None:
            for h in marks:
                h.visible = False
            return
        self.target.position = xyz(p)
        self.target_label.position = xyz(p)
        self.target_line.points = np.array([[self._p, np.asarray(p, float).reshape(3)]], dtype=np.float32)
        for h in marks:
            h.visible = True


class Layers:
    """The switchable layers under ``root``: ``"workspace"`` (the boundary surface), ``"slice"``
    (a horizontal slice coloured by conditioning), ``"loci"`` (its singular loci: type 1 red,
    type 2 black), ``"cylinder"`` and ``"box"`` (the inscribed shapes), ``"grid"`` (the scale: a
    grid of :func:`grid_step` squares under the workspace, labelled). Each is added by its
    ``set_*`` method and shown or hidden by :meth:`show`."""

    NAMES = ("workspace", "slice", "loci", "cylinder", "box", "grid")

    def __init__(self, scene: viser.SceneApi, robot: Delta, root: str = "/layers") -> None:
        self.scene = scene
        self.robot = robot
        self.root = root
        self.visible = {name: True for name in self.NAMES}
        #: Whether the scene is the lighter one of a drag (:meth:`lighten`).
        self.light = False
        self.handles: dict[str, list[viser.SceneNodeHandle]] = {name: [] for name in self.NAMES}
        #: The translucent meshes as sent (vertices (n, 3) m, faces (m, 3)), by layer name: a
        #: glTF node does not give them back.
        self.meshes: dict[str, tuple[NDArray[np.float32], NDArray[np.uint32]]] = {}
        self.point_size = 0.5 * geo.sizes(robot)["joint"]

    def _clear(self, name: str) -> None:
        """Removes layer ``name``'s nodes (before new ones of the same names are added)."""
        for h in self.handles[name]:
            h.remove()
        self.handles[name] = []

    def _store(self, name: str, handles: list[viser.SceneNodeHandle]) -> None:
        self.handles[name] = handles
        shown = self.visible[name] and not (self.light and name in self.DRAG_HIDDEN)
        for h in handles:
            h.visible = shown

    #: The layers a drag hides (:meth:`lighten`): the translucent surfaces, the slice and the
    #: grid, which cost most of a frame where WebGL runs in software (docs/VIEW.md, "Without a GPU").
    DRAG_HIDDEN = ("workspace", "slice", "loci", "cylinder", "box", "grid")

    def show(self, name: str, visible: bool) -> None:
        """Shows or hides layer ``name`` (while :attr:`light` holds, a layer of
        :attr:`DRAG_HIDDEN` is shown when the drag ends)."""
        self.visible[name] = bool(visible)
        shown = bool(visible) and not (self.light and name in self.DRAG_HIDDEN)
        for h in self.handles[name]:
            h.visible = shown

    def lighten(self, light: bool) -> None:
        """``light``: the scene of a drag, the layers of :attr:`DRAG_HIDDEN` hidden (the robot,
        and its marks stay); False: every layer as its switch says again."""
        light = bool(light)
        if light == self.light:
            return
        self.light = light
        for name in self.DRAG_HIDDEN:
            shown = self.visible[name] and not light
            for h in self.handles[name]:
                h.visible = shown

    def set_workspace(self, surface: Surface, opacity: float = 0.5) -> None:
        """The workspace boundary surface, translucent, its far side only (the inside of its
        faces: the wall nearest the camera is left out, so the robot stays in view), and its rim
        in the base plane as a line.

        Drawn as a translucent glTF mesh (:func:`translucent_glb`), which the web client renders
        without writing depth: the surface folds over itself (the cup under the base seen through
        the outer wall), and a translucent mesh that writes depth hides whichever of its own
        overlapping triangles it happens to draw later, which came out as salt-and-pepper
        speckle. Unlit, so that its overlapping layers blend the same in any order (the rim and
        the grid give the shape)."""
        self._clear("workspace")
        self.meshes["workspace"] = (surface.vertices, surface.faces)
        glb = translucent_glb(surface.vertices, surface.faces[:, ::-1], WORKSPACE_COLOUR, opacity, unlit=True)
        h = self.scene.add_glb(f"{self.root}/workspace", glb, cast_shadow=False, receive_shadow=False)
        nodes: list[viser.SceneNodeHandle] = [h]
        if len(surface.rim):
            nodes.append(self.scene.add_line_segments(f"{self.root}/workspace_rim", surface.rim,
                                                      rgb(WORKSPACE_RIM_COLOUR), thickness=2.0,
                                                      thickness_units="screen"))
        self._store("workspace", nodes)

    def set_slice(self, layer: SliceLayer) -> None:
        """A conditioning slice and its loci."""
        self._clear("slice")
        self._clear("loci")
        img = self.scene.add_image(f"{self.root}/slice", layer.image, layer.size[0], layer.size[1], format="png",
                                   position=xyz(layer.centre), cast_shadow=False, receive_shadow=False)
        self._store("slice", [img])
        loci: list[viser.SceneNodeHandle] = []
        for key, locus, colour in (("type1", layer.type1, TYPE1_COLOUR), ("type2", layer.type2, TYPE2_COLOUR)):
            pts = np.asarray(locus, dtype=np.float32).reshape(-1, 3)
            if len(pts):
                loci.append(self.scene.add_point_cloud(f"{self.root}/loci_{key}", pts, rgb(colour),
                                                       point_size=self.point_size, point_shape="circle",
                                                       precision="float32"))
        self._store("loci", loci)

    def set_grid(self, z: Optional[float] = None, label: Optional[str] = None) -> float:
        """The scale: a grid in the horizontal plane ``z`` (m; default: just under the workspace),
        over the workspace's x, y extent rounded out to whole squares of :func:`grid_step`, with
        a label at its corner saying the squares' size (``label``: what the plane is, e.g. "the
        bed"). Returns the squares' size, m."""
        from .. import analysis as an

        self._clear("grid")
        lo, hi = an.bounding_box(self.robot, "below")
        step = grid_step(float(np.max(hi[:2] - lo[:2])))
        x0, y0 = (math.floor(v / step) * step for v in lo[:2])
        x1, y1 = (math.ceil(v / step) * step for v in hi[:2])
        z = float(lo[2]) - 0.02 * step if z is None else float(z)
        grid = self.scene.add_grid(f"{self.root}/grid", x1 - x0, y1 - y0, plane="xy", cell_size=step,
                                   section_size=5 * step, cell_color=rgb(GRID_COLOUR), section_color=rgb(GRID_COLOUR),
                                   cell_thickness=1.0, section_thickness=1.6, shadow_opacity=0.0,
                                   position=(0.5 * (x0 + x1), 0.5 * (y0 + y1), z))
        where = f" ({label})" if label else ""
        text = self.scene.add_label(f"{self.root}/grid_label", f"grid: {step * 1e3:g} mm squares{where}",
                                    position=(x1, y0, z), anchor="bottom-right", font_screen_scale=0.9)
        self._store("grid", [grid, text])
        return step

    def _solid(self, name: str, mesh: tuple[NDArray[np.float32], NDArray[np.uint32]], edges: NDArray[np.float64],
               colour: str, opacity: float) -> None:
        self._clear(name)
        v, f = mesh
        self.meshes[name] = (v, f)
        # Front faces only (a convex shape's cover each pixel once) and without writing depth
        # (translucent_glb): drawn double-sided and writing depth, its back and front faces
        # blended in the order stored, and the caps' fans seen from below came out as starburst
        # wedges.
        body = self.scene.add_glb(f"{self.root}/{name}", translucent_glb(v, f, colour, opacity), cast_shadow=False,
                                  receive_shadow=False)
        lines = self.scene.add_line_segments(f"{self.root}/{name}_edges", edges, rgb(colour), thickness=2.0,
                                             thickness_units="screen")
        self._store(name, [body, lines])

    def set_cylinder(self, radius: float, z_min: float, z_max: float) -> None:
        """The inscribed cylinder (translucent, with its rims)."""
        self._solid("cylinder", cylinder_mesh(radius, z_min, z_max), cylinder_edges(radius, z_min, z_max),
                    CYLINDER_COLOUR, 0.18)

    def set_box(self, half_widths: ArrayLike, z_min: float, z_max: float) -> None:
        """The inscribed box (translucent, with its edges)."""
        self._solid("box", box_mesh(half_widths, z_min, z_max), box_edges(half_widths, z_min, z_max), BOX_COLOUR, 0.15)


def _rod_pose(rod: NDArray[np.float64]) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
    """The pose that puts a rod drawn along z from its origin onto ``rod`` (2, 3) m: its start
    and the unit quaternion (w, x, y, z) turning z onto the rod's direction."""
    start, end = np.asarray(rod, float)
    d = end - start
    n = float(np.linalg.norm(d))
    d = d / n if n > 0 else np.array([0.0, 0.0, 1.0])
    # The shortest rotation from z to d: axis z x d = (-d_y, d_x, 0), w = 1 + z . d (halved angle).
    q = np.array([1.0 + d[2], -d[1], d[0], 0.0])
    qn = float(np.linalg.norm(q))
    if qn < 1e-9:  # d = -z: half a turn about x
        q, qn = np.array([0.0, 1.0, 0.0, 0.0]), 1.0
    w, x, y, z = (float(c) for c in q / qn)
    return xyz(start), (w, x, y, z)


def _rotate(wxyz: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``v`` (3,) turned by the unit quaternion ``wxyz``."""
    w, u = float(wxyz[0]), np.asarray(wxyz[1:], float)
    out: NDArray[np.float64] = v + 2.0 * np.cross(u, np.cross(u, v) + w * v)
    return out


def translucent_glb(vertices: ArrayLike, faces: ArrayLike, colour: str, opacity: float, *,
                    unlit: bool = False) -> bytes:
    """A triangle mesh (``vertices`` (n, 3) m, ``faces`` (m, 3), its front faces by the
    right-hand rule; the back faces are not drawn) in one translucent colour, as binary glTF
    (GLB, written by trimesh). Its material's alpha mode is BLEND, which the web client's glTF
    loader (three.js) renders without writing depth: overlapping parts of the mesh blend
    instead of hiding one another at random. ``unlit`` (glTF's KHR_materials_unlit): every
    face the same colour whatever the light, so that layers blend to the same result in any
    order (lit, two layers of different shades blended in the order their triangles are stored
    mottle the picture triangle by triangle); where the mesh overlaps itself it reads darker."""
    import trimesh
    from trimesh.visual.material import PBRMaterial

    r, g, b = rgb(colour)
    mesh = trimesh.Trimesh(np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64), process=False)
    material = PBRMaterial(baseColorFactor=[r, g, b, int(round(255 * float(opacity)))],  # type: ignore[no-untyped-call]
                           alphaMode="BLEND", metallicFactor=0.0, roughnessFactor=1.0, doubleSided=False)
    mesh.visual = trimesh.visual.TextureVisuals(material=material)  # type: ignore[no-untyped-call]
    glb = mesh.export(file_type="glb", include_normals=not unlit)  # an unlit surface needs no normals
    if not isinstance(glb, bytes):
        raise TypeError(f"trimesh's GLB export gave {type(glb).__name__}, not bytes")
    return _unlit(glb) if unlit else glb


def _unlit(glb: bytes) -> bytes:
    """A GLB with its materials made unlit (the KHR_materials_unlit extension added to its JSON
    chunk; the binary chunk unchanged)."""
    import json
    import struct

    magic, version, _ = struct.unpack_from("<III", glb, 0)
    size, kind = struct.unpack_from("<II", glb, 12)
    if magic != 0x46546C67 or kind != 0x4E4F534A:
        raise ValueError("not a binary glTF with a JSON chunk first")
    doc = json.loads(glb[20:20 + size])
    for material in doc.get("materials", []):
        material.setdefault("extensions", {})["KHR_materials_unlit"] = {}
    doc["extensionsUsed"] = sorted(set(doc.get("extensionsUsed", [])) | {"KHR_materials_unlit"})
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    rest = glb[20 + size:]
    return struct.pack("<III", magic, version, 12 + 8 + len(text) + len(rest)) + struct.pack("<II", len(text), kind) + text + rest


def grid_step(span: float) -> float:
    """The grid's square, m: a round number (1, 2 or 5 times a power of ten) near a tenth of
    ``span`` (m), so that a workspace is about ten squares across."""
    if not (span > 0 and math.isfinite(span)):
        return 0.1
    raw = span / 10.0
    power = 10.0 ** math.floor(math.log10(raw))
    return min((m * power for m in (1.0, 2.0, 5.0, 10.0)), key=lambda v: abs(math.log(v / raw)))


def configure_lighting(scene: viser.SceneApi) -> None:
    """Plain lighting: viser's default lights without shadows, no environment map, a hemisphere
    light. Shadows and the image-based lighting cost seconds of shader compilation and most of
    the frame time where WebGL runs in software; a robot in space does not need them."""
    scene.configure_default_lights(True, cast_shadow=False)
    scene.configure_environment_map(None)
    scene.add_light_hemisphere("/lights/sky", sky_color=(255, 255, 255), ground_color=(160, 160, 170),
                               intensity=1.6)


def set_camera(camera: Union[viser.CameraHandle, viser.InitialCameraConfig], robot: Delta,
               distance: float = 1.0, shift: bool = True) -> None:
    """Points ``camera`` (a viser camera or ``server.initial_camera``) at the robot from the
    front, a little above the base, the whole workspace in view; ``distance`` scales the
    camera's distance (below 1: closer); ``shift``: the robot left of the middle (the live
    view, whose panel is on the right)."""
    import viser

    reach = robot.reach
    if isinstance(camera, viser.CameraHandle):  # a client's camera
        camera.up_direction = (0.0, 0.0, 1.0)
    else:  # the server's initial camera
        camera.up = (0.0, 0.0, 1.0)
    # Seen from the front right and above; the point looked at a third of the reach to the
    # right of the robot's axis (on the screen), so that the robot sits left of the middle,
    # clear of the panel on the right, with room on its right for a target out of reach.
    offset = np.array([1.0, -1.5, 1.05]) * reach * float(distance)
    right = np.array([1.5, 1.0, 0.0]) / math.hypot(1.5, 1.0)
    look = np.array([0.0, 0.0, -0.5 * reach]) + (0.33 * reach * float(distance) * right if shift else 0.0)
    camera.look_at = tuple(look)
    camera.position = tuple(look + offset)


def check_host(host: str) -> None:
    """Resolves ``host`` once and binds a socket to it (port 0, released at once): an
    :class:`~clavel.errors.InputError` naming the host when this machine cannot serve on it, before
    the server starts. viser resolves the host anew for every port it tries, so a host that does
    not resolve (``256.256.256.256``) or is not this machine's made ``clavel view`` hang."""
    from ..errors import InputError

    if not isinstance(host, str):
        raise InputError(f"host must be a host name or an address, got {host!r}")
    try:
        infos = socket.getaddrinfo(host or None, 0, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (OSError, UnicodeError) as e:  # socket.gaierror is an OSError
        raise InputError(f"host {host!r} does not resolve to an address ({e})") from None
    family, kind, proto, _, address = infos[0]
    try:
        with socket.socket(family, kind, proto) as s:
            s.bind(address)
    except OSError as e:
        raise InputError(f"cannot serve on host {host!r} ({address[0]}): {e.strerror or e}") from None


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port free on ``host`` now (the system's choice; IPv4 or IPv6, as ``host`` resolves)."""
    family, kind, proto, _, address = socket.getaddrinfo(host or None, 0, type=socket.SOCK_STREAM,
                                                         flags=socket.AI_PASSIVE)[0]
    with socket.socket(family, kind, proto) as s:
        s.bind(address)
        return int(s.getsockname()[1])


#: The id viser's web client gives its notice "Software WebGL rendering detected" (shown where
#: WebGL runs without a GPU, over the top left of the 3D figure).
SOFTWARE_RENDERING_NOTICE_ID = "webgl-software-rendering"
#: A style rule that hides that notice, and only it (other notices, e.g. "WebGL unavailable",
#: stay). Without a GPU the figure still renders and turns, more slowly (docs/VIEW.md).
HIDE_NOTICE_CSS = f"#{SOFTWARE_RENDERING_NOTICE_ID} {{ display: none !important; }}"


def hide_software_rendering_notice(page: str) -> str:
    """``page`` (viser's HTML) with :data:`HIDE_NOTICE_CSS` in its head."""
    style = f"<style>{HIDE_NOTICE_CSS}</style>"
    head = page.find("<head>")
    if head < 0:
        return style + page
    return page[:head + len("<head>")] + style + page[head + len("<head>"):]


def static_html(robot: Delta, p: ArrayLike, theta1: ArrayLike, *, surface: Optional[Surface] = None,
                cylinder: Optional[Cylinder] = None, box: Optional[InscribedBox] = None, cells: int = 32,
                bed_z: Optional[float] = None) -> str:
    """A self-contained HTML page (viser's offline export: its web client with the scene inside,
    no server, no network) showing the robot with the platform at ``p`` and the motors at
    ``theta1``, the workspace boundary (``surface``, else extracted at ``cells``), and the
    inscribed ``cylinder`` and ``box`` if given (:class:`clavel.analysis.Cylinder`,
    :class:`clavel.analysis.InscribedBox`), and the scale grid (on a printer's bed at ``bed_z``, m
    in the base frame, if given). The reader turns, pans and zooms it with the mouse."""
    import viser

    server = quiet(viser.ViserServer, host="127.0.0.1", port=free_port(), verbose=False)
    try:
        server.scene.set_up_direction("+z")
        configure_lighting(server.scene)
        set_camera(server.initial_camera, robot, distance=0.72, shift=False)
        RobotDrawing(server.scene, robot, p, theta1)
        layers = Layers(server.scene, robot)
        layers.set_workspace(surface if surface is not None else workspace_surface(robot, cells=cells))
        if cylinder is not None:
            layers.set_cylinder(cylinder.radius, cylinder.z_min, cylinder.z_max)
        if box is not None:
            layers.set_box(box.half_widths, box.z_min, box.z_max)
        layers.set_grid(bed_z, "the bed" if bed_z is not None else None)
        return hide_software_rendering_notice(server.scene.as_html())
    finally:
        quiet(server.stop)
