#!/usr/bin/env bash
# Sets up, builds and runs every test: once in a normal build, once under
# AddressSanitizer + UndefinedBehaviorSanitizer, the concurrent parts' tests
# under ThreadSanitizer (scripts/tsan.sh), then every libFuzzer target for
# FUZZ_SECONDS (60) each with its saved regression inputs.
#
#   bash scripts/test.sh            # every pass
#   SKIP_SANITIZERS=1 bash scripts/test.sh   # no sanitizer pass
#   SKIP_TSAN=1 bash scripts/test.sh         # no ThreadSanitizer pass
#   SKIP_FUZZ=1 bash scripts/test.sh         # no fuzzing
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

# The viewer's browser test needs Chromium and PIL (release build only).
GRASPFLOW_EXTRA_PACKAGES="chromium python3-pil ${GRASPFLOW_EXTRA_PACKAGES:-}" \
  bash scripts/setup.sh build -DGRASPFLOW_REQUIRE_BROWSER_TEST=ON
ctest --test-dir build --output-on-failure --parallel "$jobs"

if [ "${SKIP_SANITIZERS:-0}" != "1" ]; then
  # -g1 (line tables): sanitizer reports keep file:line, and the build is a
  # third faster than with full debug info (ransac.cc under ASan: 119 -> 79 s).
  bash scripts/setup.sh build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRASPFLOW_SANITIZE=ON \
    -DGRASPFLOW_BUILD_BENCH=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure --parallel "$jobs"
fi

if [ "${SKIP_TSAN:-0}" != "1" ]; then
  bash scripts/tsan.sh build-tsan
fi

if [ "${SKIP_FUZZ:-0}" != "1" ]; then
  bash scripts/fuzz.sh "${FUZZ_SECONDS:-60}"
fi
