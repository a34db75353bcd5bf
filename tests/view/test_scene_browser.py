"""The 3D figure's surfaces in headless Chromium, compared by pixel statistics: the workspace
surface without speckle, the inscribed shapes' caps seen from below without wedges, and
viser's "Software WebGL rendering detected" notice hidden. Each check is first run on the way
the figure was drawn before (a translucent mesh that writes depth, double-sided caps, the notice
shown) and must find the defect there: a check that cannot fail proves nothing."""

from __future__ import annotations

import numpy as np
import pytest

import clavel
from browser import chromium, image_stats, new_page, pixels  # noqa: F401 (fixture)
from clavel.view import scene as sc
from clavel.view.layers import box_mesh, cylinder_mesh, workspace_surface
from clavel.view.style import BOX_COLOUR, CYLINDER_COLOUR, WORKSPACE_COLOUR, rgb

ROBOT = clavel.preset("default")
W, H = 900, 600


@pytest.fixture(scope="module")
def surface():
    return workspace_surface(ROBOT, cells=36)


def _page(build, camera=None, hide_notice=True) -> str:
    """A static page (viser's offline export) of what ``build(scene)`` adds, seen from
    ``camera`` (position, look_at; default: the figure's own camera)."""
    import viser

    server = sc.quiet(viser.ViserServer, host="127.0.0.1", port=sc.free_port(), verbose=False)
    try:
        server.scene.set_up_direction("+z")
        sc.configure_lighting(server.scene)
        sc.set_camera(server.initial_camera, ROBOT, distance=0.72)
        if camera is not None:
            server.initial_camera.position, server.initial_camera.look_at = camera
        build(server.scene)
        page = server.scene.as_html()
    finally:
        sc.quiet(server.stop)
    return sc.hide_software_rendering_notice(page) if hide_notice else page


def _shot(chromium, tmp_path, page_html: str, name: str, settle: float = 25.0) -> np.ndarray:  # noqa: F811
    path = tmp_path / f"{name}.html"
    path.write_text(page_html)
    page, log = new_page(chromium, W, H)
    page.goto(path.as_uri())
    page.wait_for_function("() => [...document.querySelectorAll('canvas')].some(c => c.width > 100)", timeout=60000)
    # Until the picture stops changing (the scene decoded and drawn).
    last, still = None, 0
    for _ in range(int(settle / 0.5)):
        page.wait_for_timeout(500)
        img = pixels(page.screenshot())
        if last is not None and (np.abs(img - last).max(axis=-1) > 0.02).mean() < 1e-4 \
                and image_stats(img)["drawn"] > 0.02:
            still += 1
            if still >= 2:
                break
        else:
            still = 0
        last = img
    (tmp_path / f"{name}.png").write_bytes(page.screenshot())  # kept as the test's artefact
    assert log.errors == []
    page.close()
    return img


def speckle(img: np.ndarray, region: np.ndarray) -> float:
    """The share of the pixels inside ``region`` (a boolean mask, 4 px in from its edge) whose
    brightness differs by more than 0.02 from the median of the 5 x 5 pixels around them: the
    salt and pepper of triangles blended in a random order. Smooth shading does not count."""
    from scipy import ndimage

    g = img.mean(axis=-1)
    inner = ndimage.binary_erosion(region, iterations=4)
    rough = np.abs(g - ndimage.median_filter(g, size=5)) > 0.02
    return float(rough[inner].mean()) if inner.any() else 0.0


def _drawn(img: np.ndarray) -> np.ndarray:
    return np.abs(img - image_stats(img)["background"]).max(axis=-1) > 0.02


@pytest.fixture(scope="module")
def workspace_shots(chromium, tmp_path_factory, surface):  # noqa: F811
    """The workspace surface as drawn before (translucent and writing depth, the notice shown)
    and as drawn now (the mesh that Layers.set_workspace sends, without its rim line; the
    notice hidden)."""
    def old(scene):
        scene.add_mesh_simple("/ws", surface.vertices, surface.faces, color=rgb(WORKSPACE_COLOUR), opacity=0.5,
                              side="back", cast_shadow=False, receive_shadow=False)

    def new(scene):
        scene.add_glb("/ws", sc.translucent_glb(surface.vertices, surface.faces[:, ::-1], WORKSPACE_COLOUR, 0.5,
                                                unlit=True), cast_shadow=False, receive_shadow=False)

    tmp = tmp_path_factory.mktemp("workspace")
    return (_shot(chromium, tmp, _page(old, hide_notice=False), "workspace-before"),
            _shot(chromium, tmp, _page(new), "workspace-after"))


def test_the_workspace_surface_has_no_speckle(workspace_shots):
    before, after = workspace_shots
    s_before, s_after = speckle(before, _drawn(before)), speckle(after, _drawn(after))
    assert s_before > 0.02, s_before  # the check finds the old speckle
    assert s_after < 0.25 * s_before, (s_before, s_after)
    # The surface is there: as much of the picture covered.
    assert _drawn(after).mean() > 0.5 * _drawn(before).mean()


def _cap_wedges(img: np.ndarray) -> float:
    """The spread of brightness over the middle of the drawn region (its middle half by radius:
    rims and edges left out): the shapes' caps seen through each other are a few even shades,
    fan triangles blended in their stored order are wedges of many."""
    region = _drawn(img)
    ys, xs = np.nonzero(region)
    cy, cx = ys.mean(), xs.mean()
    r = 0.5 * np.sqrt(region.sum() / np.pi)
    yy, xx = np.mgrid[:img.shape[0], :img.shape[1]]
    inner = region & ((yy - cy) ** 2 + (xx - cx) ** 2 < r ** 2)
    return speckle(img, inner) + float(np.abs(np.diff(img.mean(axis=-1), axis=1))[inner[:, 1:]].mean())


def test_the_inscribed_shapes_seen_from_below_have_no_wedges(chromium, tmp_path):  # noqa: F811
    radius, z0, z1 = 0.35, -0.9, -0.6
    half = np.array([0.24, 0.24])
    below = ((0.6, -0.7, -1.9), (0.0, 0.0, -0.75))

    def old(scene):  # double-sided and writing depth, as drawn before
        for name, (v, f), colour, opacity in (("cyl", cylinder_mesh(radius, z0, z1), CYLINDER_COLOUR, 0.18),
                                              ("box", box_mesh(half, z0, z1), BOX_COLOUR, 0.15)):
            scene.add_mesh_simple(f"/{name}", v, f, color=rgb(colour), opacity=opacity, side="double",
                                  cast_shadow=False, receive_shadow=False)

    def new(scene):
        layers = sc.Layers(scene, ROBOT)
        layers._solid("cylinder", cylinder_mesh(radius, z0, z1), np.zeros((0, 2, 3)), CYLINDER_COLOUR, 0.18)
        layers._solid("box", box_mesh(half, z0, z1), np.zeros((0, 2, 3)), BOX_COLOUR, 0.15)

    before = _shot(chromium, tmp_path, _page(old, camera=below), "shapes-before")
    after = _shot(chromium, tmp_path, _page(new, camera=below), "shapes-after")
    w_before, w_after = _cap_wedges(before), _cap_wedges(after)
    assert w_before > 0.005, w_before  # the check finds the old wedges
    assert w_after < 0.2 * w_before, (w_before, w_after)


def _notice(img: np.ndarray) -> float:
    """The share of drawn pixels in the top left corner, where viser shows its notices (the
    figure's scene is clear of it)."""
    return float(_drawn(img[10:125, 10:165]).mean())


def test_the_software_rendering_notice_is_hidden(workspace_shots):
    shown, hidden = workspace_shots
    assert _notice(shown) > 0.03, _notice(shown)  # the check sees the notice where it is shown
    assert _notice(hidden) < 0.002, _notice(hidden)
