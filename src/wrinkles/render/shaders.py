"""GLSL programs from ``.glsl`` files in package data, with ``#define``s filled in strictly.

Each file holds one program with ``#if defined VERTEX_SHADER`` / ``FRAGMENT_SHADER`` sections
(moderngl-window's layout). A missing define is a ``ValueError``; a compile error is a :class:`ShaderError` (a bug,
not bad input) naming the file and line.
"""

from __future__ import annotations

import re
from functools import cache
from importlib import resources
from typing import Any

from ..errors import ShaderError


@cache
def shader_source(name: str) -> str:
    """The text of ``render/shaders/NAME``."""
    return resources.files("wrinkles.render").joinpath("shaders", name).read_text(encoding="utf-8")


@cache
def declared_uniforms(name: str) -> frozenset[str]:
    """Every plain uniform the file declares, in any ``#if`` branch (uniform blocks left out)."""
    return frozenset(re.findall(r"^\s*uniform\s+\w+\s+(\w+)\s*;", shader_source(name), flags=re.M))


def assemble(name: str, stage: str, defines: dict) -> str:
    """One stage's source: ``#version``, the stage and ``defines`` as ``#define`` lines, then the file."""
    src = shader_source(name)
    required = set(re.findall(r"#ifndef (\w+)\s*\n#error", src))
    missing = required - set(defines)
    if missing:
        raise ValueError(f"{name}: define {sorted(missing)[0]} is required (see its #error line)")
    head = "#version 330 core\n" + f"#define {stage}\n" + "".join(f"#define {k} {v}\n" for k, v in defines.items())
    # keep the file's line numbers in the driver's messages: the header is line 0
    return head + "#line 1\n" + src


def program(ctx, name: str, defines: dict, varyings: tuple[str, ...] = (), fragment: bool = True):
    """Compile and link ``name`` (a file in render/shaders) for ``ctx``."""
    import moderngl

    try:
        return ctx.program(
            vertex_shader=assemble(name, "VERTEX_SHADER", defines),
            fragment_shader=assemble(name, "FRAGMENT_SHADER", defines) if fragment else None,
            varyings=varyings,
        )
    except moderngl.Error as e:
        text = str(e).strip()
        raise ShaderError(f"shader {name} does not compile: {text.splitlines()[-1] if text else e}") from None


BLOCKS = {"Joints": 0, "Alphas": 1}  # uniform blocks of face.glsl and their binding points


class Program:
    """A compiled program variant whose uniforms were checked once, when it was built.

    Every active uniform must be one the renderer sets (``settable``) and every settable name must
    be declared in the shader file; :meth:`set` then refuses any other name. A declared uniform
    the driver dropped from this variant (unused there) is skipped.
    """

    def __init__(self, prog, settable: frozenset[str], shader: str = "face.glsl"):
        import moderngl

        self.prog = prog
        self.active = frozenset(n for n in prog if isinstance(prog[n], moderngl.Uniform))
        unset = self.active - settable
        if unset:
            raise ShaderError(
                f"{shader}: uniform {sorted(unset)[0]} is declared and used but the renderer never sets it"
            )
        undeclared = settable - declared_uniforms(shader)
        if undeclared:
            raise ShaderError(f"{shader}: the renderer sets {sorted(undeclared)[0]}, which the shader does not declare")
        self.settable = settable
        for block, binding in BLOCKS.items():
            if prog.get(block, None) is not None:
                prog[block].binding = binding

    def set(self, **values: Any) -> None:
        """Set uniforms by name; bytes are written raw (matrices), anything else as a value."""
        for name, value in values.items():
            if name not in self.settable:
                raise ValueError(f"uniform {name!r} is not one the renderer sets")
            if name in self.active:
                member = self.prog[name]
                if isinstance(value, bytes):
                    member.write(value)
                else:
                    member.value = value

    def release(self) -> None:
        """Free the GL program."""
        self.prog.release()
