#!/bin/sh
# Wall time of a whole campaign as a user runs it: `hydrosteer campaign` on
# bench/campaigns/nominal_10k.toml (10,000 runs of the paper's nominal 6 s scenario,
# ABSMC-DO, rig sensors, every metric stored in SQLite), with the threads engine and with MPI
# (2 ranks), back to back, so the MPI/threads ratio comes from one sitting.
# Usage: bench/campaign_wall_time.sh [BUILD_DIR] [RUNS]   (defaults: build, 10000)
set -eu
build=${1:-build}
runs=${2:-10000}
cli=$build/bin/hydrosteer
config=$(dirname "$0")/campaigns/nominal_10k.toml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl=self,vader OMPI_MCA_oob_tcp_if_include=lo
seconds() { /usr/bin/python3 -c 'import time; print(time.monotonic())'; }
t0=$(seconds)
"$cli" campaign --config "$config" --runs "$runs" --threads 2 --out "$work/threads" --quiet
t1=$(seconds)
if command -v mpirun >/dev/null; then
  mpirun -np 2 "$cli" campaign --config "$config" --runs "$runs" --out "$work/mpi" --quiet
fi
t2=$(seconds)
/usr/bin/python3 - "$t0" "$t1" "$t2" "$runs" <<'PY'
import sys
t0, t1, t2, runs = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
threads, mpi = t1 - t0, t2 - t1
print(f"threads (2): {threads:.2f} s wall for {runs} runs, {runs / threads:.0f} runs/s")
if mpi > 0.01:
    print(f"mpi (2 ranks): {mpi:.2f} s wall, {runs / mpi:.0f} runs/s; "
          f"MPI/threads throughput = {threads / mpi:.3f}")
PY
