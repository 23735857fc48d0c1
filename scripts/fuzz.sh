#!/usr/bin/env bash
# Coverage-guided fuzzing with libFuzzer (clang): builds the libFuzzer targets of tests/fuzz/ in
# their own build directory and runs each for a bounded time over its built-in seeds plus
# tests/fuzz/regressions/<target>/. Exits non-zero when a target crashes, leaks, hangs or runs
# out of memory, after printing the input and copying it where CI keeps it.
#
#   scripts/fuzz.sh [--seconds N] [--build-dir DIR] [--target frame_decoder|config_loader]...
#
# N: seconds per target (default 60). DIR: default build-fuzz. Default: both targets.
# CHANGEMON_SKIP_FUZZ=1 skips everything, except when CI=true.
# CHANGEMON_FUZZ_ARTIFACTS=DIR: where failing inputs are copied (default DIR/artifacts).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=60
build_dir=build-fuzz
targets=()
usage() {
  echo "usage: scripts/fuzz.sh [--seconds N] [--build-dir DIR] [--target frame_decoder|config_loader]..." >&2
  exit 2
}
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) [ $# -ge 2 ] || usage; seconds=$2; shift 2 ;;
    --build-dir) [ $# -ge 2 ] || usage; build_dir=$2; shift 2 ;;
    --target) [ $# -ge 2 ] || usage; targets+=("$2"); shift 2 ;;
    *) usage ;;
  esac
done
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: --seconds needs a positive integer, got '$seconds'" >&2; exit 2; }
[ ${#targets[@]} -gt 0 ] || targets=(frame_decoder config_loader)
for t in "${targets[@]}"; do
  case "$t" in
    frame_decoder | config_loader) ;;
    *) echo "fuzz: unknown target '$t' (frame_decoder or config_loader)" >&2; exit 2 ;;
  esac
done

if [ -n "${CHANGEMON_SKIP_FUZZ:-}" ] && [ "${CHANGEMON_SKIP_FUZZ}" != 0 ]; then
  if [ "${CI:-}" = "true" ]; then
    echo "fuzz: CHANGEMON_SKIP_FUZZ is ignored in CI (CI=true)" >&2
  else
    echo "fuzz: skipped (CHANGEMON_SKIP_FUZZ=$CHANGEMON_SKIP_FUZZ)"
    exit 0
  fi
fi

# --- toolchain: clang and its libFuzzer runtime (Debian: clang, libclang-rt-14-dev) ---
for tool in clang++ cmake; do
  command -v "$tool" >/dev/null || {
    echo "fuzz: $tool not found; install it (scripts/setup.sh installs clang and libclang-rt-14-dev)" >&2
    exit 1
  }
done
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' \
  >"$probe/probe.cpp"
if ! clang++ -fsanitize=fuzzer,address,undefined "$probe/probe.cpp" -o "$probe/probe" \
  >"$probe/log" 2>&1; then
  cat "$probe/log" >&2
  echo "fuzz: clang++ cannot link a libFuzzer target: the libFuzzer/sanitizer runtime" \
    "($(clang++ -print-resource-dir)/lib/linux/libclang_rt.fuzzer-$(uname -m).a) is missing;" \
    "install libclang-rt-14-dev (scripts/setup.sh does)" >&2
  exit 1
fi

# --- build only the libFuzzer targets and their seed writers ---
# CXX is only read when the directory is configured the first time.
cache="$build_dir/CMakeCache.txt"
if [ -f "$cache" ] && ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++' "$cache"; then
  echo "fuzz: $build_dir was configured with another compiler than clang++; remove it or pass --build-dir" >&2
  exit 1
fi
build_targets=()
for t in "${targets[@]}"; do build_targets+=("${t}_fuzz" "${t}_fuzz_seeds"); done
log="$probe/build.log"
start=$SECONDS
if ! { CXX=clang++ cmake -S . -B "$build_dir" -DCHANGEMON_FUZZ=ON -DCHANGEMON_FUZZ_SANITIZERS=OFF \
         -DCHANGEMON_BUILD_TESTS=ON &&
       cmake --build "$build_dir" -j"$(nproc)" --target "${build_targets[@]}"; } >"$log" 2>&1; then
  cat "$log" >&2
  echo "fuzz: build failed" >&2
  exit 1
fi
echo "fuzz: built ${build_targets[*]} in $((SECONDS - start)) s ($build_dir)"

# --- run ---
artifacts=${CHANGEMON_FUZZ_ARTIFACTS:-$build_dir/artifacts}
failed=()
for t in "${targets[@]}"; do
  bin="$build_dir/tests/fuzz/${t}_fuzz"
  work="$build_dir/fuzz-run/$t"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/crashes"
  "$build_dir/tests/fuzz/${t}_fuzz_seeds" "$work/corpus"
  inputs=("$work/corpus")
  regressions="tests/fuzz/regressions/$t"
  [ -d "$regressions" ] && inputs+=("$regressions")
  # New inputs go into the first (writable) corpus directory only; -seed=1 makes the mutation
  # sequence repeatable (the time bound still decides how far it gets).
  status=0
  "$bin" "${inputs[@]}" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -seed=1 \
    -artifact_prefix="$work/crashes/" -print_final_stats=1 >"$work/fuzz.log" 2>&1 || status=$?
  last=$(grep -E '^#[0-9]+' "$work/fuzz.log" | tail -n 1 || true)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/fuzz.log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/fuzz.log")
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' <<<"$last" || true)
  corp=$(grep -o 'corp: [0-9]*' <<<"$last" | cut -d' ' -f2 || true)
  # Failing inputs: crash-, leak-, timeout-, oom- (slow-unit- files are only a note).
  mapfile -t found < <(find "$work/crashes" -type f ! -name 'slow-unit-*' | sort)
  if [ "$status" -eq 0 ] && [ ${#found[@]} -eq 0 ]; then
    echo "fuzz: $t: ${runs:-?} runs in ${seconds} s (${rate:-?} exec/s), ${cov:-no coverage line}, corpus ${corp:-?} inputs: no crash"
    continue
  fi
  failed+=("$t")
  # The report is at the end of the log, after the progress lines.
  echo "fuzz: $t FAILED (exit $status) after ${runs:-?} runs; the fuzzer's report:" >&2
  grep -v -E '^#[0-9]+[[:space:]]' "$work/fuzz.log" | tail -n 80 >&2
  mkdir -p "$artifacts/$t"
  for f in "${found[@]}"; do
    keep="$artifacts/$t/$(basename "$f")"
    cp "$f" "$keep"
    echo "fuzz: $t: failing input $f ($(wc -c <"$f") bytes), copied to $keep" >&2
    echo "  base64: $(base64 -w0 "$f")" >&2
    echo "  hex:    $(od -An -v -tx1 "$f" | tr -d ' \n')" >&2
    echo "  replay: $bin $f" >&2
    for old in "$regressions"/*; do
      [ -f "$old" ] && cmp -s "$f" "$old" && echo "fuzz: $t: that is regression input $old: the old bug is back" >&2
    done
  done
  [ ${#found[@]} -gt 0 ] || echo "fuzz: $t: no input was written; the log is $work/fuzz.log" >&2
  echo "fuzz: fix the bug, then add the input to tests/fuzz/regressions/$t/ under a name that" \
    "says what it was (see tests/fuzz/regressions/README.md): ctest's fuzz_${t}_* smoke tests" \
    "replay it on every build from then on" >&2
done
[ ${#failed[@]} -eq 0 ] || { echo "fuzz: failed: ${failed[*]}" >&2; exit 1; }
