"""OpenGL contexts: created by the caller and passed in (never a process-wide global)."""

from __future__ import annotations

from ..errors import WrinklesError

GL_PACKAGES = "libegl1 libgl1 libgl1-mesa-dri libegl-mesa0 libgbm1"
REQUIRE = 330


def offscreen_context():
    """A headless OpenGL 3.3+ core context through EGL (Mesa's llvmpipe where there is no GPU).

    Returns
    -------
    moderngl.Context
        Standalone; the caller releases it.

    Raises
    ------
    WrinklesError
        No usable OpenGL, with the packages to install.
    """
    try:
        import moderngl
    except ImportError as e:
        raise WrinklesError(f"moderngl is not installed ({e}); run `make demo` or pip install moderngl") from None
    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", require=REQUIRE)  # type: ignore[arg-type]
    except Exception as e:  # moderngl / glcontext raise several kinds when no EGL or GL is usable
        raise WrinklesError(
            f"no usable OpenGL {REQUIRE // 100}.{REQUIRE % 100 // 10} through EGL ({str(e).strip()[:80]}); "
            f"install the system packages: apt-get install {GL_PACKAGES}"
        ) from None
    return ctx


def describe(ctx) -> str:
    """The context's renderer and OpenGL version, for messages and benchmarks."""
    info = ctx.info
    return f"{info.get('GL_RENDERER', '?')} ({info.get('GL_VERSION', '?')})"
