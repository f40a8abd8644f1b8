"""An interactive window (GLFW): the renderer drawn to the screen, keys to change what it shows.

The window creates its own OpenGL 3.3 core context and hands it to a :class:`Renderer`, as any
caller does; the keys only change a :class:`ViewerState`.
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

from ..errors import WrinklesError

KEYS = """\
keys:
  0 neutral, 1-9 the expressions in the poses file's order
  V  next view (shaded, normals, influence, coefficients:1, coefficients:2, ...)
  W  wrinkles on/off      B  whiteout / RNM
  Up / Down  expression strength +/- 10 %      Left / Right  turn the head
  Esc or Q  quit
"""


@dataclass
class ViewerState:
    """What the window shows: an expression (-1: neutral) at a strength, a view, wrinkles, blend, yaw."""

    n_expressions: int
    n_views: int
    expression: int = -1
    strength: float = 1.0
    view: int = 0
    wrinkles: bool = True
    blend: str = "whiteout"
    yaw: float = 0.0
    quit: bool = field(default=False)

    def key(self, glfw, key: int) -> bool:
        """Apply one key press; returns True when the camera must turn."""
        if key in (glfw.KEY_ESCAPE, glfw.KEY_Q):
            self.quit = True
        elif glfw.KEY_0 <= key <= glfw.KEY_9:
            k = key - glfw.KEY_0 - 1
            self.expression = k if k < self.n_expressions else self.expression
        elif key == glfw.KEY_V:
            self.view = (self.view + 1) % self.n_views
        elif key == glfw.KEY_W:
            self.wrinkles = not self.wrinkles
        elif key == glfw.KEY_B:
            self.blend = "rnm" if self.blend == "whiteout" else "whiteout"
        elif key == glfw.KEY_UP:
            self.strength = min(1.0, self.strength + 0.1)
        elif key == glfw.KEY_DOWN:
            self.strength = max(0.0, self.strength - 0.1)
        elif key in (glfw.KEY_LEFT, glfw.KEY_RIGHT):
            self.yaw += -10.0 if key == glfw.KEY_LEFT else 10.0
            return True
        return False


@contextmanager
def glfw_window(size: tuple[int, int], title: str = "wrinkles"):
    """A GLFW window with a current OpenGL 3.3 core context; yields ``(glfw, window, moderngl context)``."""
    try:
        import glfw
    except ImportError:
        raise WrinklesError("glfw is not installed (pip install glfw)") from None
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise WrinklesError("no display (DISPLAY is not set); use `wrinkles render` for offscreen images")
    if not glfw.init():
        raise WrinklesError("GLFW could not start (no usable display or OpenGL)")
    try:
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        win = glfw.create_window(size[0], size[1], title, None, None)
        if not win:
            raise WrinklesError("could not open an OpenGL 3.3 window")
        glfw.make_context_current(win)
        glfw.swap_interval(0)
        import moderngl

        yield glfw, win, moderngl.create_context()
    finally:
        glfw.terminate()


def run_viewer(character, poses, rig, maps, curve, mode: str, size: tuple[int, int], frames: int = 0) -> None:
    """Open the window and draw until it is closed (or after ``frames`` frames, for tests).

    Parameters
    ----------
    character : Character
        The rig to draw.
    poses : PosesFile
        Its reference poses and expressions (the keys switch between them).
    rig : WrinkleRig
        Eq. 4's terms.
    maps : list of (H, W, 3) float32
        The wrinkle maps, one per reference pose.
    curve : callable
        Eq. 6 or another (:func:`wrinkles.animate.load_curve`).
    mode : {"paper", "weighted"}
        Eq. 5's sum.
    size : (int, int)
        The window's ``(W, H)``.
    frames : int
        Close after this many frames (0: when the user closes it).

    Returns
    -------
    None
    """
    from ..rig import mix_poses
    from .renderer import Renderer, View

    with (
        glfw_window(size) as (glfw, win, ctx),
        Renderer(ctx, character, rig, maps, size=size, curve=curve, mode=mode) as r,
    ):
        for note in dict.fromkeys(r.notes):
            print(f"wrinkles view: warning: {note}", file=sys.stderr)
        names = list(poses.expressions)
        rest = character.skeleton.rest_pose()
        exprs = [poses.expression(n).resolve(character, n) for n in names]
        views = [View("shaded"), View("normals"), View("influence")]
        views += [View("coefficients", pose=k) for k in range(r.n_poses)]
        state = ViewerState(len(exprs), len(views))

        def on_key(window, key, scancode, action, mods):
            if action in (glfw.PRESS, glfw.REPEAT) and state.key(glfw, key):
                r.set_camera(state.yaw)
            if state.quit:
                glfw.set_window_should_close(window, True)

        glfw.set_key_callback(win, on_key)
        count, t0, shown = 0, time.perf_counter(), 0
        screen = ctx.detect_framebuffer()
        while not glfw.window_should_close(win):
            e = state.expression
            pose = rest if e < 0 else mix_poses(rest, exprs[e], state.strength)
            r.draw(pose, views[state.view], state.wrinkles, state.blend)
            ctx.copy_framebuffer(screen, r.resolve)
            glfw.swap_buffers(win)
            glfw.poll_events()
            count += 1
            shown += 1
            now = time.perf_counter()
            if now - t0 > 0.5:
                label = "neutral" if e < 0 else f"{names[e]} {state.strength:.0%}"
                wr = "on" if state.wrinkles else "off"
                fps = shown / (now - t0)
                glfw.set_window_title(
                    win, f"wrinkles - {label} - {views[state.view].name} - wrinkles {wr} - {fps:.0f} fps"
                )
                t0, shown = now, 0
            if frames and count >= frames:
                break
