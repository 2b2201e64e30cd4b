#!/bin/sh
# CTest (issue 22, items 1 and 8): through the command line, a 2 s lockstep HIL run ends on time
# through a burst of lost packets and through a SIGKILL of plant-server; a SIGINT run reports
# that it was interrupted. plant-server listens on 127.0.0.1 (any free port), bounded by timeout
# and --max-sessions; the script stops everything it starts.
# usage: hil_link_cli_test.sh HYDROSTEER_BINARY SOURCE_DIR WORK_DIR
set -eu
bin=$1
src=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
scenario="$src/scenarios/paper_4_2_1_no_disturbance.toml"
"$bin" keygen --out "$work/link.key" >/dev/null
# A run may end 2 s after it starts plus this (process start, handshake, the log's conversion
# to trace.csv / trace.mat on a loaded machine); before, it was still running after 10 min.
bound_s=8
now_ms() { date +%s%3N; }

start_server() {  # PORTFILE
  rm -f "$1"
  timeout 60 "$bin" plant-server --config "$scenario" --listen 127.0.0.1:0 --key "$work/link.key" \
    --port-file "$1" --max-sessions 1 > "$1.log" 2>&1 &
  server=$!
  tries=0
  while [ ! -s "$1" ]; do
    tries=$((tries + 1))
    if [ "$tries" -gt 200 ]; then echo "plant-server did not start"; cat "$1.log"; exit 1; fi
    sleep 0.05
  done
}

# 1. A 10 ms burst of lost commands at 1 s.
start_server "$work/port1"
begin=$(now_ms)
timeout 60 "$bin" run --config "$scenario" --backend hil --hil-mode lockstep --duration 2 \
  --connect "127.0.0.1:$(cat "$work/port1")" --key "$work/link.key" \
  --fault packet_loss:start_s=1,duration_s=0.01 --out "$work/loss" > "$work/loss.log" 2>&1
elapsed=$(( $(now_ms) - begin ))
wait "$server" || true
echo "lost-packet burst: the 2 s run took $elapsed ms"
test "$elapsed" -lt $((bound_s * 1000))
grep -q '"last_tick": 2000' "$work/loss/rt_stats.json"
grep -q 'link_loss' "$work/loss/rt_stats.json"

# 2. plant-server killed (SIGKILL) 0.7 s into the run.
start_server "$work/port2"
begin=$(now_ms)
timeout 60 "$bin" run --config "$scenario" --backend hil --hil-mode lockstep --duration 2 \
  --connect "127.0.0.1:$(cat "$work/port2")" --key "$work/link.key" --out "$work/dead" \
  > "$work/dead.log" 2>&1 &
run=$!
sleep 0.7
# SIGKILL of plant-server itself (not of the timeout that bounds it).
plant=$(pgrep -P "$server" || true)
test -n "$plant"
kill -9 "$plant"
wait "$run" || true
wait "$server" 2>/dev/null || true
elapsed=$(( $(now_ms) - begin ))
echo "plant-server killed: the 2 s run took $elapsed ms"
test "$elapsed" -lt $((bound_s * 1000))
grep -q '"last_tick": 2000' "$work/dead/rt_stats.json"
grep -q 'link_loss' "$work/dead/rt_stats.json"

# 3. SIGINT 1 s into a 6 s run on the sim backend: interrupted, not completed.
timeout 60 "$bin" run --config "$scenario" --out "$work/int" > "$work/int.log" 2>&1 &
run=$!
tries=0
while ! grep -q "Ctrl-C" "$work/int.log" 2>/dev/null; do
  tries=$((tries + 1))
  if [ "$tries" -gt 400 ]; then echo "run did not start"; cat "$work/int.log"; exit 1; fi
  sleep 0.05
done
sleep 1
kill -INT "$run"
code=0
wait "$run" || code=$?
cat "$work/int.log"
echo "interrupted run: exit code $code"
test "$code" -eq 1
grep -q '"status": "interrupted"' "$work/int/summary.json"
grep -q '"ok": false' "$work/int/summary.json"
grep -q '"reason": "signal"' "$work/int/rt_stats.json"
