#!/bin/sh
# The one atomic writer (docs/cli.md#output-files), from outside: an output that is a FIFO or a
# folder is refused before rendering and left as it was; debug views are written all or nothing;
# SIGTERM at any moment of a render leaves no temporary file; a test image with NaN pixels never
# passes `shade compare --threshold`.
# Usage: outputs.sh SHADE WORKDIR SCENE
set -u
shade=$1 work=$2/outputs scene=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fail() { echo "FAILED: $*"; exit 1; }
leftovers() { ls -A | grep '\.tmp$'; }

# A FIFO as the output: refused (a writer opening it would block forever), still a FIFO.
mkfifo fifo.png || fail "mkfifo"
printf 'PF\n1 1\n-1.0\n\000\000\000\077\000\000\000\077\000\000\000\077' >ref.pfm
printf 'PF\n1 1\n-1.0\n\000\000\300\177\000\000\300\177\000\000\300\177' >nan.pfm
cp ref.pfm a.pfm && cp nan.pfm b.pfm
"$shade" render "$scene" -o fifo.png >log 2>&1; code=$?
[ $code -eq 1 ] && grep -q "fifo.png: cannot write: it is a device, FIFO or socket" log || fail "FIFO: exit $code: $(cat log)"
[ -p fifo.png ] || fail "the FIFO was replaced"

# A folder as the output, and a FIFO as compare's heat map: refused, untouched.
mkdir folder.png
"$shade" render "$scene" -o folder.png >log 2>&1; code=$?
[ $code -eq 1 ] && grep -q "folder.png: cannot write: it is a folder" log || fail "folder: exit $code: $(cat log)"
[ -d folder.png ] || fail "the folder was replaced"
"$shade" compare a.pfm b.pfm --diff fifo.png >log 2>&1; code=$?
[ $code -eq 1 ] && grep -q "fifo.png: cannot write: it is a device" log || fail "compare --diff FIFO: exit $code: $(cat log)"
[ -p fifo.png ] || fail "the FIFO was replaced by compare"

# Debug views all or nothing: the depth view's name is a folder, so no view may appear.
mkdir views.depth.png
"$shade" render "$scene" -o views.png --aov normal,depth >log 2>&1; code=$?
[ $code -eq 1 ] || fail "views: exit $code: $(cat log)"
[ -e views.normal.png ] && fail "views.normal.png written although views.depth.png could not be"
[ -n "$(leftovers)" ] && fail "temporary files left: $(leftovers)"

# SIGTERM at many moments of a render that ends in a large write: never a temporary file left,
# and the output either absent or complete (it compares equal to itself).
for delay in 0.05 0.1 0.2 0.3 0.4 0.6 0.8 1.0 1.3; do
    rm -f big.png
    "$shade" render "$scene" --width 1500 --height 1500 --threads 1 -o big.png -q >/dev/null 2>&1 &
    pid=$!
    sleep $delay
    kill -TERM $pid 2>/dev/null
    wait $pid
    [ -n "$(leftovers)" ] && fail "SIGTERM after $delay s left $(leftovers)"
    if [ -e big.png ]; then "$shade" compare big.png big.png >/dev/null 2>&1 || fail "big.png incomplete after SIGTERM"; fi
done

# A signal in the middle of writing the temporary file (deterministic: SIGXFSZ, from a file-size
# limit of 8 KiB, arrives inside write()): the temporary file is removed, the output never appears.
(ulimit -f 16 && exec "$shade" render "$scene" --width 200 --height 200 -o limited.png -q) >log 2>&1; code=$?
[ $code -ne 0 ] || fail "the render wrote past the file-size limit"
[ -n "$(leftovers)" ] && fail "a file-size limit left $(leftovers)"
[ -e limited.png ] && fail "limited.png appeared although its write failed"

# A test image with NaN pixels (PFM, little-endian: 0x7fc00000) never passes a threshold.
for metric in rmse psnr ssim max; do
    "$shade" compare ref.pfm nan.pfm --metric $metric --threshold 1e30 >log 2>&1; code=$?
    [ $code -eq 3 ] && grep -q FAILED log || fail "NaN image passed --metric $metric: exit $code: $(cat log)"
done
for metric in psnr ssim; do
    "$shade" compare ref.pfm nan.pfm --metric $metric --threshold -1e30 >log 2>&1; code=$?
    [ $code -eq 3 ] || fail "NaN image passed --metric $metric --threshold -1e30: exit $code"
done
"$shade" compare ref.pfm ref.pfm --threshold 0 >log 2>&1 || fail "identical images failed: $(cat log)"
echo "outputs: ok"
