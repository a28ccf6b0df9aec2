#!/usr/bin/env python3
"""A georeferenced run of a simulated drive against the simulator's exact truth, in UTM.

usage: sim_truth_check.py RUN_DIR SIM_DIR VENV_DIR [--origin LAT,LON,ALT] [--max-rms M] [--outliers FILE]
                          [--all-multipath-rejected 1]

The truth: SIM_DIR/poses_world_velodyne.txt (KITTI 3x4 per scan: the sensor in the city frame, which
is east-north-up at the simulator's origin, default 49.0, 8.4, 110 m). PROJ (pyproj, from VENV_DIR)
takes it to WGS84 and UTM independently of suma; suma's RUN_DIR/poses_utm_tum.txt is compared per
scan: horizontal RMS and max, vertical RMS. Without the venv: SKIPPED (exit 0), FAILED with CI=true.
"""
import json
import os
import subprocess
import sys


def main():
    a = sys.argv[1:]
    run_dir, sim_dir, venv = a[0], a[1], a[2]
    opts = dict(zip(a[3::2], a[4::2]))
    if os.environ.get("SUMA_GEO_CHECK_INNER") != "1":
        python = os.path.join(venv, "bin", "python")
        if not os.access(python, os.X_OK):
            msg = f"venv {venv} not found: tools/install-geo-readers.sh BUILD_DIR"
            print(("FAILED: " if os.environ.get("CI") in ("true", "1") else "SKIPPED: ") + msg)
            sys.exit(1 if os.environ.get("CI") in ("true", "1") else 0)
        sys.exit(subprocess.run([python, __file__] + a, env=dict(os.environ, SUMA_GEO_CHECK_INNER="1")).returncode)
    import numpy as np
    import pyproj
    lat0, lon0, h0 = (float(v) for v in opts.get("--origin", "49.0,8.4,110").split(","))
    truth = np.loadtxt(os.path.join(sim_dir, "poses_world_velodyne.txt"), ndmin=2)[:, [3, 7, 11]]
    est = np.loadtxt(os.path.join(run_dir, "poses_utm_tum.txt"), ndmin=2)
    georef = json.load(open(os.path.join(run_dir, "georef.json")))
    n = min(len(truth), len(est))
    enu = pyproj.Transformer.from_pipeline(
        "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad +step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat0!r} +lon_0={lon0!r} +h_0={h0!r}")
    lon, lat, h = enu.transform(truth[:n, 0], truth[:n, 1], truth[:n, 2], direction="INVERSE")
    utm = pyproj.Transformer.from_crs("EPSG:4979", f"EPSG:{georef['utm']['epsg']}", always_xy=True)
    e, nn = utm.transform(lon, lat)
    dh = np.hypot(est[:n, 1] - e, est[:n, 2] - nn)
    dv = est[:n, 3] - h
    stats = {"scans": int(n), "horizontal_rms_m": float(np.sqrt(np.mean(dh ** 2))), "horizontal_max_m": float(dh.max()),
             "vertical_rms_m": float(np.sqrt(np.mean(dv ** 2))), "fixes_used": georef["fixes"]["used"],
             "fixes_outliers": georef["fixes"]["outliers"], "residual_horizontal_rms_m": georef["residual_horizontal_rms_m"]}
    if "--outliers" in opts:  # the simulator's multipath fixes against those the estimate rejected
        injected = set(np.round(np.atleast_1d(np.loadtxt(opts["--outliers"])), 6))
        res = np.genfromtxt(os.path.join(run_dir, "gnss_residuals.csv"), delimiter=",", names=True)
        rejected = set(np.round(res["time_s"][res["inlier"] == 0], 6))
        stats["multipath_injected"] = len(injected)
        stats["multipath_rejected"] = len(injected & rejected)
        stats["good_fixes_rejected"] = len(rejected - injected)
    print("sim truth check: " + json.dumps(stats))
    if opts.get("--all-multipath-rejected") == "1" and stats.get("multipath_rejected") != stats.get("multipath_injected"):
        print(f"FAILED: {stats.get('multipath_rejected')} of {stats.get('multipath_injected')} multipath fixes rejected")
        sys.exit(1)
    if "--max-rms" in opts and not stats["horizontal_rms_m"] <= float(opts["--max-rms"]):
        print(f"FAILED: horizontal RMS {stats['horizontal_rms_m']:.3f} m over {opts['--max-rms']} m")
        sys.exit(1)
    print("sim-truth-ok")


if __name__ == "__main__":
    main()
