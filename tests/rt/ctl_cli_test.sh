#!/bin/sh
# CTest: `hydrosteer run --socket` with `hydrosteer ctl` stats / set-gains (good and bad) / stop.
# usage: ctl_cli_test.sh HYDROSTEER_BINARY WORK_DIR
set -eu
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
sock="$work/ctl.sock"
echo '{"type": "pid", "proportional_V_per_m": 2000}' > "$work/good.json"
echo '{"type": "pid", "proportional_V_per_m": -1}' > "$work/bad.json"
timeout 60 "$bin" run --controller pid --duration 0 --socket "$sock" --out "$work/out" \
  > "$work/run.log" 2>&1 &
run=$!
trap 'kill "$run" 2>/dev/null || true' EXIT
tries=0
while ! "$bin" ctl --socket "$sock" stats > "$work/stats.json" 2>/dev/null; do
  tries=$((tries + 1))
  if [ "$tries" -gt 200 ]; then echo "run did not start"; cat "$work/run.log"; exit 1; fi
  sleep 0.05
done
grep -q '"wakeup_latency_us"' "$work/stats.json"
"$bin" ctl --socket "$sock" set-gains "$work/good.json"
if "$bin" ctl --socket "$sock" set-gains "$work/bad.json" 2> "$work/bad.err"; then
  echo "bad gains were accepted"; exit 1
fi
grep -q "proportional_V_per_m" "$work/bad.err" || grep -q "proportional_V_per_m" "$work/bad.json"
sleep 0.2
"$bin" ctl --socket "$sock" stop
wait "$run"
trap - EXIT
cat "$work/run.log"
grep -q "ctl_stop" "$work/run.log"
grep -q '"outcome": "applied"' "$work/out/rt_stats.json"
grep -q '"log_records_lost": 0' "$work/out/rt_stats.json"
test ! -e "$sock"
