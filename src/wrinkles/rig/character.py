"""A skinned character from a glTF file: skeleton, skinned primitives, linear blend skinning.

This NumPy skinning is the reference the GPU renderer is tested against.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import WrinklesError
from ..io.gltf import Animation, GltfData, Material, Skin, Texture, load_gltf
from .animation import sample_animation
from .skeleton import Pose, Skeleton
from .transforms import transform_points

HEAD_NAMES = ("head",)


@dataclass
class SkinnedPrimitive:
    """One primitive of a skinned mesh, with its joints as skeleton (node) indices."""

    mesh: str
    node: int
    skin: int
    positions: np.ndarray  # (V, 3) bind-space positions
    triangles: np.ndarray  # (T, 3)
    joints: np.ndarray  # (V, 4) indices into the skin's joint list
    weights: np.ndarray  # (V, 4)
    node_joints: np.ndarray  # (V, 4) skeleton node indices
    normals: np.ndarray | None = None
    tangents: np.ndarray | None = None
    uvs: np.ndarray | None = None
    material: int | None = None
    mesh_index: int = -1  # the glTF mesh and its primitive this one comes from
    prim_index: int = 0
    # morph targets: (M, V, 3) deltas (None: the mesh has none, or none of this attribute)
    morph_positions: np.ndarray | None = None
    morph_normals: np.ndarray | None = None
    morph_tangents: np.ndarray | None = None

    def morph_weights(self, pose: Pose) -> np.ndarray | None:
        """This primitive's morph weights ``(M,)`` in ``pose`` (None without morph targets)."""
        if self.morph_positions is None and self.morph_normals is None:
            return None
        w = pose.morphs.get(self.mesh_index)
        deltas = self.morph_positions if self.morph_positions is not None else self.morph_normals
        assert deltas is not None
        return np.zeros(len(deltas)) if w is None else w

    def displacement(self, weights: np.ndarray | None, which: str = "positions") -> np.ndarray | None:
        """The morph targets' ``sum_m w_m delta_m`` of positions, normals or tangents, ``(V, 3)``,
        over the non-zero weights only (None when nothing moves)."""
        deltas = getattr(self, f"morph_{which}")
        if weights is None or deltas is None:
            return None
        nz = np.flatnonzero(weights)
        if not len(nz):
            return None
        return np.einsum("m,mvc->vc", np.asarray(weights, np.float64)[nz], deltas[nz].astype(np.float64))

    def morphed(self, pose: Pose) -> tuple[np.ndarray, np.ndarray | None]:
        """Bind-space positions and normals with the pose's morph weights applied (glTF's order:
        morph targets first, then skinning); the normals renormalised."""
        w = self.morph_weights(pose)
        d = self.displacement(w)
        pos = self.positions if d is None else self.positions + d
        dn = self.displacement(w, "normals")
        nrm = self.normals
        if dn is not None and nrm is not None:
            nrm = nrm + dn
            nrm = nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
        return pos, nrm


@dataclass
class Character:
    """A rigged character: skeleton, skins, skinned primitives, animations, materials, textures."""

    path: Path
    skeleton: Skeleton
    skins: list[Skin]
    primitives: list[SkinnedPrimitive]
    animations: list[Animation]
    materials: list[Material]
    textures: list[Texture]
    data: GltfData = field(repr=False)

    @property
    def joint_nodes(self) -> np.ndarray:
        """Skeleton indices of every node used as a joint by some skin, sorted."""
        if not self.skins:
            return np.zeros(0, np.int64)
        return np.unique(np.concatenate([s.joints for s in self.skins]))

    def animation(self, name: str) -> Animation:
        """The animation named ``name`` (a :class:`WrinklesError` naming those there are, if none)."""
        for a in self.animations:
            if a.name == name:
                return a
        names = ", ".join(a.name for a in self.animations) or "none"
        raise WrinklesError(f"{self.path.name} has no animation {name!r} (it has: {names})")

    def pose_at(self, animation: str, time: float) -> Pose:
        """The skeleton pose of an animation at ``time`` seconds."""
        return sample_animation(self.animation(animation), float(time), self.skeleton.rest_pose())

    @property
    def has_morphs(self) -> bool:
        """Whether some drawn primitive has morph targets."""
        return any(p.morph_positions is not None or p.morph_normals is not None for p in self.primitives)

    def require_skin(self) -> Character:
        """This character, or a :class:`WrinklesError` when it has nothing to drive: no skinned
        mesh and no mesh with morph targets."""
        if not self.primitives:
            raise WrinklesError(
                f"{self.path.name} has no skinned mesh (no skin with joints and weights) and no morph targets"
            )
        return self

    def find_head(self, name: str | None = None) -> int:
        """The head bone: by name when given, else the joint whose name says head."""
        sk = self.skeleton
        if name is not None:
            return sk.index(name)
        joints = set(self.joint_nodes.tolist()) or set(range(len(sk)))
        cands = [i for i in joints if any(h in sk.names[i].lower() for h in HEAD_NAMES)]
        # prefer the plainest name ("Head", "Bip01 Head") over "HeadTop_End" and the like
        cands.sort(key=lambda i: (not sk.names[i].lower().rstrip("_").endswith("head"), len(sk.names[i]), i))
        if not cands:
            raise WrinklesError(f"{self.path.name}: no joint is named like a head; give --head-bone NAME")
        return cands[0]

    def bind_pose(self, skin: int = 0) -> Pose:
        """The pose the skin was bound in, from its inverse bind matrices.

        Joints get world transforms ``G @ inv(IBM_j)``, with ``G`` chosen so that the skin's first
        root joint keeps its rest transform; skinning this pose gives ``G`` applied to the bind
        positions. Many files' rest pose already is the bind pose; some (RobotExpressive) are not.
        """
        from .transforms import matrix_to_trs

        s = self.skins[skin]
        sk = self.skeleton
        rest_world = sk.rest_pose().world()
        joint_set = set(s.joints.tolist())
        roots = [k for k, j in enumerate(s.joints) if sk.parents[j] not in joint_set]
        g = rest_world[s.joints[roots[0]]] @ s.inverse_bind[roots[0]]
        bind_world = rest_world.copy()
        try:
            bind_world[s.joints] = g @ np.linalg.inv(s.inverse_bind)
        except np.linalg.LinAlgError:
            raise WrinklesError(f"{self.path.name}: skin {skin} has a singular inverse bind matrix") from None
        pose = sk.rest_pose()
        for j in s.joints:
            p = sk.parents[j]
            parent = bind_world[p] if p >= 0 else np.eye(4)
            if abs(np.linalg.det(parent[:3, :3])) < 1e-300:
                raise WrinklesError(
                    f"{self.path.name}: joint {sk.names[j]!r} has a parent with a singular bind transform"
                )
            t, r, sc, _ = matrix_to_trs(np.linalg.inv(parent) @ bind_world[j])
            pose.set(int(j), translation=t, rotation=r, scale=sc)
        return pose

    def skin_matrices(self, world: np.ndarray, skin: int) -> np.ndarray:
        """Skinning matrices of one skin: joint world transforms times inverse bind matrices."""
        s = self.skins[skin]
        return world[s.joints] @ s.inverse_bind

    def skinned_positions(self, pose: Pose) -> list[np.ndarray]:
        """Linear blend skinning of every skinned primitive, ``(V, 3)`` each, in world space."""
        world = pose.world()
        mats = {i: self.skin_matrices(world, i) for i in {p.skin for p in self.primitives}}
        return [lbs(p.morphed(pose)[0], p.joints, p.weights, mats[p.skin]) for p in self.primitives]

    def all_joints_weights(self) -> tuple[np.ndarray, np.ndarray]:
        """Node joints and weights of every skinned vertex, concatenated over the primitives."""
        if not self.primitives:
            return np.zeros((0, 4), np.int64), np.zeros((0, 4), np.float32)
        return (
            np.concatenate([p.node_joints for p in self.primitives]),
            np.concatenate([p.weights for p in self.primitives]),
        )


def lbs(positions: np.ndarray, joints: np.ndarray, weights: np.ndarray, matrices: np.ndarray) -> np.ndarray:
    """Linear blend skinning: ``sum_k w_k * M[j_k] @ p``.

    Parameters
    ----------
    positions : (V, 3) float
    joints : (V, 4) int, indices into ``matrices``
    weights : (V, 4) float
    matrices : (J, 4, 4) float, joint world transform times inverse bind matrix
    """
    blended = np.einsum("vk,vkij->vij", weights.astype(np.float64), matrices[joints])
    return transform_points(blended, positions)


def load_character(
    path: str | os.PathLike, allow_outside_uris: bool = False, static_meshes: bool | None = None
) -> Character:
    """Read a glTF character. A mesh without a skin is kept when ``static_meshes`` is true, and by
    default (None) when it has morph targets; it then gets a
    skin of its own node alone (weight 1, identity bind), so it is drawn where the node places it
    (a scanned head with sculpted expressions and no skeleton, for one).

    ``allow_outside_uris``: read external files outside the asset's folder (trusted assets only).

    Parameters
    ----------
    path : str or path
        A ``.gltf`` or ``.glb``.
    allow_outside_uris : bool
        Read external files outside the asset's folder.
    static_meshes : bool or None
        Keep meshes without a skin, each skinned to its own node (None: those with morph targets).

    Returns
    -------
    Character
        The skinned primitives, the skeleton (with the morph targets' names and default weights),
        skins, animations, materials and textures.

    Raises
    ------
    WrinklesError
        A bad file.
    """
    data = load_gltf(path, allow_outside_uris)
    skeleton = Skeleton.from_nodes(data.nodes, data.parents)
    for ni, node in enumerate(data.nodes):
        if node.mesh is not None:
            skeleton.node_meshes[ni] = node.mesh
    for mi, m in enumerate(data.meshes):
        if m.target_names:
            skeleton.morph_names[mi] = list(m.target_names)
            skeleton.morph_defaults[mi] = np.asarray(m.weights, np.float64)
    prims: list[SkinnedPrimitive] = []
    skins = list(data.skins)
    for ni, node in enumerate(data.nodes):
        if node.mesh is None:
            continue
        mesh = data.meshes[node.mesh]
        if node.skin is None:
            keep = static_meshes if static_meshes is not None else bool(mesh.target_names)
            if keep:
                skins.append(Skin(f"static {node.name}", np.array([ni]), np.eye(4)[None], None))
                prims += [
                    _static_primitive(mesh, node.mesh, k, p, ni, len(skins) - 1) for k, p in enumerate(mesh.primitives)
                ]
            continue
        skin = data.skins[node.skin]
        for k, p in enumerate(mesh.primitives):
            if p.joints is None or p.weights is None:
                continue
            _check_skin_data(data.path, p, len(skin.joints))
            prims.append(
                SkinnedPrimitive(
                    mesh=mesh.name, node=ni, skin=node.skin, positions=p.positions, triangles=p.triangles,
                    joints=p.joints, weights=p.weights, node_joints=skin.joints[p.joints], normals=p.normals,
                    tangents=p.tangents, uvs=p.uvs, material=p.material, mesh_index=node.mesh, prim_index=k,
                    morph_positions=p.morph_positions, morph_normals=p.morph_normals, morph_tangents=p.morph_tangents,
                )
            )  # fmt: skip
    return Character(Path(path), skeleton, skins, prims, data.animations, data.materials, data.textures, data)


def _static_primitive(mesh, mesh_index: int, k: int, p, node: int, skin: int) -> SkinnedPrimitive:
    """An unskinned primitive, skinned to its own node alone (weight 1)."""
    n = len(p.positions)
    w = np.zeros((n, 4), np.float32)
    w[:, 0] = 1.0
    return SkinnedPrimitive(
        mesh.name, node, skin, p.positions, p.triangles, np.zeros((n, 4), np.int64), w, np.full((n, 4), node),
        p.normals, p.tangents, p.uvs, p.material, mesh_index, k, p.morph_positions, p.morph_normals, p.morph_tangents,
    )  # fmt: skip


def _check_skin_data(path, p, joint_count: int) -> None:
    """A skinned primitive's joints must name joints of its skin."""
    if p.joints.size and p.joints.max() >= joint_count:
        raise WrinklesError(
            f"glTF file {str(path)!r}: a vertex names joint {int(p.joints.max())}, the skin has {joint_count}"
        )
