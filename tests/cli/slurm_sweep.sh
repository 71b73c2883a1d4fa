#!/usr/bin/env bash
# The sweep through a real Slurm: starts a one-node cluster on localhost (munged + slurmctld +
# slurmd under a temporary folder, nothing written to /etc; the set-up of
# ../shared/recipes/slurm-one-node.sh: linuxproc process tracking and no task plugin, since the
# cgroup plugins fail in containers), runs a small ray-cast sweep once locally and once as a job
# array (pitlab sweep --slurm --wait), and checks that both give the same metrics run by run.
# Exit 77 (ctest: skipped) with a message where Slurm is not installed or cannot start.
#
#   tests/cli/slurm_sweep.sh PITLAB_EXE SOURCE_DIR
set -euo pipefail
PITLAB=$1
SRC=$2

# shellcheck source=slurm_cluster.sh
. "$(dirname "$0")/slurm_cluster.sh"
start_slurm_cluster || exit $?

cat > "$W/small.yaml" <<YAML
name: slurm_small
study: $SRC/scenes/studies/pool_raycast.yaml
set: {flight.raycast.spacing_px: 4.0}
axes:
  flight.plan.altitude_agl_m: [25, 40]
repetitions: 2
seed: 7
YAML
"$PITLAB" --log-level warn sweep "$W/small.yaml" -o "$W/local" -j 2
timeout 600 "$PITLAB" --log-level warn sweep "$W/small.yaml" -o "$W/cluster" --slurm --wait --cpus-per-task 1
ls "$W"/cluster/slurm/*.out >/dev/null || { echo "FAIL: no Slurm task logs"; exit 1; }
python3 - "$W/local/report/sweep.json" "$W/cluster/report/sweep.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
ra, rb = ({r["id"]: r for r in x["runs"]} for x in (a, b))
assert ra.keys() == rb.keys(), (sorted(ra), sorted(rb))
for k in ra:
    assert ra[k]["status"] == rb[k]["status"] == "ok", (k, ra[k]["status"], rb[k]["status"])
    assert ra[k]["metrics"] == rb[k]["metrics"], (k, ra[k]["metrics"], rb[k]["metrics"])
print(f"OK: {len(ra)} runs, identical metrics locally and through Slurm")
PY
