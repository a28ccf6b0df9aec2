#!/usr/bin/env bash
# require-data.sh PATH [COMMAND ARGS...]: run COMMAND when PATH (unpacked KITTI data, from SUMA_DATA_DIR
# or ../shared/data) exists; otherwise say why and exit 77, ctest's skip code of the data tests
# (SKIP_RETURN_CODE 77), or 1 when CI=true, where missing data is a failure.
set -euo pipefail
need=${1:?usage: require-data.sh PATH [COMMAND ARGS...]}
shift
if [ ! -e "$need" ]; then
  echo "SKIP: $need not found: the KITTI data was not unpacked (archives in SUMA_DATA_DIR or ../shared/data)"
  if [ "${CI:-}" = true ]; then
    echo "FAIL: CI=true: a test that needs the data may not skip"
    exit 1
  fi
  exit 77
fi
[ $# -eq 0 ] && exit 0
exec "$@"
