"""Wrinkle-zone masks from the 478-point face mesh: soft, feathered, scaled with the face.

Zones: forehead, glabella, crow's feet and under-eye (left and right), nasolabial (left and
right), perioral, chin. Eyes, brows, nostrils and lips are cut out: their change between the two
photos is not a wrinkle. Sizes are fractions of the inter-ocular distance ``D`` (iris centre to
iris centre), so the masks follow the face at any resolution.

Convention: points ``(478, 2)`` pixels (x right, y down); masks ``(H, W)`` float32 in [0, 1].
"""

from __future__ import annotations

import cv2
import numpy as np

from ..choices import REGIONS
from ..errors import WrinklesError
from . import scheme as S

WORK = 768  # masks are drawn at most this large (long side), then scaled up: they are smooth


def parse_regions(text: str | list[str] | None) -> list[str]:
    """``all`` or a comma-separated list of region names.

    Parameters
    ----------
    text : str, list of str or None
        ``"all"``, ``"forehead,glabella"``, a list of names, or None (none).

    Returns
    -------
    list of str
        The region names, in the order given.

    Raises
    ------
    WrinklesError
        An unknown region (the message lists the known ones).
    """
    if text is None:
        return []
    names = text if isinstance(text, list) else [t.strip() for t in text.split(",") if t.strip()]
    if names == ["all"]:
        return list(REGIONS)
    for n in names:
        if n not in REGIONS:
            raise WrinklesError(f"unknown region {n!r} (use all, or some of: {', '.join(REGIONS)})")
    return names


class _Frame:
    """The face's own frame: origin between the irises, x toward the subject's left eye, y down."""

    def __init__(self, pts: np.ndarray):
        a, b = pts[S.IRIS_RIGHT], pts[S.IRIS_LEFT]
        self.d = float(np.linalg.norm(b - a))
        if self.d < 4:
            raise WrinklesError("the landmarks' eyes are less than 4 pixels apart: not a usable face")
        self.o = (a + b) / 2
        self.ex = (b - a) / self.d
        self.ey = np.array([-self.ex[1], self.ex[0]])  # 90 degrees clockwise in image terms: down the face

    def to_img(self, uv) -> np.ndarray:
        uv = np.atleast_2d(np.asarray(uv, float))
        return self.o + self.d * (uv[:, :1] * self.ex + uv[:, 1:2] * self.ey)

    def to_face(self, p) -> np.ndarray:
        p = np.atleast_2d(np.asarray(p, float)) - self.o
        return np.stack([p @ self.ex, p @ self.ey], axis=1) / self.d


def _poly(canvas, pts, scale):
    cv2.fillPoly(canvas, [np.round(np.asarray(pts) * scale * 16).astype(np.int32)], 1.0, lineType=cv2.LINE_AA, shift=4)


def _hull(canvas, pts, scale):
    _poly(canvas, cv2.convexHull(np.asarray(pts, np.float32)).reshape(-1, 2), scale)


def _ellipse(fr: _Frame, centre_uv, radii_uv, n=48) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    uv = np.asarray(centre_uv) + np.stack([np.cos(t) * radii_uv[0], np.sin(t) * radii_uv[1]], axis=1)
    return fr.to_img(uv)


def _capsule(fr: _Frame, a_img, b_img, half_width_uv) -> np.ndarray:
    a, b = fr.to_face(a_img)[0], fr.to_face(b_img)[0]
    d = b - a
    n = np.array([-d[1], d[0]]) / (np.linalg.norm(d) + 1e-9) * half_width_uv
    t = np.linspace(0, np.pi, 12)
    cap_b = b + np.outer(np.cos(t), n) + np.outer(np.sin(t), d / (np.linalg.norm(d) + 1e-9) * half_width_uv)
    cap_a = a - np.outer(np.cos(t), n) - np.outer(np.sin(t), d / (np.linalg.norm(d) + 1e-9) * half_width_uv)
    return fr.to_img(np.concatenate([cap_b, cap_a]))


def _zone(name: str, pts: np.ndarray, fr: _Frame) -> tuple[str, np.ndarray]:
    """A zone's outline in image pixels: ("poly" | "hull", points)."""
    f = fr.to_face
    if name == "forehead":
        brows = pts[S.RIGHT_BROW + S.LEFT_BROW]
        top = pts[S.FOREHEAD_TOP]
        lifted = fr.to_img(f(brows) + [0.0, -0.12])  # a little above the brows
        return "hull", np.concatenate([lifted, fr.to_img(f(top) + [0.0, 0.05])])
    if name == "glabella":
        ib_r, ib_l = f(pts[55])[0], f(pts[285])[0]
        bridge = f(pts[S.NOSE_BRIDGE[0]])[0]
        top = (ib_r + ib_l) / 2 + [0.0, -0.28]
        return "hull", fr.to_img(
            [ib_r + [0.05, -0.05], ib_l + [-0.05, -0.05], top + [0.12, 0], top + [-0.12, 0], bridge]
        )
    for side, outer, eye in (("right", S.EYE_OUTER_RIGHT, S.RIGHT_EYE), ("left", S.EYE_OUTER_LEFT, S.LEFT_EYE)):
        sgn = -1.0 if side == "right" else 1.0  # the subject's right is toward -x in the face frame
        if name == f"crows_feet_{side}":
            c = f(pts[outer])[0] + [sgn * 0.22, 0.02]
            return "poly", _ellipse(fr, c, (0.17, 0.24))
        if name == f"under_eye_{side}":
            c = f(pts[eye]).mean(axis=0) + [sgn * 0.02, 0.2]
            return "poly", _ellipse(fr, c, (0.3, 0.11))
    for side, ala, mouth in (("right", S.ALA_RIGHT, S.MOUTH_RIGHT), ("left", S.ALA_LEFT, S.MOUTH_LEFT)):
        sgn = -1.0 if side == "right" else 1.0
        if name == f"nasolabial_{side}":
            a = fr.to_img(f(pts[ala])[0] + [sgn * 0.06, 0.02])
            b = fr.to_img(f(pts[mouth])[0] + [sgn * 0.12, 0.06])
            return "poly", _capsule(fr, a[0], b[0], 0.09)
    if name == "perioral":
        lips = f(pts[S.LIPS_OUTER])
        c = lips.mean(axis=0)
        out = lips - c
        unit = out / np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-9)
        return "hull", fr.to_img(c + out * 1.25 + unit * 0.2)  # a band about 0.2 D wide around the lips
    if name == "chin":
        lip, chin = f(pts[S.LOWER_LIP])[0], f(pts[S.CHIN])[0]
        c = (lip + chin) / 2 + [0, 0.03]
        return "poly", _ellipse(fr, c, (0.42, max(0.1, (chin[1] - lip[1]) / 2 * 0.85)))
    raise WrinklesError(f"unknown region {name!r}")


def _exclusions(pts: np.ndarray, fr: _Frame) -> list[np.ndarray]:
    f = fr.to_face
    out = []
    for ids, grow in (
        (S.RIGHT_EYE, 1.45),
        (S.LEFT_EYE, 1.45),
        (S.RIGHT_BROW, 1.3),
        (S.LEFT_BROW, 1.3),
        (S.LIPS_OUTER, 1.18),
        (S.NOSTRIL_RIGHT, 1.6),
        (S.NOSTRIL_LEFT, 1.6),
    ):
        q = f(pts[ids])
        c = q.mean(axis=0)
        out.append(fr.to_img(c + (q - c) * grow))
    return out


def region_masks(
    points: np.ndarray, shape: tuple[int, int], regions=REGIONS, feather: float = 0.06, full_size: bool = True
) -> dict[str, np.ndarray]:
    """One soft mask per region, ``(H, W)`` float32; ``feather`` is the blur in units of ``D``.

    With ``full_size=False`` the masks stay at the size they are drawn at (the long side at most
    ``WORK`` pixels), for a caller that scales up only what it needs.

    Parameters
    ----------
    points : (478, 2) float
        The face mesh's landmarks, pixels.
    shape : (int, int)
        The photo's ``(H, W)``.
    regions : iterable of str
        Which zones (``wrinkles.choices.REGIONS``).
    feather : float
        The masks' blur, a fraction of the inter-ocular distance.
    full_size : bool
        Scale the masks up to ``shape``.

    Returns
    -------
    dict of str to (H, W) float32
        Each zone's soft mask, 0 to 1.
    """
    pts = np.asarray(points, dtype=np.float64)
    if pts.shape != (S.COUNT, 2):
        raise WrinklesError(
            f"wrinkle regions need the {S.COUNT} MediaPipe landmarks ({S.SCHEME}), got {len(pts)} points"
        )
    h, w = shape[:2]
    fr = _Frame(pts)
    s = min(1.0, WORK / max(h, w))
    sh, sw = max(1, round(h * s)), max(1, round(w * s))
    cut = np.zeros((sh, sw), np.float32)
    for poly in _exclusions(pts, fr):
        _hull(cut, poly, s)
    sigma = max(0.5, feather * fr.d * s)
    cut = np.clip(cv2.GaussianBlur(cut, (0, 0), sigma * 0.5) * 2.0, 0, 1)
    out = {}
    for name in regions:
        kind, poly = _zone(name, pts, fr)
        canvas = np.zeros((sh, sw), np.float32)
        (_hull if kind == "hull" else _poly)(canvas, poly, s)
        m = cv2.GaussianBlur(canvas, (0, 0), sigma) * (1 - cut)
        full = s < 1 and full_size
        out[name] = np.clip(cv2.resize(m, (w, h), interpolation=cv2.INTER_LINEAR), 0, 1) if full else m
    return out


def region_mask(points: np.ndarray, shape: tuple[int, int], regions=REGIONS, feather: float = 0.06) -> np.ndarray:
    """The union (maximum) of the regions' soft masks."""
    masks = region_masks(points, shape, regions, feather)
    if not masks:
        return np.zeros(shape[:2], np.float32)
    return np.maximum.reduce(list(masks.values())).astype(np.float32)
