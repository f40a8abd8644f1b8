"""Poses files: the head bone, the reference poses (a skeleton pose and morph weights, plus its
wrinkle map) and the named expressions, in JSON. The format is documented in docs/reference/formats.md."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import WrinklesError
from ..io.jsonfile import read_json
from .bones import MODES as BONE_MODES
from .transforms import axis_angle_quat, quat_multiply

MAX_REFERENCE_POSES = 4  # besides the rest pose: what the shader holds


@dataclass
class PoseSpec:
    """A skeleton pose as written in a poses file: joint transforms by name, or an animation time."""

    joints: dict = field(default_factory=dict)
    animation: str | None = None
    time: float = 0.0
    morphs: dict[str, float] = field(default_factory=dict)  # morph target name -> weight

    @property
    def empty(self) -> bool:
        """Whether it gives no pose at all (no joint, no morph weight, no animation)."""
        return not self.joints and not self.morphs and self.animation is None

    def resolve(self, character, where: str):
        """The :class:`~wrinkles.rig.skeleton.Pose` this spec means on ``character``."""
        sk = character.skeleton
        pose = character.pose_at(self.animation, self.time) if self.animation else sk.rest_pose()
        for name, tr in self.joints.items():
            if name not in sk.names:
                raise WrinklesError(f"{where}: joint {name!r} is not in the skeleton of {character.path.name}")
            i = sk.index(name)
            t, r, s = tr.get("translation"), tr.get("rotation"), tr.get("scale")
            if "offset" in tr:
                t = pose.translation[i] + np.asarray(tr["offset"], np.float64)
            if "rotate" in tr:
                axis, deg = tr["rotate"][:3], tr["rotate"][3]
                r = quat_multiply(
                    pose.rotation[i] if r is None else np.asarray(r, np.float64), axis_angle_quat(axis, deg)
                )
            pose.set(i, translation=t, rotation=r, scale=s)
        for name, w in self.morphs.items():
            try:
                pose.set_morph(name, w)
            except WrinklesError as e:
                raise WrinklesError(f"{where}: {e}") from None
        return pose


@dataclass
class ReferencePose:
    """A reference pose of a poses file: its name, its wrinkle map and its skeleton pose."""

    name: str
    wrinkle_map: Path
    pose: PoseSpec
    image: bytes | None = None  # the map's PNG bytes when it is embedded (an exported glb)
    curve: str | dict | None = None  # its own curve: a name, a CURVE.json path, a table (None: the global one)

    def read_curve(self, folder: Path):
        """This pose's curve (a callable), or None when it has none of its own."""
        from ..animate import load_curve
        from ..animate.curves import ANALYTIC, table_curve

        if self.curve is None:
            return None
        if isinstance(self.curve, dict):
            return table_curve(self.curve, f"the curve of reference pose {self.name!r}")
        if self.curve in ANALYTIC or not self.curve.lower().endswith(".json"):
            return load_curve(self.curve)  # a name (an unknown one is refused by name)
        return load_curve(folder / self.curve)

    def read_map(self, max_size: int | None = None):
        """The wrinkle map as unit normals ``(H, W, 3)`` (from its file or its embedded bytes)."""
        from ..io.normalmaps import read_normal_map, read_normal_map_bytes

        if self.image is not None:
            return read_normal_map_bytes(self.image, f"wrinkle map of {self.name!r}", max_size)
        return read_normal_map(self.wrinkle_map, max_size=max_size)


@dataclass
class PosesFile:
    """A poses file read and checked: head bone, bone position mode, reference poses, expressions."""

    path: Path
    head_bone: str | None
    bone_position: str
    reference_poses: list[ReferencePose]
    expressions: dict[str, PoseSpec]

    def expression(self, name: str) -> PoseSpec:
        """The expression named ``name`` (a :class:`WrinklesError` listing those there are, if none)."""
        if name not in self.expressions:
            have = ", ".join(self.expressions) or "none"
            raise WrinklesError(f"unknown expression {name!r} (the poses file has: {have})")
        return self.expressions[name]


def _bad(path: Path, why: str, what: str = "poses file") -> WrinklesError:
    return WrinklesError(f"{what} {str(path)!r}: {why}")


def _vector(path, where, v, n, what="poses file") -> list[float]:
    if not isinstance(v, (list, tuple)) or len(v) != n or not all(isinstance(x, (int, float)) for x in v):
        raise _bad(path, f"{where} must be a list of {n} numbers", what)
    if not all(np.isfinite(v)):
        raise _bad(path, f"{where} has a non-finite number", what)
    return [float(x) for x in v]


MORPH_WEIGHT_RANGE = (-1.0, 2.0)  # a weight outside it is a mistake, not an exaggeration


def parse_morphs(path: Path, where: str, obj, what: str) -> dict[str, float]:
    """``{"morphs": {target name: weight}}``: names checked against the character on resolving."""
    if not isinstance(obj, dict):
        raise _bad(path, f"{where}: 'morphs' must map morph target names to weights", what)
    out = {}
    lo, hi = MORPH_WEIGHT_RANGE
    for name, w in obj.items():
        if not isinstance(w, (int, float)) or isinstance(w, bool) or not np.isfinite(w) or not lo <= w <= hi:
            raise _bad(path, f"{where}: morph {name!r} needs a weight between {lo:g} and {hi:g}", what)
        out[name] = float(w)
    return out


def parse_pose_spec(path: Path, where: str, obj, what: str = "poses file") -> PoseSpec:
    """Parse ``{"pose": {joint: {...}}}`` or ``{"animation": name, "time": t}`` (or a bare joint map).

    Parameters
    ----------
    path : Path
        The file it comes from (for the messages).
    where : str
        Where in the file (``"expressions.joy"``).
    obj : object
        The parsed JSON.
    what : str
        The file's kind, for the messages.

    Returns
    -------
    PoseSpec
    """
    if not isinstance(obj, dict):
        raise _bad(path, f"{where} must be an object", what)
    if "animation" in obj:
        if not isinstance(obj["animation"], str):
            raise _bad(path, f"{where}: 'animation' must be a name", what)
        t = obj.get("time", 0.0)
        if not isinstance(t, (int, float)) or not np.isfinite(t):
            raise _bad(path, f"{where}: 'time' must be a number of seconds", what)
        spec = PoseSpec(animation=obj["animation"], time=float(t))
        joints = obj.get("pose", {})
    else:
        spec = PoseSpec()
        bare = not ({"name", "wrinkle_map", "morphs", "pose"} & set(obj))
        joints = obj.get("pose", obj if bare else {})
    if not isinstance(joints, dict):
        raise _bad(path, f"{where}: 'pose' must map joint names to transforms", what)
    spec.morphs = parse_morphs(path, where, obj.get("morphs", {}), what)
    for name, tr in joints.items():
        w = f"{where}, joint {name!r}"
        if not isinstance(tr, dict) or not tr:
            raise _bad(path, f"{w}: expected an object with translation, rotation, scale, offset or rotate", what)
        unknown = set(tr) - {"translation", "rotation", "scale", "offset", "rotate"}
        if unknown:
            raise _bad(path, f"{w}: unknown key {sorted(unknown)[0]!r}", what)
        clean = {}
        for key, n in (("translation", 3), ("rotation", 4), ("scale", 3), ("offset", 3), ("rotate", 4)):
            if key in tr:
                clean[key] = _vector(path, f"{w} {key}", tr[key], n, what)
        if "rotation" in clean and np.linalg.norm(clean["rotation"]) < 1e-9:
            raise _bad(path, f"{w}: rotation is a zero quaternion", what)
        if "rotate" in clean and np.linalg.norm(clean["rotate"][:3]) < 1e-9:
            raise _bad(path, f"{w}: rotate needs a non-zero axis [x, y, z, degrees]", what)
        spec.joints[name] = clean
    return spec


def load_poses(path: str | os.PathLike, *, check_maps: bool = True) -> PosesFile:
    """Read and validate a poses file (wrinkle maps are checked to exist and be normal maps).

    Parameters
    ----------
    path : str or path
        The poses file (JSON, ``docs/reference/formats.md``).
    check_maps : bool
        Check each reference pose's wrinkle map exists and is a normal map.

    Returns
    -------
    PosesFile
        The head bone, the bone position, the reference poses (at most 4) and the expressions.

    Raises
    ------
    WrinklesError
        A malformed file, an unknown key or joint, a missing or bad map (named).
    """
    path = Path(path)
    doc = read_json(path, "poses file")
    if not isinstance(doc, dict):
        raise _bad(path, "must be a JSON object")
    unknown = set(doc) - {"head_bone", "bone_position", "reference_poses", "expressions", "comment"}
    if unknown:
        raise _bad(path, f"unknown key {sorted(unknown)[0]!r}")
    head = doc.get("head_bone")
    if head is not None and not isinstance(head, str):
        raise _bad(path, "'head_bone' must be a joint name")
    mode = doc.get("bone_position", "origin")
    if mode not in BONE_MODES:
        raise _bad(path, f"'bone_position' must be one of: {', '.join(BONE_MODES)}")
    refs_doc = doc.get("reference_poses")
    if not isinstance(refs_doc, list):
        raise _bad(path, "'reference_poses' must be a list")
    refs = []
    for k, r in enumerate(refs_doc):
        where = f"reference pose {k}"
        if not isinstance(r, dict) or not isinstance(r.get("name"), str):
            raise _bad(path, f"{where} needs a 'name'")
        where = f"reference pose {r['name']!r}"
        if "wrinkle_map" not in r:
            if k == 0 and not ({"pose", "animation", "morphs"} & set(r)):
                continue  # pose 0: the rest pose, no map
            raise _bad(path, f"{where} has no 'wrinkle_map'")
        if not isinstance(r["wrinkle_map"], str):
            raise _bad(path, f"{where}: 'wrinkle_map' must be a path")
        spec = parse_pose_spec(path, where, r)
        if spec.empty:
            raise _bad(path, f"{where} gives no pose ('pose', 'morphs' or 'animation')")
        curve = r.get("curve")
        if curve is not None and not isinstance(curve, (str, dict)):
            raise _bad(path, f"{where}: 'curve' must be a curve name, a CURVE.json path or a table")
        refs.append(ReferencePose(r["name"], (path.parent / r["wrinkle_map"]), spec, curve=curve))
    if len(refs) > MAX_REFERENCE_POSES:
        raise _bad(path, f"{len(refs)} reference poses; at most {MAX_REFERENCE_POSES} besides the rest pose")
    names = [r.name for r in refs]
    if len(set(names)) != len(names):
        raise _bad(path, "two reference poses share a name")
    exprs_doc = doc.get("expressions", {})
    if not isinstance(exprs_doc, dict):
        raise _bad(path, "'expressions' must map names to poses")
    exprs = {name: parse_pose_spec(path, f"expression {name!r}", e) for name, e in exprs_doc.items()}
    for r in refs:
        r.read_curve(path.parent)  # a pose's own curve: checked now
    if check_maps:
        for r in refs:
            check_wrinkle_map(r.wrinkle_map, f"poses file {str(path)!r}: reference pose {r.name!r}")
    return PosesFile(path, head, mode, refs, exprs)


CHECK_SIZE = 1024  # a wrinkle map is checked on a copy this large at most


def check_wrinkle_map(path: Path, where: str) -> None:
    """A wrinkle map must exist and look like a tangent-space normal map (unit-ish, z up)."""
    from ..io.normalmaps import read_normal_map_codes

    if not path.is_file():
        raise WrinklesError(f"{where}: wrinkle map {str(path)!r} is missing")
    try:
        v = read_normal_map_codes(path, max_size=CHECK_SIZE)
    except WrinklesError as e:
        raise WrinklesError(f"{where}: wrinkle map {str(path)!r} is not a normal map ({e})") from None
    step = max(1, int(np.sqrt(v.shape[0] * v.shape[1] / 65536)))
    s = v[::step, ::step].reshape(-1, 3)
    length = np.linalg.norm(s, axis=1)
    if not (0.8 < float(np.median(length)) < 1.2 and float(np.median(s[:, 2])) > 0.5 and np.mean(length > 0.7) > 0.9):
        raise WrinklesError(
            f"{where}: {str(path)!r} is not a normal map (its pixels are not unit vectors pointing out)"
        )
