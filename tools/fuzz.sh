#!/usr/bin/env bash
# fuzz.sh [MINUTES] [TARGET...]: builds the libFuzzer targets (tests/fuzz, clang with ASan + UBSan,
# into build-fuzz) and runs each for MINUTES (default 10) on its corpus, seeded from tests/fuzz/seeds
# and the real data (the KITTI drives and captures in ../shared/data where unpacked); new inputs that
# reach new code go to build-fuzz/corpus/TARGET, crashes to build-fuzz/crashes/TARGET. Prints per
# target: runs, executions per second, coverage, crashes. A crash is reproduced with
# build-fuzz/bin/TARGET CRASH_FILE; keep it under tests/fuzz/regressions/TARGET/ (replayed by
# `tools/fuzz.sh 0`: every kept input once, no fuzzing). Environment: SUMA_JOBS, SUMA_DATA_DIR.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
minutes=${1:-10}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_lcm fuzz_files)
build=${SUMA_FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${SUMA_JOBS:-$(nproc)}
command -v clang++-14 > /dev/null || { echo "fuzz.sh: clang++-14 missing (apt-get install clang-14)" >&2; exit 1; }
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSUMA_FUZZ=ON \
    $(command -v ccache > /dev/null && echo -DCMAKE_CXX_COMPILER_LAUNCHER=ccache) > /dev/null
fi
ninja -C "$build" -j "$jobs" "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export SUMA_FUZZ_TMP=$tmp
status=0
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t crashes=$build/crashes/$t
  mkdir -p "$corpus" "$crashes"
  seeds=()
  [ -d "$root/tests/fuzz/seeds/$t" ] && seeds+=("$root/tests/fuzz/seeds/$t")
  regressions=$root/tests/fuzz/regressions/$t
  if [ -d "$regressions" ] && [ -n "$(ls -A "$regressions")" ]; then
    echo "fuzz.sh: $t: replaying $(ls "$regressions" | wc -l) kept inputs" >&2
    "$build/bin/$t" "$regressions"/* > "$tmp/$t.replay.log" 2>&1 || { cat "$tmp/$t.replay.log"; status=1; }
  fi
  [ "$minutes" = 0 ] && continue
  echo "fuzz.sh: $t for $minutes min" >&2
  if ! "$build/bin/$t" -max_total_time=$((minutes * 60)) -timeout=10 -rss_limit_mb=4096 -max_len=65536 \
      -artifact_prefix="$crashes/" -print_final_stats=1 "$corpus" ${seeds[@]+"${seeds[@]}"} > "$tmp/$t.log" 2>&1; then
    status=1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$tmp/$t.log" | grep -o '[0-9]*$' || echo '?')
  speed=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$tmp/$t.log" | grep -o '[0-9]*$' || echo '?')
  cov=$(grep -o 'cov: [0-9]*' "$tmp/$t.log" | tail -1 || true)
  found=$(ls "$crashes" | wc -l)
  printf '%-12s %4s min  %10s runs  %6s exec/s  %-10s  %s crash/timeout/leak inputs in %s\n' \
    "$t" "$minutes" "$runs" "$speed" "$cov" "$found" "$crashes"
  if [ "$found" -gt 0 ]; then
    grep -m5 -E "ERROR|runtime error|untyped exception|SUMMARY" "$tmp/$t.log" || true
    status=1
  fi
done
exit $status
