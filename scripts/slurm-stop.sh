#!/usr/bin/env bash
# Stop the daemons scripts/slurm-local.sh started, by their pid files only (never by name).
# Usage: scripts/slurm-stop.sh [STATE_DIR]      (default /tmp/tbi-slurm)
set -uo pipefail
STATE=${1:-/tmp/tbi-slurm}
command -v scancel >/dev/null 2>&1 && scancel --quiet --user "$(id -un)" 2>/dev/null || true
stop() {  # pidfile expected-comm-prefix
    local f=$1 want=$2 pid comm
    [ -f "$f" ] || return 0
    pid=$(cat "$f" 2>/dev/null) || return 0
    comm=$(cat "/proc/$pid/comm" 2>/dev/null) || { rm -f "$f"; return 0; }
    case "$comm" in "$want"*) ;; *) echo "slurm-stop: pid $pid is $comm, not $want; left alone" >&2; return 0;; esac
    kill "$pid" 2>/dev/null
    for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null
    rm -f "$f"
}
stop "$STATE/slurmd.pid" slurmd
stop "$STATE/slurmctld.pid" slurmctld
stop "$STATE/munged.pid" munged
echo "slurm-stop: stopped" >&2
