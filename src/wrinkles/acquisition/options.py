"""The acquisition's options: what the caller chooses, resolved against the method's defaults."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..choices import ACQUISITION_METHODS, SIGNS
from ..errors import WrinklesError
from .params import DETECTED_SMOOTHING, LITERAL_BLUR, RobustParams

METHODS = ACQUISITION_METHODS
MAX_FLASH_OFFSET = 20.0  # degrees; the flash's offset is read as a slope to second order


@dataclass(frozen=True)
class AcquisitionOptions:
    """The knobs of :func:`~wrinkles.acquisition.acquire`; ``None`` means "the method's default".

    The CLI builds one from its flags; ``report.json`` records the resolved one whole.

    Attributes
    ----------
    method : {"robust", "literal"}
        ``literal`` is section 3.1 as written (one blur, the azimuth from the same ratio's gradient);
        ``robust`` adds specular removal, shading flattening, a skin test, the azimuth of a valley
        and valleys detected whole against the noise (``docs/method.md``).
    blur : float
        Sigma (px) of the ratio's blur before the tilt: robust across the creases (default
        ``robust.tilt_blur``), literal round (default :data:`~wrinkles.acquisition.params.LITERAL_BLUR`).
    direction_blur : float
        (robust) sigma (px) of the coarse scale at which each valley is one dark band.
    flatten : float
        (robust) sigma (px) of the shading low-pass the ratio is divided by; 0: off.
    specular : bool
        Take the white specular reflection off both colour photos before the ratio (robust: on).
    skin : bool
        Leave out what is not skin in either registered photo, by chromaticity (robust: on; not
        with a mask of the user's own).
    refine : bool
        (robust) refine the landmark warp by optical flow on the photos' chromaticity.
    smoothing : float
        Thin-plate regularisation; default 0 for given landmarks, 0.1 for detected ones.
    feather : float
        Feather width (px) of the mask border (default: 4 % of the landmark hull's size).
    sign : {"valley", "bulge"}
        Valleys tilt the normal toward the darker side (s = -1 of Eq. 3), bulges away from it.
    linear : bool
        The photos are already linear light (no sRGB decoding).
    normalize : bool
        Divide the ratio by its median over the mask (exposure differences between the shots).
    grid_step : int
        Spacing (px) of the coarse grid the warp is evaluated on (default: about 256 cells a side).
    flash_offset : (float, float)
        (robust) where the flash is against the lens, seen from the face: degrees toward the
        image's right and top (a flash on a hot shoe 10 cm above the lens, 1 m away: ``(0, 5.7)``).
        The creases are read on the slope it acts as (:func:`~wrinkles.acquisition.normals.flash_slope`);
        ``(0, 0)``: on the axis, the paper's assumption.
    robust : RobustParams
        The robust method's tuning (:class:`~wrinkles.acquisition.params.RobustParams`).
    """

    method: str = "robust"
    blur: float | None = None
    direction_blur: float | None = None
    flatten: float | None = None
    specular: bool | None = None
    skin: bool | None = None
    refine: bool = False
    smoothing: float | None = None
    feather: float | None = None
    sign: str = "valley"
    linear: bool = False
    normalize: bool = True
    grid_step: int | None = None
    flash_offset: tuple[float, float] = (0.0, 0.0)
    robust: RobustParams = field(default_factory=RobustParams)

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise WrinklesError(f"unknown method {self.method!r} (use one of: {', '.join(METHODS)})")
        if self.sign not in SIGNS:
            raise WrinklesError(f"unknown sign {self.sign!r} (use one of: {', '.join(SIGNS)})")
        for name in ("blur", "direction_blur", "flatten", "feather"):
            v = getattr(self, name)
            if v is not None and (not math.isfinite(v) or v < 0):
                raise WrinklesError(f"{name} must be a number >= 0, got {v}")
        off = _two_numbers(self.flash_offset)
        if off is None:
            raise WrinklesError(f"flash_offset must be two numbers (degrees right, up), got {self.flash_offset!r}")
        if math.hypot(*off) > MAX_FLASH_OFFSET:
            raise WrinklesError(
                f"flash offset {math.hypot(*off):.1f} degrees is more than {MAX_FLASH_OFFSET:g} off the lens axis "
                "(the ratio's model needs the flash near the lens)"
            )
        if self.literal and any(off):
            raise WrinklesError("the literal method assumes the flash on the lens axis (section 3.1): "
                                "a flash offset needs the robust method")  # fmt: skip
        object.__setattr__(self, "flash_offset", off)
        if not isinstance(self.robust, RobustParams):
            raise WrinklesError(f"robust must be a RobustParams, got {type(self.robust).__name__}")

    @property
    def literal(self) -> bool:
        """Section 3.1 as written."""
        return self.method == "literal"

    def resolved(self, detected: bool) -> AcquisitionOptions:
        """Every ``None`` replaced by the method's default (``detected``: landmarks were detected)."""
        lit, p = self.literal, self.robust
        return replace(
            self,
            blur=(LITERAL_BLUR if lit else p.tilt_blur) if self.blur is None else float(self.blur),
            direction_blur=0.0
            if lit
            else (p.direction_blur if self.direction_blur is None else float(self.direction_blur)),
            specular=(not lit) if self.specular is None else bool(self.specular),
            skin=(not lit) if self.skin is None else bool(self.skin),
            flatten=0.0 if lit else (p.flatten if self.flatten is None else float(self.flatten)),
            smoothing=(DETECTED_SMOOTHING if detected else 0.0) if self.smoothing is None else float(self.smoothing),
        )


def _two_numbers(x) -> tuple[float, float] | None:
    """``x`` as two finite floats, or None."""
    if isinstance(x, (str, bytes)):
        return None
    try:
        a, b = (float(v) for v in x)
    except (TypeError, ValueError):
        return None
    return (a, b) if math.isfinite(a) and math.isfinite(b) else None
