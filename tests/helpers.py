import base64
import contextlib
import functools
import http.server
import json
import os
import shutil
import subprocess
import threading
import urllib.parse
from pathlib import Path

import numpy as np
import pytest

from wrinkles.io import write_normal_map

ROCKETBOX = ("rocketbox_face_rig", "Female_Adult_01.glb")
BROWS = [
    "Bip01 LInnerEyebrow",
    "Bip01 RInnerEyebrow",
    "Bip01 MMiddleEyebrow",
    "Bip01 LOuterEyebrow",
    "Bip01 ROuterEyebrow",
]


def similarity_residual(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance left after the best similarity transform of ``a`` onto ``b``, relative to b's size."""
    a0, b0 = a - a.mean(0), b - b.mean(0)
    u, sv, vt = np.linalg.svd(a0.T @ b0)
    d = 1.0 if np.linalg.det(u @ vt) > 0 else -1.0
    dm = np.diag([1.0, 1.0, d])
    rot = (u @ dm @ vt).T
    scale = float((sv * np.diag(dm)).sum() / (a0**2).sum())
    return float(np.abs(scale * a0 @ rot.T - b0).max() / np.ptp(b, axis=0).max())


def one_line_error(capsys, argv, words: str) -> str:
    """Run the CLI in-process: exit code 2, one line on stderr naming the problem, no traceback."""
    from wrinkles.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert words.lower() in err.lower(), err
    return err


def transform_feedback(renderer, pose) -> list[tuple[np.ndarray, np.ndarray]]:
    """The vertex shader's skinned positions and coefficients, ``[(V, 3), (V, 4)]`` per primitive,
    read back by transform feedback (a vertex-only variant of the renderer's program)."""
    import moderngl

    from wrinkles.render import renderer as R
    from wrinkles.render import shaders

    ctx = renderer.ctx
    defines = {**renderer.defines, "VIEW": 0, "WRINKLES": 0, "BLEND": 0}
    raw = shaders.program(ctx, R.SHADER, defines, varyings=("v_world", "v_beta"), fragment=False)
    prog = R.Program(raw, R.UNIFORMS)
    prog.set(u_mode=R.choices.COEFFICIENT_MODES.index(renderer.mode), u_view_proj=np.eye(4, dtype="f4").tobytes())
    prog.set(**R.UNITS, u_weight_joint=-1, u_point_grid=0)
    world, alpha = pose.world(), renderer.alpha(pose)
    renderer.bind_shared()
    renderer.fbo.use()  # a complete framebuffer must be bound, even with rasterization discarded
    out = []
    for d in renderer.draws:
        renderer.upload(world, alpha, d.prim.skin)
        prog.set(**renderer.bind_morphs(d, pose))
        buf = ctx.buffer(reserve=d.count * 7 * 4)
        vao = ctx.vertex_array(raw, d.content(raw))
        vao.transform(buf, moderngl.POINTS, vertices=d.count)
        arr = np.frombuffer(buf.read(), np.float32).reshape(d.count, 7)
        vao.release()
        buf.release()
        out.append((arr[:, :3].copy(), arr[:, 3:].copy()))
    prog.release()
    return out


def coefficient_points(renderer, pose, k: int) -> list[np.ndarray]:
    """The ``coefficients:K`` view's value at every vertex, read back from a linear framebuffer (each
    vertex drawn as one point at pixel ``(i % W, i // W)``), uint8 ``(V,)`` per primitive."""
    import moderngl

    from wrinkles.render import View

    ctx = renderer.ctx
    view = View("coefficients", pose=k)
    world, alpha = pose.world(), renderer.alpha(pose)
    prog = renderer.program(view, True, "whiteout")
    renderer.frame_uniforms(prog, view)
    prog.set(u_point_grid=1, u_weight_joint=-1)
    renderer.bind_shared()
    w, h = renderer.size
    rb = ctx.renderbuffer((w, h), 4)
    fbo = ctx.framebuffer([rb])
    out = []
    for d in renderer.draws:
        n = d.count
        assert n <= w * h, "the framebuffer is too small for one pixel per vertex"
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.disable(moderngl.DEPTH_TEST)
        fbo.clear(0, 0, 0, 1)
        renderer.upload(world, alpha, d.prim.skin)
        prog.set(**renderer.bind_morphs(d, pose))
        vao = ctx.vertex_array(prog.prog, d.content(prog.prog))
        vao.render(moderngl.POINTS, vertices=n)
        vao.release()
        img = np.frombuffer(fbo.read(components=3, alignment=1), np.uint8).reshape(h, w, 3)
        out.append(img[..., 0].reshape(-1)[:n].copy())  # bottom-up rows: pixel i is vertex i
    prog.set(u_point_grid=0)
    renderer.fbo.use()  # never release the bound framebuffer: moderngl rebinds it on the next creation
    fbo.release()
    rb.release()
    return out


def poses_file(tmp_path, refs=None, extra=None):
    """A poses file for the Rocketbox face rig (brows up, frown; surprise, head turn) in ``tmp_path``."""
    flat = np.zeros((8, 8, 3), np.float32)
    flat[..., 2] = 1
    write_normal_map(tmp_path / "forehead.png", flat)
    write_normal_map(tmp_path / "frown.png", flat)
    doc = {
        "head_bone": None,
        "reference_poses": refs
        if refs is not None
        else [
            {"name": "neutral"},
            {"name": "brows_up", "wrinkle_map": "forehead.png", "pose": {b: {"offset": [0.008, 0, 0]} for b in BROWS}},
            {
                "name": "frown",
                "wrinkle_map": "frown.png",
                "pose": {
                    "Bip01 LInnerEyebrow": {"offset": [-0.004, 0, -0.006]},
                    "Bip01 RInnerEyebrow": {"offset": [-0.004, 0, 0.006]},
                },
            },
        ],
        "expressions": {
            "surprise": {"pose": {b: {"offset": [0.004, 0, 0]} for b in BROWS}},
            "head_turn": {"pose": {"Bip01 Head": {"rotate": [0, 1, 0, 30]}}},
        },
    }
    doc.pop("head_bone")
    doc.update(extra or {})
    (tmp_path / "poses.json").write_text(json.dumps(doc))
    return tmp_path / "poses.json"


ROOT = Path(__file__).resolve().parents[1]
NODE_PREFIX = ROOT / ".venv" / "node"


def validate(path: Path) -> dict:
    """The Khronos validator's issues for ``path`` (fails under CI, skips elsewhere, without node)."""
    if shutil.which("node") is None or not (NODE_PREFIX / "node_modules" / "gltf-validator").exists():
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail("node or the gltf-validator package is missing (make test installs it)")
        pytest.skip("node or gltf-validator is not installed (make test installs it)")
    r = subprocess.run(["node", str(ROOT / "tests" / "js" / "validate.js"), str(path), str(NODE_PREFIX)],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_FLAGS = ["--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--ignore-gpu-blocklist"]


@contextlib.contextmanager
def chromium():
    """Debian's headless Chromium driven by Playwright (WebGL2 on SwiftShader); skipped with a reason
    when it is missing outside CI (`make` installs it), a failure under CI."""
    if not os.path.exists(CHROMIUM):
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail("chromium is missing (`make` installs it)")
        pytest.skip("chromium is not installed (`make test` installs it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_FLAGS)
        try:
            yield b
        finally:
            b.close()


def canvas_image(target) -> np.ndarray:
    import cv2

    data = target.evaluate("document.querySelector('canvas').toDataURL('image/png')")
    img = cv2.imdecode(np.frombuffer(base64.b64decode(data.split(",", 1)[1]), np.uint8), cv2.IMREAD_COLOR)[..., ::-1]
    return img.astype(int)


def open_page(browser, url: str, states: tuple = (), in_frame: str | None = None):
    """Load ``url``; wait for two frames drawn (or an error or a message) by the viewer (the one in the
    iframe whose address ends with ``in_frame`` when given); capture its canvas, then again after each
    of ``states`` (patches for ``wrinkles.set``, two frames each). Returns the canvases (RGB int
    arrays), what the console and the network said, the viewer's ``window.wrinkles`` and its visible
    message."""
    page = browser.new_page(viewport={"width": 1100, "height": 800})
    logs = []
    page.on("console", lambda m: logs.append(f"console {m.type}: {m.text}"))
    page.on("pageerror", lambda e: logs.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: logs.append(f"request failed: {r.url[:100]}"))
    page.goto(url)
    target = page
    if in_frame is not None:
        page.wait_for_load_state("load")
        target = next(f for f in page.frames if f.url.split("?")[0].endswith(in_frame))
    done = "wrinkles.error || wrinkles.messages.length"
    target.wait_for_function(f"window.wrinkles && (wrinkles.frames >= 2 || {done})", timeout=90_000)
    images = [canvas_image(target)]
    for patch in states:
        n = target.evaluate(f"(wrinkles.set({json.dumps(patch)}), wrinkles.frames)")
        target.wait_for_function(f"wrinkles.frames >= {n + 2} || {done}", timeout=90_000)
        images.append(canvas_image(target))
    api = target.evaluate(
        "({frames: wrinkles.frames, fps: wrinkles.fps, error: wrinkles.error, messages: wrinkles.messages})"
    )
    shown = target.locator("#message").is_visible()
    text = target.locator("#message").inner_text() if shown else ""
    page.close()
    return images, logs, api, text


# ---- the three.js module's example page (js/examples/basic.html), served over localhost ----


class _Handler(http.server.SimpleHTTPRequestHandler):
    """js/ at the root, the test's files under /fixtures/."""

    fixtures = None

    def translate_path(self, path):
        p = urllib.parse.urlparse(path).path
        if p.startswith("/fixtures/"):
            return str(self.fixtures / urllib.parse.unquote(p[len("/fixtures/") :]))
        return super().translate_path(path)

    def log_message(self, *args):
        pass


@contextlib.contextmanager
def serve(fixtures):
    if not (ROOT / "js" / "node_modules" / "three" / "build" / "three.module.js").exists():
        pytest.fail("js/node_modules is missing: `make test` installs three.js (npm ci --prefix js)")
    handler = type("H", (_Handler,), {"fixtures": fixtures})
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(handler, directory=str(ROOT / "js")))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def desktop_camera(glb) -> str:
    """The camera `wrinkles render` frames the head with, as the page takes it."""
    from wrinkles.render.camera import frame_points
    from wrinkles.render.scene import focus_points
    from wrinkles.rig import WrinkleRig, load_character
    from wrinkles.rig.export import poses_from_extras

    ch = load_character(glb)
    rig = WrinkleRig.build(ch, poses_from_extras(ch))
    cam = frame_points(focus_points(ch, rig), 1.0, 0.0, margin=1.15)
    return json.dumps({"view": cam.view.T.reshape(-1).tolist(), "proj": cam.proj.T.reshape(-1).tolist()})


def decode(data_url: str) -> np.ndarray:
    import cv2

    raw = base64.b64decode(data_url.split(",", 1)[1])
    return cv2.imdecode(np.frombuffer(raw, np.uint8), cv2.IMREAD_COLOR)[..., ::-1].astype(int)


def page_states(browser, base, glb_name, camera, states, size: int = 384):
    """Load the example on a glb (with ``camera``: a JSON of column-major ``view`` and ``proj``); the pictures of ``states``, what the console said, the page's facts."""
    page = browser.new_page(viewport={"width": 900, "height": 700})
    logs = []
    page.on("console", lambda m: logs.append(f"console {m.type}: {m.text}"))
    page.on("pageerror", lambda e: logs.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: logs.append(f"request failed: {r.url[:100]}"))
    q = urllib.parse.urlencode({"glb": f"/fixtures/{glb_name}", "size": size, **({"camera": camera} if camera else {})})
    page.goto(f"{base}/examples/basic.html?{q}")
    page.wait_for_function("window.example && (example.ready || example.error)", timeout=90_000)
    facts = page.evaluate(
        "({error: example.error, expressions: example.expressions, animations: example.animations, wrinkles: example.hasWrinkles})"
    )
    images = (
        [decode(page.evaluate(f"example.render({json.dumps(s)})")) for s in states] if facts["error"] is None else []
    )
    page.close()
    return images, logs, facts
