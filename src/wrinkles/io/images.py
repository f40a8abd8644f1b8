"""Reading photos and greyscale images; writing PNGs.

Convention: arrays are ``(H, W)`` or ``(H, W, 3)`` in RGB order (never BGR outside this module),
row 0 at the top. Photos are returned as stored (uint8 or uint16 code values, usually sRGB).
"""

from __future__ import annotations

import io
import os
import warnings
from pathlib import Path

import cv2
import numpy as np
from PIL import Image, ImageOps, UnidentifiedImageError

from ..errors import WrinklesError
from ..limits import MAX_IMAGE_PIXELS
from .atomic import atomic_write_bytes

PNG_COMPRESSION = 1  # zlib level: large maps encode several times faster than at 6, ~10 % larger.


def open_image(source, label: str, decode: bool = True) -> Image.Image:
    """A decoded Pillow image from a file object or bytes, its pixel count checked from the header
    against :data:`~wrinkles.limits.MAX_IMAGE_PIXELS` before anything is decoded (``decode=False``:
    the header alone, for a caller that decodes with OpenCV).

    Parameters
    ----------
    source : file object or bytes
        The encoded image.
    label : str
        How an error names it.
    decode : bool
        Decode the pixels (else the header alone is read).

    Returns
    -------
    PIL.Image.Image
    """
    if isinstance(source, (bytes, bytearray, memoryview)):
        source = io.BytesIO(source)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)  # our own limit below
            saved, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None
            try:
                im = Image.open(source)
            finally:
                Image.MAX_IMAGE_PIXELS = saved
        if im.width * im.height > MAX_IMAGE_PIXELS:
            raise WrinklesError(
                f"{label} is {im.width}x{im.height} pixels, over the limit of {MAX_IMAGE_PIXELS} (MAX_IMAGE_PIXELS)"
            )
        if decode:
            im.load()
        elif im.format == "PNG":
            _verify_png(source)
    except UnidentifiedImageError:
        raise WrinklesError(f"{label} is not an image (format not recognised)") from None
    except (OSError, SyntaxError, ValueError, Image.DecompressionBombError) as e:
        if isinstance(e, WrinklesError):
            raise
        raise WrinklesError(f"{label} is truncated or corrupt ({str(e)[:80]})") from None
    if im.width < 1 or im.height < 1:
        raise WrinklesError(f"{label} has no pixels")
    return im


def _verify_png(source) -> None:
    """Walk a PNG's chunks to its end, checking their CRCs, without decoding the pixels: a truncated or
    damaged file is refused here, before OpenCV's libpng would print its own complaint to stderr."""
    pos = source.tell()
    source.seek(0)
    try:
        with Image.open(source) as check:
            check.verify()
    finally:
        source.seek(pos)


def image_size(path: str | os.PathLike) -> tuple[int, int]:
    """An image file's ``(W, H)`` from its header alone."""
    with Image.open(path) as im:
        return im.width, im.height


def _open(path: str | os.PathLike, what: str, decode: bool = True) -> Image.Image:
    path = Path(path)
    if not path.exists():
        raise WrinklesError(f"{what} {str(path)!r}: no such file")
    if path.is_dir():
        raise WrinklesError(f"{what} {str(path)!r} is a folder, not an image")
    if path.stat().st_size == 0:
        raise WrinklesError(f"{what} {str(path)!r} is empty")
    with open(path, "rb") as f:
        return open_image(f, f"{what} {str(path)!r}", decode)


def read_image(path: str | os.PathLike, *, what: str = "image") -> np.ndarray:
    """Read a photo as ``(H, W, 3)`` RGB or ``(H, W)`` grey, uint8 or uint16.

    The EXIF orientation is applied, so the array is upright as viewers show it (landmarks clicked
    in a viewer are in that frame). Alpha is dropped.

    Parameters
    ----------
    path : str or path
        JPEG, PNG (8 or 16 bit), TIFF, ...
    what : str
        How an error names the file.

    Returns
    -------
    (H, W, 3) or (H, W) uint8 or uint16

    Raises
    ------
    WrinklesError
        A missing, empty, truncated or non-image file, or one over the pixel limit.
    """
    head = _open(path, what, decode=False)
    if head.format == "JPEG" and head.mode in ("L", "RGB"):
        arr = _jpeg(path, grey=head.mode == "L")
        if arr is not None:
            return arr
    im = _open(path, what)
    if im.format in ("PNG", "TIFF"):
        # Pillow reduces 16-bit colour to 8 bits; OpenCV keeps it (these formats carry no EXIF turn)
        arr = cv2.imdecode(np.fromfile(path, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
        if arr is not None and arr.dtype == np.uint16 and arr.ndim == 3:
            return np.ascontiguousarray(cv2.cvtColor(arr[..., :3], cv2.COLOR_BGR2RGB))
    im = ImageOps.exif_transpose(im)
    if im.mode in ("L", "RGB"):
        pass
    elif im.mode in ("I;16", "I;16B", "I;16L"):
        return np.asarray(im, dtype=np.uint16)
    elif im.mode in ("I", "F"):
        arr = np.asarray(im)
        return np.clip(arr, 0, 65535).astype(np.uint16)
    elif im.mode in ("LA", "La"):
        im = im.convert("L")
    else:
        im = im.convert("RGB")
    return np.asarray(im)


def _jpeg(path, grey: bool) -> np.ndarray | None:
    """A whole JPEG decoded by OpenCV (twice Pillow's speed, the same pixels; it turns the image by
    its EXIF orientation as :func:`PIL.ImageOps.exif_transpose` does), or None for Pillow to read:
    a file that does not end with its end-of-image marker (truncated: OpenCV would fill the rest in
    grey, where Pillow refuses it) or that OpenCV cannot decode."""
    data = np.fromfile(path, dtype=np.uint8)
    if len(data) < 4 or data[-2] != 0xFF or data[-1] != 0xD9:
        return None
    arr = cv2.imdecode(data, cv2.IMREAD_GRAYSCALE if grey else cv2.IMREAD_COLOR)
    if arr is None:
        return None
    return arr if grey else cv2.cvtColor(arr, cv2.COLOR_BGR2RGB)


def read_grey(path: str | os.PathLike, *, what: str = "image") -> np.ndarray:
    """Read a greyscale image (a mask, an N_z map) as float32 in [0, 1], ``(H, W)``.

    Parameters
    ----------
    path : str or path
        A grey or colour image (colour: its mean), 8 or 16 bit.
    what : str
        How an error names the file.

    Returns
    -------
    (H, W) float32
        Values in [0, 1].
    """
    path = Path(path)
    _open(path, what, decode=False)  # the checks and messages, from the header
    arr = cv2.imdecode(np.fromfile(path, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if arr is None:
        arr = read_image(path, what=what)  # Pillow's formats, or its message for a broken file
    if arr.ndim == 3:
        if arr.shape[2] == 4:
            arr = arr[..., :3]
        arr = arr.mean(axis=2) if arr.shape[2] == 3 else arr[..., 0]
        scale = 65535.0 if arr.max() > 255 else 255.0
        return (arr / scale).astype(np.float32)
    if arr.dtype == np.uint16:
        return arr.astype(np.float32) / 65535.0
    if arr.dtype == np.uint8:
        return arr.astype(np.float32) / 255.0
    return np.clip(arr.astype(np.float32), 0.0, 1.0)


def encode_png(image: np.ndarray, compression: int = PNG_COMPRESSION) -> bytes:
    """PNG bytes of an RGB ``(H, W, 3)``, RGBA ``(H, W, 4)`` or grey ``(H, W)`` uint8 / uint16 array."""
    image = np.asarray(image)
    if image.dtype not in (np.uint8, np.uint16):
        raise TypeError(f"encode_png needs uint8 or uint16, got {image.dtype}")
    if image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_RGB2BGR if image.shape[2] == 3 else cv2.COLOR_RGBA2BGRA)
    ok, buf = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, int(compression)])
    if not ok:
        raise OSError("PNG encoding failed")
    return buf.tobytes()


def write_png(path: str | os.PathLike, image: np.ndarray, compression: int = PNG_COMPRESSION) -> Path:
    """Write a PNG atomically (temporary file, then rename).

    Parameters
    ----------
    path : str or path
        The PNG to write.
    image : (H, W), (H, W, 3) or (H, W, 4) uint8 or uint16
        RGB(A) or grey.
    compression : int
        zlib level, 0 to 9.

    Returns
    -------
    Path
    """
    return atomic_write_bytes(path, encode_png(image, compression))


def to_uint8(image: np.ndarray) -> np.ndarray:
    """A float image in [0, 1] (or uint8 / uint16) as uint8, rounded.

    Parameters
    ----------
    image : array
        Floats in [0, 1] (clipped), or uint8 (as is), or uint16 (its high byte).

    Returns
    -------
    array of uint8, the same shape
    """
    image = np.asarray(image)
    if image.dtype == np.uint8:
        return image
    if image.dtype == np.uint16:
        return (image >> 8).astype(np.uint8)
    return np.clip(image * 255.0 + 0.5, 0, 255).astype(np.uint8)
