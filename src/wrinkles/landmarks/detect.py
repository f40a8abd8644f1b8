"""Face landmarks with MediaPipe's face mesh (0.10.14: its models ship in the wheel, offline).

Small or off-centre faces: the face detector runs on a reduced copy first; the mesh then runs on a
crop around the largest face, at a resolution it likes, and its points are mapped back to the full
photo. A large photo is never run whole at full size. The irises are then found again, closer, by
MediaPipe's iris network and the limbus (``iris.py``).

Convention: points ``(478, 2)`` in pixels, x right, y down, pixel centres at integers (MediaPipe's
normalised coordinates span the image edges: ``x_px = x * W - 0.5``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache

import cv2
import numpy as np

from ..errors import WrinklesError
from ._mediapipe import missing, quiet
from .iris import refine_irises
from .scheme import COUNT, SCHEME

DETECT_SIZE = 1024  # long side of the copy the face detector sees
MESH_SIZE = 640  # side of the square crop the face mesh sees
CROP_MARGIN = 1.6  # crop side / largest side of the detected face box
MIN_SIZE = 48  # pixels: smaller images cannot hold a face the models find


@dataclass
class FaceLandmarks:
    """The 478 face-mesh landmarks of one photo, the face box and any warnings."""

    points: np.ndarray  # (478, 2)
    image_size: tuple[int, int]  # (W, H)
    box: tuple[float, float, float, float] | None = None  # x, y, w, h of the detected face (pixels)
    faces: int = 1
    warnings: list[str] = field(default_factory=list)
    scheme: str = SCHEME


@lru_cache(maxsize=1)
def _models():
    with quiet():
        try:
            from mediapipe.python.solutions import face_detection, face_mesh
        except ImportError as e:
            raise missing(e) from None
        det = face_detection.FaceDetection(model_selection=1, min_detection_confidence=0.5)
        mesh = face_mesh.FaceMesh(
            static_image_mode=True, refine_landmarks=True, max_num_faces=1, min_detection_confidence=0.3
        )
        # the first inference starts the TFLite delegates, which log from their own threads: run it
        # here, while stderr is silenced, and give those threads a moment
        blank = np.zeros((64, 64, 3), np.uint8)
        det.process(blank)
        mesh.process(blank)
        time.sleep(0.05)
    return det, mesh


def _rgb8(image: np.ndarray) -> np.ndarray:
    img = np.asarray(image)
    if img.dtype == np.uint16:
        img = (img >> 8).astype(np.uint8)
    elif img.dtype != np.uint8:
        img = np.clip(img * 255.0 + 0.5, 0, 255).astype(np.uint8)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    return np.ascontiguousarray(img[..., :3])


def _mesh_points(mesh, crop: np.ndarray):
    with quiet():
        res = mesh.process(crop)
    if not res.multi_face_landmarks:
        return None
    lm = res.multi_face_landmarks[0].landmark
    if len(lm) != COUNT:
        return None
    h, w = crop.shape[:2]
    return np.array([[p.x * w - 0.5, p.y * h - 0.5] for p in lm], dtype=np.float64)


def detect_landmarks(image: np.ndarray, source: str = "the image", *, irises: bool = True) -> FaceLandmarks:
    """The 478 face-mesh landmarks of the largest face in ``image`` (RGB or grey, any size).

    ``irises``: find the ten iris points again with the iris network and the limbus (the default);
    False keeps the face mesh's own.

    Parameters
    ----------
    image : (H, W, 3) or (H, W) array
        The photo, RGB or grey, uint8 or uint16.
    source : str
        How an error names it.
    irises : bool
        Refine the iris points.

    Returns
    -------
    FaceLandmarks
        ``points`` ``(478, 2)`` float pixels (x right, y down), the face's box, how many faces were
        found and the warnings.

    Raises
    ------
    WrinklesError
        No face found, or an image too small for one.
    """
    finish = refine_irises if irises else (lambda _img, pts: pts)
    img = _rgb8(image)
    h, w = img.shape[:2]
    if min(h, w) < MIN_SIZE:
        raise WrinklesError(f"{source} is {w}x{h} pixels: too small for a face (at least {MIN_SIZE} a side)")
    det, mesh = _models()
    s = min(1.0, DETECT_SIZE / max(h, w))
    small = (
        cv2.resize(img, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA) if s < 1 else img
    )
    with quiet():
        found = det.process(small)
    boxes = []
    for d in found.detections or []:
        b = d.location_data.relative_bounding_box
        boxes.append((b.xmin * w, b.ymin * h, b.width * w, b.height * h))
    notes = []
    if len(boxes) > 1:
        notes.append(f"{len(boxes)} faces found in {source}; using the largest")
    if boxes:
        bx, by, bw, bh = max(boxes, key=lambda b: b[2] * b[3])
        side = CROP_MARGIN * max(bw, bh)
        cx, cy = bx + bw / 2, by + bh / 2
        x0, y0 = round(cx - side / 2), round(cy - side / 2)
        x1, y1 = round(cx + side / 2), round(cy + side / 2)
        # pad where the crop leaves the photo, so the face stays centred
        pad = [max(0, -y0), max(0, y1 - h), max(0, -x0), max(0, x1 - w)]
        crop = img[max(0, y0) : min(h, y1), max(0, x0) : min(w, x1)]
        if any(pad):
            crop = cv2.copyMakeBorder(crop, pad[0], pad[1], pad[2], pad[3], cv2.BORDER_CONSTANT, value=(0, 0, 0))
        k = MESH_SIZE / crop.shape[0]
        crop_s = cv2.resize(crop, (MESH_SIZE, MESH_SIZE), interpolation=cv2.INTER_AREA if k < 1 else cv2.INTER_LINEAR)
        pts = _mesh_points(mesh, crop_s)
        if pts is not None:
            pts = (pts + 0.5) / k - 0.5 + np.array([x0, y0], float)
            return FaceLandmarks(finish(img, pts), (w, h), (bx, by, bw, bh), len(boxes), notes)
    # no detection (or no mesh in the crop): the mesh on the reduced photo, as a last try
    pts = _mesh_points(mesh, small)
    if pts is None:
        raise WrinklesError(f"no face found in {source}")
    pts = (pts + 0.5) / s - 0.5
    return FaceLandmarks(finish(img, pts), (w, h), None, max(len(boxes), 1), notes)
