"""The robust method's tuning, in one frozen object.

Every value the robust acquisition was tuned on lives here, with its meaning and unit; the stages
receive it as an argument (never a module global), ``report.json`` records it whole and the CLI's
help reads its defaults from it. Lengths are pixels of a reference face (:attr:`face_reference`
wide, landmark span): the acquisition multiplies them by the face's size over the reference's.
Variants for ablations are ``dataclasses.replace(RobustParams(), field=value)``.

The defaults were chosen on the ground-truth suite's tuning seeds and checked on held-out seeds
(``benchmarks/ground_truth.py``, ``docs/validation.md``); how each was reached is in
``docs/notebook/``. No imports beyond the standard library: the CLI reads it to build its help.
"""

from __future__ import annotations

from dataclasses import dataclass, fields


@dataclass(frozen=True)
class RobustParams:
    """The robust acquisition's tuning values and switches (see the module's note on units).

    Attributes
    ----------
    tilt_blur : float
        Sigma (px) of the tilt's smoothing across the creases (``AcquisitionOptions.blur`` overrides it).
    along_blur : float
        Sigma (px) of the tilt's smoothing along the creases; 0: round, ``tilt_blur`` only.
    orientations : int
        Directions the oriented smoothing is interpolated between.
    direction_blur : float
        Sigma (px) of the coarse scale at which each valley is one dark band (the sign's second scale).
    flatten : float
        Sigma (px) of the shading low-pass the ratio is divided by; 0: off.
    flatten_trim : float
        The trimmed shading level keeps pixels within this many noise levels of the first pass.
    trim_blur : float
        Sigma (px) of the ratio whose deviation the trimmed level tests.
    detection_margin_noise : float or None
        The detection's shading level leaves out blocks darker by at most this many noise levels
        (or 2 %, whichever is less); None: 2 %.
    cubic_warp : bool
        Register the expression's luminance bicubically (bilinear smooths its texture, not the neutral's).
    work_reduction : float
        A big face is read on its photos reduced to about this many of their pixels per reference pixel.
    face_reference : float
        Size (px, landmark span) of the face every length here is measured on.
    small_face : float
        Faces from this fraction of the reference up to it keep the reference's pixels.
    min_scale : float
        A smaller face is read as this fraction of the reference.
    specular_sigma : float
        Sigma (px) over which the specular estimate is smoothed.
    specular_fine_sigma : float
        Sigma (px) of the finer specular estimate used inside the valleys; 0: off.
    shared_specular_detection : bool
        Detect the valleys on the ratio less one specular estimate shared by both photos.
    share_limit : float
        Where the photos' specular estimates differ by more than this many noise levels, each keeps its own.
    skin_distance : (float, float)
        Chromaticity distance (L1) from the skin's median colour: skin below the first, not skin above the second.
    skin_blur : float
        Sigma (px of the skin test's working resolution) of the chromaticity.
    axis_gradient_blur : float
        Sigma (px) of the ratio whose gradient feeds the structure tensor (the crease's axis).
    axis_scale : float
        Sigma (px) over which the structure tensor is averaged.
    fine_scale : float
        Sigma (px) of the fine scale at which the darkened region is taken (the sign's first scale).
    dark_threshold : float
        Darkened region: the ratio below 1 less this many noise levels.
    tight_set : int
        A coarse band holding this many fine bands is a tight set of creases.
    hole_min_px : int
        A hole in a fine band smaller than this (px) is noise, not a split floor.
    fine_band_fraction : float
        Fine bands smaller than this fraction of their coarse band are noise.
    near_band : int
        Pixels outside both darkened regions lean toward the nearest fine band up to this far (px); 0: off.
    detection : (float, float)
        Hysteresis of the valleys' detection: darker than the first many noise levels, the second somewhere.
    faint_valley : (float, float) or None
        A valley that darkens less than the first (a fraction) everywhere must reach the second many
        noise levels somewhere, not ``detection[1]``: the noise's own valleys are that faint where it
        is fine. None: every valley as ``detection`` says.
    detect_along : float
        Sigma (px) along the crease of the smoothing the valleys are detected on.
    detect_reduce : int
        That smoothing runs on every this-many-th pixel.
    detect_pre_blur : float
        Sigma (px) of the round blur before that reduction.
    detect_grow : int
        Pixels the detected valleys are grown by (a wall's shallow end); 0: not grown.
    detect_margin : int
        Pixels around the mask over which the detection's smoothing runs.
    broad_radius : int
        A darkened region wider than twice this (px) is broad shading or hair, read against its envelope; 0: off.
    envelope_blur : float
        Sigma (px) of the ratio whose upper envelope is taken over a broad darkening.
    posterior_tilt : bool
        Inside the valleys, the tilt is the mean its noisy reading allows, not acos of the reading clamped to 1.
    ring_prior : float or None
        Prior odds that a pixel of the grown ring is a wall; its tilt is then scaled by how likely it
        is one. None: the ring is read as flat skin would be.
    max_wall_slope : float
        With a slope given (base normals or a flash's offset), a lean against a slope steeper than this (tan) is taken the wrong way round.
    slope_shift : float
        With a slope given (base normals or a flash's offset), each valley's sign is read this many px per unit of the skin's slope
        up it (the centre line moved down onto the floor); 0: off.
    slope_shift_max : float
        At most this far (px).
    """

    tilt_blur: float = 0.75
    along_blur: float = 4.0
    orientations: int = 16
    direction_blur: float = 3.5
    flatten: float = 32.0
    flatten_trim: float = 3.0
    trim_blur: float = 2.0
    detection_margin_noise: float | None = 2.0
    cubic_warp: bool = True
    work_reduction: float = 1.0
    face_reference: float = 512.0
    small_face: float = 2.0 / 3.0
    min_scale: float = 0.25
    specular_sigma: float = 16.0
    specular_fine_sigma: float = 4.0
    shared_specular_detection: bool = True
    share_limit: float = 3.0
    skin_distance: tuple[float, float] = (0.12, 0.18)
    skin_blur: float = 2.0
    axis_gradient_blur: float = 1.0
    axis_scale: float = 3.0
    fine_scale: float = 1.5
    dark_threshold: float = 1.0
    tight_set: int = 3
    hole_min_px: int = 20
    fine_band_fraction: float = 0.03
    near_band: int = 3
    detection: tuple[float, float] = (1.0, 3.0)
    faint_valley: tuple[float, float] | None = (0.03, 5.0)
    detect_along: float = 8.0
    detect_reduce: int = 2
    detect_pre_blur: float = 1.5
    detect_grow: int = 3
    detect_margin: int = 48
    broad_radius: int = 24
    envelope_blur: float = 1.0
    posterior_tilt: bool = True
    ring_prior: float | None = 0.5
    max_wall_slope: float = 1.0
    slope_shift: float = 16.0
    slope_shift_max: float = 6.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            values = v if isinstance(v, tuple) else (v,)
            for x in values:
                if x is None or isinstance(x, bool):
                    continue
                if not isinstance(x, (int, float)) or x != x or x in (float("inf"), float("-inf")):
                    raise ValueError(f"RobustParams.{f.name} must be a finite number, got {v!r}")


def describe(name: str) -> str:
    """The meaning of a :class:`RobustParams` field, from its docstring, on one line."""
    lines = (RobustParams.__doc__ or "").splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith(f"{name} :"):
            depth = len(line) - len(line.lstrip())
            text = []
            for more in lines[i + 1 :]:
                if not more.strip() or len(more) - len(more.lstrip()) <= depth:
                    break
                text.append(more.strip())
            return " ".join(text)
    raise KeyError(name)


DEFAULTS = RobustParams()

# Section 3.1 as written has one tuning value: the ratio's blur before the tilt (sigma, px, round).
LITERAL_BLUR = 1.5
# thin-plate regularisation for detected landmarks, whose points jitter by a pixel or two between
# photos (lowest leave-one-out residual on the real pairs, benchmarks/real_pairs.py); given ones: 0
DETECTED_SMOOTHING = 0.1
