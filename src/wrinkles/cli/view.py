"""``wrinkles view``: an interactive window (GLFW)."""

from __future__ import annotations

import os
import time

from ..errors import WrinklesError
from .render import add_pose_args, load_scene

HELP = "an interactive window: keys switch expression, view and wrinkles; fps in the title"
KEYS = """\
keys:
  0 neutral, 1-9 the expressions in the poses file's order
  V  next view (shaded, normals, influence, coefficients:1, coefficients:2, ...)
  W  wrinkles on/off      B  whiteout / RNM
  Up / Down  expression strength +/- 10 %      Left / Right  turn the head
  Esc or Q  quit
"""


def add_parser(sub) -> None:
    import argparse

    p = sub.add_parser(
        "view", help=HELP, description=HELP + ".", epilog=KEYS, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_pose_args(p)
    p.add_argument("--size", default="960x960", metavar="WxH", help="window size (default 960x960)")
    p.add_argument("--frames", type=int, default=0, help=argparse.SUPPRESS)  # tests: quit after N frames
    p.set_defaults(run=run)


def run(args) -> int:
    from ..render import Renderer, View
    from ..rig import mix_poses
    from .render import parse_size

    size = parse_size(args.size)
    character, poses, rig, maps, curve = load_scene(args)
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
        win = glfw.create_window(size[0], size[1], "wrinkles", None, None)
        if not win:
            raise WrinklesError("could not open an OpenGL 3.3 window")
        glfw.make_context_current(win)
        glfw.swap_interval(0)
        import moderngl

        ctx = moderngl.create_context()
        r = Renderer(ctx, character, rig, maps, size=size, curve=curve, mode=args.mode)
        names = list(poses.expressions)
        rest = character.skeleton.rest_pose()
        exprs = [poses.expression(n).resolve(character, n) for n in names]
        views = [View("shaded"), View("normals"), View("influence")] + [
            View("coefficients", pose=k) for k in range(r.n_poses)
        ]
        state = {"expr": -1, "strength": 1.0, "view": 0, "wrinkles": True, "blend": "whiteout", "yaw": 0.0}

        def on_key(window, key, scancode, action, mods):
            if action not in (glfw.PRESS, glfw.REPEAT):
                return
            if key in (glfw.KEY_ESCAPE, glfw.KEY_Q):
                glfw.set_window_should_close(window, True)
            elif glfw.KEY_0 <= key <= glfw.KEY_9:
                k = key - glfw.KEY_0 - 1
                state["expr"] = k if k < len(exprs) else state["expr"]
            elif key == glfw.KEY_V:
                state["view"] = (state["view"] + 1) % len(views)
            elif key == glfw.KEY_W:
                state["wrinkles"] = not state["wrinkles"]
            elif key == glfw.KEY_B:
                state["blend"] = "rnm" if state["blend"] == "whiteout" else "whiteout"
            elif key == glfw.KEY_UP:
                state["strength"] = min(1.0, state["strength"] + 0.1)
            elif key == glfw.KEY_DOWN:
                state["strength"] = max(0.0, state["strength"] - 0.1)
            elif key in (glfw.KEY_LEFT, glfw.KEY_RIGHT):
                state["yaw"] += -10.0 if key == glfw.KEY_LEFT else 10.0
                r.set_camera(state["yaw"])

        glfw.set_key_callback(win, on_key)
        frames, t0, shown = 0, time.perf_counter(), 0
        screen = ctx.detect_framebuffer()
        while not glfw.window_should_close(win):
            pose = rest if state["expr"] < 0 else mix_poses(rest, exprs[state["expr"]], state["strength"])
            r.draw(pose, views[state["view"]], state["wrinkles"], state["blend"])
            ctx.copy_framebuffer(screen, r.resolve)
            glfw.swap_buffers(win)
            glfw.poll_events()
            frames += 1
            shown += 1
            now = time.perf_counter()
            if now - t0 > 0.5:
                label = "neutral" if state["expr"] < 0 else f"{names[state['expr']]} {state['strength']:.0%}"
                glfw.set_window_title(
                    win,
                    f"wrinkles - {label} - {views[state['view']].name} - "
                    f"wrinkles {'on' if state['wrinkles'] else 'off'} - {shown / (now - t0):.0f} fps",
                )
                t0, shown = now, 0
            if args.frames and frames >= args.frames:
                break
    finally:
        glfw.terminate()
    return 0
