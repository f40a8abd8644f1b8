"""The renderer against the NumPy reference, its invariants, golden images, its CLI and window."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from helpers import ROCKETBOX, coefficient_points, one_line_error, transform_feedback
from wrinkles.cli import main
from wrinkles.demo import face as F
from wrinkles.io import read_image, read_normal_map, write_normal_map, write_png
from wrinkles.render import Renderer, offscreen_context
from wrinkles.rig import WrinkleRig, load_character, load_poses

pytestmark = pytest.mark.gl

GOLDEN = Path(__file__).parent / "golden"
ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"


@pytest.fixture(scope="module")
def ctx():
    c = offscreen_context()
    yield c
    c.release()


@pytest.fixture(autouse=True)
def gl_errors(request):
    """Make the module's context current for a test that uses it (the CLI makes contexts of its own),
    and check no OpenGL error is left after it."""
    if "ctx" not in request.fixturenames:
        yield
        return
    c = request.getfixturevalue("ctx")
    with c:
        yield
        err = c.error
    assert err == "GL_NO_ERROR", f"OpenGL error after the test: {err}"


@pytest.fixture(scope="module")
def face(tmp_path_factory, demo_face_glb):
    """The demo face with its true crease maps as wrinkle maps (no acquisition: fast)."""
    d = tmp_path_factory.mktemp("face")
    glb = Path(shutil.copy(demo_face_glb, d / "demo-face.glb"))
    maps = {"brows_up": "forehead", "frown": "glabella"}
    for name, kind in maps.items():
        write_normal_map(d / f"w-{name}.png", F.crease_normals(kind, 256))
    doc = {
        "head_bone": "head",
        "reference_poses": [{"name": n, "wrinkle_map": f"w-{n}.png", "pose": p} for n, p in F.REFERENCE_POSES.items()],
        "expressions": {n: {"pose": p} for n, p in F.EXPRESSIONS.items()},
    }
    (d / "poses.json").write_text(json.dumps(doc))
    ch = load_character(glb)
    poses = load_poses(d / "poses.json")
    rig = WrinkleRig.build(ch, poses)
    wmaps = [read_normal_map(r.wrinkle_map) for r in poses.reference_poses]
    return d, ch, poses, rig, wmaps


@pytest.mark.slow
def test_gpu_skinning_matches_numpy(ctx, face, data):
    _, ch, poses, rig, maps = face
    r = Renderer(ctx, ch, rig, maps, size=(64, 64), samples=1)
    for name in ("surprise", "angry"):
        pose = poses.expression(name).resolve(ch, name)
        ((gpu, _),) = transform_feedback(r, pose)
        assert np.abs(gpu - ch.skinned_positions(pose)[0]).max() < 1e-5
    # a production rig: three primitives, 80 joints, a random pose
    rb = load_character(data(*ROCKETBOX))
    pose = rb.skeleton.rest_pose()
    rng = np.random.default_rng(0)
    from wrinkles.rig.transforms import axis_angle_quat

    for j in rb.joint_nodes:
        pose.set(int(j), rotation=axis_angle_quat(rng.normal(size=3), rng.uniform(-15, 15)))
    r2 = Renderer(ctx, rb, size=(64, 64), samples=1)
    for (gpu, _), ref in zip(transform_feedback(r2, pose), rb.skinned_positions(pose), strict=False):
        assert np.abs(gpu - ref).max() < 1e-5 * max(1.0, np.abs(ref).max())


@pytest.mark.parametrize("mode", ["paper", "weighted"])
def test_gpu_coefficients_match_vertex_coefficients(ctx, face, mode):
    _, ch, poses, rig, maps = face
    r = Renderer(ctx, ch, rig, maps, size=(128, 64), samples=1, mode=mode)
    for name in ("surprise", "angry", "sad"):
        pose = poses.expression(name).resolve(ch, name)
        ref = rig.coefficients(pose, mode=mode)  # (V, 2)
        ((_, beta),) = transform_feedback(r, pose)
        assert np.abs(beta[:, :2] - ref).max() < 1e-4
        assert np.all(beta[:, 2:] == 0)
        for k in range(2):
            view = coefficient_points(r, pose, k)[0]  # uint8 per vertex, one primitive
            assert np.abs(view / 255.0 - ref[:, k]).max() <= 1 / 255 + 1e-6


def test_all_alpha_zero_renders_as_no_wrinkles(ctx, face):
    _, ch, _, rig, maps = face
    r = Renderer(ctx, ch, rig, maps, size=(160, 160), samples=1)
    rest = ch.skeleton.rest_pose()
    assert np.abs(rig.alpha(rest)).max() == 0
    assert np.array_equal(r.render(rest), r.render(rest, wrinkles=False))


def test_wrinkles_change_pixels_only_where_coefficients_are_above_zero(ctx, face):
    _, ch, poses, rig, maps = face
    r = Renderer(ctx, ch, rig, maps, size=(256, 256), samples=1)
    pose = poses.expression("surprise").resolve(ch, "surprise")
    on, off = r.render(pose), r.render(pose, wrinkles=False)
    changed = np.abs(on.astype(int) - off.astype(int)).max(axis=2) > 0
    assert changed.sum() > 200  # the forehead lines are there
    covered = (r.render(pose, "coefficients:1")[..., 0] > 0) | (r.render(pose, "coefficients:2")[..., 0] > 0)
    covered = cv2.dilate(covered.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0  # edge pixels
    assert not (changed & ~covered).any()


def _golden(name: str, img: np.ndarray, mean_tol=1.5, big_tol=48, big_frac=0.002):
    path = GOLDEN / f"{name}.png"
    if os.environ.get("WRINKLES_UPDATE_GOLDEN") == "1":
        write_png(path, img)
        pytest.skip(f"golden image {path.name} regenerated")
    ref = read_image(path)
    diff = np.abs(ref.astype(int) - img.astype(int))
    ok = diff.mean() <= mean_tol and (diff.max(axis=2) > big_tol).mean() <= big_frac
    if not ok:
        ARTIFACTS.mkdir(exist_ok=True)
        write_png(ARTIFACTS / f"{name}-got.png", img)
        write_png(ARTIFACTS / f"{name}-diff.png", np.clip(diff * 4, 0, 255).astype(np.uint8))
    assert ok, f"{name}: mean diff {diff.mean():.2f}, see {ARTIFACTS}"


@pytest.mark.parametrize(
    "name, expr, view, wrinkles",
    [
        ("surprise-shaded", "surprise", "shaded", True),
        ("angry-shaded", "angry", "shaded", True),
        ("angry-influence", "angry", "influence", True),
        ("joy-normals", "joy", "normals", False),
    ],
)
def test_golden_images(ctx, face, name, expr, view, wrinkles):
    _, ch, poses, rig, maps = face
    r = Renderer(ctx, ch, rig, maps, size=(160, 160), samples=4)
    img = r.render(poses.expression(expr).resolve(ch, expr), view, wrinkles=wrinkles)
    _golden(name, img)


def test_rnm_and_whiteout_differ_only_on_wrinkles(ctx, face):
    _, ch, poses, rig, maps = face
    r = Renderer(ctx, ch, rig, maps, size=(160, 160), samples=1)
    pose = poses.expression("angry").resolve(ch, "angry")
    a, b = r.render(pose, blend="whiteout"), r.render(pose, blend="rnm")
    off = r.render(pose, wrinkles=False)
    d = np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 0
    covered = (r.render(pose, "coefficients:1")[..., 0] > 0) | (r.render(pose, "coefficients:2")[..., 0] > 0)
    covered = cv2.dilate(covered.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    assert d.sum() > 20 and not (d & ~covered).any()
    assert (np.abs(a.astype(int) - off.astype(int)).max(axis=2) > 0).sum() > 20


# --- the command line ---------------------------------------------------------------------


def _args(face, *more):
    d = face[0]
    return ["render", str(d / "demo-face.glb"), "--poses", str(d / "poses.json"), *more, "-q"]


@pytest.mark.slow
def test_render_png_and_mp4(face, tmp_path):
    assert (
        main(_args(face, "--expression", "surprise", "--size", "96x64", "--yaw", "25", "-o", str(tmp_path / "a.png")))
        == 0
    )
    assert read_image(tmp_path / "a.png").shape == (64, 96, 3)
    assert (
        main(
            _args(
                face,
                "--expression",
                "angry",
                "--view",
                "weights:brow_inner_L",
                "--size",
                "64",
                "-o",
                str(tmp_path / "w.png"),
            )
        )
        == 0
    )
    assert main(_args(face, "--animate", "0.5", "--fps", "10", "--size", "64", "-o", str(tmp_path / "a.mp4"))) == 0
    data = (tmp_path / "a.mp4").read_bytes()
    assert len(data) > 1000 and data[4:8] == b"ftyp"


def test_render_bad_inputs(face, tmp_path, capsys, data, monkeypatch):
    out = str(tmp_path / "x.png")
    one_line_error(capsys, _args(face, "--expression", "smirk", "-o", out), "unknown expression 'smirk'")
    one_line_error(capsys, _args(face, "--expression", "joy", "--view", "sepia", "-o", out), "unknown view")
    one_line_error(
        capsys, _args(face, "--expression", "joy", "--view", "weights:tail", "-o", out), "unknown bone 'tail'"
    )
    one_line_error(capsys, _args(face, "--expression", "joy", "-o", str(tmp_path / "no" / "x.png")), "does not exist")
    (tmp_path / "dir.png").mkdir()
    one_line_error(capsys, _args(face, "--expression", "joy", "-o", str(tmp_path / "dir.png")), "is a folder")
    one_line_error(capsys, _args(face, "--expression", "joy", "-o", str(tmp_path / "x.mp4")), "unknown extension")
    # more reference poses than the shader holds
    doc = json.loads((face[0] / "poses.json").read_text())
    ref = doc["reference_poses"][0]
    doc["reference_poses"] = [dict(ref, name=f"p{i}") for i in range(5)]
    (tmp_path / "five.json").write_text(json.dumps(doc))
    shutil.copy(face[0] / "w-brows_up.png", tmp_path / "w-brows_up.png")
    one_line_error(
        capsys,
        [
            "render",
            str(face[0] / "demo-face.glb"),
            "--poses",
            str(tmp_path / "five.json"),
            "--expression",
            "joy",
            "-o",
            out,
        ],
        "at most 4",
    )
    # a character with a skin but no UVs
    rs = data("khronos_skinned", "RiggedSimple", "RiggedSimple.glb")
    (tmp_path / "rs.json").write_text(
        json.dumps(
            {
                "head_bone": "Bone",
                "reference_poses": [],
                "expressions": {"bend": {"pose": {"Bone.001": {"rotate": [1, 0, 0, 30]}}}},
            }
        )
    )
    one_line_error(
        capsys, ["render", str(rs), "--poses", str(tmp_path / "rs.json"), "--expression", "bend", "-o", out], "no UVs"
    )
    # a character with no skin
    lee = data("leeperrysmith_head", "LeePerrySmith.glb")
    one_line_error(
        capsys,
        ["render", str(lee), "--poses", str(tmp_path / "rs.json"), "--expression", "bend", "-o", out],
        "no skinned mesh",
    )
    # no usable OpenGL
    import moderngl

    def broken(*a, **k):
        raise moderngl.Error("eglInitialize failed")

    monkeypatch.setattr(moderngl, "create_context", broken)
    one_line_error(capsys, _args(face, "--expression", "joy", "-o", out), "apt-get install libegl1")
    assert not Path(out).exists()


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run is not installed (make test installs it)")
@pytest.mark.slow
def test_view_opens_a_window_under_xvfb(face):
    d = face[0]
    r = subprocess.run(
        [
            "xvfb-run",
            "-a",
            sys.executable,
            "-m",
            "wrinkles",
            "view",
            str(d / "demo-face.glb"),
            "--poses",
            str(d / "poses.json"),
            "--frames",
            "5",
            "--size",
            "160x160",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr and "error" not in r.stderr.lower(), r.stderr


def test_view_without_a_display(face, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    d = face[0]
    one_line_error(capsys, ["view", str(d / "demo-face.glb"), "--poses", str(d / "poses.json")], "no display")


def _released(obj) -> bool:
    return type(obj.mglo).__name__ == "InvalidObject"


def test_uniforms_are_checked_when_the_program_is_built(ctx, face):
    from wrinkles.errors import ShaderError
    from wrinkles.render import renderer as R
    from wrinkles.render import shaders

    _, ch, _, rig, maps = face
    with Renderer(ctx, ch, rig, maps, size=(32, 32), samples=1) as r:
        with pytest.raises(ValueError, match="u_view_projj"):
            r.prog.set(u_view_projj=np.eye(4, dtype="f4").tobytes())  # a misspelt name never renders silently
        defines = {**r.defines, "VIEW": 0, "WRINKLES": 1, "BLEND": 0}
        raw = shaders.program(ctx, R.SHADER, defines)
        with pytest.raises(ShaderError, match="u_specular is declared and used but the renderer never sets it"):
            R.Program(raw, R.UNIFORMS - {"u_specular"})
        with pytest.raises(ShaderError, match="u_gloss, which the shader does not declare"):
            R.Program(raw, R.UNIFORMS | {"u_gloss"})
        raw.release()


def test_release_resize_and_the_with_form_free_what_they_made(ctx, face):
    _, ch, _, rig, maps = face
    with Renderer(ctx, ch, rig, maps, size=(32, 32), samples=4) as r:
        old = [r.fbo, r.color_tex, r.depth_rb, r.resolve]
        r.resize((48, 40))
        assert all(_released(o) for o in old) and not _released(r.fbo)
        assert r.render(ch.skeleton.rest_pose()).shape == (40, 48, 3)
        kept = [r.fbo, r.ubo_joints, r.curve_tex, r.wrinkle_tex, r.prog.prog, r.draws[0].ibo]
    assert all(_released(o) for o in kept)


def test_a_shader_that_does_not_compile_is_an_internal_error(face, tmp_path, capsys, monkeypatch):
    from wrinkles.render import shaders

    real = shaders.assemble
    monkeypatch.setattr(
        shaders, "assemble", lambda *a: real(*a).replace("void main()", "void main() { oops; }\nvoid x()", 1)
    )
    out = tmp_path / "x.png"
    assert main(_args(face, "--expression", "joy", "-o", str(out))) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error" in err and "does not compile" in err and "Traceback" not in err
    assert main(["--debug", *_args(face, "--expression", "joy", "-o", str(out))]) == 1
    assert "Traceback" in capsys.readouterr().err
    assert not out.exists()
