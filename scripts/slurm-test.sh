#!/usr/bin/env bash
# The Slurm integration test on a real single-node cluster: bring it up, run the test
# (a 4-shard study array submitted with `tbi slurm --submit`, compared with a local run),
# stop the daemons we started. If Slurm cannot be installed or started, say so and run the
# test in its skip mode.
set -uo pipefail
cd "$(dirname "$0")/.."
STATE=${TBI_SLURM_STATE:-/tmp/tbi-slurm}
CARGO=${CARGO:-cargo}
scripts/slurm-local.sh "$STATE"
rc=$?
if [ $rc -eq 0 ]; then
    trap 'scripts/slurm-stop.sh "$STATE"' EXIT
    TBI_SLURM=1 $CARGO test --release -p tbi-study --test slurm -- --nocapture --test-threads=1
else
    echo "SKIPPED: the Slurm integration test: Slurm could not be installed or started here (slurm-local.sh exit $rc)"
    TBI_SLURM=0 $CARGO test --release -p tbi-study --test slurm -- --nocapture
fi
