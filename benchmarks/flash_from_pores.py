"""Can the photos alone tell where the flash is? The neutral photo's pores see the slope a flash off
the lens axis acts as (``normals.flash_slope``): a dimple's wall facing away from the light reads
darker. This measures how well the mean dipole of the neutral's dark dimples points along the true
slope (the base's and the flash's, ``normals.surface_slope``) on the second ground truth's tuning
pairs: its cosine with the truth over the whole photo and in 96 px windows, and its length against
the truth's. A measurement, not a method: ``acquire`` takes the flash offset from its user
(``--flash-offset``), and this is why.

    .venv/bin/python benchmarks/flash_from_pores.py
"""

from __future__ import annotations

import argparse

import cv2
import numpy as np

from wrinkles.acquisition.normals import base_gradient, surface_slope
from wrinkles.synthetic.second import TUNING_SEEDS, SecondConfig, render_second

FAMILIES = ("gaussian", "flat-u", "flat")
WINDOW = 96


def dipoles(srgb: np.ndarray, radius: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The dark dimples of a photo (local minima of its high-passed log luminance, 1 px blurred,
    darker than one spread) and each one's dipole, normal frame (y up), pointing to its darker side:
    where a slope would point, the wall facing down it being the darker one."""
    lin = (srgb.astype(np.float32) / 255.0) ** 2.2
    lum = np.log(np.maximum(lin @ np.float32([0.2126, 0.7152, 0.0722]), 1e-4))
    hp = lum - cv2.GaussianBlur(lum, (0, 0), 4.0)
    soft = cv2.GaussianBlur(hp, (0, 0), 1.0)
    minima = (soft == cv2.erode(soft, np.ones((5, 5), np.uint8))) & (soft < -soft.std())
    ys, xs = np.nonzero(minima)
    h, w = hp.shape
    inside = (ys >= radius) & (ys < h - radius) & (xs >= radius) & (xs < w - radius)
    ys, xs = ys[inside], xs[inside]
    m = np.zeros((len(ys), 2))
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            v = hp[ys + dy, xs + dx]
            m[:, 0] -= v * dx  # the darker side: where v is most negative
            m[:, 1] += v * dy  # (image rows down, normal frame up)
    return ys, xs, m


def cosine(a: np.ndarray, b: np.ndarray) -> float:
    return float(a @ b / max(np.linalg.norm(a) * np.linalg.norm(b), 1e-12))


def main() -> None:
    argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    print(f"the neutral's dimples' mean dipole against the true slope, {FAMILIES}, seeds {list(TUNING_SEEDS)}")
    for realistic in (False, True):
        whole, windows, length = [], [], []
        for family in FAMILIES:
            for seed in TUNING_SEEDS:
                pair = render_second(SecondConfig(family, seed, realistic))
                slope = surface_slope(base_gradient(pair.base_normals), pair.flash_offset_deg, pair.neutral.shape[:2])
                ys, xs, m = dipoles(pair.neutral)
                truth = slope[ys, xs]
                whole.append(cosine(m.mean(0), truth.mean(0)))
                length.append(np.linalg.norm(m.mean(0)) / np.linalg.norm(truth.mean(0)))
                for y0 in range(0, pair.neutral.shape[0], WINDOW):
                    for x0 in range(0, pair.neutral.shape[1], WINDOW):
                        k = (ys >= y0) & (ys < y0 + WINDOW) & (xs >= x0) & (xs < x0 + WINDOW)
                        if k.sum() >= 20:
                            windows.append(cosine(m[k].mean(0), truth[k].mean(0)))
        print(f"{'realistic' if realistic else 'clean':>9}: whole photo cosine {np.mean(whole):.2f} "
              f"(lowest {np.min(whole):.2f}), {WINDOW} px windows {np.mean(windows):.2f}; "
              f"length over the truth's {np.mean(length):.3f} +- {np.std(length):.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
