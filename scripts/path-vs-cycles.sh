#!/usr/bin/env bash
# The path tracer beside Blender Cycles (CPU, Debian's `blender` package) on the peer trace scene
# (../shared/peers/scenes.md), alternating, in one run: the cost of one sample per pixel at
# 1920x1080, max depth 4, 2 threads. Cycles' per-sample cost is the difference of a 10- and a
# 2-sample render over 8 samples (so its scene sync and BVH build do not count); shade's is a
# warm pass of bench/bench_path.cpp (its BVH build is not timed either).
# usage: scripts/path-vs-cycles.sh [RUNS]   (default 3; needs build/release/bench/shade_bench)
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-3}
WORK=${SHADE_PEERS:-/tmp/shade-peers}
mkdir -p "$WORK"
[ -f "$WORK/trace-torus.obj" ] || python3 ../shared/peers/gen_scenes.py "$WORK" >/dev/null
python3 ../shared/peers/make_shade_scenes.py "$WORK" >/dev/null
command -v blender >/dev/null || { echo "path-vs-cycles: needs blender (apt-get install blender)" >&2; exit 1; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
cycles() { blender -b --factory-startup -P tools/cycles_trace_scene.py -- "$WORK" "$1" "$T/c.png" 2>/dev/null |
  sed -n 's/^CYCLES_RENDER_SECONDS \([0-9.]*\).*/\1/p'; }
for i in $(seq "$RUNS"); do
  a=$(cycles 2); b=$(cycles 10)
  echo "($b - $a) / 8 / (1920 * 1080) * 1000000000" | bc -l >>"$T/cycles"
  SHADE_PEERS=$WORK build/release/bench/shade_bench --benchmark_filter='Peer.*/0/' --benchmark_format=csv 2>/dev/null |
    python3 -c "import sys,csv; r=[x for x in csv.reader(sys.stdin) if x and x[0].startswith('BM_')][0]; print(r[10])" >>"$T/shade"
done
med() { sort -g "$1" | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
printf "%-40s %12s\n" "ns per pixel-sample (median of $RUNS)" "value"
printf "%-40s %12.0f\n" "shade --renderer path" "$(med "$T/shade")"
printf "%-40s %12.0f\n" "Blender Cycles $(blender --version 2>/dev/null | head -1 | cut -d' ' -f2)" "$(med "$T/cycles")"
printf "%-40s %12.3f\n" "ratio shade / Cycles" "$(echo "$(med "$T/shade") / $(med "$T/cycles")" | bc -l)"
