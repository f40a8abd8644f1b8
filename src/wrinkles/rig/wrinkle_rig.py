"""A character with its reference poses: per frame, forward kinematics and Eq. 4 on the CPU;
Eq. 5 per vertex (here in NumPy, the reference for the GPU path); for morph targets, Eq. 4 per
vertex (:class:`~wrinkles.animate.MorphInfluence`), combined with the bones' term."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..animate import BoneInfluence, MorphInfluence, VertexCoefficients, combine, theta
from ..errors import WrinklesError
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
    morph : MorphInfluence or None
        Eq. 4 per vertex, where some reference pose sets morph weights.
    morph_targets : list of (int, int)
        The targets the reference poses use, as (glTF mesh, target index): the axis U of ``morph``.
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
    morph: MorphInfluence | None = field(default=None, repr=False)
    morph_targets: list[tuple[int, int]] = field(default_factory=list, repr=False)

    @classmethod
    def build(
        cls, character: Character, poses: PosesFile, head_bone: str | None = None, bone_position: str | None = None
    ) -> WrinkleRig:
        """The rig of ``character`` for the reference poses of ``poses`` (Eq. 4 terms precomputed)."""
        head = head_of(character, head_bone or poses.head_bone)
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
        rig = cls(character, poses, head, mode, [r.name for r in poses.reference_poses], refs, neutral, ref_pos, tails)
        used = sorted({(m, int(i)) for p in refs for m in rest.morphs for i in np.flatnonzero(_offsets(p, rest, m))})
        if used:
            rig.morph_targets = used
            rig.morph = MorphInfluence(rig.target_deltas(), np.stack([rig.morph_offsets(p) for p in refs]))
        return rig

    def target_deltas(self) -> np.ndarray:
        """The used targets' position deltas over every vertex (all primitives, concatenated), ``(U, V, 3)``."""
        prims = self.character.primitives
        out = np.zeros((len(self.morph_targets), sum(len(p.positions) for p in prims), 3))
        start = 0
        for p in prims:
            n = len(p.positions)
            for u, (mesh, i) in enumerate(self.morph_targets):
                if p.mesh_index == mesh and p.morph_positions is not None:
                    out[u, start : start + n] = p.morph_positions[i]
            start += n
        return out

    def morph_offsets(self, pose: Pose) -> np.ndarray:
        """The used targets' weights in ``pose`` from the neutral's (the rest pose's), ``(U,)``."""
        rest = self._rest_morphs
        return np.array([pose.morphs.get(m, rest[m])[i] - rest[m][i] for m, i in self.morph_targets], np.float64)

    def positions(self, pose: Pose) -> np.ndarray:
        """Every node's bone position in the head bone's frame for ``pose``, ``(N, 3)``."""
        return bone_positions(pose.world(), self.head, self.bone_position, self.tails)

    def __post_init__(self):
        self._influence = BoneInfluence(self.neutral_positions, self.reference_positions)
        self._rest_morphs = self.character.skeleton.rest_pose().morphs
        self._vc: dict = {}

    def alpha(self, pose: Pose) -> np.ndarray:
        """Eq. 4 for every node and reference pose, ``(K, N)``."""
        return self._influence(self.positions(pose))

    def coefficients(self, pose: Pose, mode: str = "paper", curve=theta) -> np.ndarray:
        """Eq. 5 for every skinned vertex (all primitives, concatenated), ``(V, K)``; on a rig
        whose reference poses set morph weights, combined with the morph term (:func:`combine`)."""
        if mode not in self._vc:
            self._vc[mode] = VertexCoefficients(*self.character.all_joints_weights(), mode=mode)
        beta = self._vc[mode](self.alpha(pose), curve)
        if self.morph is not None:
            beta = combine(beta, self.morph(self.morph_offsets(pose), curve))
        return beta

    def file_order(self, per_vertex: np.ndarray) -> np.ndarray:
        """Per-vertex rows ``(V, ...)`` of the drawn primitives laid out in the file's order: every
        glTF mesh, then its primitives, then their vertices (as ``info`` counts them); zeros for
        a primitive not drawn (a mesh with no skin and no morph target), float32."""
        data = self.character.data
        starts = np.cumsum([0] + [len(p.positions) for p in self.character.primitives])
        drawn: dict[tuple[int, int], int] = {}
        for i, p in enumerate(self.character.primitives):
            drawn.setdefault((p.mesh_index, p.prim_index), i)
        rows = []
        for mi, m in enumerate(data.meshes):
            for k, q in enumerate(m.primitives):
                if (mi, k) not in drawn:
                    rows.append(np.zeros((len(q.positions), *per_vertex.shape[1:]), np.float32))
                else:
                    i = drawn[(mi, k)]
                    rows.append(per_vertex[starts[i] : starts[i + 1]].astype(np.float32))
        return np.concatenate(rows) if rows else np.zeros((0, *per_vertex.shape[1:]), np.float32)

    def morph_coefficients(self, pose: Pose, curve=theta) -> np.ndarray | None:
        """The morph term alone, ``(V, K)`` (None when no reference pose sets morph weights)."""
        return None if self.morph is None else self.morph(self.morph_offsets(pose), curve)


def _offsets(pose: Pose, rest: Pose, mesh: int) -> np.ndarray:
    """A pose's weights of one mesh's targets from the rest pose's."""
    return pose.morphs.get(mesh, rest.morphs[mesh]) - rest.morphs[mesh]


def head_of(character: Character, name: str | None) -> int:
    """The head bone; on a face with morph targets and no head bone, its first mesh node.

    Parameters
    ----------
    character : Character
    name : str or None
        The head bone's name (None: found by name, :meth:`Character.find_head`).

    Returns
    -------
    int
        The node index Eq. 4's positions are taken relative to.
    """
    try:
        return character.find_head(name)
    except WrinklesError:
        if name is not None or not character.has_morphs:
            raise
        return int(character.primitives[0].node)
