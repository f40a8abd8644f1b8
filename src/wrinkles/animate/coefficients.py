"""The runtime maths of section 4: Eq. 4 (bone influence), Eq. 5 (vertex coefficients), Eq. 6
(the modulation curve). Pure NumPy; the GLSL of the renderer mirrors it."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..choices import COEFFICIENT_MODES

MODES = COEFFICIENT_MODES
SMALL = 1e-9  # |AC|^2 below this (in squared scene units): the bone says nothing about the pose


def theta(x):
    """Eq. 6: ``(cos(pi * (1 + x)) + 1) / 2``, from 0 at 0 to 1 at 1, flat at both ends.

    Parameters
    ----------
    x : float or array
        Progress toward a reference pose (Eq. 5's beta), clamped to [0, 1] first.

    Returns
    -------
    float64 array of ``x``'s shape
        The wrinkle map's weight, in [0, 1].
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
    return BoneInfluence(neutral, reference)(current)


class BoneInfluence:
    """Eq. 4 with the constant part done once: ``AC`` and ``1 / |AC|^2`` (0 where the bone does not
    move). ``BoneInfluence(neutral, reference)(current)`` equals :func:`bone_influence`; per frame
    it costs a subtraction, one product and a clip.
    """

    def __init__(self, neutral, reference):
        self.neutral = np.asarray(neutral, dtype=np.float64)
        self.ac = np.asarray(reference, dtype=np.float64) - self.neutral[None]
        len2 = np.einsum("kjc,kjc->kj", self.ac, self.ac)
        ok = len2 > SMALL
        self.inv_len2 = np.where(ok, 1.0 / np.where(ok, len2, 1.0), 0.0)

    def __call__(self, current) -> np.ndarray:
        """Eq. 4 for the current bone positions ``(J, 3)``: alpha ``(K, J)`` in [0, 1]."""
        ab = np.asarray(current, dtype=np.float64) - self.neutral
        return np.clip(np.einsum("jc,kjc->kj", ab, self.ac) * self.inv_len2, 0.0, 1.0)


class VertexCoefficients:
    """Eq. 5 with the per-mesh part done once: the slots' joints and their lambda (or weights).

    ``VertexCoefficients(joints, weights, mode)(alpha, curve)`` equals
    :func:`vertex_coefficients`; per frame it costs four row gathers and a clip.
    """

    def __init__(self, joints, weights, mode: str = "paper"):
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r} (use one of: {', '.join(MODES)})")
        self.mode = mode
        self.joints = np.ascontiguousarray(np.asarray(joints).T)  # (4, V), slots contiguous
        wt = np.ascontiguousarray(np.asarray(weights, dtype=np.float64).T)
        if mode == "paper":
            lam = wt > 0
            # a joint listed twice counts once
            for s in range(1, self.joints.shape[0]):
                for t in range(s):
                    lam[s] &= (self.joints[s] != self.joints[t]) | ~lam[t]
            wt = lam.astype(np.float64)
        # float32, as the GPU path: half the memory traffic, and NumPy's broadcast multiply is
        # several times faster on it than on float64
        self.factors = [np.ascontiguousarray(wt[s][:, None], dtype=np.float32) for s in range(wt.shape[0])]

    def __call__(self, alpha, curve: Callable = theta) -> np.ndarray:
        """Eq. 5 for alpha ``(K, J)`` eased by ``curve``: beta ``(V, K)`` float32 in [0, 1]."""
        at = np.ascontiguousarray(np.asarray(curve(np.asarray(alpha, dtype=np.float64)), dtype=np.float32).T)
        out = at.take(self.joints[0], axis=0) * self.factors[0]
        for s in range(1, len(self.factors)):
            out += at.take(self.joints[s], axis=0) * self.factors[s]
        return np.clip(out, 0.0, 1.0, out=out)


def vertex_coefficients(alpha, joints, weights, mode: str = "paper", curve: Callable = theta) -> np.ndarray:
    """Eq. 5: each vertex's coefficient for each reference pose, from its skinning joints.

    ``mode="paper"``: ``beta_ik = sum over the joints j with w_ij > 0 of curve(alpha_kj)``;
    ``mode="weighted"``: each term weighted by ``w_ij``. Clamped to [0, 1]. The curve is applied
    once, to alpha (Eq. 5), not again to beta. A joint listed in two slots counts once.

    Parameters
    ----------
    alpha : (K, J) float
    joints : (V, 4) int, indices into alpha's J axis
    weights : (V, 4) float

    Returns
    -------
    (V, K) float32 in [0, 1]
    """
    return VertexCoefficients(joints, weights, mode)(alpha, curve)


# Eq. 4 for morph targets: the region of a reference pose is where its own displacement is large.
# Below MORPH_REGION[0] of the pose's largest displacement a vertex gets no coefficient, above
# MORPH_REGION[1] all of it (a smoothstep between: no seam where the region ends). Chosen on a
# scanned head (ICT FaceKit, whose sculpts move the whole face a little) and an artist's rig
# (Rocketbox, local shapes): docs/guide/morphs.md has the table.
MORPH_REGION = (0.1, 0.25)


class MorphInfluence:
    """Eq. 4 with each vertex its own bone, for faces driven by morph targets.

    With ``delta_uv`` target u's displacement of vertex v, ``W_ku`` reference pose k's weight of
    target u (from the neutral's) and ``D_vk = sum_u W_ku delta_uv`` the vertex's displacement in
    pose k (in bind space, before skinning)::

        c_kuv    = delta_uv . D_vk / |D_vk|^2                  for the targets u that pose k uses
        alpha_vk = clamp(sum_u w_u c_kuv, 0, 1),    beta_vk = curve(alpha_vk) * r_vk

    where ``w_u`` is the current weight of target u from the neutral's. Only pose k's own targets
    count toward it, as only the bones a reference pose moves count in the bones' Eq. 4: a smile
    that lifts the lower eyelids gives a brow pose nothing, though the brows' pose lifts them too.
    At the reference pose alpha is 1; it is linear in the weights. The region ``r_vk`` rises from 0
    to 1 as ``|D_vk|`` goes from ``MORPH_REGION[0]`` to ``MORPH_REGION[1]`` of the pose's largest
    ``|D_vk|``. Dot products and their ratio do not change under the rigid motion (and uniform
    scale) from bind space to the head bone's frame.

    Parameters
    ----------
    deltas : (U, V, 3) float
        Every target's displacement of every vertex (zero on the vertices of meshes it is not in).
    reference : (K, U) float
        Each reference pose's weights, from the neutral's.
    region : (float, float)
        Where the region starts and where it is whole, as fractions of the pose's largest displacement.
    """

    def __init__(self, deltas, reference, region: tuple[float, float] = MORPH_REGION):
        deltas = np.asarray(deltas, dtype=np.float64)
        self.reference = np.asarray(reference, dtype=np.float64)
        ref = np.einsum("ku,uvc->kvc", self.reference, deltas)  # D (K, V, 3)
        len2 = np.einsum("kvc,kvc->kv", ref, ref)
        top = np.sqrt(len2.max(axis=1, initial=0.0))[:, None]  # (K, 1)
        rel = np.sqrt(len2) / np.where(top > 0, top, 1.0)
        lo, hi = region
        x = np.clip((rel - lo) / (hi - lo), 0.0, 1.0)
        self.region = np.where(top > 0, x * x * (3.0 - 2.0 * x), 0.0)  # (K, V)
        ok = self.region > 0
        a = ref * np.where(ok, 1.0 / np.where(ok, len2, 1.0), 0.0)[..., None]  # D / |D|^2 (K, V, 3)
        self.c = np.einsum("uvc,kvc->kuv", deltas, a) * (self.reference != 0)[..., None]  # (K, U, V)

    def alpha(self, weights) -> np.ndarray:
        """Eq. 4 per vertex for the current weights ``(U,)`` (from the neutral's): ``(V, K)``."""
        w = np.asarray(weights, dtype=np.float64)
        return np.clip(np.einsum("u,kuv->vk", w, self.c), 0.0, 1.0)

    def __call__(self, weights, curve: Callable = theta) -> np.ndarray:
        """The morph coefficients ``(V, K)`` float32: ``curve(alpha) * region`` (``curve`` on the
        poses' axis first, as a per-pose :class:`~wrinkles.animate.curves.PoseCurves` takes it)."""
        return (np.asarray(curve(self.alpha(weights).T), np.float64) * self.region).T.astype(np.float32)


def combine(bones: np.ndarray, morphs: np.ndarray) -> np.ndarray:
    """A vertex's coefficient on a rig with bones and morph targets: the larger of the bone term
    (Eq. 5) and the morph term (:class:`MorphInfluence`): a pose reached by either part shows
    whole, and one whose bones and morph targets both move is not counted twice (a sum would show
    it whole halfway there)."""
    return np.maximum(bones, morphs)
