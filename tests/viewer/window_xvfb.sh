#!/bin/sh
# The viewer's window under Xvfb (run inside `xvfb-run -a`): it opens on a finished run, draws
# frames while replaying it, reacts to a real key press (xdotool through the X server), and closes
# cleanly on SIGTERM. Usage: window_xvfb.sh SUMA_VIEW RUN_DIR
set -u
view=$1
run=$2
log=$(mktemp)
"$view" show "$run" --replay --replay-hz 10 > "$log" 2>&1 &
pid=$!
i=0
wid=
while [ $i -lt 150 ] && [ -z "$wid" ]; do
  wid=$(xdotool search --name "^suma-view" 2> /dev/null | head -1)
  [ -n "$wid" ] || sleep 0.1
  i=$((i + 1))
done
[ -n "$wid" ] || { cat "$log"; echo "no suma-view window appeared"; kill -TERM $pid; exit 1; }
sleep 1.5
xdotool windowfocus --sync "$wid" 2> /dev/null
xdotool key --clearmodifiers c
i=0
while [ $i -lt 50 ] && ! grep -q "key c:" "$log"; do sleep 0.1; i=$((i + 1)); done
kill -TERM $pid
wait $pid
rc=$?
cat "$log"
rm -f "$log.keep"
frames=$(sed -n 's/^suma-view show: \([0-9]*\) frames drawn.*/\1/p' "$log")
fail() { echo "FAIL: $1"; rm -f "$log"; exit 1; }
[ $rc -eq 0 ] || fail "exit status $rc"
[ -n "$frames" ] && [ "$frames" -gt 5 ] || fail "frames drawn: '${frames}'"
grep -q "key c: colour normal" "$log" || fail "the key press did not reach the viewer"
grep -q "closed (signal)" "$log" || fail "not closed by the signal"
! grep -qi "exception\|error" "$log" || fail "errors in the output"
rm -f "$log"
echo window-ok
