"""Linear luminance less the specular reflection: the split both methods may use, and the finer
estimate the robust method applies inside the valleys.

The flash's white specular is split from the skin's colour per pixel (dichromatic reflection,
:mod:`.ratio`), smoothed, and taken off each photo's luminance before the ratio (Eq. 1).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..warp import warp_image
from .inputs import Inputs
from .params import RobustParams
from .ratio import blur as _blur
from .ratio import luminance, ratio_image, remove_specular, skin_colour, specular_estimates
from .registration import Registration


class Luminances(NamedTuple):
    """What :func:`luminances` returns: the two photos' linear luminances (less each one's specular
    estimate, clipped at 0, when split), the skin colour the split used and the two estimates as
    they are, not clipped (None: not split)."""

    neutral: np.ndarray
    expression: np.ndarray
    colour: np.ndarray | None = None
    specular: tuple[np.ndarray, np.ndarray] | None = None


def luminances(
    neutral: np.ndarray,
    expression: np.ndarray,
    mask: np.ndarray,
    specular: bool,
    linear: bool,
    scales: tuple[float, float] = (1.0, 1.0),
    *,
    sigma: float,
) -> Luminances:
    """Linear luminance of both photos, less the specular part when asked (and both are colour).

    ``scales``: each photo's face size over the reference's
    (:func:`~wrinkles.acquisition.multiscale.scale_of`); the specular estimate's blur ``sigma``
    (``RobustParams.specular_sigma``) is multiplied by it.
    """
    y_n, y_e = luminance(neutral, linear), luminance(expression, linear)
    if not (specular and neutral.ndim == 3 and expression.ndim == 3):
        return Luminances(y_n, y_e)
    colour = skin_colour(neutral, mask, linear)
    raw = []
    for y, img, k in ((y_n, neutral, scales[0]), (y_e, expression, scales[1])):
        clipped, spec = specular_estimates(img, colour, linear, sigma=sigma * k)
        np.subtract(y, clipped, out=y)
        np.maximum(y, 0.0, out=y)
        raw.append(spec)
    return Luminances(y_n, y_e, colour, (raw[0], raw[1]))  # type: ignore[arg-type]


def registered_luminance(y: np.ndarray, reg: Registration, cubic: bool) -> np.ndarray:
    """A luminance registered onto the neutral (:func:`wrinkles.warp.warp_image`); bicubic
    (``cubic``) kept at 0 or more, since it overshoots beside a dark edge."""
    out = warp_image(y, reg.map_x, reg.map_y, cubic=cubic)
    return np.maximum(out, np.float32(0.0), out=out) if cubic else out


def fine_specular(
    inputs: Inputs,
    reg: Registration,
    colour: np.ndarray,
    linear: bool,
    raw: np.ndarray,
    scales: tuple[float, float],
    blur: float,
    params: RobustParams,
) -> np.ndarray:
    """The factor that takes the specular of a valley's walls off the ratio ``raw``.

    ``raw`` is Eq. 1 on the luminances less the specular at ``params.specular_sigma``; the factor
    is the ratio of the luminances less the specular estimated at ``params.specular_fine_sigma``
    (times each photo's ``scales``) over ``raw``, blurred by ``blur`` (the tilt's blur), and at
    least 1: a crease's walls only lose the highlight the skin around them keeps, so the finer
    estimate only ever brightens the ratio there. It is noisier (JPEG keeps colour at half
    resolution), so :func:`robust_ratio` applies it inside the detected valleys only.
    (H, W) float32, 1 where the warp left the photo.
    """
    f_n = remove_specular(inputs.neutral, colour, linear, params.specular_fine_sigma * scales[0])
    f_e = remove_specular(inputs.expression, colour, linear, params.specular_fine_sigma * scales[1])
    fine = ratio_image(registered_luminance(f_e, reg, params.cubic_warp), f_n, reg.valid)
    del f_n, f_e
    fine /= np.maximum(raw, np.float32(1e-3))
    fine = _blur(fine, blur)
    return np.maximum(fine, np.float32(1.0), out=fine)
