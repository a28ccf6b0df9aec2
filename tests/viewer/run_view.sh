#!/bin/sh
# suma run --view in a private network namespace (udpm on loopback, nothing leaves the machine) and
# under Xvfb: the viewer starts, receives poses and the map stream, closes on SIGTERM; the poses are
# byte-identical to a run without --view. Exit 77 (skipped) where unshare is refused.
# Usage: run_view.sh SUMA SEQUENCE_DIR OUT
set -u
if [ "${SUMA_IN_NETNS:-0}" != 1 ]; then
  SUMA_IN_NETNS=1 unshare -n sh "$0" "$@"
  rc=$?
  [ $rc -eq 0 ] || [ $rc -eq 1 ] || { echo "unshare -n refused: skipped"; exit 77; }
  exit $rc
fi
ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || exit 3
suma=$1 seq=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
fail() { echo "FAIL: $1"; exit 1; }
"$suma" run "$seq" --out "$out/plain" --sensor vlp16 --no-loops > /dev/null 2>&1 || fail "run without --view"
xvfb-run -a sh -c "
  '$suma' run '$seq' --out '$out/view' --sensor vlp16 --no-loops --view \
    --view-lcm 'udpm://239.255.76.67:7667?ttl=0' > '$out/run.log' 2>&1 || exit 1
  pid=\$(sed -n 's/.*viewer pid \([0-9]*\).*/\1/p' '$out/run.log')
  [ -n \"\$pid\" ] && kill -0 \"\$pid\" || exit 2
  sleep 1
  kill -TERM \"\$pid\"
  i=0; while kill -0 \"\$pid\" 2> /dev/null && [ \$i -lt 100 ]; do sleep 0.1; i=\$((i + 1)); done
  ! kill -0 \"\$pid\" 2> /dev/null"
rc=$?
cat "$out/run.log" | grep -v '^\[' | tail -3
cat "$out/view/view_live.log" 2> /dev/null | grep -v '^\[' | tail -3
[ $rc -eq 0 ] || fail "the --view run or its viewer (status $rc)"
cmp "$out/plain/poses_kitti.txt" "$out/view/poses_kitti.txt" || fail "the poses differ with --view"
grep -q "suma-view live: [1-9][0-9]* frames drawn, [1-9][0-9]* poses, .* map messages ([1-9][0-9]* points).*closed (signal)" \
  "$out/view/view_live.log" || fail "the viewer drew nothing it received"
echo run-view-ok
