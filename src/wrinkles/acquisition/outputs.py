"""Writing an acquisition's results: the normal map and the intermediates folder.

One place for the file names, shared by ``wrinkles acquire`` and the demo.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..choices import ACQUISITION_INTERMEDIATES
from ..io import atomic_write_bytes, read_image, to_uint8, write_landmarks, write_normal_map, write_png
from .pipeline import AcquisitionResult
from .preview import normals_picture, ratio_picture, side_by_side

INTERMEDIATES = ACQUISITION_INTERMEDIATES


def write_map(path: Path, res: AcquisitionResult, convention: str = "opengl", bit_depth: int = 8) -> None:
    """The wrinkle normal map as a PNG (atomically), and its settings noted in the report.

    Parameters
    ----------
    path : Path
        The PNG.
    res : AcquisitionResult
        Its ``normals`` are written, its ``report["output"]`` set.
    convention : {"opengl", "directx"}
        The file's normal-map convention.
    bit_depth : {8, 16}
        Bits per channel.

    Returns
    -------
    None
    """
    write_normal_map(path, res.normals, convention=convention, bit_depth=bit_depth)
    res.report["output"] = {"path": str(path), "convention": convention, "bit_depth": bit_depth}


def write_intermediates(folder: Path, res: AcquisitionResult, neutral, expression) -> None:
    """``registered.png``, ``ratio.png``, ``mask.png``, ``preview.png``, ``report.json``,
    ``landmarks-neutral.json`` and ``landmarks-expression.json`` (the landmarks used, detected or given,
    for ``wrinkles adapt`` and ``wrinkles fit-pose``) in ``folder``.

    ``neutral`` and ``expression`` are the photos (paths or arrays) shown in the preview.

    Parameters
    ----------
    folder : Path
        The folder (made if missing; its parent must exist).
    res : AcquisitionResult
        What :func:`~wrinkles.acquisition.acquire` returned.
    neutral, expression : path or array
        The photos, for the preview.

    Returns
    -------
    None
    """
    folder.mkdir(exist_ok=True)
    write_png(folder / "registered.png", to_uint8(res.warped))
    write_png(folder / "ratio.png", ratio_picture(res.ratio))
    write_png(folder / "mask.png", to_uint8(res.mask))
    photos = [
        read_image(p, what=w) if isinstance(p, (str, Path)) else p
        for p, w in ((neutral, "neutral photo"), (expression, "expression photo"))
    ]
    picture = side_by_side(
        [
            ("neutral", photos[0]),
            ("expression", photos[1]),
            ("registered", res.warped),
            ("ratio", ratio_picture(res.ratio)),
            ("normal map", normals_picture(res.normals)),
        ]
    )
    write_png(folder / "preview.png", picture)
    h, w = res.normals.shape[:2]
    scheme = "mediapipe-478" if res.report["parameters"]["landmarks"].startswith("detected") else None
    if res.landmarks_neutral is not None:
        write_landmarks(folder / "landmarks-neutral.json", res.landmarks_neutral, scheme=scheme, image_size=(w, h))
    if res.landmarks_expression is not None:
        eh, ew = photos[1].shape[:2]
        write_landmarks(
            folder / "landmarks-expression.json", res.landmarks_expression, scheme=scheme, image_size=(ew, eh)
        )
    atomic_write_bytes(folder / "report.json", (json.dumps(res.report, indent=2) + "\n").encode())
