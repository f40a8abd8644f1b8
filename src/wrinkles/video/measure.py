"""A sequence's wrinkle intensity against its expression's progress (paper 4.4, its Fig. 4).

Two passes over the sequence, each streamed (a few frames in flight, never the whole):

1. **Progress.** Each frame's landmarks (detected, or given), their displacement from frame 0 once
   the head's motion is taken out (a similarity fitted on the points that fit it best: the stable
   ones), and Eq. 4 on the landmarks: ``x`` = the displacement projected on the full expression's
   (the frame that moves most, or the last), over its length squared.
2. **Intensity.** Each frame registered onto frame 0 by the acquisition (with frame 0's zones), and
   its ratio ``r`` (Eq. 1, :func:`diffuse_ratio`) read as a slope squared, ``1 / r^2 - 1``
   (``tan^2`` of the tilt, Eq. 2), summed with the weights ``w = |n_full - (0, 0, 1)|^2`` of the
   full expression's map (less where frame 0 shows the flash's specular, :func:`specular_weights`),
   over the same sum for the full expression: ``I``. A crease ``y`` times as
   deep has walls ``y`` times as steep, so ``I`` grows as ``y^2`` (``1 - r``, or the mean ``|n - z|``
   the paper plots, flatten on steep walls and bent our sequences' curves by 0.03 to 0.2); the
   noise, of zero mean in the ratio, cancels in the sums. :meth:`Samples.points` gives
   ``(I - floor) / (full - floor)``: ``floor`` the median over the frames short of
   ``NEUTRAL_SHARE`` of the progress, ``full`` over those past ``FULL_SHARE`` (the full frame
   itself left out: its weights share its noise). The curve is fitted to that, ``y^2``, where the
   noise adds with zero mean (:mod:`wrinkles.animate.curve_fit`); its root is ``y``.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from ..acquisition.options import AcquisitionOptions
from ..errors import WrinklesError
from ..warp.similarity import apply_similarity, trimmed_similarity

FULL_SHARE = 0.98  # the full expression's intensity: the median over the frames past this progress
NEUTRAL_SHARE = 0.05  # the floor: the median intensity over the frames short of this progress
RATIO_BLUR = 1.5  # px: the diffuse luminances' blur before their ratio (the literal method's)
SPECULAR_SIGMA = 8.0  # px: the specular share's smoothing (specular_weights)
SPECULAR_SHARE = 0.01  # the specular share of the luminance at which a pixel's weight falls to 1/e
MIN_CHROMA = 0.15  # the skin colour's spread over its mean below which the specular is not split
TRACK_GRID_STEP = 16  # px: track's registration evaluated on this grid (the acquisition's: about 7 at 640x480)
IN_FLIGHT = 2  # frames queued per worker
FLAT = np.array([0.0, 0.0, 1.0], np.float32)


@dataclass
class Sample:
    """One frame measured: its landmarks, their displacement from frame 0 (head motion out), and
    (after the second pass) its intensity."""

    index: int
    name: str
    landmarks: np.ndarray  # (N, 2) pixels
    displacement: np.ndarray  # (N, 2) float32 pixels
    intensity: float = float("nan")


@dataclass
class Samples:
    """A sequence measured: the samples (frame 0 first), the full expression's, the frames skipped."""

    samples: list[Sample]
    skipped: list[tuple[str, str]]
    full: int  # index into samples

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """Progress ``x`` in [0, 1] and the intensity squared, ``(I - floor) / (full - floor)``
        (its noise of zero mean, so it may stray past [0, 1]), of every measured sample but frame 0."""
        rest = [s for s in self.samples[1:] if np.isfinite(s.intensity)]
        x = np.array([progress_of(s, self.samples[self.full]) for s in rest])
        y = np.array([s.intensity for s in rest])
        top = [
            s.intensity for s, xs in zip(rest, x, strict=True) if xs >= FULL_SHARE and s is not self.samples[self.full]
        ]
        low = y[x < NEUTRAL_SHARE]
        scale = float(np.median(top)) if top else 1.0
        floor = float(np.median(low)) if len(low) else 0.0
        if scale - floor <= 0:
            raise WrinklesError("no wrinkle grows with the expression: nothing to measure the intensity of")
        return np.clip(x, 0.0, 1.0), (y - floor) / (scale - floor)


def progress_of(s: Sample, full: Sample) -> float:
    """Eq. 4 on the landmarks: ``s``'s displacement projected on the full expression's."""
    big = full.displacement.reshape(-1).astype(np.float64)
    return float(s.displacement.reshape(-1) @ big / (big @ big))


def deviation(normals: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``n - (0, 0, 1)`` within the zones (0 outside them)."""
    return (normals - FLAT) * (np.asarray(mask, np.float32) > 0.5)[..., None]


def darkening(ratio: np.ndarray) -> np.ndarray:
    """``tan^2`` of the tilt a ratio reads under a frontal flash (Eq. 2: ``cos(tilt) = r``):
    ``1 / r^2 - 1``, which grows as a crease's slope squared at every depth (``1 - r`` flattens
    on steep walls)."""
    r = np.clip(np.asarray(ratio, np.float32), 0.2, None)
    return 1.0 / (r * r) - 1.0


def specular_weights(neutral: np.ndarray, zones: np.ndarray) -> np.ndarray:
    """Weights that leave out the skin where frame 0 shows the flash's specular: ``exp(-share /
    SPECULAR_SHARE)``, ``share`` the white specular's part of the luminance (the skin's colour
    against white, smoothed over ``SPECULAR_SIGMA``: no crease-scale colour needed, which a video's
    4:2:0 chroma does not have). A crease's walls lose their highlight as they tilt, a darkening that
    saturates within a few degrees and bent the realistic sequences' curves by 0.1; where frame 0
    has no highlight there is none to lose. 1 everywhere for grey frames or near-grey skin."""
    from ..acquisition.ratio import blur, luminance, specular_estimate

    colour = split_colour(neutral, zones)
    if colour is None:
        return np.ones(np.shape(neutral)[:2], np.float32)
    spec = specular_estimate(neutral, colour, False, SPECULAR_SIGMA)
    share = spec / np.maximum(blur(luminance(neutral), SPECULAR_SIGMA), 1e-3)
    return np.exp(-np.clip(share, 0.0, None) / SPECULAR_SHARE).astype(np.float32)


def weights(normals: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The intensity's weights: ``|n - (0, 0, 1)|^2`` of the full expression's map, in the zones
    (even across a valley, so a flash off the lens axis, which darkens one wall and lights the
    other, cancels)."""
    return (deviation(normals, mask) ** 2).sum(axis=-1)


# -- the workers: frame 0 and the options once, then frames --------------------------------------
_STATE: dict = {}


def _init(frame0, points0, mask, regions, options, full, split=False, red=False) -> None:
    import cv2

    cv2.setNumThreads(1)  # a worker a core: OpenCV's own threads would only fight the other worker's
    _STATE.clear()
    _STATE.update(frame0=frame0, points0=points0, mask=mask, regions=regions, options=options, full=full, split=split,
                  red=red)  # fmt: skip


def _landmarks(image: np.ndarray, points):
    """Pass 1: the frame's landmarks, or the reason there are none: frame 0's followed into the
    frame by sparse optical flow (:func:`wrinkles.landmarks.track.follow_landmarks`), or where too
    few follow, detected and tracked from frame 0's by dense optical flow on the skin
    (:func:`wrinkles.landmarks.track.track_landmarks`): a face mesh's points slide over the skin from
    frame to frame, by as much as a small expression moves it."""
    if points is not None:
        return points, None
    from ..landmarks import detect_landmarks
    from ..landmarks.track import follow_landmarks, track_landmarks

    followed = follow_landmarks(_STATE["frame0"], image, _STATE["points0"])
    if followed is not None:
        return followed.points, None
    try:
        found = detect_landmarks(image, "the frame").points
        tracked = track_landmarks(_STATE["frame0"], image, _STATE["points0"], found).points
        return np.where(np.isfinite(tracked), tracked, found), None  # a point the flow lost: as detected
    except WrinklesError as e:
        return None, str(e)


def acquire_frame(image: np.ndarray, points: np.ndarray, ratio: bool = True):
    """The frame's acquisition against frame 0 (with frame 0's zones): ``(normals, ratio, zones)``,
    ``ratio`` that of the luminances (:func:`diffuse_ratio`; None without ``ratio``)."""
    from ..acquisition import acquire

    st = _STATE
    res = acquire(st["frame0"], image, st["points0"], points, mask=st["mask"], regions=st["regions"],
                  options=st["options"])  # fmt: skip
    return res.normals, (diffuse_ratio(st["frame0"], res.warped, res.mask) if ratio else None), res.mask


def diffuse_luminance(image: np.ndarray, row: np.ndarray | None, red: bool = False) -> np.ndarray:
    """A photo's diffuse luminance per pixel, blurred by ``RATIO_BLUR``: its linear RGB projected
    by ``row`` (:func:`wrinkles.acquisition.ratio.diffuse_projection`), or its luminance (None), or
    with ``red`` its linear red: the channel skin reflects most, in which a white specular is the
    smallest share (grey frames: their luminance)."""
    from ..acquisition.ratio import blur, linear_rgb, luminance

    colour = np.asarray(image).ndim == 3 and np.asarray(image).shape[2] >= 3
    if row is not None and colour:
        return blur(linear_rgb(image) @ row, RATIO_BLUR)
    if red and colour:
        return blur(np.ascontiguousarray(linear_rgb(image)[..., 0]), RATIO_BLUR)
    return blur(luminance(image), RATIO_BLUR)


def split_colour(neutral: np.ndarray, zones: np.ndarray) -> np.ndarray | None:
    """The skin's colour in frame 0's zones, against which the flash's white specular is told apart,
    or None where the frames are grey or the skin too near grey for that (its chroma below
    ``MIN_CHROMA``)."""
    from ..acquisition.ratio import skin_colour

    if np.asarray(neutral).ndim == 2 or neutral.shape[2] < 3:
        return None
    c = skin_colour(neutral, zones)
    return None if float(c.max() - c.min()) < MIN_CHROMA * float(c.mean()) else c


def diffuse_projection_of(neutral: np.ndarray, zones: np.ndarray) -> np.ndarray | None:
    """The row giving a pixel's diffuse luminance from its linear RGB (the flash's white specular
    split off per pixel, by :func:`split_colour`), or None where there is no colour to split by."""
    from ..acquisition.ratio import diffuse_projection

    c = split_colour(neutral, zones)
    return None if c is None else diffuse_projection(c).reshape(3)


def diffuse_ratio(neutral: np.ndarray, warped: np.ndarray, zones: np.ndarray) -> np.ndarray:
    """Eq. 1 on the luminances, blurred by ``RATIO_BLUR``: the registered frame's over frame 0's,
    over its median in the zones; 1 where the zones are not whole (their feathered edge, where the
    warp left the frame).

    With the split (``measure(split_specular=True)``), the flash's white specular is taken off pixel
    by pixel, not blurred first as the acquisition's estimate is: a crease's walls lose their
    highlight as they tilt, a darkening that saturates within a few degrees and bends the curve
    (0.1 on the synthetic sequences with specular, 0.01 to 0.06 split). But it reads the colour at
    full resolution, which a video's 4:2:0 chroma does not have: the same clean sequence as an MP4
    then reads 0.05 to 0.08 from its frames (0.01 unsplit)."""
    from ..acquisition.ratio import weighted_median

    if "d0" not in _STATE:
        _STATE["row"] = diffuse_projection_of(neutral, zones) if _STATE.get("split") else None
        _STATE["d0"] = diffuse_luminance(neutral, _STATE["row"], _STATE.get("red", False))
    d0 = _STATE["d0"]
    d = diffuse_luminance(warped, _STATE["row"], _STATE.get("red", False))
    whole = (d0 > 1e-3) & (np.asarray(zones) > 0.99)
    r = np.where(whole, d / np.maximum(d0, 1e-3), 1.0).astype(np.float32)
    return r / max(weighted_median(r, whole.astype(np.float32)), 1e-6)


def _intensity(image: np.ndarray, points: np.ndarray):
    """Pass 2: the frame's intensity ``sum w (1 - r) / sum w (1 - r_full)``, or the reason there is none."""
    try:
        _, ratio, _ = acquire_frame(image, points)
    except WrinklesError as e:
        return None, str(e)
    w, denominator = _STATE["full"]
    return float((darkening(ratio) * w).sum() / denominator), None


def _run(fn, jobs: Iterable, state: tuple, workers: int):
    """``(item, result)`` of ``fn(*args)`` for each ``(item, args or None)`` in order; at most
    ``IN_FLIGHT * workers`` held at a time. ``args`` None: the item is passed through (skipped)."""
    if workers <= 1:
        _init(*state)
        for item, args in jobs:
            yield item, (None if args is None else fn(*args))
        return
    ctx = multiprocessing.get_context("spawn")  # MediaPipe and OpenGL do not survive a fork
    with cf.ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init, initargs=state) as pool:
        queue: list = []
        for item, args in jobs:
            queue.append((item, None if args is None else pool.submit(fn, *args)))
            while len(queue) >= IN_FLIGHT * workers:
                it, fut = queue.pop(0)
                yield it, (None if fut is None else fut.result())
        for it, fut in queue:
            yield it, (None if fut is None else fut.result())


def frame_zero(frames, landmarks_of):
    """The sequence's first frame, taken from the iterator ``frames``, and its landmarks (detected
    when ``landmarks_of`` has none): a frame 0 that does not read, or shows no face, is an error."""
    frame = next(frames, None)
    points = landmarks_of(frame.name) if frame is not None else None
    if frame is None or frame.image is None:
        raise WrinklesError(f"frame 0 cannot be read ({frame.problem if frame else 'no frames'})")
    if points is None:
        from ..landmarks import detect_landmarks

        points = detect_landmarks(frame.image, "frame 0").points
    return frame, points


def measure(frames: Callable[[], Iterable], landmarks_of: Callable[[str], np.ndarray | None], *, mask=None,
            regions=None, options: AcquisitionOptions | None = None, last: bool = False, workers: int = 2,
            split_specular: bool = False, red: bool = False,
            say: Callable[[str], None] | None = None) -> Samples:  # fmt: skip
    """Measure a sequence: progress, then intensity (two streamed passes).

    Parameters
    ----------
    frames : callable
        Returns a fresh iterator of :class:`wrinkles.io.sequence.Frame`, frame 0 first (called twice).
    landmarks_of : callable
        A frame's name to its landmarks (None: detected).
    mask, regions : optional
        The zones, as :func:`wrinkles.acquisition.acquire` takes them.
    options : AcquisitionOptions, optional
        The acquisition's.
    last : bool
        The last frame is the full expression (else the one whose landmarks move most).
    workers : int
        Worker processes (1: in this process).
    split_specular : bool
        Take the flash's white specular off each pixel before the ratio (:func:`diffuse_ratio`):
        for shiny skin in frames of full colour resolution (a video's 4:2:0 chroma and its
        compression make the split noisier than the specular it takes off).
    red : bool
        Read the ratio in the linear red channel, not the luminance: a white specular is a smaller
        share of it, which the walls' lost highlight bends the curve by less (realistic synthetic
        frames 0.08 -> 0.05), but a video's compressed, subsampled chroma is in it too (the same
        clean sequence as an MP4 reads 0.02 to 0.05 from its frames, against 0.01 to 0.02): for
        frames of full colour resolution.
    say : callable, optional
        Progress lines, and a warning per skipped frame.

    Returns
    -------
    Samples
    """
    say = say or (lambda m: None)
    it = iter(frames())
    first, points0 = frame_zero(it, landmarks_of)
    samples = [Sample(first.index, first.name, points0, np.zeros_like(points0, dtype=np.float32), 0.0)]
    skipped: list[tuple[str, str]] = []

    def skip(frame, why):
        skipped.append((frame.name, why))
        say(f"warning: frame {frame.name} skipped: {why}")

    state: tuple = (first.image, points0, mask, regions, options, None, split_specular, red)
    jobs = ((f, None if f.image is None else (f.image, landmarks_of(f.name))) for f in it)
    for frame, out in _run(_landmarks, jobs, state, workers):
        pts, why = out if out is not None else (None, frame.problem)
        if pts is None:
            skip(frame, why)
            continue
        (s, r, t), _ = trimmed_similarity(pts, points0)
        samples.append(
            Sample(frame.index, frame.name, pts, (apply_similarity(s, r, t, pts) - points0).astype(np.float32))
        )
        if len(samples) % 25 == 0:
            say(f"progress: {len(samples)} frames' landmarks")
    if len(samples) < 2:
        raise WrinklesError("no frame but frame 0 could be measured: no curve")
    disp = np.stack([s.displacement.reshape(-1) for s in samples]).astype(np.float64)
    full = len(samples) - 1 if last else int(np.argmax(np.linalg.norm(disp, axis=1)))
    if float(disp[full] @ disp[full]) <= 0:
        raise WrinklesError("the landmarks never move from frame 0: no expression to measure the progress of")
    _init(*state)
    full_frame = next(f for f in frames() if f.index == samples[full].index)
    normals, ratio, zones = acquire_frame(full_frame.image, samples[full].landmarks)
    w = weights(normals, zones)
    w = w * specular_weights(first.image, zones)
    denominator = float((darkening(ratio) * w).sum())
    if denominator <= 0:
        raise WrinklesError(f"the full expression (frame {samples[full].name}) shows no wrinkle in the zones")
    state = (*state[:5], (w, denominator), split_specular, red)
    by_index = {s.index: s for s in samples[1:]}
    jobs = ((f, (f.image, by_index[f.index].landmarks)) for f in frames() if f.index in by_index)
    for frame, out in _run(_intensity, jobs, state, workers):
        value, why = out if out is not None else (None, frame.problem)
        if value is None:
            skip(frame, why)
            continue
        by_index[frame.index].intensity = value
    say(f"measured {sum(np.isfinite(s.intensity) for s in samples)} frames, {len(skipped)} skipped")
    return Samples(samples, skipped, full)


def _track(image: np.ndarray, points):
    """``track``: the frame's landmarks (detected when not given) and its wrinkle map as a picture, or the reason."""
    from ..acquisition.preview import normals_picture

    pts, why = _landmarks(image, points)
    if pts is None:
        return None, why
    try:
        normals, _, _ = acquire_frame(image, pts, ratio=False)
    except WrinklesError as e:
        return None, str(e)
    return normals_picture(normals), None


def track(frames: Iterable, landmarks_of: Callable[[str], np.ndarray | None], *, mask=None, regions=None,
          options: AcquisitionOptions | None = None, workers: int = 2):  # fmt: skip
    """Every frame's wrinkle map against frame 0 (the paper's video-based extraction, its future
    work): ``(frame, picture or None, why or None)`` in frame order, streamed.

    Parameters
    ----------
    frames : iterable of io.sequence.Frame
        Frame 0 first.
    landmarks_of : callable
        A frame's name to its landmarks (None: detected).
    mask, regions : optional
        The zones, as :func:`wrinkles.acquisition.acquire` takes them.
    options : AcquisitionOptions, optional
        The acquisition's.
    workers : int
        Worker processes (1: in this process).

    Returns
    -------
    iterator of (Frame, (H, W, 3) uint8 or None, str or None)
    """
    from dataclasses import replace

    options = options or AcquisitionOptions(method="literal")
    options = replace(options, grid_step=options.grid_step or TRACK_GRID_STEP)
    it = iter(frames)
    first, points0 = frame_zero(it, landmarks_of)
    yield first, np.full((*first.image.shape[:2], 3), (128, 128, 255), np.uint8), None
    state = (first.image, points0, mask, regions, options, None)
    jobs = ((f, None if f.image is None else (f.image, landmarks_of(f.name))) for f in it)
    for frame, out in _run(_track, jobs, state, workers):
        picture, why = out if out is not None else (None, frame.problem)
        yield frame, picture, why
