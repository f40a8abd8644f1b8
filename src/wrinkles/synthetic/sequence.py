"""Ground-truth sequences: a skin patch going from neutral to an expression over frames, its creases
deepening along a known curve of the expression's progress, with the head moving all along.

What ``wrinkles curve`` must recover (paper 4.4): frame t's progress ``p_t`` (from 0 to 1) moves
the landmarks by ``p_t`` times the expression's motion (a lift of the upper skin, local: the lower
rows stay), and the creases' depth is ``truth(p_t)`` times their full depth. The head turns,
scales and shifts a little and smoothly, independently of the progress.

Convention: as :mod:`.skin`, skin coordinates are frame 0's pixels.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from .skin import CLEAN, SkinConfig, camera, crease_height, random_creases, sample_texture, shade, skin_textures


@dataclass(frozen=True)
class SequenceConfig:
    """One synthetic sequence: the skin, the frame count, the truth curve and the motions."""

    # the suite's creases (15 to 35 degrees): the literal acquisition's map then grows within 0.04
    # of linearly with their depth (gentler ones sink into the photos' 8-bit steps); a landmark
    # grid of 130 points, as a face mesh is dense
    skin: SkinConfig = field(default_factory=lambda: replace(CLEAN, landmark_grid=(10, 13)))
    frames: int = 40
    truth: str = "theta"  # a curve name of wrinkles.animate.ANALYTIC, or "power:P" (y = x ** P)
    hold: int = 3  # frames held at neutral at the start, and at the full expression at the end
    lift: float = 10.0  # pixels: how far the expression moves the upper skin
    head_rotation_deg: float = 1.5
    head_scale: float = 0.012
    head_shift: tuple[float, float] = (5.0, -3.0)


@dataclass
class SequenceFrame:
    """A frame and its truth."""

    index: int
    image: np.ndarray  # (H, W, 3) uint8 sRGB
    landmarks: np.ndarray  # (N, 2) pixels
    progress: float  # p_t
    depth: float  # truth(p_t): the creases' depth over their full depth


def _ss(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


TRUTHS = {  # the curves a sequence's creases may follow (written out: this layer holds no animate)
    "theta": lambda x: (np.cos(np.pi * (1.0 + x)) + 1.0) / 2.0,  # Eq. 6
    "linear": lambda x: x,
    "smoothstep": lambda x: x * x * (3.0 - 2.0 * x),
    # none of the fitted families: half the depth early, a plateau, the rest late (brows, then a frown)
    "two-stage": lambda x: 0.5 * _ss(x / 0.35) + 0.5 * _ss((x - 0.6) / 0.4),
}


def truth_curve(name: str) -> Callable:
    """The curve a sequence's creases follow: ``theta`` (Eq. 6), ``linear``, ``smoothstep``, or ``power:P``."""
    if name.startswith("power:"):
        p = float(name.split(":", 1)[1])
        return lambda x: np.clip(np.asarray(x, np.float64), 0, 1) ** p
    f = TRUTHS[name]
    return lambda x: f(np.clip(np.asarray(x, np.float64), 0, 1))


def progress(cfg: SequenceConfig) -> np.ndarray:
    """Each frame's progress: ``hold`` frames at 0, a linear ramp, ``hold`` frames at 1."""
    ramp = max(cfg.frames - 2 * cfg.hold, 2)
    p = np.concatenate([np.zeros(cfg.hold), np.linspace(0.0, 1.0, ramp), np.ones(cfg.hold)])
    return p[: cfg.frames]


class _Motion:
    """Skin point -> frame pixel at time ``t`` (0 to 1) and progress ``p``: the expression (a lift
    of the upper rows, a function of y alone), then the head (a similarity); and its inverse."""

    def __init__(self, cfg: SequenceConfig, t: float, p: float):
        h, w = cfg.skin.height, cfg.skin.width
        self.c = np.array([(w - 1) / 2, (h - 1) / 2])
        a = math.radians(cfg.head_rotation_deg) * math.sin(math.pi * t)
        s = 1.0 + cfg.head_scale * math.sin(2 * math.pi * t)
        self.rot = s * np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        # a constant sub-pixel offset: frame 0 too is resampled from the skin, as every other frame
        # is (exact samples in frame 0 alone would make the others' interpolation a shared pattern)
        self.shift = np.asarray(cfg.head_shift) * math.sin(math.pi * t) + np.array([0.37, 0.61])
        self.ys = np.linspace(-0.5 * h, 1.5 * h, 8 * h)
        self.lifted = self.ys - p * cfg.lift * np.exp(-(((self.ys - 0.3 * h) / (0.22 * h)) ** 2))

    def __call__(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, np.float64)
        e = np.stack([q[:, 0], np.interp(q[:, 1], self.ys, self.lifted)], axis=1)
        return (e - self.c) @ self.rot.T + self.c + self.shift

    def inverse(self, q: np.ndarray) -> np.ndarray:
        e = (np.asarray(q, np.float64) - self.c - self.shift) @ np.linalg.inv(self.rot).T + self.c
        return np.stack([e[:, 0], np.interp(e[:, 1], self.lifted, self.ys)], axis=1)  # lifted increases


def landmark_grid(skin: SkinConfig, rng) -> np.ndarray:
    """Skin points spread over the patch (jittered grid), as the photo pairs' landmarks."""
    h, w = skin.height, skin.width
    gy, gx = skin.landmark_grid
    lm = np.stack(np.meshgrid(np.linspace(0.04 * w, 0.96 * w, gx), np.linspace(0.04 * h, 0.96 * h, gy)), -1)
    return lm.reshape(-1, 2) + rng.uniform(-0.02, 0.02, (gx * gy, 2)) * np.array([w, h])


def render_sequence(cfg: SequenceConfig = SequenceConfig()) -> Iterator[SequenceFrame]:
    """The frames, one at a time (nothing of the others is kept)."""
    sk = cfg.skin
    rng = np.random.default_rng(sk.seed)
    h, w = sk.height, sk.width
    creases = sk.creases if sk.creases is not None else random_creases(sk, rng)
    margin = int(0.1 * max(h, w)) + 8 + int(cfg.lift)
    albedo, height, _, spec = skin_textures(sk, rng, margin)
    truth = truth_curve(cfg.truth)
    lm = landmark_grid(sk, rng)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    pix = np.stack([xx.ravel(), yy.ravel()], axis=1)
    ps = progress(cfg)
    for i, p in enumerate(ps):
        fwd = _Motion(cfg, i / max(len(ps) - 1, 1), float(p))
        src = fwd.inverse(pix)
        px, py = src[:, 0].reshape(h, w), src[:, 1].reshape(h, w)
        depth = float(truth(p))
        hgt = sample_texture(height, px, py, margin).astype(np.float64) + depth * crease_height(creases, px, py)
        lin = shade(hgt, sample_texture(albedo, px, py, margin), sample_texture(spec, px, py, margin), sk)
        yield SequenceFrame(i, camera(lin, sk, rng), fwd(lm), float(p), depth)


def write_sequence(cfg: SequenceConfig, folder) -> list[SequenceFrame]:
    """The sequence as PNG frames in ``folder/frames`` (``0000.png`` ...) and their landmarks in
    ``folder/landmarks`` (``0000.json``), with a full mask ``folder/mask.png``; returns the frames'
    truth (their images dropped)."""
    from pathlib import Path

    from ..io import write_landmarks, write_png

    folder = Path(folder)
    (folder / "frames").mkdir(parents=True, exist_ok=True)
    (folder / "landmarks").mkdir(exist_ok=True)
    write_png(folder / "mask.png", np.full((cfg.skin.height, cfg.skin.width), 255, np.uint8))
    truth = []
    for f in render_sequence(cfg):
        write_png(folder / "frames" / f"{f.index:04d}.png", f.image)
        write_landmarks(folder / "landmarks" / f"{f.index:04d}.json", f.landmarks)
        truth.append(SequenceFrame(f.index, np.zeros((0, 0, 3), np.uint8), f.landmarks, f.progress, f.depth))
    return truth
