#!/usr/bin/env bash
# Installs what is missing (Debian packages, idempotent), then configures and builds mmt.
#   scripts/setup.sh [build-type]     build-type: Release (default) | Debug | RelWithDebInfo
#   scripts/setup.sh --deps-only      the packages only (scripts/fuzz.sh)
# Environment: MMT_BUILD_DIR (default build/<build-type, lower case>), MMT_JOBS (default: nproc),
#   MMT_CMAKE_ARGS (more configure options, e.g. "-DMMT_SANITIZE=ON", as scripts/test.sh does).
set -euo pipefail
cd "$(dirname "$0")/.."

# The libraries this field uses, all from Debian's packages (see docs/dependencies.md).
packages=(
  build-essential cmake ninja-build ccache git pkg-config
  libeigen3-dev libpcl-dev libcgal-dev libflann-dev libopencv-dev libceres-dev libvtk9-dev
  libpng-dev libx11-dev libopencv-contrib-dev libtomlplusplus-dev libpugixml-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  xvfb xauth ffmpeg
  libopenmpi-dev openmpi-bin
  clang libclang-rt-14-dev clang-format
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} missing package(s): ${missing[*]}"
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} packages present"
fi

if [[ "${1:-}" == "--deps-only" ]]; then exit 0; fi

build_type=${1:-Release}
build_dir=${MMT_BUILD_DIR:-build/${build_type,,}}
jobs=${MMT_JOBS:-$(nproc)}
launcher=()
if command -v ccache >/dev/null; then
  # scripts/ccache-launcher: paths relative to the checkout (CCACHE_BASEDIR) and no working
  # directory in the hash (CCACHE_NOHASHDIR; debug info, the sanitizer and fuzz builds' -g, would
  # put the checkout's path in every object's), so a second clone (CI's) reuses what this one
  # compiled, also when a build folder is rebuilt with a plain `ninja`.
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER="$PWD/scripts/ccache-launcher" -DCMAKE_C_COMPILER_LAUNCHER="$PWD/scripts/ccache-launcher")
  # Three builds (Release, sanitizers, fuzzing) outgrow ccache's default 5 GB.
  if [[ $(ccache -k max_size 2>/dev/null) == 5.0G ]]; then ccache -M 20G > /dev/null; fi
fi
read -r -a extra <<< "${MMT_CMAKE_ARGS:-}"

cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" "${launcher[@]}" "${extra[@]}"
cmake --build "$build_dir" -j "$jobs"
