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
  rss      every process's resident memory over the second half of the drive (by scans the odometry
           processed) within 5 % of its lowest value there (--rss-tolerance); the odometry's per-scan
           rss_mib of stats.csv too
  fds      open file descriptors of each process: no new high in the second half (the highest count
           of the second half is not above the first half's), from /proc and from status_t
  threads  the same for threads
  spill    the odometry's spill file: its size on disk (the unlinked suma-spill-* file, through
           /proc/PID/fd) equals the spill_file_bytes the odometry reports, the file is the spilled
           payload plus its free list, and it never grows beyond 105 % of the most ever spilled at
           once (spilled_peak_bytes) plus one largest group (--spill-slack-mib, default 4)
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
  --no-loops            loop closure off (no graph process)
  --interval S          sampling period, seconds (default 5)
  --window N            the driver's --window (default 4)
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
host_mib=48 loops=1 interval=5 window=4 netns=1 analyse="" rss_tol=0.05 spill_slack_mib=4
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
    --no-loops) loops=0 ;;
    --interval) interval=$2; shift ;;
    --window) window=$2; shift ;;
    --no-netns) netns=0 ;;
    --url) url=$2; shift ;;
    --analyse) analyse=$2; shift ;;
    --rss-tolerance) rss_tol=$2; shift ;;
    --spill-slack-mib) spill_slack_mib=$2; shift ;;
    --inside-netns) inside=1 ;;
    *) echo "soak: unknown option '$1' (tools/soak.sh --help)" >&2; exit 2 ;;
  esac
  shift
done

judge() {  # judge DIR: the verdicts from samples.csv, status.lcmlog and run/stats.csv
  python3 - "$1" "$rss_tol" "$spill_slack_mib" <<'PY'
import csv, json, os, struct, sys

out, rss_tol, slack_mib = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])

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
    for k in ("t_s", "rss_kib", "fds", "threads", "spill_disk_bytes", "scans_done"):
        s[k] = float(s[k])
status = read_status_log(os.path.join(out, "status.lcmlog"))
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
    procs = sorted({s["process"] for s in samples})
    # rss: /proc samples per process, and stats.csv's rss_mib per scan
    for p in procs:
        second = [s["rss_kib"] for s in samples if s["process"] == p and mid_t <= s["t_s"] <= end_t]
        if not second:
            verdict("rss", False, f"{p}: no sample in the second half")
            continue
        lo, hi = min(second), max(second)
        verdict("rss", hi <= lo * (1 + rss_tol),
                f"{p}: second half {lo / 1024:.1f} .. {hi / 1024:.1f} MiB ({(hi / lo - 1) * 100:.2f} % "
                f"over its lowest; limit {rss_tol * 100:.0f} %), {len(second)} samples")
    per_scan = [float(r["rss_mib"]) for r in stats[half:]]
    lo, hi = min(per_scan), max(per_scan)
    verdict("rss", hi <= lo * (1 + rss_tol),
            f"odometry stats.csv rss_mib, scans {half}..{n - 1}: {lo:.1f} .. {hi:.1f} MiB "
            f"({(hi / lo - 1) * 100:.2f} %); at scan {half}: {float(stats[half]['rss_mib']):.1f}, "
            f"last: {per_scan[-1]:.1f}, whole drive peak {max(float(r['rss_mib']) for r in stats):.1f} MiB")
    # fds, threads: /proc and status_t
    for key, counter in (("fds", "open_fds"), ("threads", "threads")):
        for p in procs:
            first = [s[key] for s in samples if s["process"] == p and s["t_s"] < mid_t]
            second = [s[key] for s in samples if s["process"] == p and mid_t <= s["t_s"] <= end_t]
            st1 = [m["counters"].get(counter, -1) for m in status
                   if m["process"] == p and m["log_utime"] - meta["start_utime"] < mid_t * 1e6]
            st2 = [m["counters"].get(counter, -1) for m in status if m["process"] == p and
                   mid_t * 1e6 <= m["log_utime"] - meta["start_utime"] <= end_t * 1e6]
            if not first or not second:
                verdict(key, False, f"{p}: too few samples ({len(first)} / {len(second)})")
                continue
            ok = max(second) <= max(first)
            text = (f"{p}: /proc first half {min(first):.0f}..{max(first):.0f}, second half "
                    f"{min(second):.0f}..{max(second):.0f}")
            if st1 and st2:
                ok = ok and max(st2) <= max(st1) and min(st2) >= 0
                text += f"; status_t {counter} {min(st1)}..{max(st1)} / {min(st2)}..{max(st2)}"
            elif st2:
                text += f"; status_t {counter} second half {min(st2)}..{max(st2)}"
            else:
                ok = False
                text += f"; no status_t {counter} counter (a suma without it?)"
            verdict(key, ok, text)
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
        worst = max(m["counters"]["spill_file_bytes"] - 1.05 * m["counters"]["spilled_peak_bytes"]
                    for m in odo)
        ok_bound = worst <= slack_mib * 2**20
        # disk against reported: the sample nearest in time to each status (within one interval)
        mism = 0
        for s in disk:
            t = meta["start_utime"] + s["t_s"] * 1e6
            near = min(odo, key=lambda m: abs(m["log_utime"] - t))
            if abs(near["log_utime"] - t) < 0.5e6 and near["counters"]["spill_file_bytes"] != s["spill_disk_bytes"]:
                # the file may have grown between the two reads: compare with the next status too
                later = [m for m in odo if m["log_utime"] > near["log_utime"]][:1]
                if not later or later[0]["counters"]["spill_file_bytes"] != s["spill_disk_bytes"]:
                    mism += 1
        disk_max = max((s["spill_disk_bytes"] for s in disk), default=-1)
        verdict("spill", ok_acc and ok_bound and (disk_max == -1 and peak == 0 or mism <= len(disk) // 20),
                f"file {f / 2**20:.1f} MiB = spilled {sp / 2**20:.1f} + free {free / 2**20:.1f} MiB at the "
                f"end ({'every' if ok_acc else 'NOT every'} status); most spilled at once {peak / 2**20:.1f} "
                f"MiB; file beyond 105 % of it: at most {max(worst, 0) / 2**20:.2f} MiB (limit "
                f"{slack_mib:g}); on disk up to {max(disk_max, 0) / 2**20:.1f} MiB, {len(disk)} samples, "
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
  "$suma" graph --journal "$out/graph.journal" --lcm "$url" > "$out/graph.log" 2>&1 &
  graph_pid=$!
  pids+=("$graph_pid")
  loop_args=()
fi
TMPDIR=$out/tmp "$suma" odometry --lossless --lcm "$url" --out "$out/run" --sensor "$sensor" \
  --config "$out/soak.yaml" "${loop_args[@]}" > "$out/odometry.log" 2>&1 &
odo_pid=$!
pids+=("$odo_pid")
"$suma" driver "$seq_dir" --lossless --window "$window" --lcm "$url" --max-scans "$total" \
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

sample() {  # sample T NAME PID
  local t=$1 name=$2 pid=$3 rss threads fds spill=-1 done=-1 f link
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
    if [ -f "$out/run/stats.csv.tmp" ]; then
      done=$(($(wc -l < "$out/run/stats.csv.tmp") - 1))
    elif [ -f "$out/run/stats.csv" ]; then
      done=$(($(wc -l < "$out/run/stats.csv") - 1))
    fi
  fi
  echo "$t,$name,$pid,$rss,$fds,$threads,$spill,$done" >> "$out/samples.csv"
}

echo "t_s,process,pid,rss_kib,fds,threads,spill_disk_bytes,scans_done" > "$out/samples.csv"
t0=$(awk -v u="$start_utime" 'BEGIN {printf "%.6f", u / 1e6}')  # samples' t_s: from start_utime
last_report=0
while kill -0 "$odo_pid" 2> /dev/null; do
  t=$(awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN {printf "%.2f", a - b}')
  sample "$t" driver "$drv_pid"
  sample "$t" odometry "$odo_pid"
  [ -n "$graph_pid" ] && sample "$t" graph "$graph_pid"
  now=${t%.*}
  if [ $((now - last_report)) -ge 300 ]; then
    last_report=$now
    echo "soak: ${now} s, $(tail -n 3 "$out/samples.csv" | awk -F, '$2 == "odometry" {print $8 " scans, odometry RSS " int($4 / 1024) " MiB, " $5 " fds, " $6 " threads, spill " int($7 / 1048576) " MiB"}')"
  fi
  sleep "$interval"
done
odo_rc=0
wait "$odo_pid" || odo_rc=$?
drv_rc=0
wait "$drv_pid" || drv_rc=$?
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
