"""Normal-map PNGs, 8 or 16 bits, OpenGL (default) or DirectX convention."""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from ..choices import BIT_DEPTHS
from ..conventions import check_convention, decode_normals, encode_normals
from ..errors import WrinklesError
from .atomic import atomic_write_bytes
from .images import _open, encode_png


def quantize_normals(normals: np.ndarray, convention: str = "opengl", bit_depth: int = 8) -> np.ndarray:
    """Unit normals ``(H, W, 3)`` float to RGB code values (uint8 or uint16)."""
    if bit_depth not in BIT_DEPTHS:
        raise WrinklesError(f"bit depth {bit_depth} is not supported (use 8 or 16)")
    check_convention(convention)
    n = np.asarray(normals, dtype=np.float32)
    if convention == "opengl" and bit_depth == 8:
        # Fast path for large maps: (n + 1) / 2 * 255, rounded and saturated, in one OpenCV pass.
        return cv2.convertScaleAbs(n, alpha=127.5, beta=127.5)
    top = float(2**bit_depth - 1)
    enc = encode_normals(n, convention)
    return (enc * top + 0.5).astype(np.uint8 if bit_depth == 8 else np.uint16)


def encode_normal_map(normals: np.ndarray, convention: str = "opengl", bit_depth: int = 8) -> bytes:
    """PNG bytes of a normal map."""
    return encode_png(quantize_normals(normals, convention, bit_depth))


def write_normal_map(
    path: str | os.PathLike, normals: np.ndarray, convention: str = "opengl", bit_depth: int = 8
) -> Path:
    """Write unit normals ``(H, W, 3)`` as a PNG normal map, atomically.

    Parameters
    ----------
    path : str or path
        The PNG to write.
    normals : (H, W, 3) float
        Unit normals in the OpenGL tangent frame.
    convention : {"opengl", "directx"}
        The file's (DirectX flips +Y).
    bit_depth : {8, 16}
        Bits per channel.

    Returns
    -------
    Path
    """
    return atomic_write_bytes(path, encode_normal_map(normals, convention, bit_depth))


def _rgb_codes(arr, label: str, max_size: int | None) -> np.ndarray:
    """A decoded map (OpenCV's BGR order) as RGB in [0, 1], float32, shrunk to ``max_size`` first
    (area average of its integer codes, so a huge map never fills memory as floats)."""
    if arr is None or arr.ndim != 3 or arr.shape[2] < 3:
        raise WrinklesError(f"{label} is not an RGB image")
    arr = cv2.cvtColor(np.ascontiguousarray(arr[..., :3]), cv2.COLOR_BGR2RGB)
    h, w = arr.shape[:2]
    if max_size is not None and max(h, w) > max_size:
        s = max_size / max(h, w)
        arr = cv2.resize(arr, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA)
    top = 65535.0 if arr.dtype == np.uint16 else 255.0
    return arr.astype(np.float32) * np.float32(1.0 / top)


def read_normal_map_codes(path: str | os.PathLike, max_size: int | None = None) -> np.ndarray:
    """A normal-map image's colours as vectors ``2 * rgb - 1`` (not normalised), ``(H, W, 3)`` float32.

    ``max_size``: a map wider or taller is shrunk (area average of its codes) before it is turned
    into floats, so a huge map never fills memory.
    """
    path = Path(path)
    _open(path, "normal map", decode=False)  # the checks, from the header
    arr = cv2.imdecode(np.fromfile(path, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if arr is None:
        _open(path, "normal map")  # names a truncated or corrupt file
    return _rgb_codes(arr, f"normal map {str(path)!r}", max_size) * np.float32(2.0) - 1.0


def read_normal_map_bytes(data: bytes, label: str, max_size: int | None = None) -> np.ndarray:
    """A normal map from PNG (or JPEG) bytes, as unit normals ``(H, W, 3)`` in the OpenGL frame."""
    from .images import open_image

    open_image(data, label, decode=False)  # the pixel limit, from the header
    arr = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    return decode_normals(_rgb_codes(arr, label, max_size), "opengl")


def read_normal_map(path: str | os.PathLike, convention: str = "opengl", max_size: int | None = None) -> np.ndarray:
    """Read a PNG normal map as unit normals ``(H, W, 3)`` float32 in the OpenGL frame
    (shrunk to ``max_size`` on its long side first when it is larger).

    Parameters
    ----------
    path : str or path
        An RGB PNG, ``rgb = (n + 1) / 2``, 8 or 16 bit.
    convention : {"opengl", "directx"}
        The file's: DirectX files (+Y down) are turned to OpenGL's frame.
    max_size : int, optional
        The long side's limit, in pixels.

    Returns
    -------
    (H, W, 3) float32
        Unit normals.
    """
    return decode_normals((read_normal_map_codes(path, max_size) + 1.0) * 0.5, convention)
