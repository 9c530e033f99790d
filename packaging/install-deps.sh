#!/usr/bin/env bash
# Installs every Debian 12 package that Burrow's build, tests and demo need.
# Idempotent: when everything is present it prints nothing and exits 0.
# Run as root or with sudo available; set BURROW_DEPS_DRY_RUN=1 to only list what is missing.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config ccache clang-format git file dpkg-dev
  # GUI: Qt 6 widgets, OpenGL widgets (CMake files), charts
  qt6-base-dev libqt6opengl6-dev qt6-charts-dev libxkbcommon-dev libgl-dev
  # scene
  libvtk9-dev
  # core
  libinsighttoolkit5-dev libopenvdb-dev libboost-iostreams-dev libhdf5-dev libeigen3-dev
  libtbb-dev libtiff-dev zlib1g-dev libqhull-dev libnanoflann-dev
  # CLI, config, logging
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev libspdlog-dev
  # tests and benchmarks
  libgtest-dev libbenchmark-dev
  # desktop-integration checks
  appstream desktop-file-utils libxml2-utils
  # display for GUI and render tests, movies
  xvfb xauth libgl1-mesa-dri ffmpeg
  # independent implementations for cross-checks
  python3 python3-numpy python3-scipy python3-skimage python3-tifffile python3-h5py
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

[ ${#missing[@]} -eq 0 ] && exit 0

if [ "${BURROW_DEPS_DRY_RUN:-0}" = 1 ]; then
  printf '%s\n' "${missing[@]}"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps.sh: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi

echo "install-deps.sh: installing ${#missing[@]} Debian packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps.sh: done"
