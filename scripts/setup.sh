#!/usr/bin/env bash
# Set-up for a Debian 12 machine, idempotent: installs the Debian packages that are missing
# (as root), fetches the real test data into its cache, configures and builds NeuroGlow.
# Environment: NEUROGLOW_BUILD (build folder, default ./build), NEUROGLOW_DATA (data cache).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${NEUROGLOW_BUILD:-$root/build}

packages=(
  # toolchain (ccache: the package build reuses what the main build compiled)
  cmake g++ make pkg-config ccache
  # ParaView 5.11 with its SDK, and what paraview-dev's CMake config needs but does not pull in
  paraview paraview-dev python3-paraview
  libqt5svg5-dev qttools5-dev qttools5-dev-tools libqt5x11extras5-dev qtxmlpatterns5-dev-tools
  libqt5opengl5-dev mpi-default-dev libutfcpp-dev libgl2ps-dev libglew-dev libtheora-dev
  libgdal-dev libavformat-dev libavcodec-dev libavutil-dev libswscale-dev libnetcdf-dev
  liblz4-dev liblzma-dev libfreetype-dev libexpat1-dev libdouble-conversion-dev libboost-dev
  libjpeg-dev libpng-dev libtiff-dev zlib1g-dev
  # ITK (and the GDCM tools its CMake config lists), Eigen, CLI, JSON, tests
  libinsighttoolkit5-dev libgdcm-tools libeigen3-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libopenigtlink-dev libgdcm-dev libssl-dev
  # headless rendering and screenshots; independent references in test scripts
  xvfb xauth x11-utils imagemagick python3-nibabel python3-numpy python3-scipy python3-matplotlib
  python3-sklearn python3-pil
  # the fuzz targets (Testing/Fuzz): clang with libFuzzer and the sanitizer runtimes
  clang libclang-rt-14-dev
  # the conventions test: layout and function lengths (Testing/Scripts/check_conventions.sh)
  clang-format universal-ctags
  # the brain extraction's template at its default place (/usr/share/mricron/templates: ch2, ch2bet)
  mricron-data
  # peers the benchmarks run side by side (registration; DICOM conversion), DICOM fixtures
  elastix mrtrix3 dcm2niix python3-pydicom
  # a real PACS on loopback for the DICOM export's C-STORE test and benchmark; DICOM writing and sending
  orthanc libdcmtk-dev
  # the session report's test: a real browser for its screenshot, poppler's pdftotext for its PDF
  chromium poppler-utils
  # the client-server tests: mpiexec, for a pvserver of two MPI processes
  mpi-default-bin
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: run as root to install: ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

data=$("$root/Testing/Data/fetch-data.sh" | tail -n 1)
echo "setup: test data in $data"

# Paths relative to the source tree in ccache's keys, so that a build folder beside this one
# (the package's) finds these objects (scripts/package.sh sets the same).
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1
cmake -S "$root" -B "$build" -DNEUROGLOW_DATA_DIR="$data" -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
  -DCMAKE_C_COMPILER_LAUNCHER=ccache >/dev/null
cmake --build "$build" -j2
echo "setup: built in $build"
