#!/usr/bin/env python3
"""An independent re-implementation of the KITTI odometry devkit's segment metric
(evaluate_odometry.cpp: calcSequenceErrors and its summary), written from its definition in
docs/eval.md, for the cross-check of `suma eval` (evo_crosscheck.py runs it with the venv's numpy).

usage: devkit_reference.py GT.txt EST.txt   (KITTI pose files, equal lengths)

Prints JSON: {"double": {...}, "float32": {...}}, each with segments, t_err_percent and
r_err_deg_per_100m. "double" computes everything in float64; "float32" keeps the devkit's types:
distances, per-segment errors and their sums in single precision, 4x4 products and inverses in double,
the angle as acos(clamp(0.5 (trace - 1))).
"""
import json
import sys

import numpy as np

LENGTHS = (100, 200, 300, 400, 500, 600, 700, 800)
STEP = 10


def load(path):
    rows = np.loadtxt(path, dtype=np.float64).reshape(-1, 3, 4)
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :] = rows
    return poses


def distances(poses, real):
    dist = [real(0.0)]
    for i in range(1, len(poses)):
        d = [real(poses[i - 1][k, 3] - poses[i][k, 3]) for k in range(3)]
        dist.append(real(dist[-1] + np.sqrt(real(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))))
    return dist


def last_frame(dist, first, length, real):
    for i in range(first, len(dist)):
        if dist[i] > real(dist[first] + real(length)):
            return i
    return -1


def segment_errors(gt, est, real):
    dist = distances(gt, real)
    out = []
    for first in range(0, len(gt), STEP):
        for length in LENGTHS:
            last = last_frame(dist, first, length, real)
            if last == -1:
                continue
            delta_gt = np.linalg.inv(gt[first]) @ gt[last]
            delta_est = np.linalg.inv(est[first]) @ est[last]
            err = np.linalg.inv(delta_est) @ delta_gt
            a, b, c = (real(err[k, k]) for k in range(3))
            d = real(0.5 * (float(a + b + c) - 1.0))  # the devkit: float sum, double arithmetic
            r = real(np.arccos(max(min(d, real(1.0)), real(-1.0))))
            tx, ty, tz = (real(err[k, 3]) for k in range(3))
            t = real(np.sqrt(real(tx * tx + ty * ty + tz * tz)))
            out.append((real(r / real(length)), real(t / real(length))))
    return out


def summary(errors, real):
    r_sum, t_sum = real(0.0), real(0.0)
    for r, t in errors:
        r_sum = real(r_sum + r)
        t_sum = real(t_sum + t)
    n = len(errors)
    return {
        "segments": n,
        "t_err_percent": float(t_sum / n) * 100.0,
        "r_err_deg_per_100m": float(r_sum / n) * 180.0 / np.pi * 100.0,
    }


def main():
    gt, est = load(sys.argv[1]), load(sys.argv[2])
    if len(gt) != len(est):
        sys.exit(f"{len(gt)} ground-truth but {len(est)} estimated poses")
    result = {name: summary(segment_errors(gt, est, real), real)
              for name, real in (("double", np.float64), ("float32", np.float32))}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
