"""Helper of bench-peer.sh (run in the kiss-icp venv).

bench_peer_kiss.py DRIVE OUT_MS [--max-scans N] [--poses OUT_POSES] [--kitti-correction]
    KISS-ICP 1.3.0, default configuration, over DRIVE/velodyne_points/data/*.bin in order; writes
    the milliseconds of each KissICP.register_frame call to OUT_MS, one per line, and with --poses
    its pose after each scan (velodyne frame, the first at identity) as a KITTI pose file (12
    values of the 3x4 matrix a line, row-major), what `suma eval` reads. --kitti-correction: each
    scan through KISS-ICP's own KITTI vertical correction first, as its kitti and kitti_raw
    dataloaders do (the generic loader of a folder of .bin files does not).
bench_peer_kiss.py --compare STATS_CSV OUT_MS SUMA_NS PEER_NS
    Prints "scans suma_median suma_p95 peer_median peer_p95 ratio_median ratio_p95 suma_s peer_s"
    (ratio = peer / suma) from suma's stats.csv (wall_ms) and OUT_MS.
"""

import csv
import sys
import time
from pathlib import Path

import numpy as np


def quantile(values, q):
    # The project's quantile (suma::eval::quantile): numpy's default linear interpolation.
    return float(np.quantile(np.asarray(values, dtype=np.float64), q))


def run_peer(drive, out_ms, max_scans, out_poses=None, kitti_correction=False):
    from kiss_icp.config import load_config
    from kiss_icp.kiss_icp import KissICP
    from kiss_icp.pybind import kiss_icp_pybind

    files = sorted((Path(drive) / "velodyne_points" / "data").glob("*.bin"))
    if max_scans is not None:
        files = files[:max_scans]
    if not files:
        sys.exit(f"bench_peer_kiss: no .bin files in {drive}")
    # The defaults of kiss_icp_pipeline without a config file (max_range 100 m; deskew is on, but
    # without per-point times, as its loader of KITTI .bin files gives none, it does nothing).
    odometry = KissICP(config=load_config(None))
    ms = []
    poses = []
    for f in files:
        points = np.fromfile(f, dtype=np.float32).reshape(-1, 4)[:, :3].astype(np.float64)
        if kitti_correction:
            points = np.asarray(kiss_icp_pybind._correct_kitti_scan(kiss_icp_pybind._Vector3dVector(points)))
        t0 = time.perf_counter_ns()
        odometry.register_frame(points, np.array([]))
        ms.append((time.perf_counter_ns() - t0) / 1e6)
        poses.append(np.array(odometry.last_pose))
    Path(out_ms).write_text("".join(f"{v:.3f}\n" for v in ms))
    if out_poses is not None:
        Path(out_poses).write_text(
            "".join(" ".join(f"{x:.9e}" for x in pose[:3, :].reshape(-1)) + "\n" for pose in poses))


def compare(stats_csv, out_ms, suma_ns, peer_ns):
    with open(stats_csv, newline="") as f:
        suma = [float(row["wall_ms"]) for row in csv.DictReader(f)]
    peer = [float(line) for line in Path(out_ms).read_text().split()]
    if len(suma) != len(peer):
        sys.exit(f"bench_peer_kiss: {len(suma)} suma scans but {len(peer)} KISS-ICP scans")
    sm, sp = quantile(suma, 0.5), quantile(suma, 0.95)
    pm, pp = quantile(peer, 0.5), quantile(peer, 0.95)
    print(f"{len(suma)} {sm:.1f} {sp:.1f} {pm:.1f} {pp:.1f} {pm / sm:.2f} {pp / sp:.2f} "
          f"{int(suma_ns) / 1e9:.2f} {int(peer_ns) / 1e9:.2f}")


def main(argv):
    if argv and argv[0] == "--compare":
        compare(*argv[1:5])
        return
    kitti_correction = "--kitti-correction" in argv
    if kitti_correction:
        argv.remove("--kitti-correction")
    options = {}
    for name in ("--max-scans", "--poses"):
        if name in argv:
            i = argv.index(name)
            options[name] = argv[i + 1]
            del argv[i:i + 2]
    max_scans = int(options["--max-scans"]) if "--max-scans" in options else None
    run_peer(argv[0], argv[1], max_scans, options.get("--poses"), kitti_correction)


if __name__ == "__main__":
    main(sys.argv[1:])
