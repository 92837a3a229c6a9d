#!/usr/bin/env bash
# The report's browser test: headless Chromium (installed by scripts/install-chromium.sh when
# missing) renders a report with no console error and every figure of non-zero size. If
# Chromium cannot be had here, say so and report the test skipped.
set -uo pipefail
cd "$(dirname "$0")/.."
CARGO=${CARGO:-cargo}
if CHROMIUM=$(scripts/install-chromium.sh); then
    TBI_CHROMIUM="$CHROMIUM" $CARGO test --release --workspace --test study browser:: -- --ignored --nocapture
else
    echo "SKIPPED: the report's browser test: Chromium could not be installed here"
    echo "browser: 0 passed, 0 failed, 1 skipped"
fi
