#!/usr/bin/env bash
# bench-loops.sh [SCANS]: the loop-closure benchmark (docs/benchmarks.md). Simulates the real KITTI 00
# trajectory (from ../shared/data, or SUMA_DATA_DIR) through the procedural city, runs `suma run` with
# and without loop closure, and prints ATE, KITTI metric, loops and per-scan time of both.
# SCANS: how many scans of the 4,541 (default 1700: 1.2 km, the first revisit, ~35 min on 2
# cores; 0 for all 3.7 km: about 2 hours, the two runs in parallel). Outputs in build/bench-loops. Needs a build (tools/suma setup).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SUMA_BUILD_DIR:-$root/build}
data=${SUMA_DATA_DIR:-$root/../shared/data}
scans=${1:-1700}
out=$build/bench-loops
suma=$build/bin/suma
[ -x "$suma" ] || { echo "bench-loops: $suma not built (tools/suma setup)"; exit 1; }
mkdir -p "$out"
if [ ! -f "$out/poses/00.txt" ]; then
  tar -xJf "$data/kitti_odometry_poses_00-10.tar.xz" -C "$out" --wildcards '*/00.txt'
  mkdir -p "$out/poses" && mv "$out"/kitti_odometry_poses/00.txt "$out/poses/00.txt"
fi
if [ ! -f "$out/sim/.done-$scans" ]; then
  "$suma" sim --out "$out/sim" --route "$out/poses/00.txt" --scans "$scans"
  touch "$out/sim/.done-$scans"
fi
# The map of a 1-4 km drive outgrows the default capacity (2M); 2.75M is the most one lavapipe
# storage buffer holds (maxStorageBufferRange 128 MiB); the active-area offload keeps the rest in host
# memory (docs/benchmarks.md).
printf 'map:\n  capacity: 2750000\n' > "$out/capacity.yaml"
"$suma" run "$out/sim/sequences/00" --out "$out/loops" --config "$out/capacity.yaml" &
"$suma" run "$out/sim/sequences/00" --out "$out/no_loops" --config "$out/capacity.yaml" --no-loops &
wait
for v in loops no_loops; do
  "$suma" eval "$out/$v/poses_kitti.txt" "$out/$v/ground_truth_kitti_poses.txt" --json "$out/$v/eval.json" \
    > "$out/$v/eval.txt"
done
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
rows = {}
for v in ("no_loops", "loops"):
    r = json.load(open(f"{out}/{v}/report.json"))
    e = json.load(open(f"{out}/{v}/eval.json"))
    rows[v] = (r, e)
    lc = r["loop_closure"]
    print(f"{v:9s} frames {r['frames']}  median {r['median_scan_ms']:.0f} ms  p95 {r['p95_scan_ms']:.0f} ms  "
          f"peak RSS {r['peak_rss_mib']:.0f} MiB  loops confirmed {lc['confirmed']} rejected {lc['rejected']} "
          f"edges {lc['loop_edges']} optimisations {lc['optimisations']} ({lc['optimiser_ms']:.0f} ms)")
    print(f"          {json.dumps({k: e[k] for k in e if k in ('ate', 'kitti', 'drift')})[:400]}")
PY
