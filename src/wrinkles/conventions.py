"""The one place for the project's conventions.

Convention
----------
- Image coordinates: ``x`` = column (right), ``y`` = row (down), pixel centres at integers, the
  origin at the centre of the top-left pixel. Point arrays are ``(N, 2)`` of ``(x, y)``.
- Coordinate maps go **output -> input**: a map takes output pixel positions and returns where to
  sample the input (scikit-image's ``inverse_map``).
- Tangent-space normals: glTF / OpenGL frame, ``+X`` = image right (texture U), ``+Y`` = image
  **up** (texture V), ``+Z`` = out of the surface toward the camera. Encoded as
  ``rgb = (n + 1) / 2``. DirectX maps flip ``Y``; they are an output option, never the default.
  Image-space gradients (y down) become normal-frame vectors with :func:`image_to_normal_frame`.
- Photos are sRGB-encoded unless the user says they are linear; light arithmetic happens in linear
  light. Luminance uses the Rec. 709 / sRGB primaries.
"""

from __future__ import annotations

import numpy as np

from .choices import CONVENTIONS

FLAT_NORMAL = np.array([0.0, 0.0, 1.0], dtype=np.float32)
# Rec. 709 luminance weights of linear R, G, B.
LUMA_WEIGHTS = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)


def srgb_to_linear(v: np.ndarray) -> np.ndarray:
    """Decode sRGB values in [0, 1] to linear light (IEC 61966-2-1)."""
    v = np.asarray(v, dtype=np.float32)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(v: np.ndarray) -> np.ndarray:
    """Encode linear light in [0, 1] as sRGB values in [0, 1]."""
    v = np.clip(np.asarray(v, dtype=np.float32), 0.0, 1.0)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * v ** (1 / 2.4) - 0.055).astype(np.float32)


def decode_table(bits: int, linear: bool) -> np.ndarray:
    """Lookup table from integer code values of ``bits`` depth to linear light, float32."""
    codes = np.arange(2**bits, dtype=np.float32) / float(2**bits - 1)
    return codes if linear else srgb_to_linear(codes)


def image_to_normal_frame(dx: np.ndarray, dy_down: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Turn an image-space vector (x right, y down) into the normal frame (x right, y up)."""
    return dx, -dy_down


def check_convention(convention: str) -> str:
    """The convention name if it is one of :data:`CONVENTIONS`, else a :class:`WrinklesError`."""
    if convention not in CONVENTIONS:
        from .errors import WrinklesError

        raise WrinklesError(f"unknown normal-map convention {convention!r} (use one of: {', '.join(CONVENTIONS)})")
    return convention


def encode_normals(normals: np.ndarray, convention: str = "opengl") -> np.ndarray:
    """Unit normals ``(..., 3)`` to colour values in [0, 1]: ``(n + 1) / 2``, Y flipped for DirectX."""
    check_convention(convention)
    n = np.asarray(normals, dtype=np.float32)
    if convention == "directx":
        n = n * np.array([1.0, -1.0, 1.0], dtype=np.float32)
    return np.clip((n + 1.0) * 0.5, 0.0, 1.0)


def decode_normals(rgb: np.ndarray, convention: str = "opengl") -> np.ndarray:
    """Colour values in [0, 1] ``(..., 3)`` to unit normals (flat where the colour decodes to zero)."""
    check_convention(convention)
    n = np.asarray(rgb, dtype=np.float32) * 2.0 - 1.0
    if convention == "directx":
        n = n * np.array([1.0, -1.0, 1.0], dtype=np.float32)
    return normalize(n)


def normalize(v: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Unit vectors along the last axis; zero vectors become the flat normal ``(0, 0, 1)``."""
    v = np.asarray(v, dtype=np.float32)
    length = np.sqrt(np.sum(v * v, axis=-1, keepdims=True))
    out = v / np.maximum(length, eps)
    zero = length[..., 0] <= eps
    if np.any(zero):
        out[zero] = FLAT_NORMAL
    return out
