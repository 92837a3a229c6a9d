#!/usr/bin/env bash
# The Slurm integration test on a real single-node cluster: bring it up, run the test
# (a 4-shard study array submitted with `tbi slurm --submit`, compared with a local run),
# stop the daemons we started. If Slurm cannot be installed or started, say so and run the
# test in its skip mode.
set -uo pipefail
cd "$(dirname "$0")/.."
STATE=${TBI_SLURM_STATE:-/tmp/tbi-slurm}
CARGO=${CARGO:-cargo}
# An existing site munge key or slurm.conf must come out untouched, and no slurm.conf may be
# written (installing Debian's munge package may create a key where none was: that is the
# package's, not ours).
sum_of() { if [ -e "$1" ]; then echo "$(stat -c '%a %U' "$1") $(sha256sum < "$1")"; else echo absent; fi; }
KEY_BEFORE=$(sum_of /etc/munge/munge.key)
CONF_BEFORE=$(sum_of /etc/slurm/slurm.conf)
scripts/slurm-local.sh "$STATE"
rc=$?
KEY_AFTER=$(sum_of /etc/munge/munge.key)
CONF_AFTER=$(sum_of /etc/slurm/slurm.conf)
if { [ "$KEY_BEFORE" != absent ] && [ "$KEY_AFTER" != "$KEY_BEFORE" ]; } || [ "$CONF_AFTER" != "$CONF_BEFORE" ]; then
    echo "FAILED: slurm-local.sh changed the site configuration (munge key: $KEY_BEFORE -> $KEY_AFTER; slurm.conf: $CONF_BEFORE -> $CONF_AFTER)"
    echo "slurm integration: 0 passed, 1 failed"; exit 1
fi
if [ $rc -eq 0 ]; then
    trap 'scripts/slurm-stop.sh "$STATE"' EXIT
    # the cluster of slurm-local.sh, never a site configuration
    export SLURM_CONF="$STATE/etc/slurm.conf"
    TBI_SLURM=1 $CARGO test --release --workspace --test study slurm:: -- --ignored --nocapture --test-threads=1
else
    echo "SKIPPED: the Slurm integration test: Slurm could not be installed or started here (slurm-local.sh exit $rc)"
    echo "slurm integration: 0 passed, 0 failed, 1 skipped"
fi
