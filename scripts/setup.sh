#!/usr/bin/env bash
# Installs everything mpe needs on Debian 12 (idempotent: re-running is a no-op
# once the packages are present). Run as root or with sudo available.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libnanoflann-dev libvtk9-dev catch2 libtomlplusplus-dev
  zlib1g-dev pybind11-dev python3 python3-dev python3-venv
  # Mesa's EGL: off-screen snapshots (mpe.plot) without an X server
  libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1
)

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
apt_install() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}
apt_install "${packages[@]}"

# Python side, for the interpreter on PATH (the one CMake builds the module
# for): numpy, pyvista (with pip's VTK), matplotlib, pytest and Dask's
# distributed scheduler (python -m mpe sweep) from PyPI.
# Where the system Python refuses pip (PEP 668), Debian's own packages serve
# what they can and pip adds pyvista beside them.
if ! python3 -c "import numpy, pytest, matplotlib, pyvista, dask.distributed" 2>/dev/null; then
  stdlib=$(python3 -c 'import sysconfig; print(sysconfig.get_path("stdlib"))')
  if [ -e "$stdlib/EXTERNALLY-MANAGED" ]; then
    apt_install python3-pip python3-numpy python3-pytest python3-matplotlib
    python3 -m pip install --quiet --disable-pip-version-check --break-system-packages pyvista "dask[distributed]"
  else
    python3 -m pip --version >/dev/null 2>&1 || apt_install python3-pip
    python3 -m pip install --quiet --disable-pip-version-check numpy pyvista matplotlib pytest "dask[distributed]"
  fi
fi
echo "setup: all build dependencies present"
