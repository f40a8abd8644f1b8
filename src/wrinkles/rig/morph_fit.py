"""The morph targets a fit may use, and the bounded least squares it solves (beyond the paper).

A reference pose fitted on a morph rig is a set of weights in [0, 1] (with the facial bones where
the rig has them): :func:`fit_pose` in :mod:`.fitting` adds one column per target to its
Jacobian (exact: a target moves the landmarks linearly) and solves with :func:`box_ridge`.

The default targets: on a rig with the ARKit shapes (any prefix, ``AK_44_MouthSmileLeft`` or
``mouthSmileLeft``), those alone, eye-look and tongue shapes left out (the photos do not show
them); otherwise every target but visemes, eye-look and tongue shapes. Of these, the ones that
move the landmarks. Near-duplicate families (FACS beside ARKit) would split the same motion
between them.
"""

from __future__ import annotations

import fnmatch
import re

import numpy as np

from ..errors import WrinklesError

ARKIT = (
    "browDownLeft browDownRight browInnerUp browOuterUpLeft browOuterUpRight cheekPuff cheekSquintLeft "
    "cheekSquintRight eyeBlinkLeft eyeBlinkRight eyeLookDownLeft eyeLookDownRight eyeLookInLeft eyeLookInRight "
    "eyeLookOutLeft eyeLookOutRight eyeLookUpLeft eyeLookUpRight eyeSquintLeft eyeSquintRight eyeWideLeft "
    "eyeWideRight jawForward jawLeft jawOpen jawRight mouthClose mouthDimpleLeft mouthDimpleRight mouthFrownLeft "
    "mouthFrownRight mouthFunnel mouthLeft mouthLowerDownLeft mouthLowerDownRight mouthPressLeft mouthPressRight "
    "mouthPucker mouthRight mouthRollLower mouthRollUpper mouthShrugLower mouthShrugUpper mouthSmileLeft "
    "mouthSmileRight mouthStretchLeft mouthStretchRight mouthUpperUpLeft mouthUpperUpRight noseSneerLeft "
    "noseSneerRight tongueOut"
).split()
ARKIT_MIN = 10  # this many ARKit names make a rig an ARKit rig
NOT_IN_PHOTOS = re.compile(r"eye_?look|eyes?_?turn|tongue|viseme|(^|_)vi_|^aa_vi|^_?neutral$", re.IGNORECASE)
MORPH_RIDGE = 1e-3  # the weights' regularisation, relative to the mean curvature of their block
MOVES = 0.02  # a target moves the landmarks when its column reaches this share of the largest


def arkit_name(name: str) -> str | None:
    """The ARKit shape a target name means (``AK_44_MouthSmileLeft`` -> ``mouthSmileLeft``), or None."""
    bare = re.sub(r"^[A-Za-z]{1,3}_\d+_", "", name)
    key = re.sub(r"[^a-z]", "", bare.lower())
    for a in ARKIT:
        if a.lower() == key:
            return a
    return None


def default_targets(names: list[str]) -> list[str]:
    """The targets a fit uses by default (before keeping those that move the landmarks): the ARKit
    shapes of the family (name prefix) that has most of them, or every target."""
    families: dict[str, list[str]] = {}
    for n in names:
        if arkit_name(n) is not None:
            families.setdefault(_prefix(n), []).append(n)
    ark = max(families.values(), key=len, default=[])
    pool = ark if len(ark) >= ARKIT_MIN else names
    return [n for n in pool if not NOT_IN_PHOTOS.search(n if pool is names else arkit_name(n) or n)]


def _prefix(name: str) -> str:
    m = re.match(r"^([A-Za-z]{1,3})_\d+_", name)
    return m.group(1) if m else ""


def choose_targets(names: list[str], spec: str | None) -> list[str]:
    """The targets ``--morphs`` names.

    Parameters
    ----------
    names : list of str
        The character's morph target names.
    spec : str or None
        ``none``, or comma-separated names and glob patterns (``AK_*``); None: :func:`default_targets`.

    Returns
    -------
    list of str
        The targets, in the order named.

    Raises
    ------
    WrinklesError
        A name or pattern that matches no target.
    """
    if spec is None:
        return default_targets(names)
    if spec.strip().lower() == "none":
        return []
    out: list[str] = []
    for part in (p.strip() for p in spec.split(",")):
        if not part:
            continue
        hit = [n for n in names if fnmatch.fnmatchcase(n, part)]
        if not hit:
            raise WrinklesError(f"--morphs: no morph target matches {part!r}")
        out += [n for n in hit if n not in out]
    return out


def box_ridge(a: np.ndarray, b: np.ndarray, ridge: np.ndarray, lo: np.ndarray, hi: np.ndarray,
              iterations: int = 200) -> np.ndarray:  # fmt: skip
    """``argmin |a x - b|^2 + sum ridge_i x_i^2`` subject to ``lo <= x <= hi`` (bounds may be
    infinite): a projected Newton method on the free variables, with a projected line search.

    Parameters
    ----------
    a : (M, P) float
    b : (M,) float
    ridge : (P,) float, >= 0
    lo, hi : (P,) float

    Returns
    -------
    (P,) float64
    """
    h = a.T @ a + np.diag(ridge)
    g = a.T @ b
    obj = lambda x: 0.5 * x @ h @ x - g @ x  # noqa: E731
    x = np.clip(np.linalg.lstsq(h, g, rcond=None)[0], lo, hi)
    for _ in range(iterations):
        grad = h @ x - g
        bound = ((x <= lo) & (grad > 0)) | ((x >= hi) & (grad < 0))
        free = ~bound
        if not free.any():
            break
        step = np.zeros_like(x)
        rhs = g[free] - h[np.ix_(free, bound)] @ x[bound]
        step[free] = np.linalg.lstsq(h[np.ix_(free, free)], rhs, rcond=None)[0] - x[free]
        f0, t = obj(x), 1.0
        while True:
            nxt = np.clip(x + t * step, lo, hi)
            if obj(nxt) <= f0 or t < 1e-6:
                break
            t /= 2
        if np.abs(nxt - x).max() < 1e-12:
            x = nxt
            break
        x = nxt
    return x
