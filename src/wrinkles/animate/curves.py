"""Modulation curves for Eq. 5 (theta is the paper's Eq. 6): analytic ones by name, or a sampled
table from a JSON file; any of them bakes into a 256-entry table for the GPU."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..choices import CURVES
from ..errors import WrinklesError
from ..io.jsonfile import read_json
from .coefficients import theta

TABLE_SIZE = 256


def _clip(x):
    return np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)


ANALYTIC = dict(
    zip(
        CURVES,  # theta, linear, smoothstep, ease-in, ease-out
        (
            theta,
            lambda x: _clip(x),
            lambda x: (lambda t: t * t * (3 - 2 * t))(_clip(x)),
            lambda x: _clip(x) ** 2,
            lambda x: 1 - (1 - _clip(x)) ** 2,
        ),
        strict=True,
    )
)


@dataclass(frozen=True)
class SampledCurve:
    """A curve through sample points ``(x, y)``, interpolated linearly, clamped to [0, 1]."""

    x: tuple[float, ...]
    y: tuple[float, ...]
    name: str = "table"

    def __call__(self, v):
        """The curve at ``v`` (clamped to [0, 1]), interpolated linearly between the samples."""
        return np.clip(np.interp(_clip(v), self.x, self.y), 0.0, 1.0)


def _numbers(value, label: str, field: str) -> np.ndarray:
    ok = isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not ok:
        raise WrinklesError(f"{label}: {field!r} must be a list of numbers")
    return np.asarray(value, dtype=np.float64)


def load_curve(spec: str | os.PathLike):
    """A modulation curve (Eq. 6 or another), by name or from a JSON table.

    Parameters
    ----------
    spec : str or path
        An analytic name (``theta``, ``linear``, ``smoothstep``, ``ease-in``, ``ease-out``) or a
        JSON file ``{"x": [...], "y": [...]}`` (x increasing) or ``{"samples": [...]}`` (uniform
        on [0, 1]).

    Returns
    -------
    callable
        ``f(x) -> y`` on arrays, x in [0, 1].

    Raises
    ------
    WrinklesError
        An unknown name, or a table that is not one (one-line message).
    """
    if isinstance(spec, str) and spec in ANALYTIC:
        return ANALYTIC[spec]
    path = Path(spec)
    if path.suffix.lower() != ".json":
        raise WrinklesError(f"unknown curve {str(spec)!r} (use one of: {', '.join(ANALYTIC)}, or a .json table)")
    return table_curve(read_json(path, "curve file"), f"curve file {str(path)!r}", path.stem)


def table_curve(data, label: str, name: str = "table") -> SampledCurve:
    """A sampled curve from ``{"x": [...], "y": [...]}`` or ``{"samples": [...]}`` (a file's or a glb's).

    Parameters
    ----------
    data : dict
        The table; ``x`` increasing, at least two finite samples.
    label : str
        How an error names its source.
    name : str
        The curve's name.

    Returns
    -------
    SampledCurve
        Linear between the samples, callable on arrays.
    """
    if isinstance(data, dict) and "x" in data and "y" in data:
        x, y = _numbers(data["x"], label, "x"), _numbers(data["y"], label, "y")
    elif isinstance(data, dict) and "samples" in data:
        y = _numbers(data["samples"], label, "samples")
        x = np.linspace(0.0, 1.0, len(y))
    else:
        raise WrinklesError(f'{label}: expected {{"x": [...], "y": [...]}} or {{"samples": [...]}}')
    if x.ndim != 1 or len(x) < 2 or x.shape != y.shape or not np.all(np.isfinite(x)) or not np.all(np.isfinite(y)):
        raise WrinklesError(f"{label}: needs at least two finite samples, x and y of one length")
    if np.any(np.diff(x) <= 0):
        raise WrinklesError(f"{label}: x must increase")
    return SampledCurve(tuple(x), tuple(y), name)


def bake(curve, size: int = TABLE_SIZE) -> np.ndarray:
    """A curve sampled for a GPU lookup table.

    Parameters
    ----------
    curve : callable
        ``f(x) -> y`` (:func:`load_curve`).
    size : int
        Samples, uniform on [0, 1] (ends included).

    Returns
    -------
    (size,) float32
    """
    return np.asarray(curve(np.linspace(0.0, 1.0, size)), dtype=np.float32)


class PoseCurves:
    """A curve for each reference pose (brows and a smile need not come on alike): called on an
    array whose first axis is the pose, ``(K, ...)``, it eases row k by curve k.

    Parameters
    ----------
    curves : list of callable
        One per reference pose; ``fallback`` past the list's end.
    fallback : callable
        The curve of any further row.
    """

    def __init__(self, curves: list, fallback=theta):
        self.curves = list(curves)
        self.fallback = fallback

    def of(self, k: int):
        """Pose ``k``'s curve."""
        return self.curves[k] if k < len(self.curves) else self.fallback

    def __call__(self, x):
        """Row k of ``x`` ``(K, ...)`` eased by pose k's curve (a scalar: by the fallback)."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim == 0:
            return self.fallback(x)
        return np.stack([np.asarray(self.of(k)(x[k]), np.float64) for k in range(len(x))]) if len(x) else x


def bake_rows(curve, rows: int, size: int = TABLE_SIZE) -> np.ndarray:
    """``rows`` tables ``(rows, size)`` float32: row k is pose k's curve (the same curve in every
    row unless ``curve`` is a :class:`PoseCurves`)."""
    if isinstance(curve, PoseCurves):
        return np.stack([bake(curve.of(k), size) for k in range(rows)])
    return np.tile(bake(curve, size), (rows, 1))
