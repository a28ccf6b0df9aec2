"""Checks suma-view's perspective picture of a run against the run's poses.

Projects every pose of poses_kitti.txt with the camera of map_view.json (gluLookAt + gluPerspective,
written out here independently of the viewer) and asserts: the picture is not empty (a good share
of pixels differ from the background); near most projected poses there is a pixel of the
trajectory's colour; far from the trajectory that colour is (almost) absent, so the check cannot pass
on a picture that is red everywhere. Usage: check_picture.py RUN_DIR [PICTURE.png]: the camera is
the picture's .json beside it; a picture of map.las (its "map_file") is checked against the run's
UTM poses (poses_utm_tum.txt) less the camera's "origin".
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "support"))
from png_read import read_png  # noqa: E402

BACKGROUND = (250, 250, 250)


def is_trajectory(px):
    r, g, b = px[0], px[1], px[2]
    return r > 170 and g < 90 and b < 90  # kTrajectoryColour (230, 20, 20), status marks aside


def project(cam, p):
    eye, target = cam["eye"], cam["target"]
    f = [t - e for t, e in zip(target, eye)]
    n = math.sqrt(sum(v * v for v in f))
    f = [v / n for v in f]
    s = [f[1] * 1 - f[2] * 0, f[2] * 0 - f[0] * 1, 0.0]  # f x (0, 0, 1)
    n = math.sqrt(sum(v * v for v in s))
    s = [v / n for v in s]
    u = [s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]]
    d = [a - e for a, e in zip(p, eye)]
    depth = sum(a * b for a, b in zip(f, d))
    if depth <= 0:
        return None
    fy = 1.0 / math.tan(math.radians(cam["fov_deg"]) / 2)
    w, h = cam["width"], cam["height"]
    x = fy / (w / h) * sum(a * b for a, b in zip(s, d)) / depth
    y = fy * sum(a * b for a, b in zip(u, d)) / depth
    return (0.5 * (x + 1) * w, 0.5 * (1 - y) * h)


def main():
    run = sys.argv[1]
    picture = sys.argv[2] if len(sys.argv) > 2 else os.path.join(run, "map_view.png")
    cam = json.load(open(os.path.splitext(picture)[0] + ".json"))
    w, h, ch, rows = read_png(picture)
    assert (w, h) == (cam["width"], cam["height"]), "picture %dx%d, camera %dx%d" % (w, h, cam["width"], cam["height"])
    px = lambda x, y: rows[y][x * ch:x * ch + 3]  # noqa: E731
    drawn = sum(1 for y in range(0, h, 2) for x in range(0, w, 2) if tuple(px(x, y)) != BACKGROUND)
    share = drawn / ((h // 2) * (w // 2))
    print("non-background pixels: %.1f %%" % (100 * share))
    assert share > 0.05, "the picture is (nearly) empty"

    poses = []
    if cam.get("map_file", "map.ply") == "map.las":
        o = cam["origin"]
        for line in open(os.path.join(run, "poses_utm_tum.txt")):
            if line.startswith("#") or not line.strip():
                continue
            v = [float(t) for t in line.split()]
            poses.append((v[1] - o[0], v[2] - o[1], v[3] - o[2]))
        print("map.las: %d UTM poses less the origin %s" % (len(poses), o))
    else:
        for line in open(os.path.join(run, "poses_kitti.txt")):
            v = [float(t) for t in line.split()]
            poses.append((v[3], v[7], v[11]))
    pixels = [q for q in (project(cam, p) for p in poses) if q and 3 <= q[0] < w - 3 and 3 <= q[1] < h - 3]
    assert len(pixels) >= 0.9 * len(poses), "%d of %d poses project into the picture" % (len(pixels), len(poses))
    hits = 0
    for (x, y) in pixels:
        xi, yi = int(x), int(y)
        if any(is_trajectory(px(xi + dx, yi + dy)) for dx in range(-3, 4) for dy in range(-3, 4)):
            hits += 1
    print("poses with the trajectory colour within 3 px: %d of %d" % (hits, len(pixels)))
    assert hits >= 0.9 * len(pixels), "the trajectory is not where its poses project"

    far = red_far = 0
    for y in range(0, h, 3):
        for x in range(0, w, 3):
            if min((x - a) ** 2 + (y - b) ** 2 for a, b in pixels) < 30 ** 2:
                continue
            far += 1
            red_far += is_trajectory(px(x, y))
    print("trajectory colour far (> 30 px) from every pose: %d of %d pixels" % (red_far, far))
    assert far > 0 and red_far <= 0.001 * far, "the trajectory colour appears where no pose projects"
    print("picture-ok")


if __name__ == "__main__":
    main()
