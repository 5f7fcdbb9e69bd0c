#!/usr/bin/env bash
# Installs the Debian packages canyon-cosim needs, only those missing (fast when all are there).
# Run as root (or with sudo available). Safe to run repeatedly.
set -euo pipefail

PACKAGES=(
  cmake g++ make pkg-config          # toolchain
  sumo                               # SUMO 1.15: sumo, netconvert, libsumocpp, libtracicpp, headers
  libeigen3-dev                      # linear algebra
  libboost-program-options-dev       # cosim command line and .ini parsing
  libtinyxml2-dev                    # building polygon files
  zlib1g-dev                         # compressed MATLAB v5 files of recorded trajectories
  libgtest-dev libbenchmark-dev      # tests and benchmarks
  xvfb                               # tests: the sumo-gui live view on a virtual display
  libhdf5-dev                        # datasets and records (C++ API)
  nlohmann-json3-dev                 # summary.json, sweep job lists and sweep.json
  libnlopt-dev                       # cosim calibrate-driver: the fit's optimiser
  libtorch-dev libopenblas0-openmp   # VO-ChAT / VP-ChAT (OpenBLAS: ~12x faster than reference BLAS)
  python3 python3-matplotlib python3-h5py  # plots
  libns3-dev ns3 libgsl-dev          # the ns-3 3.37 adapter (adapters/ns3; ns3: the CMake package's
                                     # helper programs, libgsl-dev: libns3-spectrum's link line)
  pybind11-dev python3-pybind11 python3-numpy python3-pytest  # the Python module and its tests
  python3-torch                      # the Python loader's PyTorch Dataset and the example
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
