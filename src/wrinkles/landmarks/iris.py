"""Iris centres past the face mesh: MediaPipe's dedicated iris network, then the limbus.

The face mesh's own irises (points 468-477) are coarse: on 1350-pixel portraits they sit 2 to 4 px
below the pupils. So each eye is run through MediaPipe's iris network the way its iris-tracking
pipeline does it: a level square crop 2.3 times the eye-corner span (corners 33-133 and 362-263),
the subject's left eye mirrored, 64x64 pixels. The network's answer is averaged over 15 such crops
jittered in size and place, which evens out its 2.4-pixel input grid. Last, the centre is moved
along the eye's axis to the circle that fits the limbus best at full resolution: the iris shows
its sides, where it meets the white of the eye, and hides its top and bottom under the lids, so
those edges settle the centre along the axis. Across it, the network's answer and the limbus's
disagree: a lid lowered over the iris pulls the network's answer, and a lid's or the lashes' step
pulls the limbus's. The centre is taken halfway between them (``ACROSS_BLEND``): the circle of the
radius found, fitted again with its centre free both ways to the sides' steps within
``ACROSS_SECTOR`` degrees of the axis.

Geometry here is pure NumPy (pixel centres at integers, x right, y down); only
:class:`IrisNetwork` touches MediaPipe.
"""

from __future__ import annotations

import time
from functools import lru_cache
from importlib import resources
from pathlib import Path

import cv2
import numpy as np

from ..errors import WrinklesError
from . import _mediapipe
from . import scheme as S

CROP = 64  # the network's input side
EYE_SCALE = 2.3  # crop side / eye-corner span (MediaPipe's iris ROI)
JITTER_SCALES = (2.1, 2.3, 2.5)
JITTER_SHIFTS = ((0.0, 0.0), (0.05, 0.0), (-0.05, 0.0), (0.0, 0.05), (0.0, -0.05))  # x corner span
LIMBUS_SECTOR = 45.0  # degrees either side of the eye axis where the limbus edge is sampled
MIN_EDGES = 12
# across the axis: halfway from the network's answer to the limbus's circle, fitted to the steps
# within ACROSS_SECTOR degrees of the axis (45 lets the lids' steps in). On the eight FRL eyes,
# changed as other photos may differ (benchmarks/landmarks.py --perturb), the worst reads 2.86 px
# (the network's answer across: 3.18 under lids lowered 20 px; the limbus's alone: 3.02 under 6 px).
ACROSS_SECTOR = 30.0
ACROSS_BLEND = 0.5

# (first corner, second corner, first of the five iris points, mirrored); subject's right eye first
EYES = (
    (S.EYE_OUTER_RIGHT, S.EYE_INNER_RIGHT, S.IRIS_RIGHT, False),
    (S.EYE_INNER_LEFT, S.EYE_OUTER_LEFT, S.IRIS_LEFT, True),
)


def eye_crop_matrix(a, b, *, mirror: bool, scale: float = EYE_SCALE, centre=None, size: int = CROP) -> np.ndarray:
    """The ``(2, 3)`` affine map from crop pixels to image pixels of a level eye crop.

    The crop is a square of side ``scale * max(|dx|, |dy|)`` of the corner span ``b - a``, centred on
    the corners' midpoint (or ``centre``), turned so that ``a -> b`` runs along the crop's x axis,
    and mirrored left-right when ``mirror``.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    c = (a + b) / 2 if centre is None else np.asarray(centre, float)
    d = b - a
    side = scale * max(abs(d[0]), abs(d[1]), 1e-6)
    ang = np.arctan2(d[1], d[0])
    rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    lin = rot @ np.diag([-1.0 if mirror else 1.0, 1.0]) * (side / size)
    # crop pixel centre i sits at (i + 0.5) / size of the side, from the square's corner
    t = c + lin @ np.full(2, 0.5) - lin @ np.full(2, size / 2)
    return np.hstack([lin, t[:, None]])


def apply_affine(m: np.ndarray, pts) -> np.ndarray:
    """Points ``(N, 2)`` through a 2x3 affine matrix."""
    return np.asarray(pts, float) @ m[:, :2].T + m[:, 2]


def cut_crops(image: np.ndarray, mats: list[np.ndarray], size: int = CROP) -> list[np.ndarray]:
    """Resample ``image`` through each ``m`` (crop -> image), blurred first where the crop shrinks
    it (Gaussian, sigma half a crop pixel). Crops of one scale share one blurred region."""
    h, w = image.shape[:2]
    out: list[np.ndarray | None] = [None] * len(mats)
    steps = [float(np.sqrt(abs(np.linalg.det(m[:, :2])))) for m in mats]  # image px per crop px
    for step in sorted(set(steps)):
        group = [i for i, st in enumerate(steps) if st == step]
        corners = np.concatenate(
            [apply_affine(mats[i], [[-1, -1], [size, -1], [-1, size], [size, size]]) for i in group]
        )
        sigma = 0.5 * step if step > 1 else 0.0
        pad = int(np.ceil(3 * sigma)) + 2
        x0, y0 = (np.floor(corners.min(0)) - pad).astype(int)
        x1, y1 = (np.ceil(corners.max(0)) + pad).astype(int) + 1
        x0, y0 = min(max(0, x0), w - 1), min(max(0, y0), h - 1)  # an eye off the image: its edge
        x1, y1 = max(min(w, x1), x0 + 1), max(min(h, y1), y0 + 1)
        roi = image[y0:y1, x0:x1]
        if sigma > 0:
            roi = cv2.GaussianBlur(roi, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE)
        for i in group:
            local = mats[i].copy()
            local[:, 2] -= (x0, y0)
            out[i] = cv2.warpAffine(
                roi, local, (size, size), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_REPLICATE
            )
    assert all(o is not None for o in out)
    return out  # type: ignore[return-value]


def limbus_edges(
    grey: np.ndarray, centre, radius: float, axis_angle: float, sector: float = LIMBUS_SECTOR
) -> np.ndarray:
    """Points ``(K, 2)`` on the limbus: the strongest dark-to-bright step outward along rays.

    Rays leave ``centre`` within ``sector`` degrees of the eye axis on both sides, and are searched
    from 0.65 to 1.35 ``radius``; steps weaker than half the median are dropped (eyelid, lashes).
    """
    c = np.asarray(centre, float)
    smooth = cv2.GaussianBlur(np.asarray(grey, np.float32), (0, 0), max(0.8, radius / 16))
    deg = np.arange(-sector, sector + 1e-9, 2.0)
    phi = np.radians(np.concatenate([deg, 180.0 + deg])) + axis_angle
    ts = np.arange(0.65, 1.35, 0.02) * radius
    dx, dy = np.cos(phi), np.sin(phi)
    xs = (c[0] + ts[None, :] * dx[:, None]).astype(np.float32)
    ys = (c[1] + ts[None, :] * dy[:, None]).astype(np.float32)
    prof = cv2.remap(smooth, xs, ys, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    g = np.gradient(prof, axis=1)
    peak = np.argmax(g, axis=1)
    k = np.clip(peak, 1, len(ts) - 2)
    n = np.arange(len(k))
    gm, g0, gp = g[n, k - 1], g[n, k], g[n, k + 1]
    den = gm - 2 * g0 + gp
    sub = np.divide(0.5 * (gm - gp), den, out=np.zeros_like(den), where=np.abs(den) > 1e-9)
    t = np.interp(k + np.clip(sub, -1, 1), np.arange(len(ts)), ts)  # parabolic sub-sample peak
    ok = (peak > 0) & (peak < len(ts) - 1) & (g0 > 0)  # a peak inside the searched band
    if ok.any():
        ok &= g0 > 0.5 * np.median(g0[ok])
    return np.stack([c[0] + t * dx, c[1] + t * dy], axis=1)[ok]


def fit_centre_along_axis(
    points: np.ndarray, centre, radius: float, axis_angle: float, iters: int = 10
) -> tuple[np.ndarray, float]:
    """The circle through ``points`` whose centre may move along the axis only (Huber-weighted
    Gauss-Newton on the geometric distances); returns its centre and radius."""
    c0 = np.asarray(centre, float)
    e = np.array([np.cos(axis_angle), np.sin(axis_angle)])
    u, r = 0.0, float(radius)
    for _ in range(iters):
        d = points - (c0 + u * e)
        rho = np.hypot(d[:, 0], d[:, 1]) + 1e-9
        res = rho - r
        s = max(1.4826 * np.median(np.abs(res)), 0.25)
        w = np.minimum(1.0, 1.5 * s / np.maximum(np.abs(res), 1e-9))
        jac = np.stack([-(d @ e) / rho, -np.ones(len(points))], axis=1)
        step = np.linalg.solve((jac * w[:, None]).T @ jac + 1e-9 * np.eye(2), -(jac * w[:, None]).T @ res)
        u, r = u + step[0], r + step[1]
        if np.abs(step).max() < 1e-4:
            break
    return c0 + u * e, r


def fit_centre(points: np.ndarray, centre, radius: float, iters: int = 10) -> np.ndarray:
    """The centre of the circle of ``radius`` through ``points``, free to move both ways
    (Huber-weighted Gauss-Newton on the geometric distances)."""
    c = np.asarray(centre, float).copy()
    for _ in range(iters):
        d = points - c
        rho = np.hypot(d[:, 0], d[:, 1]) + 1e-9
        res = rho - radius
        s = max(1.4826 * np.median(np.abs(res)), 0.25)
        w = np.minimum(1.0, 1.5 * s / np.maximum(np.abs(res), 1e-9))
        jac = -d / rho[:, None]
        step = np.linalg.solve((jac * w[:, None]).T @ jac + 1e-9 * np.eye(2), -(jac * w[:, None]).T @ res)
        c = c + step
        if np.abs(step).max() < 1e-4:
            break
    return c


def refine_to_limbus(
    grey: np.ndarray, centre, radius: float, axis_angle: float, across: float = ACROSS_BLEND
) -> np.ndarray:
    """``centre`` moved along the eye axis onto the limbus circle, then ``across`` of the way to
    that circle's centre fitted free both ways (:func:`fit_centre`; 0: along the axis only);
    unchanged where the edges are too few or the fit strays (more than 0.3 radius, or a radius off
    by more than 30%), and not moved across where the second fit strays."""
    c0 = np.asarray(centre, float)
    c, r = c0, float(radius)
    for _ in range(2):  # edges sampled again around the first fit
        pts = limbus_edges(grey, c, r, axis_angle)
        if len(pts) < MIN_EDGES:
            return c0
        c, r = fit_centre_along_axis(pts, c, r, axis_angle)
        if not (
            np.all(np.isfinite(c)) and np.linalg.norm(c - c0) <= 0.3 * radius and 0.7 * radius <= r <= 1.3 * radius
        ):
            return c0
    if across == 0:
        return c
    pts = limbus_edges(grey, c, r, axis_angle, sector=ACROSS_SECTOR)
    if len(pts) < MIN_EDGES:
        return c
    free = fit_centre(pts, c, r)
    if not (np.all(np.isfinite(free)) and np.linalg.norm(free - c0) <= 0.3 * radius):
        return c
    return c + across * (free - c)


class IrisNetwork:
    """MediaPipe's iris network (``graphs/iris_landmark.pbtxt``) as one long-running graph with a
    branch per eye, so that the two eyes' crops run side by side on two cores. One caller at a
    time: like MediaPipe's solutions, it is not safe to share between threads."""

    def __init__(self, branches: int = 2):
        try:
            import mediapipe
            from google.protobuf import text_format
            from mediapipe.framework import calculator_pb2
            from mediapipe.python import packet_creator, packet_getter
            from mediapipe.python._framework_bindings import calculator_graph, resource_util
        except ImportError as e:
            raise _mediapipe.missing(e) from None
        self._image_frame, self._proto = packet_creator.create_image_frame, packet_getter.get_proto
        self._srgb = mediapipe.ImageFormat.SRGB
        resource_util.set_resource_dir(str(Path(mediapipe.__file__).parents[1]))  # model paths are relative
        text = resources.files(__package__).joinpath("graphs/iris_landmark.pbtxt").read_text()
        one = text_format.Parse(text, calculator_pb2.CalculatorGraphConfig())
        cfg = calculator_pb2.CalculatorGraphConfig()
        for k in range(branches):  # the one-eye graph again, its streams named per branch
            cfg.input_stream.append(f"image_{k}")
            cfg.output_stream.append(f"iris_{k}")
            for node in one.node:
                copy = cfg.node.add()
                copy.CopyFrom(node)
                del copy.input_stream[:], copy.output_stream[:]
                copy.input_stream.extend(_branch(s, k) for s in node.input_stream)
                copy.output_stream.extend(_branch(s, k) for s in node.output_stream)
        self._found: list[list[tuple[int, np.ndarray]]] = [[] for _ in range(branches)]
        self._graph = calculator_graph.CalculatorGraph(graph_config=cfg)
        for k in range(branches):
            self._graph.observe_output_stream(
                f"iris_{k}",
                lambda _, packet, k=k: self._found[k].append(
                    (packet.timestamp.value, np.array([[p.x, p.y] for p in self._proto(packet).landmark]))
                ),
            )
        self._graph.start_run()
        self._time = 0

    def __call__(self, crops: list[list[np.ndarray]]) -> list[np.ndarray]:
        """Per branch, the five iris points ``(n, 5, 2)`` of its ``n`` RGB uint8 crops, in crop pixels."""
        for found in self._found:
            found.clear()
        start = self._time
        for k, branch in enumerate(crops):
            for i, crop in enumerate(branch):
                frame = self._image_frame(image_format=self._srgb, data=np.ascontiguousarray(crop))
                self._graph.add_packet_to_input_stream(f"image_{k}", frame.at(start + i))
        self._time = start + max(map(len, crops), default=0)
        self._graph.wait_until_idle()
        out = []
        for k, branch in enumerate(crops):
            pts = np.array([p for _, p in sorted(self._found[k], key=lambda tp: tp[0])]).reshape(-1, 5, 2)
            if len(pts) != len(branch):
                raise WrinklesError(f"the iris network answered {len(pts)} of {len(branch)} eye crops")
            size = np.array([[c.shape[1], c.shape[0]] for c in branch], float)[:, None, :]
            out.append(pts * size - 0.5)
        return out


def _branch(stream: str, k: int) -> str:
    tag, _, name = stream.rpartition(":")
    return f"{tag}:{name}_{k}" if tag else f"{name}_{k}"


@lru_cache(maxsize=1)
def iris_network() -> IrisNetwork:
    """The process's one iris network, started (and its first, logging inference run) quietly."""
    with _mediapipe.quiet():
        net = IrisNetwork(len(EYES))
        net([[np.zeros((CROP, CROP, 3), np.uint8)]] * len(EYES))
        time.sleep(0.05)
    return net


def jittered_crops(image: np.ndarray, a, b, *, mirror: bool) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The 15 jittered eye crops of one eye, and their crop-to-image matrices."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    mid, span = (a + b) / 2, np.linalg.norm(b - a)
    mats = [
        eye_crop_matrix(a, b, mirror=mirror, scale=scale, centre=mid + np.asarray(shift) * span)
        for scale in JITTER_SCALES
        for shift in JITTER_SHIFTS
    ]
    return cut_crops(image, mats), mats


def refine_irises(image: np.ndarray, points: np.ndarray, across: float = ACROSS_BLEND) -> np.ndarray:
    """``points`` (478, 2) with both irises (468-472, 473-477) from the iris network, each moved onto
    the limbus: along its eye's axis, and ``across`` of the way across it (:func:`refine_to_limbus`).
    ``image`` is the RGB uint8 photo the points belong to."""
    out = np.array(points, float)
    h, w = image.shape[:2]
    jobs = [jittered_crops(image, out[ia], out[ib], mirror=mirror) for ia, ib, _, mirror in EYES]
    with _mediapipe.quiet():
        found = iris_network()([crops for crops, _ in jobs])
    for (ia, ib, first, mirror), (_, mats), pts in zip(EYES, jobs, found, strict=False):
        iris = np.mean([apply_affine(m, p) for m, p in zip(mats, pts, strict=False)], axis=0)  # the 15 crops' mean
        centre = iris[0]
        radius = float(np.linalg.norm(iris[1:] - centre, axis=1).mean())
        if not (np.all(np.isfinite(iris)) and radius >= 1.0):
            continue
        a, b = out[ia], out[ib]
        axis = float(np.arctan2(b[1] - a[1], b[0] - a[0]))
        # the limbus search reaches 1.35 radius from the centre: grey, at full resolution, around it
        pad = int(np.ceil(1.6 * radius)) + 4
        x0, y0 = max(0, int(centre[0]) - pad), max(0, int(centre[1]) - pad)
        x1, y1 = min(w, int(centre[0]) + pad + 1), min(h, int(centre[1]) + pad + 1)
        shift = np.zeros(2)
        if x1 - x0 > 4 and y1 - y0 > 4:
            grey = cv2.cvtColor(np.ascontiguousarray(image[y0:y1, x0:x1]), cv2.COLOR_RGB2GRAY)
            shift = refine_to_limbus(grey, centre - (x0, y0), radius, axis, across) + (x0, y0) - centre
        # the face mesh lists a mirrored eye's two side points the other way round; keep its order
        order = [0, 3, 2, 1, 4] if mirror else [0, 1, 2, 3, 4]
        out[first : first + 5] = iris[order] + shift
    return out
