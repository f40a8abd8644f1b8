"""The picture of a captured curve, as the paper's Fig. 4: the samples, every fit, Eq. 6 and the table."""

from __future__ import annotations

import io

import numpy as np

from .coefficients import theta


def plot_curve(doc: dict, size: tuple[float, float] = (6.4, 4.8)) -> bytes:
    """PNG bytes of a CURVE.json document (``wrinkles curve``'s).

    Parameters
    ----------
    doc : dict
        ``x``, ``y`` (the table), ``fits``, ``measured`` (``x``, ``y``).
    size : (float, float)
        Inches (at 100 dpi).

    Returns
    -------
    bytes
        A PNG.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .curve_fit import curve_of

    fig, ax = plt.subplots(figsize=size, dpi=100)
    s = doc["measured"]
    ax.scatter(s["x"], s["y"], s=14, color="0.35", label=f"frames ({len(s['x'])})", zorder=3)
    xs = np.linspace(0, 1, 201)
    for f in doc["fits"]:
        style = "-" if f is doc["fits"][0] or f == doc["fit"] else ":"
        ax.plot(xs, curve_of(f)(xs), style, lw=1.6 if style == "-" else 1.0,
                label=f"{f['name']} {_params(f)} (RMS {f['rms']:.3f})")  # fmt: skip
    ax.plot(xs, theta(xs), "--", color="k", lw=1.0, label="Eq. 6")
    ax.plot(doc["x"], doc["y"], "-", color="tab:red", lw=2.2, alpha=0.6, label="table (what --curve reads)")
    ax.set(xlim=(0, 1), ylim=(-0.02, 1.05), xlabel="progress toward the expression (Eq. 4 on the landmarks)",
           ylabel="wrinkle intensity")  # fmt: skip
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    return buf.getvalue()


def _params(f: dict) -> str:
    return ", ".join(f"{k} {v:.2f}" for k, v in f["params"].items())
