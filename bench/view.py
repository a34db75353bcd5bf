"""``clavel view`` in headless Chromium without a GPU (WebGL in SwiftShader, as the browser
tests run it), at 1400 x 900: how long until the first readout shows, against viser's own
client with one line of HTML measured in the same run (the floor: loading viser's web client),
and how the drawn pose follows a drag, before and after the drag's lighter scene, in one run.

The start-up, from starting a fresh Python to the first readout in the page as a user sees it
(Python and clavel imported, the server built and served, the page opened, the readout shown),
with the slice and the workspace built before the server is served (as the view started
before) and after the first readout (as now), alternated with the floor (viser's own server
and client, one line of HTML, the same way); the page's load event is given too.

The drag: the platform is moved along a circle 30 times a second through the view's own drag
callback (what a mouse drag on the handle sends: a "start", positions, an "end"), for
``--seconds`` s, with ``light_drag`` off (the whole scene throughout, as before) and on,
alternated ``--reps`` times. Measured:

- the server's time per drag event (inverse kinematics, readout, the robot's meshes);
- the frames per second the page *renders* (animation frames in which WebGL drew: the client
  renders on demand, so an idle page draws about once a second), and the browser's CPU time
  per second and per frame (its processes', by psutil): on a machine shared with other work,
  the CPU time per frame says what a frame costs whatever share of the CPU the browser got;
- the lag from a drag position given to the server to the end of the first frame rendered
  after its update reached the page (the arrival of the web socket's messages, read where the
  client's worker hands them over; the end of a frame, the next animation frame after its draw
  calls). The pointer's own way to the server (a local web socket message) is not in it.

    python3 bench/view.py                  # prints the numbers (JSON), with the processor
    python3 bench/view.py --skip-start     # the drag only
    python3 bench/view.py --skip-drag      # the start-up only
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import numpy as np  # noqa: E402

import clavel  # noqa: E402
from browser import LAUNCH_ARGS, chromium_path  # noqa: E402
from clavel.view import Viewer  # noqa: E402
from machine import processor  # noqa: E402

#: Counts, in the page, the animation frames in which WebGL drew (their draw calls' first and
#: last times) and the arrival of the web socket's messages (the client's worker hands them to
#: the page): epoch milliseconds, as Python's time.time() * 1e3 on the same machine.
PAGE_PROBE = """
(() => {
  const now = () => performance.timeOrigin + performance.now();
  const probe = window.__probe = { frames: [], arrivals: [], drew: null };
  for (const C of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (!C) continue;
    for (const name of ["drawElements", "drawArrays", "drawArraysInstanced", "drawElementsInstanced"]) {
      const f = C.prototype[name];
      if (!f) continue;
      C.prototype[name] = function (...args) {
        if (probe.drew === null) probe.drew = now();
        return f.apply(this, args);
      };
    }
  }
  const loop = () => {
    if (probe.drew !== null) { probe.frames.push([probe.drew, now()]); probe.drew = null; }
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
  const W = window.Worker;
  window.Worker = class extends W {
    constructor(...args) {
      super(...args);
      this.addEventListener("message", () => probe.arrivals.push(now()));
    }
  };
})();
"""


#: The start-up's three servers, each run in a fresh Python (as ``clavel view`` starts): they
#: print the address once served. "before": the slice and the workspace built before the server
#: is served, as the view started before (the inscribed shapes, computed in the background then
#: too, left out: their cost falls on "after" alone); "after": as the view starts now.
_START = {
    "floor": ("import time, viser\nfrom clavel.view.scene import free_port, quiet\n"
              "s = quiet(viser.ViserServer, host='127.0.0.1', port=free_port(), verbose=False)\n"
              "s.gui.add_html('<div id=\"bare\">viser</div>')\nprint(f'http://127.0.0.1:{s.get_port()}/', flush=True)\n"
              "time.sleep(600)\n"),
    "before": ("import time, clavel\nfrom clavel.view import Viewer\n"
               "v = Viewer(clavel.preset('default'), 'default', port=0, background=False, inscribed=False)\n"
               "print(v.url, flush=True)\ntime.sleep(600)\n"),
    "after": ("import time, clavel\nfrom clavel.view import Viewer\n"
              "v = Viewer(clavel.preset('default'), 'default', port=0)\nprint(v.url, flush=True)\ntime.sleep(600)\n"),
}


def _open(browser: Any, url: str, selector: str) -> tuple[Any, dict[str, float]]:
    """A 1400 x 900 page at ``url`` once ``selector`` shows, and its times (s): to the load
    event and to ``selector``."""
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    page.add_init_script(PAGE_PROBE)
    t = time.perf_counter()
    page.goto(url, wait_until="load", timeout=180000)
    loaded = time.perf_counter() - t
    page.wait_for_selector(selector, timeout=180000)
    return page, {"load_event_s": loaded, "shown_s": time.perf_counter() - t}


def _browser_cpu_s() -> float:
    """The CPU time (user + system, s) of the browser's processes so far: this process's
    descendants that are Chromium's (psutil; NaN without it)."""
    try:
        import psutil
    except ImportError:
        return math.nan
    total = 0.0
    for proc in psutil.Process().children(recursive=True):
        try:
            if "chrom" in proc.name().lower() or "headless" in proc.name().lower():
                t = proc.cpu_times()
                total += t.user + t.system
        except psutil.Error:
            pass
    return total


def _drag(view: Viewer, page: Any, seconds: float) -> dict[str, float]:
    """Drags ``view``'s platform along a circle at 30 positions a second for ``seconds`` s while
    ``page`` shows it; the frames it renders and the lag of the drawn pose."""
    client = object()
    home = np.asarray(view.last_pose.p, float)

    def event(p: np.ndarray, phase: str) -> None:
        view._on_drag(SimpleNamespace(client=client, phase=phase, target=SimpleNamespace(position=tuple(p))))

    page.evaluate("() => { window.__probe.frames.length = 0; window.__probe.arrivals.length = 0; }")
    sent: list[tuple[float, float]] = []  # (given to the server, its call returned), epoch ms
    per_event = []
    event(home, "start")
    cpu0 = _browser_cpu_s()
    start = time.perf_counter()
    k = 0
    while time.perf_counter() - start < seconds:
        a = 2 * math.pi * k / 60
        p = home + 0.1 * np.array([math.cos(a), math.sin(a), 0.0])
        t, w = time.perf_counter(), time.time()
        event(p, "update")
        per_event.append(time.perf_counter() - t)
        sent.append((w * 1e3, time.time() * 1e3))
        k += 1
        time.sleep(max(0.0, 1 / 30 - per_event[-1]))
    elapsed = time.perf_counter() - start
    cpu = _browser_cpu_s() - cpu0
    event(p, "end")
    page.wait_for_timeout(1500)
    probe = page.evaluate("() => window.__probe")
    frames = [f for f in probe["frames"] if sent[0][0] <= f[0] <= sent[-1][1]]
    arrivals = sorted(probe["arrivals"])
    lags = []
    for given, returned in sent:
        arrival = next((a for a in arrivals if a >= returned - 1.0), None)
        if arrival is None:
            continue
        shown = next((f[1] for f in probe["frames"] if f[0] >= arrival), None)
        if shown is not None:
            lags.append(shown - given)
    # The 3D canvas's drawing buffer over its CSS width: the pixel ratio viser's client drew at
    # (it lowers it, to 0.75 at the least, after 2.5 s of frames slower than it wants).
    ratio = page.evaluate("() => Math.max(...[...document.querySelectorAll('canvas')].map("
                          "c => c.clientWidth ? c.width / c.clientWidth : 0))")
    event(home, "start")  # back home for the next run
    event(home, "end")
    return {"drag_events": k, "server_ms_median": 1e3 * statistics.median(per_event),
            "server_ms_max": 1e3 * max(per_event), "frames_per_s": len(frames) / elapsed,
            "browser_cpu_s_per_s": cpu / elapsed, "browser_cpu_ms_per_frame": 1e3 * cpu / max(len(frames), 1),
            "lag_ms_median": statistics.median(lags) if lags else math.nan,
            "lag_ms_p90": float(np.percentile(lags, 90)) if lags else math.nan, "pixel_ratio_at_end": ratio}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=4.0, help="each drag's length, s (default 4)")
    ap.add_argument("--reps", type=int, default=2, help="start-ups and drags per variant, alternated (default 2)")
    ap.add_argument("--skip-start", action="store_true", help="measure the drag only")
    ap.add_argument("--skip-drag", action="store_true", help="measure the start-up only")
    args = ap.parse_args()

    from playwright.sync_api import sync_playwright

    out: dict[str, Any] = {"processor": processor(), "cpus": os.cpu_count()}
    views: dict[str, Viewer] = {"light": Viewer(clavel.preset("default"), "default", port=0, background=False),
                                "full": Viewer(clavel.preset("default"), "default", port=0, background=False,
                                               light_drag=False)}
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=chromium_path(), headless=True, args=LAUNCH_ARGS)
            if not args.skip_start:
                # From a fresh Python to the first readout in the page (_START). Alternated, so
                # that the load on the machine falls on all three.
                runs: dict[str, list[dict[str, float]]] = {"floor": [], "before": [], "after": []}
                for _ in range(args.reps):
                    for key in ("floor", "before", "after"):
                        t = time.perf_counter()
                        proc = subprocess.Popen([sys.executable, "-c", _START[key]], stdout=subprocess.PIPE, text=True,
                                                env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
                        try:
                            assert proc.stdout is not None
                            url = proc.stdout.readline().strip()
                            served = time.perf_counter() - t
                            page, times = _open(browser, url, "#bare" if key == "floor" else "#clavel-readout")
                            total = time.perf_counter() - t
                            page.close()
                        finally:
                            proc.terminate()
                            proc.wait(30)
                        runs[key].append({"served_s": served, **times, "total_s": total})
                out["first_readout"] = runs
                med = {k: statistics.median(r["total_s"] for r in rs) for k, rs in runs.items()}
                out["first_readout_median_s"] = med
                out["first_readout_ratio_to_floor"] = {k: med[k] / med["floor"] for k in ("before", "after")}
            drags: dict[str, list[dict[str, float]]] = {"full": [], "light": []}
            for _ in range(0 if args.skip_drag else args.reps):
                for key in ("full", "light"):
                    page, _times = _open(browser, views[key].url, "#clavel-readout")
                    page.wait_for_timeout(2000)
                    # Two drags on one page: the first as a fresh page draws it, the second once
                    # the client has adapted its pixel ratio to the frame rate.
                    drags[key].append(_drag(views[key], page, args.seconds))
                    drags[key].append(_drag(views[key], page, args.seconds))
                    page.close()
            if not args.skip_drag:
                out["drag_full_scene"] = drags["full"]
                out["drag_light_scene"] = drags["light"]
            browser.close()
    finally:
        for view in views.values():
            view.stop()
    try:
        out["load_average"] = os.getloadavg()
    except OSError:
        pass
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
