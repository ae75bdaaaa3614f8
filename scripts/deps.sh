#!/usr/bin/env bash
# Installs the Debian 12 packages mimic builds with, where missing (needs root or sudo).
# Why each is here: see "Dependencies" in README.md.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libopenmesh-dev   # half-edge mesh and its I/O
  libeigen3-dev     # dense and sparse linear algebra
  libflann-dev liblz4-dev  # kd-tree radius search (FLANN's C++ API needs lz4)
  libsuitesparse-dev libopenblas-dev  # CHOLMOD sparse Cholesky, on an optimised BLAS
  libcli11-dev      # command line
  nlohmann-json3-dev  # reports and camera.json
  libpng-dev        # 16-bit depth images
  libtinygltf-dev   # glTF 2.0: the animated A.glb of a sequence
  doctest-dev       # tests
  librsvg2-bin      # rsvg-convert: SVG snapshots to PNG (docs only)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
