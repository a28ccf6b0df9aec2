#!/usr/bin/env bash
# unpack-data.sh SRC DEST: unpack the KITTI archives of SRC (read-only, e.g. ../shared/data) into DEST,
# once per archive (a marker file records it). Missing SRC is not an error here: the tests that need
# the data then skip, or fail when CI=true.
set -euo pipefail
src=${1:?usage: unpack-data.sh SRC DEST}
dest=${2:?usage: unpack-data.sh SRC DEST}
if [ ! -d "$src" ]; then
  echo "unpack-data: $src not found; data-dependent tests will skip (fail when CI=true)"
  exit 0
fi
mkdir -p "$dest"
shopt -s nullglob
for archive in "$src"/*.tar.xz; do
  name=$(basename "$archive" .tar.xz)
  marker="$dest/.unpacked-$name"
  if [ -f "$marker" ] && [ "$marker" -nt "$archive" ]; then
    echo "unpack-data: $name already unpacked"
    continue
  fi
  echo "unpack-data: unpacking $name"
  tar -xJf "$archive" -C "$dest"
  touch "$marker"
done
