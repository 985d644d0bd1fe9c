#!/bin/sh
# Ctrl-C during a path-traced render (docs/cli.md#interrupting-a-path-traced-render): the first
# SIGINT stops the render after the passes done so far, the picture is written, the summary says
# "interrupted after N spp" and the exit code is 0.
# Usage: sigint.sh SHADE WORKDIR SCENE. Exit 77 (skipped) when the render ended before the signal.
set -u
shade=$1 work=$2 scene=$3
out=$work/sigint.png log=$work/sigint.log
rm -f "$out" "$log"
# --time is only a safety net: a lost signal ends the render there, and the test fails below.
"$shade" render "$scene" --renderer path --spp 1000000 --time 60 -o "$out" >"$log" 2>&1 &
pid=$!
# Wait until shade has installed its SIGINT handler (Linux: bit 2 of SigCgt), at most 30 s;
# without /proc, a second.
tries=0
while [ -r /proc/$pid/status ] && [ $tries -lt 300 ]; do
    caught=$(sed -n 's/^SigCgt:[[:space:]]*//p' /proc/$pid/status)
    [ -n "$caught" ] && [ $(( 0x$caught & 2 )) -ne 0 ] && break
    sleep 0.1
    tries=$((tries + 1))
done
[ -r /proc/$pid/status ] || sleep 1
sleep 0.5 # a few passes
kill -INT $pid 2>/dev/null
wait $pid
code=$?
cat "$log"
if ! grep -q "interrupted after" "$log" && grep -q " 1000000 spp" "$log"; then
    echo "skipped: the render finished before the signal"
    exit 77
fi
[ $code -eq 0 ] || { echo "FAIL: exit code $code, expected 0"; exit 1; }
[ -f "$out" ] || { echo "FAIL: $out was not written"; exit 1; }
grep -q "path tracer, depth [0-9]*, interrupted after [1-9][0-9]* spp" "$log" ||
    { echo "FAIL: the summary does not say 'interrupted after N spp'"; exit 1; }
echo "ok"
