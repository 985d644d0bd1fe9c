#!/usr/bin/env bash
# Takes the viewer's screenshot for the README and docs/viewer.md (docs/images/viewer.png): the
# teapot in `shade view` under Xvfb with Mesa, after a scripted session turns a few knobs, the
# whole window read back from OpenGL (no person, no window manager).
# Usage: scripts/viewer-screenshot.sh [path/to/shade]   (make gallery runs it)
set -euo pipefail
cd "$(dirname "$0")/.."
shade=${1:-build/release/shade}
[ -x "$(dirname "$shade")/shade-view" ] || { echo "viewer-screenshot: shade-view is not built" >&2; exit 1; }
command -v xvfb-run >/dev/null || { echo "viewer-screenshot: xvfb-run is missing (scripts/install-deps.sh)" >&2; exit 1; }
script=$(mktemp)
trap 'rm -f "$script"' EXIT
cat >"$script" <<'SCRIPT'
set materials.porcelain.shininess 24
set lights.0.cutoff 24
orbit -20 0
wait-converged
probe 300 260
wait-frames 3
screenshot-window docs/images/viewer.png
SCRIPT
LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a -s "-screen 0 1600x1200x24" "$shade" view scenes/teapot.json \
  --width 640 --height 480 --script "$script"
