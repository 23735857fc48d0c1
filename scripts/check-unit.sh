#!/usr/bin/env bash
# Checks the systemd unit as installed from this build: `systemd-analyze verify` must print
# nothing, and the sandbox exposure (`systemd-analyze security --offline=yes`) is reported.
set -euo pipefail
cd "$(dirname "$0")/.."
unit=$(mktemp -d)/changemond.service
sed "s|/usr/bin/changemond|$PWD/build/daemon/changemond|" systemd/changemond.service >"$unit"
out=$(systemd-analyze verify "$unit" 2>&1 || true)
if [ -n "$out" ]; then
  echo "unit: systemd-analyze verify printed:" >&2
  echo "$out" >&2
  exit 1
fi
exposure=$(systemd-analyze security --offline=yes "$unit" 2>/dev/null | grep -o 'exposure level for changemond.service: [0-9.]*' || true)
echo "unit: verify clean; ${exposure:-exposure not reported} (target <= 2.0)"
rm -rf "$(dirname "$unit")"
