#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan, tests/fuzz) and runs
# each for SECONDS, then every saved regression input once; FUZZ_JOBS targets
# at a time (default: one per core).
#
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]     # default 60 s, every target
#
# Corpora start from tests/fuzz/seeds/NAME (TARGET without fuzz_) plus the repository's own files of
# that kind (graphs, scenes, PNGs); they grow in a temporary folder, never in
# the checkout. A crash, leak, timeout (10 s) or memory blow-up (2.5 GB) fails
# the run; the input is kept under $FUZZ_OUT (default: the temporary folder)
# and its path printed. Turn it into a regression input by copying it to
# tests/data/fuzz/TARGET/ with the fix. Prints one line per target:
# runs, coverage, corpus size, result; on a failure, the sanitizer's report
# and the input in base64 (a CI log is all there is of a CI machine's run).
# The fuzzers' random source is seeded: FUZZ_SEED (default 1), so a run is
# repeatable on the same build.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
shift || true
targets=("$@")
every=(fuzz_graph fuzz_set fuzz_tum fuzz_png fuzz_pcd fuzz_scene)
[ ${#targets[@]} -gt 0 ] || targets=("${every[@]}")

build=${FUZZ_BUILD_DIR:-build-fuzz}
# Only the fuzzers and the libraries they link (not the viewer or eval).
GRASPFLOW_EXTRA_PACKAGES="clang-14 libfuzzer-14-dev" GRASPFLOW_BUILD_TARGETS="${every[*]}" \
  bash scripts/setup.sh "$build" -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DGRASPFLOW_FUZZ=ON -DGRASPFLOW_WERROR=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"

work=$(mktemp -d -t graspflow_fuzz.XXXXXX)
root=$(pwd)
case "$build" in /*) ;; *) build="$root/$build" ;; esac
# The targets run in a scratch folder: whatever a fuzzed graph names as an
# output lands there, never in the checkout.
mkdir -p "$work/cwd"
out=${FUZZ_OUT:-$work/findings}
case "$out" in /*) ;; *) out="$root/$out" ;; esac
mkdir -p "$out"

# The repository's own inputs of each kind, added to the seeds.
extra_seeds() {
  case "$1" in
    fuzz_graph) ls graphs/*.yaml graphs/modes/*.yaml tests/data/modules/*.yaml ;;
    fuzz_scene) ls configs/scenes/*.yaml configs/scenes/sweeps/*.yaml ;;
    fuzz_png) ls tests/data/tum_table3/depth/*.png ;;
    *) ;;
  esac
}
max_len() {
  case "$1" in
    fuzz_png) echo 65536 ;;
    fuzz_pcd) echo 16384 ;;
    *) echo 8192 ;;
  esac
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=0
# One target: fuzzes it, runs its regression inputs, and writes its summary
# line (and on a failure the report) to $work/$t.summary; exit 1 on a failure.
run_target() {
  local t=$1 bin="$build/tests/fuzz/$1" corpus="$work/corpus/$1" log="$work/$1.log"
  local seeds="tests/fuzz/seeds/${t#fuzz_}" result=ok rc=0 f
  mkdir -p "$corpus"
  if [ -d "$seeds" ]; then cp "$seeds"/* "$corpus"/; fi
  for f in $(extra_seeds "$t"); do cp "$f" "$corpus/$(echo "$f" | tr / _)"; done
  [ -n "$(ls "$corpus")" ] || { echo "$t: no seeds ($seeds, extra_seeds)"; return 2; }
  if ! (cd "$work/cwd" && "$bin" -seed="${FUZZ_SEED:-1}" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2560 \
      -max_len="$(max_len "$t")" -print_final_stats=1 -artifact_prefix="$out/$t-" "$corpus") > "$log" 2>&1; then
    result="FAILED: $(ls "$out"/"$t"-* 2>/dev/null | head -1)"
    rc=1
  fi
  # Saved regression inputs: each must run clean.
  if [ -d "tests/data/fuzz/$t" ] && ls tests/data/fuzz/"$t"/* > /dev/null 2>&1; then
    if ! (cd "$work/cwd" && "$bin" -timeout=10 -rss_limit_mb=2560 "$root"/tests/data/fuzz/"$t"/*) >> "$log" 2>&1; then
      result="FAILED on a regression input (tests/data/fuzz/$t)"
      rc=1
    fi
  fi
  local runs cov first crash
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  printf '%-11s %10s %8s %8s  %s\n' "$t" "${runs:-?}" "${cov:-?}" "$(ls "$corpus" | wc -l)" "$result"
  if [ "$result" != ok ]; then
    echo "---- $t: the sanitizer's report (all of it: $log)"
    first=$(grep -n -m1 -E '^==[0-9]+== ?ERROR|runtime error:|deadly signal|Timeout|out-of-memory' \
      "$log" | cut -d: -f1 || true)
    first=${first:-1}
    sed -n "$((first > 5 ? first - 5 : 1)),$((first + 80))p" "$log"
    crash=$(ls "$out"/"$t"-* 2>/dev/null | head -1 || true)
    if [ -n "$crash" ]; then
      echo "---- $t: the input ($(wc -c < "$crash") bytes), base64; decode with base64 -d"
      base64 "$crash" | head -c 20000
      echo
    fi
  fi
  return "$rc"
}

# libFuzzer runs one thread per target: FUZZ_JOBS targets (default: one per
# core) run side by side, each for the full SECONDS, and the summaries are
# printed in the targets' order.
jobs=${FUZZ_JOBS:-$(nproc)}
printf '%-11s %10s %8s %8s  %s\n' target runs cov corpus result
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  { rc=0; run_target "$t" > "$work/$t.summary" 2>&1 || rc=$?; echo "$rc" > "$work/$t.rc"; } &
done
wait
for t in "${targets[@]}"; do
  cat "$work/$t.summary"
  [ "$(cat "$work/$t.rc" 2>/dev/null)" = 0 ] || failed=1
done
[ "$failed" = 0 ] && rm -rf "$work/corpus"
exit "$failed"
