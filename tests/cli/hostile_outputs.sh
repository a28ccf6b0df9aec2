#!/usr/bin/env bash
# hostile_outputs.sh SUMA DRIVE OUT: `suma run` into places that fail (issue 18), each in a private
# mount namespace (unshare -m: the tmpfs mounts are seen by this script only): a read-only output
# directory, one a non-root user may not write, a full disk (2 MiB and 8 KiB tmpfs), a spill directory
# that is gone, one removed while its file is open, and a full spill disk. Each must give an error
# naming the path and exit 1, and leave no report.json, no NAME.tmp and no half-written NAME; a
# removed directory whose file is open is no error. Exit 77 (skip) where unshare is refused.
set -uo pipefail
suma=${1:?usage: hostile_outputs.sh SUMA DRIVE OUT}
drive=${2:?}
out=${3:?}
fail() { echo "FAIL: $*"; exit 1; }
if [ -z "${SUMA_IN_MOUNT_NS:-}" ]; then
  if ! unshare -m true 2> /dev/null; then
    [ "${CI:-}" = true ] && fail "unshare -m refused; CI=true, so this is a failure"
    echo "skip: unshare -m refused (not root?)"
    exit 77
  fi
  SUMA_IN_MOUNT_NS=1 exec unshare -m --propagation private bash "$0" "$@"
fi
rm -rf "$out" && mkdir -p "$out"
spill_config=$out/spill.yaml  # surfels leave the active area after 3 scans; 10 KiB of host memory
printf 'map:\n  active_window_scans: 3\n  active_area_radius_m: 2.0\n  offload_hysteresis_m: 0.5\n  offload_every_scans: 5\n  compact_every: 5\n  host_memory_mib: 0.01\n' > "$spill_config"

# expect_failure NAME PATTERN DIR -- ARGS...: exit 1, PATTERN in the output, nothing claimed in DIR.
expect_failure() {
  local name=$1 pattern=$2 dir=$3
  shift 4
  "$@" > "$out/$name.log" 2>&1
  local rc=$?
  [ $rc -eq 1 ] || fail "$name: exit status $rc, expected 1: $(tail -3 "$out/$name.log")"
  grep -q -- "$pattern" "$out/$name.log" || fail "$name: no '$pattern' in: $(tail -3 "$out/$name.log")"
  if [ -d "$dir" ]; then
    [ -e "$dir/report.json" ] && fail "$name: a report.json claims the run"
    ls "$dir" | grep -q '\.tmp$' && fail "$name: .tmp left in $dir: $(ls "$dir")"
  fi
  echo "$name: exit 1, $(grep -o 'error: .*' "$out/$name.log" | head -1 | cut -c1-160)"
}

# 1. A read-only output directory (it exists) and one that cannot be created.
mkdir -p "$out/ro" && mount -t tmpfs -o size=1m tmpfs "$out/ro" && mkdir "$out/ro/run" && mount -o remount,ro "$out/ro"
expect_failure read_only "cannot write in the output directory '$out/ro/run' (Read-only file system)" "$out/ro/run" -- \
  "$suma" run "$drive" --out "$out/ro/run" --max-scans 2
expect_failure read_only_create "cannot create the output directory '$out/ro/new'.*Read-only file system" "$out/ro/new" -- \
  "$suma" run "$drive" --out "$out/ro/new" --max-scans 2

# 2. A directory a non-root user may not write (root bypasses permissions: the run is nobody's).
mkdir -p "$out/root_only" && chmod 0755 "$out/root_only"
if setpriv --reuid=nobody --regid=nogroup --clear-groups test -x "$suma" -a -r "$drive/velodyne_points/timestamps.txt" 2> /dev/null; then
  expect_failure not_writable "cannot write in the output directory '$out/root_only' (Permission denied)" "$out/root_only" -- \
    setpriv --reuid=nobody --regid=nogroup --clear-groups env HOME=/nonexistent "$suma" run "$drive" --out "$out/root_only" --max-scans 2
else
  echo "not_writable: skipped (user nobody cannot read $suma or the drive)"
fi

# 3. A full disk: 2 MiB take the poses and stats but not the map; 8 KiB not even the stats of the drive.
mkdir -p "$out/full" && mount -t tmpfs -o size=2m tmpfs "$out/full"
expect_failure full_disk_map "cannot write '$out/full/run/map.ply'" "$out/full/run" -- \
  "$suma" run "$drive" --out "$out/full/run" --no-loops
[ -e "$out/full/run/map.ply" ] && fail "full_disk_map: a map.ply claims to be complete"
[ "$(df --output=used -k "$out/full" | tail -1)" -lt 1024 ] || fail "full_disk_map: the failed map.ply.tmp still fills the disk"
mkdir -p "$out/tiny" && mount -t tmpfs -o size=8k tmpfs "$out/tiny"
expect_failure full_disk_stats "write error on '$out/tiny/run/stats.csv.tmp' (No space left on device)" "$out/tiny/run" -- \
  "$suma" run "$drive" --out "$out/tiny/run" --no-loops
[ -e "$out/tiny/run/stats.csv" ] && fail "full_disk_stats: a stats.csv claims to be complete"

# 4. The spill directory (TMPDIR) is gone before the host store spills: the run stops when it must spill.
expect_failure spill_dir_gone "cannot create the surfel map's spill file in '$out/gone'" "$out/spill_gone" -- \
  env TMPDIR="$out/gone" "$suma" run "$drive" --out "$out/spill_gone" --config "$spill_config" --no-loops

# 5. Removed while the spill file is open: the file (unlinked from the start) lives on; no error.
mkdir -p "$out/spill"
TMPDIR="$out/spill" "$suma" run "$drive" --out "$out/spill_removed" --config "$spill_config" --no-loops > "$out/spill_removed.log" 2>&1 &
pid=$!
t=0
until ls -l /proc/$pid/fd 2> /dev/null | grep -q "$out/spill/suma-spill"; do
  sleep 0.02
  t=$((t + 1))
  [ $t -lt 6000 ] || { kill -9 $pid; fail "spill_removed: no spill file after 120 s"; }
  kill -0 $pid 2> /dev/null || fail "spill_removed: ended before it spilled: $(tail -3 "$out/spill_removed.log")"
done
rm -rf "$out/spill"
wait $pid || fail "spill_removed: exit status $?: $(tail -3 "$out/spill_removed.log")"
grep -q '"status": "complete"' "$out/spill_removed/report.json" || fail "spill_removed: report not complete"
grep -q '"spill_file_mib": [1-9]' "$out/spill_removed/report.json" || fail "spill_removed: nothing was spilled"
echo "spill_removed: the spill directory removed during the run; run complete, $(grep -o '"spill_file_mib": [0-9.]*' "$out/spill_removed/report.json")"

# 6. A full spill disk (64 KiB of TMPDIR).
mkdir -p "$out/spill_full" && mount -t tmpfs -o size=64k tmpfs "$out/spill_full"
expect_failure spill_disk_full "surfel map's spill file in '$out/spill_full'" "$out/spill_full_run" -- \
  env TMPDIR="$out/spill_full" "$suma" run "$drive" --out "$out/spill_full_run" --config "$spill_config" --no-loops
echo "hostile-outputs-ok"
