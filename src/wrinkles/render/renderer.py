"""The real-time renderer: skinned face, Eq. 5 per vertex, Eq. 7-8 per fragment, in one pass.

The CPU does forward kinematics and Eq. 4 (``WrinkleRig.alpha``) and uploads, once a frame, each
joint's matrix and each joint's alpha for up to four reference poses; the vertex shader skins and
computes the coefficients from the vertex's joints and weights; the fragment shader blends the
wrinkle maps over the neutral normal map. No mask texture, no hand-keyed coefficient.

Convention: images come back top row first (OpenGL reads bottom-up; the flip happens once, in
:meth:`Renderer.read`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..animate import bake, theta
from ..errors import WrinklesError
from . import shaders
from .camera import Camera, frame_points
from .geometry import tangents_from_uvs, vertex_normals

MAX_JOINTS = 128
MAX_POSES = 4
SHADER = "face.glsl"
VIEWS = {"shaded": 0, "normals": 1, "influence": 2, "weights": 3, "coefficients": 4, "photo": 5}
BLENDS = {"whiteout": 0, "rnm": 1}
GL_SRGB8_ALPHA8 = 0x8C43
GL_FRAMEBUFFER_SRGB = 0x8DB9
FLAT_RGB = np.array([[[128, 128, 255]]], np.uint8)


@dataclass
class View:
    name: str
    bone: str | None = None
    pose: int = 0  # coefficients:K, 0-based


def parse_view(text: str, bones: list[str] | None = None, n_poses: int = MAX_POSES) -> View:
    """``shaded | normals | influence | weights:BONE | coefficients:K`` (K from 1)."""
    name, _, arg = text.partition(":")
    if name not in VIEWS or name == "photo" and arg:
        raise WrinklesError(f"unknown view {text!r} (use shaded, normals, influence, weights:BONE or coefficients:K)")
    if name == "weights":
        if not arg:
            raise WrinklesError("the weights view needs a bone: weights:BONE")
        if bones is not None and arg not in bones:
            raise WrinklesError(f"unknown bone {arg!r} for the weights view")
        return View(name, bone=arg)
    if name == "coefficients":
        try:
            k = int(arg)
        except ValueError:
            raise WrinklesError(
                f"the coefficients view needs a reference pose number: coefficients:K, not {text!r}"
            ) from None
        if not 1 <= k <= max(n_poses, 1):
            raise WrinklesError(f"coefficients:{k}: there are {n_poses} reference poses")
        return View(name, pose=k - 1)
    if arg:
        raise WrinklesError(f"unknown view {text!r}")
    return View(name)


def _set(prog, name: str, value, raw: bool = False) -> None:
    """Set a uniform; the driver may have dropped one the program does not use."""
    member = prog.get(name, None)
    if member is None:
        return
    if raw:
        member.write(value)
    else:
        member.value = value


def software_rasterizer(ctx) -> bool:
    """Mesa's CPU rasterizers, where anisotropic filtering costs several times the whole shader."""
    name = str(ctx.info.get("GL_RENDERER", "")).lower()
    return any(k in name for k in ("llvmpipe", "softpipe", "swrast", "lavapipe"))


def _filtering(tex, anisotropy: float, trilinear: bool) -> None:
    import moderngl

    tex.build_mipmaps()
    tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR if trilinear else moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR)
    tex.anisotropy = anisotropy


def _texture_rgba(ctx, rgba: np.ndarray, srgb: bool, anisotropy: float, trilinear: bool):
    img = np.ascontiguousarray(rgba)
    tex = ctx.texture((img.shape[1], img.shape[0]), 4, img.tobytes(), internal_format=GL_SRGB8_ALPHA8 if srgb else None)
    _filtering(tex, anisotropy, trilinear)
    return tex


def _rgba(img: np.ndarray) -> np.ndarray:
    img = np.asarray(img)
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    if img.shape[2] == 3:
        img = np.concatenate([img, np.full(img.shape[:2] + (1,), 255, img.dtype)], axis=2)
    return img.astype(np.uint8)


def pack_wrinkle_maps(maps: list[np.ndarray]) -> np.ndarray:
    """Unit normal maps ``(H, W, 3)`` to texture-array layers ``(L, H, W, 4)`` uint8: two poses per
    layer, x and y of each (z is rebuilt from the unit length in the shader)."""
    h, w = maps[0].shape[:2]
    layers = np.full(((len(maps) + 1) // 2, h, w, 4), 128, np.uint8)
    for k, m in enumerate(maps):
        if m.shape[:2] != (h, w):
            m = cv2.resize(m.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA)
            m = m / np.maximum(np.linalg.norm(m, axis=2, keepdims=True), 1e-6)
        xy = np.clip((m[..., :2] + 1.0) * 127.5 + 0.5, 0, 255).astype(np.uint8)
        layers[k // 2, :, :, 2 * (k % 2) : 2 * (k % 2) + 2] = xy
    return layers


class Renderer:
    """Draws a :class:`~wrinkles.rig.Character` with its wrinkle rig into an offscreen framebuffer.

    Parameters
    ----------
    ctx : moderngl.Context
        Created by the caller (:func:`wrinkles.render.context.offscreen_context` or a window's).
    character : Character
    rig : WrinkleRig or None
        None renders without reference poses.
    wrinkle_maps : list of (H, W, 3) float unit normal maps, one per reference pose
    size : (W, H)
    mode : "paper" or "weighted" (Eq. 5)
    curve : the modulation curve (baked into a 256-entry table)
    samples : multisampling (1 = off)
    anisotropy : anisotropic filtering of the textures; default 8, or 1 on a software rasterizer
        (llvmpipe), where it costs more than the rest of the frame
    trilinear : blend between mipmap levels; default on, off on a software rasterizer (the
        nearest level, bilinear within it: half the texel reads)
    """

    def __init__(
        self,
        ctx,
        character,
        rig=None,
        wrinkle_maps=None,
        size=(512, 512),
        mode="paper",
        curve=theta,
        samples: int = 4,
        anisotropy: float | None = None,
        trilinear: bool | None = None,
    ):
        self.ctx, self.character, self.rig = ctx, character, rig
        soft = software_rasterizer(ctx)
        self.anisotropy = float(anisotropy if anisotropy is not None else (1.0 if soft else 8.0))
        self.trilinear = not soft if trilinear is None else bool(trilinear)
        if not character.primitives:
            raise WrinklesError(f"{character.path.name} has no skinned mesh to render")
        for s in character.skins:
            if len(s.joints) > MAX_JOINTS:
                raise WrinklesError(
                    f"a skin of {character.path.name} has {len(s.joints)} joints; the shader holds {MAX_JOINTS}"
                )
        n_poses = len(rig.reference_names) if rig is not None else 0
        if n_poses > MAX_POSES:
            raise WrinklesError(f"{n_poses} reference poses; the shader holds {MAX_POSES}")
        maps = list(wrinkle_maps or [])
        if len(maps) != n_poses:
            raise ValueError(f"{n_poses} reference poses but {len(maps)} wrinkle maps")
        if mode not in ("paper", "weighted"):
            raise WrinklesError(f"unknown mode {mode!r} (use paper or weighted)")
        self.n_poses, self.mode = n_poses, mode
        self._defines = {"MAX_JOINTS": MAX_JOINTS, "MAX_POSES": MAX_POSES, "NUM_POSES": n_poses}
        self._programs: dict = {}
        self.prog = self._program(View("shaded"), True, "whiteout")
        self.prog_tf = shaders.program(
            ctx,
            SHADER,
            {**self._defines, "VIEW": 0, "WRINKLES": 0, "BLEND": 0},
            varyings=("v_world", "v_beta"),
            fragment=False,
        )
        self.ubo_joints = ctx.buffer(reserve=MAX_JOINTS * 64)
        self.ubo_alpha = ctx.buffer(reserve=MAX_JOINTS * 16)
        self.prog_tf["Joints"].binding = 0
        self.prog_tf["Alphas"].binding = 1
        self._programs_vaos: dict = {}
        curve_table = bake(curve)
        self.curve_tex = ctx.texture((len(curve_table), 1), 1, curve_table.tobytes(), dtype="f4")
        self.curve_tex.repeat_x = self.curve_tex.repeat_y = False
        import moderngl

        self.curve_tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        if maps:
            layers = pack_wrinkle_maps(maps)
            self.wrinkle_tex = ctx.texture_array(
                (layers.shape[2], layers.shape[1], layers.shape[0]), 4, layers.tobytes()
            )
        else:
            self.wrinkle_tex = ctx.texture_array((1, 1, 1), 4, bytes([128, 128, 128, 128]))
        _filtering(self.wrinkle_tex, self.anisotropy, self.trilinear)
        self._textures: dict = {}
        self.draws = [self._primitive(p) for p in character.primitives]
        self.size = (0, 0)
        self.samples = samples
        self.resize(size)
        self._frame_points = np.concatenate(character.skinned_positions(character.skeleton.rest_pose()))
        self.camera = frame_points(self._focus_points(), self.size[0] / self.size[1])

    # -- set-up -------------------------------------------------------------------------------
    def _program(self, view: View, wrinkles: bool, blend: str):
        """The program variant for a view, wrinkles on or off, and a blend (compiled once)."""
        key = (VIEWS[view.name], bool(wrinkles and self.n_poses), BLENDS[blend])
        if key not in self._programs:
            prog = shaders.program(
                self.ctx, SHADER, {**self._defines, "VIEW": key[0], "WRINKLES": int(key[1]), "BLEND": key[2]}
            )
            prog["Joints"].binding = 0
            prog["Alphas"].binding = 1
            self._programs[key] = (prog, {})
        return self._programs[key][0]

    def _pts_vao(self, prog, d):
        content = [(b, f, n) for b, f, n in d["bufs"] if prog.get(n, None) is not None]
        return self.ctx.vertex_array(prog, content)

    def _vao(self, prog, d):
        """The primitive's vertex array for ``prog`` (one per program variant)."""
        cache = self._programs_vaos.setdefault(id(prog), {})
        if id(d["prim"]) not in cache:
            content = [(b, f, n) for b, f, n in d["bufs"] if prog.get(n, None) is not None]
            cache[id(d["prim"])] = self.ctx.vertex_array(prog, content, index_buffer=d["ibo"], index_element_size=4)
        return cache[id(d["prim"])]

    def _texture(self, index, srgb: bool, fallback: np.ndarray):
        key = (index, srgb)
        if key not in self._textures:
            if index is None:
                img = fallback
            else:
                img = self.character.textures[index].decode()
            self._textures[key] = _texture_rgba(self.ctx, _rgba(img), srgb, self.anisotropy, self.trilinear)
        return self._textures[key]

    def _primitive(self, p):
        ctx = self.ctx
        if p.uvs is None:
            raise WrinklesError(
                f"{self.character.path.name}: mesh {p.mesh!r} has no UVs (TEXCOORD_0); it cannot be normal-mapped"
            )
        normals = p.normals if p.normals is not None else vertex_normals(p.positions, p.triangles)
        tangents = p.tangents if p.tangents is not None else tangents_from_uvs(p.positions, normals, p.uvs, p.triangles)
        bufs = [
            (ctx.buffer(p.positions.astype("f4").tobytes()), "3f", "in_position"),
            (ctx.buffer(normals.astype("f4").tobytes()), "3f", "in_normal"),
            (ctx.buffer(tangents.astype("f4").tobytes()), "4f", "in_tangent"),
            (ctx.buffer(p.uvs.astype("f4").tobytes()), "2f", "in_uv"),
            (ctx.buffer(p.joints.astype("i4").tobytes()), "4i", "in_joints"),
            (ctx.buffer(p.weights.astype("f4").tobytes()), "4f", "in_weights"),
        ]
        ibo = ctx.buffer(p.triangles.astype("u4").tobytes())

        def content(prog):  # the driver drops attributes a program does not use
            return [(b, f, n) for b, f, n in bufs if prog.get(n, None) is not None]

        tf_vao = ctx.vertex_array(self.prog_tf, content(self.prog_tf))
        mat = (
            self.character.materials[p.material]
            if p.material is not None and p.material < len(self.character.materials)
            else None
        )
        base = self._texture(mat.base_color_texture if mat else None, True, np.full((1, 1, 3), 255, np.uint8))
        normal = self._texture(mat.normal_texture if mat else None, False, FLAT_RGB)
        factor = tuple(float(v) for v in (mat.base_color_factor if mat else (1, 1, 1, 1)))
        return {
            "prim": p,
            "tf_vao": tf_vao,
            "bufs": bufs,
            "ibo": ibo,
            "double_sided": bool(mat.double_sided) if mat else False,
            "base": base,
            "normal": normal,
            "factor": factor,
            "normal_scale": float(mat.normal_scale) if mat else 1.0,
            "count": len(p.positions),
        }

    def _focus_points(self) -> np.ndarray:
        """The head when there is one (vertices weighted mostly to it and the bones below it)."""
        ch = self.character
        try:
            head = self.rig.head if self.rig is not None else ch.find_head()
        except WrinklesError:
            return self._frame_points
        below = {head}
        changed = True
        while changed:
            n0 = len(below)
            below |= {i for i, p in enumerate(ch.skeleton.parents) if p in below}
            changed = len(below) != n0
        joints, weights = ch.all_joints_weights()
        mask = np.isin(joints, list(below))
        share = (weights * mask).sum(axis=1)
        pts = self._frame_points[share > 0.5]
        return pts if len(pts) > 10 else self._frame_points

    def resize(self, size) -> None:
        w, h = int(size[0]), int(size[1])
        if (w, h) == self.size:
            return
        ctx = self.ctx
        self.size = (w, h)
        samples = self.samples if self.samples > 1 else 0
        # sRGB colour targets: the shader writes linear light, the blend stage encodes it
        self.color_tex = ctx.texture((w, h), 4, samples=samples, internal_format=GL_SRGB8_ALPHA8)
        self.depth_rb = ctx.depth_renderbuffer((w, h), samples=samples)
        self.fbo = ctx.framebuffer([self.color_tex], self.depth_rb)
        if samples:
            self.resolve = ctx.framebuffer([ctx.texture((w, h), 4, internal_format=GL_SRGB8_ALPHA8)])
        else:
            self.resolve = self.fbo
        # a linear target for exact values (the coefficients view read back by the tests)
        self.linear_fbo = ctx.framebuffer([ctx.renderbuffer((w, h), 4)])

    def set_camera(
        self, yaw_deg: float = 0.0, camera: Camera | None = None, points: np.ndarray | None = None, margin: float = 1.15
    ) -> None:
        """Frame the head (or ``points``) from the front, turned by ``yaw_deg``; or use ``camera``."""
        pts = self._focus_points() if points is None else points
        self.camera = camera or frame_points(pts, self.size[0] / self.size[1], yaw_deg, margin=margin)

    # -- per frame ---------------------------------------------------------------------------
    def _upload(self, world: np.ndarray, alpha: np.ndarray | None, skin: int) -> None:
        s = self.character.skins[skin]
        mats = np.zeros((MAX_JOINTS, 4, 4), np.float32)
        mats[: len(s.joints)] = (world[s.joints] @ s.inverse_bind).transpose(0, 2, 1)  # column-major
        self.ubo_joints.write(mats.tobytes())
        al = np.zeros((MAX_JOINTS, 4), np.float32)
        if alpha is not None and len(alpha):
            al[: len(s.joints), : alpha.shape[0]] = alpha[:, s.joints].T
        self.ubo_alpha.write(al.tobytes())

    def _uniforms(self, p, view: View, wrinkles: bool, blend: str, beta_override=None) -> None:
        cam = self.camera
        _set(p, "u_view_proj", cam.view_proj.T.astype("f4").tobytes(), raw=True)
        _set(p, "u_mode", 0 if self.mode == "paper" else 1)
        _set(p, "u_point_grid", 0)
        _set(p, "u_viewport", self.size)
        _set(p, "u_view_pose", view.pose)
        _set(p, "u_beta_override", tuple(beta_override) if beta_override is not None else (-1.0, -1.0, -1.0, -1.0))
        rot = cam.view[:3, :3].T  # camera-to-world rotation
        key = rot @ np.array([-0.45, 0.55, 0.7])
        fill = rot @ np.array([0.6, -0.1, 0.8])
        _set(p, "u_eye", tuple(cam.eye))
        _set(p, "u_key_dir", tuple(key / np.linalg.norm(key)))
        _set(p, "u_fill_dir", tuple(fill / np.linalg.norm(fill)))
        _set(p, "u_key_color", (1.0, 0.96, 0.9))
        _set(p, "u_fill_color", (0.28, 0.32, 0.4))
        _set(p, "u_ambient", (0.08, 0.08, 0.09))
        _set(p, "u_specular", 0.18)
        _set(p, "u_curve", 2)
        _set(p, "u_base_color", 3)
        _set(p, "u_normal_map", 4)
        _set(p, "u_wrinkles", 5)

    def draw(
        self,
        pose,
        view: View | str = "shaded",
        wrinkles: bool = True,
        blend: str = "whiteout",
        beta_override=None,
        background=(0.02, 0.022, 0.027),
    ) -> None:
        """Render ``pose`` into the framebuffer (see :meth:`read`)."""
        import moderngl

        view = parse_view(view, self.character.skeleton.names, self.n_poses) if isinstance(view, str) else view
        world = pose.world()
        alpha = self.rig.alpha(pose) if self.rig is not None and self.n_poses else None
        prog = self._program(view, wrinkles, blend)
        self._uniforms(prog, view, wrinkles, blend, beta_override)
        ctx = self.ctx
        self.fbo.use()
        ctx.enable_direct(GL_FRAMEBUFFER_SRGB)
        ctx.viewport = (0, 0) + self.size
        ctx.enable(moderngl.DEPTH_TEST)
        self.fbo.clear(*background, 1.0)
        self.ubo_joints.bind_to_uniform_block(0)
        self.ubo_alpha.bind_to_uniform_block(1)
        self.curve_tex.use(2)
        self.wrinkle_tex.use(5)
        for d in self.draws:
            prim = d["prim"]
            self._upload(world, alpha, prim.skin)
            skin = self.character.skins[prim.skin]
            wj = -1
            if view.name == "weights":
                idx = np.flatnonzero(skin.joints == self.character.skeleton.index(view.bone))
                wj = int(idx[0]) if len(idx) else -1
            _set(prog, "u_weight_joint", wj)
            d["base"].use(3)
            d["normal"].use(4)
            if d["double_sided"]:
                ctx.disable(moderngl.CULL_FACE)
            else:
                ctx.enable(moderngl.CULL_FACE)
                ctx.front_face = "ccw"
            _set(prog, "u_base_factor", d["factor"])
            _set(prog, "u_normal_scale", d["normal_scale"])
            self._vao(prog, d).render(moderngl.TRIANGLES)
        if self.resolve is not self.fbo:
            ctx.copy_framebuffer(self.resolve, self.fbo)
        ctx.disable_direct(GL_FRAMEBUFFER_SRGB)

    def read(self) -> np.ndarray:
        """The last frame, ``(H, W, 3)`` uint8 sRGB, top row first."""
        data = self.resolve.read(components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(self.size[1], self.size[0], 3)[::-1].copy()

    def render(self, pose, view="shaded", wrinkles=True, blend="whiteout", **kw) -> np.ndarray:
        self.draw(pose, view, wrinkles, blend, **kw)
        return self.read()

    # -- for tests ---------------------------------------------------------------------------
    def transform_feedback(self, pose) -> list[tuple[np.ndarray, np.ndarray]]:
        """The vertex shader's skinned positions and coefficients, ``[(V, 3), (V, 4)]`` per primitive."""
        import moderngl

        world = pose.world()
        alpha = self.rig.alpha(pose) if self.rig is not None and self.n_poses else None
        _set(self.prog_tf, "u_mode", 0 if self.mode == "paper" else 1)
        _set(self.prog_tf, "u_view_proj", np.eye(4, dtype="f4").tobytes(), raw=True)
        _set(self.prog_tf, "u_curve", 2)
        _set(self.prog_tf, "u_weight_joint", -1)
        _set(self.prog_tf, "u_point_grid", 0)
        self.ubo_joints.bind_to_uniform_block(0)
        self.ubo_alpha.bind_to_uniform_block(1)
        self.curve_tex.use(2)
        self.fbo.use()  # a complete framebuffer must be bound, even with rasterization discarded
        out = []
        for d in self.draws:
            self._upload(world, alpha, d["prim"].skin)
            buf = self.ctx.buffer(reserve=d["count"] * 7 * 4)
            d["tf_vao"].transform(buf, moderngl.POINTS, vertices=d["count"])
            arr = np.frombuffer(buf.read(), np.float32).reshape(d["count"], 7)
            buf.release()
            out.append((arr[:, :3].copy(), arr[:, 3:].copy()))
        return out

    def coefficient_points(self, pose, k: int) -> list[np.ndarray]:
        """The ``coefficients:K`` view's value at every vertex, read back from the framebuffer (each
        vertex drawn as one point at pixel ``(i % W, i // W)``), uint8 ``(V,)`` per primitive."""
        import moderngl

        view = View("coefficients", pose=k)
        world = pose.world()
        alpha = self.rig.alpha(pose) if self.rig is not None and self.n_poses else None
        prog = self._program(view, True, "whiteout")
        self._uniforms(prog, view, True, "whiteout")
        _set(prog, "u_point_grid", 1)
        _set(prog, "u_weight_joint", -1)
        self.ubo_joints.bind_to_uniform_block(0)
        self.ubo_alpha.bind_to_uniform_block(1)
        self.curve_tex.use(2)
        w, h = self.size
        out = []
        for d in self.draws:
            n = d["count"]
            if n > w * h:
                raise ValueError("the framebuffer is too small for one pixel per vertex")
            self.linear_fbo.use()
            self.ctx.viewport = (0, 0, w, h)
            self.ctx.disable(moderngl.DEPTH_TEST)
            self.linear_fbo.clear(0, 0, 0, 1)
            self._upload(world, alpha, d["prim"].skin)
            vao = self._pts_vao(prog, d)
            vao.render(moderngl.POINTS, vertices=n)
            vao.release()
            img = np.frombuffer(self.linear_fbo.read(components=3, alignment=1), np.uint8).reshape(h, w, 3)
            out.append(img[..., 0].reshape(-1)[:n].copy())  # bottom-up rows: pixel i is vertex i
        _set(prog, "u_point_grid", 0)
        return out
