"""Fitting a modulation curve to measured (progress, intensity) samples (paper 4.4, its Fig. 4).

Candidates, each through (0, 0) and (1, 1): Eq. 6's cosine (``theta``), a power ``x ** p``,
``smoothstep``, and a logistic normalised to the unit square. The best is the one of least RMS
residual once its free parameters are charged for (the Bayesian information criterion: the
logistic's two can bend it close to Eq. 6's cosine, and would win ties on noise); beside it, a sampled table: the samples binned along x, made monotone (pool adjacent
violators) and smoothed, which is what drives the renderer. Pure NumPy.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .coefficients import theta

TABLE_POINTS = 33  # the sampled table's points, uniform on [0, 1]
SMOOTH = 1.5  # the table's smoothing, in table steps (a Gaussian's sigma)


def _power(x, p):
    return np.clip(x, 0.0, 1.0) ** p


def _logistic(x, centre, steep):
    steep = max(float(steep), 0.5)  # the refined grid may step past the searched range
    s = lambda v: 1.0 / (1.0 + np.exp(-steep * (v - centre)))  # noqa: E731
    lo, hi = s(0.0), s(1.0)
    return (s(np.clip(x, 0.0, 1.0)) - lo) / (hi - lo)


def _smoothstep(x):
    t = np.clip(x, 0.0, 1.0)
    return t * t * (3 - 2 * t)


@dataclass
class CurveFit:
    """One candidate fitted: its name, parameters, RMS residual and the curve itself."""

    name: str
    params: dict
    rms: float
    curve: Callable
    score: float = 0.0  # the information criterion: n log(RSS / n) + k log(n)

    def as_dict(self) -> dict:
        """``{"name", "params", "rms"}`` as CURVE.json records it."""
        return {"name": self.name, "params": {k: round(float(v), 6) for k, v in self.params.items()},
                "rms": round(float(self.rms), 6)}  # fmt: skip


def _rms(f, x, y) -> float:
    return float(np.sqrt(np.mean((f(x) - y) ** 2)))


def _search(make, grids: list[np.ndarray], x, y, rounds: int = 3):
    """The parameters of least RMS on a grid, refined around the best ``rounds`` times."""
    best = None
    for _ in range(rounds):
        mesh = np.meshgrid(*grids, indexing="ij")
        for values in zip(*(m.ravel() for m in mesh), strict=True):
            r = _rms(make(*values), x, y)
            if best is None or r < best[0]:
                best = (r, values)
        assert best is not None
        grids = [np.linspace(v - (g[1] - g[0]), v + (g[1] - g[0]), 9) for v, g in zip(best[1], grids, strict=True)]
    assert best is not None
    return best


def fit_curves(x, y) -> list[CurveFit]:
    """Every candidate fitted to the samples ``(x, y)``, best first (least RMS, its parameters charged).

    Parameters
    ----------
    x, y : (N,) float
        Progress and intensity, each in [0, 1].

    Returns
    -------
    list of CurveFit
    """
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    out = [
        CurveFit("theta", {}, _rms(theta, x, y), theta),
        CurveFit("smoothstep", {}, _rms(_smoothstep, x, y), _smoothstep),
    ]
    r, (logp,) = _search(lambda lp: lambda v: _power(v, np.exp(lp)), [np.linspace(np.log(0.2), np.log(8.0), 25)], x, y)
    p = float(np.exp(logp))
    out.append(CurveFit("power", {"p": p}, r, lambda v, p=p: _power(v, p)))
    r, (c, k) = _search(
        lambda c, k: lambda v: _logistic(v, c, k), [np.linspace(0.1, 0.9, 17), np.linspace(2.0, 30.0, 15)], x, y
    )
    out.append(
        CurveFit("logistic", {"centre": float(c), "steepness": float(k)}, r, lambda v, c=c, k=k: _logistic(v, c, k))
    )
    n = max(len(x), 1)
    for f in out:
        f.score = n * np.log(max(f.rms, 1e-12) ** 2) + len(f.params) * np.log(n)
    return sorted(out, key=lambda f: f.score)


def monotone(y: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """The non-decreasing sequence nearest ``y`` in weighted least squares (pool adjacent violators)."""
    blocks: list[list[float]] = []  # [value, weight, count]
    for v, w in zip(y.tolist(), weights.tolist(), strict=True):
        blocks.append([v, w, 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            v2, w2, n2 = blocks.pop()
            v1, w1, n1 = blocks.pop()
            blocks.append([(v1 * w1 + v2 * w2) / max(w1 + w2, 1e-12), w1 + w2, n1 + n2])
    return np.concatenate([np.full(n, v) for v, _, n in blocks])


def sampled_table(x, y, points: int = TABLE_POINTS, smooth: float = SMOOTH) -> tuple[np.ndarray, np.ndarray]:
    """The samples as a table on ``points`` uniform x: binned (mean per bin, empty bins
    interpolated), made monotone, smoothed, pinned to (0, 0) and (1, 1).

    Parameters
    ----------
    x, y : (N,) float
        Progress and intensity, each in [0, 1].
    points : int
        The table's points.
    smooth : float
        The smoothing's sigma, in table steps.

    Returns
    -------
    (points,) x and (points,) y
    """
    x, y = np.clip(np.asarray(x, np.float64), 0, 1), np.clip(np.asarray(y, np.float64), 0, 1)
    grid = np.linspace(0.0, 1.0, points)
    idx = np.clip(np.rint(x * (points - 1)).astype(int), 0, points - 1)
    count = np.bincount(idx, minlength=points).astype(np.float64)
    total = np.bincount(idx, weights=y, minlength=points)
    have = count > 0
    mean = np.interp(grid, grid[have], total[have] / count[have]) if have.any() else grid.copy()
    mean[0], mean[-1] = 0.0, 1.0
    weights = np.where(have, count, 0.25)
    weights[0] = weights[-1] = 1e6  # the ends are the curve's definition
    mono = monotone(mean, weights)
    if smooth > 0:
        k = np.arange(-3 * int(np.ceil(smooth)), 3 * int(np.ceil(smooth)) + 1)
        kern = np.exp(-0.5 * (k / smooth) ** 2)
        padded = np.concatenate([-mono[1 : len(k) // 2 + 1][::-1], mono, 2.0 - mono[-len(k) // 2 : -1][::-1]])
        mono = np.convolve(padded, kern / kern.sum(), mode="valid")  # odd reflection: the ends stay put
    mono = np.maximum.accumulate(np.clip(mono, 0.0, 1.0))
    mono[0], mono[-1] = 0.0, 1.0
    return grid, mono


def curve_of(fit: dict) -> Callable:
    """A fit as CURVE.json records it (``{"name", "params"}``) back to its curve."""
    name, p = fit["name"], fit.get("params", {})
    if name == "theta":
        return theta
    if name == "smoothstep":
        return _smoothstep
    if name == "power":
        return lambda v: _power(np.asarray(v, np.float64), float(p["p"]))
    if name == "logistic":
        return lambda v: _logistic(np.asarray(v, np.float64), float(p["centre"]), float(p["steepness"]))
    raise ValueError(f"unknown fit {name!r}")
