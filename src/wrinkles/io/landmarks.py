"""Landmark files: JSON, iBUG ``.pts``, Psychomorph ``.tem`` and CSV.

Convention: points are ``(N, 2)`` float64 ``(x, y)``, x right, y down, pixel centres at integer
coordinates (origin at the centre of the top-left pixel). iBUG ``.pts`` files are 1-based (the
300-W convention, as menpo reads them): 1 is subtracted on reading and added on writing.
"""

from __future__ import annotations

import csv
import io as _io
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import WrinklesError
from ..limits import MAX_JSON_DEPTH, MAX_LANDMARK_COORDINATE, MAX_LANDMARKS
from .atomic import atomic_write_bytes
from .jsonfile import read_text, text_depth

FORMATS = (".json", ".pts", ".tem", ".csv")
PTS_ORIGIN = 1.0
ON_IMAGE_MARGIN = 0.02  # how far past the photo's edge a given landmark may lie, as a share of its size


@dataclass(frozen=True)
class Landmarks:
    """Points read from a landmark file, with what the file says about them."""

    points: np.ndarray  # (N, 2) float64, (x, y)
    scheme: str | None = None
    image_size: tuple[int, int] | None = None  # (W, H)


def _bad(path: Path, why: str) -> WrinklesError:
    return WrinklesError(f"landmark file {str(path)!r}: {why}")


def _parse_json(text: str, path: Path) -> Landmarks:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise _bad(path, f"unreadable JSON ({e.msg} at line {e.lineno} column {e.colno})") from None
    except RecursionError:
        raise _bad(path, f"JSON nested over {MAX_JSON_DEPTH} levels deep (MAX_JSON_DEPTH)") from None
    if text_depth(text) > MAX_JSON_DEPTH:
        raise _bad(path, f"JSON nested over {MAX_JSON_DEPTH} levels deep (MAX_JSON_DEPTH)")
    if isinstance(data, list):
        data = {"points": data}
    if not isinstance(data, dict) or "points" not in data:
        raise _bad(path, 'JSON has no "points" list')
    pts = data["points"]
    if isinstance(pts, list) and len(pts) > MAX_LANDMARKS:
        raise _bad(path, f"{len(pts)} points, over the limit of {MAX_LANDMARKS} (MAX_LANDMARKS)")
    if not isinstance(pts, list) or not all(isinstance(p, (list, tuple)) and len(p) == 2 for p in pts):
        raise _bad(path, '"points" must be a list of [x, y] pairs')
    try:
        arr = np.array([[float(v) if v is not None else math.nan for v in p] for p in pts], dtype=np.float64)
    except (TypeError, ValueError):
        raise _bad(path, '"points" holds a value that is not a number') from None
    size = data.get("image_size")
    if size is not None:
        if not (isinstance(size, (list, tuple)) and len(size) == 2 and all(isinstance(v, (int, float)) for v in size)):
            raise _bad(path, '"image_size" must be [width, height]')
        size = (int(size[0]), int(size[1]))
    scheme = data.get("scheme")
    return Landmarks(arr.reshape(-1, 2), str(scheme) if scheme is not None else None, size)


def _floats(line: str, path: Path, lineno: int) -> list[float]:
    try:
        return [float(v) for v in line.replace(",", " ").split()]
    except ValueError:
        raise _bad(path, f"line {lineno} is not a pair of numbers: {line.strip()[:40]!r}") from None


def _parse_pts(text: str, path: Path) -> Landmarks:
    lines = text.splitlines()
    n = None
    start = None
    for i, line in enumerate(lines):
        s = line.strip()
        if s.lower().startswith("n_points"):
            try:
                n = int(s.split(":", 1)[1])
            except (IndexError, ValueError):
                raise _bad(path, f"bad n_points line {s!r}") from None
        if s == "{":
            start = i + 1
            break
    if n is None or start is None:
        raise _bad(path, "not an iBUG .pts file (needs 'n_points:' and '{')")
    pts = []
    for j, line in enumerate(lines[start:], start + 1):
        s = line.strip()
        if s == "}":
            break
        if s:
            v = _floats(s, path, j)
            if len(v) != 2:
                raise _bad(path, f"line {j} has {len(v)} values, expected 2")
            pts.append(v)
    else:
        raise _bad(path, "missing closing '}'")
    if len(pts) != n:
        raise _bad(path, f"n_points says {n} but {len(pts)} points are listed")
    return Landmarks(np.array(pts, dtype=np.float64).reshape(-1, 2) - PTS_ORIGIN, "pts")


def _parse_tem(text: str, path: Path) -> Landmarks:
    lines = [ln for ln in text.splitlines()]
    if not lines or not lines[0].strip():
        raise _bad(path, "empty .tem file")
    try:
        n = int(lines[0].strip())
    except ValueError:
        raise _bad(path, "first line of a .tem file must be the number of points") from None
    if len(lines) < n + 1:
        raise _bad(path, f"says {n} points but has only {len(lines) - 1} lines")
    pts = []
    for j in range(1, n + 1):
        v = _floats(lines[j], path, j + 1)
        if len(v) != 2:
            raise _bad(path, f"line {j + 1} has {len(v)} values, expected 2")
        pts.append(v)
    return Landmarks(np.array(pts, dtype=np.float64).reshape(-1, 2), "psychomorph-tem")


def _parse_csv(text: str, path: Path) -> Landmarks:
    pts = []
    for j, row in enumerate(csv.reader(_io.StringIO(text)), 1):
        cells = [c.strip() for c in row if c.strip()]
        if not cells:
            continue
        if j == 1 and cells[:2] and cells[0].lower() in ("x", "#x", "col"):
            continue  # header
        try:
            v = [float(c) for c in cells]
        except ValueError:
            raise _bad(path, f"line {j} is not 'x,y': {','.join(cells)[:40]!r}") from None
        if len(v) != 2:
            raise _bad(path, f"line {j} has {len(v)} values, expected 2 (x,y)")
        pts.append(v)
    return Landmarks(np.array(pts, dtype=np.float64).reshape(-1, 2), None)


_PARSERS = {".json": _parse_json, ".pts": _parse_pts, ".tem": _parse_tem, ".csv": _parse_csv}


def read_landmark_file(path: str | os.PathLike) -> Landmarks:
    """Read a landmark file; the format follows the extension (``.json .pts .tem .csv``).

    Parameters
    ----------
    path : str or path
        JSON ``{"points": [[x, y], ...]}`` (optional ``"scheme"``, ``"image_size"``), iBUG ``.pts``
        (1-based), Psychomorph ``.tem`` or CSV ``x,y``.

    Returns
    -------
    Landmarks
        ``points`` ``(N, 2)`` float64 pixels (x right, y down), ``scheme`` and ``image_size`` where
        the file gives them.
    """
    path = Path(path)
    parser = _PARSERS.get(path.suffix.lower())
    if parser is None:
        raise _bad(path, f"unknown landmark format {path.suffix or '(none)'!r} (use {', '.join(FORMATS)})")
    if not path.exists():
        raise _bad(path, "no such file")
    if path.is_dir():
        raise _bad(path, "is a folder")
    text = read_text(path, f"landmark file {str(path)!r}")
    if not text.strip():
        raise _bad(path, "is empty")
    lm = parser(text, path)
    if len(lm.points) > MAX_LANDMARKS:
        raise _bad(path, f"{len(lm.points)} points, over the limit of {MAX_LANDMARKS} (MAX_LANDMARKS)")
    pts = np.asarray(lm.points, dtype=np.float64)
    far = np.isfinite(pts) & (np.abs(pts) > MAX_LANDMARK_COORDINATE)
    if far.any():
        i = int(np.flatnonzero(far.any(axis=-1))[0])
        raise _bad(
            path,
            f"point {i} lies {float(np.abs(pts[i]).max()):.3g} px out, outside any photo (MAX_LANDMARK_COORDINATE {MAX_LANDMARK_COORDINATE:g})",
        )
    return lm


def check_points_on_image(points: np.ndarray, image_shape: tuple[int, ...], what: str, source: str | None) -> None:
    """Given landmarks must lie on their photo (within ``ON_IMAGE_MARGIN`` of its size past an edge: a
    point moved by the expression may leave the frame a little): a photo too small for its
    landmarks, or landmarks of another photo, is refused rather than warped into garbage.

    Parameters
    ----------
    points : (N, 2) float
        Landmarks, pixels.
    image_shape : tuple
        The photo's ``(H, W, ...)``.
    what, source : str
        How the error names the landmarks and the photo.

    Returns
    -------
    None
        Raises :class:`WrinklesError` when a point is off the photo.
    """
    h, w = image_shape[:2]
    m = max(1.0, ON_IMAGE_MARGIN * max(h, w))
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise WrinklesError(f"{what}: expected (x, y) points, got shape {pts.shape}")
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise WrinklesError(f"{what}: point {i} has a NaN or infinite coordinate")
    out = (pts[:, 0] < -m) | (pts[:, 0] > w - 1 + m) | (pts[:, 1] < -m) | (pts[:, 1] > h - 1 + m)
    if out.any():
        i = int(np.flatnonzero(out)[0])
        raise WrinklesError(
            f"{what}: point {i} at {pts[i].round(2).tolist()} lies outside {source or 'the photo'} ({w}x{h} pixels); "
            f"{int(out.sum())} of {len(pts)} points do"
        )


def read_landmarks(path: str | os.PathLike) -> np.ndarray:
    """Read a landmark file's points, ``(N, 2)`` float64 ``(x, y)``."""
    return read_landmark_file(path).points


def format_landmarks(
    points: np.ndarray, fmt: str, *, scheme: str | None = None, image_size: tuple[int, int] | None = None
) -> str:
    """Text of a landmark file in format ``fmt`` (one of ``.json .pts .tem .csv``)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    fmt = fmt.lower()
    if fmt == ".json":
        data: dict = {}
        if scheme:
            data["scheme"] = scheme
        if image_size:
            data["image_size"] = [int(image_size[0]), int(image_size[1])]
        # at full precision: a chain through these files reads what the chain in memory had
        data["points"] = [[float(x), float(y)] for x, y in pts]
        return json.dumps(data) + "\n"
    if fmt == ".pts":
        body = "\n".join(f"{x + PTS_ORIGIN:.6f} {y + PTS_ORIGIN:.6f}" for x, y in pts)
        return f"version: 1\nn_points: {len(pts)}\n{{\n{body}\n}}\n"
    if fmt == ".tem":
        body = "\n".join(f"{x:.4f}\t{y:.4f}" for x, y in pts)
        return f"{len(pts)}\n{body}\n0\n"
    if fmt == ".csv":
        return "x,y\n" + "".join(f"{x:.6f},{y:.6f}\n" for x, y in pts)
    raise WrinklesError(f"unknown landmark format {fmt!r} (use {', '.join(FORMATS)})")


def write_landmarks(
    path: str | os.PathLike,
    points: np.ndarray,
    *,
    scheme: str | None = None,
    image_size: tuple[int, int] | None = None,
) -> Path:
    """Write a landmark file atomically; the format follows the extension.

    Parameters
    ----------
    path : str or path
        ``.json``, ``.pts``, ``.tem`` or ``.csv``.
    points : (N, 2) float
        Pixels, x right, y down.
    scheme : str, optional
        The landmark scheme's name (JSON only).
    image_size : (int, int), optional
        ``(W, H)`` of the photo they belong to (JSON only).

    Returns
    -------
    Path
    """
    path = Path(path)
    text = format_landmarks(points, path.suffix, scheme=scheme, image_size=image_size)
    return atomic_write_bytes(path, text.encode("utf-8"))
