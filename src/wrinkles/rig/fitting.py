"""Reference poses fitted from photos (beyond the paper): the facial bones' local translations (and a
jaw's rotation) whose linear blend skinning moves the mesh at the landmarks as the photos show.

Convention: photo landmarks in pixels (x right, y down); the character faces +Z with +Y up, so the
photo's image plane is its XY plane with y flipped. Offsets are in each bone's parent frame, as the
poses file's ``offset``; rotations are ``rotate`` ``[ax, ay, az, degrees]`` about the joint's axes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import WrinklesError
from .skeleton import descendants
from .transforms import axis_angle_quat, quat_multiply

STEP_T = 1e-3  # finite-difference step of a translation, in units of the head's size
STEP_R = 0.5  # ... of a rotation, degrees
RIDGE = 1e-3  # regularisation, relative to the mean curvature of the least-squares problem
MIN_LANDMARKS = 8


@dataclass
class PoseFit:
    """A fitted pose and how well it explains the landmarks."""

    pose: dict  # poses-file joint transforms by bone name
    bones: list[str]
    landmarks: int  # landmarks used
    target: np.ndarray  # (N, 2) wanted displacement at the landmarks, model units (XY)
    fitted: np.ndarray  # (N, 2) what the fitted pose gives there
    notes: list[str] = field(default_factory=list)

    @property
    def residual(self) -> float:
        """RMS of the unexplained displacement over RMS of the wanted one (0: all explained)."""
        return float(
            np.sqrt(((self.fitted - self.target) ** 2).sum(1).mean() / max(((self.target) ** 2).sum(1).mean(), 1e-30))
        )


def similarity(src: np.ndarray, dst: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """The least-squares similarity ``dst ~ s R src + t`` (Umeyama, no reflection): ``(s, R, t)``."""
    ms, md = src.mean(0), dst.mean(0)
    a, b = src - ms, dst - md
    u, sv, vt = np.linalg.svd(b.T @ a)
    d = np.eye(len(sv))
    d[-1, -1] = np.sign(np.linalg.det(u @ vt)) or 1.0
    r = u @ d @ vt
    s = float((sv * np.diag(d)).sum() / max((a**2).sum(), 1e-30))
    return s, r, md - s * r @ ms


def surface_samples(character, uv: np.ndarray, prim: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each UV point's triangle vertices ``(N, 3)`` and barycentric weights ``(N, 3)`` on a primitive,
    and which points were found (``(N,)`` bool)."""
    p = character.primitives[prim]
    tri = p.triangles
    a, b, c = (p.uvs[tri[:, k]].astype(np.float64) for k in range(3))
    m = np.stack([b - a, c - a], axis=-1)
    det = np.linalg.det(m)
    good = np.abs(det) > 1e-14
    inv = np.zeros_like(m)
    inv[good] = np.linalg.inv(m[good])
    verts = np.zeros((len(uv), 3), np.int64)
    bary = np.zeros((len(uv), 3))
    found = np.zeros(len(uv), bool)
    for i, q in enumerate(uv):
        if not np.isfinite(q).all():
            continue
        lam = np.einsum("tij,tj->ti", inv, q - a)
        inside = good & (lam >= -1e-6).all(1) & (lam.sum(1) <= 1 + 1e-6)
        if inside.any():
            t = int(np.flatnonzero(inside)[0])
            verts[i], bary[i], found[i] = tri[t], (1 - lam[t].sum(), lam[t, 0], lam[t, 1]), True
    return verts, bary, found


def skin_primitive(character, uv: np.ndarray) -> int:
    """The primitive the UV landmarks lie on: the one on whose UV triangles most of them fall."""
    counts = [int(surface_samples(character, uv, k)[2].sum()) if p.uvs is not None else 0
              for k, p in enumerate(character.primitives)]  # fmt: skip
    return int(np.argmax(counts))


def _sample(character, pose, verts, bary, prim: int) -> np.ndarray:
    pos = character.skinned_positions(pose)[prim]
    return np.einsum("nk,nkc->nc", bary, pos[verts])


def face_bones(character, head: int, verts: np.ndarray, prim: int = 0) -> list[int]:
    """The head's descendants (not the head) that weight the landmark vertices."""
    p = character.primitives[prim]
    below = set(descendants(character.skeleton.parents, head).tolist()) - {head}
    v = np.unique(verts)
    used = set(p.node_joints[v][p.weights[v] > 1e-3].tolist())
    return sorted(below & used)


def fit_pose(character, positions_uv: np.ndarray, neutral: np.ndarray, expression: np.ndarray, head: int,
             bones: list[str] | None = None) -> PoseFit:  # fmt: skip
    """Fit the facial bones to the landmark motion from ``neutral`` to ``expression`` (photo pixels).

    ``positions_uv``: the landmarks' UV positions on the character (``wrinkles uv-landmarks``), NaN
    where unknown. The photo motion is scaled to model units by a similarity of the neutral
    landmarks onto their rest positions; then the bones' local translations (and, for a jaw, rotation) are
    found by regularised least squares through finite differences of the skinning, together with a
    similarity of the whole face in the image plane (the head's motion, left unregularised).
    """
    neutral, expression = np.asarray(neutral, np.float64), np.asarray(expression, np.float64)
    if neutral.shape != expression.shape or len(neutral) != len(positions_uv):
        raise WrinklesError(
            f"landmark files of different lengths: {len(neutral)}, {len(expression)} and {len(positions_uv)} UV landmarks"
        )
    prim = skin_primitive(character, positions_uv)
    verts, bary, found = surface_samples(character, positions_uv, prim)
    ok = found & np.isfinite(neutral).all(1) & np.isfinite(expression).all(1)
    if ok.sum() < MIN_LANDMARKS:
        raise WrinklesError(f"{int(ok.sum())} usable landmarks on the character; at least {MIN_LANDMARKS} are needed")
    rest = character.skeleton.rest_pose()
    p0 = _sample(character, rest, verts[ok], bary[ok], prim)
    idx = np.flatnonzero(ok)
    flip = np.array([1.0, -1.0])
    k, rm, _ = similarity(neutral[idx] * flip, p0[:, :2])  # photo pixels (y flipped up) to model XY
    moved = k * ((expression[idx] - neutral[idx]) * flip) @ rm.T
    names = character.skeleton.names
    chosen = (
        face_bones(character, head, verts[ok], prim) if bones is None else [character.skeleton.index(b) for b in bones]
    )
    if not chosen:
        raise WrinklesError("no facial bones below the head weight the landmarks (give --bones)")
    size = float(np.ptp(p0, axis=0).max())
    cols, params = [], []
    for j in chosen:
        for a in range(3):
            pose = rest.copy()
            pose.translation[j, a] += STEP_T * size
            cols.append((_sample(character, pose, verts[ok], bary[ok], prim) - p0)[:, :2].ravel() / (STEP_T * size))
            params.append((j, "t", a))
        if "jaw" in names[j].lower():
            for a in range(3):
                pose = rest.copy()
                pose.rotation[j] = quat_multiply(pose.rotation[j], axis_angle_quat(np.eye(3)[a], STEP_R))
                cols.append((_sample(character, pose, verts[ok], bary[ok], prim) - p0)[:, :2].ravel() / STEP_R)
                params.append((j, "r", a))
    jac = np.stack(cols, axis=1)
    # the head's own motion between the shots, a similarity of the face in the image plane, solved
    # with the bones and left free: what all landmarks do together is the head, not a bone
    c = p0[:, :2] - p0[:, :2].mean(0)
    one, zero = np.ones(len(c)), np.zeros(len(c))
    head_cols = [
        np.stack(v, axis=1).ravel() for v in ((c[:, 0], c[:, 1]), (-c[:, 1], c[:, 0]), (one, zero), (zero, one))
    ]
    full = np.concatenate([jac, np.stack(head_cols, axis=1)], axis=1)
    jtj = full.T @ full
    lam = RIDGE * float(np.trace(jac.T @ jac)) / len(params)
    ridge = np.diag([lam] * len(params) + [0.0] * 4)
    sol = np.linalg.solve(jtj + ridge, full.T @ moved.ravel())
    x = sol[: len(params)]
    fitted = (jac @ x).reshape(-1, 2)
    target = (moved.ravel() - full[:, len(params) :] @ sol[len(params) :]).reshape(-1, 2)  # less the head
    pose_doc: dict = {}
    for (j, kind, a), v in zip(params, x, strict=True):
        entry = pose_doc.setdefault(names[j], {})
        if kind == "t":
            entry.setdefault("offset", [0.0, 0.0, 0.0])[a] = round(float(v), 7)
        else:
            entry.setdefault("_rot", np.zeros(3))[a] = float(v)
    for entry in pose_doc.values():
        rot = entry.pop("_rot", None)
        if rot is not None and np.linalg.norm(rot) > 1e-9:
            deg = float(np.linalg.norm(rot))
            entry["rotate"] = [*(round(float(c), 7) for c in rot / deg), round(deg, 5)]
    return PoseFit(pose_doc, [names[j] for j in chosen], int(ok.sum()), target, fitted)
