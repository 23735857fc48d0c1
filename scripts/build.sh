#!/usr/bin/env bash
# Configures and builds changemon into build/ (quiet unless something fails).
# CI=true adds -Werror. Extra arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
log=$(mktemp)
if ! { cmake -S . -B build -DCHANGEMON_WERROR=$werror "$@" &&
       cmake --build build -j"$(nproc)"; } >"$log" 2>&1; then
  cat "$log" >&2
  rm -f "$log"
  echo "build: failed" >&2
  exit 1
fi
rm -f "$log"
