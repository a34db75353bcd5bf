"""``clavel view`` in headless Chromium without a GPU (WebGL in SwiftShader, as the browser
tests run it): how long until the first readout shows, against viser's own client with one
line of HTML measured in the same run (the floor: loading viser's web client), and how the
picture follows a drag.

The drag: the platform is moved along a circle 30 times a second through the view's own drag
callback (what a mouse drag on the handle sends), for 4 s; measured are the server's time per
drag event (inverse kinematics, readout, the robot's meshes) and the frames per second the
browser draws meanwhile (requestAnimationFrame callbacks counted in the page).

    python3 bench/view.py            # prints the numbers, and the processor
"""

from __future__ import annotations

import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path
from types import SimpleNamespace

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import numpy as np  # noqa: E402

import clavel  # noqa: E402
from browser import LAUNCH_ARGS, chromium_path  # noqa: E402
from clavel.view import Viewer  # noqa: E402
from clavel.view.scene import free_port, quiet  # noqa: E402


def _processor() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _first(browser, url: str, selector: str) -> float:
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    t = time.perf_counter()
    page.goto(url)
    page.wait_for_selector(selector, timeout=180000)
    dt = time.perf_counter() - t
    page.close()
    return dt


def main() -> None:
    import viser
    from playwright.sync_api import sync_playwright

    bare = quiet(viser.ViserServer, host="127.0.0.1", port=free_port(), verbose=False)
    bare.gui.add_html('<div id="bare">viser</div>')
    t = time.perf_counter()
    view = Viewer(clavel.preset("default"), "default", port=0)
    built = time.perf_counter() - t
    out: dict[str, object] = {"processor": _processor(), "viewer_built_s": built}
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=chromium_path(), headless=True, args=LAUNCH_ARGS)
            floors, firsts = [], []
            for _ in range(2):  # alternated, so that the load on the machine falls on both
                floors.append(_first(browser, f"http://127.0.0.1:{bare.get_port()}/", "#bare"))
                firsts.append(_first(browser, view.url, "#clavel-readout"))
            out.update(viser_first_html_s=floors, view_first_readout_s=firsts,
                       ratio=statistics.median(firsts) / statistics.median(floors))
            page = browser.new_page(viewport={"width": 1400, "height": 900})
            page.goto(view.url)
            page.wait_for_selector("#clavel-readout", timeout=180000)
            page.wait_for_timeout(3000)
            page.evaluate("() => { window.__frames = 0; const f = () => { window.__frames++; requestAnimationFrame(f); };"
                          " requestAnimationFrame(f); }")
            client = SimpleNamespace(client=object())
            home = np.asarray(view.last_pose.p, float)
            per_event = []
            start = time.perf_counter()
            k = 0
            while time.perf_counter() - start < 4.0:
                a = 2 * math.pi * k / 60
                p = home + 0.1 * np.array([math.cos(a), math.sin(a), 0.0])
                t = time.perf_counter()
                view._on_drag(SimpleNamespace(client=client.client, target=SimpleNamespace(position=tuple(p))))
                per_event.append(time.perf_counter() - t)
                k += 1
                time.sleep(max(0.0, 1 / 30 - per_event[-1]))
            frames = page.evaluate("() => window.__frames")
            out.update(drag_events=k, drag_event_ms_median=1e3 * statistics.median(per_event),
                       drag_event_ms_max=1e3 * max(per_event), frames_per_s=frames / (time.perf_counter() - start))
            browser.close()
    finally:
        view.stop()
        quiet(bare.stop)
    try:
        import os
        out["load_average"] = os.getloadavg()
    except OSError:
        pass
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
