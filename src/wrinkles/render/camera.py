"""Cameras: look-at, perspective and orthographic projections, framing a set of points.

Convention: right-handed, +Y up, the camera looks down its -Z; glTF assets face +Z, so the
default camera sits on +Z looking back at the face. Matrices are (4, 4) for column vectors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """A view matrix (world to camera) looking from ``eye`` at ``target``."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    f = target - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fovy_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """An OpenGL perspective projection matrix."""
    f = 1.0 / math.tan(math.radians(fovy_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    """An OpenGL orthographic projection matrix."""
    m = np.eye(4)
    m[0, 0] = 2 / (right - left)
    m[1, 1] = 2 / (top - bottom)
    m[2, 2] = -2 / (far - near)
    m[:3, 3] = [-(right + left) / (right - left), -(top + bottom) / (top - bottom), -(far + near) / (far - near)]
    return m


@dataclass
class Camera:
    """A view and a projection matrix, and the eye position (for specular light)."""

    view: np.ndarray
    proj: np.ndarray
    eye: np.ndarray

    @property
    def view_proj(self) -> np.ndarray:
        """Projection times view: world to clip space."""
        return self.proj @ self.view


def frame_points(
    points: np.ndarray, aspect: float = 1.0, yaw_deg: float = 0.0, fovy_deg: float = 25.0, margin: float = 1.15
) -> Camera:
    """A perspective camera on the +Z side of the points' centre (turned by ``yaw``), fitting them."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2
    half = (hi - lo) / 2
    # fit the larger of the box's width and height (turned boxes: its diagonal in x and z)
    yaw = math.radians(yaw_deg)
    width = abs(math.cos(yaw)) * half[0] + abs(math.sin(yaw)) * half[2]
    depth = abs(math.sin(yaw)) * half[0] + abs(math.cos(yaw)) * half[2]
    tan = math.tan(math.radians(fovy_deg) / 2)
    dist = max(half[1] * margin / tan, width * margin / (tan * aspect)) + depth
    eye = centre + dist * np.array([math.sin(yaw), 0.0, math.cos(yaw)])
    return Camera(look_at(eye, centre), perspective(fovy_deg, aspect, dist * 0.05, dist * 4), eye)


def ortho_front(lo: np.ndarray, hi: np.ndarray) -> Camera:
    """An orthographic camera looking down -Z at the box [lo, hi] (x right, y up): a flash photo."""
    eye = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] + 1.0])
    view = look_at(eye, eye - [0, 0, 1])
    hx, hy = (hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2
    return Camera(view, orthographic(-hx, hx, -hy, hy, 0.01, hi[2] - lo[2] + 2.0), eye)
