#!/usr/bin/env bash
# Installs every Debian package FIRES needs (only the missing ones) and builds the project.
#   tools/setup.sh [--sanitize] [--build-dir DIR] [--build-type TYPE] [--no-build] [--quiet]
# Idempotent: when everything is present it prints nothing but the build's own summary.
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=build
build_type=Release
sanitize=OFF
benchmarks=ON
do_build=1
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=ON; benchmarks=OFF; build_dir=build-asan; build_type=RelWithDebInfo ;;
    --build-dir=*) build_dir=${arg#*=} ;;
    --build-type=*) build_type=${arg#*=} ;;
    --no-build) do_build=0 ;;
    -h|--help) sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake ninja-build pkg-config ccache git
  libeigen3-dev libopencv-dev libzmq3-dev cppzmq-dev libyaml-cpp-dev doctest-dev
  libopenmesh-dev libbluetooth-dev libv4l-dev flatbuffers-compiler libflatbuffers-dev
  libsqlite3-dev sqlite3 libspdlog-dev libfmt-dev libcli11-dev nlohmann-json3-dev
  libsuitesparse-dev libglfw3-dev libimgui-dev libgl-dev xvfb xauth x11-utils libxwiimote-dev
  libegl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri libpng-dev
  clang libclang-rt-14-dev procps libosd-dev clang-format-14
)
missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "setup.sh: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo=sudo
  fi
  echo "setup.sh: installing ${#missing[@]} missing package(s): ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

((do_build)) || exit 0
generator=()
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  command -v ninja >/dev/null && generator=(-G Ninja)
fi
cmake -S . -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE="$build_type" -DFIRES_SANITIZE="$sanitize" \
  -DFIRES_BUILD_BENCHMARKS="$benchmarks" >/dev/null
cmake --build "$build_dir" -j"$(nproc)" 2>&1 | grep -vE '^\[[0-9]+/[0-9]+\] ' || true
# grep hides the per-file progress; the build's exit status is what counts.
cmake --build "$build_dir" -j"$(nproc)" >/dev/null
