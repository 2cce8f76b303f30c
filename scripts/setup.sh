#!/usr/bin/env bash
# Installs the Debian 12 packages brickray needs when they are missing (apt-get, as root);
# otherwise prints the exact apt-get line and fails. Sourced by demo.sh and test.sh.
set -euo pipefail

BRICKRAY_PACKAGES=(
  g++ cmake make pkg-config lld                                  # lld: faster links
  libepoxy-dev libegl-dev libegl1 libegl-mesa0 libgl1-mesa-dri   # headless GL 4.5 (llvmpipe)
  libglm-dev nlohmann-json3-dev libcli11-dev
  libopenimageio-dev                                             # PNG / EXR / TIFF
  libzstd-dev liblz4-dev libxxhash-dev zlib1g-dev libtbb-dev      # bricking: codecs, checksums, threads
  libopenvdb-dev libboost-iostreams-dev                          # OpenVDB input (boost: undeclared dependency)
  libglfw3-dev libimgui-dev libstb-dev                           # brickray view (imgui needs stb)
  xvfb xauth                                                     # the viewer's test: xvfb-run
  libgtest-dev clang-format                                      # tests; the format check
  clang                                                          # the fuzz preset (libFuzzer)
  libhdf5-dev python3-h5py                                       # HDF5 input (BigDataViewer, Imaris); tests write it
  libopenmpi-dev openmpi-bin                                     # mpirun -np N brickray render
  libblosc-dev python3-zarr python3-numcodecs                    # OME-Zarr input (blosc); tests write it
  libgdcm-dev python3-pydicom                                    # DICOM input (GDCM); tests read its files
)

brickray_missing_packages() {
  local missing=() p
  for p in "${BRICKRAY_PACKAGES[@]}"; do
    [ "$p" = "#" ] && continue
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  echo "${missing[@]:-}"
}

brickray_install_packages() {
  local missing
  missing=$(brickray_missing_packages)
  [ -z "$missing" ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "brickray needs these Debian packages. Install them with:" >&2
    echo "  sudo apt-get install -y --no-install-recommends $missing" >&2
    exit 1
  fi
  echo "Installing: $missing" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >&2
  # shellcheck disable=SC2086
  apt-get install -y -q --no-install-recommends $missing >&2
}

brickray_build() {  # brickray_build PRESET [CMAKE -D OPTIONS...]
  cmake --preset "$1" "${@:2}" >/dev/null
  cmake --build --preset "$1" -j "$(nproc)"
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  brickray_install_packages
fi
