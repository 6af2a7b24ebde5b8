#!/usr/bin/env bash
# Builds the peer for the benchmarks and for the PLUGIN-route test: LAMMPS
# from the same Debian source tree as the plugin's headers, with the SPH
# package (sph/taitwater/morris, fix sph) and the PLUGIN package, into the
# cache folder outside the repo. Idempotent; prints the lmp path last.
# LAMMPS must be a shared library (liblammps.so) for 'plugin load' to work:
# with BUILD_SHARED_LIBS=off the PLUGIN package only prints "Ignoring plugin
# command"; an earlier static build is therefore reconfigured and rebuilt.
set -euo pipefail
CACHE="${DMPVALVE_CACHE:-$HOME/.cache/dmpvalve}"
SRC="$CACHE/lammps-debian"
BUILD="$CACHE/lammps-peer"
[ -f "$SRC/cmake/CMakeLists.txt" ] || { echo "build_peer: no LAMMPS source at $SRC; run 'make setup' first" >&2; exit 1; }
static_build() { grep -qi '^BUILD_SHARED_LIBS:BOOL=\(off\|0\|false\|no\)$' "$BUILD/CMakeCache.txt" 2>/dev/null; }
if [ ! -x "$BUILD/lmp" ] || static_build; then
  echo "[build_peer] configuring LAMMPS (SPH, PLUGIN, MOLECULE) in $BUILD" >&2
  cmake -S "$SRC/cmake" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBUILD_MPI=on -DBUILD_OMP=off \
    -DPKG_SPH=on -DPKG_PLUGIN=on -DPKG_MOLECULE=on -DPKG_EXTRA-PAIR=on \
    -DLAMMPS_SIZES=smallbig -DBUILD_SHARED_LIBS=on -DWITH_JPEG=off -DWITH_PNG=off \
    -DWITH_FFMPEG=off -DWITH_GZIP=off -DDOWNLOAD_POTENTIALS=off >"$BUILD.configure.log" 2>&1 \
    || { echo "build_peer: cmake failed, see $BUILD.configure.log" >&2; exit 1; }
  echo "[build_peer] compiling (about 10 minutes on 2 cores)" >&2
  cmake --build "$BUILD" -j"$(nproc)" >"$BUILD.build.log" 2>&1 \
    || { echo "build_peer: build failed, see $BUILD.build.log" >&2; exit 1; }
fi
echo "$BUILD/lmp"
