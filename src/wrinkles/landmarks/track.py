"""Landmarks tracked from the neutral photo into the expression photo by dense optical flow.

A face-mesh detector places its points from the face's overall look, not from the skin under them:
between two expressions its points slide by several pixels (on the demo face, by as much as the
expression moves the skin), and a pose fitted to that motion fits the detector. The skin's own texture
(pores, freckles, stubble) moves with the skin. So: warp the expression photo onto the neutral by a
smoothed thin-plate spline on the detected landmarks (it takes out the head's motion and the bulk of
the expression), measure the rest with dense optical flow (DIS), keep the points whose forward and
backward flows agree, and send them back through the spline.

Convention: points are ``(x, y)`` pixels of their photo; NaN rows are points not known or not tracked.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..warp.grid import dense_map
from ..warp.tps import drop_coincident, fit_tps

WORK_SIZE = 1600  # the flow runs on the photos shrunk so their long side is at most this (pixels)
PREWARP_SMOOTHING = 1.0  # thin-plate smoothing of the prewarp (normalised units): relaxes noisy detections
MAX_FB_ERROR = 1.0  # forward-backward disagreement allowed, in working pixels


@dataclass
class TrackResult:
    """The expression photo's landmarks as tracked, and which ones were."""

    points: np.ndarray  # (N, 2) float64 pixels of the expression photo, NaN where not tracked
    tracked: np.ndarray  # (N,) bool
    fb_error: np.ndarray  # (N,) forward-backward disagreement, working pixels (NaN where not measured)


def _gray(image: np.ndarray, scale: float) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim == 3:
        img = cv2.cvtColor(np.ascontiguousarray(img[..., :3]), cv2.COLOR_RGB2GRAY)
    if img.dtype != np.uint8:
        top = 65535.0 if img.dtype == np.uint16 else 1.0
        img = np.clip(img.astype(np.float32) / top * 255.0 + 0.5, 0, 255).astype(np.uint8)
    if scale != 1.0:
        img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(img)


def _sample(flow: np.ndarray, pts: np.ndarray) -> np.ndarray:
    xy = pts.astype(np.float32).reshape(-1, 1, 2)
    out = cv2.remap(flow, xy[..., 0], xy[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=np.nan)
    return out.reshape(-1, 2).astype(np.float64)


def track_landmarks(neutral: np.ndarray, expression: np.ndarray, points_neutral: np.ndarray,
                    points_expression: np.ndarray) -> TrackResult:  # fmt: skip
    """Track ``points_neutral`` into ``expression``, starting from the detected ``points_expression``.

    ``neutral``, ``expression``: the photos (``(H, W, 3)`` RGB or ``(H, W)``, any size each). Points
    that leave the photo, or whose forward and backward flows disagree by more than
    ``MAX_FB_ERROR`` (occlusion, a lip parting, no texture), come back NaN.

    Parameters
    ----------
    neutral, expression : array
        The photos.
    points_neutral, points_expression : (N, 2) float
        The neutral's landmarks, and the expression's as detected (the flow's starting point).

    Returns
    -------
    TrackResult
        ``points`` ``(N, 2)`` float64 in the expression photo (NaN where not tracked), ``tracked``
        ``(N,)`` bool, ``fb_error`` the forward-backward disagreement.
    """
    pn, pe = np.asarray(points_neutral, np.float64), np.asarray(points_expression, np.float64)
    if pn.shape != pe.shape:
        raise ValueError(f"point sets of different shapes {pn.shape} and {pe.shape}")
    scale = min(1.0, WORK_SIZE / max(*np.shape(neutral)[:2], *np.shape(expression)[:2]))
    g0, g1 = _gray(neutral, scale), _gray(expression, scale)
    n, e = pn * scale, pe * scale
    both = np.isfinite(n).all(1) & np.isfinite(e).all(1)
    src, dst, _ = drop_coincident(n[both], e[both])
    tps = fit_tps(src, dst, smoothing=PREWARP_SMOOTHING)  # neutral pixels -> expression pixels
    mx, my = dense_map(tps, g0.shape)
    warped = cv2.remap(g1, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    dis = cv2.DISOpticalFlow.create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    fwd, bwd = dis.calc(g0, warped, None), dis.calc(warped, g0, None)
    ok = np.isfinite(n).all(1)
    fb = np.full(len(n), np.nan)
    out = np.full_like(n, np.nan)
    if ok.any():
        f = _sample(fwd, n[ok])
        moved = n[ok] + f
        fb[ok] = np.linalg.norm(f + _sample(bwd, moved), axis=1)
        out[ok] = tps(moved) / scale
    h, w = np.shape(expression)[:2]
    inside = (out[:, 0] >= 0) & (out[:, 0] <= w - 1) & (out[:, 1] >= 0) & (out[:, 1] <= h - 1)
    tracked = ok & (fb <= MAX_FB_ERROR) & inside
    out[~tracked] = np.nan
    return TrackResult(out, tracked, fb)


LK_WINDOW = 21  # pixels: the sparse flow's window (follow_landmarks)
LK_LEVELS = 4  # its pyramid's levels above the photo: motions of up to about 2^4 windows
MIN_FOLLOWED = 0.9  # the share of the points that must follow for the rest to be filled in


def follow_landmarks(neutral: np.ndarray, frame: np.ndarray, points_neutral: np.ndarray) -> TrackResult | None:
    """Frame 0's landmarks followed into a frame by sparse pyramidal Lucas-Kanade flow, straight
    from frame 0 (no drift from frame to frame), forward and backward; the points that do not follow
    (forward and backward disagree by more than ``MAX_FB_ERROR``, or leave the frame) are placed by
    a thin-plate spline through those that do. None when fewer than ``MIN_FOLLOWED`` of them follow
    (a turn, a blink, a cut): the caller detects instead.

    A video's neighbouring frames differ by a little motion: on the skin's texture a window's flow
    is sub-pixel, which a face mesh's detector is not, and it costs milliseconds where detection and
    :func:`track_landmarks` cost a tenth of a second.

    Parameters
    ----------
    neutral, frame : array
        Frame 0 and the frame (``(H, W, 3)`` RGB or ``(H, W)``), of one size.
    points_neutral : (N, 2) float
        Frame 0's landmarks.

    Returns
    -------
    TrackResult or None
    """
    g0, g1 = _gray(neutral, 1.0), _gray(frame, 1.0)
    p0 = np.asarray(points_neutral, np.float32).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01)
    win = (LK_WINDOW, LK_WINDOW)
    p1, st1, _ = cv2.calcOpticalFlowPyrLK(g0, g1, p0, None, winSize=win, maxLevel=LK_LEVELS, criteria=crit)
    pb, st2, _ = cv2.calcOpticalFlowPyrLK(g1, g0, p1, None, winSize=win, maxLevel=LK_LEVELS, criteria=crit)
    fb = np.linalg.norm((pb - p0).reshape(-1, 2), axis=1).astype(np.float64)
    out = p1.reshape(-1, 2).astype(np.float64)
    h, w = g1.shape[:2]
    inside = (out[:, 0] >= 0) & (out[:, 0] <= w - 1) & (out[:, 1] >= 0) & (out[:, 1] <= h - 1)
    ok = (st1.ravel() == 1) & (st2.ravel() == 1) & (fb <= MAX_FB_ERROR) & inside
    if ok.mean() < MIN_FOLLOWED:
        return None
    if not ok.all():
        src = np.asarray(points_neutral, np.float64)
        s, d, _ = drop_coincident(src[ok], out[ok])
        out[~ok] = fit_tps(s, d, smoothing=0.0)(src[~ok])
    return TrackResult(out, ok, fb)
