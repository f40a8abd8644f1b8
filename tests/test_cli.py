"""The command line: outputs, and every bad input gives one line, exit 2, no traceback, no file."""

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from wrinkles import acquire
from wrinkles.cli import main
from wrinkles.io import read_image, read_normal_map, write_landmarks, write_png
from wrinkles.synthetic import CLEAN, render_pair
from wrinkles.synthetic.evaluate import angular_error_deg, crease_error


@pytest.fixture(scope="module")
def pair():
    return render_pair(replace(CLEAN, height=192, width=256, seed=11))


@pytest.fixture
def files(tmp_path, pair):
    write_png(tmp_path / "n.png", pair.neutral)
    (tmp_path / "e.jpg").write_bytes(_jpeg(pair.expression))
    write_landmarks(tmp_path / "n.json", pair.landmarks_neutral)
    write_landmarks(tmp_path / "e.pts", pair.landmarks_expression)
    return tmp_path


def _jpeg(img):
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(img).save(buf, "JPEG", quality=95)
    return buf.getvalue()


def base_args(d, out="out.png"):
    return [
        "acquire",
        str(d / "n.png"),
        str(d / "e.jpg"),
        "--landmarks-neutral",
        str(d / "n.json"),
        "--landmarks-expression",
        str(d / "e.pts"),
        "-o",
        str(d / out),
        "-q",
    ]


def test_acquire_writes_a_normal_map_and_intermediates(files, pair):
    assert main([*base_args(files), "--intermediates", str(files / "inter")]) == 0
    n = read_normal_map(files / "out.png")
    assert n.shape == pair.neutral.shape
    assert crease_error(pair, n, border=12) < 12
    for f in ("registered.png", "ratio.png", "mask.png", "preview.png"):
        assert read_image(files / "inter" / f).shape[0] > 0
    rep = json.loads((files / "inter" / "report.json").read_text())
    assert rep["landmarks"]["count"] == len(pair.landmarks_neutral) and "seconds" in rep


def test_directx_and_16_bit(files):
    assert main(base_args(files, "gl.png")) == 0
    assert main([*base_args(files, "dx.png"), "--convention", "directx", "--bit-depth", "16"]) == 0
    gl, dx = read_normal_map(files / "gl.png"), read_normal_map(files / "dx.png", "directx")
    assert np.abs(gl - dx).max() < 0.01
    raw = read_image(files / "dx.png")
    assert raw.dtype == np.uint16


@pytest.mark.parametrize("ext", [".csv", ".tem", ".json", ".pts"])
def test_all_landmark_formats_on_the_command_line(files, pair, ext):
    """Each landmark format read on the command line gives the map the library makes of the same
    points (the files keep enough digits that the warp does not move)."""
    write_landmarks(files / f"n2{ext}", pair.landmarks_neutral)
    write_landmarks(files / f"e2{ext}", pair.landmarks_expression)
    args = base_args(files, f"out{ext}.png")
    args[4], args[6] = str(files / f"n2{ext}"), str(files / f"e2{ext}")
    assert main(args) == 0
    expression = read_image(files / "e.jpg")
    direct = acquire(pair.neutral, expression, pair.landmarks_neutral, pair.landmarks_expression).normals
    assert angular_error_deg(read_normal_map(files / f"out{ext}.png"), direct).mean() < 0.3


def test_help_lists_the_options(capsys):
    assert main(["acquire", "--help"]) == 0
    out = capsys.readouterr().out
    for flag in (
        "--landmarks-neutral",
        "--mask",
        "--blur",
        "--nz",
        "--base-normals",
        "--sign",
        "--linear",
        "--no-normalize",
        "--convention",
        "--bit-depth",
        "--smoothing",
        "--intermediates",
    ):
        assert flag in out
    from wrinkles.acquisition.params import DEFAULTS, LITERAL_BLUR

    help_text = " ".join(out.split())  # the defaults --help states, read from the parameters object
    assert f"{DEFAULTS.along_blur:g} px along them (robust, default {DEFAULTS.tilt_blur:g})" in help_text
    assert f"(literal, default {LITERAL_BLUR:g})" in help_text
    assert f"(default {DEFAULTS.direction_blur:g})" in help_text and f"(default {DEFAULTS.flatten:g})" in help_text


def test_python_dash_m_and_no_traceback_for_bad_input(files):
    args = base_args(files)
    args[1] = str(files / "missing.png")
    r = subprocess.run([sys.executable, "-m", "wrinkles", *args], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr and "missing.png" in r.stderr
    assert not (files / "out.png").exists()


def _expect_error(capsys, args, words, d, out="out.png"):
    assert main(args) == 2
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert words.lower() in lines[0].lower(), lines[0]
    assert not (d / out).exists()
    assert not [p for p in d.iterdir() if p.name.startswith(".") and p.name.endswith(".tmp")]


def _truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])


def _pts(path, pts):
    write_landmarks(path, np.asarray(pts, float))


BAD = {
    "missing file": (lambda d: (d / "n.png").unlink(), "no such file"),
    "not an image": (lambda d: (d / "n.png").write_text("GIF? no"), "not an image"),
    "empty image": (lambda d: (d / "e.jpg").write_bytes(b""), "is empty"),
    "truncated image": (lambda d: _truncate(d / "e.jpg"), "truncated"),
    "different lengths": (
        lambda d: _pts(d / "e.pts", json.loads((d / "n.json").read_text())["points"][:-1]),
        "must correspond",
    ),
    "fewer than 3": (
        lambda d: (_pts(d / "n.json", [[1, 1], [50, 9]]), _pts(d / "e.pts", [[1, 1], [50, 9]])),
        "at least 3",
    ),
    "collinear": (
        lambda d: (
            _pts(d / "n.json", [[1, 1], [5, 5], [9, 9], [20, 20]]),
            _pts(d / "e.pts", [[1, 2], [5, 6], [9, 9], [20, 25]]),
        ),
        "collinear",
    ),
    "nan": (lambda d: (d / "n.json").write_text('{"points": [[1, 1], [50, 9], [NaN, 60]]}'), "nan"),
    "infinite": (lambda d: (d / "n.json").write_text('{"points": [[1, 1], [50, 9], [Infinity, 60]]}'), "infinite"),
    "unreadable json": (lambda d: (d / "n.json").write_text('{"points": [[1, 1], '), "unreadable json"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_inputs(files, capsys, case):
    spoil, words = BAD[case]
    spoil(files)
    _expect_error(capsys, base_args(files), words, files)


def test_mask_of_the_wrong_size(files, capsys):
    write_png(files / "m.png", np.full((10, 10), 255, np.uint8))
    _expect_error(capsys, [*base_args(files), "--mask", str(files / "m.png")], "same size", files)


def test_base_normals_from_a_normal_map(files, pair):
    """--base-normals takes the skin's large-scale normals as an OpenGL normal map, its report says so,
    and a flat base gives the map made without one."""
    from wrinkles.io import write_normal_map

    write_normal_map(files / "base.png", pair.base_normals, bit_depth=16)
    write_normal_map(
        files / "flat.png", np.dstack([np.zeros((*pair.neutral.shape[:2], 2)), np.ones(pair.neutral.shape[:2])])
    )
    assert (
        main(
            [*base_args(files, "b.png"), "--base-normals", str(files / "base.png"), "--intermediates", str(files / "i")]
        )
        == 0
    )
    assert json.loads((files / "i" / "report.json").read_text())["parameters"]["base_normals"] is True
    assert main([*base_args(files, "f.png"), "--base-normals", str(files / "flat.png")]) == 0
    assert main(base_args(files, "plain.png")) == 0
    plain, flat = read_normal_map(files / "plain.png"), read_normal_map(files / "f.png")
    assert np.abs(plain - flat).max() < 0.01
    assert np.abs(read_normal_map(files / "b.png") - plain).max() > 0.02  # the base is read


@pytest.mark.parametrize(
    "case",
    ["wrong size", "grey", "missing", "with nz", "facing away"],
)
def test_bad_base_normals(files, capsys, case):
    from wrinkles.io import write_normal_map

    h, w = read_image(files / "n.png").shape[:2]
    f = files / "base.png"
    extra = []
    words = {"wrong size": "same size", "grey": "not an rgb image", "missing": "no such file",
             "with nz": "not both", "facing away": "facing away"}[case]  # fmt: skip
    if case == "wrong size":
        write_normal_map(f, np.dstack([np.zeros((10, 12, 2)), np.ones((10, 12))]))
    elif case == "grey":
        write_png(f, np.full((h, w), 128, np.uint8))
    elif case == "with nz":
        write_normal_map(f, np.dstack([np.zeros((h, w, 2)), np.ones((h, w))]))
        extra = ["--nz", "0.9"]
    elif case == "facing away":
        n = np.zeros((h, w, 3))
        n[..., 0], n[..., 2] = 0.8, -0.6
        write_normal_map(f, n)
    _expect_error(capsys, [*base_args(files), "--base-normals", str(f), *extra], words, files)


def test_output_equal_to_an_input_leaves_it_untouched(files, capsys):
    before = (files / "n.png").read_bytes()
    args = base_args(files)
    args[args.index("-o") + 1] = str(files / "n.png")
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "is also an input" in err and err.count("\n") == 1
    assert (files / "n.png").read_bytes() == before


def test_output_folder_that_does_not_exist(files, capsys):
    _expect_error(capsys, base_args(files, "nowhere/out.png"), "does not exist", files, "nowhere/out.png")


def test_unknown_output_extension(files, capsys):
    _expect_error(capsys, base_args(files, "out.bmpx"), "unknown extension", files, "out.bmpx")


def test_landmarks_for_another_image_size(files, capsys, pair):
    write_landmarks(files / "n.json", pair.landmarks_neutral, image_size=(1000, 800))
    _expect_error(capsys, base_args(files), "made for a 1000x800 image", files)


def test_usage_errors_are_one_line(files, capsys):
    assert main(["acquire", str(files / "n.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "required" in err


def test_refine_on_the_command_line_is_recorded_and_keeps_the_map_good(files, pair):
    assert main([*base_args(files, "refined.png"), "--refine", "--intermediates", str(files / "ref")]) == 0
    rep = json.loads((files / "ref" / "report.json").read_text())
    assert rep["parameters"]["refine"] is True
    assert crease_error(pair, read_normal_map(files / "refined.png"), border=12) < 12


def test_flash_offset_is_recorded_and_read(files):
    """--flash-offset RIGHT,UP reads the creases on the slope the flash acts as; the report records it."""
    assert main([*base_args(files, "f.png"), "--flash-offset", "0,4", "--intermediates", str(files / "i")]) == 0
    assert json.loads((files / "i" / "report.json").read_text())["parameters"]["flash_offset"] == [0.0, 4.0]
    assert main(base_args(files, "plain.png")) == 0
    assert np.abs(read_normal_map(files / "f.png") - read_normal_map(files / "plain.png")).max() > 0.02


@pytest.mark.parametrize(
    "value, extra, words",
    [
        ("4", [], "RIGHT,UP"),
        ("up,4", [], "RIGHT,UP"),
        ("nan,1", [], "finite"),
        ("0,25", [], "off the lens axis"),
        ("0,4", ["--method", "literal"], "robust method"),
    ],
)
def test_bad_flash_offset(files, capsys, value, extra, words):
    _expect_error(capsys, [*base_args(files), "--flash-offset", value, *extra], words, files)
