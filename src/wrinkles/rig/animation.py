"""Sampling glTF animations into poses: LINEAR (slerp for rotations), STEP and CUBICSPLINE."""

from __future__ import annotations

import numpy as np

from ..errors import WrinklesError
from ..io.gltf import Animation, Channel
from .skeleton import Pose
from .transforms import quat_normalize, slerp


def sample_channel(ch: Channel, t: float) -> np.ndarray:
    """The channel's value at time ``t`` (clamped to its key range)."""
    times = ch.times
    cubic = ch.interpolation == "CUBICSPLINE"
    values = ch.values[:, 1] if cubic else ch.values
    if len(times) == 0:
        raise WrinklesError("an animation channel has no keyframes")
    if t <= times[0] or len(times) == 1:
        return _finish(ch, values[0])
    if t >= times[-1]:
        return _finish(ch, values[-1])
    k = int(np.searchsorted(times, t, side="right") - 1)
    t0, t1 = times[k], times[k + 1]
    dt = t1 - t0
    u = (t - t0) / dt if dt > 0 else 0.0
    if ch.interpolation == "STEP":
        return _finish(ch, values[k])
    if cubic:
        v0, b0 = ch.values[k, 1], ch.values[k, 2]  # value and out-tangent of key k
        v1, a1 = ch.values[k + 1, 1], ch.values[k + 1, 0]  # value and in-tangent of key k + 1
        u2, u3 = u * u, u * u * u
        out = (2 * u3 - 3 * u2 + 1) * v0 + dt * (u3 - 2 * u2 + u) * b0 + (-2 * u3 + 3 * u2) * v1 + dt * (u3 - u2) * a1
        return _finish(ch, out)
    if ch.path == "rotation":
        return slerp(values[k], values[k + 1], u)
    return (1 - u) * values[k] + u * values[k + 1]


def _finish(ch: Channel, v: np.ndarray) -> np.ndarray:
    return quat_normalize(v) if ch.path == "rotation" else np.asarray(v, dtype=np.float64)


def sample_animation(animation: Animation, t: float, base: Pose) -> Pose:
    """The pose at time ``t``: ``base`` with every channel of the animation applied."""
    pose = base.copy()
    for ch in animation.channels:
        if ch.path == "weights":
            _sample_weights(pose, ch, t)
            continue
        if ch.path not in ("translation", "rotation", "scale") or ch.node >= len(pose.translation):
            continue
        v = sample_channel(ch, t)
        getattr(pose, ch.path)[ch.node] = v
        pose.use_rest_matrix[ch.node] = False
    return pose


def _sample_weights(pose: Pose, ch: Channel, t: float) -> None:
    """A ``weights`` channel: the morph weights of the node's mesh (ignored on a node with none)."""
    sk = pose.skeleton
    mesh = sk.node_meshes.get(ch.node) if ch.node < len(sk.names) else None
    if mesh is None or mesh not in sk.morph_names:
        return
    n = len(sk.morph_names[mesh])
    v = sample_channel(ch, t)
    if v.shape[-1] != n:
        raise WrinklesError(
            f"a weights animation of node {ch.node} has {v.shape[-1]} values per key; its mesh has {n} morph targets"
        )
    pose.morphs[mesh] = np.asarray(v, np.float64).copy()
