"""Skeletons, poses and forward kinematics.

A :class:`Skeleton` is the glTF node tree (joints are nodes): names, parents, rest local
transforms. A :class:`Pose` holds every node's local translation, rotation and scale; joints a
pose does not name keep their rest values. Forward kinematics uses pointer jumping (each pass
multiplies every inner node by the product at its ``2^s``-th ancestor: ``ceil(log2 depth)``
batched products, then one for the leaves), so it costs a few dozen NumPy calls whatever the
joint count (:meth:`Skeleton.world`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import WrinklesError
from .transforms import matrix_to_trs, quat_normalize, quat_to_matrix, trs_to_matrix

_EYE4 = np.eye(4)


def node_depths(parents: np.ndarray) -> np.ndarray:
    """Each node's depth (roots 0) from its parent index (-1 for roots), in linear time.

    A :class:`WrinklesError` when the parents hold a cycle (some node never reached from a root).
    """
    parents = np.asarray(parents, np.int64)
    n = len(parents)
    children: list[list[int]] = [[] for _ in range(n)]
    for i, p in enumerate(parents.tolist()):
        if p >= 0:
            children[p].append(i)
    depth = np.full(n, -1, np.int64)
    todo = np.flatnonzero(parents < 0).tolist()
    depth[todo] = 0
    while todo:
        i = todo.pop()
        for c in children[i]:
            depth[c] = depth[i] + 1
            todo.append(c)
    if (depth < 0).any():
        raise WrinklesError("the node tree has a cycle")
    return depth


def descendants(parents: np.ndarray, root: int) -> np.ndarray:
    """``root`` and every node below it, in linear time."""
    parents = np.asarray(parents, np.int64)
    children: list[list[int]] = [[] for _ in range(len(parents))]
    for i, p in enumerate(parents.tolist()):
        if p >= 0:
            children[p].append(i)
    out, todo = [], [root]
    while todo:
        i = todo.pop()
        out.append(i)
        todo.extend(children[i])
    return np.array(sorted(out), np.int64)


@dataclass
class Skeleton:
    """The node tree as arrays: names, parents and rest transforms, in node order."""

    names: list[str]
    parents: np.ndarray  # (N,) int, -1 for roots
    rest_translation: np.ndarray  # (N, 3)
    rest_rotation: np.ndarray  # (N, 4) x, y, z, w
    rest_scale: np.ndarray  # (N, 3)
    rest_matrix: np.ndarray  # (N, 4, 4) the rest local transforms as given
    matrix_only: np.ndarray  # (N,) bool: given as a matrix that TRS cannot reproduce
    levels: list[np.ndarray] = field(default_factory=list)  # node indices by depth
    # morph targets, by glTF mesh index: their names and the mesh's default weights (a rest pose
    # starts from these); empty for a character without morph targets
    morph_names: dict[int, list[str]] = field(default_factory=dict)
    morph_defaults: dict[int, np.ndarray] = field(default_factory=dict)
    node_meshes: dict[int, int] = field(default_factory=dict)  # node index -> its glTF mesh index

    def __post_init__(self):
        if not self.levels:
            depth = node_depths(self.parents)
            self.levels = [np.flatnonzero(depth == d) for d in range(depth.max() + 1 if len(depth) else 0)]
        self._index = {n: i for i, n in enumerate(self.names)}
        self._jumps = None

    @classmethod
    def from_nodes(cls, nodes, parents) -> Skeleton:
        """A skeleton from glTF nodes and their parent indices."""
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
        """The index of the node named ``name`` (a :class:`WrinklesError` if there is none)."""
        try:
            return self._index[name]
        except KeyError:
            raise WrinklesError(f"the skeleton has no joint named {name!r}") from None

    def children(self, i: int) -> np.ndarray:
        """The indices of node ``i``'s children."""
        return np.flatnonzero(self.parents == i)

    def rest_pose(self) -> Pose:
        """A new pose holding the rest transforms."""
        return Pose(
            self,
            self.rest_translation.copy(),
            self.rest_rotation.copy(),
            self.rest_scale.copy(),
            self.matrix_only.copy(),
            {m: w.astype(np.float64) for m, w in self.morph_defaults.items()},
        )

    def morph_target_names(self) -> list[str]:
        """Every morph target name of the character, once each, in mesh then target order."""
        return list(dict.fromkeys(n for names in self.morph_names.values() for n in names))

    def _plan(self):
        """Index arrays for :meth:`world`: the jumps over the inner nodes, then the leaves.

        Row N of the extended local array is an identity that stands above the roots.
        """
        n = len(self.names)
        has_child = np.zeros(n, bool)
        has_child[self.parents[self.parents >= 0]] = True
        inner = np.flatnonzero(has_child)
        leaves = np.flatnonzero(~has_child)
        pos = np.full(n, len(inner), np.int64)  # position among the inner nodes; len(inner) = identity
        pos[inner] = np.arange(len(inner))
        anc = np.append(
            np.where(self.parents[inner] < 0, len(inner), pos[np.maximum(self.parents[inner], 0)]), len(inner)
        )
        depth = max(len(self.levels) - 1, 1)
        jumps = []
        for _ in range(int(np.ceil(np.log2(depth + 1)))):
            jumps.append(anc)
            anc = anc[anc]
        leaf_parent = np.where(self.parents[leaves] < 0, len(inner), pos[np.maximum(self.parents[leaves], 0)])
        self._jumps = (np.append(inner, n), inner, leaves, jumps, leaf_parent)

    def world(self, local: np.ndarray) -> np.ndarray:
        """Forward kinematics: local ``(N, 4, 4)`` (or ``(N + 1, 4, 4)`` ending in an identity) to
        world ``(N, 4, 4)``.

        Pointer jumping over the nodes that have children: each pass multiplies every such node by
        the product accumulated at its ``2^s``-th ancestor, so a tree of depth D takes
        ``ceil(log2 D)`` batched products instead of D level-by-level ones; the leaves then take one
        more. Per-frame cost is a fixed two dozen NumPy calls.
        """
        n = len(self.names)
        if self._jumps is None:
            self._plan()
        assert self._jumps is not None
        inner_ext, inner, leaves, jumps, leaf_parent = self._jumps
        if len(local) == n:
            local = np.concatenate([local, np.eye(4)[None]])
        w = local.take(inner_ext, axis=0)
        for anc in jumps:
            w = np.matmul(w.take(anc, axis=0), w)
        out = np.empty((n, 4, 4))
        out[inner] = w[:-1]
        out[leaves] = np.matmul(w.take(leaf_parent, axis=0), local.take(leaves, axis=0))
        return out


@dataclass
class Pose:
    """Local transforms of every node of a skeleton."""

    skeleton: Skeleton
    translation: np.ndarray  # (N, 3)
    rotation: np.ndarray  # (N, 4) unit quaternions (normalise what you write here directly)
    scale: np.ndarray  # (N, 3)
    use_rest_matrix: np.ndarray  # (N,) bool
    morphs: dict[int, np.ndarray] = field(default_factory=dict)  # glTF mesh index -> (M,) morph weights

    def copy(self) -> Pose:
        """An independent copy of this pose."""
        return Pose(
            self.skeleton, self.translation.copy(), self.rotation.copy(), self.scale.copy(), self.use_rest_matrix.copy(),
            {m: w.copy() for m, w in self.morphs.items()},
        )  # fmt: skip

    def set_morph(self, name: str, weight: float) -> Pose:
        """Set the weight of the morph target ``name`` in every mesh that has one so named; returns self.

        A :class:`WrinklesError` naming it when no mesh has such a target.
        """
        found = False
        for mesh, names in self.skeleton.morph_names.items():
            for k, n in enumerate(names):
                if n == name:
                    self.morphs.setdefault(mesh, self.skeleton.morph_defaults[mesh].astype(np.float64))[k] = weight
                    found = True
        if not found:
            have = self.skeleton.morph_target_names()
            shown = ", ".join(have[:6]) + (f", ... ({len(have)} in all)" if len(have) > 6 else "")
            raise WrinklesError(f"no morph target named {name!r} (the character has: {shown or 'none'})")
        return self

    def morph_weights(self) -> dict[str, float]:
        """The non-zero morph weights by target name (a name shared by meshes: its largest weight)."""
        out: dict[str, float] = {}
        for mesh, w in self.morphs.items():
            for n, v in zip(self.skeleton.morph_names.get(mesh, []), w.tolist(), strict=False):
                if v != 0.0 and abs(v) > abs(out.get(n, 0.0)):
                    out[n] = float(v)
        return out

    def set(self, joint: int | str, translation=None, rotation=None, scale=None) -> Pose:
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

    def local_matrices(self, extended: bool = False) -> np.ndarray:
        """Local transforms ``(N, 4, 4)``; ``extended`` appends an identity row (for FK)."""
        n = len(self.translation)
        rot = quat_to_matrix(self.rotation, unit=True)  # kept unit by set(), sampling and rest_pose()
        m = np.empty((n + 1, 4, 4))
        m[:n, :3, :3] = rot * self.scale[:, None, :]
        m[:n, :3, 3] = self.translation
        m[:, 3] = (0.0, 0.0, 0.0, 1.0)
        m[n] = _EYE4
        if self.use_rest_matrix.any():
            m[:n][self.use_rest_matrix] = self.skeleton.rest_matrix[self.use_rest_matrix]
        return m if extended else m[:n]

    def world(self) -> np.ndarray:
        """World transforms ``(N, 4, 4)`` of every node (forward kinematics)."""
        return self.skeleton.world(self.local_matrices(extended=True))


def mix_poses(a: Pose, b: Pose, t: float) -> Pose:
    """The pose a fraction ``t`` of the way from ``a`` to ``b`` (lerp, quaternion slerp)."""
    from .transforms import slerp

    out = a.copy()
    out.translation = (1 - t) * a.translation + t * b.translation
    out.scale = (1 - t) * a.scale + t * b.scale
    out.rotation = slerp(a.rotation, b.rotation, np.full(len(a.rotation), float(t)))
    out.use_rest_matrix = a.use_rest_matrix & b.use_rest_matrix
    for m in set(a.morphs) | set(b.morphs):
        wa = a.morphs[m] if m in a.morphs else b.morphs[m]
        wb = b.morphs[m] if m in b.morphs else wa
        out.morphs[m] = (1 - t) * wa + t * wb
    return out


def expression_cycle(rest: Pose, targets: list[Pose], frames: int):
    """``frames`` poses going from ``rest`` to each target and back in turn (a raised-cosine ease),
    as ``(index of the target, pose)`` pairs.

    Parameters
    ----------
    rest : Pose
        The pose to start and end at.
    targets : list of Pose
        The poses to visit in turn.
    frames : int
        Frames in all, shared evenly among the targets (each there and back).

    Returns
    -------
    iterator of (int, Pose)
    """
    for i in range(frames):
        x = i / frames * len(targets)
        k = int(x)
        w = 0.5 - 0.5 * np.cos(2 * np.pi * (x - k))
        yield k, mix_poses(rest, targets[k], w)
