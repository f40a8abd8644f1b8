"""Runtime benchmark: per frame, forward kinematics of an 80-joint skeleton plus Eq. 4 for 4
reference poses; and Eq. 5 on 10,000 vertices (the CPU path).

Every frame gets a new pose (all joints rotated), so nothing is cached between frames but what a
runtime holds constant: the skeleton, the reference poses' bone positions, the mesh's joints and
weights. Targets (issue 3): FK + Eq. 4 at most 0.2 ms median; Eq. 5 at most 1 ms.

    .venv/bin/python benchmarks/runtime.py [--frames 3000]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from wrinkles.animate import BoneInfluence, VertexCoefficients, bone_influence, vertex_coefficients
from wrinkles.rig import Skeleton
from wrinkles.rig.bones import bone_positions
from wrinkles.rig.transforms import axis_angle_quat

ROCKETBOX = Path(__file__).resolve().parents[2] / "shared" / "data" / "rocketbox_face_rig" / "Female_Adult_01.glb"


def biped_80() -> tuple[Skeleton, int]:
    """An 80-joint biped with a face: spine 6, two arms of 19 (fingers 5 x 3), two legs of 4, head
    and 27 facial bones (some two deep, like a jaw with lips); the depth of a 3ds Max Biped."""
    names, parents, offsets = [], [], []

    def add(name, parent, off):
        names.append(name)
        parents.append(parent)
        offsets.append(off)
        return len(names) - 1

    rng = np.random.default_rng(0)
    p = add("pelvis", -1, [0, 1, 0])
    for i in range(5):
        p = add(f"spine{i}", p, [0, 0.1, 0])
    neck = p
    head = add("head", neck, [0, 0.1, 0])
    for side in (-1, 1):
        c = add(f"clavicle{side}", neck, [0.05 * side, 0, 0])
        u = add(f"upperarm{side}", c, [0.15 * side, 0, 0])
        f = add(f"forearm{side}", u, [0.25 * side, 0, 0])
        h = add(f"hand{side}", f, [0.25 * side, 0, 0])
        for k in range(5):
            q = h
            for s in range(3):
                q = add(f"finger{side}{k}{s}", q, [0.03 * side, 0, 0.01 * k])
    for side in (-1, 1):
        q = p0 = 0
        for s, name in enumerate(("thigh", "calf", "foot", "toe")):
            q = add(f"{name}{side}", q if s else p0, [0.1 * side if s == 0 else 0, -0.4 if s < 2 else -0.05, 0])
    jaw = add("jaw", head, [0, -0.03, 0.05])
    for k in range(26):
        add(f"face{k}", jaw if k < 6 else head, rng.normal(0, 0.03, 3))
    n = len(names)
    assert n == 80, n
    from wrinkles.io.gltf import Node

    nodes = [
        Node(nm, [], np.asarray(o, float), np.array([0, 0, 0, 1.0]), np.ones(3))
        for nm, o in zip(names, offsets, strict=False)
    ]
    return Skeleton.from_nodes(nodes, np.array(parents)), head


def time_fk_eq4(skeleton: Skeleton, head: int, frames: int, k: int = 4) -> tuple[float, int]:
    rng = np.random.default_rng(1)
    n = len(skeleton)
    rest = skeleton.rest_pose()
    neutral = bone_positions(rest.world(), head)
    refs = []
    for _ in range(k):
        p = rest.copy()
        p.translation += rng.normal(0, 0.005, p.translation.shape)
        refs.append(bone_positions(p.world(), head))
    refs = np.stack(refs)
    influence = BoneInfluence(neutral, refs)  # the per-frame constant part, as WrinkleRig holds it
    rots = axis_angle_quat(rng.normal(size=(64, n, 3)), rng.uniform(-20, 20, (64, n)))
    pose = rest.copy()
    times = []
    check = None
    for f in range(frames):
        pose.rotation = rots[f % 64]
        t = time.perf_counter()
        cur = bone_positions(pose.world(), head)
        alpha = influence(cur)
        times.append(time.perf_counter() - t)
        if f == 0:
            check = np.abs(alpha - bone_influence(neutral, cur, refs)).max()
    assert check < 1e-12
    return statistics.median(times) * 1e3, n


def time_eq5(frames: int) -> tuple[float, float]:
    rng = np.random.default_rng(2)
    v, j, k = 10_000, 80, 4
    joints = rng.integers(0, j, (v, 4))
    weights = rng.dirichlet(np.ones(4), v)
    weights[weights < 0.05] = 0
    vc = VertexCoefficients(joints, weights, "paper")
    alphas = rng.uniform(size=(32, k, j))
    per_frame, one_shot = [], []
    for f in range(frames):
        t = time.perf_counter()
        vc(alphas[f % 32])
        per_frame.append(time.perf_counter() - t)
        if f % 10 == 0:
            t = time.perf_counter()
            vertex_coefficients(alphas[f % 32], joints, weights)
            one_shot.append(time.perf_counter() - t)
    return statistics.median(per_frame) * 1e3, statistics.median(one_shot) * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=3000)
    a = ap.parse_args()
    sk, head = biped_80()
    ms, n = time_fk_eq4(sk, head, a.frames)
    print(
        f"FK + Eq. 4, {n}-joint biped (depth {len(sk.levels)}), 4 reference poses: {ms:.3f} ms median (target <= 0.2)"
    )
    ok = ms <= 0.2
    if ROCKETBOX.exists():
        from wrinkles.rig import load_character

        ch = load_character(ROCKETBOX)
        ms_r, n_r = time_fk_eq4(ch.skeleton, ch.find_head(), a.frames)
        print(
            f"FK + Eq. 4, Rocketbox Female_Adult_01 ({len(ch.joint_nodes)} joints, {n_r} nodes, depth "
            f"{len(ch.skeleton.levels)}): {ms_r:.3f} ms median"
        )
        ok &= ms_r <= 0.2
    pf, os_ = time_eq5(a.frames)
    print(
        f"Eq. 5, 10,000 vertices, 4 reference poses: {pf:.3f} ms median per frame (joints and weights "
        f"prepared once; target <= 1), {os_:.3f} ms as one vertex_coefficients() call"
    )
    ok &= pf <= 1.0
    print("  targets met" if ok else "  TARGETS NOT MET")


if __name__ == "__main__":
    main()
