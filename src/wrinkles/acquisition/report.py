"""The acquisition's report (``report.json``): sizes, landmark residuals, the options resolved
(the robust tuning whole), the ratio's statistics and the seconds per stage."""

from __future__ import annotations

import time
from dataclasses import asdict

import numpy as np

from .inputs import Inputs
from .options import AcquisitionOptions
from .ratio import CleanRatio
from .registration import Registration


class Clock:
    """Seconds per stage, for the report."""

    def __init__(self) -> None:
        self.t0 = self.t = time.perf_counter()
        self.times: dict[str, float] = {}

    def lap(self, name: str) -> None:
        """Close the stage ``name``: the seconds since the last lap."""
        now = time.perf_counter()
        self.times[name] = round(now - self.t, 4)
        self.t = now

    def total(self) -> dict[str, float]:
        """Every stage's seconds and the total."""
        return {**self.times, "total": round(self.t - self.t0, 4)}


def build_report(
    inputs: Inputs,
    opts: AcquisitionOptions,
    reg: Registration,
    mask: np.ndarray,
    ratio: CleanRatio,
    specular_removed: bool,
    seconds: dict[str, float],
    scale: float = 1.0,
    work_factor: int = 1,
) -> dict:
    """The ``report.json`` of an acquisition: sizes, landmark residuals, parameters, ratio, times."""
    shape, img_e, loo = inputs.neutral.shape, inputs.expression.shape, reg.tps.loo_residuals
    nz = inputs.nz
    mask_kind = "regions" if inputs.regions else "user" if inputs.user_mask is not None else "landmark hull"
    return {
        "neutral": {"source": inputs.source_neutral, "size": [int(shape[1]), int(shape[0])]},
        "expression": {"source": inputs.source_expression, "size": [int(img_e[1]), int(img_e[0])]},
        "landmarks": {
            "count": len(inputs.points_neutral),
            "leave_one_out_residual_px": {
                "mean": float(np.mean(loo)),
                "median": float(np.median(loo)),
                "max": float(np.max(loo)),
            },
            "fit_residual_px_max": float(np.max(reg.tps.fit_residuals)),
            "dropped_coincident": inputs.dropped,
        },
        "parameters": {
            **asdict(opts),
            "specular_removal": specular_removed,
            "nz": nz if isinstance(nz, float) else "map",
            "base_normals": inputs.base is not None,
            "mask": mask_kind,
            "scale": 1.0 if opts.literal else round(scale, 4),
            "work_factor": work_factor,
            "skin_test": inputs.skin_tested(opts),
            "regions": inputs.regions,
            "landmarks": "detected (mediapipe-478)" if inputs.detected else "given",
        },
        "warnings": inputs.warnings,
        "ratio": {
            "median_before_normalization": ratio.median,
            "noise": float(ratio.noise),
            "region_medians": {k: round(v, 5) for k, v in ratio.region_medians.items()},
            "masked_fraction": float(np.mean(mask > 0.5)),
            "warp_outside_expression_fraction": float(1.0 - reg.valid.mean()),
        },
        "seconds": seconds,
    }
