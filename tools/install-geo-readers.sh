#!/usr/bin/env bash
# install-geo-readers.sh BUILD_DIR: laspy, pyproj (PROJ) and geographiclib (GeographicLib's Python
# geodesics), pinned, in BUILD_DIR/venv-geo: the independent readers of the georeferenced outputs
# (tests/geo/check_georef_outputs.py reads map.las, its CRS, trajectory.geojson and the residuals). Apart from evo's venv so that their pins cannot conflict. Without it
# the test is skipped (locally) or fails (CI=true). Environment: PYTHON (default python3).
set -euo pipefail
build=${1:?usage: install-geo-readers.sh BUILD_DIR}
laspy_version=2.7.0
pyproj_version=3.7.1
geographiclib_version=2.1
python=${PYTHON:-python3}
venv=$build/venv-geo

installed() {
  [ -x "$venv/bin/python" ] &&
    [ "$("$venv/bin/python" -c 'import importlib.metadata as m; print(m.version("laspy"), m.version("pyproj"), m.version("geographiclib"))' 2>/dev/null)" = \
      "$laspy_version $pyproj_version $geographiclib_version" ]
}

if installed; then
  echo "install-geo-readers: laspy $laspy_version, pyproj $pyproj_version, geographiclib $geographiclib_version already in $venv"
  exit 0
fi
start=$(date +%s)
echo "install-geo-readers: creating $venv and installing laspy, pyproj, geographiclib from PyPI"
mkdir -p "$build"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --disable-pip-version-check --quiet "laspy==$laspy_version" "pyproj==$pyproj_version" \
  "geographiclib==$geographiclib_version"
"$venv/bin/python" -c 'import laspy, pyproj, geographiclib.geodesic; pyproj.CRS.from_epsg(32632)'
installed || { echo "install-geo-readers: laspy / pyproj did not install into $venv" >&2; exit 1; }
echo "install-geo-readers: installed in $(( $(date +%s) - start )) s"
