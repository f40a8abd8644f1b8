"""Ground-truth photo pairs: a skin patch under a camera flash, neutral and with creases.

The generator renders what the acquisition assumes and what real photos add to it: a Lambertian
skin patch with an albedo texture and pores that do not change between the shots, creases (smooth
valleys) that appear in the expression shot, and a smooth head motion between the shots. The
"realistic" setting adds JPEG compression, sensor noise, an exposure change, a flash slightly off
the lens axis and some specular reflection. The true crease normals come with it.

Convention: skin coordinates are the neutral photo's pixels. ``true_map`` sends a neutral pixel to
where the same skin point lies in the expression photo (what registration must recover). Normals
are in the OpenGL tangent frame (x right, y up, z toward the camera).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass, field, replace

import cv2
import numpy as np
from PIL import Image

from ..conventions import linear_to_srgb, normalize


@dataclass(frozen=True)
class Crease:
    """One valley: centre ``(x, y)``, direction angle (degrees, 0 = along x), half length, half-width
    (pixels: a Gaussian's sigma, or where the other profiles' walls end), largest wall slope (degrees),
    bend (1/pixels) and cross-section ``profile`` (:data:`PROFILES`)."""

    centre: tuple[float, float]
    angle_deg: float
    half_length: float
    width: float
    slope_deg: float
    bend: float = 0.0
    profile: str = "gaussian"


def _smoothstep(t: np.ndarray) -> np.ndarray:
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


# Cross-sections of a crease, ``(u) -> depth in [0, 1]`` with ``u = across / width``, and the largest
# slope of each (per unit of u), so every profile's steepest wall is the crease's ``slope_deg``.
PROFILES = {
    "gaussian": (lambda u: np.exp(-0.5 * u**2), math.exp(-0.5)),  # smooth bottom and edges
    "v": (lambda u: np.clip(1.0 - np.abs(u), 0.0, None), 1.0),  # sharp bottom, sharp edges
    "flat-u": (lambda u: 1.0 - _smoothstep(np.abs(u) - 0.5), 1.5),  # a flat floor |u| < 0.5, smooth walls
    "sharp-quadratic": (lambda u: np.clip(1.0 - np.abs(u), 0.0, None) ** 2, 2.0),  # a cusp at the bottom
}


@dataclass(frozen=True)
class SkinConfig:
    """The parameters of one synthetic flash photo pair (size, creases, motion, camera effects)."""

    height: int = 384
    width: int = 512
    seed: int = 0
    creases: tuple[Crease, ...] | None = None  # None: random forehead-like lines
    n_creases: int = 6
    crease_width: tuple[float, float] = (2.5, 5.0)
    crease_slope_deg: tuple[float, float] = (15.0, 35.0)
    profile: str = "gaussian"  # a key of PROFILES, or "mixed": each crease one of them at random
    spacing: float | None = None  # pixels between neighbouring creases (None: spread over the patch)
    base_slope_deg: float = 0.0  # a face's large-scale shape: a dome this steep at the patch's edge
    undulation: float = 2.0  # the skin's gentle undulation under the creases: its height's scale (0: none)
    pore_density: float = 0.004  # pores per pixel
    pore_width: tuple[float, float] = (0.8, 1.6)
    pore_slope_deg: float = 12.0
    # head motion between the shots
    rotation_deg: float = 1.5
    scale: float = 1.012
    shift: tuple[float, float] = (6.3, -4.1)
    wobble: float = 1.5  # pixels of smooth non-rigid motion
    # the realistic additions (all off for a clean pair)
    exposure: float = 1.0  # expression / neutral exposure
    flash_offset_deg: float = 0.0
    specular: float = 0.0
    noise: float = 0.0  # sensor noise, standard deviation in linear light
    jpeg_quality: int | None = None
    landmark_grid: tuple[int, int] = (6, 8)
    lens_blur: float = 0.5

    def flash_light(self) -> np.ndarray:
        """The flash's unit direction (camera frame, y down): ``flash_offset_deg`` off the axis,
        mostly to the right and a little up."""
        a = math.radians(self.flash_offset_deg)
        light = np.array([math.sin(a), -0.3 * math.sin(a), math.cos(a)])
        return light / np.linalg.norm(light)

    @property
    def flash_offset(self) -> tuple[float, float]:
        """Where the flash is against the lens, degrees toward the image's right and top: what
        ``acquire``'s ``flash_offset`` takes."""
        lx, ly, lz = (float(v) for v in self.flash_light())
        return (math.degrees(math.atan2(lx, lz)), math.degrees(math.atan2(-ly, lz)))


CLEAN = SkinConfig()
REALISTIC = replace(SkinConfig(), exposure=0.82, flash_offset_deg=3.0, specular=0.05, noise=0.004, jpeg_quality=90)


@dataclass
class SkinPair:
    """A rendered pair and its ground truth."""

    neutral: np.ndarray  # (H, W, 3) uint8 sRGB
    expression: np.ndarray  # (H, W, 3) uint8 sRGB
    landmarks_neutral: np.ndarray  # (N, 2)
    landmarks_expression: np.ndarray  # (N, 2)
    true_normals: np.ndarray  # (H, W, 3) float32, crease normals in the neutral frame
    config: SkinConfig
    creases: tuple[Crease, ...] = field(default=())
    jpeg_neutral: bytes | None = None
    jpeg_expression: bytes | None = None
    # (H, W, 3) float32, the skin's large-scale shape (its undulation and dome, no pores) in the
    # neutral frame: what a user with a scan of the face could give acquire as its base normals
    base_normals: np.ndarray | None = field(default=None, repr=False)

    @property
    def tilt_deg(self) -> np.ndarray:
        """The true normal's tilt from the surface normal, in degrees, per pixel."""
        return np.degrees(np.arccos(np.clip(self.true_normals[..., 2], -1, 1)))

    def crease_pixels(self, min_tilt_deg: float = 3.0, border: int = 0) -> np.ndarray:
        """Pixels whose true tilt exceeds ``min_tilt_deg``, leaving out a ``border``."""
        m = self.tilt_deg > min_tilt_deg
        if border:
            m[:border], m[-border:], m[:, :border], m[:, -border:] = False, False, False, False
        return m

    def true_map(self, points: np.ndarray) -> np.ndarray:
        """The true registration: neutral pixel positions to where they are in the expression."""
        return _motion(self.config)(points)


def _motion(cfg: SkinConfig):
    h, w = cfg.height, cfg.width
    a = math.radians(cfg.rotation_deg)
    c = np.array([(w - 1) / 2, (h - 1) / 2])
    rot = cfg.scale * np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    shift = np.asarray(cfg.shift, dtype=np.float64)
    lx, ly = 0.9 * w, 0.8 * h

    def forward(p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, dtype=np.float64)
        q = (p - c) @ rot.T + c + shift
        wob = np.stack([np.sin(2 * np.pi * p[:, 1] / ly + 0.3), np.cos(2 * np.pi * p[:, 0] / lx + 1.1)], axis=1)
        return q + cfg.wobble * wob

    return forward


def _inverse_motion(cfg: SkinConfig, q: np.ndarray) -> np.ndarray:
    """Skin point seen at expression pixel ``q``: fixed-point inversion of the smooth motion."""
    fwd = _motion(cfg)
    p = q.copy()
    for _ in range(30):
        p = p - (fwd(p) - q) / cfg.scale
    return p


def random_creases(cfg: SkinConfig, rng: np.random.Generator) -> tuple[Crease, ...]:
    """Creases placed at random across the patch, as the config asks."""
    h, w = cfg.height, cfg.width
    out = []
    ys: np.ndarray
    if cfg.spacing is None:
        ys = np.linspace(0.22 * h, 0.78 * h, cfg.n_creases)
    else:  # a tight set in the middle
        ys = h / 2 + (np.arange(cfg.n_creases) - (cfg.n_creases - 1) / 2) * cfg.spacing
    names = sorted(PROFILES)
    for i, y in enumerate(ys):
        vertical = i % 3 == 2 and cfg.spacing is None
        profile = names[int(rng.integers(len(names)))] if cfg.profile == "mixed" else cfg.profile
        out.append(
            Crease(
                centre=(w * rng.uniform(0.4, 0.6), float(y + rng.uniform(-0.03, 0.03) * h * (cfg.spacing is None))),
                angle_deg=float(rng.uniform(60, 120) if vertical else rng.uniform(-20, 20) * (cfg.spacing is None)),
                half_length=float((0.15 if vertical else 0.3) * w * rng.uniform(0.8, 1.1)),
                width=float(rng.uniform(*cfg.crease_width)),
                slope_deg=float(rng.uniform(*cfg.crease_slope_deg)),
                bend=float(rng.uniform(-1, 1) / (2.0 * w)) * (cfg.spacing is None),
                profile=profile,
            )
        )
    return tuple(out)


def crease_height(creases, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Height (pixels, negative = valley) of the creases at skin points ``(x, y)``."""
    hgt = np.zeros(np.broadcast(x, y).shape, dtype=np.float64)
    for c in creases:
        t = math.radians(c.angle_deg)
        dx, dy = x - c.centre[0], y - c.centre[1]
        along = dx * math.cos(t) + dy * math.sin(t)
        across = -dx * math.sin(t) + dy * math.cos(t) - c.bend * along**2
        shape, steepest = PROFILES[c.profile]
        depth = math.tan(math.radians(c.slope_deg)) * c.width / steepest
        env = np.exp(-((along / c.half_length) ** 6))
        hgt -= depth * env * shape(across / c.width)
    return hgt


def _dome(cfg: SkinConfig, h: int, w: int, margin: int) -> np.ndarray:
    """The large-scale shape of a face under the patch: a paraboloid whose slope reaches
    ``base_slope_deg`` at the patch's half-width (zero for a flat patch)."""
    if cfg.base_slope_deg == 0:
        return np.zeros((h + 2 * margin, w + 2 * margin), np.float32)
    yy, xx = np.mgrid[-margin : h + margin, -margin : w + margin].astype(np.float64)
    r = w / 2
    k = math.tan(math.radians(cfg.base_slope_deg)) / (2 * r)
    return (-k * ((xx - (w - 1) / 2) ** 2 + (yy - (h - 1) / 2) ** 2)).astype(np.float32)


def _noise_texture(rng, h, w, scales, margin) -> np.ndarray:
    """Multi-scale value noise on a grid with a margin, zero mean, unit-ish amplitude."""
    hh, ww = h + 2 * margin, w + 2 * margin
    tex = np.zeros((hh, ww), dtype=np.float32)
    for s, amp in scales:
        g = rng.standard_normal((hh // s + 2, ww // s + 2)).astype(np.float32)
        tex += amp * cv2.resize(g, (ww, hh), interpolation=cv2.INTER_CUBIC)
    return tex


def _pore_texture(cfg: SkinConfig, rng, h, w, margin) -> np.ndarray:
    """Height of the pores (negative dimples) on the skin grid with a margin."""
    hh, ww = h + 2 * margin, w + 2 * margin
    n = int(cfg.pore_density * hh * ww)
    tex = np.zeros((hh, ww), dtype=np.float32)
    lo, hi = cfg.pore_width
    for sigma in np.linspace(lo, hi, 3):
        imp = np.zeros((hh, ww), dtype=np.float32)
        ys, xs = rng.integers(0, hh, n // 3), rng.integers(0, ww, n // 3)
        imp[ys, xs] = 1.0
        depth = math.tan(math.radians(cfg.pore_slope_deg)) * sigma * math.exp(0.5)
        # a unit impulse blurred by a Gaussian peaks at 1 / (2 pi sigma^2)
        tex -= depth * 2 * math.pi * sigma**2 * cv2.GaussianBlur(imp, (0, 0), sigma)
    return tex


def _shade(height: np.ndarray, albedo: np.ndarray, spec_map: np.ndarray, cfg: SkinConfig, flash: bool) -> np.ndarray:
    gy, gx = np.gradient(height)
    # camera frame, y down: the normal of z = h(x, y) is (-h_x, -h_y, 1)
    n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    light = cfg.flash_light() if flash else np.array([0.0, 0.0, 1.0])
    ndl = np.clip(n @ light, 0.0, None)
    img = albedo * ndl[..., None]
    if cfg.specular > 0:
        half = light + np.array([0.0, 0.0, 1.0])
        half /= np.linalg.norm(half)
        img = img + (cfg.specular * spec_map * np.clip(n @ half, 0, None) ** 40)[..., None]
    return img


def _camera(img: np.ndarray, cfg: SkinConfig, rng, exposure: float) -> tuple[np.ndarray, bytes | None]:
    img = img * exposure
    if cfg.lens_blur > 0:
        img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), cfg.lens_blur)
    if cfg.noise > 0:
        img = img + rng.normal(0.0, cfg.noise, img.shape) * np.sqrt(np.clip(img, 0, None) + 0.01) / 0.5
    code = (linear_to_srgb(np.clip(img, 0, 1)) * 255 + 0.5).astype(np.uint8)
    if cfg.jpeg_quality is None:
        return code, None
    buf = io.BytesIO()
    Image.fromarray(code).save(buf, "JPEG", quality=int(cfg.jpeg_quality))  # 4:2:0, as cameras do
    data = buf.getvalue()
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB")), data


def _normals_of(height: np.ndarray) -> np.ndarray:
    """Unit normals (normal frame, y up) of a height field in pixels."""
    gy, gx = np.gradient(np.asarray(height, dtype=np.float64))
    return normalize(np.stack([-gx, gy, np.ones_like(gx)], axis=-1).astype(np.float32))


def skin_textures(cfg: SkinConfig, rng, margin: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The skin on its grid with a margin: linear albedo ``(H', W', 3)``, height (pores and shape),
    the large-scale shape alone, and the specular strength; drawn from ``rng`` in a fixed order."""
    h, w = cfg.height, cfg.width
    tone = np.array([0.62, 0.36, 0.26], dtype=np.float32)  # linear skin colour
    var = _noise_texture(rng, h, w, [(32, 0.05), (8, 0.04), (2, 0.03)], margin)
    freckles = _noise_texture(rng, h, w, [(3, 1.0)], margin)
    var -= 0.15 * np.clip(freckles - 1.8, 0, None)
    albedo_tex = np.clip(tone[None, None] * (1.0 + var[..., None] * np.array([1.0, 1.2, 1.3], np.float32)), 0.02, 1)
    pores = _pore_texture(cfg, rng, h, w, margin)
    undulation = np.float32(cfg.undulation) * _noise_texture(rng, h, w, [(96, 1.0)], margin)
    shape = undulation + _dome(cfg, h, w, margin)  # the large-scale shape
    spec_tex = np.clip(0.5 + _noise_texture(rng, h, w, [(48, 0.6), (12, 0.3)], margin), 0, None)
    return albedo_tex, pores + shape, shape, spec_tex


def sample_texture(tex: np.ndarray, px: np.ndarray, py: np.ndarray, margin: int) -> np.ndarray:
    """``tex`` (on the skin grid with ``margin``) at skin points ``(px, py)``, cubic."""
    return cv2.remap(
        tex, (px + margin).astype(np.float32), (py + margin).astype(np.float32), cv2.INTER_CUBIC,
        borderMode=cv2.BORDER_REFLECT,
    )  # fmt: skip


def shade(height, albedo, spec_map, cfg: SkinConfig) -> np.ndarray:
    """The skin's linear radiance under the camera's flash (Lambertian, and the specular the config asks)."""
    return _shade(height, albedo, spec_map, cfg, flash=True)


def camera(img: np.ndarray, cfg: SkinConfig, rng, exposure: float = 1.0) -> np.ndarray:
    """Linear light to the camera's uint8 sRGB (lens blur, noise, JPEG where the config asks)."""
    return _camera(img, cfg, rng, exposure)[0]


def render_pair(cfg: SkinConfig = CLEAN) -> SkinPair:
    """Render a neutral / expression flash pair of a skin patch with its true crease normals."""
    rng = np.random.default_rng(cfg.seed)
    h, w = cfg.height, cfg.width
    creases = cfg.creases if cfg.creases is not None else random_creases(cfg, rng)
    margin = int(0.1 * max(h, w)) + 8

    albedo_tex, skin_height, shape, spec_tex = skin_textures(cfg, rng, margin)

    def sample(tex: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        return sample_texture(tex, px, py, margin)

    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    # neutral: skin coordinates are the pixels
    hn = skin_height[margin : margin + h, margin : margin + w].astype(np.float64)
    neutral_lin = _shade(
        hn,
        albedo_tex[margin : margin + h, margin : margin + w],
        spec_tex[margin : margin + h, margin : margin + w],
        cfg,
        flash=True,
    )
    # expression: each pixel sees the skin point the head motion brought there
    p = _inverse_motion(cfg, np.stack([xx.ravel(), yy.ravel()], axis=1))
    px, py = p[:, 0].reshape(h, w), p[:, 1].reshape(h, w)
    he = sample(skin_height, px, py).astype(np.float64) + crease_height(creases, px, py)
    expr_lin = _shade(he, sample(albedo_tex, px, py), sample(spec_tex, px, py), cfg, flash=True)

    neutral, jn = _camera(neutral_lin, cfg, rng, 1.0)
    expression, je = _camera(expr_lin, cfg, rng, cfg.exposure)

    hc = crease_height(creases, xx, yy)
    true_n = _normals_of(hc)
    base_n = _normals_of(shape[margin : margin + h, margin : margin + w])

    gy_n, gx_n = cfg.landmark_grid
    lx = np.linspace(0.04 * w, 0.96 * w, gx_n)
    ly = np.linspace(0.04 * h, 0.96 * h, gy_n)
    lm = np.stack(np.meshgrid(lx, ly), axis=-1).reshape(-1, 2)
    lm = lm + rng.uniform(-0.02, 0.02, lm.shape) * np.array([w, h])
    lm_e = _motion(cfg)(lm)
    return SkinPair(neutral, expression, lm, lm_e, true_n, cfg, tuple(creases), jn, je, base_n)
