"""Automatic landmarks and wrinkle-zone masks, on the FRL London neutral / smiling pairs."""

import json

import cv2
import numpy as np
import pytest

from wrinkles import WrinklesError, acquire
from wrinkles.cli import main
from wrinkles.io import read_image, read_landmark_file, read_landmarks
from wrinkles.landmarks import REGIONS, detect_landmarks, parse_regions, region_masks
from wrinkles.landmarks import scheme as S

pytestmark = pytest.mark.landmarks

IDS = ("021", "024", "107", "136")
FRL = "frl_london_neutral_smiling"
IRIS_MAX_PX = 3.0  # issue 5: each iris centre within 3 px of the template's hand-placed pupil
SMILE = ["crows_feet_left", "crows_feet_right", "nasolabial_left", "nasolabial_right"]
CALM = ["forehead", "glabella"]


@pytest.fixture(scope="module")
def frl():
    from conftest import shared_data

    folder = shared_data(FRL)
    return {
        i: (
            read_image(folder / f"{i}_03.jpg"),
            read_image(folder / f"{i}_08.jpg"),
            read_landmarks(folder / f"{i}_03.tem"),
        )
        for i in IDS
    }


@pytest.fixture(scope="module")
def detected(frl):
    return {i: (detect_landmarks(n), detect_landmarks(e)) for i, (n, e, _) in frl.items()}


def test_iris_centres_near_the_template_pupils(frl, detected):
    errs = []
    for i, (_, _, tem) in frl.items():
        p = detected[i][0].points
        assert p.shape == (478, 2)
        errs += [np.linalg.norm(p[S.IRIS_RIGHT] - tem[0]), np.linalg.norm(p[S.IRIS_LEFT] - tem[1])]
    assert max(errs) <= IRIS_MAX_PX, np.round(errs, 2)


def test_iris_centres_follow_a_small_off_centre_face(frl):
    errs = []
    for n, _, tem in frl.values():
        small = cv2.resize(n, (675, 675), interpolation=cv2.INTER_AREA)
        canvas = np.full((880, 1220, 3), 190, np.uint8)
        canvas[130:805, 540:1215] = small
        pupils = (tem[:2] + 0.5) * 0.5 - 0.5 + (540, 130)
        p = detect_landmarks(canvas).points
        errs += list(np.linalg.norm(p[[S.IRIS_RIGHT, S.IRIS_LEFT]] - pupils, axis=1) / 0.5)
    assert max(errs) <= IRIS_MAX_PX, np.round(errs, 2)  # in the full-size photo's pixels


def test_refined_irises_keep_the_mesh_elsewhere_and_a_round_iris(frl, detected):
    for i, (n, _, _) in frl.items():
        p = detected[i][0].points
        mesh = detect_landmarks(n, irises=False).points
        np.testing.assert_array_equal(p[:468], mesh[:468])  # only the ten iris points change
        for first, (a, b) in (
            (S.IRIS_RIGHT, (S.EYE_OUTER_RIGHT, S.EYE_INNER_RIGHT)),
            (S.IRIS_LEFT, (S.EYE_INNER_LEFT, S.EYE_OUTER_LEFT)),
        ):
            centre, ring = p[first], p[first + 1 : first + 5]
            r = np.linalg.norm(ring - centre, axis=1)
            assert r.max() < 1.15 * r.min()  # four limbus points about the centre
            # in the same order as the mesh's own (the model's iris is the one the mesh learnt from)
            assert np.all(np.linalg.norm(ring - mesh[first + 1 : first + 5], axis=1) < 0.5 * r.mean())
            # the centre lies between the eye's corners, the iris a fair part of their span across
            span = np.linalg.norm(p[b] - p[a])
            along = (centre - p[a]) @ (p[b] - p[a]) / span**2
            assert 0.2 < along < 0.8 and 0.2 * span < 2 * r.mean() < 0.8 * span
            assert np.linalg.norm(centre - mesh[first]) < 0.5 * r.mean()


def test_fully_automatic_acquisition_puts_the_smile_on_the_face(frl, detected):
    for i, (n, e, _) in frl.items():
        res = acquire(n, e)
        assert res.normals.shape == n.shape
        assert res.report["parameters"]["landmarks"].startswith("detected")
        zones = region_masks(detected[i][0].points, n.shape)
        tilt = np.degrees(np.arccos(np.clip(res.normals[..., 2], -1, 1)))
        smile = np.mean([tilt[zones[z] > 0.5].mean() for z in SMILE])
        calm = np.mean([tilt[zones[z] > 0.5].mean() for z in CALM])
        outside = tilt[np.maximum.reduce(list(zones.values())) == 0]
        assert smile > 2.0 and smile > 5 * calm, (i, smile, calm)
        assert outside.max() < 1e-3  # flat away from the wrinkle zones


def test_masks_cover_their_zones_and_exclude_the_eyes(frl, detected):
    for i, (n, _, _) in frl.items():
        p = detected[i][0].points
        zones = region_masks(p, n.shape)
        union = np.maximum.reduce(list(zones.values()))
        for ids in (S.RIGHT_EYE, S.LEFT_EYE, S.LIPS_OUTER, S.RIGHT_BROW, S.LEFT_BROW):
            q = np.round(p[ids]).astype(int)
            assert union[q[:, 1], q[:, 0]].max() < 0.1  # eyes, lips and brows are cut out
        d = np.linalg.norm(p[S.IRIS_LEFT] - p[S.IRIS_RIGHT])
        yy, xx = np.mgrid[0 : n.shape[0], 0 : n.shape[1]]

        def centre(m, xx=xx, yy=yy):
            w = m * (m > 0.5)
            return np.array([(w * xx).sum(), (w * yy).sum()]) / w.sum()

        # crow's feet lie outside the eyes' outer corners (the subject's right is the image's left)
        assert centre(zones["crows_feet_right"])[0] < p[S.EYE_OUTER_RIGHT][0]
        assert centre(zones["crows_feet_left"])[0] > p[S.EYE_OUTER_LEFT][0]
        # the forehead above the brows, the chin below the lips, under-eyes below the eyes
        assert centre(zones["forehead"])[1] < p[S.RIGHT_BROW + S.LEFT_BROW][:, 1].min()
        assert centre(zones["chin"])[1] > p[S.LOWER_LIP][1]
        assert centre(zones["under_eye_right"])[1] > p[S.RIGHT_EYE][:, 1].max() - 0.02 * d
        # each zone is a fraction of the face, scaled with it
        for z in REGIONS:
            area = (zones[z] > 0.5).sum() / d**2
            assert 0.02 < area < 2.0, (z, area)


def test_masks_scale_with_the_face(frl, detected):
    n = frl["024"][0]
    p = detected["024"][0].points
    big = region_masks(p, n.shape)["crows_feet_left"]
    small = region_masks(p * 0.5 + 0.25, (n.shape[0] // 2, n.shape[1] // 2))["crows_feet_left"]
    assert (small > 0.5).sum() / (big > 0.5).sum() == pytest.approx(0.25, rel=0.1)


def test_no_face(tmp_path, capsys):
    from wrinkles.io import write_png
    from wrinkles.synthetic import render_pair

    write_png(tmp_path / "skin.png", render_pair().neutral)
    assert main(["landmarks", str(tmp_path / "skin.png"), "-o", str(tmp_path / "l.json"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "no face found" in err and "skin.png" in err and err.count("\n") == 1
    assert not (tmp_path / "l.json").exists()


def test_too_small_and_unknown_region(tmp_path, capsys):
    from wrinkles.io import write_png

    write_png(tmp_path / "tiny.png", np.zeros((20, 30, 3), np.uint8))
    assert main(["landmarks", str(tmp_path / "tiny.png"), "-o", str(tmp_path / "l.json")]) == 2
    assert "too small for a face" in capsys.readouterr().err
    with pytest.raises(WrinklesError, match="unknown region 'ears'"):
        parse_regions("forehead,ears")
    assert main(["mask", str(tmp_path / "tiny.png"), "--regions", "ears", "-o", str(tmp_path / "m.png")]) == 2
    assert "unknown region 'ears'" in capsys.readouterr().err


def test_several_faces_use_the_largest_with_a_warning(frl, tmp_path, capsys):
    from wrinkles.io import write_png

    a = frl["021"][0]
    b = cv2.resize(frl["136"][0], (675, 675), interpolation=cv2.INTER_AREA)
    canvas = np.full((1350, 2100, 3), 200, np.uint8)
    canvas[:, :1350] = a
    canvas[300:975, 1400:2075] = b
    write_png(tmp_path / "two.png", canvas)
    assert main(["landmarks", str(tmp_path / "two.png"), "-o", str(tmp_path / "l.json"), "-q"]) == 0
    err = capsys.readouterr().err
    assert "2 faces found" in err and "largest" in err
    pts = read_landmark_file(tmp_path / "l.json").points
    assert pts[:, 0].max() < 1350  # on the big face, the left one


def test_landmarks_and_mask_commands(frl, tmp_path):
    from conftest import shared_data

    img = shared_data(FRL, "024_08.jpg")
    assert (
        main(["landmarks", str(img), "-o", str(tmp_path / "l.json"), "--preview", str(tmp_path / "p.png"), "-q"]) == 0
    )
    doc = json.loads((tmp_path / "l.json").read_text())
    assert doc["scheme"] == "mediapipe-478" and doc["image_size"] == [1350, 1350] and len(doc["points"]) == 478
    assert read_image(tmp_path / "p.png").shape[0] > 0
    assert (
        main(
            [
                "mask",
                str(img),
                "--landmarks",
                str(tmp_path / "l.json"),
                "--regions",
                "forehead,chin",
                "-o",
                str(tmp_path / "m.png"),
                "--preview",
                str(tmp_path / "mp.png"),
                "-q",
            ]
        )
        == 0
    )
    m = read_image(tmp_path / "m.png")
    assert m.shape == (1350, 1350) and 0.005 < (m > 128).mean() < 0.2


def test_acquire_with_one_landmark_file_is_an_error(frl, tmp_path, capsys):
    from conftest import shared_data

    n, e = shared_data(FRL, "024_03.jpg"), shared_data(FRL, "024_08.jpg")
    assert (
        main(
            [
                "acquire",
                str(n),
                str(e),
                "--landmarks-neutral",
                str(shared_data(FRL, "024_03.tem")),
                "-o",
                str(tmp_path / "o.png"),
            ]
        )
        == 2
    )
    assert "or neither" in capsys.readouterr().err
    assert (
        main(
            [
                "acquire",
                str(n),
                str(e),
                "--regions",
                "crows_feet_left,crows_feet_right",
                "-o",
                str(tmp_path / "o.png"),
                "-q",
            ]
        )
        == 0
    )
    assert read_image(tmp_path / "o.png").shape == (1350, 1350, 3)


def test_real_templates_with_coincident_points_pair_and_an_identity_pair_is_flat(data, tmp_path, capsys):
    folder = data(FRL)
    for i in IDS:
        tem = read_landmarks(folder / f"{i}_03.tem")
        key = {tuple(p) for p in tem.round(6).tolist()}
        assert len(key) < len(tem)  # the FRL templates hold coincident points
    photo, tem = folder / "136_03.jpg", folder / "136_03.tem"
    res = acquire(photo, photo, tem, tem)
    dropped = res.report["landmarks"]["dropped_coincident"]
    assert dropped and res.report["landmarks"]["count"] == len(read_landmarks(tem)) - len(dropped)
    assert any("pairs dropped" in w for w in res.report["warnings"])
    assert np.abs(res.normals - np.array([0, 0, 1], np.float32)).max() < 1e-6  # the identity pair: flat
    out = tmp_path / "flat.png"
    argv = ["acquire", str(photo), str(photo), "--landmarks-neutral", str(tem), "--landmarks-expression", str(tem)]
    assert main([*argv, "-q", "-o", str(out)]) == 0
    assert f"{len(dropped)} landmark pairs dropped" in capsys.readouterr().err
