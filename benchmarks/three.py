"""The three.js module's cost: the exported demo face drawn by three.js with the WrinklesPlugin,
against the same scene in plain three.js (no plugin), 512x512, in headless Chromium on SwiftShader.

Each run loads ``js/examples/basic.html`` (with and without ``?plain=1``), poses the surprise and
times 100 frames, each waited for; the runs alternate, three of each, and the ratio is of the
medians. Target: at most 1.25x.

    .venv/bin/python benchmarks/three.py
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=100, help="frames timed per run (default 100)")
    ap.add_argument("--runs", type=int, default=3, help="runs of each, alternated (default 3)")
    args = ap.parse_args()
    import urllib.parse

    from playwright.sync_api import sync_playwright

    from helpers import CHROMIUM, CHROMIUM_FLAGS, serve
    from wrinkles.cli import main as cli
    from wrinkles.demo.build import write_crease_poses, write_face

    d = Path(tempfile.mkdtemp(prefix="wrinkles-three-bench-"))
    glb = write_face(d)
    poses = write_crease_poses(d)
    assert cli(["export", str(glb), "--poses", str(poses), "-q", "-o", str(d / "face.glb")]) == 0
    times: dict[str, list[float]] = {"plugin": [], "plain": []}
    with sync_playwright() as p, serve(d) as base:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_FLAGS)
        for _ in range(args.runs):
            for kind in ("plugin", "plain"):
                q = {"glb": "/fixtures/face.glb", "size": 512, **({"plain": 1} if kind == "plain" else {})}
                page = browser.new_page()
                page.goto(f"{base}/examples/basic.html?{urllib.parse.urlencode(q)}")
                page.wait_for_function("window.example && (example.ready || example.error)", timeout=90_000)
                state = {"expression": "surprise"} if kind == "plugin" else {}
                times[kind].append(page.evaluate(f"example.time({state}, {args.frames})"))
                page.close()
        renderer = None
        page = browser.new_page()
        page.goto(f"{base}/examples/basic.html?glb=/fixtures/face.glb&plain=1")
        page.wait_for_function("window.example && (example.ready || example.error)", timeout=90_000)
        renderer = page.evaluate(
            "(() => { const gl = document.querySelector('canvas').getContext('webgl2'); const e = gl.getExtension('WEBGL_debug_renderer_info'); return e ? gl.getParameter(e.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER); })()"
        )
        browser.close()
    a, b = statistics.median(times["plugin"]), statistics.median(times["plain"])
    print(f"three.js {'0.187.0'}, demo face at 512x512, {renderer}; {args.frames} frames a run, {args.runs} runs each")
    print(
        f"  with the WrinklesPlugin (surprise): {a:.2f} ms a frame ({1000 / a:.1f} fps); runs {', '.join(f'{t:.2f}' for t in times['plugin'])}"
    )
    print(
        f"  plain three.js:                     {b:.2f} ms a frame ({1000 / b:.1f} fps); runs {', '.join(f'{t:.2f}' for t in times['plain'])}"
    )
    print(f"  ratio: {a / b:.2f}x   (target <= 1.25x)")
    print("  target met" if a / b <= 1.25 else "  TARGET NOT MET")


if __name__ == "__main__":
    main()
