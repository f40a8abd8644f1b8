"""Landmark benchmark: detection on a 4000x3000 photo, and fully automatic acquisition of a
1350x1350 pair end to end (decode, detect on both, register, ratio, normals, write the PNG).

The 4000x3000 photo is an FRL London face enlarged and placed off-centre on a plain background,
so the face is small in the frame, as in a user's photo. Models are loaded once before timing (a
long-running process or the second photo of a run); the first call, which loads them, is reported
apart. Targets (issue 5): detection at most 0.2 s; automatic acquisition at most 2.5 s.

It also prints how far the iris centres fall from the FRL templates' hand-placed pupils (points 0
and 1 of the neutral photos' .tem files), for the face mesh alone and for each step of the iris
refinement (issue 5: each within 3 px).

``--perturb``: only the iris centres, on the eight eyes changed as a held-back eye may differ
(issue 38): the head rolled, the light brighter, dimmer, flatter or warmer, blur, noise, and the
upper lids lowered over the iris (the band above each pupil moved down by 6 to 20 px at the
eye's middle, tapering to the corners).

    .venv/bin/python benchmarks/landmarks.py [--repeats 5]
    .venv/bin/python benchmarks/landmarks.py --perturb
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

FRL = Path(__file__).resolve().parents[2] / "shared" / "data" / "frl_london_neutral_smiling"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--perturb", action="store_true", help="only the iris centres, on changed eyes")
    a = ap.parse_args()
    if not (FRL / "024_03.jpg").exists():
        print(f"needs {FRL} (the FRL London pairs beside the clone)")
        sys.exit(1)
    if a.perturb:
        perturbed_irises()
        return
    from wrinkles.cli import main as cli_main
    from wrinkles.io import read_image
    from wrinkles.landmarks import detect_landmarks

    face = read_image(FRL / "024_03.jpg")
    big = np.full((3000, 4000, 3), 205, np.uint8)
    f = cv2.resize(face, (2025, 2025), interpolation=cv2.INTER_CUBIC)
    big[600:2625, 2200:4000] = f[:, :1800]
    t = time.perf_counter()
    detect_landmarks(big)
    first = time.perf_counter() - t
    times = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        detect_landmarks(big)
        times.append(time.perf_counter() - t)
    det = statistics.median(times)
    mesh_only = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        detect_landmarks(big, irises=False)
        mesh_only.append(time.perf_counter() - t)

    out = Path(tempfile.mkdtemp()) / "auto.png"
    args = ["acquire", str(FRL / "024_03.jpg"), str(FRL / "024_08.jpg"), "-o", str(out), "-q"]
    e2e = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        assert cli_main(args) == 0
        e2e.append(time.perf_counter() - t)
    auto = statistics.median(e2e)
    iris_report(detect_landmarks, read_image)
    print(
        f"detection, 4000x3000 photo, small off-centre face: {det:.3f} s median (target <= 0.2 s); "
        f"first call, loading the models: {first:.2f} s"
    )
    print(
        f"  of which the face detector and mesh: {statistics.median(mesh_only):.3f} s; the irises: "
        f"{det - statistics.median(mesh_only):.3f} s"
    )
    print(f"fully automatic acquisition, 1350x1350 FRL pair, end to end: {auto:.3f} s median (target <= 2.5 s)")
    print("  targets met" if det <= 0.2 and auto <= 2.5 else "  TARGETS NOT MET")


def iris_report(detect_landmarks, read_image) -> None:
    from wrinkles.io import read_landmarks
    from wrinkles.landmarks import iris as I
    from wrinkles.landmarks._mediapipe import quiet

    rows = {
        "face mesh alone (points 468, 473)": [],
        "iris network, one crop": [],
        "iris network, 15 jittered crops": [],
        "... then along the eye axis to the limbus": [],
        "... and halfway across to the limbus's circle (default)": [],
    }
    for i in ("021", "024", "107", "136"):
        img = read_image(FRL / f"{i}_03.jpg")
        tem = read_landmarks(FRL / f"{i}_03.tem")
        mesh = detect_landmarks(img, irises=False).points
        final = detect_landmarks(img).points
        along = I.refine_irises(img, mesh, across=0.0)  # the limbus along the axis only
        for (ia, ib, first, mirror), pupil in zip(I.EYES, tem[:2], strict=False):
            one = I.eye_crop_matrix(mesh[ia], mesh[ib], mirror=mirror)
            crops, mats = I.jittered_crops(img, mesh[ia], mesh[ib], mirror=mirror)
            with quiet():
                found = I.iris_network()([I.cut_crops(img, [one]) + crops])[0]
            jittered = np.mean([I.apply_affine(m, p) for m, p in zip(mats, found[1:], strict=False)], axis=0)
            for name, at in zip(
                rows,
                (mesh[first], I.apply_affine(one, found[0])[0], jittered[0], along[first], final[first]),
                strict=False,
            ):
                rows[name].append(float(np.linalg.norm(at - pupil)))
    print("iris centre to template pupil, 8 FRL eyes (px): mean / worst")
    for name, e in rows.items():
        print(f"  {name:55s} {np.mean(e):.2f} / {max(e):.2f}   [{' '.join(f'{x:.1f}' for x in e)}]")
    # the same faces smaller or larger, off-centre on a plain canvas; errors in the original's pixels
    for scale in (0.5, 1.5):
        e = []
        for i in ("021", "024", "107", "136"):
            img = read_image(FRL / f"{i}_03.jpg")
            n = round(img.shape[0] * scale)
            face = cv2.resize(img, (n, n), interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_CUBIC)
            canvas = np.full((int(1.3 * n), int(1.8 * n), 3), 190, np.uint8)
            x0, y0 = canvas.shape[1] - n - 5, int(0.2 * n)
            canvas[y0 : y0 + n, x0 : x0 + n] = face
            pupils = (read_landmarks(FRL / f"{i}_03.tem")[:2] + 0.5) * (n / img.shape[0]) - 0.5 + (x0, y0)
            p = detect_landmarks(canvas).points
            e += list(np.linalg.norm(p[[I.EYES[0][2], I.EYES[1][2]]] - pupils, axis=1) / scale)
        label = f"the same, the face at {scale}x and off-centre (default)"
        print(f"  {label:55s} {np.mean(e):.2f} / {max(e):.2f}")


def _rolled(img: np.ndarray, pupils: np.ndarray, deg: float):
    h, w = img.shape[:2]
    m = cv2.getRotationMatrix2D((w / 2, h / 2), deg, 1.0)
    out = cv2.warpAffine(img, m, (w, h), flags=cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)
    return out, pupils @ m[:, :2].T + m[:, 2]


def _lids_lowered(img: np.ndarray, pupils: np.ndarray, mesh: np.ndarray, k: int) -> np.ndarray:
    """Each upper lid lowered over the iris: the band from 0.6 to 0.25 eye spans above the pupil
    moved down by ``k`` px at the eye's middle, tapering to 0 at the corners."""
    from wrinkles.landmarks import iris as I

    out = img.copy()
    for (ia, ib, _, _), p in zip(I.EYES, pupils, strict=False):
        a, b = mesh[ia], mesh[ib]
        span = abs(b[0] - a[0])
        top, lid = int(p[1] - 0.6 * span), int(p[1] - 0.25 * span)
        for x in range(int(min(a[0], b[0])) - 5, int(max(a[0], b[0])) + 5):
            t = (x - (a[0] + b[0]) / 2) / (span / 2)
            dk = round(k * max(0.0, 1 - t * t))
            if dk > 0:
                out[top + dk : lid + dk, x] = img[top:lid, x]
    return out


def perturbed_irises() -> None:
    from wrinkles.io import read_image, read_landmarks
    from wrinkles.landmarks import detect_landmarks
    from wrinkles.landmarks import iris as I

    def tone(f):
        return lambda im, pu, me: (np.clip(f(im.astype(np.float64)), 0, 255).astype(np.uint8), pu)

    rng = np.random.default_rng(0)
    cases = {
        "as they are": lambda im, pu, me: (im, pu),
        "head rolled +12 degrees": lambda im, pu, me: _rolled(im, pu, 12.0),
        "head rolled -12 degrees": lambda im, pu, me: _rolled(im, pu, -12.0),
        "gamma 0.6 (brighter)": tone(lambda v: 255 * (v / 255) ** 0.6),
        "gamma 1.6 (darker)": tone(lambda v: 255 * (v / 255) ** 1.6),
        "half the exposure": tone(lambda v: 0.5 * v),
        "contrast 0.6": tone(lambda v: 128 + 0.6 * (v - 128)),
        "warm light": tone(lambda v: v * np.array([1.15, 1.0, 0.8])),
        "blur 2 px": lambda im, pu, me: (cv2.GaussianBlur(im, (0, 0), 2.0), pu),
        "noise 6 levels": tone(lambda v: v + rng.normal(0, 6, v.shape)),
        "upper lids lowered 6 px": lambda im, pu, me: (_lids_lowered(im, pu, me, 6), pu),
        "upper lids lowered 12 px": lambda im, pu, me: (_lids_lowered(im, pu, me, 12), pu),
        "upper lids lowered 20 px": lambda im, pu, me: (_lids_lowered(im, pu, me, 20), pu),
    }
    print("iris centre to template pupil, 8 FRL eyes changed (px): mean / worst")
    print(f"  {'':28s} {'along the axis only':19s} {'and halfway across (default)'}")
    for name, change in cases.items():
        along: list[float] = []
        default: list[float] = []
        for i in ("021", "024", "107", "136"):
            img = read_image(FRL / f"{i}_03.jpg")
            pupils = read_landmarks(FRL / f"{i}_03.tem")[:2].astype(np.float64)
            mesh = detect_landmarks(img, irises=False).points
            changed, moved = change(img, pupils, mesh)
            p = detect_landmarks(changed).points
            default += list(np.linalg.norm(p[[I.EYES[0][2], I.EYES[1][2]]] - moved, axis=1))
            q = I.refine_irises(changed, detect_landmarks(changed, irises=False).points, across=0.0)
            along += list(np.linalg.norm(q[[I.EYES[0][2], I.EYES[1][2]]] - moved, axis=1))
        print(
            f"  {name:28s} {np.mean(along):.2f} / {max(along):.2f}         {np.mean(default):.2f} / {max(default):.2f}"
            f"   [{' '.join(f'{x:.1f}' for x in default)}]"
        )


if __name__ == "__main__":
    main()
