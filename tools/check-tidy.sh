#!/usr/bin/env bash
# check-tidy.sh [BUILD_DIR]: clang-tidy (14, .clang-tidy: the bugprone checks) over every C++ source of
# modules/, tools/ and tests/, with the compile commands of BUILD_DIR (default build/, configured and
# built, so that the generated headers exist). Exit 1 on any finding.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-${SUMA_BUILD_DIR:-$root/build}}
command -v run-clang-tidy > /dev/null || { echo "check-tidy: clang-tidy not installed (apt-get install clang-tidy)" >&2; exit 2; }
[ -f "$build/compile_commands.json" ] || { echo "check-tidy: $build/compile_commands.json missing (tools/suma setup)" >&2; exit 2; }
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! run-clang-tidy -p "$build" -j "${SUMA_JOBS:-$(nproc)}" -quiet "$root/(modules|tools|tests)/.*\.cpp$" > "$log" 2>&1 ||
  grep -q -E "(warning|error): " "$log"; then
  grep -E -A3 "(warning|error): " "$log" || tail -20 "$log"
  echo "check-tidy: findings (see above)"
  exit 1
fi
echo "check-tidy: $(grep -c '^clang-tidy' "$log") files clean"
