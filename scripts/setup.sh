#!/usr/bin/env bash
# Installs the Debian 12 packages claydem needs, builds it, and then runs either the quickstart
# demonstration or the whole test suite. It is the only entry point the README documents:
#
#   bash scripts/setup.sh quickstart     # install, build, run the main job
#   bash scripts/setup.sh test           # install, build, run every test (also under ASan/UBSan)
#
# Installing is skipped for packages already present, so a second call only rebuilds.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ ninja-build pkg-config
          libsundials-dev libeigen3-dev libgsl-dev libhdf5-dev
          libgtest-dev libbenchmark-dev
          libtomlplusplus-dev libcli11-dev libfmt-dev libmuparser-dev libopenmpi-dev openmpi-bin
          python3 python3-numpy python3-matplotlib python3-h5py)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: these Debian packages are missing and installing them needs root: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc)
# A unity build (sources compiled 8 to a translation unit) halves a fresh build here: 51 s
# against 117 s on 2 cores (bench/RESULTS.md). A developer's own build directory, where one
# file changes at a time, is better without it.
build() {  # build DIR TARGET [extra cmake args...]; TARGET "all" builds every test and benchmark
  local dir=$1 target=$2; shift 2
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_UNITY_BUILD=ON \
    -DCMAKE_UNITY_BUILD_BATCH_SIZE=8 "$@" >/dev/null
  cmake --build "$dir" -j "$jobs" --target "$target"
}

mode=${1:-quickstart}
case "$mode" in
  quickstart)
    build build claydem  # only the program the quickstart runs
    ./scripts/quickstart.sh build/claydem
    ;;
  test)
    # ctest runs two tests at once and most of them run two OpenMP threads: threads that spin
    # while they wait take the core from the other test. Passive waiting: the Release suite in
    # 174 s instead of 192 s here (bench/RESULTS.md); no result depends on it.
    export OMP_WAIT_POLICY=passive
    build build all
    (cd build && ctest --output-on-failure -j "$jobs")
    echo "setup: rebuilding with AddressSanitizer and UndefinedBehaviorSanitizer"
    # (-g1: line tables, all a sanitizer's report needs, and a quicker build than -g.)
    build build-asan all -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCLAYDEM_SANITIZE=ON \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
    (cd build-asan && ctest --output-on-failure -j "$jobs")
    ;;
  *)
    echo "setup: unknown mode '$mode'; allowed: quickstart, test" >&2
    exit 2
    ;;
esac
