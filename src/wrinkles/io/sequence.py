"""Reading image sequences: a video file (whatever the ffmpeg of ``imageio-ffmpeg`` reads: MP4, MOV,
AVI, WebM, ...) or a folder of frames sorted by name, one frame at a time (never all held).

Frames come as ``(H, W, 3)`` uint8 RGB, row 0 at the top, with a name: a folder's file stem, or a
video's frame number (``00007``).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import WrinklesError
from .images import image_size, read_image

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp", ".webp")


@dataclass
class Frame:
    """One frame of a sequence: its position, name and pixels (None: it could not be read, ``problem`` says why)."""

    index: int
    name: str
    image: np.ndarray | None
    problem: str | None = None


@dataclass
class Sequence:
    """A sequence opened and checked: its kind, frame size, frame count (a video's from its header,
    an estimate) and frame rate."""

    path: Path
    kind: str  # "video" or "frames"
    size: tuple[int, int]  # (W, H)
    count: int
    fps: float | None = None
    files: list[Path] = field(default_factory=list)

    def frames(self, step: int = 1) -> Iterator[Frame]:
        """Every ``step``-th frame, from frame 0, streamed."""
        if self.kind == "frames":
            for i in range(0, len(self.files), step):
                f = self.files[i]
                try:
                    img = _rgb(read_image(f, what=f"frame {f.name!r}"))
                except WrinklesError as e:
                    yield Frame(i, f.stem, None, str(e))
                    continue
                if (img.shape[1], img.shape[0]) != self.size:
                    yield Frame(
                        i,
                        f.stem,
                        None,
                        f"frame {f.name!r} is {img.shape[1]}x{img.shape[0]}, not {self.size[0]}x{self.size[1]}",
                    )
                    continue
                yield Frame(i, f.stem, img)
            return
        yield from _video_frames(self.path, self.size, step)


def _rgb(img: np.ndarray) -> np.ndarray:
    if img.dtype != np.uint8:
        img = (img.astype(np.float64) / 257.0 + 0.5).astype(np.uint8)
    return np.repeat(img[..., None], 3, axis=2) if img.ndim == 2 else img


def _video_frames(path: Path, size: tuple[int, int], step: int) -> Iterator[Frame]:
    import imageio_ffmpeg

    w, h = size
    reader = imageio_ffmpeg.read_frames(str(path), pix_fmt="rgb24")
    process = None
    try:
        next(reader)  # the header
        process = reader.gi_frame.f_locals.get("process") if reader.gi_frame else None
        for i, raw in enumerate(reader):
            if i % step:
                continue
            if len(raw) != w * h * 3:
                yield Frame(i, f"{i:05d}", None, f"frame {i} of {path.name!r} is cut short")
                continue
            yield Frame(i, f"{i:05d}", np.frombuffer(raw, np.uint8).reshape(h, w, 3))
    except (OSError, RuntimeError) as e:
        yield Frame(-1, "", None, f"{path.name!r} stopped decoding ({str(e).splitlines()[0][:80]})")
    finally:
        reader.close()
        _close_pipes(process)


def _close_pipes(process) -> None:
    """imageio-ffmpeg leaves an ffmpeg that ended by itself with its pipes open: close them."""
    for pipe in (getattr(process, "stdout", None), getattr(process, "stdin", None)):
        if pipe is not None and not pipe.closed:
            pipe.close()


def open_sequence(path: str | os.PathLike) -> Sequence:
    """Open a video or a folder of frames, checked: at least two frames, one size.

    Parameters
    ----------
    path : str or path
        A video file, or a folder of images (sorted by name).

    Returns
    -------
    Sequence

    Raises
    ------
    WrinklesError
        No such file, no frames, one frame, an unreadable video, frames of different sizes.
    """
    path = Path(path)
    if not path.exists():
        raise WrinklesError(f"sequence {str(path)!r}: no such file or folder")
    if path.is_dir():
        files = sorted(f for f in path.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES and f.is_file())
        if len(files) < 2:
            raise WrinklesError(
                f"sequence {str(path)!r} holds {'no frames' if not files else 'one frame'}; a curve needs two or more"
            )
        try:
            size = image_size(files[0])
        except Exception:
            raise WrinklesError(f"frame {files[0].name!r} of {str(path)!r} is not an image") from None
        for f in files[1:]:
            try:
                other = image_size(f)
            except Exception:
                continue  # a damaged frame: a warning when it is reached
            if other != size:
                raise WrinklesError(
                    f"sequence {str(path)!r}: frame {f.name!r} is {other[0]}x{other[1]}, frame {files[0].name!r} {size[0]}x{size[1]}"
                )
        return Sequence(path, "frames", size, len(files), None, files)
    return _open_video(path)


def _open_video(path: Path) -> Sequence:
    import imageio_ffmpeg

    if path.stat().st_size == 0:
        raise WrinklesError(f"video {str(path)!r} is empty")
    try:  # ffmpeg counts the frames in a process of its own: a file it cannot read leaves nothing open
        count, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    except (OSError, RuntimeError, ValueError) as e:
        why = str(e).strip().splitlines()[-1][:100] if str(e).strip() else "no stream"
        raise WrinklesError(f"video {str(path)!r} cannot be read ({why})") from None
    if count < 2:
        raise WrinklesError(
            f"video {str(path)!r} holds {'no frames' if count == 0 else 'one frame'}; a curve needs two or more"
        )
    reader = imageio_ffmpeg.read_frames(str(path), pix_fmt="rgb24")
    meta = next(reader)
    process = reader.gi_frame.f_locals.get("process") if reader.gi_frame else None
    w, h = meta["size"]
    reader.close()
    _close_pipes(process)
    fps = float(meta.get("fps") or 0) or None
    return Sequence(path, "video", (int(w), int(h)), int(count), fps)
