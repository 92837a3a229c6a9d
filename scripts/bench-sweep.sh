#!/usr/bin/env bash
# Time the 1 210-passage HSLM sweep (studies/sweeps/hslm_20m.json) on one thread with the
# `dist` build: three runs, each into a fresh folder; prints the wall and user times of each.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --profile dist -p tbi-study --bin tbi
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for run in 1 2 3; do
    rm -rf "$out/sweep"
    /usr/bin/env time -f "run $run: %e s wall, %U s user, %M kB" \
        target/dist/tbi run studies/sweeps/hslm_20m.json --out "$out/sweep" --threads 1 \
        2>&1 >/dev/null | tail -1
done
