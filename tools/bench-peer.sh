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

mkdir -p "$out"
summary=()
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
  "$venv/bin/python" "$root/tools/bench_peer_kiss.py" "$drive" "$dir/kiss_icp_ms.txt" ${max_scans:+--max-scans "$max_scans"}
  t2=$(date +%s%N)
  line=$("$venv/bin/python" "$root/tools/bench_peer_kiss.py" --compare "$dir/suma/stats.csv" \
    "$dir/kiss_icp_ms.txt" "$((t1 - t0))" "$((t2 - t1))")
  summary+=("$name $line")
done

printf '%-28s %6s | %-23s | %-23s | %s\n' drive scans "suma median / p95 ms" "KISS-ICP median / p95" \
  "ratio (median, p95; process s)"
for row in "${summary[@]}"; do
  # shellcheck disable=SC2086
  set -- $row
  printf '%-28s %6s | %9s / %9s  | %9s / %9s  | %sx, %sx; suma %s s, KISS-ICP %s s\n' "$1" "$2" "$3" "$4" "$5" \
    "$6" "$7" "$8" "$9" "${10}"
done
