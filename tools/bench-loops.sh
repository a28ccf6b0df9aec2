#!/usr/bin/env bash
# bench-loops.sh [SEQ ...]: the loop-closure benchmark (issue 19; docs/benchmarks.md). For each KITTI
# odometry trajectory SEQ (default: 00 02 05, the ones with revisits in the same direction) from
# ../shared/data's kitti_odometry_poses_00-10.tar.xz (or SUMA_DATA_DIR), simulates the drive through
# the procedural city (`suma sim --route`), runs `suma run` on it with and without loop closure, one
# after the other, and prints per trajectory: the ATE of both and their ratio, t_err, the loops
# confirmed and how many of them are false against the ground truth (report.json
# loop_closure.against_ground_truth), lost scans, and the per-scan median / p95.
# Both runs take --no-gnss-factors: the figure is what loop closure does, not the simulated receiver.
# SUMA_BENCH_SCANS=N: the first N scans of each trajectory only. A 4,500-scan trajectory takes about
# 20 minutes on 2 cores; its scans (about 2 MB each) are deleted after its runs. Outputs in
# build/bench-loops/SEQ/{loops,no_loops}. Needs a build (tools/suma setup).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SUMA_BUILD_DIR:-$root/build}
data=${SUMA_DATA_DIR:-$root/../shared/data}
scans=${SUMA_BENCH_SCANS:-0}
out=$build/bench-loops
suma=$build/bin/suma
[ -x "$suma" ] || { echo "bench-loops: $suma not built (tools/suma setup)" >&2; exit 1; }
[ -f "$data/kitti_odometry_poses_00-10.tar.xz" ] ||
  { echo "bench-loops: $data/kitti_odometry_poses_00-10.tar.xz not found (set SUMA_DATA_DIR)" >&2; exit 1; }
[ $# -gt 0 ] || set -- 00 02 05
mkdir -p "$out"
[ -d "$out/kitti_odometry_poses" ] || tar -xJf "$data/kitti_odometry_poses_00-10.tar.xz" -C "$out"
for seq in "$@"; do
  route=$out/kitti_odometry_poses/$seq.txt
  [ -f "$route" ] || { echo "bench-loops: no trajectory $seq in the archive" >&2; exit 1; }
  dir=$out/$seq
  rm -rf "$dir" && mkdir -p "$dir"
  limit=()
  [ "$scans" -gt 0 ] && limit=(--scans "$scans")
  echo "bench-loops: $seq: simulating (${limit[*]:-all $(wc -l < "$route") poses})" >&2
  "$suma" sim --out "$dir/sim" --route "$route" "${limit[@]}" > "$dir/sim.log" 2>&1 ||
    { cat "$dir/sim.log" >&2; exit 1; }
  for v in loops no_loops; do
    echo "bench-loops: $seq: suma run, $v" >&2
    extra=()
    [ "$v" = no_loops ] && extra=(--no-loops)
    "$suma" run "$dir/sim/sequences/00" --out "$dir/$v" --no-gnss-factors "${extra[@]}" > "$dir/$v.log" 2>&1 ||
      { cat "$dir/$v.log" >&2; exit 1; }
    "$suma" eval "$dir/$v/poses_kitti.txt" "$dir/$v/ground_truth_kitti_poses.txt" --json "$dir/$v/eval.json" \
      > "$dir/$v/eval.txt"
  done
  rm -rf "$dir/sim/sequences"
done
python3 - "$out" "$@" <<'PY'
import json, sys
out, seqs = sys.argv[1], sys.argv[2:]
print(f"{'trajectory':10s} {'scans':>6s} | {'ATE no loops':>12s} {'with loops':>10s} {'ratio':>6s} | "
      f"{'t_err % no / with':>17s} | {'loops':>5s} {'false':>5s} {'worst m':>7s} | {'lost':>4s} | median / p95 ms (with loops)")
for s in seqs:
    r = {v: json.load(open(f"{out}/{s}/{v}/report.json")) for v in ("no_loops", "loops")}
    e = {v: json.load(open(f"{out}/{s}/{v}/eval.json")) for v in ("no_loops", "loops")}
    ate = {v: e[v]["ate"]["rmse_m"] for v in e}
    terr = {v: e[v]["kitti"]["t_err_percent"] for v in e}
    lc = r["loops"]["loop_closure"]
    truth = lc.get("against_ground_truth") or {}
    print(f"{s:10s} {r['loops']['frames']:6d} | {ate['no_loops']:10.3f} m {ate['loops']:8.3f} m "
          f"{ate['no_loops'] / max(ate['loops'], 1e-9):5.2f}x | {terr['no_loops']:7.3f} / {terr['loops']:7.3f} | "
          f"{lc['confirmed']:5d} {truth.get('off', '?'):>5} {truth.get('worst_m', float('nan')):7.3f} | "
          f"{r['loops']['lost_frames']:4d} | {r['loops']['median_scan_ms']:.1f} / {r['loops']['p95_scan_ms']:.1f}")
PY
