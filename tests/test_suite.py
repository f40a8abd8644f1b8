"""The ground-truth suite's generator (wrinkles.synthetic.suite): each crease profile has the wall
slope and width it is asked for, the families hold what they say, the default family is unchanged."""

import math

import numpy as np
import pytest

from wrinkles.synthetic import CLEAN, PROFILES, Crease, crease_height, render_pair
from wrinkles.synthetic.skin import random_creases
from wrinkles.synthetic.suite import FAMILIES, HELD_OUT_SEEDS, TUNING_SEEDS, family_config, sweep_config


@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_each_profile_has_the_slope_and_width_asked(profile):
    c = Crease(centre=(0.0, 0.0), angle_deg=0.0, half_length=1e9, width=4.0, slope_deg=20.0, profile=profile)
    y = np.linspace(-20, 20, 40001)
    h = crease_height([c], np.zeros_like(y), y)
    slope = np.degrees(np.arctan(np.abs(np.gradient(h, y)).max()))
    assert slope == pytest.approx(20.0, abs=0.2)
    assert h.min() < 0 and h[0] == pytest.approx(0.0, abs=1e-3 * -h.min()) and h[len(y) // 2] == pytest.approx(h.min())
    if profile != "gaussian":  # the walls end at 1.5 half-widths at most
        assert np.all(h[np.abs(y) > 1.5 * 4.0 + 1e-9] == 0)


def test_the_default_pair_is_what_it_was():
    """The profile, spacing and base fields default to the generator as it was (Gaussian creases)."""
    p = render_pair(CLEAN)
    assert {c.profile for c in p.creases} == {"gaussian"}
    c = p.creases[0]
    depth = math.tan(math.radians(c.slope_deg)) * c.width * math.exp(0.5)
    assert crease_height([c], np.array([c.centre[0]]), np.array([c.centre[1]]))[0] == pytest.approx(-depth, rel=1e-6)


def test_the_families_hold_what_they_say():
    assert not set(TUNING_SEEDS) & set(HELD_OUT_SEEDS)

    def creases(cfg):  # what render_pair draws first from its seed
        return random_creases(cfg, np.random.default_rng(cfg.seed))

    for family in FAMILIES:
        spread, tight = creases(family_config(family, 100)), creases(family_config(family, 101))
        widths = [c.width for c in spread]
        assert 1.5 <= min(widths) and max(widths) <= 8.0
        ys = sorted(c.centre[1] for c in tight)
        assert 8.0 <= np.diff(ys).min() and np.diff(ys).max() <= 15.0
        if family in PROFILES:
            assert {c.profile for c in spread} == {family}
    assert len({c.profile for c in creases(family_config("mixed", 101))}) > 1
    assert creases(family_config("mixed", 100)) == render_pair(family_config("mixed", 100)).creases
    assert render_pair(family_config("flat", 100)).tilt_deg.max() == 0.0
    assert {c.slope_deg for c in creases(sweep_config(5.0, 100))} == {5.0}
