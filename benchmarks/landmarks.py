"""Landmark benchmark: detection on a 4000x3000 photo, and fully automatic acquisition of a
1350x1350 pair end to end (decode, detect on both, register, ratio, normals, write the PNG).

The 4000x3000 photo is an FRL London face enlarged and placed off-centre on a plain background,
so the face is small in the frame, as in a user's photo. Models are loaded once before timing (a
long-running process or the second photo of a run); the first call, which loads them, is reported
apart. Targets (issue 5): detection at most 0.2 s; automatic acquisition at most 2.5 s.

It also prints how far the iris centres fall from the FRL templates' hand-placed pupils (points 0
and 1 of the neutral photos' .tem files), for the face mesh alone and for each step of the iris
refinement (issue 5: each within 3 px).

    .venv/bin/python benchmarks/landmarks.py [--repeats 5]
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
    a = ap.parse_args()
    if not (FRL / "024_03.jpg").exists():
        print(f"needs {FRL} (the FRL London pairs beside the clone)")
        sys.exit(1)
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
        "... then along the eye axis to the limbus (default)": [],
    }
    for i in ("021", "024", "107", "136"):
        img = read_image(FRL / f"{i}_03.jpg")
        tem = read_landmarks(FRL / f"{i}_03.tem")
        mesh = detect_landmarks(img, irises=False).points
        final = detect_landmarks(img).points
        for (ia, ib, first, mirror), pupil in zip(I.EYES, tem[:2], strict=False):
            one = I.eye_crop_matrix(mesh[ia], mesh[ib], mirror=mirror)
            crops, mats = I.jittered_crops(img, mesh[ia], mesh[ib], mirror=mirror)
            with quiet():
                found = I.iris_network()([I.cut_crops(img, [one]) + crops])[0]
            jittered = np.mean([I.apply_affine(m, p) for m, p in zip(mats, found[1:], strict=False)], axis=0)
            for name, at in zip(
                rows, (mesh[first], I.apply_affine(one, found[0])[0], jittered[0], final[first]), strict=False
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


if __name__ == "__main__":
    main()
