#!/bin/sh
# The viewer under Xvfb (docs/viewer.md#tests): scripted sessions whose screenshots, read back
# from the window, are compared with `shade render` of the same scene and settings (PSNR >= 50 dB
# with `shade compare`), edits against `shade render --set`, saved scenes against their pictures,
# and the one-line errors. Usage: viewer.sh CASE SHADE WORKDIR SCENE MODEL
# Exit 77 (skipped) when shade-view was not built or, for the window cases, xvfb-run is missing.
set -u
case_=$1 shade=$2 work=$3/$1 scene=$4 model=$5
view=$(dirname "$shade")/shade-view
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1

fail() { echo "FAILED: $*"; exit 1; }
needs_viewer() { [ -x "$view" ] || { echo "skipped: shade-view is not built (libglfw3-dev, libimgui-dev)"; exit 77; }; }
needs_window() {
    needs_viewer
    command -v xvfb-run >/dev/null || { echo "skipped: xvfb-run is missing (xvfb, xauth)"; exit 77; }
}
# view ARGS...: the viewer in a virtual X screen with Mesa's software OpenGL.
view() { LIBGL_ALWAYS_SOFTWARE=1 timeout 120 xvfb-run -a -s "-screen 0 1280x1024x24" "$shade" view "$@"; }
render() { "$shade" render "$@" -q || fail "shade render $*"; }
# same A B: PSNR >= 50 dB; differs A B: PSNR < 50 dB (the check above can tell them apart).
same() { "$shade" compare "$1" "$2" --metric psnr --threshold 50 || fail "$1 and $2 differ (PSNR < 50 dB)"; }
differs() {
    "$shade" compare "$1" "$2" --metric psnr --threshold 50 >/dev/null
    [ $? -eq 3 ] || fail "$1 and $2 should differ"
}

case $case_ in
matches_render) # the window shows shade render's picture, for each renderer
    needs_window
    view "$scene" --screenshot raster.png --frames 2 || fail "shade view (raster)"
    render "$scene" -o raster_ref.png
    same raster_ref.png raster.png
    view "$scene" --renderer trace --spp 2 --screenshot trace.png || fail "shade view (trace)"
    render "$scene" --renderer trace --spp 2 -o trace_ref.png
    same trace_ref.png trace.png
    view "$scene" --renderer path --spp 8 --set render.max_depth=3 --screenshot path.png || fail "shade view (path)"
    render "$scene" --renderer path --spp 8 --max-depth 3 -o path_ref.png
    same path_ref.png path.png
    differs raster.png trace.png
    # the debug views, one click away, are shade render --aov's pictures
    printf 'view normal\nwait-converged\nscreenshot normal.png\nview ndotl 1\nwait-converged\nscreenshot ndotl1.png\n' >views.txt
    view "$scene" --script views.txt || fail "shade view (debug views)"
    render "$scene" --aov normal,ndotl -o aov.png
    same aov.normal.png normal.png
    same aov.ndotl.light1.png ndotl1.png
    differs normal.png ndotl1.png
    ;;
edits_match_set) # an edit changes the picture as shade render --set of that field does
    needs_window
    cat >edits.txt <<'SCRIPT'
wait-converged
screenshot original.png
set materials.red.shininess 6
wait-converged
screenshot shininess.png
set render.shading gouraud
wait-converged
screenshot gouraud.png
set lights.0.position [1, 6, 5]
set lights.0.cutoff 20
wait-converged
screenshot spot.png
# a value the scene reader rejects is taken back: the picture stays
set materials.red.shininess -5
wait-converged
screenshot rejected.png
term ambient off
wait-converged
screenshot no_ambient.png
SCRIPT
    view "$scene" --script edits.txt 2>edits.err || { cat edits.err; fail "shade view --script"; }
    cat edits.err
    grep -q "materials.red.shininess: -5 is out of range" edits.err || fail "no reader error for shininess -5"
    render "$scene" -o original_ref.png
    same original_ref.png original.png
    render "$scene" --set materials.red.shininess=6 -o shininess_ref.png
    same shininess_ref.png shininess.png
    differs original.png shininess.png
    render "$scene" --set materials.red.shininess=6 --shading gouraud -o gouraud_ref.png
    same gouraud_ref.png gouraud.png
    differs shininess.png gouraud.png
    render "$scene" --set materials.red.shininess=6 --shading gouraud --set "lights.0.position=[1,6,5]" \
        --set lights.0.cutoff=20 -o spot_ref.png
    same spot_ref.png spot.png
    same spot.png rejected.png
    # the ambient term off: no global ambient, no per-light ambient, no material ka
    render "$scene" --set materials.red.shininess=6 --shading gouraud --set "lights.0.position=[1,6,5]" \
        --set lights.0.cutoff=20 --set "ambient=[0,0,0]" -o no_ambient_ref.png
    same no_ambient_ref.png no_ambient.png
    differs spot.png no_ambient.png
    ;;
saved_scene) # a saved scene renders the picture the window showed; a model file too
    needs_window
    cat >save.txt <<'SCRIPT'
set materials.red.diffuse [0.2, 0.5, 0.8]
set render.exposure 0.5
orbit 30 10
zoom 1
drag-light 1 15 -10
wait-converged
screenshot edited.png
save-scene edited.json
save-image edited.exr
SCRIPT
    view "$scene" --script save.txt || fail "shade view --script"
    render edited.json -o from_saved.png
    same from_saved.png edited.png
    render "$scene" -o original.png
    differs original.png from_saved.png
    "$shade" compare edited.exr from_saved.png >/dev/null || fail "the saved EXR"
    # a model file given directly: its scene JSON, saved beside it, renders like the model
    cp "$model" quad.obj
    printf 'wait-converged\nscreenshot quad_view.png\nsave-scene quad.json\n' >model.txt
    view quad.obj --width 96 --height 72 --script model.txt || fail "shade view quad.obj"
    render quad.obj --width 96 --height 72 -o quad_ref.png
    same quad_ref.png quad_view.png
    render quad.json --width 96 --height 72 -o quad_saved.png
    same quad_ref.png quad_saved.png
    ;;
probe) # the pixel probe: the picture's radiance is the sum of the terms the probe shows
    needs_window
    printf 'probe 80 62\nprobe 40 100\n' >probe.txt
    view "$scene" --script probe.txt >probe.out || fail "shade view --script probe.txt"
    cat probe.out
    [ "$(grep -c '^pixel' probe.out)" -eq 2 ] || fail "expected two probe readouts"
    # each readout: radiance = emission + ambient + diffuse + specular per channel (the
    # rasterizer's picture against the debug views of the tracer's first hit: two code paths)
    awk '/^pixel/ { if (n) check(); n = 1; delete v }
         /^(radiance|emission|ambient|diffuse|specular) / { for (c = 0; c < 3; c++) v[$1, c] = $(NF - 2 + c) }
         function check(  c, sum, r) {
             for (c = 0; c < 3; c++) {
                 sum = v["emission", c] + v["ambient", c] + v["diffuse", c] + v["specular", c]; r = v["radiance", c]
                 if (r - sum > 0.01 + 0.02 * r || sum - r > 0.01 + 0.02 * r) { print "channel " c ": radiance " r ", terms " sum; bad = 1 }
                 if (!(r > 0)) { print "channel " c ": no radiance"; bad = 1 }
             }
         }
         END { check(); exit bad }' probe.out || fail "the terms do not add up to the radiance"
    ;;
reload) # the scene file changes on disk: the window shows the new one
    needs_window
    cp "$scene" live.json
    printf 'wait-converged\nscreenshot before.png\nwait-reload\nwait-converged\nscreenshot after.png\n' >reload.txt
    view live.json --script reload.txt >view.log 2>&1 &
    pid=$!
    tries=0
    while [ ! -s before.png ] && [ $tries -lt 600 ]; do sleep 0.1; tries=$((tries + 1)); done
    sleep 1.1 # a later modification time, whatever the file system's resolution
    sed 's/"shininess": 64/"shininess": 4/' "$scene" >live.tmp && mv live.tmp live.json
    wait $pid || { cat view.log; fail "shade view live.json"; }
    render "$scene" -o before_ref.png
    render live.json -o after_ref.png
    same before_ref.png before.png
    same after_ref.png after.png
    differs before.png after.png
    ;;
no_display) # without a display: one line, exit 1
    needs_viewer
    env -u DISPLAY -u WAYLAND_DISPLAY "$shade" view "$scene" >out.txt 2>err.txt
    code=$?
    cat err.txt
    [ $code -eq 1 ] || fail "exit code $code, expected 1"
    [ "$(wc -l <err.txt)" -eq 1 ] || fail "expected one line on stderr"
    grep -q "^shade: error: no display" err.txt || fail "unexpected message"
    # a bad script is reported (file:line:col) before any window is opened
    printf 'wait-converged\nfly-to 1 2\n' >bad.txt
    env -u DISPLAY "$shade" view "$scene" --script bad.txt 2>err2.txt
    code=$?
    cat err2.txt
    [ $code -eq 1 ] || fail "bad script: exit code $code, expected 1"
    grep -q "bad.txt:2:1: unknown action 'fly-to'" err2.txt || fail "bad script: unexpected message"
    ;;
not_built) # a shade without shade-view beside it says what to install
    mkdir alone && cp "$shade" alone/shade
    ./alone/shade view "$scene" 2>err.txt
    code=$?
    cat err.txt
    [ $code -eq 1 ] || fail "exit code $code, expected 1"
    grep -q "^shade: error: the viewer is not built: install libglfw3-dev and libimgui-dev" err.txt ||
        fail "unexpected message"
    ;;
*)
    fail "unknown case $case_"
    ;;
esac
echo "passed"
