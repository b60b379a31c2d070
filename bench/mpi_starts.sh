#!/usr/bin/env bash
# bench/mpi_starts.sh — a multi-start fit on processes against threads.
#
#   bash bench/mpi_starts.sh [BUILD_DIR] [REPEATS] [STARTS]
#
# The example fit (configs/identify_example.json: 7 parameters of a 1 s,
# 1 kHz trace from guesses a factor 2 off) with STARTS starts (default 8),
# REPEATS times (default 3) each, alternating: 1 process x 1 thread, 1
# process x 2 threads, 2 processes x 1 thread (mpirun -np 2: one start per
# work item). Prints the job's own wall time (result.json "wall_seconds")
# of every run and the medians, rank 0's statistics line of the
# distributed runs, and checks that fit.csv is the same in every run.
# Needs a build with MPI (STICKSLIP_MPI on and Open MPI installed).
set -euo pipefail
BUILD=${1:-build}
REPEATS=${2:-3}
STARTS=${3:-8}
STICKSLIP=$BUILD/cli/stickslip
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
python3 - "$OUT/job.json" "$STARTS" <<'PY'
import json, os, sys
job = json.load(open("configs/identify_example.json"))
job["trace"] = os.path.abspath("data/trace_mu10_noisy.csv")
job["fit"]["starts"] = int(sys.argv[2])
job["output"] = {"plot": False}
json.dump(job, open(sys.argv[1], "w"))
PY

wall() { python3 -c 'import json,sys; print("%.3f" % json.load(open(sys.argv[1]))["wall_seconds"])' "$1/result.json"; }
median() { sort -n | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start"
one=() two=() procs=()
for i in $(seq "$REPEATS"); do
  "$STICKSLIP" run "$OUT/job.json" --out "$OUT/a$i" --threads 1 -q
  one+=("$(wall "$OUT/a$i")")
  "$STICKSLIP" run "$OUT/job.json" --out "$OUT/b$i" --threads 2 -q
  two+=("$(wall "$OUT/b$i")")
  mpirun -np 2 "$STICKSLIP" run "$OUT/job.json" --out "$OUT/p$i" --threads 1 2> "$OUT/p$i.err" > /dev/null
  procs+=("$(wall "$OUT/p$i")")
  grep '^distributed:' "$OUT/p$i.err" || true
  for d in b p; do
    cmp -s "$OUT/a$i/fit.csv" "$OUT/$d$i/fit.csv" || { echo "fit.csv differs" >&2; exit 1; }
  done
done
echo "$STARTS starts, 1 process x 1 thread [s]:  ${one[*]}  median $(printf '%s\n' "${one[@]}" | median)"
echo "$STARTS starts, 1 process x 2 threads [s]: ${two[*]}  median $(printf '%s\n' "${two[@]}" | median)"
echo "$STARTS starts, 2 processes x 1 thread [s]: ${procs[*]}  median $(printf '%s\n' "${procs[@]}" | median)"
echo "load average $(cut -d' ' -f1-3 /proc/loadavg) at end"
