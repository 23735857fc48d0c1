#!/usr/bin/env bash
# The main job on an embedded default: simulate a two-pass scan of an office, run changemond on
# it (input: the scan's LCM log via file://, output: an LCM log, so no network is needed), print
# the change events live as the daemon decides them, then score them against ground truth.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
bin=build/daemon
out=${CHANGEMON_DEMO_DIR:-/tmp/changemon-demo}
rm -rf "$out"
mkdir -p "$out"
echo "== simulating a two-pass office scan (seed 7) into $out/scan"
$bin/changemon sim --preset office --seed 7 --out "$out/scan" --format lcmlog
echo "== changemond: integrating both passes, events as they are decided"
$bin/changemond --config config/changemond.yaml \
  --set "lcm.input_url=file://$out/scan/scan.lcmlog?speed=0" \
  --set "lcm.output_url=file://$out/events.lcmlog?mode=w" \
  --set "state.directory=$out/state" 2>&1 |
  grep --line-buffered -E '#[0-9]+ (REMOVED|ADDED|RETURNED)|error|critical|stopped' || true
echo "== score against ground truth ($out/scan/ground_truth.json)"
$bin/changemon eval --ground-truth "$out/scan/ground_truth.json" --events "$out/state/events.jsonl"
echo "== the published events are also in $out/events.lcmlog (lcm-logplayer replays it)"
