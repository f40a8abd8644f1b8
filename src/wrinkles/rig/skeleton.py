"""Skeletons, poses and forward kinematics.

A :class:`Skeleton` is the glTF node tree (joints are nodes): names, parents, rest local
transforms. A :class:`Pose` holds every node's local translation, rotation and scale; joints a
pose does not name keep their rest values. Forward kinematics runs level by level (all nodes of
one depth in one batched product), so it costs a few dozen NumPy calls whatever the joint count.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import WrinklesError
from .transforms import matrix_to_trs, quat_normalize, trs_to_matrix


@dataclass
class Skeleton:
    names: list[str]
    parents: np.ndarray  # (N,) int, -1 for roots
    rest_translation: np.ndarray  # (N, 3)
    rest_rotation: np.ndarray  # (N, 4) x, y, z, w
    rest_scale: np.ndarray  # (N, 3)
    rest_matrix: np.ndarray  # (N, 4, 4) the rest local transforms as given
    matrix_only: np.ndarray  # (N,) bool: given as a matrix that TRS cannot reproduce
    levels: list[np.ndarray] = field(default_factory=list)  # node indices by depth

    def __post_init__(self):
        if not self.levels:
            depth = np.zeros(len(self.parents), int)
            for i in range(len(self.parents)):
                j, d = i, 0
                while self.parents[j] >= 0:
                    j, d = self.parents[j], d + 1
                    if d > len(self.parents):
                        raise WrinklesError("the node tree has a cycle")
                depth[i] = d
            self.levels = [np.flatnonzero(depth == d) for d in range(depth.max() + 1 if len(depth) else 0)]
        self._index = {n: i for i, n in enumerate(self.names)}

    @classmethod
    def from_nodes(cls, nodes, parents) -> "Skeleton":
        n = len(nodes)
        t, r, s = np.zeros((n, 3)), np.tile([0, 0, 0, 1.0], (n, 1)), np.ones((n, 3))
        mats = np.zeros((n, 4, 4))
        matrix_only = np.zeros(n, bool)
        for i, node in enumerate(nodes):
            if node.matrix is not None:
                ti, ri, si, exact = matrix_to_trs(node.matrix)
                t[i], r[i], s[i] = ti, ri, si
                mats[i] = node.matrix
                matrix_only[i] = not exact
            else:
                t[i], r[i], s[i] = node.translation, quat_normalize(node.rotation), node.scale
                mats[i] = trs_to_matrix(t[i], r[i], s[i])
        return cls([nd.name for nd in nodes], np.asarray(parents, np.int64), t, r, s, mats, matrix_only)

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise WrinklesError(f"the skeleton has no joint named {name!r}") from None

    def children(self, i: int) -> np.ndarray:
        return np.flatnonzero(self.parents == i)

    def rest_pose(self) -> "Pose":
        return Pose(self, self.rest_translation.copy(), self.rest_rotation.copy(), self.rest_scale.copy(),
                    self.matrix_only.copy())

    def world(self, local: np.ndarray) -> np.ndarray:
        """Forward kinematics: local ``(N, 4, 4)`` to world ``(N, 4, 4)``."""
        world = np.empty_like(local)
        if not self.levels:
            return world
        world[self.levels[0]] = local[self.levels[0]]
        for lv in self.levels[1:]:
            world[lv] = world[self.parents[lv]] @ local[lv]
        return world


@dataclass
class Pose:
    """Local transforms of every node of a skeleton."""

    skeleton: Skeleton
    translation: np.ndarray  # (N, 3)
    rotation: np.ndarray  # (N, 4)
    scale: np.ndarray  # (N, 3)
    use_rest_matrix: np.ndarray  # (N,) bool

    def copy(self) -> "Pose":
        return Pose(self.skeleton, self.translation.copy(), self.rotation.copy(), self.scale.copy(),
                    self.use_rest_matrix.copy())

    def set(self, joint: int | str, translation=None, rotation=None, scale=None) -> "Pose":
        """Set a joint's local transform components (others keep their value); returns self."""
        i = self.skeleton.index(joint) if isinstance(joint, str) else int(joint)
        if translation is not None:
            self.translation[i] = translation
        if rotation is not None:
            self.rotation[i] = quat_normalize(np.asarray(rotation, np.float64))
        if scale is not None:
            self.scale[i] = scale
        self.use_rest_matrix[i] = False
        return self

    def local_matrices(self) -> np.ndarray:
        m = trs_to_matrix(self.translation, self.rotation, self.scale)
        if self.use_rest_matrix.any():
            m[self.use_rest_matrix] = self.skeleton.rest_matrix[self.use_rest_matrix]
        return m

    def world(self) -> np.ndarray:
        """World transforms ``(N, 4, 4)`` of every node (forward kinematics)."""
        return self.skeleton.world(self.local_matrices())
