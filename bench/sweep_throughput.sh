#!/usr/bin/env bash
# Sweep throughput of the fast path and the scheduling overhead per run (docs/benchmarks.md):
# the ray-cast pool sweep cut to N_RUNS runs (two flying heights x repetitions, every 2nd pixel as
# scenes/sweeps/pool_raycast.yaml samples), run here with -j 2 and, where a one-node Slurm starts
# (tests/cli/slurm_cluster.sh), as a job array with one CPU per task. Per run: the study's own
# overhead is its wall time less its stages' (process start, stage cache hashing, report); the
# scheduler's is the slots' wall time less the runs' (for Slurm: submission, polling, task start).
#
#   bench/sweep_throughput.sh [PITLAB] [OUT]    (defaults: build/cli/pitlab, a temporary folder)
set -euo pipefail
SRC=$(cd "$(dirname "$0")/.." && pwd)
PITLAB=$(realpath "${1:-$SRC/build/cli/pitlab}")
OUT=${2:-$(mktemp -d -t pitlab-sweepbench.XXXXXX)}
REPS=${REPS:-6}
mkdir -p "$OUT"
cat > "$OUT/bench.yaml" <<YAML
name: sweep_bench
study: $SRC/scenes/studies/pool_raycast.yaml
set: {flight.raycast.spacing_px: 2.0}
axes:
  flight.plan.altitude_agl_m: [25, 40]
repetitions: $REPS
seed: 11
YAML
summarise() {  # DIR WALL_S SLOTS LABEL
  python3 - "$@" <<'PY'
import json, sys, pathlib
d, wall, slots, label = pathlib.Path(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
runs = sorted((d / "runs").iterdir())
run_s = stage_s = 0.0
for r in runs:
    run_s += json.load(open(r / "run.json"))["seconds"]
    for m in r.glob("*/manifest.json"):
        stage_s += json.load(open(m))["seconds"]
n = len(runs)
print(f"{label}: {n} runs in {wall:.1f} s on {slots} slots: {3600 * n / wall:.0f} runs/hour; "
      f"per run {run_s / n:.2f} s of which stages {stage_s / n:.2f} s (study overhead {(run_s - stage_s) / n:.2f} s); "
      f"scheduling overhead {(wall * slots - run_s) / n:.2f} s per run")
PY
}
t0=$(date +%s.%N)
"$PITLAB" --log-level warn sweep "$OUT/bench.yaml" -o "$OUT/local" -j 2 > /dev/null
t1=$(date +%s.%N)
summarise "$OUT/local" "$(awk "BEGIN{print $t1-$t0}")" 2 "local -j 2"

# shellcheck source=../tests/cli/slurm_cluster.sh
. "$SRC/tests/cli/slurm_cluster.sh"
if start_slurm_cluster > "$OUT/slurm_start.log"; then
  t0=$(date +%s.%N)
  "$PITLAB" --log-level warn sweep "$OUT/bench.yaml" -o "$OUT/slurm" --slurm --wait --cpus-per-task 1 > /dev/null
  t1=$(date +%s.%N)
  summarise "$OUT/slurm" "$(awk "BEGIN{print $t1-$t0}")" "$(nproc)" "Slurm one node, 1 CPU per task"
else
  echo "Slurm: $(tail -1 "$OUT/slurm_start.log")"
fi
