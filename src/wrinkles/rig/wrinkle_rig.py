"""A character with its reference poses: per frame, forward kinematics and Eq. 4 on the CPU;
Eq. 5 per vertex (here in NumPy, the reference for the GPU path)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..animate import BoneInfluence, VertexCoefficients, theta
from .bones import bone_positions, tail_offsets
from .character import Character
from .poses import PosesFile
from .skeleton import Pose


@dataclass
class WrinkleRig:
    """A character with its reference poses, ready for Eq. 4 and 5 every frame.

    Attributes
    ----------
    character : Character
        The glTF character.
    poses : PosesFile
        The poses file it was built from.
    head : int
        The head bone's joint index; positions are taken in its frame.
    bone_position : {"origin", "tail"}
        A bone's position for Eq. 4.
    reference_names : list of str
        The reference poses' names.
    reference_local : list of Pose
        Each reference pose, resolved.
    neutral_positions : (J, 3) float
        Each bone's position at rest, in the head frame.
    reference_positions : (K, J, 3) float
        Each bone's position in each reference pose, in the head frame.
    tails : (J, 3) float or None
        The tail offsets, with ``bone_position="tail"``.
    """

    character: Character
    poses: PosesFile
    head: int
    bone_position: str
    reference_names: list[str]
    reference_local: list[Pose]
    neutral_positions: np.ndarray  # (N, 3) in the head frame
    reference_positions: np.ndarray  # (K, N, 3)
    tails: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def build(
        cls, character: Character, poses: PosesFile, head_bone: str | None = None, bone_position: str | None = None
    ) -> WrinkleRig:
        """The rig of ``character`` for the reference poses of ``poses`` (Eq. 4 terms precomputed)."""
        head = character.find_head(head_bone or poses.head_bone)
        mode = bone_position or poses.bone_position
        tails = tail_offsets(character.skeleton) if mode == "tail" else None
        rest = character.skeleton.rest_pose()
        refs = [r.pose.resolve(character, f"reference pose {r.name!r}") for r in poses.reference_poses]
        neutral = bone_positions(rest.world(), head, mode, tails)
        ref_pos = (
            np.stack([bone_positions(p.world(), head, mode, tails) for p in refs])
            if refs
            else np.zeros((0, *neutral.shape))
        )
        return cls(character, poses, head, mode, [r.name for r in poses.reference_poses], refs, neutral, ref_pos, tails)

    def positions(self, pose: Pose) -> np.ndarray:
        """Every node's bone position in the head bone's frame for ``pose``, ``(N, 3)``."""
        return bone_positions(pose.world(), self.head, self.bone_position, self.tails)

    def __post_init__(self):
        self._influence = BoneInfluence(self.neutral_positions, self.reference_positions)
        self._vc: dict = {}

    def alpha(self, pose: Pose) -> np.ndarray:
        """Eq. 4 for every node and reference pose, ``(K, N)``."""
        return self._influence(self.positions(pose))

    def coefficients(self, pose: Pose, mode: str = "paper", curve=theta) -> np.ndarray:
        """Eq. 5 for every skinned vertex (all primitives, concatenated), ``(V, K)``."""
        if mode not in self._vc:
            self._vc[mode] = VertexCoefficients(*self.character.all_joints_weights(), mode=mode)
        return self._vc[mode](self.alpha(pose), curve)
