#!/usr/bin/env bash
# soak_short.sh SUMA SOAK OUT: the soak's sampling and verdicts work (tools/soak.sh; the long runs
# themselves are benchmarks, docs/reliability.md "Long soak"). A 300-scan VLP-16 block drive through
# graph, odometry --lossless and driver --lossless over udpm in a private network namespace, with a
# 25 m active area, an offload every 10 scans and 1 MiB of host memory so that it spills, /proc
# sampled every 0.2 s and a status_t sent every 0.1 s (the verdicts need four values in the second
# half, and a fast machine runs the 300 scans in 6 s): every criterion judged and passed
# (RSS within 15 %: a 300-scan map still grows), samples of all three processes from /proc and from status_t; then the
# judge fed a doctored copy (a descriptor and a thread more every sample of the second half, RSS up
# 20 %, the spill file larger on disk than reported) fails each of them. Skipped (77) without root,
# unshare -n or lcm-logger, unless CI=true.
# 300 scans: the second half must hold at least 4 of the 1 Hz status messages on an idle machine.
set -uo pipefail
suma=${1:?usage: soak_short.sh SUMA SOAK OUT}
soak=${2:?}
out=${3:?}
fail() { echo "FAIL: $*"; exit 1; }
skip() {
  [ "${CI:-}" = true ] && fail "$* (CI=true: the soak check must run)"
  echo "skipped: $*"
  exit 77
}
[ "$(id -u)" = 0 ] || skip "not root: no private network namespace"
unshare -n true 2> /dev/null || skip "unshare -n refused here"
command -v lcm-logger > /dev/null || skip "lcm-logger not installed (liblcm-bin)"
rm -rf "$out"
"$soak" --help | grep -q "usage: tools/soak.sh" || fail "no --help"
"$soak" --drive block --scans 300 --sensor vlp16 --interval 0.2 --host-memory-mib 1 --active-area-m 25 --offload-every 10 --status-period 0.1 --rss-tolerance 0.15 --suma "$suma" --out "$out/run" > "$out.log" 2>&1
rc=$?
cat "$out.log"
[ $rc -eq 0 ] || fail "the soak exited $rc"
grep -h "\[vulkan \(error\|warning\)\]" "$out"/run/*.log && fail "validation messages in the processes' logs"
v=$out/run/verdict.txt
for c in rss fds threads spill lossless; do
  grep -q "^$c  *PASS" "$v" || fail "no passed '$c' verdict"
done
grep -q "FAIL" "$v" && fail "a verdict failed"
for p in driver odometry graph; do
  n=$(grep -c ",$p," "$out/run/samples.csv")
  [ "$n" -ge 3 ] || fail "$n /proc samples of $p"
  grep -q "^fds  *PASS  $p: .*status_t open_fds" "$v" || fail "no status_t open_fds of $p"
  grep -q "^threads  *PASS  $p: .*status_t threads" "$v" || fail "no status_t threads of $p"
done
grep -q "300 scans processed of 300 published" "$v" || fail "not every scan processed"
grep -q "^spill  *PASS  file [0-9.]* MiB = spilled .*most spilled at once \(0\.[1-9]\|[1-9]\)" "$v" || fail "nothing spilled"

# The judge can fail: doctored copies of the samples, changed from the second half on (the
# odometry's first sample at scan 150 or later) by k = 1, 2, ... per sample of that process.
doctor() {  # doctor NAME PROCESS COLUMN EXPR(v, k)
  rm -rf "$out/$1" && cp -r "$out/run" "$out/$1"
  python3 - "$out/run/samples.csv" "$out/$1/samples.csv" "$2" "$3" "$4" <<'PY'
import csv, sys
src, dst, proc, col, expr = sys.argv[1:]
rows = list(csv.DictReader(open(src)))
mid = min(float(r["t_s"]) for r in rows if r["process"] == "odometry" and int(r["scans_done"]) >= 150)
k = 0
for r in rows:
    if r["process"] == proc and float(r["t_s"]) >= mid:
        k += 1
        r[col] = str(int(eval(expr, {"v": float(r[col]), "k": k})))
w = csv.DictWriter(open(dst, "w", newline=""), fieldnames=list(rows[0].keys()), lineterminator="\n")
w.writeheader()
w.writerows(rows)
PY
  "$soak" --analyse "$out/$1" --rss-tolerance 0.15 > "$out/$1.log" 2>&1
  echo "doctored $1: exit $?"
  cat "$out/$1.log"
}
doctor fd_leak odometry fds "v + k"
grep -q "^fds  *FAIL  odometry" "$out/fd_leak.log" || fail "a descriptor leak passed"
doctor thread_leak graph threads "v + k"
grep -q "^threads  *FAIL  graph" "$out/thread_leak.log" || fail "a thread leak passed"
doctor rss_growth driver rss_kib "v * (1 + 0.1 * k)"
grep -q "^rss  *FAIL  driver" "$out/rss_growth.log" || fail "RSS growth passed"
doctor spill_disk odometry spill_disk_bytes "v + 65536 * k if v >= 0 else 65536 * k"
grep -q "^spill  *FAIL" "$out/spill_disk.log" || fail "a spill file larger on disk than reported passed"
echo "soak-short-ok"
