"""The curve fit and its table (pure NumPy): the candidates are told apart, the table reads a
curve of the fitted families back as itself and keeps a departure the samples show beyond their
noise, and the samples' noise is measured without the curve."""

import numpy as np
import pytest

from wrinkles.animate import theta
from wrinkles.animate.curve_fit import curve_of, fit_curves, noise_of, sampled_table


def _samples(f, n=60, noise=0.01, seed=0):
    rng = np.random.default_rng(seed)
    x = np.sort(rng.uniform(0, 1, n))
    return x, f(x) ** 2 + rng.normal(0, noise, n)  # what the intensity pass measures: y squared


@pytest.mark.parametrize("name, f", [("theta", theta), ("power", lambda x: x**2.5), ("power", lambda x: x**0.6)])
def test_the_right_candidate_wins_on_noisy_squared_samples(name, f):
    x, e = _samples(f)
    fits = fit_curves(x, e, exponent=2.0)
    assert fits[0].name == name, [(g.name, g.rms) for g in fits]
    assert np.abs(curve_of(fits[0].as_dict())(x) - f(x)).max() < 0.03


def test_the_table_reads_an_in_family_curve_back_and_keeps_a_real_departure():
    x, e = _samples(lambda v: v**2.5, noise=0.01)
    fits = fit_curves(x, e, exponent=2.0)
    gx, gy = sampled_table(x, e, exponent=2.0, prior=fits[0].curve)
    assert np.abs(gy - gx**2.5).max() < 0.03
    plain = sampled_table(x, e, exponent=2.0)[1]
    assert np.abs(plain - gx**2.5).max() > np.abs(gy - gx**2.5).max()  # the root of noise lifts the faint end
    bump = lambda v: np.clip(v**2.5 + 0.25 * np.exp(-(((v - 0.4) / 0.08) ** 2)), 0, 1)  # noqa: E731
    x, e = _samples(bump, n=120, noise=0.01, seed=1)
    fits = fit_curves(x, e, exponent=2.0)
    gx, gy = sampled_table(x, e, exponent=2.0, prior=fits[0].curve)
    fit_off = abs(fits[0].curve(0.4) - bump(0.4))
    assert fit_off > 0.1  # a bump no family fits
    assert abs(np.interp(0.4, gx, gy) - bump(0.4)) < 0.4 * fit_off  # the table keeps 60 % of it, smoothed
    assert np.all(np.diff(gy) >= 0) and gy[0] == 0 and gy[-1] == 1


def test_the_noise_is_read_apart_from_the_curve():
    x, e = _samples(lambda v: v**2.5, n=400, noise=0.02, seed=2)
    assert 0.016 < noise_of(x, e) < 0.024
    assert noise_of(x, x**5) < 1e-3  # a curve without noise


def test_curves_too_close_to_tell_apart_take_the_simpler_name():
    """A logistic that lies within ALIKE of Eq. 6 everywhere, sampled with almost no noise: the
    information criterion prefers the logistic (it fits the samples exactly), the name is Eq. 6's;
    one that bends away from Eq. 6 by more keeps its own."""
    from wrinkles.animate.curve_fit import ALIKE, _logistic

    grid = np.linspace(0, 1, 101)
    for centre, steep, name in ((0.5, 6.2, "theta"), (0.6, 9.0, "logistic")):
        gap = np.abs(_logistic(grid, centre, steep) - theta(grid)).max()
        assert (gap <= ALIKE) == (name == "theta"), gap
        x, e = _samples(lambda v, c=centre, k=steep: _logistic(v, c, k), n=200, noise=1e-4, seed=3)
        fits = fit_curves(x, e, exponent=2.0)
        by_score = min(fits, key=lambda f: f.score)
        assert by_score.name == "logistic" and fits[0].name == name, [(f.name, f.score) for f in fits]
