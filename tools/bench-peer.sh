#!/usr/bin/env bash
# bench-peer.sh DRIVE...: suma and the peer, KISS-ICP 1.3.0 (default configuration), on the same
# scans of each KITTI raw drive (a ..._sync folder with velodyne_points/data/*.bin), one after the
# other, and prints both per-scan medians and p95 and their ratio (peer / suma: > 1 means suma is
# faster).
#
# suma: `suma run DRIVE` (loop closure on, as a user runs it); its per-scan time is stats.csv's
# wall_ms (SumaPipeline::process, the reading excluded: it is prefetched). KISS-ICP: its Python
# API over the drive's .bin files (x, y, z as float64, no per-point times, as its own pipeline
# does for a folder of .bin files), timed around each KissICP.register_frame call, the reading
# excluded, as its own pipeline times it. The whole-process wall time of each is printed too.
#
# Accuracy, where the drive has OXTS ground truth (what `suma run` writes as ground_truth_oxts_gps.txt
# and ground_truth_oxts_ins.txt): both systems' poses against both references with `suma eval
# --short` (10-50 m segments starting at every scan, as the peer's figures in ../shared/data/README.md),
# t_err % and r_err deg/100 m, and the ratio suma / KISS-ICP (< 1: suma is more accurate); KISS-ICP
# both as timed (the .bin files as they are) and with its own KITTI vertical correction (what its
# kitti_raw dataloader does; suma's KITTI reader corrects by default, decision 116); suma as
# `suma run --no-gnss-factors` (the timed run fuses the drive's GNSS fixes by default, which would
# measure the references against themselves; loop closure stays on). The last line of each drive is
# the GPS reference against the INS one with the same metric: how far apart the references
# themselves are, below which no difference between the systems can be told.
#
# Installs kiss-icp==1.3.0 from PyPI into BUILD/venv-kiss-icp the first time (about a minute;
# a second when it is there). Environment: SUMA_BUILD_DIR (default build), PYTHON (default python3,
# needs its venv module), BENCH_PEER_OUT (default BUILD/bench-peer), BENCH_PEER_MAX_SCANS (all).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SUMA_BUILD_DIR:-$root/build}
python=${PYTHON:-python3}
out=${BENCH_PEER_OUT:-$build/bench-peer}
max_scans=${BENCH_PEER_MAX_SCANS:-}
version=1.3.0
venv=$build/venv-kiss-icp
suma=$build/bin/suma
[ $# -ge 1 ] || { echo "usage: bench-peer.sh DRIVE..." >&2; exit 2; }
[ -x "$suma" ] || { echo "bench-peer: $suma not built (tools/suma setup)" >&2; exit 1; }

installed() {
  [ "$("$venv/bin/python" -c 'import importlib.metadata as m; print(m.version("kiss-icp"))' 2>/dev/null)" = "$version" ]
}
if ! installed; then
  echo "bench-peer: installing kiss-icp $version from PyPI into $venv" >&2
  mkdir -p "$build"
  "$python" -m venv "$venv"
  "$venv/bin/python" -m pip install --disable-pip-version-check --quiet "kiss-icp==$version"
  installed || { echo "bench-peer: kiss-icp $version did not install into $venv" >&2; exit 1; }
fi

# segment_errors EST GT: "t_err r_err" of `suma eval --short` (all segments), or "n/a n/a".
segment_errors() {
  local row
  row=$("$suma" eval "$1" "$2" --short 2>/dev/null | awk '$1 == "all" { print $3, $4 }')
  echo "${row:-n/a n/a}"
}

ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a + 0 == a && b + 0 == b && b > 0) printf "%.2f", a / b; else printf "n/a" }'; }

mkdir -p "$out"
summary=()
accuracy=()
floors=()
for drive in "$@"; do
  drive=${drive%/}
  [ -d "$drive/velodyne_points/data" ] || { echo "bench-peer: $drive has no velodyne_points/data" >&2; exit 1; }
  name=$(basename "$drive")
  dir=$out/$name
  rm -rf "$dir/suma" && mkdir -p "$dir"
  limit=()
  [ -n "$max_scans" ] && limit=(--max-scans "$max_scans")
  t0=$(date +%s%N)
  "$suma" run "$drive" --out "$dir/suma" "${limit[@]}" > "$dir/suma.log" 2>&1 ||
    { cat "$dir/suma.log" >&2; exit 1; }
  t1=$(date +%s%N)
  "$venv/bin/python" "$root/tools/bench_peer_kiss.py" "$drive" "$dir/kiss_icp_ms.txt" \
    --poses "$dir/kiss_icp_poses_kitti.txt" ${max_scans:+--max-scans "$max_scans"}
  t2=$(date +%s%N)
  line=$("$venv/bin/python" "$root/tools/bench_peer_kiss.py" --compare "$dir/suma/stats.csv" \
    "$dir/kiss_icp_ms.txt" "$((t1 - t0))" "$((t2 - t1))")
  summary+=("$name $line")
  if [ -f "$dir/suma/ground_truth_oxts_ins.txt" ]; then
    rm -rf "$dir/suma-odometry"
    "$suma" run "$drive" --out "$dir/suma-odometry" --no-gnss-factors "${limit[@]}" > "$dir/suma-odometry.log" 2>&1 ||
      { cat "$dir/suma-odometry.log" >&2; exit 1; }
    "$venv/bin/python" "$root/tools/bench_peer_kiss.py" "$drive" "$dir/kiss_icp_corrected_ms.txt" \
      --poses "$dir/kiss_icp_corrected_poses_kitti.txt" --kitti-correction ${max_scans:+--max-scans "$max_scans"}
    for ref in gps ins; do
      gt=$dir/suma-odometry/ground_truth_oxts_$ref.txt
      s=$(segment_errors "$dir/suma-odometry/poses_kitti.txt" "$gt")
      k=$(segment_errors "$dir/kiss_icp_poses_kitti.txt" "$gt")
      c=$(segment_errors "$dir/kiss_icp_corrected_poses_kitti.txt" "$gt")
      accuracy+=("$name $ref $s $k $c")
    done
    floors+=("$name $(segment_errors "$dir/suma-odometry/ground_truth_oxts_gps.txt" "$dir/suma-odometry/ground_truth_oxts_ins.txt")")
  fi
done

printf '%-28s %6s | %-23s | %-23s | %s\n' drive scans "suma median / p95 ms" "KISS-ICP median / p95" \
  "ratio (median, p95; process s)"
for row in "${summary[@]}"; do
  # shellcheck disable=SC2086
  set -- $row
  printf '%-28s %6s | %9s / %9s  | %9s / %9s  | %sx, %sx; suma %s s, KISS-ICP %s s\n' "$1" "$2" "$3" "$4" "$5" \
    "$6" "$7" "$8" "$9" "${10}"
done
[ ${#accuracy[@]} -eq 0 ] && exit 0
printf '\naccuracy, 10-50 m segments (suma eval --short): t_err %%, r_err deg/100 m; KISS-ICP as timed / with its KITTI correction\n'
printf '%-28s %-9s | %-17s | %-17s | %-17s | %s\n' drive reference "suma t / r" "KISS-ICP t / r" "KISS-ICP corr. t / r" \
  "ratio suma / KISS-ICP (t, r; corr. t, r)"
for row in "${accuracy[@]}"; do
  # shellcheck disable=SC2086
  set -- $row
  printf '%-28s %-9s | %7s / %7s | %7s / %7s | %7s / %7s | %s, %s; %s, %s\n' "$1" "$2" "$3" "$4" "$5" "$6" "$7" "$8" \
    "$(ratio "$3" "$5")" "$(ratio "$4" "$6")" "$(ratio "$3" "$7")" "$(ratio "$4" "$8")"
done
for row in "${floors[@]}"; do
  # shellcheck disable=SC2086
  set -- $row
  printf '%-28s %-9s | %7s / %7s | (the references apart: the resolution of the figures above)\n' "$1" "gps v ins" "$2" "$3"
done
