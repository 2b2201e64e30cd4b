#!/bin/sh
# CTest: a lockstep HIL run through the command line equals `hydrosteer simulate` bit for bit.
# Starts `plant-server` on 127.0.0.1 (any free port, bounded by timeout and --max-sessions 1),
# runs `hydrosteer run --backend hil --hil-mode lockstep` against it, runs `simulate` on the same
# scenario (the paper's 4.2.1 with ABSMC-DO), stops the server and compares every column of
# simulate's trace.csv with the HIL run's (fmt writes doubles in their shortest round-trip form,
# so equal text is equal bits).
# usage: hil_lockstep_cli_test.sh HYDROSTEER_BINARY SOURCE_DIR WORK_DIR
set -eu
bin=$1
src=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
# The paper's scenario as shipped, plus a [supervisor] table: in lockstep the plant waits for
# each command, so a stall of this shared machine is no hazard and must not make the supervisor
# override the controller (that is tested elsewhere); everything else is the shipped file.
scenario="$work/paper_4_2_1_lockstep.toml"
cp "$src/scenarios/paper_4_2_1_no_disturbance.toml" "$scenario"
printf '\n[supervisor]\nmax_stall_s = 1000.0\n' >> "$scenario"
"$bin" keygen --out "$work/link.key" >/dev/null
timeout 120 "$bin" plant-server --config "$scenario" --listen 127.0.0.1:0 \
  --key "$work/link.key" --port-file "$work/port" --max-sessions 1 >"$work/server.log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true' EXIT
tries=0
while [ ! -s "$work/port" ]; do
  tries=$((tries + 1))
  if [ "$tries" -gt 200 ]; then echo "plant-server did not start"; cat "$work/server.log"; exit 1; fi
  sleep 0.05
done
port=$(cat "$work/port")
# A reply window of 1000 periods (1 s): lockstep equals simulate bit for bit only if every answer
# comes within the window, and this shared machine can stall plant-server for milliseconds.
timeout 120 "$bin" run --config "$scenario" --backend hil --hil-mode lockstep \
  --hil-reply-window 1000 \
  --connect "127.0.0.1:$port" --key "$work/link.key" --out "$work/hil"
timeout 120 "$bin" simulate --config "$src/scenarios/paper_4_2_1_no_disturbance.toml" \
  --trace csv --out "$work/sim" >/dev/null
wait "$server" || { echo "plant-server failed"; cat "$work/server.log"; exit 1; }
trap - EXIT
cat "$work/server.log"
/usr/bin/python3 - "$work/sim/trace.csv" "$work/hil/trace.csv" <<'PY'
import csv, sys
# The leading '# ' lines (version, commit, resolved scenario) are not data.
sim = list(csv.reader(l for l in open(sys.argv[1]) if not l.startswith("#")))
hil = list(csv.reader(l for l in open(sys.argv[2]) if not l.startswith("#")))
if len(sim) != len(hil):
    sys.exit(f"row count differs: simulate {len(sim) - 1}, hil {len(hil) - 1}")
columns = sim[0]
missing = [c for c in columns if c not in hil[0]]
if missing:
    sys.exit(f"columns missing from the HIL trace: {missing}")
index = [hil[0].index(c) for c in columns]
for r in range(1, len(sim)):
    for c, name in enumerate(columns):
        if sim[r][c] != hil[r][index[c]]:
            sys.exit(f"row {r - 1} column {name}: simulate {sim[r][c]}, hil {hil[r][index[c]]}")
print(f"bit-identical: {len(sim) - 1} rows x {len(columns)} columns")
PY
