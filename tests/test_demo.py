import json

from wrinkles.cli import main
from wrinkles.io import read_image, read_landmarks, read_normal_map


def test_demo_writes_its_files_and_they_load_back(tmp_path):
    out = tmp_path / "demo-out"
    assert main(["demo", "-o", str(out), "-q"]) == 0
    n = read_normal_map(out / "normal-map.png")
    neutral = read_image(out / "neutral.jpg")
    assert n.shape == neutral.shape
    for f in ("expression.jpg", "registered.png", "ratio.png", "mask.png", "preview.png", "true-normal-map.png"):
        assert read_image(out / f).size > 0
    assert len(read_landmarks(out / "landmarks-neutral.json")) == len(read_landmarks(out / "landmarks-expression.json"))
    scores = json.loads((out / "ground-truth.json").read_text())["mean_angular_error_on_crease_pixels_deg"]
    assert scores["robust"] < 10.5 and scores["robust"] < 0.6 * scores["literal"]
    assert json.loads((out / "report.json").read_text())["parameters"]["method"] == "robust"
