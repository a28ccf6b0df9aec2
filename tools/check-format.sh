#!/usr/bin/env bash
# check-format.sh [--fix]: every tracked C++ file as clang-format (14, .clang-format) writes it, and no
# line of C++ or GLSL over 110 columns. Prints each file that differs; exit 1 if any. --fix rewrites them.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
command -v clang-format > /dev/null || { echo "check-format: clang-format not installed (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
if [ "${1:-}" = --fix ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
bad=0
for f in "${files[@]}"; do
  if ! clang-format "$f" | cmp -s - "$f"; then
    echo "check-format: $f differs from clang-format (tools/check-format.sh --fix)"
    bad=1
  fi
done
while IFS= read -r f; do
  awk -v f="$f" 'length > 110 { printf "check-format: %s:%d is %d columns (at most 110)\n", f, FNR, length; b = 1 } END { exit b }' "$f" || bad=1
done < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.comp' '*.glsl')
[ $bad -eq 0 ] && echo "check-format: ${#files[@]} C++ files clean"
exit $bad
