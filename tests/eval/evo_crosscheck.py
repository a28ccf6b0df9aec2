#!/usr/bin/env python3
"""Cross-check of `suma eval` against evo (an independent implementation), on the real KITTI
sequence-00 ground truth and a drifting estimate made from it (make_evo_inputs).

usage: evo_crosscheck.py SUMA_BIN MAKE_INPUTS_BIN KITTI_POSES WORK_DIR VENV_DIR

For each alignment (none, se3, sim3) runs `suma eval EST GT --format tum --align A --json` and
`evo_ape tum GT EST -r trans_part [-a | -as]`, and compares RMSE, mean, median and max: they must
agree to 1e-6 relative. Then compares the KITTI metric (t_err, r_err, segment count) with
devkit_reference.py, a re-implementation of the devkit in numpy. Without evo: prints "SKIPPED: evo not installed" and exits 0, unless
CI=true, where it fails. Install evo with tools/install-evo.sh BUILD_DIR.
"""
import json
import os
import shutil
import subprocess
import sys
import zipfile

TOLERANCE = 1e-6
# The same definition and input in double: the devkit's acos((trace - 1) / 2) loses digits for the
# small angles of most segments (an error of ~1e-16 / angle); with atan2 there the two agree to 2e-13.
DEVKIT_DOUBLE_TOLERANCE = 1e-7
DEVKIT_RAW_TOLERANCE = 1e-4      # the file's 6-7 digit rotations, which suma re-orthonormalises
DEVKIT_FLOAT32_TOLERANCE = 1e-3  # and the devkit's single-precision distances and sums
STATS = ("rmse", "mean", "median", "max")
EVO_FLAGS = {"none": [], "se3": ["-a"], "sim3": ["-a", "-s"]}


def in_ci():
    return os.environ.get("CI", "") in ("true", "1")


def unavailable(what, hint):
    if in_ci():
        print(f"FAILED: {what} (CI=true, so this is a failure): {hint}")
        sys.exit(1)
    print(f"SKIPPED: {what}: {hint}")
    sys.exit(0)


def find_evo(venv):
    for candidate in (os.path.join(venv, "bin", "evo_ape"), shutil.which("evo_ape")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


def run(cmd):
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        print(f"FAILED: {' '.join(cmd)} exited {done.returncode}\n{done.stdout}\n{done.stderr}")
        sys.exit(1)
    return done.stdout


def suma_stats(suma, est, gt, align, work):
    out = os.path.join(work, f"suma_{align}.json")
    run([suma, "eval", est, gt, "--format", "tum", "--align", align, "--json", out])
    with open(out) as f:
        report = json.load(f)
    return {k: report["ate"][k + "_m"] for k in STATS}, report


def evo_stats(evo_ape, est, gt, align, work):
    out = os.path.join(work, f"evo_{align}.zip")
    if os.path.exists(out):
        os.remove(out)
    run([evo_ape, "tum", gt, est, "-r", "trans_part", *EVO_FLAGS[align], "--no_warnings",
         "--save_results", out])
    with zipfile.ZipFile(out) as z:
        stats = json.loads(z.read("stats.json"))
    return {k: stats[k] for k in STATS}


def devkit_check(suma, venv, poses, work):
    """Our KITTI metric against devkit_reference.py: in double on the ground truth as suma reads it
    (re-orthonormalised), in double on the raw file, and with the devkit's float32 types on the raw file."""
    est = os.path.join(work, "est_kitti.txt")
    ours = suma_stats_kitti(suma, est, poses, work)["kitti"]
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "devkit_reference.py")
    python = os.path.join(venv, "bin", "python")
    as_read = json.loads(run([python, script, os.path.join(work, "gt_kitti.txt"), est]))
    raw = json.loads(run([python, script, poses, est]))
    ok = True
    for label, ref, tol in (("double, gt as suma reads it", as_read["double"], DEVKIT_DOUBLE_TOLERANCE),
                            ("double, raw gt file", raw["double"], DEVKIT_RAW_TOLERANCE),
                            ("float32 as the devkit, raw gt file", raw["float32"], DEVKIT_FLOAT32_TOLERANCE)):
        rel_t = abs(ours["t_err_percent"] - ref["t_err_percent"]) / ref["t_err_percent"]
        rel_r = abs(ours["r_err_deg_per_100m"] - ref["r_err_deg_per_100m"]) / ref["r_err_deg_per_100m"]
        good = max(rel_t, rel_r) <= tol and ref["segments"] == ours["segments"]
        ok = ok and good
        print(f"KITTI metric vs devkit re-implementation ({label}): segments {ours['segments']} / {ref['segments']}, "
              f"t_err {ours['t_err_percent']:.10f} / {ref['t_err_percent']:.10f} % (rel. {rel_t:.2e}), "
              f"r_err {ours['r_err_deg_per_100m']:.10f} / {ref['r_err_deg_per_100m']:.10f} deg/100m "
              f"(rel. {rel_r:.2e}; tolerance {tol:.0e}){'' if good else '   <-- DISAGREE'}")
    return ok


def suma_stats_kitti(suma, est, gt, work):
    out = os.path.join(work, "suma_kitti.json")
    run([suma, "eval", est, gt, "--format", "kitti", "--json", out])
    with open(out) as f:
        return json.load(f)


def main():
    if len(sys.argv) != 6:
        print(__doc__)
        return 2
    suma, make_inputs, poses, work, venv = sys.argv[1:]
    evo_ape = find_evo(venv)
    if evo_ape is None:
        unavailable("evo not installed", f"run tools/install-evo.sh {os.path.dirname(venv)}")
    if not os.path.isfile(poses):
        unavailable("KITTI poses not found", f"{poses} (put the archives in ../shared/data)")
    os.makedirs(work, exist_ok=True)
    os.environ.setdefault("MPLBACKEND", "Agg")
    run([make_inputs, poses, work])
    gt = os.path.join(work, "gt.tum")
    worst = 0.0
    for align, est_name in (("none", "est.tum"), ("se3", "est.tum"), ("sim3", "est_scaled.tum")):
        est = os.path.join(work, est_name)
        ours, report = suma_stats(suma, est, gt, align, work)
        theirs = evo_stats(evo_ape, est, gt, align, work)
        print(f"{align:4s} ({report['pairs']} pairs of {report['gt_poses']} gt poses, scale {report['ate']['scale']:.9f})")
        for k in STATS:
            rel = abs(ours[k] - theirs[k]) / max(abs(theirs[k]), 1e-300)
            worst = max(worst, rel)
            flag = "" if rel <= TOLERANCE else "   <-- DISAGREE"
            print(f"  ATE {k:6s} suma {ours[k]:.12f} m  evo {theirs[k]:.12f} m  rel. diff {rel:.2e}{flag}")
    print(f"largest relative difference {worst:.2e} (tolerance {TOLERANCE:.0e})")
    devkit_ok = devkit_check(suma, venv, poses, work)
    if worst > TOLERANCE:
        print("FAILED: suma eval and evo disagree")
        return 1
    if not devkit_ok:
        print("FAILED: the KITTI metric differs from the devkit re-implementation")
        return 1
    print("PASSED: suma eval agrees with evo and with the devkit re-implementation")
    return 0


if __name__ == "__main__":
    sys.exit(main())
