import os
from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def shared_data(*parts: str) -> Path:
    """A path under ../shared/data; under CI a missing file fails the test, elsewhere it skips."""
    path = SHARED_DATA.joinpath(*parts)
    if not path.exists():
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(f"test data {path} is missing (CI needs ../shared/data beside the clone)")
        pytest.skip(f"test data {path} is not here (../shared/data beside the clone)")
    return path


@pytest.fixture
def data():
    return shared_data


@pytest.fixture(scope="session")
def demo_out(tmp_path_factory):
    """`wrinkles demo` built once per test run (a short video), shared by the tests that read it."""
    from wrinkles.cli import main

    out = tmp_path_factory.mktemp("demo") / "demo-out"
    assert main(["demo", "-o", str(out), "-q", "--video", "1"]) == 0
    return out


@pytest.fixture(scope="session")
def synthetic_pair():
    """``synthetic_pair(config, seed)``: a ground-truth pair of ``wrinkles.synthetic``, rendered once per run."""
    from dataclasses import replace

    from wrinkles.synthetic import render_pair

    cache: dict = {}

    def get(config, seed: int):
        key = (config, seed)
        if key not in cache:
            cache[key] = render_pair(replace(config, seed=seed))
        return cache[key]

    return get


@pytest.fixture(scope="session")
def demo_face_glb(tmp_path_factory):
    """The demo face's glb, built once per run (tests copy it where they need it beside other files)."""
    from wrinkles.demo.build import write_face

    return write_face(tmp_path_factory.mktemp("demo-face"))


@pytest.fixture(scope="session")
def demo_face_uv(demo_face_glb, tmp_path_factory):
    """`wrinkles uv-landmarks` of the demo face, run once per run: the path of its JSON."""
    from wrinkles.cli import main

    out = tmp_path_factory.mktemp("demo-face-uv") / "uv.json"
    assert (
        main(["uv-landmarks", str(demo_face_glb), "-q", "-o", str(out), "--preview", str(out.with_suffix(".png"))]) == 0
    )
    return out


@pytest.fixture(scope="session")
def demo_face_exported(tmp_path_factory, demo_face_glb):
    """The demo face exported with two reference poses (procedural forehead and glabella crease maps)
    and the demo's expressions: ``(folder, the plain glb, the exported glb)``; the folder holds the
    poses file ``poses.json`` and the maps."""
    import shutil

    from wrinkles.cli import main
    from wrinkles.demo.build import write_crease_poses

    d = tmp_path_factory.mktemp("exported")
    glb = Path(shutil.copy(demo_face_glb, d / "demo-face.glb"))
    poses = write_crease_poses(d)
    out = d / "face-wrinkles.glb"
    assert main(["export", str(glb), "--poses", str(poses), "-q", "-o", str(out)]) == 0
    return d, glb, out
