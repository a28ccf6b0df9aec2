#!/usr/bin/env bash
# interrupted_run.sh SUMA DRIVE OUT: `suma run` stopped by a signal in the middle of a drive leaves
# valid outputs of the scans it processed (issue 18): SIGINT -> exit 130, SIGTERM -> 143; poses
# (KITTI and TUM), stats.csv and report.json agree on the number of scans; no .tmp left; a second
# signal ends it at once, with no report claiming a run; a second run into the same directory leaves
# none of the first run's files.
set -uo pipefail
suma=${1:?usage: interrupted_run.sh SUMA DRIVE OUT}
drive=${2:?}
out=${3:?}
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$out"
total=$(ls "$drive/velodyne_points/data" | wc -l)

# Starts suma run in the background, waits until stats.csv.tmp has $2 scan rows, sends signal(s) $3.
interrupt() {
  local dir=$1 rows=$2; shift 2
  rm -rf "$dir"
  "$suma" run "$drive" --out "$dir" > "$dir.log" 2>&1 &
  local pid=$! t=0
  until [ -f "$dir/stats.csv.tmp" ] && [ "$(wc -l < "$dir/stats.csv.tmp")" -gt "$rows" ]; do
    sleep 0.02
    t=$((t + 1))
    [ $t -lt 6000 ] || { kill -9 $pid; fail "no $rows scans in $dir/stats.csv.tmp after 120 s"; }
    kill -0 $pid 2> /dev/null || fail "suma run ended before $rows scans: $(cat "$dir.log")"
  done
  for s in "$@"; do kill -s "$s" $pid; sleep 0.005; done
  wait $pid
  rc=$?
}

field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

check_consistent() {
  local dir=$1 signal=$2
  [ -s "$dir/report.json" ] || fail "$dir: no report.json"
  [ "$(field "$dir/report.json" interrupted)" = True ] || fail "$dir: report does not say interrupted"
  [ "$(field "$dir/report.json" status)" = interrupted ] || fail "$dir: status is not interrupted"
  [ "$(field "$dir/report.json" signal)" = "$signal" ] || fail "$dir: signal is not $signal"
  local n
  n=$(field "$dir/report.json" scans_processed)
  [ "$n" -ge 3 ] && [ "$n" -lt "$total" ] || fail "$dir: $n scans processed, expected 3..$((total - 1))"
  [ "$(field "$dir/report.json" frames)" = "$n" ] || fail "$dir: frames != scans_processed"
  [ "$(wc -l < "$dir/poses_kitti.txt")" -eq "$n" ] || fail "$dir: poses_kitti.txt has not $n poses"
  [ "$(grep -vc '^#' "$dir/poses_tum.txt")" -eq "$n" ] || fail "$dir: poses_tum.txt has not $n poses"
  [ "$(wc -l < "$dir/poses_kitti_cam0.txt")" -eq "$n" ] || fail "$dir: poses_kitti_cam0.txt has not $n poses"
  [ "$(wc -l < "$dir/stats.csv")" -eq $((n + 1)) ] || fail "$dir: stats.csv has not $n rows"
  for gt in "$dir"/ground_truth_*.txt; do  # where the drive has references
    [ -e "$gt" ] || continue
    [ "$(wc -l < "$gt")" -eq "$n" ] || fail "$gt: not cut to $n poses"
  done
  # the TUM positions are the KITTI ones (same trajectory, flushed together)
  paste -d' ' <(cut -d' ' -f4,8,12 "$dir/poses_kitti.txt") <(grep -v '^#' "$dir/poses_tum.txt" | cut -d' ' -f2-4) |
    awk '{for(i=1;i<=3;i++) if ((($i-$(i+3))^2) > 1e-18) bad=1} END{exit bad}' || fail "$dir: KITTI and TUM poses differ"
  head -c 3 "$dir/map.ply" | grep -q ply || fail "$dir: no map.ply"
  ls "$dir" | grep -q '\.tmp$' && fail "$dir: .tmp left: $(ls "$dir")"
  echo "$dir: $signal after $n of $total scans, outputs consistent"
}

interrupt "$out/sigint" 4 INT
[ "$rc" -eq 130 ] || fail "SIGINT: exit status $rc, expected 130: $(cat "$out/sigint.log")"
check_consistent "$out/sigint" SIGINT
grep -q "interrupted by SIGINT after" "$out/sigint.log" || fail "no interrupted line on stdout"

interrupt "$out/sigterm" 4 TERM
[ "$rc" -eq 143 ] || fail "SIGTERM: exit status $rc, expected 143"
check_consistent "$out/sigterm" SIGTERM

# Two signals: the second ends the process at once; nothing claims a run.
interrupt "$out/twice" 4 INT INT
[ "$rc" -eq 130 ] || fail "two SIGINTs: exit status $rc, expected 130"
[ -e "$out/twice/report.json" ] && fail "two SIGINTs: a report.json was written"
echo "two SIGINTs: exit 130 at once, no report.json"

# A second run into the interrupted run's directory: none of the first run's files remain.
touch "$out/sigint/notes.txt"  # not suma's: kept
"$suma" run "$drive" --out "$out/sigint" --max-scans 2 --no-loops > "$out/second.log" 2>&1 ||
  fail "second run failed: $(cat "$out/second.log")"
[ "$(field "$out/sigint/report.json" status)" = complete ] || fail "second run: status not complete"
[ "$(wc -l < "$out/sigint/poses_kitti.txt")" -eq 2 ] || fail "second run: poses of the first run remain"
[ "$(wc -l < "$out/sigint/stats.csv")" -eq 3 ] || fail "second run: stats of the first run remain"
[ -e "$out/sigint/notes.txt" ] || fail "second run removed a file that is not suma's"
echo "interrupted-run-ok"
