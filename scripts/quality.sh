#!/usr/bin/env bash
# Measures mapping and change-detection quality on simulated scenes, the way the README's
# figures were measured (so a fresh machine can repeat them; nothing here is part of CI).
#
#   scripts/quality.sh sets OUT                 writes OUT/bench (the fixed benchmark set, 11
#                                               scenes), OUT/default (links to its 5 default-noise
#                                               scenes), OUT/val and OUT/val2 (10 validation scenes
#                                               each: other seeds, 2 per preset, 150 frames per
#                                               pass), OUT/clean (noise-free twins of the 5
#                                               default scenes: same rooms and changes),
#                                               OUT/multi (6 passes of each preset, seed 901:
#                                               a room re-scanned, each pass its own changes),
#                                               OUT/dense (the default scenes' seeds, 300 frames
#                                               a pass: the same routes sampled twice as
#                                               densely) and OUT/two (the default scenes with a
#                                               second rig at once, walking each pass backwards:
#                                               scripts/two_rigs.py)
#   scripts/quality.sh map SET [--set K=V ...]  `changemon map --ground-truth --json` per scene,
#                                               pooled over objects and instances
#   scripts/quality.sh detect SET [--set K=V ...]
#                                               `changemon compare --detector both` per scene,
#                                               then `changemon eval` of each detector's events
#   scripts/quality.sh total OUT [--set K=V ...] the five sets' tally that association rules are
#                                               judged by: per set (OUT/bench's default-noise and
#                                               heavy-noise scenes, OUT/val, OUT/val2, OUT/clean)
#                                               the objects not covered by exactly one confirmed
#                                               instance plus the over-merged instances, and the sum
#   (any further options go to changemon map or compare, e.g. --association-oracle)
#
# CHANGEMON (default build/daemon/changemon) picks the binary; WORK (default a temporary
# directory) keeps the per-scene outputs of map, detect and total.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cm="${CHANGEMON:-$here/build/daemon/changemon}"
[ -x "$cm" ] || { echo "quality: no binary at $cm (build first, or set CHANGEMON)" >&2; exit 1; }
command -v jq >/dev/null || { echo "quality: needs jq (apt-get install -y jq)" >&2; exit 1; }
cmd="${1:-}"
[ $# -ge 2 ] || { sed -n '2,31p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
target="$2"
shift 2
if [ "$cmd" = map ] || [ "$cmd" = detect ] || [ "$cmd" = total ]; then
  work="${WORK:-$(mktemp -d)}"
  mkdir -p "$work"
  trap 'echo "quality: outputs in $work" >&2' EXIT
fi

scenes() {  # the scene directories of a set, sorted
  find -L "$1" -mindepth 2 -maxdepth 2 -name ground_truth.json -printf '%h\n' | sort
}

case "$cmd" in
  sets)
    mkdir -p "$target/default"
    "$cm" sim --benchmark "$target/bench" >/dev/null
    for s in "$target"/bench/*-default; do ln -sfn "../bench/$(basename "$s")" "$target/default/"; done
    # The validation sets: seeds 201-210 (val) and 301-310 (val2), two scenes per preset.
    for spec in val:201 val2:301; do
      seed="${spec#*:}"
      for preset in office lab living_room dense_shelf random; do
        for _ in 1 2; do
          "$cm" sim --preset "$preset" --seed "$seed" --frames-per-session 150 \
            --out "$target/${spec%%:*}/$preset-s$seed" >/dev/null
          seed=$((seed + 1))
        done
      done
    done
    # The default scenes' noise-free twins: their seeds, with no depth, segmenter or pose error.
    for s in "$target"/bench/*-default; do
      preset="$(jq -r .preset "$s/ground_truth.json")"
      seed="$(jq -r .seed "$s/ground_truth.json")"
      "$cm" sim --preset "$preset" --seed "$seed" --frames-per-session 150 --clean \
        --out "$target/clean/$preset-clean$seed" >/dev/null
    done
    # Six passes a room: changes pile up over passes, and a pass need not look where the one
    # before changed something (eval scores each object against the last pass that saw it).
    for preset in office lab living_room dense_shelf random; do
      "$cm" sim --preset "$preset" --seed 901 --sessions 6 --frames-per-session 150 \
        --out "$target/multi/$preset-6pass901" >/dev/null
    done
    # The default scenes' seeds with each pass's route sampled twice as densely (300 frames).
    for s in "$target"/bench/*-default; do
      preset="$(jq -r .preset "$s/ground_truth.json")"
      seed="$(jq -r .seed "$s/ground_truth.json")"
      "$cm" sim --preset "$preset" --seed "$seed" --frames-per-session 300 \
        --out "$target/dense/$preset-dense$seed" >/dev/null
    done
    # Two rigs at once: each default scene with a second rig walking its passes backwards.
    command -v python3 >/dev/null ||
      { echo "quality: OUT/two needs python3 (apt-get install -y python3)" >&2; exit 1; }
    for s in "$target"/bench/*-default; do
      mkdir -p "$target/two/$(basename "$s")"
      ln -sfn "../../bench/$(basename "$s")/ground_truth.json" "$target/two/$(basename "$s")/"
      python3 "$here/scripts/two_rigs.py" "$s/scan.lcmlog" \
        "$target/two/$(basename "$s")/scan.lcmlog" >/dev/null
    done
    echo "quality: wrote $target/bench, $target/default, $target/val, $target/val2, $target/clean," \
      "$target/multi, $target/dense and $target/two"
    ;;
  map)
    rm -f "$work"/*.map.json  # a reused WORK must not pool another set's scenes
    for d in $(scenes "$target"); do
      "$cm" map "$d/scan.lcmlog" --format lcmlog --ground-truth "$d/ground_truth.json" --json \
        --quiet "$@" >"$work/$(basename "$d").map.json"
    done
    # Pooled: split-free over objects, over-merge over instances, purity over the instances
    # scored in all scenes (its range over the scenes' medians too).
    jq -s -r '
      def r: . * 1000 | round / 1000;
      (map(.objects_evaluated) | add) as $objs | (map(.instances_confirmed) | add) as $inst |
      (map(.split_free_fraction * .objects_evaluated) | add / $objs) as $sf |
      (map(.over_merge_fraction * .instances_confirmed) | add / $inst) as $om |
      (map(.purities) | add | sort) as $all | ($all | length) as $n |
      (if $n % 2 == 1 then $all[($n - 1) / 2] else ($all[$n / 2 - 1] + $all[$n / 2]) / 2 end)
        as $pm |
      (map(.purity_median) | sort) as $p |
      "split-free \($sf | r)  over-merge \($om | r)  purity median \($pm | r) " +
      "(scenes \($p[0] | r)-\($p[-1] | r))  objects \($objs)  instances \($inst)  " +
      "split \(map(.objects_split) | add)  missed \(map(.objects_missed) | add)  " +
      "over-merged \(map(.instances_over_merged) | add)"' "$work"/*.map.json
    ;;
  detect)
    rm -rf "$work/V" "$work/K"
    for d in $(scenes "$target"); do
      s=$(basename "$d")
      mkdir -p "$work/V/$s" "$work/K/$s"
      ln -sfn "$d/ground_truth.json" "$work/V/$s/ground_truth.json"
      ln -sfn "$d/ground_truth.json" "$work/K/$s/ground_truth.json"
      "$cm" compare --scene "$d" --detector both --quiet --events-out "$work/V/$s/events.jsonl" \
        --knn-events-out "$work/K/$s/events.jsonl" --monitored-out "$work/V/$s/monitored.json" \
        "$@" >"$work/$s.compare.txt"
      ln -sfn "$work/V/$s/monitored.json" "$work/K/$s/monitored.json"
    done
    for det in V K; do
      "$cm" eval --ground-truth "$work/$det" --json >"$work/$det.eval.json"
      jq -r --arg name "$([ $det = V ] && echo visibility || echo knn)" '
        def r: if . == null then "-" else (. * 1000 | round / 1000 | tostring) end;
        "\($name): removed \(.recall_removed_observed | r)  no-change \(.recall_no_change | r)  " +
        "added \(.recall_added_observed | r)  precision removed \(.precision_removed | r)  " +
        "added \(.precision_added | r)  REMOVED unobservable \(.false_alarms_unobservable)  " +
        "RETURNED \(.returned_events)  latency \(.latency_frames_median | r) / " +
        "\(.latency_frames_p90 | r)  (removed \(.recall_removed_by_visibility.observed.detected)/" +
        "\(.recall_removed_by_visibility.observed.objects) observed; both passes " +
        "\(.removed_observed_both_detected)/\(.removed_observed_both); monitored " +
        "\(.removed_observed_monitored_detected)/\(.removed_observed_monitored) " +
        "\(.recall_removed_observed_monitored | r))" +
        (if (.removed_late + .added_late) > 0
         then "  late REMOVED \(.removed_late), ADDED \(.added_late)" else "" end)' \
        "$work/$det.eval.json"
    done
    ;;
  total)
    rm -rf "$work/total"
    set_scenes() {  # the scene directories of one of the five sets
      case "$1" in
        default | heavy) scenes "$target/bench" | grep -- "-$1\$" ;;
        *) scenes "$target/$1" ;;
      esac
    }
    for set in default heavy val val2 clean; do
      if [ -z "$(set_scenes "$set" 2>/dev/null || true)" ]; then
        echo "quality: no $set scenes under $target (write them with: scripts/quality.sh sets $target)" >&2
        exit 1
      fi
    done
    for set in default heavy val val2 clean; do
      mkdir -p "$work/total/$set"
      for d in $(set_scenes "$set"); do
        "$cm" map "$d/scan.lcmlog" --format lcmlog --ground-truth "$d/ground_truth.json" --json \
          --quiet "$@" >"$work/total/$set/$(basename "$d").json" &
        # Two scenes at a time (the machines here have two cores).
        while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n; done
      done
    done
    while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n; done  # each job's status, under set -e
    sum=0
    for set in default heavy val val2 clean; do
      files=("$work/total/$set"/*.json)
      n="$(jq -s 'map(.objects_split + .objects_missed + .instances_over_merged) | add' "${files[@]}")"
      jq -s -r --arg set "$set" --arg n "$n" '
        "\($set): \($n)  (\(map(.objects_split) | add) split, \(map(.objects_missed) | add) " +
        "missed, \(map(.instances_over_merged) | add) over-merged; " +
        "\(map(.objects_evaluated) | add) objects, \(map(.instances_confirmed) | add) instances)"' \
        "${files[@]}"
      sum=$((sum + n))
    done
    echo "total $sum"
    ;;
  *)
    echo "quality: unknown command $cmd" >&2
    exit 2
    ;;
esac
