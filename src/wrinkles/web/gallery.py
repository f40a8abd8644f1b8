"""``index.html`` of the demo folder: the viewers of the demo face and the real character side by side,
then a gallery of the demo's pictures, each with its caption; everything linked relatively, so the
folder opens from disk."""

from __future__ import annotations

import html
from pathlib import Path

VIEWERS = (
    ("face.html", "The demo face: a procedural head of our own, its wrinkle maps acquired from its own photos"),
    ("face-arkit.html", "The same face driven by 16 ARKit-named morph targets (no bone moves): Eq. 4 per vertex"),
    ("real/viewer.html", "Rocketbox Female_Adult_01 with FRL London 136's smile (the real chain, CLI only)"),
)
PICTURES = (
    ("preview.png", "The acquisition demo: neutral and expression photos, the registered expression, the ratio image, the wrinkle normal map"),
    ("figure3.png", "Paper figure 3: the acquisition steps on the demo pair"),
    ("figure6.png", "Paper figure 6: the demo face's expressions, without and with wrinkles"),
    ("figure7.png", "Paper figure 7: the influence of each reference pose (Eq. 5)"),
    ("figure-arkit.png", "The demo face driven by its ARKit morph targets: expressions without and with wrinkles, and their influence"),
    ("curve.png", "The curve captured back from sequence.mp4 (the demo face raising its brows, its creases following Eq. 6) by `wrinkles curve`, as the paper's Fig. 4"),
    ("wrinkles-brows_up.png", "The demo face's forehead wrinkle map, acquired from its photos"),
    ("wrinkles-frown.png", "The demo face's frown wrinkle map, acquired from its photos"),
    ("real/figure.png", "Rocketbox with FRL 136's smile: neutral, half and full smile, without and with wrinkles, close up, influence"),
    ("real/smile.png", "FRL 136's smile wrinkle map adapted into Rocketbox's UV space (section 3.2)"),
    ("real/uv-landmarks.png", "Rocketbox's landmarks found on its render and carried into its UV layout"),
    ("real/fit-pose.png", "The smile pose fitted from the photos' landmark motion (green) and what the bones do (red)"),
    ("real/acquisition/preview.png", "FRL 136's acquisition: neutral, smile, registered, ratio, normal map"),
)  # fmt: skip


def index_html(folder: Path) -> str:
    """The page for ``folder``: the viewers and pictures of :data:`VIEWERS` and :data:`PICTURES` that exist.

    Parameters
    ----------
    folder : Path
        The demo's output folder.

    Returns
    -------
    str
        The HTML page.
    """
    views = "".join(
        f'<figure class="viewer"><iframe src="{src}" title="{html.escape(cap)}"></iframe>'
        f'<figcaption>{html.escape(cap)} (<a href="{src}">open alone</a>)</figcaption></figure>'
        for src, cap in VIEWERS
        if (folder / src).is_file()
    )
    pictures = "".join(
        f'<figure><a href="{src}"><img src="{src}" alt="{html.escape(cap)}" loading="lazy"></a>'
        f"<figcaption>{html.escape(cap)}</figcaption></figure>"
        for src, cap in PICTURES
        if (folder / src).is_file()
    )
    missing = "" if (folder / "real" / "viewer.html").is_file() else "<p>(`make demo` adds the real character.)</p>"
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>wrinkles demo</title>
<style>
 body {{ background: #15171b; color: #dde; font: 14px system-ui, sans-serif; margin: 24px; }}
 a {{ color: #8af; }} h1, h2 {{ font-weight: 600; }}
 .viewers {{ display: flex; flex-wrap: wrap; gap: 16px; }}
 .viewer iframe {{ width: 860px; height: 560px; border: 0; background: #000; }}
 .gallery {{ display: flex; flex-wrap: wrap; gap: 16px; }}
 .gallery img {{ max-width: 560px; max-height: 360px; display: block; }}
 figure {{ margin: 0; max-width: 860px; }} figcaption {{ margin-top: 6px; color: #aab; }}
</style></head><body>
<h1>wrinkles demo</h1>
<p>Drag the sliders: the wrinkle maps blend in as the bones move (Eq. 4 to 8, in the browser's WebGL2).</p>
<div class="viewers">{views}</div>{missing}
<h2>Pictures</h2>
<div class="gallery">{pictures}</div>
</body></html>
"""
