#!/usr/bin/env bash
# fuzz.sh [SECONDS] [TARGET...]: builds the libFuzzer targets (tests/fuzz) with clang in build-fuzz and
# runs each for SECONDS (default 600) from a seed corpus, then replays the kept regression inputs
# (tests/fuzz/regressions/TARGET/). A crash, a hang (-timeout=10 s per input), a leak or a sanitizer
# report fails it; the input is written to build-fuzz/artifacts/TARGET/: copy it into
# tests/fuzz/regressions/TARGET/ with the fix. Needs clang-14 and libclang-rt-14-dev (Debian).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SUMA_FUZZ_BUILD_DIR:-$root/build-fuzz}
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_ipc fuzz_kitti_text fuzz_files fuzz_rawlog fuzz_nmea)
command -v clang++-14 > /dev/null || { echo "fuzz.sh: clang++-14 missing (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 2; }
if [ ! -f "$build/CMakeCache.txt" ]; then
  launcher=()
  command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
    -DCMAKE_CXX_COMPILER=clang++-14 -DSUMA_FUZZ=ON -DSUMA_BUILD_TESTS=OFF "${launcher[@]}"
fi
cmake --build "$build" -j "${SUMA_JOBS:-1}" --target "${targets[@]}"

# Seeds: one valid message of each type (fuzz_ipc writes them), the real KITTI files where unpacked.
seeds() {
  local t=$1 dir=$build/corpus/$1
  mkdir -p "$dir"
  case $t in
    fuzz_ipc) SUMA_FUZZ_SEEDS=$dir "$build/bin/fuzz_ipc" ;;
    fuzz_kitti_text)
      local raw=$root/build/testdata/2011_09_26
      local d=$raw/2011_09_26_drive_0048_sync
      if [ -d "$d" ]; then
        { printf '\0'; cat "$raw/calib_velo_to_cam.txt"; } > "$dir/calib_velo_to_cam"
        { printf '\0'; cat "$raw/calib_cam_to_cam.txt"; } > "$dir/calib_cam_to_cam"
        { printf '\1'; head -1 "$d/oxts/timestamps.txt"; printf '\1'; cat "$d/oxts/data/0000000000.txt"; } > "$dir/oxts"
        { printf '\2'; head -5 "$d/velodyne_points/timestamps.txt"; } > "$dir/raw_times"
      fi
      printf '\2%s\n' 0.000000e+00 1.036700e-01 2.073400e-01 > "$dir/times"
      printf '\3%s\n' "1 0 0 0 0 1 0 0 0 0 1 0" "1 0 0 0.5 0 1 0 0 0 0 1 0" > "$dir/kitti_poses"
      printf '\4%s\n' "# t x y z qx qy qz qw" "0.0 0 0 0 0 0 0 1" "0.1 0.5 0 0 0 0 0 1" > "$dir/tum"
      printf '\5%s\n' "0.0 0 0 0 0 0 0 1" "0.1 0.5 0 0 0 0 0 1" > "$dir/detect"
      ;;
    fuzz_files) cp "$root/tests/fuzz/seeds/fuzz_files/"* "$dir/" ;;  # synthetic files in each format
    # mrpt-common's datasets: the first objects of each as a plain rawlog (the target writes them),
    # and the smallest one as it is (gzip).
    fuzz_rawlog)
      local mrpt=${SUMA_MRPT_DATASETS:-/usr/share/mrpt/datasets}
      SUMA_FUZZ_SEEDS=$dir SUMA_FUZZ_RAWLOGS=$mrpt "$build/bin/fuzz_rawlog"
      [ -f "$mrpt/rot_scan_2d.rawlog" ] && cp "$mrpt/rot_scan_2d.rawlog" "$dir/rot_scan_2d.gz.rawlog"
      ;;
    # The real NMEA logs of the captures (nmea-fuzzy-cases.log is malformed on purpose).
    fuzz_nmea)
      local nmea=$root/build/testdata/real_sensor_captures/nmea
      if [ ! -d "$nmea" ]; then
        local archive=${SUMA_DATA_DIR:-$root/../shared/data}/real_sensor_captures.tar.xz
        [ -f "$archive" ] || { echo "fuzz.sh: $archive missing (the NMEA seeds)" >&2; exit 2; }
        mkdir -p "$build/captures"
        tar -xJf "$archive" -C "$build/captures" real_sensor_captures/nmea
        nmea=$build/captures/real_sensor_captures/nmea
      fi
      cp "$nmea"/*.log "$dir/"
      ;;
  esac
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
# The leak suppressions of the sanitizer build (each one named and explained there).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tools/sanitize/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
for t in "${targets[@]}"; do
  seeds "$t"
  mkdir -p "$build/artifacts/$t"
  regressions=$root/tests/fuzz/regressions/$t
  # fuzz_rawlog: MRPT's deserialisers allocate the sizes a rawlog states before reading the data. An
  # allocation above 256 MiB fails here (null from aligned_alloc, as on a machine that cannot hold it)
  # instead of being a libFuzzer OOM: what is tested is that suma refuses such a file cleanly
  # (decision 89). operator new above the limit is still a finding.
  asan=$ASAN_OPTIONS
  [ "$t" = fuzz_rawlog ] && asan=$ASAN_OPTIONS:allocator_may_return_null=1:max_allocation_size_mb=256
  if [ -d "$regressions" ] && [ -n "$(ls -A "$regressions")" ]; then
    echo "fuzz.sh: $t: replaying $(ls "$regressions" | wc -l) regression inputs"
    ASAN_OPTIONS=$asan "$build/bin/$t" -rss_limit_mb=2048 "$regressions"/*
  fi
  echo "fuzz.sh: $t for $seconds s"
  rc=0
  max_len=65536
  [ "$t" = fuzz_rawlog ] && max_len=131072  # a Velodyne rotation of the seeds is ~90 KiB
  [ "$t" = fuzz_nmea ] && max_len=131072    # the real logs: 2-130 KiB (the longest read in its first 128 KiB)
  ASAN_OPTIONS=$asan "$build/bin/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=$max_len \
    -artifact_prefix="$build/artifacts/$t/" -print_final_stats=1 "$build/corpus/$t" > "$build/$t.log" 2>&1 || rc=$?
  grep -E '^(#[0-9]+[[:space:]]+(INITED|DONE)|Done|stat::number_of_executed_units|stat::peak_rss|SUMMARY|==[0-9]+==ERROR)' \
    "$build/$t.log" || true
  [ $rc -eq 0 ] || { echo "fuzz.sh: $t FAILED (rc $rc; log $build/$t.log, input in $build/artifacts/$t/)"; exit 1; }
done
echo "fuzz.sh: ${targets[*]}: no finding in $seconds s each"
