#!/usr/bin/env bash
# install-evo.sh BUILD_DIR: evo, the trajectory evaluation package, pinned, in BUILD_DIR/venv. The
# test eval.evo_crosscheck compares `suma eval` with it (skipped without it, failed with CI=true).
# Takes about 2.5 minutes from PyPI the first time (numpy, scipy, matplotlib, pandas, ...), about a
# second when it is already there. Environment: PYTHON (default python3; needs its venv module, on
# Debian the python3-venv package).
set -euo pipefail
build=${1:?usage: install-evo.sh BUILD_DIR}
version=1.38.1
python=${PYTHON:-python3}
venv=$build/venv

installed() {
  [ -x "$venv/bin/evo_ape" ] &&
    [ "$("$venv/bin/python" -c 'import importlib.metadata as m; print(m.version("evo"))' 2>/dev/null)" = "$version" ]
}

if installed; then
  echo "install-evo: evo $version already in $venv"
  exit 0
fi
start=$(date +%s)
echo "install-evo: creating $venv and installing evo $version from PyPI"
mkdir -p "$build"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --disable-pip-version-check --quiet "evo==$version"
# evo writes its settings to ~/.evo on first use; a quick run checks that it starts.
MPLBACKEND=Agg "$venv/bin/evo_ape" --help > /dev/null
installed || { echo "install-evo: evo $version did not install into $venv" >&2; exit 1; }
echo "install-evo: evo $version installed in $(( $(date +%s) - start )) s"
