#!/bin/bash
# The CLI's one cold frame against llvmpipe's warm frame (issue #9's cold row), in the same rounds:
# `shade render raster-1m.json --threads 2` (per-pixel and Gouraud; its `render` time) for each
# binary, each after SLEEP seconds of idle, alternating, then llvmpipe's warm GLSL and
# fixed-function frames as ../shared/peers/side-by-side.sh runs them. Medians, and the per-pixel
# cold frame over llvmpipe's GLSL frame. SLEEP matters on a VM that hands freed memory back to its
# host (docs/performance.md, "Fresh memory"): 3 is a user's first render, 0 a loop.
#
#   scripts/cold-frame.sh ROUNDS SLEEP SHADE_BINARY...
#
# Needs the peers' scenes and glbench in $WORK (default /tmp/shade-peers): run side-by-side.sh once.
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 ROUNDS SLEEP SHADE_BINARY..." >&2; exit 2; }
R=$1 S=$2
shift 2
W=${WORK:-${TMPDIR:-/tmp}/shade-peers}
[ -x "$W/glbench" ] && [ -f "$W/raster-1m.json" ] || { echo "$0: no $W/glbench or $W/raster-1m.json: run ../shared/peers/side-by-side.sh once" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export LIBGL_ALWAYS_SOFTWARE=1 GALLIUM_DRIVER=llvmpipe LP_NUM_THREADS=2
for i in $(seq "$R"); do
    for b in "$@"; do
        for sh in phong gouraud; do
            sleep "$S"
            t=$("$b" render "$W/raster-1m.json" -o "$T/x.png" --threads 2 --shading $sh | sed -n 's/.*render \([0-9.]*\) s.*/\1/p')
            echo "$b $sh $t"
        done
    done
    for m in glsl ff; do
        t=$("$W/glbench" "$W/raster-1m.obj" --modes $m --frames 10 --warmup 2 --out "$T" 2>/dev/null |
            sed -n 's/.*median_ms=\([0-9.]*\).*/\1/p' | awk '{print $1/1000}')
        echo "llvmpipe $m $t"
    done
done >"$T/times"
python3 - "$T/times" <<'PY'
import collections, statistics, sys
d = collections.defaultdict(list)
for line in open(sys.argv[1]):
    b, what, t = line.split()
    d[(b, what)].append(float(t))
glsl = statistics.median(d[("llvmpipe", "glsl")])
ff = statistics.median(d[("llvmpipe", "ff")])
show = lambda v: " ".join("%.4f" % x for x in v)
print("llvmpipe warm frame: GLSL %.4f s [%s], fixed function %.4f s [%s]" % (glsl, show(d[("llvmpipe", "glsl")]), ff, show(d[("llvmpipe", "ff")])))
for (b, what), v in sorted(d.items()):
    if b == "llvmpipe":
        continue
    m = statistics.median(v)
    print("%s %s: cold render %.4f s [%s], %.3f of llvmpipe's GLSL frame" % (b, what, m, show(v), m / glsl))
PY
