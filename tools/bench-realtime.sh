#!/usr/bin/env bash
# bench-realtime.sh [DRIVE...]: the real-time benchmark of issue 14 (docs/benchmarks.md). For each
# drive, `suma run` with the defaults (loop closure on) and its per-scan time (stats.csv's wall_ms):
# median, p95, max, the median of the first part and of the last part of the drive and their ratio
# (per-scan cost must not grow with the drive), surfels at the end, and any capacity warning.
#
# Drives (all by default, in this order):
#   0048 0052   the real KITTI raw drives (unpacked by the test fixture into BUILD/testdata, or
#               from ../shared/data), each also through tools/bench-peer.sh: KISS-ICP 1.3.0 on the
#               same scans, its median / p95 and the ratio
#   kitti00     the simulated KITTI 00 trajectory, all 4,541 scans (3.7 km): the growth check is
#               the median of the last 500 scans against scans 100-600 (at most 1.2x)
#   demo        the README's demo drive: 840 scans, 12 m/s around one block (3.5 laps)
#   vlp16 os1   simulated VLP-16 and OS1-64 drives (the eight route, 600 scans)
# Simulated drives are generated once into BENCH_RT_OUT (default BUILD/bench-realtime) and reused.
# Environment: SUMA_BUILD_DIR (default build), SUMA_DATA_DIR (default ../shared/data), BENCH_RT_OUT,
# BENCH_RT_ARGS (more `suma run` options for every drive, e.g. "--no-gnss-factors --config A.yaml"
# for an A/B of one setting on the same binary).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SUMA_BUILD_DIR:-$root/build}
data=${SUMA_DATA_DIR:-$root/../shared/data}
out=${BENCH_RT_OUT:-$build/bench-realtime}
suma=$build/bin/suma
[ -x "$suma" ] || { echo "bench-realtime: $suma not built (tools/suma setup)" >&2; exit 1; }
drives=("$@")
[ ${#drives[@]} -gt 0 ] || drives=(0048 0052 kitti00 demo vlp16 os1)
mkdir -p "$out"

raw_drive() {  # raw_drive 0048 -> the unpacked ..._sync folder (tools/unpack-data.sh, as the tests)
  local dir=$build/testdata/2011_09_26/2011_09_26_drive_$1_sync
  [ -d "$dir/velodyne_points/data" ] || bash "$root/tools/unpack-data.sh" "$data" "$build/testdata" >&2
  [ -d "$dir/velodyne_points/data" ] || { echo "bench-realtime: no $dir (data in $data?)" >&2; exit 1; }
  echo "$dir"
}

simulate() {  # simulate NAME ARGS...: a simulated drive, generated once
  local name=$1
  shift
  if [ ! -f "$out/$name/sim/sequences/00/times.txt" ]; then
    echo "bench-realtime: simulating $name ($*)" >&2
    rm -rf "$out/$name/sim"
    "$suma" sim --out "$out/$name/sim" "$@" > "$out/$name.sim.log" 2>&1 ||
      { cat "$out/$name.sim.log" >&2; exit 1; }
  fi
  echo "$out/$name/sim/sequences/00"
}

summary() {  # summary NAME RUN_DIR EARLY_FROM EARLY_TO LATE_SCANS
  python3 - "$@" <<'EOF'
import csv, json, sys


def quantile(values, q):  # the project's quantile (eval::quantile): numpy's linear interpolation
    v = sorted(values)
    x = q * (len(v) - 1)
    i = int(x)
    return v[i] if i + 1 >= len(v) else v[i] + (x - i) * (v[i + 1] - v[i])


name, run, a, b, late = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
rows = list(csv.DictReader(open(f"{run}/stats.csv")))
ms = [float(r["wall_ms"]) for r in rows]
early = ms[a:b] if len(ms) > a else ms
last = ms[-late:]
med = lambda v: quantile(v, 0.5)
report = json.load(open(f"{run}/report.json"))
warn = [w for w in report.get("warnings", []) if "capacity" in w or "evict" in w]
print(f"{name:10s} {len(ms):6d} | {med(ms):7.1f} {quantile(ms, 0.95):7.1f} {max(ms):7.1f} | "
      f"{med(early):7.1f} {med(last):7.1f} {med(last) / med(early):5.2f}x | "
      f"{report['map_surfels']:9d} | {'capacity warning' if warn else 'no capacity warning'}")
EOF
}

rows=()
peer=()
for d in "${drives[@]}"; do
  sensor=()
  case $d in
    0048 | 0052)
      input=$(raw_drive "$d")
      early=(0 40 20) ;;
    kitti00)
      if [ ! -f "$out/kitti00/poses/00.txt" ]; then
        mkdir -p "$out/kitti00/poses"
        tar -xJf "$data/kitti_odometry_poses_00-10.tar.xz" -C "$out/kitti00" --wildcards '*/00.txt'
        mv "$out/kitti00/kitti_odometry_poses/00.txt" "$out/kitti00/poses/00.txt"
      fi
      input=$(simulate kitti00 --route "$out/kitti00/poses/00.txt")
      early=(100 600 500) ;;
    demo)
      input=$(simulate demo --route block --scans 840 --speed 12)
      early=(100 300 240) ;;
    vlp16) input=$(simulate vlp16 --route eight --scans 600 --sensor vlp16); early=(100 300 200); sensor=(--sensor vlp16) ;;
    os1) input=$(simulate os1 --route eight --scans 600 --sensor os1_64); early=(100 300 200); sensor=(--sensor os1_64) ;;
    *) echo "bench-realtime: unknown drive '$d' (0048 0052 kitti00 demo vlp16 os1)" >&2; exit 2 ;;
  esac
  echo "bench-realtime: suma run $d" >&2
  rm -rf "$out/$d/run"
  # shellcheck disable=SC2086  # BENCH_RT_ARGS is split into options on purpose
  "$suma" run "$input" --out "$out/$d/run" ${sensor[@]+"${sensor[@]}"} ${BENCH_RT_ARGS:-} > "$out/$d.run.log" 2>&1 ||
    { cat "$out/$d.run.log" >&2; exit 1; }
  rows+=("$(summary "$d" "$out/$d/run" "${early[@]}")")
  if [ "$d" = 0048 ] || [ "$d" = 0052 ]; then
    peer+=("$input")
  fi
done

device=$(grep -m1 '"device"' "$out/${drives[0]}/run/report.json" | sed 's/.*: "\(.*\)",/\1/')
echo
echo "suma $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?') on $device, $(nproc) cores"
printf '%-10s %6s | %7s %7s %7s | %7s %7s %6s | %9s |\n' drive scans median p95 max early late growth surfels
for r in "${rows[@]}"; do echo "$r"; done
if [ ${#peer[@]} -gt 0 ]; then
  echo
  bash "$root/tools/bench-peer.sh" "${peer[@]}"
fi
