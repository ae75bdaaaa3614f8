#!/usr/bin/env bash
# Installs the Debian 12 packages mimic builds with, where missing (needs root or sudo).
# Why each is here: see "Dependencies" in README.md.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  python3           # scripts/readme_tables.py: the README's tables from docs/*.json, checked by test.sh
  libopenmesh-dev   # half-edge mesh and its I/O
  libeigen3-dev     # dense and sparse linear algebra
  libflann-dev liblz4-dev  # kd-tree radius search (FLANN's C++ API needs lz4)
  libsuitesparse-dev libopenblas-dev  # CHOLMOD sparse Cholesky, on an optimised BLAS
  libcli11-dev      # command line
  nlohmann-json3-dev  # reports and camera.json
  libpng-dev        # 16-bit depth images
  libtinygltf-dev   # glTF 2.0: the animated A.glb of a sequence
  doctest-dev       # tests
  libdlib-dev libdlib-data  # the base-point detector: dlib's face detector and its 68-point model
  librsvg2-dev      # librsvg: the SVG pictures rendered to PNG in-process (mimic picture -o x.png)
  librsvg2-bin      # rsvg-convert: the bench's SVG plots as the README's PNGs (docs only)
  chromium          # the viewer's test: the page in a real, headless browser
  clang libclang-rt-14-dev libomp-dev  # libFuzzer targets (scripts/fuzz.sh): clang, its sanitizer runtimes, its OpenMP
)
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
# The viewer page's JavaScript: three.js and the esbuild that bundles it into mimic, at the
# versions viewer/package-lock.json pins. Only when missing or older than the lock file.
# Debian's nodejs and npm where no node is installed (another node, such as NodeSource's,
# brings its own npm, which Debian's npm package would conflict with).
viewer="$(dirname "$0")/../viewer"
if ! command -v npm >/dev/null; then
  echo "installing: nodejs npm"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
if [ ! -x "$viewer/node_modules/.bin/esbuild" ] || [ "$viewer/package-lock.json" -nt "$viewer/node_modules/.package-lock.json" ]; then
  echo "installing the viewer's npm packages (three, esbuild)"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error)
fi
