#!/bin/sh
# The same campaign on 1, 2 and 3 MPI ranks (--oversubscribe: more ranks than cores) and on 1 and
# 2 threads: every database must hold the same runs, bit for bit. Loopback only: shared memory
# and self transports, Open MPI's out-of-band channel on lo.
# Usage: mpi_invariance.sh CLI CAMPAIGN.toml WORK_DIR
set -u
cli=$1 config=$2 work=$3
here=$(dirname "$0")
rm -rf "$work" && mkdir -p "$work" || exit 1
# Tests may run as root in CI containers; Open MPI refuses that unless told.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl=self,vader OMPI_MCA_oob_tcp_if_include=lo OMPI_MCA_btl_tcp_if_include=lo
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_plm_rsh_agent=false
timeout 120 "$cli" campaign --config "$config" --out "$work/threads1" --threads 1 --quiet || exit 1
timeout 120 "$cli" campaign --config "$config" --out "$work/threads2" --threads 2 --quiet || exit 1
/usr/bin/python3 "$here/compare_databases.py" "$work/threads1/campaign.sqlite" "$work/threads2/campaign.sqlite" || exit 1
for ranks in 1 2 3; do
  timeout 180 mpirun -np $ranks --oversubscribe "$cli" campaign --config "$config" \
    --out "$work/ranks$ranks" --quiet || { echo "mpirun -np $ranks failed"; exit 1; }
  /usr/bin/python3 "$here/compare_databases.py" "$work/threads1/campaign.sqlite" \
    "$work/ranks$ranks/campaign.sqlite" || { echo "ranks=$ranks differs"; exit 1; }
done
