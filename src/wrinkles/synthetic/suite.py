"""The ground-truth suite: families of crease profile (Gaussian, V, flat-floored U, sharp quadratic and
a mix), half-widths 1.5 to 8 px, some sets 8 to 15 px apart, a curved base surface, flat skin, and a
depth sweep; each clean or realistic. Defaults are chosen on the tuning seeds; the held-out seeds are
for the final figures only, never for tuning.
"""

from __future__ import annotations

from dataclasses import replace

from .skin import CLEAN, REALISTIC, SkinConfig

PROFILE_FAMILIES = ("gaussian", "v", "flat-u", "sharp-quadratic", "mixed")
FAMILIES = (*PROFILE_FAMILIES, "curved-base")
TUNING_SEEDS = (100, 101, 102, 103)
HELD_OUT_SEEDS = (900, 901, 902, 903)
SWEEP_SLOPES_DEG = (5.0, 10.0, 15.0, 20.0, 30.0)
REALISM = {f.name: getattr(REALISTIC, f.name) for f in REALISTIC.__dataclass_fields__.values()
           if getattr(REALISTIC, f.name) != getattr(CLEAN, f.name)}  # fmt: skip


def _base(realistic: bool) -> SkinConfig:
    return replace(CLEAN, **REALISM) if realistic else CLEAN


def family_config(family: str, seed: int, realistic: bool = False) -> SkinConfig:
    """One pair of ``family``: odd seeds hold a tight set (8 to 15 px apart, narrower creases), even
    seeds creases spread over the patch with half-widths 1.5 to 8 px."""
    if family not in FAMILIES and family != "flat":
        raise ValueError(f"unknown family {family!r} (use one of: {', '.join((*FAMILIES, 'flat'))})")
    cfg = replace(_base(realistic), seed=seed, crease_width=(1.5, 8.0), crease_slope_deg=(10.0, 35.0))
    if family == "flat":
        return replace(cfg, n_creases=0)
    profile = "mixed" if family == "curved-base" else family
    cfg = replace(cfg, profile=profile, base_slope_deg=25.0 if family == "curved-base" else 0.0)
    if seed % 2:
        spacing = 8.0 + (seed * 5) % 8
        cfg = replace(cfg, spacing=spacing, n_creases=9, crease_width=(1.5, spacing / 3.0))
    return cfg


def sweep_config(slope_deg: float, seed: int, realistic: bool = False) -> SkinConfig:
    """A pair whose creases (mixed profiles, half-widths 2.5 to 5 px) all have walls ``slope_deg``
    steep: the depth sweep."""
    return replace(_base(realistic), seed=seed, profile="mixed", crease_width=(2.5, 5.0),
                   crease_slope_deg=(slope_deg, slope_deg))  # fmt: skip
