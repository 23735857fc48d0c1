#!/usr/bin/env bash
# Soak test of the daemon over real LCM multicast, inside a private network namespace (no real
# interface ever sees a packet): changemond listens on a udpm URL; `changemon replay --rate
# 60fps` publishes a simulated two-pass office scan (256x192) at the iPhone's depth rate, again
# and again (each replay as a new rig, so its clock starts fresh) until --seconds have passed;
# `changemon events --status` records the daemon's status messages. Prints the frames published,
# received, integrated and dropped, and integrate_ms_p99 (the daemon's p99 over its last 1024
# frames: the last report and the worst report of the run). The daemon runs on its built-in
# defaults plus the settings below (a config file could be newer than the binary).
#
# usage: scripts/soak.sh [--seconds 300] [--n-sample 0] [--resolution 0.02] [--keep DIR]
#                        [--set key=value ...]   (more changemond settings)
# Binaries: $CHANGEMOND / $CHANGEMON, else build/daemon/changemond and build/daemon/changemon.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=300
n_sample=0
resolution=0.02
keep=""
extra=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --n-sample) n_sample="$2"; shift 2 ;;
    --resolution) resolution="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    --set) extra="$extra --set $2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -ge 5 ]] || { echo "soak.sh: --seconds must be an integer >= 5, got '$seconds'" >&2; exit 2; }

changemond=${CHANGEMOND:-build/daemon/changemond}
changemon=${CHANGEMON:-build/daemon/changemon}
for b in "$changemond" "$changemon"; do
  [[ -x "$b" ]] || { echo "soak.sh: $b is not an executable (build first or set CHANGEMOND/CHANGEMON)" >&2; exit 2; }
done
command -v unshare >/dev/null || { echo "soak.sh: needs unshare (util-linux)" >&2; exit 2; }

if [[ -n "$keep" ]]; then
  work="$keep"
  mkdir -p "$work"
else
  work=$(mktemp -d /tmp/changemon-soak.XXXXXX)
  trap 'rm -rf "$work"' EXIT
fi
changemond=$(realpath "$changemond")
changemon=$(realpath "$changemon")

# 2 x 300 frames = 10 s at 60 Hz per replay.
if [[ ! -s "$work/scan/scan.lcmlog" ]]; then
  echo "== simulating the scan (office, seed 7, 60 fps, 2 x 300 frames)"
  "$changemon" sim --preset office --seed 7 --fps 60 --frames-per-session 300 \
    --out "$work/scan" --format lcmlog >/dev/null
fi
rm -rf "$work/state" "$work/status.txt" "$work/replays.txt"

url="udpm://239.255.76.69:7669?ttl=0"
echo "== soak: ${seconds} s at 60 Hz over $url in a private network namespace" \
  "(mapping.resolution=$resolution, mapping.n_sample=$n_sample)"

# Runs inside the namespace: $1 work dir, $2 seconds, then the binaries, URL and settings.
inner='
set -eu
work=$1 seconds=$2 changemond=$3 changemon=$4 url=$5 resolution=$6 n_sample=$7 extra=$8
ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo
"$changemond" \
  --set "lcm.input_url=$url&recv_buf_size=8388608" --set "lcm.output_url=$url" \
  --set "state.directory=$work/state" --set "mapping.resolution=$resolution" \
  --set "mapping.n_sample=$n_sample" --set service.status_period_s=1 $extra \
  >"$work/changemond.log" 2>&1 &
daemon=$!
"$changemon" events --status --lcm-url "$url" --timeout $((seconds + 15)) >"$work/status.txt" 2>&1 &
events=$!
sleep 1
end=$(( $(date +%s) + seconds ))
k=0
while [ "$(date +%s)" -lt "$end" ]; do
  "$changemon" replay "$work/scan/scan.lcmlog" --format lcmlog --rate 60fps --rig "soak$k" \
    --session "soak$k" --lcm-url "$url" --quiet || echo "replay $k exited $?" >&2
  k=$((k + 1))
  echo "$k" >"$work/replays.txt"
done
sleep 4  # the queue drains and one more status goes out
kill -TERM "$daemon" 2>/dev/null || true
wait "$daemon" || echo "changemond exited $?" >&2
kill -TERM "$events" 2>/dev/null || true
wait "$events" 2>/dev/null || true
'
unshare -rn sh -c "$inner" soak "$work" "$seconds" "$changemond" "$changemon" "$url" \
  "$resolution" "$n_sample" "$extra"

replays=$(cat "$work/replays.txt" 2>/dev/null || echo 0)
published=$((replays * 600))
last=$(grep -E '^.*frames [0-9]+ received' "$work/status.txt" | tail -1 || true)
if [[ -z "$last" ]]; then
  echo "soak.sh: no status message received; daemon log:" >&2
  tail -20 "$work/changemond.log" >&2
  exit 1
fi
# The daemon's p99 covers its last 1024 frames: the first reports cover only the warm-up.
worst_p99=$(grep -oE 'frames [0-9]+ received.*p99 [0-9.]+ ms' "$work/status.txt" |
  sed -E 's/frames ([0-9]+) received.*p99 ([0-9.]+) ms/\1 \2/' |
  awk '$1 >= 1024 { if ($2 > m) m = $2 } END { print m + 0 }')
received=$(sed -E 's/.*frames ([0-9]+) received.*/\1/' <<<"$last")
integrated=$(sed -E 's/.*, ([0-9]+) integrated.*/\1/' <<<"$last")
dropped=$(sed -E 's/.*, ([0-9]+) dropped.*/\1/' <<<"$last")
p99=$(sed -E 's/.*p99 ([0-9.]+) ms.*/\1/' <<<"$last")
echo "last status: $last"
echo "published $published frames ($replays replays of 600)"
echo "frames_received $received"
echo "frames_integrated $integrated"
echo "frames_dropped $dropped"
echo "frames_lost_before_daemon $((published - received))"
echo "integrate_ms_p99 $p99 (last report), $worst_p99 (worst report once 1024 frames were in)"
