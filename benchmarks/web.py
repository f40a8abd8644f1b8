"""Browser viewer benchmark: frames per second of the demo face at 512x512 in headless Chromium
(Debian's, driven by Playwright) on this machine's software WebGL2 (SwiftShader), with wrinkles and
without (``?wrinkles=0``), in one run, alternating, median of 3 windows of 4 s each.

    .venv/bin/python benchmarks/web.py
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from helpers import CHROMIUM, CHROMIUM_FLAGS
from wrinkles.cli import main
from wrinkles.demo.build import write_crease_poses, write_face

WINDOW_S = 4.0
ROUNDS = 3


def page(d: Path) -> Path:
    """The demo face with two reference poses (procedural crease maps), made a page."""
    glb, poses = write_face(d), write_crease_poses(d, 1024)
    assert main(["web", str(glb), "--poses", str(poses), "-q", "-o", str(d / "face.html")]) == 0
    return d / "face.html"


def fps(browser, url: str) -> tuple[float, str]:
    p = browser.new_page(viewport={"width": 1100, "height": 800})
    p.goto(url)
    p.wait_for_function("window.wrinkles && wrinkles.frames >= 3", timeout=120_000)
    f0, t0 = p.evaluate("wrinkles.frames"), time.perf_counter()
    p.wait_for_timeout(WINDOW_S * 1000)
    f1, t1 = p.evaluate("wrinkles.frames"), time.perf_counter()
    renderer = p.evaluate(
        "(() => { const gl = document.querySelector('canvas').getContext('webgl2');"
        " const d = gl.getExtension('WEBGL_debug_renderer_info');"
        " return d ? gl.getParameter(d.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER); })()"
    )
    p.close()
    return (f1 - f0) / (t1 - t0), renderer


def main_() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # --help, and no stray argument
    from playwright.sync_api import sync_playwright

    if not shutil.which(CHROMIUM) and not Path(CHROMIUM).exists():
        sys.exit("chromium is not installed (`make` installs it)")
    with tempfile.TemporaryDirectory() as d, sync_playwright() as pw:
        html = page(Path(d))
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_FLAGS)
        q = "?expression=surprise&size=512"
        on, off, renderer = [], [], ""
        for _ in range(ROUNDS):
            v, renderer = fps(browser, html.as_uri() + q)
            on.append(v)
            off.append(fps(browser, html.as_uri() + q + "&wrinkles=0")[0])
        browser.close()
    a, b = statistics.median(on), statistics.median(off)
    print(f"browser viewer, demo face at 512x512, {renderer}")
    print(f"  with wrinkles:    {a:6.1f} fps ({1000 / a:.1f} ms a frame)")
    print(f"  without wrinkles: {b:6.1f} fps ({1000 / b:.1f} ms a frame)")
    print(f"  ratio (frame time with / without): {b / a:.2f}x")


if __name__ == "__main__":
    main_()
