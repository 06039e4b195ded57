"""The live viewer and the replay in a real browser (headless Chromium from the system, driven by playwright).

One short live chamfer run (``geodmp-drake simulate --meshcat``) in a subprocess: the page is opened while it runs,
the phase is paused and resumed and the tool pushed from the page, and after the run the server must still be up;
the robot, the workpiece and the paths must be in the picture, each found by hiding it in the page and comparing
the two screenshots, and the removal map (the run grinds: ``removal``) likewise; then the page's Stop button ends
the program.  The replay.html of the same run is checked the
same way, and the view.png of ``make demo`` is rendered from it.  Skipped, with the reason, where no browser starts.
"""
from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydrake")

from geodmp_drake.browser import (BrowserUnavailable, HeadlessBrowser, find_chromium, press_button,  # noqa: E402
                                  render_replay, seek_replay)
from geodmp_drake.live import STOP_BUTTON  # noqa: E402
from geodmp_drake.systems.live_controls import PAUSE_BUTTON, PUSH_BUTTON  # noqa: E402

pytestmark = pytest.mark.drake

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = """\
demonstration: synthetic_chamfer
duration: 5.0
plant_config: {time_step: 0.001, contact_model: hydroelastic_with_fallback, discrete_contact_approximation: lagged,
               use_sampled_output_ports: false}
removal: {enabled: true}
"""


@pytest.fixture(scope="module")
def browser():
    try:
        with HeadlessBrowser() as b:
            yield b
    except BrowserUnavailable as exc:
        pytest.skip(f"no headless browser: {exc}")


def test_no_browser_is_reported_with_the_reason(monkeypatch):
    monkeypatch.setenv("GEODMP_CHROMIUM", "/nonexistent/chromium")
    with pytest.raises(BrowserUnavailable, match="/nonexistent/chromium"):
        find_chromium()


def _shot(page) -> np.ndarray:
    from io import BytesIO

    from PIL import Image

    return np.asarray(Image.open(BytesIO(page.screenshot())).convert("RGB")).astype(int)


def _set_visible(page, path, visible: bool) -> None:
    page.evaluate("([p, v]) => { viewer.scene_tree.find(p).set_property('visible', v); viewer.set_dirty(); }",
                  [path, visible])
    page.wait_for_timeout(250)


def _footprint(page, path) -> np.ndarray:
    """The pixels that object ``path`` covers: the screenshot with it against the one without it."""
    full = _shot(page)
    _set_visible(page, path, False)
    without = _shot(page)
    _set_visible(page, path, True)
    return np.abs(full - without).max(axis=2) > 12, full  # software rendering: the same frame twice is identical


def _check_scene(page, where: str, save=None) -> dict:
    shot = _shot(page)
    h, w = shot.shape[:2]
    if save is not None:
        from PIL import Image

        Image.fromarray(shot.astype(np.uint8)).save(save)
    robot, full = _footprint(page, ["drake", "visualizer", "iiwa"])
    work, _ = _footprint(page, ["drake", "visualizer", "workpiece"])
    paths, _ = _footprint(page, ["drake", "paths"])
    removal, _ = _footprint(page, ["drake", "removal"])
    n = h * w
    assert robot.sum() > 0.03 * n, f"{where}: the robot covers {robot.sum() / n:.1%} of the picture"
    px = full[robot]
    r, g, b = px[:, 0], px[:, 1], px[:, 2]
    orange = (r > 60) & (r > 1.6 * g) & (g > b)  # the iiwa's orange (1.0, 0.42, 0.04), lit or shaded
    assert orange.mean() > 0.25, f"{where}: only {orange.mean():.0%} of the robot's pixels are its orange"
    assert work.sum() > 0.01 * n, f"{where}: the workpiece covers {work.sum() / n:.1%} of the picture"
    ys, xs = np.nonzero(work)
    assert abs(xs.mean() / w - 0.5) < 0.25 and abs(ys.mean() / h - 0.5) < 0.25, \
        f"{where}: the workpiece is not framed (its centre at {xs.mean() / w:.2f}, {ys.mean() / h:.2f} of the picture)"
    assert paths.sum() > 300, f"{where}: the paths cover {paths.sum()} pixels"
    assert removal.sum() > 40, f"{where}: the removal map covers {removal.sum()} pixels"
    return {"robot": robot.mean(), "robot_orange": orange.mean(), "workpiece": work.mean(), "paths": int(paths.sum()),
            "removal": int(removal.sum())}


def _reader(stream, lines: queue.Queue):
    for line in stream:
        lines.put(line.rstrip("\n"))
    lines.put(None)


def _wait_for(lines: queue.Queue, fragment: str, timeout: float, seen: list) -> str:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            line = lines.get(timeout=max(0.05, end - time.monotonic()))
        except queue.Empty:
            break
        if line is None:
            break
        seen.append(line)
        if fragment in line:
            return line
    raise AssertionError(f"no line with {fragment!r} within {timeout} s; the program printed:\n" + "\n".join(seen))


def test_live_run_and_replay_render_in_chromium(browser, tmp_path):
    scenario = tmp_path / "short.yaml"
    scenario.write_text(SCENARIO)
    out = tmp_path / "report"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "geodmp_drake.cli", "simulate", str(scenario), "--out", str(out),
                             "--meshcat", "--realtime-rate", "1"], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    lines: queue.Queue = queue.Queue()
    threading.Thread(target=_reader, args=(proc.stdout, lines), daemon=True).start()
    seen: list = []
    try:
        url = _wait_for(lines, "live view at", 120, seen).split("live view at ")[1].split(";")[0].split(" ")[0]
        page = browser.open_meshcat(url, timeout=120)  # the scene arrives when the run starts
        # Each press waits for the run to report the one before: two clicks within one poll would cancel out,
        # and the page may open late in the run on a loaded machine.
        press_button(page, PAUSE_BUTTON)
        _wait_for(lines, "live controls: phase paused", 60, seen)
        press_button(page, PAUSE_BUTTON)
        _wait_for(lines, "live controls: phase resumed", 60, seen)
        press_button(page, PUSH_BUTTON)  # 5 N against the feed for 0.5 s
        _wait_for(lines, "live controls: push of 5 N", 60, seen)
        _wait_for(lines, "still serving", 180, seen)
        assert proc.poll() is None, "the program ended with the run"
        with urllib.request.urlopen(url, timeout=10) as reply:
            assert reply.status == 200
        # The recording published at the end autoplays: hold it at the run's end, or the robot moves between the
        # screenshots that find each object.
        seek_replay(page, 1.0)
        live = _check_scene(page, "live page after the run", tmp_path / "live.png")
        page.get_by_text("Open Controls").click()
        page.get_by_text(STOP_BUTTON).click()  # a real click on the page's button
        assert proc.wait(timeout=30) == 0
        _wait_for(lines, "stopped from the page", 5, seen)
    finally:
        if proc.poll() is None:
            proc.kill()
    metrics = json.loads((out / "metrics.json").read_text())
    pauses = [e["to"] for e in metrics["live_controls"] if e["control"] == "paused"]
    assert pauses == [1.0, 0.0], metrics["live_controls"]
    pushes = [(e["from"], e["to"]) for e in metrics["live_controls"] if e["control"] == "push_N"]
    assert pushes[0] == (0.0, 5.0) and pushes[-1] == (5.0, 0.0), metrics["live_controls"]
    assert any("live controls: 4 change(s)" in s for s in seen)

    page = browser.open_meshcat((out / "replay.html").resolve().as_uri())
    assert seek_replay(page, 0.9) > 2.0
    replay = _check_scene(page, "replay.html")
    png = render_replay(out / "replay.html", out / "view.png", browser=browser)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    print("share of the picture / path pixels:", {"live": live, "replay": replay})
