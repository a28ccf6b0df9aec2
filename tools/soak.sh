#!/usr/bin/env bash
# soak.sh: the long soak of the LCM deployment (issue 18; docs/reliability.md, "Long soak").
# Simulates a drive, runs `suma graph`, `suma odometry --lossless` and `suma driver --lossless` over
# udpm inside a private network namespace, samples every process (resident memory, open file
# descriptors, threads: from /proc and from the status_t each process sends) and the odometry's spill
# file over the run, and prints a verdict per criterion. A benchmark-style command, not a test.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: tools/soak.sh [options]

Runs the deployment (graph, odometry --lossless, driver --lossless) on one simulated drive and
judges the run by the soak criteria of issue 18 (docs/reliability.md, "Long soak"):
  rss      the driver's and the odometry's resident memory flat over the second half of the drive
           (by scans the odometry processed): a least-squares line through it moves by at most 5 %
           of its mean over the half, and the last quarter's mean is within 5 % of the third's
           (--rss-tolerance); the odometry also without lavapipe's surfel-map memory (capacity x
           96 bytes of surfels, resident as the map first fills it, from /proc/PID/smaps; and the
           claims, 8 bytes per slot up to the slots' high-water mark), and its per-scan rss_mib of
           stats.csv
  heap     what malloc holds (status_t heap_in_use_kib, mallinfo2), judged as rss: a leak grows it,
           fragmentation and the first touch of a big block do not
  fds      open file descriptors of each process: the lowest count of the drive's last quarter is
           not above the lowest of its third quarter (a descriptor held for a moment is no leak, a
           leak raises the floor); the odometry's spill file, one descriptor from the first spill
           on, not counted; from /proc and from status_t
  threads  the same for threads
  spill    the odometry's spill file: its size on disk (the unlinked suma-spill-* file, through
           /proc/PID/fd) lies between the spill_file_bytes the odometry reported before and after
           the sample (less 64 KiB: stdio's buffer reaches the file later), the file is the spilled
           payload plus its free list, and at no status of the drive is it larger than the most
           ever spilled at once (spilled_peak_bytes; --spill-slack-mib M allows M MiB, default 0)
  rss (graph) the pose graph holds every pose: its RSS and heap are judged per pose held, a line
           against the status's pose count over the second half at most --graph-bytes-per-pose
           (default 8192), the rest flat as rss
The exit status is 0 when every verdict is PASS, 1 when one FAILs, 2 on a usage error.

drives:
  --drive kitti00       the real KITTI 00 trajectory (4,541 scans, loops) through the simulated city
                        (poses from ../shared/data/kitti_odometry_poses_00-10.tar.xz or SUMA_DATA_DIR)
  --drive vehicles      the revisit route, 5,000 scans, --moving-vehicles 20 (loops: most streets twice)
  --drive block         the block route (a short check of the machinery; use with --scans)
  --sim-dir DIR         a suma sim output directory to use (simulated once, kept: DIR/.soak-done)
  --scans N             publish at most N scans (default: the whole drive)
  --sim-scans N         simulate N scans (default: the drive's own count, at least --scans)

deployment:
  --out DIR             outputs (default build/soak/DRIVE): samples.csv, status.lcmlog, the processes'
                        logs, run/ (the odometry's outputs), verdict.txt
  --suma BIN            the suma binary (default build/bin/suma)
  --sensor S            the simulated and configured sensor (default kitti_hdl64)
  --capacity N          map.capacity (default 2750000: the most lavapipe holds)
  --host-memory-mib M   map.host_memory_mib (default 48): small enough that a long drive spills
  --active-area-m R     map.active_area_radius_m (default: the configuration's, 150 m)
  --offload-every N     map.offload_every_scans (default: the configuration's, 50)
  --no-loops            loop closure off (no graph process)
  --gnss-factors MODE   the odometry's --gnss-factors (default auto: the post-run step; the
                        memory verdicts, decision 102, were set without online GNSS factors in the
                        graph; online adds the fixes and their priors to it: docs/reliability.md)
  --interval S          sampling period, seconds (default 5)
  --window N            the driver's --window (default 4)
  --status-period S     every process's --status-period (default 1 s)
  --no-netns            do not enter a private network namespace (needs a multicast route)
  --url URL             LCM URL (default udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304)
  --analyse DIR         only judge an earlier soak's outputs again
  --rss-tolerance F     relative RSS band of the second half (default 0.05)
  -h, --help            this text

Runs long: KITTI 00 takes hours on 2 lavapipe cores; run it under nice (nice -n 10 tools/soak.sh ...).
Needs root for the network namespace (unshare -n) and lcm-logger (liblcm-bin).
EOF
}

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
self=$root/tools/soak.sh
drive="" sim_dir="" scans=0 sim_scans=0 out="" suma="" sensor=kitti_hdl64 capacity=2750000
host_mib=48 active_m="" offload_every="" status_period=1 loops=1 interval=5 window=4 netns=1 analyse="" rss_tol=0.05
spill_slack_mib=0 graph_bpp=8192 gnss_factors=auto
url="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
inside=0
args=("$@")
while [ $# -gt 0 ]; do
  case "$1" in
    -h | --help) usage; exit 0 ;;
    --drive) drive=$2; shift ;;
    --sim-dir) sim_dir=$2; shift ;;
    --scans) scans=$2; shift ;;
    --sim-scans) sim_scans=$2; shift ;;
    --out) out=$2; shift ;;
    --suma) suma=$2; shift ;;
    --sensor) sensor=$2; shift ;;
    --capacity) capacity=$2; shift ;;
    --host-memory-mib) host_mib=$2; shift ;;
    --active-area-m) active_m=$2; shift ;;
    --offload-every) offload_every=$2; shift ;;
    --status-period) status_period=$2; shift ;;
    --no-loops) loops=0 ;;
    --gnss-factors) gnss_factors=$2; shift ;;
    --interval) interval=$2; shift ;;
    --window) window=$2; shift ;;
    --no-netns) netns=0 ;;
    --url) url=$2; shift ;;
    --analyse) analyse=$2; shift ;;
    --rss-tolerance) rss_tol=$2; shift ;;
    --spill-slack-mib) spill_slack_mib=$2; shift ;;
    --graph-bytes-per-pose) graph_bpp=$2; shift ;;
    --inside-netns) inside=1 ;;
    *) echo "soak: unknown option '$1' (tools/soak.sh --help)" >&2; exit 2 ;;
  esac
  shift
done

judge() {  # judge DIR: the verdicts from samples.csv, status.lcmlog and run/stats.csv
  python3 - "$1" "$rss_tol" "$spill_slack_mib" "$graph_bpp" <<'PY'
import csv, json, os, struct, sys

out, rss_tol, slack_mib, graph_bpp = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])

def read_status_log(path):
    """status_t messages of an lcm-logger file (LCM log format; status_t as lcm-gen encodes it)."""
    msgs = []
    if not os.path.exists(path):
        return msgs
    data = open(path, "rb").read()
    i = 0
    while i + 28 <= len(data):
        sync, _, ts, clen, dlen = struct.unpack_from(">IqqII", data, i)
        if sync != 0xEDA1DA01:
            raise SystemExit(f"soak: {path}: bad sync word at byte {i}")
        i += 28
        chan = data[i:i + clen].decode(); i += clen
        buf = data[i:i + dlen]; i += dlen
        if chan != "SUMA_STATUS" or len(buf) < 8:
            continue
        p = 8  # fingerprint
        def take(fmt):
            nonlocal p
            v = struct.unpack_from(fmt, buf, p); p += struct.calcsize(fmt); return v[0]
        def string():
            nonlocal p
            n = take(">i"); s = buf[p:p + n - 1].decode(errors="replace"); p += n; return s
        try:
            m = {"log_utime": ts, "utime": take(">q"), "process": string(), "pid": take(">i"),
                 "revision": take(">q"), "lag_s": take(">d"), "queue_depth": take(">i")}
            n = take(">i")
            names = [string() for _ in range(n)]
            values = [take(">q") for _ in range(n)]
            m["counters"] = dict(zip(names, values))
            m["last_error"] = string()
        except struct.error:
            continue  # a cut-off last record
        msgs.append(m)
    return msgs

samples = list(csv.DictReader(open(os.path.join(out, "samples.csv"))))
for s in samples:
    s.setdefault("spill_t_s", s["t_s"])  # samples of the first versions of this script
    s.setdefault("map_rss_kib", -1)
    for k in ("t_s", "rss_kib", "fds", "threads", "spill_disk_bytes", "spill_t_s", "map_rss_kib", "scans_done"):
        s[k] = float(s[k])
    # The odometry's spill file is one descriptor, opened at the first spill: not a leak.
    s["fds_counted"] = s["fds"] - (1 if s["spill_disk_bytes"] >= 0 else 0)
status = read_status_log(os.path.join(out, "status.lcmlog"))
# smaps.csv (t_s, map_rss_kib, rss_kib): the map's mapping sampled beside a run whose samples lack it
side = os.path.join(out, "smaps.csv")
if os.path.exists(side):
    side_rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(side))]
    for s in samples:
        if s["process"] == "odometry" and s["map_rss_kib"] < 0 and side_rows:
            near = min(side_rows, key=lambda r: abs(r["t_s"] - s["t_s"]))
            if abs(near["t_s"] - s["t_s"]) <= 6:
                s["map_rss_kib"] = near["map_rss_kib"]
                s["rss_kib_side"] = near["rss_kib"]
meta = json.load(open(os.path.join(out, "soak.json")))
stats_path = os.path.join(out, "run", "stats.csv")
if not os.path.exists(stats_path):
    stats_path += ".tmp"
stats = list(csv.DictReader(open(stats_path))) if os.path.exists(stats_path) else []
n = len(stats)
half = n // 2
verdicts, lines = [], []

def verdict(name, ok, text):
    verdicts.append(ok)
    lines.append(f"{name:8s} {'PASS' if ok else 'FAIL'}  {text}")
    return ok

lines.append(f"soak {meta['drive']}: {n} scans processed of {meta['scans_published'] or '?'} published, "
             f"{len(samples)} /proc samples, {len(status)} status messages, "
             f"{meta.get('wall_s', 0):.0f} s")
if n < 4:
    verdict("run", False, f"only {n} scans processed: nothing to judge")
else:
    # The second half: the odometry between scan n/2 and its last scan (its export not included).
    end_t = max((s["t_s"] for s in samples if s["process"] == "odometry" and s["scans_done"] < n),
                default=0.0)
    mid_t = min((s["t_s"] for s in samples if s["process"] == "odometry" and s["scans_done"] >= half),
                default=end_t)
    q3_t = min((s["t_s"] for s in samples if s["process"] == "odometry" and s["scans_done"] >= (3 * n) // 4),
               default=end_t)
    # The first half starts when the odometry has processed its first scan (every process up).
    start_t = min((s["t_s"] for s in samples if s["process"] == "odometry" and s["scans_done"] >= 1),
                  default=0.0)
    procs = sorted({s["process"] for s in samples})
    # rss: /proc samples per process, and stats.csv's rss_mib per scan. Flat: a least-squares
    # line through the second half rises (or falls) by at most rss_tol of its mean over the half,
    # and the mean of the last quarter is within rss_tol of the third quarter's; the range (a few
    # 2 MB scans in flight move the driver by +-5 %) is shown, not judged.
    def line(xs, ys):
        mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
        sxx = sum((x - mx) ** 2 for x in xs)
        return (sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0), my
    def flat(xs, ys, label, unit_div):
        k = len(xs) // 2
        if len(xs) < 4:
            verdict("rss", False, f"{label}: {len(xs)} values in the second half: too few")
            return
        slope, mean = line(xs, ys)
        rise = slope * (xs[-1] - xs[0]) / mean
        q3m, q4m = sum(ys[:k]) / k, sum(ys[k:]) / (len(ys) - k)
        verdict("rss", abs(rise) <= rss_tol and abs(q4m / q3m - 1) <= rss_tol,
                f"{label}: second half {min(ys) / unit_div:.1f} .. {max(ys) / unit_div:.1f} MiB, mean "
                f"{mean / unit_div:.1f}; its line {rise * 100:+.2f} % over the half, last quarter "
                f"{(q4m / q3m - 1) * 100:+.2f} % against the third (limit {rss_tol * 100:.0f} %), "
                f"{len(ys)} values")
    for p in procs:
        sec = [s for s in samples if s["process"] == p and mid_t <= s["t_s"] <= end_t]
        flat([s["t_s"] for s in sec], [s["rss_kib"] for s in sec], p, 1024.0)
        if p == "graph":  # judged per pose held, below: shown, not judged (decision 102)
            verdicts.pop()
            lines[-1] = "info     " + lines[-1][14:]
    # The graph holds every pose and edge of the drive (the pose graph is the whole trajectory), so
    # its memory grows with the poses by design: judged as bytes per pose held, a line through RSS
    # (and heap in use) against the status's pose count over the second half, at most
    # graph_bytes_per_pose, and what is left once that share is taken out flat as RSS is judged.
    def per_pose(p, key, name, label):
        ms = [m for m in status if m["process"] == p and m["counters"].get(key, -1) >= 0 and
              "poses" in m["counters"] and mid_t * 1e6 <= m["log_utime"] - meta["start_utime"] <= end_t * 1e6]
        if len(ms) < 4:
            verdict(name, False, f"{p} {label}: {len(ms)} status messages with poses in the second half: too few")
            return
        xs = [float(m["counters"]["poses"]) for m in ms]
        ys = [m["counters"][key] * 1024.0 for m in ms]
        ts = [m["log_utime"] * 1e-6 for m in ms]
        slope, mean = line(xs, ys)
        rest = [y - slope * x for x, y in zip(xs, ys)]
        k = len(rest) // 2
        rslope, rmean = line(ts, rest)
        rise = rslope * (ts[-1] - ts[0]) / mean
        q = (sum(rest[k:]) / (len(rest) - k) - sum(rest[:k]) / k) / mean
        verdict(name, slope <= graph_bpp and abs(rise) <= rss_tol and abs(q) <= rss_tol,
                f"{p} {label} per pose held: {slope:.0f} bytes per pose over the second half (poses "
                f"{xs[0]:.0f} .. {xs[-1]:.0f}, {min(ys) / 2**20:.1f} .. {max(ys) / 2**20:.1f} MiB; limit "
                f"{graph_bpp:.0f}); the rest: its line {rise * 100:+.2f} % over the half, last quarter "
                f"{q * 100:+.2f} % against the third (limit {rss_tol * 100:.0f} %), {len(ms)} values")
    if "graph" in procs:
        per_pose("graph", "rss_kib", "rss", "RSS (status rss_kib)")
        per_pose("graph", "heap_in_use_kib", "heap", "heap in use (malloc)")
    # The odometry without the map's mapping (what a leak would grow; the mapping is a fixed
    # allocation of capacity x 96 bytes whose pages count once touched): rss - map_rss of the same
    # moment (the side sampler's own rss where its map_rss came from there).
    # The update's claims buffer (8 bytes per slot, capacity x 8, its own allocation but merged by
    # the kernel with neighbours into mappings of no fixed size) is filled up to the slots in use
    # before every update, so its resident part is the slots' high-water mark x 8 bytes: taken out
    # as that (decision 101), from stats.csv's slots in use up to the sample's scan.
    slots_hw, top = [], 0
    for r in stats:
        top = max(top, int(r["surfels"]))
        slots_hw.append(top)
    def claims_kib(s):
        k = int(s["scans_done"])
        return slots_hw[min(k, n) - 1] * 8 / 1024.0 if k >= 1 else 0.0
    net = [s for s in samples if s["process"] == "odometry" and mid_t <= s["t_s"] <= end_t and s["map_rss_kib"] >= 0]
    if len(net) >= 4:
        flat([s["t_s"] for s in net],
             [s.get("rss_kib_side", s["rss_kib"]) - s["map_rss_kib"] - claims_kib(s) for s in net],
             "odometry without the surfel map's mappings", 1024.0)
        lines[-1] = lines[-1].replace("second half", f"map mapping resident {min(s['map_rss_kib'] for s in net) / 1024:.1f} .. "
                                      f"{max(s['map_rss_kib'] for s in net) / 1024:.1f} MiB, claims "
                                      f"{min(claims_kib(s) for s in net) / 1024:.1f} .. {max(claims_kib(s) for s in net) / 1024:.1f} MiB; "
                                      "the rest: second half", 1)
    else:
        lines.append(f"rss      ----  odometry without the surfel map's mappings: {len(net)} map_rss samples "
                     "in the second half (no mapping of capacity x 96 bytes: not lavapipe?)")
    # What malloc holds (status_t heap_in_use_kib: mallinfo2), which a leak grows and which
    # fragmentation and first touches do not: judged like RSS where the processes send it.
    for p in (q for q in procs if q != "graph"):  # the graph's: per pose held, above
        hs = [m for m in status if m["process"] == p and m["counters"].get("heap_in_use_kib", -1) >= 0 and
              mid_t * 1e6 <= m["log_utime"] - meta["start_utime"] <= end_t * 1e6]
        if hs:
            flat([m["log_utime"] * 1e-6 for m in hs], [m["counters"]["heap_in_use_kib"] for m in hs],
                 f"{p} heap in use (malloc)", 1024.0)
            lines[-1] = "heap    " + lines[-1][8:]
    flat(list(range(half, n)), [float(r["rss_mib"]) for r in stats[half:]],
         f"odometry stats.csv rss_mib, scans {half}..{n - 1} (peak of the drive "
         f"{max(float(r['rss_mib']) for r in stats):.1f} MiB)", 1.0)
    # What the odometry's RSS follows: lavapipe's device memory is host memory, touched as the GPU
    # map first fills it, so RSS rises with the most surfels ever on the GPU (a fixed allocation's
    # first touch, not a leak). A line through rss_mib against that high-water mark, and what is
    # left of RSS over the second half once it is taken out (information, not a verdict).
    hw, top = [], 0
    for r in stats:
        top = max(top, int(r["surfels"]))
        hw.append(top)
    rss = [float(r["rss_mib"]) for r in stats]
    mx, my = sum(hw) / n, sum(rss) / n
    sxx = sum((x - mx) ** 2 for x in hw)
    slope = sum((x - mx) * (y - my) for x, y in zip(hw, rss)) / sxx if sxx > 0 else 0.0
    rest = [y - slope * x for x, y in zip(hw[half:], rss[half:])]
    lines.append(f"info     odometry: GPU surfels high-water mark {hw[half - 1]:,} at scan {half - 1}, "
                 f"{hw[-1]:,} at the end; RSS follows it at {slope * 2**20:.0f} bytes per surfel; "
                 f"without it the second half spans {min(rest):.1f} .. {max(rest):.1f} MiB "
                 f"({(max(rest) - min(rest)) / min(rss[half:]) * 100:.2f} % of its lowest RSS)")
    # fds, threads: /proc and status_t
    def spill_open(m):
        return 1 if m["counters"].get("spill_file_bytes", 0) > 0 else 0
    for key, counter in (("fds_counted", "open_fds"), ("threads", "threads")):
        for p in procs:
            name = "fds" if key == "fds_counted" else key
            first = [s[key] for s in samples if s["process"] == p and start_t <= s["t_s"] < mid_t]
            second = [s[key] for s in samples if s["process"] == p and mid_t <= s["t_s"] <= end_t]
            adj = (lambda m: spill_open(m)) if counter == "open_fds" else (lambda m: 0)
            st1 = [m["counters"].get(counter, -1) - adj(m) for m in status
                   if m["process"] == p and
                   start_t * 1e6 <= m["log_utime"] - meta["start_utime"] < mid_t * 1e6]
            st2 = [m["counters"].get(counter, -1) - adj(m) for m in status if m["process"] == p and
                   mid_t * 1e6 <= m["log_utime"] - meta["start_utime"] <= end_t * 1e6]
            if not first or not second:
                verdict(name, False, f"{p}: too few samples ({len(first)} / {len(second)})")
                continue
            # A leak raises the floor: the lowest count of the last quarter of the drive is not
            # above the lowest of the third (a descriptor or thread held for a moment, a file the
            # prefetcher reads, is no leak; a pool started once in the first half is none either).
            q3 = [s[key] for s in samples if s["process"] == p and mid_t <= s["t_s"] < q3_t]
            q4 = [s[key] for s in samples if s["process"] == p and q3_t <= s["t_s"] <= end_t]
            sq3 = [m["counters"].get(counter, -1) - adj(m) for m in status if m["process"] == p and
                   mid_t * 1e6 <= m["log_utime"] - meta["start_utime"] < q3_t * 1e6]
            sq4 = [m["counters"].get(counter, -1) - adj(m) for m in status if m["process"] == p and
                   q3_t * 1e6 <= m["log_utime"] - meta["start_utime"] <= end_t * 1e6]
            ok = bool(q3) and bool(q4) and min(q4) <= min(q3)
            text = (f"{p}: /proc first half {min(first):.0f}..{max(first):.0f}, second half "
                    f"{min(second):.0f}..{max(second):.0f} (lowest of the third quarter "
                    f"{min(q3, default=-1):.0f}, of the last {min(q4, default=-1):.0f})")
            if sq3 and sq4:
                ok = ok and min(sq4) <= min(sq3) and min(sq3) >= 0
                text += (f"; status_t {counter} {min(st1, default=-1)}..{max(st1, default=-1)} / "
                         f"{min(st2)}..{max(st2)} (lowest {min(sq3)} / {min(sq4)})")
            elif st2:
                ok = False
                text += f"; status_t {counter} too few in the second half ({len(sq3)} / {len(sq4)})"
            else:
                ok = False
                text += f"; no status_t {counter} counter (a suma without it?)"
            verdict(name, ok, text)
    # spill: the file on disk against what the odometry says it spilled
    odo = [m for m in status if m["process"] == "odometry" and "spill_file_bytes" in m["counters"]]
    disk = [s for s in samples if s["process"] == "odometry" and s["spill_disk_bytes"] >= 0]
    if not odo:
        verdict("spill", False, "no spill counters in the odometry's status")
    else:
        last = odo[-1]["counters"]
        f, sp, peak, free = (last[k] for k in ("spill_file_bytes", "spilled_bytes", "spilled_peak_bytes",
                                               "spill_free_bytes"))
        ok_acc = all(m["counters"]["spill_file_bytes"] == m["counters"]["spilled_bytes"] +
                     m["counters"]["spill_free_bytes"] for m in odo)
        # Beyond the most spilled at once (the store's own high-water mark, exact): the file grows
        # only when its free list is empty (decision 98), so never; judged at every status of the
        # drive, with --spill-slack-mib (default 0) allowed.
        over = lambda m: m["counters"]["spill_file_bytes"] - m["counters"]["spilled_peak_bytes"]
        worst_all = max(odo, key=over)
        worst = over(worst_all)
        ok_bound = worst <= slack_mib * 2**20
        # The size on disk against the reported one: between the status before the sample and
        # the later of the two after its stat (the file only grows), less what stdio holds: the
        # spill goes through a FILE*, whose buffer (st_blksize, 4 KiB here) reaches the file
        # later (measured: 2,080 bytes behind); 64 KiB allowed.
        mism = 0
        for s in disk:
            t0, t1 = (meta["start_utime"] + s[k] * 1e6 for k in ("t_s", "spill_t_s"))
            before = [m for m in odo if m["log_utime"] <= t0]
            after = [m for m in odo if m["log_utime"] >= t1][:2]
            if not after:
                continue  # after the last status: nothing to compare with
            lo = before[-1]["counters"]["spill_file_bytes"] if before else 0
            hi = max(m["counters"]["spill_file_bytes"] for m in after)
            if not lo - 65536 <= s["spill_disk_bytes"] <= hi:
                mism += 1
        disk_max = max((s["spill_disk_bytes"] for s in disk), default=-1)
        verdict("spill", ok_acc and ok_bound and (disk_max == -1 and peak == 0 or disk_max >= 0 and mism == 0),
                f"file {f / 2**20:.1f} MiB = spilled {sp / 2**20:.1f} + free {free / 2**20:.1f} MiB at the "
                f"end ({'every' if ok_acc else 'NOT every'} status); most spilled at once {peak / 2**20:.1f} "
                f"MiB; file beyond it over the drive: at most {max(worst, 0) / 2**20:.2f} MiB "
                f"(limit {slack_mib:g}; at scan "
                f"{worst_all['counters'].get('scans_processed', '?')}: file "
                f"{worst_all['counters']['spill_file_bytes'] / 2**20:.1f}, free "
                f"{worst_all['counters']['spill_free_bytes'] / 2**20:.1f} MiB); on disk up to {max(disk_max, 0) / 2**20:.1f} MiB, {len(disk)} samples, "
                f"{mism} not equal to the reported size")
    # nothing lost on a lossless run
    if status:
        oc = [m for m in status if m["process"] == "odometry"]
        if oc:
            c = oc[-1]["counters"]
            lost = c.get("scans_lost", 0) + c.get("scans_dropped", 0)
            verdict("lossless", lost == 0 and n == meta["scans_published"],
                    f"{n} processed of {meta['scans_published']} published, lost + dropped {lost}, "
                    f"resent by the driver {meta.get('scans_resent', '?')}")
print("\n".join(lines))
open(os.path.join(out, "verdict.txt"), "w").write("\n".join(lines) + "\n")
sys.exit(0 if all(verdicts) else 1)
PY
}

if [ -n "$analyse" ]; then
  judge "$analyse"
  exit $?
fi

[ -n "$drive" ] || [ -n "$sim_dir" ] || { echo "soak: --drive or --sim-dir is required (tools/soak.sh --help)" >&2; exit 2; }
build=${SUMA_BUILD_DIR:-$root/build}
suma=${suma:-$build/bin/suma}
[ -x "$suma" ] || { echo "soak: $suma not built (tools/suma setup, or --suma BIN)" >&2; exit 2; }
suma=$(readlink -f "$suma")
name=${drive:-$(basename "$sim_dir")}
out=${out:-$build/soak/$name}
mkdir -p "$out"
out=$(readlink -f "$out")

if [ "$netns" = 1 ] && [ "$inside" = 0 ]; then
  [ "$(id -u)" = 0 ] || { echo "soak: a private network namespace needs root (or --no-netns)" >&2; exit 2; }
  exec unshare -n -- "$self" "${args[@]}" --inside-netns
fi
if [ "$inside" = 1 ]; then
  ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo
fi
command -v lcm-logger > /dev/null || { echo "soak: lcm-logger not found (apt-get install liblcm-bin)" >&2; exit 2; }

# The drive.
if [ -z "$sim_dir" ]; then
  sim_dir=$out/sim
fi
sim_dir=$(readlink -f "$sim_dir" 2> /dev/null || echo "$sim_dir")
if [ ! -f "$sim_dir/.soak-done" ]; then
  sim_args=(--sensor "$sensor")
  case "$drive" in
    kitti00)
      data=${SUMA_DATA_DIR:-$root/../shared/data}
      mkdir -p "$out/kitti"
      tar -xJf "$data/kitti_odometry_poses_00-10.tar.xz" -C "$out/kitti" --wildcards '*/00.txt'
      sim_args+=(--route "$(find "$out/kitti" -name 00.txt | head -1)") ;;
    vehicles) sim_args+=(--route revisit --moving-vehicles 20); [ "$sim_scans" -gt 0 ] || sim_scans=5000 ;;
    block) sim_args+=(--route block) ;;
    *) echo "soak: unknown drive '$drive' (kitti00, vehicles, block)" >&2; exit 2 ;;
  esac
  [ "$sim_scans" -ge "$scans" ] || sim_scans=$scans
  [ "$sim_scans" -gt 0 ] && sim_args+=(--scans "$sim_scans")
  echo "soak: simulating: suma sim --out $sim_dir ${sim_args[*]}"
  "$suma" sim --out "$sim_dir" "${sim_args[@]}" > "$out/sim.log" 2>&1 ||
    { tail -5 "$out/sim.log"; echo "soak: the simulation failed ($out/sim.log)" >&2; exit 1; }
  touch "$sim_dir/.soak-done"
fi
seq_dir=$sim_dir/sequences/00
total=$(wc -l < "$seq_dir/times.txt")
[ "$scans" -gt 0 ] && [ "$scans" -lt "$total" ] && total=$scans

# The deployment.
rm -rf "$out/run" "$out/tmp" "$out"/*.log "$out/samples.csv" "$out/status.lcmlog" "$out/graph.journal"
mkdir -p "$out/tmp"
printf 'map:\n  capacity: %s\n  host_memory_mib: %s\n' "$capacity" "$host_mib" > "$out/soak.yaml"
[ -n "$active_m" ] && printf '  active_area_radius_m: %s\n' "$active_m" >> "$out/soak.yaml"
[ -n "$offload_every" ] && printf '  offload_every_scans: %s\n' "$offload_every" >> "$out/soak.yaml"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
}
trap cleanup EXIT
start_utime=$(date +%s%6N)
lcm-logger -c SUMA_STATUS --lcm-url="$url" -f "$out/status.lcmlog" > "$out/logger.log" 2>&1 &
logger_pid=$!
pids+=("$logger_pid")
sleep 0.5
kill -0 "$logger_pid" 2> /dev/null || { cat "$out/logger.log" >&2; echo "soak: lcm-logger did not start" >&2; exit 1; }
graph_pid=""
loop_args=(--no-loops)
if [ "$loops" = 1 ]; then
  "$suma" graph --journal "$out/graph.journal" --lcm "$url" --status-period "$status_period" > "$out/graph.log" 2>&1 &
  graph_pid=$!
  pids+=("$graph_pid")
  loop_args=()
fi
TMPDIR=$out/tmp "$suma" odometry --lossless --lcm "$url" --out "$out/run" --sensor "$sensor" --status-period "$status_period" \
  --config "$out/soak.yaml" --gnss-factors "$gnss_factors" "${loop_args[@]}" > "$out/odometry.log" 2>&1 &
odo_pid=$!
pids+=("$odo_pid")
"$suma" driver "$seq_dir" --lossless --window "$window" --status-period "$status_period" --lcm "$url" --max-scans "$total" \
  > "$out/driver.log" 2>&1 &
drv_pid=$!
pids+=("$drv_pid")
cat > "$out/soak.json" <<EOF
{"drive": "${drive:-$sim_dir}", "sim_dir": "$sim_dir", "scans_published": $total, "sensor": "$sensor",
 "capacity": $capacity, "host_memory_mib": $host_mib, "loops": $loops, "url": "$url",
 "start_utime": $start_utime, "suma": "$suma", "interval_s": $interval, "window": $window,
 "pids": {"driver": $drv_pid, "odometry": $odo_pid, "graph": ${graph_pid:-0}}}
EOF
echo "soak: $total scans of $seq_dir; driver $drv_pid, odometry $odo_pid, graph ${graph_pid:-none}; samples every ${interval} s in $out/samples.csv"

# The resident KiB of the surfel map's mapping in /proc/PID/smaps: on lavapipe the map's two 48-byte
# surfel buffers are one anonymous mapping of capacity x 96 bytes (+- 2 MiB), touched as the map
# first fills it; -1 when there is none of that size.
maprss_awk='
function hex(s,   i, v) { v = 0; s = tolower(s); for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1; return v }
/^[0-9a-f]+-[0-9a-f]+ / { split($1, a, "-"); size = hex(a[2]) - hex(a[1]); cand = NF == 5 && size >= want - 2097152 && size <= want + 2097152; next }
/^Rss:/ { if (cand) { found += $2; n++ } cand = 0 }
END { print (n ? found : -1) }'

sample() {  # sample T NAME PID
  local t=$1 name=$2 pid=$3 rss threads fds spill=-1 spill_t=-1 maprss=-1 done=-1 f link
  [ -d "/proc/$pid" ] || return 0
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2> /dev/null) || return 0
  threads=$(awk '/^Threads:/ {print $2}' "/proc/$pid/status" 2> /dev/null) || return 0
  fds=$(ls "/proc/$pid/fd" 2> /dev/null | wc -l) || return 0
  [ -n "$rss" ] || return 0
  if [ "$name" = odometry ]; then
    for f in /proc/"$pid"/fd/*; do
      link=$(readlink "$f" 2> /dev/null) || continue
      case "$link" in
        "$out/tmp/suma-spill-"*) spill=$(stat -L -c %s "$f" 2> /dev/null || echo -1) ;;
      esac
    done
    spill_t=$(awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN {printf "%.3f", a - b}')
    maprss=$(awk -v want=$((capacity * 96)) "$maprss_awk" "/proc/$pid/smaps" 2> /dev/null || echo -1)
    # The odometry renames stats.csv.tmp to stats.csv when it ends: either may vanish between the
    # test and the read, so a failed read leaves -1 and the next name is tried.
    for f in "$out/run/stats.csv.tmp" "$out/run/stats.csv"; do
      link=$(wc -l < "$f" 2> /dev/null) || continue
      done=$((link - 1))
      break
    done
  fi
  echo "$t,$name,$pid,$rss,$fds,$threads,$spill,$spill_t,$maprss,$done" >> "$out/samples.csv"
}

echo "t_s,process,pid,rss_kib,fds,threads,spill_disk_bytes,spill_t_s,map_rss_kib,scans_done" > "$out/samples.csv"
t0=$(awk -v u="$start_utime" 'BEGIN {printf "%.6f", u / 1e6}')  # samples' t_s: from start_utime
last_report=0
drv_rc=""  # set when the driver has ended
while kill -0 "$odo_pid" 2> /dev/null; do
  if [ -z "$drv_rc" ] && ! kill -0 "$drv_pid" 2> /dev/null; then
    drv_rc=0
    wait "$drv_pid" || drv_rc=$?
    if [ "$drv_rc" != 0 ]; then  # the odometry would wait for scans that never come
      echo "soak: the driver exited $drv_rc ($out/driver.log): stopping the odometry" >&2
      kill -TERM "$odo_pid" 2> /dev/null || true
    fi
  fi
  t=$(awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN {printf "%.2f", a - b}')
  sample "$t" driver "$drv_pid"
  sample "$t" odometry "$odo_pid"
  [ -n "$graph_pid" ] && sample "$t" graph "$graph_pid"
  now=${t%.*}
  if [ $((now - last_report)) -ge 300 ]; then
    last_report=$now
    echo "soak: ${now} s, $(tail -n 3 "$out/samples.csv" | awk -F, '$2 == "odometry" {print $10 " scans, odometry RSS " int($4 / 1024) " MiB, " $5 " fds, " $6 " threads, spill " int($7 / 1048576) " MiB"}')"
  fi
  sleep "$interval"
done
odo_rc=0
wait "$odo_pid" || odo_rc=$?
if [ -z "$drv_rc" ]; then
  drv_rc=0
  wait "$drv_pid" || drv_rc=$?
fi
if [ -n "$graph_pid" ]; then
  kill -TERM "$graph_pid" 2> /dev/null || true
  wait "$graph_pid" || true
fi
sleep 1
kill -INT "$logger_pid" 2> /dev/null || true
wait "$logger_pid" 2> /dev/null || true
pids=()
wall=$(awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN {printf "%.1f", a - b}')
resent=$(sed -n 's/.*scans published (\([0-9]*\) resent.*/\1/p' "$out/driver.log" | tail -1)
python3 - "$out/soak.json" "$wall" "$odo_rc" "$drv_rc" "${resent:-0}" <<'PY'
import json, sys
p = sys.argv[1]
m = json.load(open(p))
m.update(wall_s=float(sys.argv[2]), odometry_exit=int(sys.argv[3]), driver_exit=int(sys.argv[4]),
         scans_resent=sys.argv[5])
json.dump(m, open(p, "w"), indent=1)
PY
[ "$odo_rc" = 0 ] || echo "soak: the odometry exited $odo_rc ($out/odometry.log)" >&2
[ "$drv_rc" = 0 ] || echo "soak: the driver exited $drv_rc ($out/driver.log)" >&2
rc=0
judge "$out" || rc=1
[ "$odo_rc" = 0 ] && [ "$drv_rc" = 0 ] || rc=1
exit $rc
