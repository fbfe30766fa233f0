#!/usr/bin/env bash
# Installs exactly the Debian 12 packages libdms needs to build, test and fuzz.
# Idempotent and non-interactive; must run as root (or through sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config   # toolchain
  clang libclang-rt-14-dev                          # libFuzzer + sanitizer runtimes (fuzz targets)
  libembree-dev                                     # Embree 3: BVH and ray queries (host only)
  libopenexr-dev                                    # OpenEXR 3: image output and EXR environment maps
  libcgal-dev                                       # CGAL 5.5: point sets, kd-tree spatial search
  libceres-dev                                      # Ceres 2.1: profile fitting (dms_fit only)
  libtbb-dev                                        # oneTBB: parallel loops
  libeigen3-dev                                     # Eigen 3 (Ceres and CGAL want it)
  libgtest-dev googletest                           # GoogleTest
  libpng-dev                                        # PNG previews
  zlib1g-dev                                        # zlib: compressed .ply.gz meshes
  nlohmann-json3-dev                                # JSON (profile files, stats)
  libcli11-dev                                      # CLI11: command-line parsing (dms_render)
  python3-matplotlib                                # dms_fit --plot and benchmark plots
)

if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then exec sudo -E bash "$0" "$@"; fi
  echo "install-deps: must run as root to install Debian packages" >&2
  exit 1
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
