#!/usr/bin/env python3
"""Independent readers of suma's georeferenced outputs (docs/georeferencing.md).

usage: check_georef_outputs.py RUN_DIR VENV_DIR [--expect-epsg N] [--max-fix-rms M] [--max-fix-max M]
                               [--report FILE]

With laspy, pyproj (PROJ) and geographiclib (GeographicLib's Python geodesics) from VENV_DIR
(tools/install-geo-readers.sh BUILD_DIR):
  map.las: LAS 1.4, point format 6 or 7, WKT bit set, its CRS parses (pyproj) to georef.json's EPSG
    (and --expect-epsg), as many points as map.ply, and the bounds contain the trajectory;
    a sample of map.ply's points taken through georef.json's T_enu_map and PROJ's own topocentric
    and UTM conversions lands where map.las has them (within 2 mm).
  map_enu.ply: the origin in its header is georef.json's, as many points as map.ply, and its points
    taken from ENU by PROJ's topocentric inverse and UTM land where map.las has them (within 2 mm).
  trajectory.geojson: strict JSON (no NaN), RFC 7946 (FeatureCollection, no crs member, positions
    [lon, lat, height] in range, near the origin: a swapped order fails), one Point per scan;
    its positions in UTM by PROJ agree with poses_utm_tum.txt within 1 mm.
  trajectory.kml parses as XML with one coordinate per scan.
  gnss_residuals.csv: each fix against the georeferenced antenna position at its time, as
    GeographicLib's geodesic distance (horizontal) and height difference: RMS and max, checked
    against --max-fix-rms / --max-fix-max and written to --report as JSON.
Without the venv: "SKIPPED: ..." and exit 0, unless CI=true, where it fails.
"""
import json
import math
import os
import subprocess
import sys


def in_ci():
    return os.environ.get("CI", "") in ("true", "1")


def fail(msg):
    print(f"FAILED: {msg}")
    sys.exit(1)


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        print(__doc__)
        sys.exit(2)
    run_dir, venv = args[0], args[1]
    opts = dict(zip(args[2::2], args[3::2]))
    python = os.path.join(venv, "bin", "python")
    if os.environ.get("SUMA_GEO_CHECK_INNER") != "1":
        if not os.access(python, os.X_OK):
            hint = "install them with tools/install-geo-readers.sh BUILD_DIR"
            if in_ci():
                fail(f"laspy / pyproj / geographiclib venv {venv} not found (CI=true): {hint}")
            print(f"SKIPPED: laspy / pyproj / geographiclib venv {venv} not found: {hint}")
            sys.exit(0)
        env = dict(os.environ, SUMA_GEO_CHECK_INNER="1")
        sys.exit(subprocess.run([python, __file__] + sys.argv[1:], env=env).returncode)
    check(run_dir, opts)


def ply_points(path):
    import numpy as np
    with open(path, "rb") as f:
        count = None
        while True:
            line = f.readline().decode("ascii").strip()
            if line.startswith("element vertex"):
                count = int(line.split()[2])
            if line == "end_header":
                break
        dtype = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4"),
                          ("radius", "<f4"), ("stability", "<f4"), ("created", "<u4"), ("updated", "<u4")])
        data = np.fromfile(f, dtype=dtype, count=count)
    if len(data) != count:
        fail(f"{path}: {len(data)} vertices, header says {count}")
    return data


def strict_json(path):
    def no_constant(c):
        raise ValueError(f"{path}: {c} is not JSON")
    with open(path) as f:
        return json.load(f, parse_constant=no_constant)


def check(run_dir, opts):
    import laspy
    import numpy as np
    import pyproj
    from geographiclib.geodesic import Geodesic

    p = lambda name: os.path.join(run_dir, name)
    georef = strict_json(p("georef.json"))
    epsg = georef["utm"]["epsg"]
    if "--expect-epsg" in opts and int(opts["--expect-epsg"]) != epsg:
        fail(f"georef.json says EPSG {epsg}, expected {opts['--expect-epsg']}")
    origin = georef["origin"]
    lat0, lon0, h0 = origin["latitude_deg"], origin["longitude_deg"], origin["ellipsoidal_height_m"]
    T = np.array(georef["T_enu_map"])

    # --- map.las
    las = laspy.read(p("map.las"))
    h = las.header
    if (h.version.major, h.version.minor) != (1, 4):
        fail(f"map.las is LAS {h.version}, expected 1.4")
    if h.point_format.id not in (6, 7):
        fail(f"map.las point format {h.point_format.id}, expected 6 or 7")
    if not h.global_encoding.wkt:
        fail("map.las: the global-encoding WKT bit is not set")
    crs = h.parse_crs()
    if crs is None:
        fail("map.las: no CRS found (LASF_Projection WKT VLR)")
    if crs.to_epsg() != epsg:
        fail(f"map.las CRS is EPSG {crs.to_epsg()}, georef.json says {epsg}")
    ply = ply_points(p("map.ply"))
    if len(las.points) != len(ply):
        fail(f"map.las has {len(las.points)} points, map.ply {len(ply)}")
    if h.scales[0] > 0.001 + 1e-12:
        fail(f"map.las scale {h.scales[0]} loses millimetres")
    for name in ("radius", "stability"):
        if name not in las.point_format.extra_dimension_names:
            fail(f"map.las has no extra dimension {name}")
    if not np.allclose(np.asarray(las["radius"]), ply["radius"]):
        fail("map.las radius differs from map.ply's")

    # PROJ's own chain for a sample of points: map -> ENU (T_enu_map) -> geodetic -> UTM.
    geodetic_to_enu = pyproj.Transformer.from_pipeline(
        "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad +step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat0!r} +lon_0={lon0!r} +h_0={h0!r}")
    to_utm = pyproj.Transformer.from_crs("EPSG:4979", f"EPSG:{epsg}", always_xy=True)
    step = max(1, len(ply) // 2000)
    idx = np.arange(0, len(ply), step)
    pm = np.stack([ply["x"][idx], ply["y"][idx], ply["z"][idx]]).astype(np.float64)
    if os.path.exists(p("poses_gnss_tum.txt")):
        # GNSS factors moved each scan: a surfel follows its creating scan, C = T_bent T_run^-1.
        def matrices(path):
            a = np.loadtxt(path, ndmin=2)
            out = []
            for t, x, y, z, qx, qy, qz, qw in a:
                R = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                              [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                              [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
                M = np.eye(4)
                M[:3, :3], M[:3, 3] = R, (x, y, z)
                out.append(M)
            return out
        bent, orig = matrices(p("poses_gnss_tum.txt")), matrices(p("poses_tum.txt"))
        C = [b @ np.linalg.inv(o) for b, o in zip(bent, orig)]
        created = ply["created"][idx]
        for j, k in enumerate(created):
            if k < len(C):
                pm[:, j] = C[k][:3, :3] @ pm[:, j] + C[k][:3, 3]
    enu = T[:3, :3] @ pm + T[:3, 3:4]
    lon, lat, hh = geodetic_to_enu.transform(enu[0], enu[1], enu[2], direction="INVERSE")
    e, n = to_utm.transform(lon, lat)
    dx = np.abs(np.asarray(las.x)[idx] - e).max()
    dy = np.abs(np.asarray(las.y)[idx] - n).max()
    dz = np.abs(np.asarray(las.z)[idx] - hh).max()
    print(f"map.las vs PROJ over {len(idx)} points: max |dE| {dx:.5f} m, |dN| {dy:.5f} m, |dh| {dz:.5f} m")
    if not (max(dx, dy, dz) <= 0.002):  # NaN fails too
        fail(f"map.las points differ from PROJ's conversion of map.ply by up to {max(dx, dy, dz):.4f} m")

    # --- map_enu.ply: the same surfels in ENU, the origin in the header
    enu_ply = p("map_enu.ply")
    if not os.path.exists(enu_ply):
        fail("map_enu.ply missing (written beside map.las)")
    with open(enu_ply, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii").strip()
            header.append(line)
            if line == "end_header":
                break
    comment = [h for h in header if h.startswith("comment origin WGS84")]
    if not comment:
        fail("map_enu.ply: no 'comment origin WGS84 ...' line in its header")
    words = comment[0].split()
    got = {words[k]: float(words[k + 1]) for k in range(3, len(words) - 1, 2)}
    if (abs(got["latitude_deg"] - lat0) > 1e-9 or abs(got["longitude_deg"] - lon0) > 1e-9
            or abs(got["ellipsoidal_height_m"] - h0) > 1e-3):
        fail(f"map_enu.ply origin {got} is not georef.json's ({lat0}, {lon0}, {h0})")
    if not any(h == f"comment the same points in UTM: map.las (EPSG:{epsg})" for h in header):
        fail("map_enu.ply: no UTM EPSG comment matching georef.json")
    enu_points = ply_points(enu_ply)
    if len(enu_points) != len(ply):
        fail(f"map_enu.ply has {len(enu_points)} points, map.ply {len(ply)}")
    # Its points, from ENU through PROJ's own topocentric inverse and UTM, land where map.las has them.
    ee = np.stack([enu_points["x"][idx], enu_points["y"][idx], enu_points["z"][idx]]).astype(np.float64)
    lon_e, lat_e, h_e = geodetic_to_enu.transform(ee[0], ee[1], ee[2], direction="INVERSE")
    e_e, n_e = to_utm.transform(lon_e, lat_e)
    d_enu = max(np.abs(np.asarray(las.x)[idx] - e_e).max(), np.abs(np.asarray(las.y)[idx] - n_e).max(),
                np.abs(np.asarray(las.z)[idx] - h_e).max())
    print(f"map_enu.ply vs map.las through PROJ over {len(idx)} points: max difference {d_enu:.5f} m")
    if not (d_enu <= 0.002):
        fail(f"map_enu.ply points differ from map.las by up to {d_enu:.4f} m")
    if not np.array_equal(enu_points["created"], ply["created"]):
        fail("map_enu.ply's created_scan differs from map.ply's")

    # --- trajectory.geojson (RFC 7946)
    gj = strict_json(p("trajectory.geojson"))

    def no_crs(o):
        if isinstance(o, dict):
            if "crs" in o:
                fail("trajectory.geojson has a crs member (RFC 7946 removed it)")
            for v in o.values():
                no_crs(v)
        elif isinstance(o, list):
            for v in o:
                no_crs(v)
    no_crs(gj)
    if gj.get("type") != "FeatureCollection":
        fail("trajectory.geojson is not a FeatureCollection")
    lines = [f for f in gj["features"] if f["geometry"]["type"] == "LineString"]
    points = [f for f in gj["features"] if f["geometry"]["type"] == "Point"]
    if len(lines) != 1:
        fail(f"{len(lines)} LineStrings, expected 1")
    coords = lines[0]["geometry"]["coordinates"]

    def check_position(c):
        if len(c) != 3 or not all(isinstance(v, (int, float)) for v in c):
            fail(f"position {c} is not [lon, lat, height]")
        if not (-180 <= c[0] <= 180 and -90 <= c[1] <= 90):
            fail(f"position {c} out of range")
        if abs(c[1] - lat0) > 0.5 or abs(c[0] - lon0) > 0.5:
            fail(f"position {c} is not near the origin (lon {lon0}, lat {lat0}): wrong axis order?")
    for c in coords:
        check_position(c)
    for f in points:
        check_position(f["geometry"]["coordinates"])
        for key in ("scan", "time_s", "status"):
            if key not in f["properties"]:
                fail(f"a scan point has no {key}")
    tum = np.loadtxt(p("poses_utm_tum.txt"), ndmin=2)
    if not (len(coords) == len(points) == len(tum)):
        fail(f"{len(coords)} line positions, {len(points)} points, {len(tum)} UTM poses")
    c = np.array(coords)
    e, n = to_utm.transform(c[:, 0], c[:, 1])
    d = max(np.abs(e - tum[:, 1]).max(), np.abs(n - tum[:, 2]).max(), np.abs(c[:, 2] - tum[:, 3]).max())
    if not d <= 0.001:
        fail(f"trajectory.geojson in UTM (PROJ) differs from poses_utm_tum.txt by {d:.4f} m")
    xmin, xmax, ymin, ymax = h.mins[0], h.maxs[0], h.mins[1], h.maxs[1]
    if not (xmin <= tum[:, 1].min() and tum[:, 1].max() <= xmax and ymin <= tum[:, 2].min() and tum[:, 2].max() <= ymax):
        fail("map.las bounds do not contain the trajectory")

    # --- trajectory.kml
    import xml.etree.ElementTree as ET
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    kml = ET.parse(p("trajectory.kml")).getroot()
    kc = kml.find(".//k:LineString/k:coordinates", ns).text.split()
    if len(kc) != len(coords):
        fail(f"trajectory.kml has {len(kc)} positions, expected {len(coords)}")

    # --- the fixes against the georeferenced antenna positions, in geodetic coordinates
    res = np.genfromtxt(p("gnss_residuals.csv"), delimiter=",", names=True)
    res = res[res["inlier"] == 1] if opts.get("--inliers-only", "1") == "1" else res
    g = Geodesic.WGS84
    horiz = np.array([g.Inverse(r["fix_lat_deg"], r["fix_lon_deg"], r["est_lat_deg"], r["est_lon_deg"])["s12"]
                      for r in res])
    vert = res["fix_height_m"] - res["est_height_m"]
    stats = {"fixes": int(len(res)), "horizontal_rms_m": float(np.sqrt(np.mean(horiz ** 2))),
             "horizontal_max_m": float(horiz.max()), "vertical_rms_m": float(np.sqrt(np.mean(vert ** 2))),
             "las_points": int(len(las.points)), "epsg": epsg}
    print("georef check: " + json.dumps(stats))
    if "--report" in opts:
        with open(opts["--report"], "w") as f:
            json.dump(stats, f, indent=1)
    if "--max-fix-rms" in opts and not stats["horizontal_rms_m"] <= float(opts["--max-fix-rms"]):
        fail(f"horizontal RMS {stats['horizontal_rms_m']:.3f} m over {opts['--max-fix-rms']} m")
    if "--max-fix-max" in opts and not stats["horizontal_max_m"] <= float(opts["--max-fix-max"]):
        fail(f"horizontal max {stats['horizontal_max_m']:.3f} m over {opts['--max-fix-max']} m")
    print("georef-outputs-ok")


if __name__ == "__main__":
    main()
