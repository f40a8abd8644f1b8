"""`wrinkles web`: the self-contained viewer page (three.js and the wrinkles-three module, inlined),
driven in a real headless Chromium (Debian's, by Playwright) on its software WebGL2 (SwiftShader),
and compared with the desktop renderer."""

import numpy as np
import pytest

from helpers import chromium, one_line_error, open_page
from wrinkles.cli import main
from wrinkles.io import read_image

pytestmark = [pytest.mark.gl, pytest.mark.slow]
SIZE = 384


@pytest.fixture(scope="module")
def browser():
    with chromium() as b:
        yield b


@pytest.fixture(scope="module")
def page_file(tmp_path_factory, demo_face_exported):
    out = tmp_path_factory.mktemp("web") / "face.html"
    assert main(["web", str(demo_face_exported[2]), "-q", "-o", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def surprise(browser, page_file):
    """One page load: the surprise with wrinkles, then without, then the influence view."""
    states = ({"wrinkles": False}, {"wrinkles": True, "view": "influence"})
    return open_page(browser, url(page_file, expression="surprise", strength=1), states)


def desktop(tmp_path, glb, *args):
    out = tmp_path / f"desk-{len(list(tmp_path.iterdir()))}.png"
    assert main(["render", str(glb), "--size", str(SIZE), "-q", *args, "-o", str(out)]) == 0
    return read_image(out).astype(int)


def url(path, **q):
    return path.as_uri() + "?" + "&".join(f"{k}={v}" for k, v in {"size": SIZE, **q}.items())


def test_the_page_loads_with_no_console_error_and_no_failed_request(surprise):
    (img, *_), logs, api, message = surprise
    assert logs == [] and api["error"] is None and message == ""
    assert api["frames"] >= 6
    assert (np.abs(img - img[0, 0]).max(axis=2) > 10).mean() > 0.1  # a face, not a blank canvas


def test_surprise_wrinkles_on_the_forehead_only_and_as_the_desktop_draws_them(surprise, demo_face_exported, tmp_path):
    glb = demo_face_exported[2]
    (on, off, _), _, _, _ = surprise
    d_on = desktop(tmp_path, glb, "--expression", "surprise")
    d_off = desktop(tmp_path, glb, "--expression", "surprise", "--no-wrinkles")
    background = np.abs(d_off - d_off[0, 0]).max(axis=2) <= 2  # the desktop's silhouette of the face
    web_diff = np.abs(on - off).max(axis=2) > 8
    desk_diff = np.abs(d_on - d_off).max(axis=2) > 8
    assert web_diff.sum() > 200
    assert not (web_diff & background).any()  # nowhere outside the face
    rows = np.flatnonzero(~background.all(axis=1))
    top, bottom = rows.min(), rows.max()
    ys = np.nonzero(web_diff)[0]
    assert np.median(ys) < top + 0.45 * (bottom - top)  # on the forehead, above the eyes
    overlap = (web_diff & desk_diff).sum() / max((web_diff | desk_diff).sum(), 1)
    assert overlap > 0.4, overlap  # measured 0.49: three.js's lights are not the desktop's
    # the desktop renderer's camera: the same silhouette (three.js shades it under its own lights)
    web_face, desk_face = np.abs(off - off[0, 0]).max(axis=2) > 2, ~background
    assert (web_face & desk_face).sum() / (web_face | desk_face).sum() > 0.97


def test_the_influence_view_shows_pose_1_red_where_the_desktop_does(surprise, demo_face_exported, tmp_path):
    img = surprise[0][2]
    ref = desktop(tmp_path, demo_face_exported[2], "--expression", "surprise", "--view", "influence")
    red = lambda a: (a[..., 0] > 150) & (a[..., 1] < 100)  # noqa: E731
    assert red(ref).sum() > 300
    assert (red(img) & red(ref)).sum() / (red(img) | red(ref)).sum() > 0.8


def test_an_unknown_expression_shows_a_message(browser, page_file):
    _, logs, api, message = open_page(browser, url(page_file, expression="nosuch"))
    assert "unknown expression 'nosuch'" in message and "surprise" in message and logs == []
    assert api["messages"] and api["error"] is None


def test_web_bad_inputs(tmp_path, capsys, demo_face_exported):
    d, plain, exported = demo_face_exported
    one_line_error(capsys, ["web", str(plain), "-q", "-o", str(tmp_path / "x.html")], "carries no wrinkles poses")
    one_line_error(capsys, ["web", str(exported), "-q", "-o", str(exported)], "")
    one_line_error(capsys, ["web", str(exported), "-q", "-o", str(tmp_path / "x.txt")], ".html")
    assert not (tmp_path / "x.html").exists()
    # with --poses, the page carries the glb export writes
    assert main(["web", str(plain), "--poses", str(d / "poses.json"), "-q", "-o", str(tmp_path / "p.html")]) == 0
    assert (tmp_path / "p.html").stat().st_size > 100_000


def test_the_sliders_and_the_checkbox_drive_it_as_the_url_does(browser, page_file, surprise):
    """Dragging the surprise slider to 1 draws what ?expression=surprise draws; unticking wrinkles,
    what ?wrinkles=0 draws."""
    from helpers import canvas_image

    page = browser.new_page(viewport={"width": 1100, "height": 800})
    page.goto(url(page_file))
    page.wait_for_function("window.wrinkles && wrinkles.frames >= 2", timeout=90_000)
    shots = []
    for act in (lambda: page.locator("#expression-surprise").fill("1"), lambda: page.locator("#wrinkles").uncheck()):
        act()
        n = page.evaluate("wrinkles.frames")
        page.wait_for_function(f"wrinkles.frames >= {n + 2}", timeout=90_000)
        shots.append(canvas_image(page))
    page.close()
    (on, off, _), _, _, _ = surprise
    assert np.array_equal(shots[0], on) and np.array_equal(shots[1], off)


def test_placeholder_textures_are_named_once_and_the_page_is_written(data, tmp_path, capsys):
    """Rocketbox's glb carries 1x1 placeholder textures: `wrinkles web` names each once and writes the page."""
    from helpers import ROCKETBOX, poses_file

    poses = poses_file(tmp_path)
    out = tmp_path / "rb.html"
    assert main(["web", str(data(*ROCKETBOX)), "--poses", str(poses), "-q", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    notes = [line for line in err.splitlines() if "placeholder" in line]
    assert notes and len(notes) == len(set(notes)), err
    assert out.stat().st_size > 1_000_000 and "__MODULE:" not in out.read_text()[:2000]
