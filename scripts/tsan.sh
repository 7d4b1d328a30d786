#!/usr/bin/env bash
# ThreadSanitizer pass: the tests of graspflow's concurrent parts in a
# -fsanitize=thread build.
#
#   bash scripts/tsan.sh [BUILD_DIR]            # default build-tsan
#
# ThreadSanitizer only sees synchronization in code it instrumented, and
# Debian's libtbb is not instrumented: its task hand-offs (atomics inside
# libtbb.so) are invisible, so every message passed from one flow-graph node
# to the next would be reported as a race. This script therefore builds
# oneTBB itself with -fsanitize=thread (oneTBB's own TBB_SANITIZE option) from
# Debian's source package of exactly the installed libtbb-dev version, once,
# into BUILD_DIR/_tbb, and links the TSan build against it. The source is
# fetched with a private apt state under BUILD_DIR/_tbb/apt (deb-src entries
# made from the system's deb entries); the system's apt configuration is not
# changed. A report fails the pass (halt_on_error); tests/tsan.supp suppresses
# reports inside third-party libraries only, each with its reason.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${1:-build-tsan}
case "$build" in /*) ;; *) build="$root/$build" ;; esac

sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
need=()
for p in g++ cmake ninja-build dpkg-dev xz-utils libtbb-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})); then
  echo "tsan: installing ${need[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

version=$(dpkg-query -W -f='${Version}' libtbb-dev)
tbb=$build/_tbb
prefix=$tbb/install
if [ "$(cat "$prefix/VERSION" 2>/dev/null || true)" != "$version" ]; then
  echo "tsan: building oneTBB $version with -fsanitize=thread (Debian source)"
  rm -rf "$tbb"
  mkdir -p "$tbb/apt/lists/partial" "$tbb/apt/parts" "$tbb/apt/archives/partial" "$tbb/src"
  # deb-src entries for every deb entry the system has (deb822 and one-line).
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    sed -E 's/^Types:.*$/Types: deb-src/' "$f" > "$tbb/apt/parts/$(basename "$f")"
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    sed -nE 's/^[[:space:]]*deb[[:space:]]/deb-src /p' "$f" > "$tbb/apt/parts/$(basename "$f")"
  done
  apt_opts=(-o "Dir::Etc::SourceList=/dev/null" -o "Dir::Etc::SourceParts=$tbb/apt/parts"
            -o "Dir::State::Lists=$tbb/apt/lists" -o "Dir::Cache::Archives=$tbb/apt/archives"
            -o "Debug::NoLocking=1")
  apt-get "${apt_opts[@]}" update -qq
  (cd "$tbb/src" && apt-get "${apt_opts[@]}" source --download-only -qq "onetbb=$version")
  dsc=$(ls "$tbb"/src/onetbb_*.dsc)
  dpkg-source --no-check -x "$dsc" "$tbb/src/onetbb" > /dev/null
  cmake -S "$tbb/src/onetbb" -B "$tbb/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF \
    -DTBBMALLOC_BUILD=OFF -DCMAKE_INSTALL_PREFIX="$prefix" > "$tbb/configure.log"
  cmake --build "$tbb/build" --parallel "$(nproc)" > "$tbb/build.log"
  cmake --install "$tbb/build" > /dev/null
  echo "$version" > "$prefix/VERSION"
fi
tbb_dir=$(dirname "$(ls "$prefix"/lib*/cmake/TBB/TBBConfig.cmake)")

# The test discovery at build time runs the binaries too.
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:history_size=4:suppressions=$root/tests/tsan.supp"
# -g1 (line tables): reports keep file:line; the build is a third faster.
bash scripts/setup.sh "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRASPFLOW_TSAN=ON \
  -DGRASPFLOW_BUILD_BENCH=OFF -DTBB_DIR="$tbb_dir" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"

# The binaries must run on the instrumented libtbb, not Debian's.
linked=$(ldd "$build/tests/graspflow_tests" "$build/apps/graspflow" | grep libtbb || true)
if [ "$(grep -c "$prefix" <<< "$linked")" != 2 ]; then
  echo "tsan: the tests and the CLI must run on $prefix/lib/libtbb, they run on:" >&2
  echo "$linked" >&2
  exit 1
fi

# The TSan build's graspflow_tests holds the tests of the concurrent parts
# (tests/CMakeLists.txt): the executor (ordered delivery, backpressure,
# faults, the profile), the gate and its switching, tracking, nodes and sinks,
# graph building, and the CLI's runs over them (signals, exit codes).
# TSAN_TESTS=REGEX runs a subset.
filter=()
[ -z "${TSAN_TESTS:-}" ] || filter=(-R "$TSAN_TESTS")
ctest --test-dir "$build" --output-on-failure --parallel "$(nproc)" "${filter[@]}"
