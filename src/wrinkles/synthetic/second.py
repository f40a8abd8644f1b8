"""A second ground truth for the acquisition, built apart from :mod:`.skin` (issue 38).

Written from issue 38's description alone, sharing no code with the first generator, so that a
default chosen on one is measured on the other. What it has that the first has less of:

- a face-like base in both shots: an anisotropic dome (radii 1.6 to 3 times the image's diagonal)
  with a broad undulation of 2 to 4 degrees, tilting 7 degrees on average, 12 at the 95th
  percentile; the truth is given in the base's tangent frame;
- static fine relief: pores as Gaussian dimples 0.5 to 1.3 px wide with 8 to 15 degree walls,
  micro-roughness, multi-scale albedo and freckles;
- creases combined by their minimum (the deepest wins), in sets: long lines 40 to 65 px apart, dense
  lines 8 to 15 px apart, crow's-feet fans and pairs; random orientation, bend, length 30 to 400 px,
  tapered ends; half-width 1.5 to 8 px; steepest wall 12 to 40 degrees; five profiles (Gaussian, V,
  U with a flat floor of 30 to 55 % of the width and C2 walls, sharp quadratic, mixed);
- broad folds (the ``folds`` family): asymmetric valleys of half-width 10 to 30 px, a steep side and a
  long gentle one, steepest wall 10 to 25 degrees, at least five times as long as wide, with a cheek
  rising beside them (a broad bulge of the base in the expression shot, whose truth is flat);
- realistic pairs: a flash 2 to 6 degrees off the lens axis, mostly above it; a weak white
  Blinn-Phong lobe with an oiliness that varies over the face; a fall-off and vignette fixed to the
  image frame; an exposure change of 5 to 20 %; a slight lens blur; signal-dependent noise; JPEG at
  quality 85 to 92 with 4:2:0 chroma;
- the expression seen through a small rigid motion (0.3 to 1.5 degrees, scale within 1.5 %, shift up
  to 8 px) and a long-wave non-rigid one, its landmarks jittered by 0.5 to 1 px.

Convention: image ``(x, y)`` pixels, y down; heights in pixels (toward the camera); normals in the
OpenGL tangent frame (y up), as the acquisition writes them.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field

import cv2
import numpy as np
from PIL import Image

from ..conventions import linear_to_srgb

PROFILES = ("gaussian", "v", "flat-u", "sharp-quadratic", "mixed")
FAMILIES = (*PROFILES, "folds", "flat")
TUNING_SEEDS = (1, 2, 3, 4)
VALIDATION_SEEDS = (5, 6, 7, 8)  # neither tuning nor held-out: a choice made on the tuning seeds is checked on them
HELD_OUT_SEEDS = (201, 202, 203, 204)  # measured once, the defaults fixed
# the realistic camera's parts, each of which SecondConfig.parts can keep or leave out
CAMERA_PARTS = ("flash", "specular", "falloff", "exposure", "blur", "noise", "jpeg")


@dataclass(frozen=True)
class SecondConfig:
    """One pair of the second ground truth."""

    family: str = "mixed"  # a profile of PROFILES, "folds" or "flat" (no crease)
    seed: int = 1
    realistic: bool = False
    height: int = 384
    width: int = 512
    # realistic pairs only: the camera's parts kept (of CAMERA_PARTS; None: all). The others are
    # left as the clean pair has them, the random draws unchanged, so that one part's cost is read
    # on the same skin, creases and motion as the whole camera's.
    parts: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        unknown = set(self.parts or ()) - set(CAMERA_PARTS)
        if unknown:
            raise ValueError(f"unknown camera part(s) {sorted(unknown)} (use: {', '.join(CAMERA_PARTS)})")

    def has(self, part: str) -> bool:
        """Whether the pair's camera has ``part`` (never on a clean pair)."""
        return self.realistic and (self.parts is None or part in self.parts)


@dataclass
class SecondPair:
    """A rendered pair and its truth (the fields :mod:`.evaluate` and the benchmarks read)."""

    neutral: np.ndarray  # (H, W, 3) uint8 sRGB
    expression: np.ndarray
    landmarks_neutral: np.ndarray  # (N, 2)
    landmarks_expression: np.ndarray
    true_normals: np.ndarray  # (H, W, 3) float32, the creases' and folds' normals, base's tangent frame
    config: SecondConfig
    # (H, W, 3) float32, the face-like base's own normals (dome and undulation, no relief) in the
    # neutral frame: what a user with a scan could give acquire as its base, and what the ratio's
    # walls are read against (one facing down the slope darkens more than it is steep, the other less)
    base_normals: np.ndarray | None = field(default=None, repr=False)
    # where the flash is against the lens, degrees toward the image's right and top: what a user
    # who knows the camera could give acquire as its flash_offset ((0, 0) on the clean pairs)
    flash_offset_deg: tuple[float, float] = (0.0, 0.0)

    @property
    def tilt_deg(self) -> np.ndarray:
        """The true tilt from the base's normal, degrees."""
        return np.degrees(np.arccos(np.clip(self.true_normals[..., 2], -1.0, 1.0)))

    def crease_pixels(self, min_tilt_deg: float = 3.0, border: int = 0) -> np.ndarray:
        """Where the true tilt exceeds ``min_tilt_deg``, a ``border`` left out."""
        m = self.tilt_deg > min_tilt_deg
        if border:
            m[:border], m[-border:], m[:, :border], m[:, -border:] = False, False, False, False
        return m

    def sloped_ratio(self) -> np.ndarray:
        """The ratio a frontal flash gives of the creases read on the base: ``cos(total) / cos(base)``,
        ``sqrt(1 + |b|^2) / sqrt(1 + |b + c|^2)`` with ``b`` and ``c`` the base's and the creases'
        height gradients (Eq. 2's ``cos(tilt)`` is the flat base's case)."""
        assert self.base_normals is not None
        b = -self.base_normals[..., :2] / self.base_normals[..., 2:]
        c = -self.true_normals[..., :2] / self.true_normals[..., 2:]
        return (np.sqrt(1 + (b * b).sum(-1)) / np.sqrt(1 + ((b + c) ** 2).sum(-1))).astype(np.float32)


# -- profiles: f(u) on |u| <= 1 (u = distance / half-width), 1 at the floor, 0 at the edge ---------
def _smootherstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * t * (t * (6 * t - 15) + 10)  # C2


def _profile(name: str, u: np.ndarray, floor: float) -> np.ndarray:
    a = np.abs(u)
    if name == "gaussian":
        return np.where(a < 1, (np.exp(-4.5 * a * a) - math.exp(-4.5)) / (1 - math.exp(-4.5)), 0.0)
    if name == "v":
        return np.clip(1 - a, 0, None)
    if name == "flat-u":
        return 1 - _smootherstep((a - floor) / (1 - floor))
    if name == "sharp-quadratic":
        return np.clip(1 - a, 0, None) ** 2
    raise ValueError(name)


def _steepest(name: str, floor: float) -> float:
    """max |f'(u)| of a profile (per unit u), numerically."""
    u = np.linspace(0, 1, 4001)
    return float(np.abs(np.gradient(_profile(name, u, floor), u)).max())


def _line(xx, yy, p0, angle, length, bend):
    """Along and across coordinates of a gently bent line from ``p0``: ``across`` measured from the
    parabola ``4 bend s (length - s) / length^2`` off the chord (``bend``: its sagitta, pixels)."""
    c, s = math.cos(angle), math.sin(angle)
    dx, dy = xx - p0[0], yy - p0[1]
    along = dx * c + dy * s
    across = -dx * s + dy * c - 4.0 * bend * along * (length - along) / max(length, 1.0) ** 2
    return along, across


def _crease(xx, yy, rng, p0, angle, length, half_width, wall_deg, profile):
    """One crease's height (<= 0), tapered over its ends' 20 %."""
    floor = float(rng.uniform(0.3, 0.55))
    depth = math.tan(math.radians(wall_deg)) * half_width / _steepest(profile, floor)
    bend = float(rng.uniform(-0.08, 0.08)) * length
    along, across = _line(xx, yy, p0, angle, length, bend)
    taper = _smootherstep(along / (0.2 * length)) * _smootherstep((length - along) / (0.2 * length))
    inside = (along > 0) & (along < length) & (np.abs(across) < half_width)
    h = np.zeros_like(xx)
    h[inside] = -depth * taper[inside] * _profile(profile, across[inside] / half_width, floor)
    return h


def _crease_field(cfg: SecondConfig, rng, xx, yy) -> np.ndarray:
    """Sets of creases combined by their minimum (the deepest wins)."""
    h, w = cfg.height, cfg.width
    out = np.zeros_like(xx)
    pick = (lambda: PROFILES[int(rng.integers(0, 4))]) if cfg.family == "mixed" else (lambda: cfg.family)

    def add(p0, angle, length, hw, wall):
        nonlocal out
        out = np.minimum(out, _crease(xx, yy, rng, p0, angle, length, hw, wall, pick()))

    centre = lambda: np.array([rng.uniform(0.1, 0.9) * w, rng.uniform(0.1, 0.9) * h])  # noqa: E731
    for kind in rng.permutation(["long", "dense", "fan", "pair"])[: int(rng.integers(2, 5))]:
        angle = float(rng.uniform(0, math.pi))
        normal = np.array([-math.sin(angle), math.cos(angle)])
        along = np.array([math.cos(angle), math.sin(angle)])
        if kind in ("long", "dense"):
            gap = rng.uniform(40, 65) if kind == "long" else rng.uniform(8, 15)
            n = int(rng.integers(3, 6))
            length = float(rng.uniform(150, 400) if kind == "long" else rng.uniform(60, 200))
            start = centre() - along * length / 2 - normal * gap * (n - 1) / 2
            for i in range(n):
                hw = rng.uniform(1.5, min(8.0, gap / 3)) if kind == "dense" else rng.uniform(2.5, 8.0)
                add(start + normal * gap * i + along * rng.uniform(-10, 10), angle + rng.normal(0, 0.03),
                    length * rng.uniform(0.8, 1.1), float(hw), float(rng.uniform(12, 40)))  # fmt: skip
        elif kind == "fan":
            eye = centre()
            for i in range(int(rng.integers(3, 6))):
                a = angle + (i - 2) * rng.uniform(0.15, 0.3)
                add(eye + 20 * np.array([math.cos(a), math.sin(a)]), a, float(rng.uniform(30, 120)),
                    float(rng.uniform(1.5, 4.0)), float(rng.uniform(12, 35)))  # fmt: skip
        else:
            hw = float(rng.uniform(1.5, 5.0))
            p = centre() - along * 60
            length = float(rng.uniform(60, 250))
            for k in (0, 1):
                add(p + normal * k * hw * rng.uniform(2.5, 3.5), angle, length, hw, float(rng.uniform(12, 40)))
    return out


def _fold_field(cfg: SecondConfig, rng, xx, yy) -> np.ndarray:
    """Broad asymmetric folds: a steep side and a gentle one 2 to 4 times as wide."""
    h, w = cfg.height, cfg.width
    out = np.zeros_like(xx)
    for _ in range(int(rng.integers(1, 3))):
        half = float(rng.uniform(10, 30))
        ratio = float(rng.uniform(2, 4))
        steep_w, gentle_w = 2 * half / (1 + ratio), 2 * half * ratio / (1 + ratio)
        length = float(rng.uniform(max(10 * half, 150), 420))
        angle = float(rng.uniform(0.2, math.pi - 0.2))
        p0 = np.array([rng.uniform(0.3, 0.7) * w, rng.uniform(0.3, 0.7) * h]) - length / 2 * np.array(
            [math.cos(angle), math.sin(angle)]
        )
        along, across = _line(xx, yy, p0, angle, length, float(rng.uniform(-0.1, 0.1)) * length)
        side = steep_w if rng.uniform() < 0.5 else gentle_w
        width = np.where(across < 0, side, steep_w + gentle_w - side)
        shape = np.exp(-0.5 * (across / (0.5 * width)) ** 2)  # C1 at the floor: each side its own width
        wall = math.tan(math.radians(float(rng.uniform(10, 25))))
        depth = wall * 0.5 * min(steep_w, gentle_w) / math.exp(-0.5)  # the steep side's steepest slope
        taper = _smootherstep(along / (0.25 * length)) * _smootherstep((length - along) / (0.25 * length))
        out = np.minimum(out, -depth * shape * taper)
    return out


def _smooth_noise(rng, shape, sigma, scale=1.0):
    n = cv2.GaussianBlur(rng.normal(0, 1, shape).astype(np.float32), (0, 0), sigma)
    return n * np.float32(scale / max(float(n.std()), 1e-9))


def _base(cfg: SecondConfig, rng, xx, yy) -> np.ndarray:
    """The face-like base: an anisotropic dome and a broad undulation (both shots).

    The dome's radii are 1.6 to 3 times the image's diagonal: its tilt then reads 7.4 degrees on
    average and 12.5 at the 95th percentile over seeds 1 to 8 (issue 38: about 7 and 11). Against
    the image's longer side they read 9.1 and 15.3, steeper than described (the generator before
    2026-12-24's fourth session)."""
    h, w = cfg.height, cfg.width
    rx, ry = (rng.uniform(1.6, 3.0, 2) * math.hypot(h, w)).tolist()
    cx, cy = w * rng.uniform(0.3, 0.7), h * rng.uniform(0.3, 0.7)
    a = float(rng.uniform(0, math.pi))
    u = (xx - cx) * math.cos(a) + (yy - cy) * math.sin(a)
    v = -(xx - cx) * math.sin(a) + (yy - cy) * math.cos(a)
    dome = -(u * u / (2 * rx) + v * v / (2 * ry))
    und = np.zeros_like(xx)
    slope = math.tan(math.radians(float(rng.uniform(2, 4))))
    for _ in range(3):
        lam = float(rng.uniform(150, 400))
        t = float(rng.uniform(0, math.pi))
        und += (
            slope
            * lam
            / (2 * math.pi)
            / math.sqrt(3)
            * np.sin(2 * math.pi * (xx * math.cos(t) + yy * math.sin(t)) / lam + rng.uniform(0, 6.3))
        )
    return dome + und


def _fine_relief(shape: tuple[int, int], rng) -> np.ndarray:
    """Pores (Gaussian dimples 0.5 to 1.3 px wide, 8 to 15 degree walls) and micro-roughness."""
    h, w = shape
    out = np.zeros((h, w), np.float32)
    for sigma in (0.5, 0.9, 1.3):
        imp = np.zeros((h, w), np.float32)
        n = int(0.0015 * h * w)
        ys, xs = rng.integers(0, h, n), rng.integers(0, w, n)
        wall = np.tan(np.radians(rng.uniform(8, 15, n)))
        imp[ys, xs] = -(wall * sigma / math.exp(-0.5)) * 2 * math.pi * sigma * sigma
        out += cv2.GaussianBlur(imp, (0, 0), sigma)
    return out + _smooth_noise(rng, (h, w), 0.8, 0.03)


def _albedo(shape: tuple[int, int], rng) -> np.ndarray:
    """Linear skin colour with multi-scale variation and freckles."""
    h, w = shape
    tone = np.array([0.58, 0.38, 0.29], np.float32)
    var = (
        _smooth_noise(rng, (h, w), 40, 0.06)
        + _smooth_noise(rng, (h, w), 10, 0.04)
        + _smooth_noise(rng, (h, w), 2, 0.02)
    )
    freckle = np.zeros((h, w), np.float32)
    n = int(2e-4 * h * w)
    freckle[rng.integers(0, h, n), rng.integers(0, w, n)] = 1.0
    freckle = cv2.GaussianBlur(freckle, (0, 0), 2.0) * 2 * math.pi * 4.0 * 0.25
    colour = tone[None, None] * (1 + var[..., None]) * (1 - freckle[..., None] * np.array([0.6, 0.9, 1.0], np.float32))
    return np.clip(colour, 0.02, 1.0).astype(np.float32)


def _normals(height: np.ndarray) -> np.ndarray:
    gy, gx = np.gradient(np.asarray(height, np.float64))
    n = np.stack([-gx, gy, np.ones_like(gx)], axis=-1)  # y up
    return (n / np.linalg.norm(n, axis=-1, keepdims=True)).astype(np.float32)


def _shade(height, albedo, oil, cfg: SecondConfig, look) -> np.ndarray:
    """Lambert and (realistic) a weak white Blinn-Phong lobe under the flash, with the frame's fall-off."""
    gy, gx = np.gradient(np.asarray(height, np.float64))
    n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)  # camera frame, y down
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    light = look["light"]
    img = albedo * np.clip(n @ light, 0, None)[..., None]
    if cfg.has("specular"):
        half = light + np.array([0.0, 0.0, 1.0])
        half /= np.linalg.norm(half)
        img = img + (look["spec"] * oil * np.clip(n @ half, 0, None) ** look["shine"])[..., None]
    if cfg.has("falloff"):
        img = img * look["falloff"][..., None]
    return img.astype(np.float32)


def _camera(img: np.ndarray, cfg: SecondConfig, rng, look, exposure: float) -> np.ndarray:
    img = cv2.GaussianBlur(img * np.float32(exposure), (0, 0), look["blur"] if cfg.has("blur") else 0.5)
    if cfg.realistic:
        sd = np.sqrt(look["shot"] * np.clip(img, 0, None) + look["read"] ** 2)
        draw = rng.normal(0, 1, img.shape).astype(np.float32)  # drawn with the part off too
        if cfg.has("noise"):
            img = img + draw * sd
    code = (linear_to_srgb(np.clip(img, 0, 1)) * 255 + 0.5).astype(np.uint8)
    if not cfg.has("jpeg"):
        return code
    buf = io.BytesIO()
    Image.fromarray(code).save(buf, "JPEG", quality=look["jpeg"], subsampling=2)  # 4:2:0
    return np.asarray(Image.open(io.BytesIO(buf.getvalue())).convert("RGB"))


def _look(cfg: SecondConfig, rng, xx, yy) -> dict:
    """The camera and light of the pair: on axis and clean, or the realistic set."""
    h, w = cfg.height, cfg.width
    if not cfg.realistic:
        return {"light": np.array([0.0, 0.0, 1.0]), "blur": 0.5}
    off, az = math.radians(float(rng.uniform(2, 6))), float(rng.normal(-math.pi / 2, 0.5))  # mostly above
    off = off if cfg.has("flash") else 0.0
    light = np.array([math.sin(off) * math.cos(az), math.sin(off) * math.sin(az), math.cos(off)])
    r2 = ((xx - w / 2) ** 2 + (yy - h / 2) ** 2) / (0.5 * max(h, w)) ** 2
    falloff = (1.0 / (1.0 + rng.uniform(0.05, 0.2) * r2)) * np.cos(np.arctan(0.35 * np.sqrt(r2))) ** 4
    return {"light": light, "blur": float(rng.uniform(0.4, 0.8)), "spec": float(rng.uniform(0.02, 0.05)),
            "shine": float(rng.uniform(20, 60)), "falloff": falloff.astype(np.float32),
            "shot": float(rng.uniform(2e-5, 6e-5)), "read": float(rng.uniform(1e-3, 2e-3)),
            "jpeg": int(rng.integers(85, 93))}  # fmt: skip


class _Motion:
    """Neutral (skin) point -> expression pixel: a long-wave non-rigid displacement, then a small
    similarity; and its inverse by fixed-point iteration."""

    def __init__(self, cfg: SecondConfig, rng):
        self.c = np.array([cfg.width / 2, cfg.height / 2])
        a = math.radians(float(rng.uniform(0.3, 1.5))) * rng.choice([-1, 1])
        s = 1 + float(rng.uniform(-0.015, 0.015))
        self.m = s * np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        self.t = rng.uniform(-8, 8, 2)
        self.waves = [(rng.uniform(1, 2.5, 2) * rng.choice([-1, 1], 2), rng.uniform(0, math.pi), rng.uniform(200, 450),
                       rng.uniform(0, 6.3)) for _ in range(2)]  # fmt: skip

    def _wobble(self, p):
        d = np.zeros_like(p)
        for amp, t, lam, ph in self.waves:
            d += amp * np.sin(2 * math.pi * (p[:, :1] * math.cos(t) + p[:, 1:] * math.sin(t)) / lam + ph)
        return d

    def __call__(self, p):
        q = p + self._wobble(p)
        return (q - self.c) @ self.m.T + self.c + self.t

    def inverse(self, q):
        r = (q - self.c - self.t) @ np.linalg.inv(self.m).T + self.c
        p = r.copy()
        for _ in range(4):
            p = r - self._wobble(p)
        return p


def render_second(cfg: SecondConfig = SecondConfig()) -> SecondPair:
    """Render one pair of the second ground truth."""
    if cfg.family not in FAMILIES:
        raise ValueError(f"unknown family {cfg.family!r} (use one of: {', '.join(FAMILIES)})")
    rng = np.random.default_rng([cfg.seed, 38])
    h, w, m = cfg.height, cfg.width, 48
    yy, xx = np.mgrid[-m : h + m, -m : w + m].astype(np.float64)  # the skin, with a margin
    base = _base(cfg, rng, xx, yy)
    relief = _fine_relief(base.shape, rng)
    albedo = _albedo(base.shape, rng)
    oil = np.clip(0.8 + _smooth_noise(rng, base.shape, 60, 0.4), 0.2, 1.6).astype(np.float32)
    detail = np.zeros_like(xx)
    cheek = np.zeros_like(xx)
    if cfg.family == "folds":
        detail = _fold_field(cfg, rng, xx, yy)
        cx, cy = rng.uniform(0.2, 0.8) * w, rng.uniform(0.2, 0.8) * h
        sig = float(rng.uniform(60, 100))
        rise = math.tan(math.radians(float(rng.uniform(3, 6)))) * sig / math.exp(-0.5)
        cheek = rise * np.exp(-0.5 * ((xx - cx) ** 2 + (yy - cy) ** 2) / sig**2)
    elif cfg.family != "flat":
        detail = _crease_field(cfg, rng, xx, yy)
    fy, fx = np.mgrid[0:h, 0:w].astype(np.float64)
    look = _look(cfg, rng, fx, fy)
    motion = _Motion(cfg, rng)
    static = (base + relief).astype(np.float32)
    # neutral: skin coordinates are the pixels
    crop = (slice(m, m + h), slice(m, m + w))
    neutral = _camera(_shade(static[crop], albedo[crop], oil[crop], cfg, look), cfg, rng, look, 1.0)
    # expression: each pixel sees the skin point the motion brought there
    src = motion.inverse(np.stack([fx.ravel(), fy.ravel()], axis=1))
    mx, my = (src[:, 0].reshape(h, w) + m).astype(np.float32), (src[:, 1].reshape(h, w) + m).astype(np.float32)
    full = (static + detail + cheek).astype(np.float32)

    def at(tex):
        return cv2.remap(tex, mx, my, cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)

    exposure = 1 + float(rng.uniform(0.05, 0.2)) * rng.choice([-1, 1]) if cfg.realistic else 1.0
    exposure = exposure if cfg.has("exposure") else 1.0
    expression = _camera(_shade(at(full), at(albedo), at(oil), cfg, look), cfg, rng, look, exposure)
    gy, gx = 6, 8
    grid = np.stack(np.meshgrid(np.linspace(0.05 * w, 0.95 * w, gx), np.linspace(0.05 * h, 0.95 * h, gy)), -1)
    lm = grid.reshape(-1, 2) + rng.uniform(-0.02, 0.02, (gx * gy, 2)) * np.array([w, h])
    jitter = float(rng.uniform(0.5, 1.0))
    lm_n = lm + rng.normal(0, jitter / math.sqrt(2), lm.shape)
    lm_e = motion(lm) + rng.normal(0, jitter / math.sqrt(2), lm.shape)
    lx, ly, lz = (float(v) for v in look["light"])  # (camera frame, y down)
    flash = (math.degrees(math.atan2(lx, lz)), math.degrees(math.atan2(-ly, lz)))
    return SecondPair(neutral, expression, lm_n, lm_e, _normals(detail[crop]), cfg, _normals(base[crop]), flash)
