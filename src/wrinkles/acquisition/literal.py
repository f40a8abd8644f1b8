"""Section 3.1 of the paper as it is written: the literal method.

One blur, the tilt from the ratio (Eq. 2) and the azimuth from the same ratio's gradient (Eq. 3).
The robust method (:mod:`.robust`) is measured against it.
"""

from __future__ import annotations

import numpy as np

from .normals import SIGNS, normals_from_ratio
from .ratio import CleanRatio, blur, normalised, ratio_image, spread


def literal_normals(
    y_neutral: np.ndarray,
    y_expression: np.ndarray,
    valid: np.ndarray,
    mask: np.ndarray,
    nz: float | np.ndarray,
    *,
    sigma: float,
    sign: str = "valley",
    normalize: bool = True,
) -> tuple[np.ndarray, CleanRatio]:
    """Wrinkle normals from the two registered luminances, as section 3.1 writes it.

    Parameters
    ----------
    y_neutral, y_expression : (H, W) float32
        Linear luminances, the expression's registered onto the neutral.
    valid : (H, W) bool
        Where the registration lands inside the expression photo (elsewhere the ratio is 1).
    mask : (H, W) float32
        Where details are kept, 0..1.
    nz : float or (H, W) float32
        The neutral normal's z (Eq. 2).
    sigma : float
        The ratio's blur (px, round) before the tilt.
    sign : {"valley", "bulge"}
        Eq. 3's ``s``: valleys tilt toward the darker side.
    normalize : bool
        Divide the ratio by its median over the mask first (an exposure change between the shots).

    Returns
    -------
    normals : (H, W, 3) float32
        Unit normals, OpenGL tangent frame.
    ratio : CleanRatio
        The blurred ratio the tilt was read from, its noise and median.
    """
    ratio = ratio_image(y_expression, y_neutral, valid)  # Eq. 1
    ratio, median, _ = normalised(ratio, mask, normalize)
    tilt = blur(ratio, sigma)
    normals = normals_from_ratio(tilt, None, nz=nz, sign=SIGNS[sign], gradient_floor=1e-6, mask=mask)  # Eq. 2, 3
    return normals, CleanRatio(tilt, 1.4826 * spread(tilt, mask), median, {})
