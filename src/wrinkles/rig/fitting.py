"""Reference poses fitted from photos (beyond the paper): the facial bones' local translations (and a
jaw's rotation), and the morph targets' weights, whose deformation moves the mesh at the landmarks
as the photos show.

Convention: photo landmarks in pixels (x right, y down); the character faces +Z with +Y up, so the
photo's image plane is its XY plane with y flipped. Offsets are in each bone's parent frame, as the
poses file's ``offset``; rotations are ``rotate`` ``[ax, ay, az, degrees]`` about the joint's axes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import WrinklesError
from ..warp.similarity import similarity
from .morph_fit import MORPH_RIDGE, box_ridge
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
    rest_points: np.ndarray  # (N, 3) the landmarks on the character at rest, model units
    notes: list[str] = field(default_factory=list)
    morphs: dict = field(default_factory=dict)  # fitted morph weights by target name (the non-zero ones)
    targets: list[str] = field(default_factory=list)  # the morph targets the fit could use

    @property
    def residual(self) -> float:
        """RMS of the unexplained displacement over RMS of the wanted one (0: all explained)."""
        return float(
            np.sqrt(((self.fitted - self.target) ** 2).sum(1).mean() / max(((self.target) ** 2).sum(1).mean(), 1e-30))
        )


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
    lo = np.minimum(np.minimum(a, b), c) - 1e-6
    hi = np.maximum(np.maximum(a, b), c) + 1e-6
    verts = np.zeros((len(uv), 3), np.int64)
    bary = np.zeros((len(uv), 3))
    found = np.zeros(len(uv), bool)
    q_all = np.asarray(uv, np.float64)
    for s in range(0, len(q_all), 64):  # points in chunks: a (64, T) box test at a time
        q = q_all[s : s + 64]
        box = good[None] & ((lo[None] <= q[:, None]) & (hi[None] >= q[:, None])).all(-1)
        pi, ti = np.nonzero(box)  # candidate (point, triangle) pairs, in triangle order per point
        lam = np.einsum("kij,kj->ki", inv[ti], q[pi] - a[ti])
        inside = (lam >= -1e-6).all(1) & (lam.sum(1) <= 1 + 1e-6)
        pi, ti, lam = pi[inside], ti[inside], lam[inside]
        first = np.unique(pi, return_index=True)[1]  # the first triangle holding each point
        i = s + pi[first]
        verts[i], found[i] = tri[ti[first]], True
        bary[i] = np.c_[1 - lam[first].sum(1), lam[first]]
    return verts, bary, found


def skin_primitive(character, uv: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """The primitive the UV landmarks lie on (the one on whose UV triangles most of them fall), and
    its :func:`surface_samples`."""
    best: tuple | None = None
    for k, p in enumerate(character.primitives):
        if p.uvs is None or not len(p.triangles):
            continue
        verts, bary, found = surface_samples(character, uv, k)
        if best is None or found.sum() > best[3].sum():
            best = (k, verts, bary, found)
    if best is None:
        raise WrinklesError(f"{character.path.name} has no mesh with UVs (TEXCOORD_0)")
    return best


def _sample(character, pose, verts, bary, prim: int) -> np.ndarray:
    pos = character.skinned_positions(pose)[prim]
    return np.einsum("nk,nkc->nc", bary, pos[verts])


SIDE = re.compile(r"[._ -]?(l|r|left|right)$", re.IGNORECASE)  # a side suffix: "eye.L", "Eye_R"
EYEBALL = re.compile(r"eye(ball)?$|eye[ _.-]?(ball|globe)", re.IGNORECASE)  # "Bip01 LEye", "eyeball_L"


def face_bones(character, head: int, verts: np.ndarray, prim: int = 0) -> list[int]:
    """The head's descendants (not the head) that weight the landmark vertices, eyeballs left out
    (an eyeball turns, it does not slide with the skin)."""
    p = character.primitives[prim]
    below = set(descendants(character.skeleton.parents, head).tolist()) - {head}
    v = np.unique(verts)
    used = set(p.node_joints[v][p.weights[v] > 1e-3].tolist())
    names = character.skeleton.names
    return sorted(j for j in below & used if not EYEBALL.search(SIDE.sub("", names[j])))


def _jacobian(character, chosen: list[int], verts, bary, prim: int, p0: np.ndarray) -> tuple[np.ndarray, list]:
    """The landmarks' image-plane motion per unit of each bone parameter, by finite differences:
    ``(2N, P)`` and the parameters ``(joint, "t" | "r", axis)`` (rotation for a jaw only)."""
    names = character.skeleton.names
    rest = character.skeleton.rest_pose()
    size = float(np.ptp(p0, axis=0).max())
    cols, params = [], []
    for j in chosen:
        for a in range(3):
            pose = rest.copy()
            pose.translation[j, a] += STEP_T * size
            cols.append((_sample(character, pose, verts, bary, prim) - p0)[:, :2].ravel() / (STEP_T * size))
            params.append((j, "t", a))
        if "jaw" in names[j].lower():
            for a in range(3):
                pose = rest.copy()
                pose.rotation[j] = quat_multiply(pose.rotation[j], axis_angle_quat(np.eye(3)[a], STEP_R))
                cols.append((_sample(character, pose, verts, bary, prim) - p0)[:, :2].ravel() / STEP_R)
                params.append((j, "r", a))
    return np.stack(cols, axis=1), params


HEAD_ITERATIONS = 4  # the head's similarity is removed exactly, then the fit redone, this many times


def _morph_columns(character, targets: list[str], verts, bary, prim: int, p0: np.ndarray) -> np.ndarray:
    """The landmarks' image-plane motion per unit of each target's weight (exact: morphs are linear), ``(2N, M)``."""
    rest = character.skeleton.rest_pose()
    cols = []
    for name in targets:
        pose = rest.copy()
        w = pose.morph_weights().get(name, 0.0)
        pose.set_morph(name, w + 1.0)
        cols.append((_sample(character, pose, verts, bary, prim) - p0)[:, :2].ravel())
    return np.stack(cols, axis=1) if cols else np.zeros((2 * len(p0), 0))


def _solve_with_head_motion(
    jac: np.ndarray, rest: np.ndarray, moved: np.ndarray, morphs: int = 0, bounds: tuple | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The bone parameters ``x`` with ``jac @ x ~ moved - rest`` once the head's own motion between the
    shots (a similarity of the face in the image plane, unregularised) is taken out, and the motion
    left to the bones ``(N, 2)``.

    The similarity is solved with the bones, then undone exactly on ``moved`` and the solve repeated:
    a linear term alone would leave the bones' motion turned and scaled with the head's.
    """
    m = rest.mean(0)
    c = rest - m
    one, zero = np.ones(len(c)), np.zeros(len(c))
    head = np.stack(
        [np.stack(v, axis=1).ravel() for v in ((c[:, 0], c[:, 1]), (-c[:, 1], c[:, 0]), (one, zero), (zero, one))],
        axis=1,
    )
    full = np.concatenate([jac, head], axis=1)
    n = jac.shape[1]
    ridge = np.zeros(n + 4)
    for block, rel in ((slice(0, n - morphs), RIDGE), (slice(n - morphs, n), MORPH_RIDGE)):  # bones, morph weights
        part = jac[:, block]
        if part.shape[1]:
            ridge[block] = rel * float(np.trace(part.T @ part)) / part.shape[1]
    lhs = full.T @ full + np.diag(ridge)
    lo = np.full(n + 4, -np.inf)
    hi = np.full(n + 4, np.inf)
    if bounds is not None:  # the morph weights' box
        lo[n - morphs : n], hi[n - morphs : n] = bounds

    def solve(q):
        if bounds is None:
            return np.linalg.solve(lhs, full.T @ (q - rest).ravel())
        return box_ridge(full, (q - rest).ravel(), ridge, lo, hi)

    q = np.asarray(moved, np.float64).copy()
    for _ in range(HEAD_ITERATIONS):
        sol = solve(q)
        a, b, tx, ty = sol[n:]
        turn = np.array([[1 + a, -b], [b, 1 + a]])
        q = m + (q - m - (tx, ty)) @ np.linalg.inv(turn).T  # the head's similarity undone
    sol = solve(q)
    return sol[:n], (q - rest).reshape(-1, 2) - (head @ sol[n:]).reshape(-1, 2)


def fit_pose(character, positions_uv: np.ndarray, neutral: np.ndarray, expression: np.ndarray, head: int,
             bones: list[str] | None = None, morphs: list[str] | None = None) -> PoseFit:  # fmt: skip
    """Fit the facial bones to the landmark motion from ``neutral`` to ``expression`` (photo pixels).

    ``positions_uv``: the landmarks' UV positions on the character (``wrinkles uv-landmarks``), NaN
    where unknown. The photo motion is scaled to model units by a similarity of the neutral
    landmarks onto their rest positions; then the bones' local translations (and, for a jaw, rotation) are
    found by regularised least squares through finite differences of the skinning, together with a
    similarity of the whole face in the image plane (the head's motion, left unregularised and
    removed exactly: :func:`_solve_with_head_motion`).

    Landmarks detected independently on each photo slide over the skin between expressions; track
    the expression's from the neutral's first (:func:`wrinkles.landmarks.track.track_landmarks`).

    Parameters
    ----------
    character : Character
        The rig.
    positions_uv : (N, 2) float
        The landmarks' UV coordinates on the character (``wrinkles uv-landmarks``' ``uv``), NaN
        where unknown.
    neutral, expression : (N, 2) float
        The landmarks in the two photos, pixels.
    head : int
        The head bone's joint index.
    bones : list of str, optional
        The bones to fit (default: the head's facial bones; ``[]``: none).
    morphs : list of str, optional
        The morph targets to fit, each weight in [0, 1] (default: none; :mod:`.morph_fit` chooses
        the CLI's default). Their columns are exact (a target moves the landmarks linearly) and the
        weights are found with the bones' in one bounded, ridge-regularised least squares.

    Returns
    -------
    PoseFit
        ``pose`` (joint transforms by bone name, as a poses file takes them), the bones, the landmarks
        used, the wanted and fitted displacements and notes.
    """
    neutral, expression = np.asarray(neutral, np.float64), np.asarray(expression, np.float64)
    if neutral.shape != expression.shape or len(neutral) != len(positions_uv):
        raise WrinklesError(
            f"landmark files of different lengths: {len(neutral)}, {len(expression)} and {len(positions_uv)} UV landmarks"
        )
    prim, verts, bary, found = skin_primitive(character, positions_uv)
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
    jac, params = (
        _jacobian(character, chosen, verts[ok], bary[ok], prim, p0) if chosen else (np.zeros((2 * len(p0), 0)), [])
    )
    targets, jm = _moving_targets(character, list(morphs or []), verts[ok], bary[ok], prim, p0)
    if not chosen and not targets:
        raise WrinklesError(
            "no facial bones below the head and no morph target move the landmarks (give --bones or --morphs)"
        )
    rest_w = np.array([rest.morph_weights().get(t, 0.0) for t in targets])
    bounds = (-rest_w, 1.0 - rest_w) if targets else None
    full = np.concatenate([jac, jm], axis=1)
    x, target = _solve_with_head_motion(full, p0[:, :2], p0[:, :2] + moved, len(targets), bounds)
    fitted = (full @ x).reshape(-1, 2)
    weights = {t: round(float(w0 + v), 5) for t, w0, v in zip(targets, rest_w, x[len(params) :], strict=True)}
    pose_doc = _pose_doc(names, params, x[: len(params)])
    fit = PoseFit(pose_doc, [names[j] for j in chosen], int(ok.sum()), target, fitted, p0)
    fit.morphs = {t: w for t, w in weights.items() if abs(w) >= 1e-4}
    fit.targets = targets
    return fit


def _moving_targets(character, targets: list[str], verts, bary, prim: int, p0) -> tuple[list[str], np.ndarray]:
    """The targets among ``targets`` that move the landmarks (a column of at least ``MOVES`` of the
    largest), and their columns."""
    from .morph_fit import MOVES

    jm = _morph_columns(character, targets, verts, bary, prim, p0)
    if not targets:
        return [], jm
    norms = np.linalg.norm(jm, axis=0)
    keep = norms >= MOVES * max(float(norms.max()), 1e-30)
    return [t for t, k in zip(targets, keep, strict=True) if k], jm[:, keep]


def _pose_doc(names: list[str], params: list, x: np.ndarray) -> dict:
    """The fitted bone parameters as a poses file's joint transforms (offsets, and rotate for a jaw)."""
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
    return pose_doc
