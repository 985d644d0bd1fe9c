#!/bin/sh
# shade under MPI (docs/distributed.md), on one machine: the picture of 1, 2 and 3 ranks is
# byte-identical to a plain single-process render (path, trace, raster); a grid under 3 ranks is
# the single-process grid; a scene that fails to load makes the job exit 1 with one message from
# rank 0 and no output file; --time stops every rank after the same block.
# Usage: mpi.sh MPIEXEC SHADE WORKDIR SCENE BAD_SCENE
set -u
mpiexec=$1 shade=$2 work=$3/mpi scene=$4 bad=$5
mkdir -p "$work" && cd "$work" || exit 1
rm -f ./*.exr ./*.png ./*.log has/one.exr
# As root (containers, CI), Open MPI refuses to start without these.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fail() { echo "FAIL: $*"; exit 1; }
run() { timeout 300 "$mpiexec" --oversubscribe -np "$@"; }

for renderer in path trace raster; do
    case $renderer in
        path) flags="--renderer path --spp 40" ;; # 2.5 blocks of 16: a partial block too
        trace) flags="--renderer trace --spp 4 --max-depth 3 --width 200 --height 150" ;; # 13 x 10 tiles of 16
        raster) flags="--spp 4 --width 200 --height 150" ;; # 4 x 3 tiles of 64: parts on every rank
    esac
    "$shade" render "$scene" $flags --threads 2 -q -o "$renderer.exr" || fail "plain $renderer render"
    for n in 1 2 3; do
        run $n "$shade" render "$scene" $flags -o "$renderer.$n.exr" >"$renderer.$n.log" 2>&1 ||
            { cat "$renderer.$n.log"; fail "$renderer under $n ranks"; }
        cmp "$renderer.exr" "$renderer.$n.exr" || fail "$renderer under $n ranks differs from one process"
        # rank 0 alone prints the summary
        [ "$(grep -c ' -> ' "$renderer.$n.log")" -eq 1 ] || { cat "$renderer.$n.log"; fail "$renderer: not one summary"; }
    done
    echo "ok: $renderer, 1 2 3 ranks identical"
done

# 7 samples-per-pixel values, 3 ranks: cells 0 3 6 on rank 0, the others sent to it.
vary="--vary render.max_depth=1,2,3,4,5,6,7 --renderer path --spp 3"
"$shade" grid "$scene" $vary -q -o grid.png || fail "plain grid"
run 3 "$shade" grid "$scene" $vary -o grid.3.png >grid.3.log 2>&1 || { cat grid.3.log; fail "grid under 3 ranks"; }
cmp grid.png grid.3.png || fail "the grid under 3 ranks differs from one process"
echo "ok: grid under 3 ranks identical"

run 2 "$shade" render "$bad" --renderer path --spp 4 -o bad.exr >bad.log 2>&1
code=$?
cat bad.log
[ $code -eq 1 ] || fail "a bad scene under 2 ranks exited $code, expected 1"
[ -e bad.exr ] && fail "a failed job wrote bad.exr"
[ "$(grep -c 'shade: error:' bad.log)" -eq 1 ] || fail "not exactly one error message"
echo "ok: a bad scene under 2 ranks exits 1, one message, no file"

# A scene only rank 0 can read (rank 1 starts in a folder without it): rank 0 tells.
mkdir -p has none && cp "$scene" has/scene.json && rm -f has/one.exr
timeout 300 "$mpiexec" --oversubscribe -np 1 --wdir "$work/has" "$shade" render scene.json --renderer path --spp 4 -o one.exr : \
    -np 1 --wdir "$work/none" "$shade" render scene.json --renderer path --spp 4 -o one.exr >one.log 2>&1
code=$?
cat one.log
[ $code -eq 1 ] || fail "a scene missing on rank 1 exited $code, expected 1"
[ -e has/one.exr ] && fail "a failed job wrote one.exr"
grep -q "shade: error: rank 1 of 2: scene.json: cannot open file" one.log || fail "rank 0 does not name rank 1's error"
echo "ok: a rank that cannot read the scene stops the job"

run 2 "$shade" render "$scene" --renderer path --spp 1000000 --time 0.5 -o timed.exr >timed.log 2>&1 ||
    { cat timed.log; fail "--time under 2 ranks"; }
cat timed.log
grep -q "path tracer, depth 16, [1-9][0-9]* spp (time limit reached)" timed.log || fail "--time summary"
[ -f timed.exr ] || fail "--time wrote no picture"
echo "ok: --time under 2 ranks"
