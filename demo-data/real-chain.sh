#!/usr/bin/env bash
# The real chain with the CLI alone: FRL London 136's smile onto the Rocketbox Female_Adult_01 rig.
#   demo-data/real-chain.sh OUT_DIR [PYTHON]
# Writes OUT_DIR: uv.json (+ preview), the acquisition, smile.png (the map in UV space),
# viewer.html (the browser viewer), smile-pose.json and fit-pose.png (the fitted pose, before and after), poses.json, rb-smile.glb (everything in one glb), render-*.png (neutral, half and full smile with
# and without wrinkles, a close-up, the influence view) and figure.png.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$1"
py="${2:-python3}"
w() { "$py" -m wrinkles "$@"; }
rb="$here/rocketbox_face_rig/Female_Adult_01.glb"
frl="$here/frl_london_neutral_smiling"
mkdir -p "$out/acquisition"
w uv-landmarks "$rb" -o "$out/uv.json" --preview "$out/uv-landmarks.png" -q
w acquire "$frl/136_03.jpg" "$frl/136_08.jpg" -o "$out/acquisition/smile-photo.png" --intermediates "$out/acquisition" -q
w adapt "$out/acquisition/smile-photo.png" --landmarks "$out/acquisition/landmarks-neutral.json" \
    --uv-landmarks "$out/uv.json" --character "$rb" -o "$out/smile-uv-adapt.png" --preview "$out/adapt-preview.png" -q
w fit-pose "$rb" --uv-landmarks "$out/uv.json" --neutral "$out/acquisition/landmarks-neutral.json" \
    --expression "$out/acquisition/landmarks-expression.json" --neutral-photo "$frl/136_03.jpg" \
    --expression-photo "$frl/136_08.jpg" -o "$out/smile-pose.json" --preview "$out/fit-pose.png" -q
w poses "$rb" --uv-landmarks "$out/uv.json" --pair smile "$frl/136_03.jpg" "$frl/136_08.jpg" -o "$out/poses.json" -q
w export "$rb" --poses "$out/poses.json" -o "$out/rb-smile.glb" -q 2>/dev/null  # its placeholder warnings are known
w web "$out/rb-smile.glb" -o "$out/viewer.html" --title "Rocketbox Female_Adult_01 with FRL 136's smile" -q 2>/dev/null
r() { w render "$out/rb-smile.glb" --size 512 -q "$@" 2> >(grep -v "placeholder" >&2); }
echo '{"pose": {}}' > "$out/rest-pose.json"
r --pose "$out/rest-pose.json" -o "$out/render-neutral.png"
for e in smile_half smile; do
  r --expression "$e" -o "$out/render-$e.png"
  r --expression "$e" --no-wrinkles -o "$out/render-$e-no-wrinkles.png"
done
r --expression smile --frame face --zoom 1.6 -o "$out/render-smile-close.png"
r --expression smile --frame face --zoom 1.6 --no-wrinkles -o "$out/render-smile-close-no-wrinkles.png"
r --expression smile --view influence -o "$out/render-smile-influence.png"
"$py" - "$out" <<'PY'
import sys
from wrinkles.acquisition.preview import side_by_side
from wrinkles.io import read_image, write_png
out = sys.argv[1]
names = [("neutral", "neutral"), ("smile_half-no-wrinkles", "half smile"), ("smile_half", "half smile + wrinkles"),
         ("smile-no-wrinkles", "smile"), ("smile", "smile + wrinkles"), ("smile-close", "close up"),
         ("smile-influence", "influence")]
write_png(f"{out}/figure.png", side_by_side([(label, read_image(f"{out}/render-{n}.png")) for n, label in names], height=300))
PY
echo "real chain written to $out/ (open figure.png, rb-smile.glb)"
