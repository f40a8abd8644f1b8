"""What the viewer page needs besides the glb: the desktop renderer's framing of the head, the
placeholder skin colour, Eq. 5's mode, and the notes to tell the user (placeholder textures)."""

from __future__ import annotations

from ..render.camera import frame_points
from ..render.scene import (
    FLAT_RGB,
    PLACEHOLDER_SIZE,
    PLACEHOLDER_SKIN,
    WHITE_RGB,
    focus_points,
    has_real_texture,
    material_params,
    texture_image,
)


def page_config(character, rig, mode: str = "paper") -> tuple[dict, list[str]]:
    """The page's configuration and the notes to tell the user.

    Parameters
    ----------
    character : Character
        The rig.
    rig : WrinkleRig
        Its reference poses (the head bone frames the camera).
    mode : {"paper", "weighted"}
        Eq. 5's sum.

    Returns
    -------
    config : dict
        JSON-ready: the camera ``wrinkles render`` frames the head with (``centre``, ``eye``,
        ``fovy`` degrees, ``near``, ``far``), the placeholder ``skin`` colour (sRGB) and ``mode``.
    notes : list of str
        The placeholder textures the page draws as a neutral skin and a flat normal map.
    """
    pts = focus_points(character, rig)
    fovy = 25.0
    cam = frame_points(pts, 1.0, 0.0, fovy_deg=fovy, margin=1.15)
    centre = (pts.min(axis=0) + pts.max(axis=0)) / 2
    dist = float(((cam.eye - centre) ** 2).sum() ** 0.5)
    notes = []
    for p in character.primitives:
        m = material_params(character, p)
        for index, srgb in ((m.base, True), (m.normal, False)):
            if index is not None:
                fallback = WHITE_RGB if srgb else FLAT_RGB
                note = texture_image(character, index, srgb, fallback)[1] if _small(character, index) else None
                if note:
                    notes.append(note)
    config = {
        "camera": {
            "centre": centre.tolist(),
            "eye": cam.eye.tolist(),
            "fovy": fovy,
            "near": dist * 0.05,
            "far": dist * 4,
        },
        "skin": list(PLACEHOLDER_SKIN),
        "untextured": not has_real_texture(character),
        "mode": mode,
    }
    if config["untextured"]:
        notes.append(
            f"{character.path.name} has no real texture; its plain white materials are drawn in a neutral skin"
        )
    return config, list(dict.fromkeys(notes))


def _small(character, index: int) -> bool:
    img = character.textures[index].decode()
    return max(img.shape[:2]) <= PLACEHOLDER_SIZE
