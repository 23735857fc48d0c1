#!/usr/bin/env bash
# Installs what is missing, builds, checks formatting and runs the whole test suite, then fuzzes
# the frame decoder and the config loader with libFuzzer for a minute each (scripts/fuzz.sh;
# CHANGEMON_SKIP_FUZZ=1 skips that locally, never in CI).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
scripts/check-format.sh
scripts/check-unit.sh
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900)
scripts/fuzz.sh
