#!/bin/bash
# Whether two shade binaries render the same pictures, byte for byte: every scene in scenes/ and
# scenes/gallery/ (and the peers' scenes where /tmp/shade-peers holds them, as
# ../shared/peers/side-by-side.sh writes them), rendered small by both and compared with cmp; a
# differing pair is reported with its PSNR (shade compare). A performance change that claims
# "pictures byte-identical" is checked with this (docs/performance.md).
#
#   scripts/same-pictures.sh OLD_BINARY NEW_BINARY [raster|trace|all]   (default: all)
#
# raster: per-pixel, Gouraud and flat; 1, 2, 3, 4 and 8 spp; exact math; two-sided; OpenGL
# lighting, at 320x180 (12 variants a scene), and per-pixel and Gouraud at 4 spp at 333x187 (tiles
# cut at the image's right and bottom edges); three textured models of ../shared/assets where
# present (alpha masks: the test TextureMapping.AlphaMaskCutsHolesInBothRenderers). trace: Whitted, Whitted with exact math, the path tracer at 4 spp.
set -u
[ $# -ge 2 ] || { echo "usage: $0 OLD_BINARY NEW_BINARY [raster|trace|all]" >&2; exit 2; }
OLD=$1 NEW=$2 WHICH=${3:-all}
for b in "$OLD" "$NEW"; do [ -x "$b" ] || { echo "$0: $b: not an executable" >&2; exit 2; }; done
ROOT=$(cd "$(dirname "$0")/.." && pwd)
D=$(mktemp -d)
trap 'rm -rf "$D"' EXIT
n=0 fail=0
compare() { # compare SCENE WIDTH HEIGHT FLAGS...  (a render that fails counts as a difference)
    local sc=$1 w=$2 h=$3 b
    shift 3
    n=$((n + 1))
    rm -f "$D/old.exr" "$D/new.exr"
    for b in old new; do
        local bin=$OLD
        [ "$b" = new ] && bin=$NEW
        if ! "$bin" render "$sc" --width "$w" --height "$h" "$@" -o "$D/$b.exr" --threads 2 >/dev/null 2>"$D/$b.err"; then
            echo "FAILED ($b binary) $sc $*: $(head -1 "$D/$b.err")"
            fail=$((fail + 1))
            return
        fi
    done
    if ! cmp -s "$D/old.exr" "$D/new.exr"; then
        echo "DIFF $sc $*: $("$NEW" compare "$D/old.exr" "$D/new.exr" 2>&1 | grep PSNR)"
        fail=$((fail + 1))
    fi
}
scenes=("$ROOT"/scenes/*.json "$ROOT"/scenes/gallery/*.json)
if [ "$WHICH" != trace ]; then
    raster=("${scenes[@]}")
    [ -f /tmp/shade-peers/raster-1m.json ] && raster+=(/tmp/shade-peers/raster-1m.json)
    for sc in "${raster[@]}"; do
        for flags in "" "--shading gouraud" "--shading flat" "--spp 4" "--math exact" "--two-sided on --cull none" \
            "--shading gouraud --cull none --two-sided on" "--shading flat --cull none" \
            "--shading gouraud --lighting opengl --cull none" "--spp 3" "--spp 2" "--spp 8"; do
            # shellcheck disable=SC2086 # (flags split into words on purpose)
            compare "$sc" 320 180 --renderer raster $flags
        done
        compare "$sc" 333 187 --renderer raster
        compare "$sc" 333 187 --renderer raster --shading gouraud --spp 4
    done
    for m in "$ROOT"/../shared/assets/gltf/BoxTextured-glTF/BoxTextured.gltf \
        "$ROOT"/../shared/assets/gltf/textureTransform/TextureTransformTest.gltf \
        "$ROOT"/../shared/assets/obj_mtl/spider/spider.obj; do
        [ -f "$m" ] || continue
        for flags in "" "--shading gouraud" "--shading flat --spp 4"; do
            # shellcheck disable=SC2086
            compare "$m" 333 187 --renderer raster $flags
        done
    done
fi
if [ "$WHICH" != raster ]; then
    traced=("${scenes[@]}")
    [ -f /tmp/shade-peers/trace-scene.json ] && traced+=(/tmp/shade-peers/trace-scene.json)
    for sc in "${traced[@]}"; do
        for flags in "--renderer trace" "--renderer trace --math exact" "--renderer path --spp 4"; do
            # shellcheck disable=SC2086
            compare "$sc" 160 90 $flags
        done
    done
fi
echo "$n compared, $fail differ"
[ "$fail" -eq 0 ]
