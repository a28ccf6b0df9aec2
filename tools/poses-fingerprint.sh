#!/usr/bin/env bash
# poses-fingerprint.sh [OUT]: runs `suma run` on the drives that a refactoring must leave unchanged
# and prints the SHA-256 of each poses_kitti.txt: the real KITTI raw drives 0048 and 0052 (loop
# closure on, as a user runs them) and a 600-scan simulated KITTI-00 drive (--no-loops). Two trees
# whose fingerprints agree give bit-identical poses. Every run has --no-gnss-factors: 0048's OXTS
# fixes and the simulator's gnss.csv would otherwise bend the poses by the online GNSS factors
# (decision 86); the fingerprints measure the SLAM without GNSS, as before them. Needs a build with the test data unpacked
# (tools/suma test, or ctest once). OUT defaults to build/fingerprint.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SUMA_BUILD_DIR:-$root/build}
data=${SUMA_DATA_DIR:-$root/../shared/data}
out=${1:-$build/fingerprint}
suma=$build/bin/suma
[ -x "$suma" ] || { echo "poses-fingerprint: $suma not built (tools/suma setup)" >&2; exit 1; }
raw=$build/testdata/2011_09_26
[ -d "$raw" ] || bash "$root/tools/unpack-data.sh" "$data" "$build/testdata" >&2
mkdir -p "$out"
if [ ! -f "$out/poses/00.txt" ]; then
  tar -xJf "$data/kitti_odometry_poses_00-10.tar.xz" -C "$out" --wildcards '*/00.txt'
  mkdir -p "$out/poses" && mv "$out"/kitti_odometry_poses/00.txt "$out/poses/00.txt"
fi
if [ ! -f "$out/sim/.done-600" ]; then
  "$suma" sim --out "$out/sim" --route "$out/poses/00.txt" --scans 600 >&2
  touch "$out/sim/.done-600"
fi
for d in 0048 0052; do
  "$suma" run "$raw/2011_09_26_drive_${d}_sync" --out "$out/run_$d" --no-gnss-factors >&2
done
"$suma" run "$out/sim/sequences/00" --out "$out/run_sim600" --no-loops --no-gnss-factors >&2
for d in 0048 0052 sim600; do
  printf '%s  %s\n' "$(sha256sum < "$out/run_$d/poses_kitti.txt" | cut -c1-64)" "$d"
done
