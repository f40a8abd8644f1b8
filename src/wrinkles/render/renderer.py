"""The real-time renderer: skinned face, Eq. 5 per vertex, Eq. 7-8 per fragment, in one pass.

The CPU does forward kinematics and Eq. 4 (``WrinkleRig.alpha``) and uploads, once a frame, each
joint's matrix and each joint's alpha for up to four reference poses; the vertex shader skins and
computes the coefficients from the vertex's joints and weights; the fragment shader blends the
wrinkle maps over the neutral normal map. No mask texture, no hand-keyed coefficient.

Convention: images come back top row first (OpenGL reads bottom-up; the flip happens once, in
:meth:`Renderer.read`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import choices
from ..animate import theta
from ..animate.curves import bake_rows
from ..errors import WrinklesError
from ..limits import MAX_TEXTURE_SIZE
from . import shaders
from .camera import Camera, frame_points
from .morphs import MORPH_ATTRIBUTES, MORPH_WIDTH, MorphDeltas, morph_attributes
from .scene import (
    ATTRIBUTES,
    BLENDS,
    FLAT_RGB,
    MAX_JOINTS,
    MAX_POSES,
    SHADER,
    VIEWS,
    WHITE_RGB,
    View,
    focus_points,
    material_params,
    pack_wrinkle_maps,
    parse_view,
    primitive_arrays,
    rgba8,
    texture_image,
)
from .shaders import BLOCKS, Program

GL_SRGB8_ALPHA8 = 0x8C43
GL_FRAMEBUFFER_SRGB = 0x8DB9

# Every uniform the renderer sets, and which sampler unit each texture is bound to. A program
# variant whose active uniforms are not all here, or a name here that face.glsl does not declare,
# is refused when the program is built (ShaderError): a misspelt name cannot render silently wrong.
UNITS = {
    "u_curve": 2,
    "u_base_color": 3,
    "u_normal_map": 4,
    "u_wrinkles": 5,
    "u_morph_deltas": 6,
    "u_morph_coef": 7,
    "u_morph_list": 8,
}
FRAME_UNIFORMS = (
    "u_view_proj", "u_mode", "u_point_grid", "u_viewport", "u_view_pose", "u_beta_override", "u_eye",
    "u_key_dir", "u_fill_dir", "u_key_color", "u_fill_color", "u_ambient", "u_specular",
)  # fmt: skip
DRAW_UNIFORMS = (
    "u_weight_joint", "u_base_factor", "u_normal_scale", "u_morph_count", "u_coef_count", "u_morph_stride",
    "u_morph_vertices",
)  # fmt: skip
UNIFORMS = frozenset(FRAME_UNIFORMS + DRAW_UNIFORMS + tuple(UNITS))


@dataclass
class DrawItem:
    """One primitive on the GPU: its vertex buffers, index buffer, material textures and factors."""

    index: int  # in character.primitives
    prim: Any  # SkinnedPrimitive
    buffers: list[tuple[Any, str, str]]  # (buffer, format, attribute name)
    ibo: Any
    base: Any  # base-colour texture (sRGB)
    normal: Any  # neutral normal map
    factor: tuple[float, ...]
    normal_scale: float
    double_sided: bool
    vaos: dict[int, Any] = field(default_factory=dict)  # per program variant

    @property
    def count(self) -> int:
        """Number of vertices."""
        return len(self.prim.positions)

    def content(self, prog) -> list[tuple[Any, str, str]]:
        """The buffers of the attributes ``prog`` uses (the driver drops the others)."""
        return [(b, f, n) for b, f, n in self.buffers if prog.get(n, None) is not None]

    def vao(self, ctx, prog):
        """The indexed vertex array for ``prog`` (a moderngl program), made once per variant."""
        if id(prog) not in self.vaos:
            self.vaos[id(prog)] = ctx.vertex_array(
                prog, self.content(prog), index_buffer=self.ibo, index_element_size=4
            )
        return self.vaos[id(prog)]

    def release(self) -> None:
        """Free the buffers and vertex arrays (the textures are shared: the renderer frees them)."""
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()
        for b, _, _ in self.buffers:
            b.release()
        self.ibo.release()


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
    curve : the modulation curve (baked into a 256-entry table), or a
        :class:`~wrinkles.animate.curves.PoseCurves` (a table per reference pose)
    samples : multisampling (1 = off)
    anisotropy : anisotropic filtering of the textures; default 8, or 1 on a software rasterizer
        (llvmpipe), where it costs more than the rest of the frame
    trilinear : blend between mipmap levels; default on, off on a software rasterizer (the
        nearest level, bilinear within it: half the texel reads)
    plain_color : linear RGB that replaces every material's base colour (a textureless character
        shown to the face detector)

    The GL objects it makes are freed by :meth:`release`, or on leaving a ``with`` block.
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
        plain_color: tuple[float, float, float] | None = None,
    ):
        self.ctx, self.character, self.rig = ctx, character, rig
        self.plain_color = plain_color
        self.notes: list[str] = []  # what the caller should tell the user (placeholder textures)
        soft = software_rasterizer(ctx)
        self.anisotropy = float(anisotropy if anisotropy is not None else (1.0 if soft else 8.0))
        self.trilinear = not soft if trilinear is None else bool(trilinear)
        maps = list(wrinkle_maps or [])
        self.n_poses = self._check(character, rig, maps, mode)
        self.mode = mode
        self.defines = {
            "MAX_JOINTS": MAX_JOINTS, "MAX_POSES": MAX_POSES, "NUM_POSES": self.n_poses,
            "MORPHS": int(character.has_morphs), "MORPH_WIDTH": MORPH_WIDTH,
        }  # fmt: skip
        self._programs: dict[tuple[int, bool, int], Program] = {}
        self._textures: dict = {}
        self._targets: list = []
        self.size = (0, 0)
        self.samples = samples
        self.ubo_joints = ctx.buffer(reserve=MAX_JOINTS * 64)
        self.ubo_alpha = ctx.buffer(reserve=MAX_JOINTS * 16)
        self.curve_tex = self._curve_texture(curve)
        self.wrinkle_tex = self._wrinkle_texture(maps)
        self.prog = self.program(View("shaded"), True, "whiteout")
        self.morphs = MorphDeltas(ctx, int(ctx.info.get("GL_MAX_TEXTURE_SIZE", 4096) or 4096))
        self.draws = [self._primitive(i, p) for i, p in enumerate(character.primitives) if len(p.triangles)]
        if not self.draws:
            raise WrinklesError(f"{character.path.name} has no triangles to draw (only points or lines)")
        self.resize(size)
        self._frame_points = np.concatenate(character.skinned_positions(character.skeleton.rest_pose()))
        self.camera = frame_points(self._focus_points(), self.size[0] / self.size[1])

    # -- set-up -------------------------------------------------------------------------------
    @staticmethod
    def _check(character, rig, maps: list, mode: str) -> int:
        """What the shader can hold; returns the number of reference poses."""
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
        if len(maps) != n_poses:
            raise ValueError(f"{n_poses} reference poses but {len(maps)} wrinkle maps")
        if mode not in choices.COEFFICIENT_MODES:
            raise ValueError(f"unknown mode {mode!r} (use one of: {', '.join(choices.COEFFICIENT_MODES)})")
        return n_poses

    def _curve_texture(self, curve):
        import moderngl

        table = bake_rows(curve, MAX_POSES)  # row k: pose k's curve
        tex = self.ctx.texture((table.shape[1], MAX_POSES), 1, np.ascontiguousarray(table).tobytes(), dtype="f4")
        tex.repeat_x = tex.repeat_y = False
        tex.filter = (moderngl.LINEAR, moderngl.LINEAR)
        return tex

    def _wrinkle_texture(self, maps: list):
        if maps:
            gpu_max = int(self.ctx.info.get("GL_MAX_TEXTURE_SIZE", MAX_TEXTURE_SIZE) or MAX_TEXTURE_SIZE)
            layers = pack_wrinkle_maps(maps, min(MAX_TEXTURE_SIZE, gpu_max))
            size = (layers.shape[2], layers.shape[1], layers.shape[0])
            tex = self.ctx.texture_array(size, 4, layers.tobytes())
        else:
            tex = self.ctx.texture_array((1, 1, 1), 4, bytes([128, 128, 128, 128]))
        _filtering(tex, self.anisotropy, self.trilinear)
        return tex

    def program(self, view: View, wrinkles: bool, blend: str) -> Program:
        """The program variant for a view, wrinkles on or off, and a blend (compiled once)."""
        key = (VIEWS[view.name], bool(wrinkles and self.n_poses), BLENDS[blend])
        if key not in self._programs:
            defines = {**self.defines, "VIEW": key[0], "WRINKLES": int(key[1]), "BLEND": key[2]}
            prog = Program(shaders.program(self.ctx, SHADER, defines), UNIFORMS)
            prog.set(**UNITS)
            self._programs[key] = prog
        return self._programs[key]

    def _texture(self, index, srgb: bool, fallback: np.ndarray):
        key = (index, srgb)
        if key not in self._textures:
            img, note = texture_image(self.character, index, srgb, fallback)
            if note:
                self.notes.append(note)
            self._textures[key] = _texture_rgba(self.ctx, rgba8(img), srgb, self.anisotropy, self.trilinear)
        return self._textures[key]

    def _primitive(self, index: int, p) -> DrawItem:
        ctx = self.ctx
        a = primitive_arrays(self.character, p)
        bufs = [(ctx.buffer(a[name].tobytes()), fmt, name) for name, fmt in ATTRIBUTES.items()]
        if self.defines["MORPHS"]:
            self.morphs.add(index, p, self.rig)
            extra = morph_attributes(self.rig, index, len(p.positions))
            bufs += [(ctx.buffer(extra[n].tobytes()), f, n) for n, f in MORPH_ATTRIBUTES.items()]
        ibo = ctx.buffer(a["indices"].tobytes())
        m = material_params(self.character, p, self.plain_color)
        return DrawItem(
            index, p, bufs, ibo, self._texture(m.base, True, WHITE_RGB), self._texture(m.normal, False, FLAT_RGB),
            m.factor, m.normal_scale, m.double_sided,
        )  # fmt: skip

    def _focus_points(self) -> np.ndarray:
        """The head when there is one (vertices weighted mostly to it and the bones below it)."""
        return focus_points(self.character, self.rig, self._frame_points)

    def framing_points(self, frame: str = "head") -> np.ndarray:
        """The rest-pose points a camera fits: ``full`` all, ``head`` the head's (the default),
        ``face`` the front half of the head's."""
        if frame not in choices.FRAMES:
            raise ValueError(f"unknown frame {frame!r} (use one of: {', '.join(choices.FRAMES)})")
        if frame == "full":
            return self._frame_points
        pts = self._focus_points()
        if frame == "face":
            z = pts[:, 2]
            front = pts[z >= (z.min() + z.max()) / 2]
            pts = front if len(front) > 10 else pts
        return pts

    def _release_targets(self) -> None:
        for obj in self._targets:
            obj.release()
        self._targets = []
        # GL unbinds a deleted framebuffer, but moderngl still holds it as bound and would bind its
        # freed id again when the next framebuffer is created: hold what GL has bound now instead
        self.ctx.detect_framebuffer().use()

    def resize(self, size) -> None:
        """Make the framebuffers ``size`` = (W, H), freeing the ones they replace."""
        w, h = int(size[0]), int(size[1])
        if (w, h) == self.size:
            return
        old, self._targets = self._targets, []
        ctx = self.ctx
        self.size = (w, h)
        samples = self.samples if self.samples > 1 else 0
        # sRGB colour targets: the shader writes linear light, the blend stage encodes it
        self.color_tex = ctx.texture((w, h), 4, samples=samples, internal_format=GL_SRGB8_ALPHA8)
        self.depth_rb = ctx.depth_renderbuffer((w, h), samples=samples)
        self.fbo = ctx.framebuffer([self.color_tex], self.depth_rb)
        self._targets = [self.fbo, self.color_tex, self.depth_rb]
        if samples:
            resolved = ctx.texture((w, h), 4, internal_format=GL_SRGB8_ALPHA8)
            self.resolve = ctx.framebuffer([resolved])
            self._targets += [self.resolve, resolved]
        else:
            self.resolve = self.fbo
        # free the replaced targets once none of them is bound (see _release_targets)
        self.fbo.use()
        for obj in old:
            obj.release()

    def release(self) -> None:
        """Free every GL object the renderer made (programs, buffers, textures, framebuffers)."""
        self._release_targets()
        for d in self.draws:
            d.release()
        self.draws = []
        for prog in self._programs.values():
            prog.release()
        self._programs.clear()
        for tex in self._textures.values():
            tex.release()
        self._textures.clear()
        for obj in (self.ubo_joints, self.ubo_alpha, self.curve_tex, self.wrinkle_tex, self.morphs):
            obj.release()
        self.size = (0, 0)

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    def set_camera(
        self,
        yaw_deg: float = 0.0,
        camera: Camera | None = None,
        points: np.ndarray | None = None,
        margin: float = 1.15,
    ) -> None:
        """Frame the head (or ``points``) from the front, turned by ``yaw_deg``; or use ``camera``."""
        pts = self._focus_points() if points is None else points
        self.camera = camera or frame_points(pts, self.size[0] / self.size[1], yaw_deg, margin=margin)

    # -- per frame ---------------------------------------------------------------------------
    def alpha(self, pose) -> np.ndarray | None:
        """Eq. 4 for ``pose`` (None without reference poses)."""
        return self.rig.alpha(pose) if self.rig is not None and self.n_poses else None

    def upload(self, world: np.ndarray, alpha: np.ndarray | None, skin: int) -> None:
        """One skin's joint matrices and alphas into the two uniform blocks."""
        s = self.character.skins[skin]
        mats = np.zeros((MAX_JOINTS, 4, 4), np.float32)
        mats[: len(s.joints)] = (world[s.joints] @ s.inverse_bind).transpose(0, 2, 1)  # column-major
        self.ubo_joints.write(mats.tobytes())
        al = np.zeros((MAX_JOINTS, 4), np.float32)
        if alpha is not None and len(alpha):
            al[: len(s.joints), : alpha.shape[0]] = alpha[:, s.joints].T
        self.ubo_alpha.write(al.tobytes())

    def bind_shared(self) -> None:
        """Bind the uniform blocks, the curve table and the wrinkle maps to their units."""
        self.ubo_joints.bind_to_uniform_block(BLOCKS["Joints"])
        self.ubo_alpha.bind_to_uniform_block(BLOCKS["Alphas"])
        self.curve_tex.use(UNITS["u_curve"])
        self.wrinkle_tex.use(UNITS["u_wrinkles"])

    def bind_morphs(self, d: DrawItem, pose, offsets=None) -> dict:
        """Bind a primitive's morph deltas and coefficients and the pose's non-zero weights (``offsets``:
        the rig's morph weights from the neutral's, computed once a frame); the uniforms to set."""
        if offsets is None and self.rig is not None and self.rig.morph is not None:
            offsets = self.rig.morph_offsets(pose)
        units = (UNITS["u_morph_deltas"], UNITS["u_morph_coef"], UNITS["u_morph_list"])
        return self.morphs.bind(d.index, d.prim, pose, offsets, units)

    def frame_uniforms(self, prog: Program, view: View, beta_override=None) -> None:
        """The camera, lights, mode and view uniforms of one frame."""
        cam = self.camera
        rot = cam.view[:3, :3].T  # camera-to-world rotation
        key = rot @ np.array([-0.45, 0.55, 0.7])
        fill = rot @ np.array([0.6, -0.1, 0.8])
        prog.set(
            u_view_proj=cam.view_proj.T.astype("f4").tobytes(),
            u_mode=choices.COEFFICIENT_MODES.index(self.mode),
            u_point_grid=0,
            u_viewport=self.size,
            u_view_pose=view.pose,
            u_beta_override=tuple(beta_override) if beta_override is not None else (-1.0, -1.0, -1.0, -1.0),
            u_eye=tuple(cam.eye),
            u_key_dir=tuple(key / np.linalg.norm(key)),
            u_fill_dir=tuple(fill / np.linalg.norm(fill)),
            u_key_color=(1.0, 0.96, 0.9),
            u_fill_color=(0.28, 0.32, 0.4),
            u_ambient=(0.08, 0.08, 0.09),
            u_specular=0.18,
        )

    def weight_joint(self, view: View, skin: int) -> int:
        """The skin-local joint index the ``weights:BONE`` view shows (-1: another view)."""
        if view.name != "weights":
            return -1
        idx = np.flatnonzero(self.character.skins[skin].joints == self.character.skeleton.index(view.bone))
        return int(idx[0]) if len(idx) else -1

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
        world, alpha = pose.world(), self.alpha(pose)
        prog = self.program(view, wrinkles, blend)
        self.frame_uniforms(prog, view, beta_override)
        ctx = self.ctx
        self.fbo.use()
        ctx.enable_direct(GL_FRAMEBUFFER_SRGB)
        ctx.viewport = (0, 0, *self.size)
        ctx.enable(moderngl.DEPTH_TEST)
        self.fbo.clear(*background, 1.0)
        self.bind_shared()
        offsets = self.rig.morph_offsets(pose) if self.rig is not None and self.rig.morph is not None else None
        for d in self.draws:
            self.upload(world, alpha, d.prim.skin)
            prog.set(
                u_weight_joint=self.weight_joint(view, d.prim.skin),
                u_base_factor=d.factor,
                u_normal_scale=d.normal_scale,
                **self.bind_morphs(d, pose, offsets),
            )
            d.base.use(UNITS["u_base_color"])
            d.normal.use(UNITS["u_normal_map"])
            if d.double_sided:
                ctx.disable(moderngl.CULL_FACE)
            else:
                ctx.enable(moderngl.CULL_FACE)
                ctx.front_face = "ccw"
            d.vao(ctx, prog.prog).render(moderngl.TRIANGLES)
        if self.resolve is not self.fbo:
            ctx.copy_framebuffer(self.resolve, self.fbo)
        ctx.disable_direct(GL_FRAMEBUFFER_SRGB)

    def read(self) -> np.ndarray:
        """The last frame, ``(H, W, 3)`` uint8 sRGB, top row first."""
        data = self.resolve.read(components=3, alignment=1)
        return np.frombuffer(data, np.uint8).reshape(self.size[1], self.size[0], 3)[::-1].copy()

    def render(self, pose, view="shaded", wrinkles=True, blend="whiteout", **kw) -> np.ndarray:
        """:meth:`draw` then :meth:`read`: the frame of ``pose`` as ``(H, W, 3)`` uint8 sRGB."""
        self.draw(pose, view, wrinkles, blend, **kw)
        return self.read()
