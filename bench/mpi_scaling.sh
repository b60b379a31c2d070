#!/usr/bin/env bash
# bench/mpi_scaling.sh — the MPI layer against threads, on this machine.
#
#   bash bench/mpi_scaling.sh [BUILD_DIR] [REPEATS]
#
# 1. The paper's Fig. 3 sweep (configs/paper_fig3.json: 351 points of the
#    30 s run) on 1 process x 2 threads and on 2 processes x 1 thread
#    (mpirun -np 2), REPEATS times each, alternating: the job's own wall
#    time (result.json "wall_seconds") of every run, and the median.
# 2. The MPI layer's overhead per work item: rank 0's statistics line of the
#    distributed runs (CPU of messaging, JSON encoding and gathering per item,
#    as a share of the items' compute time; the share of time compute threads
#    waited for work).
# 3. Processes x 1 thread for K = 1 (threads only) .. 4 (oversubscribed on
#    2 cores): where adding processes stops helping.
# Needs a build with MPI (STICKSLIP_MPI on and Open MPI installed).
set -euo pipefail
BUILD=${1:-build}
REPEATS=${2:-3}
STICKSLIP=$BUILD/cli/stickslip
JOB=configs/paper_fig3.json
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

wall() { python3 -c 'import json,sys; print("%.3f" % json.load(open(sys.argv[1]))["wall_seconds"])' "$1/result.json"; }
median() { sort -n | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start"
threads=() procs=()
for i in $(seq "$REPEATS"); do
  "$STICKSLIP" run "$JOB" --out "$OUT/t$i" --threads 2 -q
  threads+=("$(wall "$OUT/t$i")")
  mpirun -np 2 "$STICKSLIP" run "$JOB" --out "$OUT/p$i" --threads 1 2> "$OUT/p$i.err" > /dev/null
  procs+=("$(wall "$OUT/p$i")")
  grep '^distributed:' "$OUT/p$i.err" || true
  cmp -s "$OUT/t$i/sweep.csv" "$OUT/p$i/sweep.csv" || { echo "sweep.csv differs" >&2; exit 1; }
done
mt=$(printf '%s\n' "${threads[@]}" | median)
mp=$(printf '%s\n' "${procs[@]}" | median)
echo "Fig. 3, 1 process x 2 threads [s]: ${threads[*]}  median $mt"
echo "Fig. 3, 2 processes x 1 thread [s]: ${procs[*]}  median $mp"
awk -v a="$mp" -v b="$mt" 'BEGIN {printf "2 x 1 against 1 x 2: %+.1f%%\n", 100 * (a - b) / b}'

echo "processes x 1 thread (K = 1: no MPI):"
"$STICKSLIP" run "$JOB" --out "$OUT/k1" --threads 1 -q
echo "  K = 1: $(wall "$OUT/k1") s"
for k in 2 3 4; do
  mpirun --oversubscribe -np "$k" "$STICKSLIP" run "$JOB" --out "$OUT/k$k" --threads 1 \
    2> "$OUT/k$k.err" > /dev/null
  echo "  K = $k: $(wall "$OUT/k$k") s; $(grep '^distributed:' "$OUT/k$k.err" | sed 's/^distributed: //')"
done
echo "load average $(cut -d' ' -f1-3 /proc/loadavg) at end"
