#!/usr/bin/env bash
# Adds libdms's Integrator "dms" to a pbrt-v4 source tree and builds pbrt-v4's `pbrt`.
#
#   scripts/build-pbrt-v4.sh PBRT_V4_SRC BUILD_DIR
#
# PBRT_V4_SRC: a pbrt-v4 source tree (a recursive clone with its submodules, or a copy of one,
# with or without .git) at a commit whose files the patch recognises (tested: 5f7a606).
# BUILD_DIR: pbrt-v4's build directory (the result is BUILD_DIR/pbrt, as in any pbrt-v4 build);
# libdms is built and installed inside it (BUILD_DIR/libdms-build, BUILD_DIR/libdms-install).
#
# The script (idempotent; run it again after changing either tree):
#   1. checks that PBRT_V4_SRC is a pbrt-v4 tree it recognises, else stops with an error;
#   2. copies pbrt_integration/pbrt-v4/src/ (the integrator: dms.h, dms.cpp, dms_bridge.*,
#      dms.cmake) into PBRT_V4_SRC/src/ and applies pbrt_integration/pbrt-v4/patches/
#      pbrt-v4.patch (CMakeLists.txt, src/pbrt/scene.cpp, src/pbrt/cpu/integrators.cpp,
#      src/pbrt/cpu/render.cpp) unless it is applied already;
#   3. if src/pbrt/util/bluenoise.cpp or pmj02tables.cpp is missing (some snapshots lack these
#      generated tables), installs the stand-ins of pbrt_integration/pbrt-v4/stubs/ and says so
#      (what they change: pbrt_integration/pbrt-v4/README.md);
#   4. builds and installs libdms (library only) unless DMS_DIR names an installed one
#      (a directory with lib/cmake/dms/dmsConfig.cmake or the dmsConfig.cmake's directory);
#   5. configures pbrt-v4 in BUILD_DIR (Release, CPU only; system OpenEXR/zlib where pbrt-v4's
#      CMake finds them; GLFW without X11/Wayland so that no windowing headers are needed) and
#      builds only its pbrt_exe target: BUILD_DIR/pbrt.
# Environment: JOBS (default 2), CMAKE_GENERATOR (default Ninja if available), extra pbrt-v4
# CMake arguments in PBRT_CMAKE_ARGS; ccache is used when installed (CCACHE_DIR as set).
set -euo pipefail

die() { echo "build-pbrt-v4.sh: error: $*" >&2; exit 1; }
say() { echo "build-pbrt-v4.sh: $*"; }

[[ $# -eq 2 ]] || die "usage: $0 PBRT_V4_SRC BUILD_DIR"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SRC="$(cd "$1" 2>/dev/null && pwd)" || die "$1: no such directory"
mkdir -p "$2"
BUILD="$(cd "$2" && pwd)"
INT="$HERE/pbrt_integration/pbrt-v4"
JOBS="${JOBS:-2}"

# 1. Recognise the tree.
for f in CMakeLists.txt src/pbrt/scene.cpp src/pbrt/cpu/integrators.cpp src/pbrt/cpu/integrators.h \
         src/pbrt/materials.h src/pbrt/shapes.h src/pbrt/cmd/pbrt.cpp; do
    [[ -f "$SRC/$f" ]] || die "$SRC is not a pbrt-v4 source tree ($f is missing)"
done
grep -q 'project (PBRT-V4' "$SRC/CMakeLists.txt" || die "$SRC/CMakeLists.txt is not pbrt-v4's"
grep -q 'class SubsurfaceMaterial' "$SRC/src/pbrt/materials.h" || die "$SRC: no SubsurfaceMaterial (not pbrt-v4?)"
for d in ptex/src double-conversion/cmake filesystem/filesystem glfw/docs libdeflate/common \
         lodepng/examples qoi stb/tools utf8proc/bench openvdb/nanovdb openexr/src zlib/doc; do
    [[ -d "$SRC/src/ext/$d" ]] || die "$SRC/src/ext/$d is missing: clone pbrt-v4 with --recursive (or run \"git submodule update --init --recursive\")"
done
if [[ -d "$SRC/.git" || -f "$SRC/.git" ]] && command -v git >/dev/null; then
    say "pbrt-v4 at commit $(git -C "$SRC" rev-parse --short HEAD 2>/dev/null || echo '?')"
fi

# 2. The integrator's files and the patch.
for f in dms.h dms.cpp dms_bridge.h dms_bridge.cpp dms.cmake; do
    # Copied only when changed, so that an up-to-date build stays up to date.
    cmp -s "$INT/src/pbrt/cpu/$f" "$SRC/src/pbrt/cpu/$f" || cp "$INT/src/pbrt/cpu/$f" "$SRC/src/pbrt/cpu/$f"
done
PATCH="$INT/patches/pbrt-v4.patch"
if patch -d "$SRC" -p1 -R --dry-run -s -f < "$PATCH" >/dev/null 2>&1; then
    say "the pbrt-v4 patch is applied already"
elif patch -d "$SRC" -p1 -N --dry-run -s -f < "$PATCH" >/dev/null 2>&1; then
    patch -d "$SRC" -p1 -N -s -f < "$PATCH"
    say "applied $PATCH"
else
    die "$PATCH does not apply to $SRC: an unrecognised pbrt-v4 version (tested: 5f7a606) or locally modified files (CMakeLists.txt, src/pbrt/scene.cpp, src/pbrt/cpu/integrators.cpp, src/pbrt/cpu/render.cpp)"
fi

# 3. Missing generated tables.
for t in bluenoise pmj02tables; do
    f="$SRC/src/pbrt/util/$t.cpp"
    if [[ ! -s "$f" ]] || grep -q 'libdms stand-in' "$f"; then
        cmp -s "$INT/stubs/$t.cpp" "$f" 2>/dev/null || cp "$INT/stubs/$t.cpp" "$f"
        say "warning: src/pbrt/util/$t.cpp is missing from this pbrt-v4 snapshot; using libdms's stand-in (see pbrt_integration/pbrt-v4/README.md)"
    fi
done

LAUNCHER=()
if command -v ccache >/dev/null; then
    LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
GEN=()
if [[ -z "${CMAKE_GENERATOR:-}" ]] && command -v ninja >/dev/null; then GEN=(-G Ninja); fi

# 4. libdms.
if [[ -n "${DMS_DIR:-}" ]]; then
    if [[ -f "$DMS_DIR/lib/cmake/dms/dmsConfig.cmake" ]]; then DMS_CONFIG_DIR="$DMS_DIR/lib/cmake/dms"
    elif [[ -f "$DMS_DIR/dmsConfig.cmake" ]]; then DMS_CONFIG_DIR="$DMS_DIR"
    else die "DMS_DIR=$DMS_DIR has no dmsConfig.cmake"; fi
else
    cmake -S "$HERE" -B "$BUILD/libdms-build" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}" \
        -DDMS_BUILD_HOST=OFF -DDMS_BUILD_APPS=OFF -DDMS_BUILD_TESTS=OFF -DDMS_BUILD_BENCHMARKS=OFF \
        -DDMS_BUILD_EXAMPLES=OFF -DDMS_INSTALL=ON -DCMAKE_INSTALL_PREFIX="$BUILD/libdms-install" >/dev/null
    cmake --build "$BUILD/libdms-build" -j "$JOBS"
    cmake --install "$BUILD/libdms-build" >/dev/null
    DMS_CONFIG_DIR="$BUILD/libdms-install/lib/cmake/dms"
    [[ -f "$DMS_CONFIG_DIR/dmsConfig.cmake" ]] || DMS_CONFIG_DIR="$(dirname "$(find "$BUILD/libdms-install" -name dmsConfig.cmake | head -1)")"
fi

# 5. pbrt-v4.
# shellcheck disable=SC2086
cmake -S "$SRC" -B "$BUILD" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}" \
    -Ddms_DIR="$DMS_CONFIG_DIR" -DGLFW_BUILD_X11=OFF -DGLFW_BUILD_WAYLAND=OFF -DBUILD_TESTING=OFF \
    ${PBRT_CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target pbrt_exe
[[ -x "$BUILD/pbrt" ]] || die "the build finished without $BUILD/pbrt"
say "built $BUILD/pbrt"
