"""The runtime maths of section 4: Eq. 4 (bone influence), Eq. 5 (vertex coefficients), Eq. 6
(the modulation curve). Pure NumPy; the GLSL of the renderer mirrors it."""

from __future__ import annotations

from typing import Callable

import numpy as np

MODES = ("paper", "weighted")
SMALL = 1e-9  # |AC|^2 below this (in squared scene units): the bone says nothing about the pose


def theta(x):
    """Eq. 6: ``(cos(pi * (1 + x)) + 1) / 2``, from 0 at 0 to 1 at 1, flat at both ends.

    ``x`` is clamped to [0, 1] first.
    """
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return (np.cos(np.pi * (1.0 + x)) + 1.0) / 2.0


def bone_influence(neutral, current, reference) -> np.ndarray:
    """Eq. 4: how far each bone has gone from neutral toward each reference pose.

    ``alpha_kj = clamp(dot(AB, AC) / |AC|^2, 0, 1)`` with ``AB = current_j - neutral_j`` and
    ``AC = reference_kj - neutral_j``; 0 where ``|AC|`` is about 0.

    Parameters
    ----------
    neutral, current : (J, 3) float
        Bone positions in the neutral (rest) pose and now.
    reference : (K, J, 3) float
        Bone positions in each reference pose.

    Returns
    -------
    (K, J) float64 in [0, 1]
    """
    p0 = np.asarray(neutral, dtype=np.float64)
    ab = np.asarray(current, dtype=np.float64) - p0
    ac = np.asarray(reference, dtype=np.float64) - p0[None]
    len2 = np.einsum("kjc,kjc->kj", ac, ac)
    dot = np.einsum("jc,kjc->kj", ab, ac)
    ok = len2 > SMALL
    alpha = np.where(ok, dot / np.where(ok, len2, 1.0), 0.0)
    return np.clip(alpha, 0.0, 1.0)


def vertex_coefficients(alpha, joints, weights, mode: str = "paper", curve: Callable = theta) -> np.ndarray:
    """Eq. 5: each vertex's coefficient for each reference pose, from its skinning joints.

    ``mode="paper"``: ``beta_ik = sum over the joints j with w_ij > 0 of curve(alpha_kj)``;
    ``mode="weighted"``: each term weighted by ``w_ij``. Clamped to [0, 1]. The curve is applied
    once, to alpha (Eq. 5), not again to beta.

    Parameters
    ----------
    alpha : (K, J) float
    joints : (V, 4) int, indices into alpha's J axis
    weights : (V, 4) float

    Returns
    -------
    (V, K) float64 in [0, 1]
    """
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r} (use one of: {', '.join(MODES)})")
    a = np.asarray(curve(np.asarray(alpha, dtype=np.float64)), dtype=np.float64)  # (K, J)
    j = np.asarray(joints, dtype=np.int64)
    w = np.asarray(weights, dtype=np.float64)
    if mode == "paper":
        lam = w > 0
        # a joint listed twice counts once
        for s in range(1, j.shape[1]):
            for t in range(s):
                lam[:, s] &= ~((j[:, s] == j[:, t]) & lam[:, t])
        w = lam.astype(np.float64)
    terms = a[:, j] * w[None]  # (K, V, 4)
    return np.clip(terms.sum(axis=2).T, 0.0, 1.0)
