"""Bone positions for wrinkles, in the head bone's frame (so a rigid head motion moves nothing)."""

from __future__ import annotations

import numpy as np

from ..choices import BONE_POSITIONS
from ..errors import WrinklesError
from .skeleton import Skeleton

MODES = BONE_POSITIONS


def tail_offsets(skeleton: Skeleton) -> np.ndarray:
    """Each joint's tail in its own frame, ``(N, 3)``.

    The rest offset of its child joint (the mean of them when it has several); for a leaf, a point
    along its +Y axis (the bone axis of glTF exporters) as far as the joint is from its parent.
    """
    tails = np.zeros((len(skeleton), 3))
    for i in range(len(skeleton)):
        kids = skeleton.children(i)
        if len(kids):
            tails[i] = skeleton.rest_translation[kids].mean(axis=0)
        else:
            length = float(np.linalg.norm(skeleton.rest_translation[i])) or 0.01
            tails[i] = [0.0, length, 0.0]
    return tails


def bone_positions(world: np.ndarray, head: int, mode: str = "origin", tails: np.ndarray | None = None) -> np.ndarray:
    """Every node's position in the head bone's frame, ``(N, 3)``.

    Parameters
    ----------
    world : (N, 4, 4) world transforms from forward kinematics
    head : index of the head bone
    mode : "origin" (the joint origin, as in the paper) or "tail" (see :func:`tail_offsets`)
    """
    if mode not in MODES:
        raise WrinklesError(f"unknown bone position {mode!r} (use one of: {', '.join(MODES)})")
    try:
        to_head = np.linalg.inv(world[head])
    except np.linalg.LinAlgError:
        raise WrinklesError(f"the head bone (node {head}) has a singular transform (a scale of 0?)") from None
    if mode == "origin":
        points = world[:, :3, 3]
    elif tails is None:
        raise ValueError("tail positions need tail offsets (tail_offsets(skeleton))")
    else:
        points = np.einsum("nij,nj->ni", world[:, :3, :3], tails) + world[:, :3, 3]
    return points @ to_head[:3, :3].T + to_head[:3, 3]
