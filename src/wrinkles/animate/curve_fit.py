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
SHRINK = 2.5  # standard errors of the table's departures from the best fit taken as noise
# and a share of the full expression's intensity squared taken as the measure's own bias: clean 8-bit
# frames stray from the truth by 5 to 11 times their sample noise (systematically, not at random),
# which read as departures near the faint end, where the root magnifies them (seeds 1 to 4: the
# table 0.033 -> 0.021 from power 2.5, the MP4 against its frames 0.030 -> 0.007)
FLOOR = 0.003
# fits whose curves lie this close everywhere are named by the one of fewest parameters: on the clean
# tuning sequences from Eq. 6 the best logistic lies 0.012 to 0.025 from it; a real bend, as the
# realistic camera's specular gives, 0.042 to 0.083
ALIKE = 0.03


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


def _rms(f, x, y, exponent: float = 1.0) -> float:
    return float(np.sqrt(np.mean((np.asarray(f(x), np.float64) ** exponent - y) ** 2)))


def _search(make, grids: list[np.ndarray], x, y, exponent: float, rounds: int = 3):
    """The parameters of least RMS on a grid, refined around the best ``rounds`` times."""
    best = None
    for _ in range(rounds):
        mesh = np.meshgrid(*grids, indexing="ij")
        for values in zip(*(m.ravel() for m in mesh), strict=True):
            r = _rms(make(*values), x, y, exponent)
            if best is None or r < best[0]:
                best = (r, values)
        assert best is not None
        grids = [np.linspace(v - (g[1] - g[0]), v + (g[1] - g[0]), 9) for v, g in zip(best[1], grids, strict=True)]
    assert best is not None
    return best


def fit_curves(x, y, exponent: float = 1.0) -> list[CurveFit]:
    """Every candidate fitted to the samples ``(x, y)``, best first (least RMS, its parameters charged).

    Parameters
    ----------
    x, y : (N,) float
        Progress in [0, 1] and the measure of intensity, ``curve(x) ** exponent`` plus noise (which
        may take it past [0, 1]).
    exponent : float
        What the samples measure: a curve ``f`` is fitted by the residuals ``f(x) ** exponent - y``
        (2: ``y`` measures the intensity squared, in which the noise adds with zero mean).

    Returns
    -------
    list of CurveFit
    """
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    out = [
        CurveFit("theta", {}, _rms(theta, x, y, exponent), theta),
        CurveFit("smoothstep", {}, _rms(_smoothstep, x, y, exponent), _smoothstep),
    ]
    grid = [np.linspace(np.log(0.2), np.log(8.0), 25)]
    r, (logp,) = _search(lambda lp: lambda v: _power(v, np.exp(lp)), grid, x, y, exponent)
    p = float(np.exp(logp))
    out.append(CurveFit("power", {"p": p}, r, lambda v, p=p: _power(v, p)))
    r, (c, k) = _search(
        lambda c, k: lambda v: _logistic(v, c, k),
        [np.linspace(0.1, 0.9, 17), np.linspace(2.0, 30.0, 15)],
        x,
        y,
        exponent,
    )
    out.append(
        CurveFit("logistic", {"centre": float(c), "steepness": float(k)}, r, lambda v, c=c, k=k: _logistic(v, c, k))
    )
    n = max(len(x), 1)
    for f in out:
        f.score = n * np.log(max(f.rms, 1e-12) ** 2) + len(f.params) * np.log(n)
    return _simplest_alike(sorted(out, key=lambda f: f.score))


def _simplest_alike(fits: list[CurveFit]) -> list[CurveFit]:
    """``fits`` (best first) with the candidate of fewest parameters whose curve lies within
    ``ALIKE`` of the best's everywhere moved to the front: curves that close cannot be told apart
    at the table's precision, and the simpler name is the one the samples support."""
    grid = np.linspace(0.0, 1.0, 101)
    best = np.asarray(fits[0].curve(grid), np.float64)
    alike = [f for f in fits if float(np.abs(np.asarray(f.curve(grid), np.float64) - best).max()) <= ALIKE]
    pick = min(alike, key=lambda f: (len(f.params), f.score))
    return [pick, *(f for f in fits if f is not pick)]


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


def _binned(x, y, points: int) -> tuple[np.ndarray, np.ndarray]:
    """Each of ``points`` uniform bins' sample count and mean (empty bins: interpolated)."""
    grid = np.linspace(0.0, 1.0, points)
    idx = np.clip(np.rint(x * (points - 1)).astype(int), 0, points - 1)
    count = np.bincount(idx, minlength=points).astype(np.float64)
    total = np.bincount(idx, weights=y, minlength=points)
    have = count > 0
    mean = np.interp(grid, grid[have], total[have] / count[have]) if have.any() else grid.copy()
    return count, mean


def _kernel(smooth: float) -> np.ndarray:
    k = np.arange(-3 * int(np.ceil(smooth)), 3 * int(np.ceil(smooth)) + 1)
    return np.exp(-0.5 * (k / smooth) ** 2)


def noise_of(x, y) -> float:
    """The samples' noise: the robust spread of the differences between neighbours in ``x``, over
    sqrt(2) (blind to the curve itself, which moves little from one sample to the next)."""
    if len(y) < 3:
        return 0.0
    d = np.diff(np.asarray(y, np.float64)[np.argsort(x, kind="stable")])
    return 1.4826 * float(np.median(np.abs(d))) / np.sqrt(2.0)


def _significant(x, residual, points: int, smooth: float, shrink: float, floor: float = FLOOR) -> np.ndarray:
    """The residuals from a prior, on the table's grid: their kernel-weighted mean per point (a
    Gaussian of ``smooth`` steps, weighted by the bins' counts), less ``shrink`` of its standard
    error and ``floor`` toward 0 (soft thresholding; the noise from the residuals' robust spread).
    What is left is the samples' departure from the prior beyond their noise (:func:`noise_of`)
    and the measure's bias; 0 at both ends."""
    count, mean = _binned(x, residual, points)
    kern = _kernel(max(smooth, 0.5))
    half = len(kern) // 2
    # odd reflection of the residuals about both ends (the curve is pinned there), counts even
    pm = np.concatenate([-mean[1 : half + 1][::-1], mean, -mean[-half - 1 : -1][::-1]])
    pc = np.concatenate([count[1 : half + 1][::-1], count, count[-half - 1 : -1][::-1]])
    num = np.convolve(pm * pc, kern, mode="valid")
    den = np.convolve(pc, kern, mode="valid")
    var = np.convolve(pc, kern**2, mode="valid")
    sigma = noise_of(x, residual)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(den > 0, num / den, 0.0)
        se = np.where(den > 0, sigma * np.sqrt(var) / den, np.inf)
    out = np.sign(r) * np.maximum(np.abs(r) - shrink * se - floor, 0.0)
    out[0] = out[-1] = 0.0
    return out


def sampled_table(
    x,
    y,
    points: int = TABLE_POINTS,
    smooth: float = SMOOTH,
    exponent: float = 1.0,
    prior: Callable | None = None,
    shrink: float = SHRINK,
) -> tuple[np.ndarray, np.ndarray]:
    """The samples as a table on ``points`` uniform x: binned (mean per bin, empty bins
    interpolated), made monotone, smoothed, pinned to (0, 0) and (1, 1), and taken to the power
    ``1 / exponent``. With a ``prior`` (the best fit), the table is the prior plus the samples'
    departures from it beyond their noise (:func:`_significant`), made monotone: a curve of the
    fitted families is read back as itself, another keeps what the samples show.

    Parameters
    ----------
    x, y : (N,) float
        Progress in [0, 1] and the measure of intensity (``curve ** exponent`` plus noise: averaged
        as it is, before its root, the noise cancels rather than lifting the faint end).
    points : int
        The table's points.
    smooth : float
        The smoothing's sigma, in table steps.
    exponent : float
        What ``y`` measures (see :func:`fit_curves`).
    prior : callable, optional
        A curve the table departs from only where the samples do beyond their noise.
    shrink : float
        With a prior: how many standard errors of the departure are taken as noise.

    Returns
    -------
    (points,) x and (points,) y
    """
    x, y = np.clip(np.asarray(x, np.float64), 0, 1), np.asarray(y, np.float64)
    grid = np.linspace(0.0, 1.0, points)
    if prior is not None:
        base = np.clip(np.asarray(prior(grid), np.float64), 0.0, 1.0) ** exponent
        residual = y - np.clip(np.asarray(prior(x), np.float64), 0.0, 1.0) ** exponent
        table = base + _significant(x, residual, points, smooth, shrink)
        count, _ = _binned(x, y, points)
        mono = monotone(table, np.maximum(count, 0.25))
        mono = np.maximum.accumulate(np.clip(mono, 0.0, 1.0)) ** (1.0 / exponent)
        mono[0], mono[-1] = 0.0, 1.0
        return grid, mono
    count, mean = _binned(x, y, points)
    mean[0], mean[-1] = 0.0, 1.0
    weights = np.where(count > 0, count, 0.25)
    weights[0] = weights[-1] = 1e6  # the ends are the curve's definition
    mono = monotone(mean, weights)
    if smooth > 0:
        kern = _kernel(smooth)
        half = len(kern) // 2
        padded = np.concatenate([-mono[1 : half + 1][::-1], mono, 2.0 - mono[-half - 1 : -1][::-1]])
        mono = np.convolve(padded, kern / kern.sum(), mode="valid")  # odd reflection: the ends stay put
    mono = np.maximum.accumulate(np.clip(mono, 0.0, 1.0)) ** (1.0 / exponent)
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
