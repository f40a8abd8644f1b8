"""Writing frames to an H.264 MP4 with the ffmpeg that imageio-ffmpeg ships."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..errors import WrinklesError


def write_mp4(
    path: str | os.PathLike, frames: Iterable[np.ndarray], fps: int, size: tuple[int, int], quality: float = 7.0
) -> Path:
    """Encode ``(H, W, 3)`` uint8 frames; written to a temporary file, then renamed.

    Parameters
    ----------
    path : str or path
        The ``.mp4`` (H.264, libx264).
    frames : iterable of (H, W, 3) uint8
        The pictures, top row first.
    fps : int
        Frames per second.
    size : (int, int)
        ``(W, H)`` of every frame.
    quality : float
        imageio-ffmpeg's, 1 to 10 (libx264's constant rate factor ``51 (1 - quality / 10)``: 7 is 15,
        9 is 5).

    Returns
    -------
    Path
    """
    try:
        import imageio_ffmpeg
    except ImportError:
        raise WrinklesError("imageio-ffmpeg is not installed; it is needed for .mp4 output") from None
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".mp4", dir=path.parent)
    os.close(fd)
    try:
        writer = imageio_ffmpeg.write_frames(
            tmp,
            size,
            fps=fps,
            codec="libx264",
            pix_fmt_out="yuv420p",
            quality=quality,
            macro_block_size=8,
            ffmpeg_log_level="error",
        )
        writer.send(None)
        for f in frames:
            writer.send(np.ascontiguousarray(f))
        writer.close()
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path
