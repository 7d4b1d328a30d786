#!/usr/bin/env bash
# Installs the Debian 12 packages graspflow needs (only the missing ones),
# then configures and builds. Idempotent: a second run only rebuilds.
#
#   bash scripts/setup.sh [BUILD_DIR] [extra cmake args...]
# Environment: CI=true turns on -Werror; GRASPFLOW_EXTRA_PACKAGES adds
# packages to install (space-separated); GRASPFLOW_BUILD_TARGETS builds only
# these targets and what they need (space-separated; default: all).
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=${1:-build}
shift || true

packages=(
  g++ cmake ninja-build pkg-config
  libtbb-dev libpcl-dev libeigen3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev libpng-dev
  libfreenect-dev libfreenect0.5 libopenni2-dev
  librosbag-storage-dev libsensor-msgs-dev libwebsocketpp-dev
  cyclonedds-dev cyclonedds-tools
  pybind11-dev python3-dev python3-numpy
)
# Extra packages for one build (scripts/fuzz.sh: clang-14 libfuzzer-14-dev).
read -r -a extra <<< "${GRASPFLOW_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B "$build_dir" -G Ninja -DGRASPFLOW_WERROR="$werror" "$@"
read -r -a build_targets <<< "${GRASPFLOW_BUILD_TARGETS:-}"
cmake --build "$build_dir" --parallel "$(nproc)" ${build_targets[@]:+--target "${build_targets[@]}"}
