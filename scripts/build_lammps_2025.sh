#!/usr/bin/env bash
# The second host LAMMPS: LAMMPS 4 Feb 2025, the version clusters run, from
# Debian trixie's source package of lammps (20250204+dfsg.1-2), built once
# into the cache folder with the packages a cluster build of dmpvalve needs:
# PLUGIN (plugin load, LAMMPS_PLUGIN_PATH), PYTHON (the python loader route),
# MOLECULE (bonds), EXTRA-PAIR (mie/cut, the 4-2 reference) and SPH (the
# benchmark's peer). A shared liblammps: 'plugin load' needs one, and the
# unit tests link it.
#
# trixie's .dsc is not served (404), so dpkg-source cannot unpack it: the two
# tarballs are checked against the SHA-256 sums of trixie's Sources index
# (signed, read through apt with a private list), unpacked with tar, and the
# Debian patches applied in the order of debian/patches/series.
#
# Idempotent; prints the lmp path last. Everything goes under
#   $DMPVALVE_CACHE (default ~/.cache/dmpvalve)/lammps-2025      source tree
#   $DMPVALVE_CACHE/lammps-2025-build                             lmp, liblammps.so
set -euo pipefail

CACHE="${DMPVALVE_CACHE:-$HOME/.cache/dmpvalve}"
DEBVER="20250204+dfsg.1-2"
UPSTREAM="${DEBVER%-*}"
SRC="$CACHE/lammps-2025"
BUILD="$CACHE/lammps-2025-build"
log() { echo "[lammps-2025] $*" >&2; }
die() { echo "build_lammps_2025: $*" >&2; exit 1; }

fetch_source() {
  local work="$CACHE/apt-src-trixie" uri
  mkdir -p "$work/lists/partial"
  uri=$(grep -rhoE '^(URIs:|deb) +http[^ ]+' /etc/apt/sources.list /etc/apt/sources.list.d/ 2>/dev/null \
        | awk '{print $2}' | grep -E '/debian/?$' | head -n1 || true)
  [ -n "$uri" ] || die "no Debian mirror found in /etc/apt; cannot fetch the lammps source"
  echo "deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $uri trixie main" >"$work/src.list"
  local opts=(-o "Dir::Etc::SourceList=$work/src.list" -o Dir::Etc::SourceParts=/dev/null
              -o "Dir::State::Lists=$work/lists")
  log "fetching Debian trixie's source package lammps $DEBVER"
  apt-get "${opts[@]}" update -qq 2>&1 | grep -v "unsandboxed" >&2 || true
  # the .dsc answers 404: apt then reports an error although both tarballs arrived
  (cd "$work" && apt-get "${opts[@]}" source --download-only "lammps=$DEBVER" >/dev/null 2>&1 || true)
  local orig="lammps_${UPSTREAM}.orig.tar.xz" deb="lammps_${DEBVER}.debian.tar.xz" f sum want
  for f in "$orig" "$deb"; do
    [ -f "$work/$f" ] || die "$f was not downloaded from $uri (trixie main)"
    # the paragraph of exactly this version, its Checksums-Sha256 field
    want=$(apt-cache "${opts[@]}" showsrc lammps \
           | awk -v f="$f" -v v="$DEBVER" '/^Package:/{ver=""} /^Version:/{ver=$2}
                 /^Checksums-Sha256:/{on=1; next} /^[^ ]/{on=0}
                 on && ver == v && $3 == f {print $1; exit}')
    [ -n "$want" ] || die "no SHA-256 sum for $f in trixie's Sources index"
    sum=$(sha256sum "$work/$f" | awk '{print $1}')
    [ "$sum" = "$want" ] || die "$f: SHA-256 $sum does not match the Sources index ($want)"
    log "$f: SHA-256 matches the Sources index"
  done
  rm -rf "$SRC.tmp"
  mkdir -p "$SRC.tmp"
  tar -xJf "$work/$orig" -C "$SRC.tmp" --strip-components=1
  tar -xJf "$work/$deb" -C "$SRC.tmp"
  local p
  while read -r p; do
    case "$p" in ''|'#'*) continue ;; esac
    patch -d "$SRC.tmp" -p1 -s --no-backup-if-mismatch <"$SRC.tmp/debian/patches/$p" \
      || die "Debian patch $p does not apply"
    log "applied debian/patches/$p"
  done <"$SRC.tmp/debian/patches/series"
  grep -q '"4 Feb 2025"' "$SRC.tmp/src/version.h" || die "unexpected version in $SRC.tmp/src/version.h"
  mv "$SRC.tmp" "$SRC"
  rm -f "$work"/lammps_*
}

[ -f "$SRC/src/version.h" ] && [ -f "$SRC/cmake/CMakeLists.txt" ] || fetch_source

if [ ! -x "$BUILD/lmp" ] || [ ! -f "$BUILD/liblammps.so" ]; then
  log "configuring LAMMPS 4 Feb 2025 (PLUGIN, PYTHON, MOLECULE, EXTRA-PAIR, SPH) in $BUILD"
  cmake -S "$SRC/cmake" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DBUILD_MPI=on -DBUILD_OMP=off \
    -DPKG_PLUGIN=on -DPKG_PYTHON=on -DPKG_MOLECULE=on -DPKG_EXTRA-PAIR=on -DPKG_SPH=on \
    -DPython_EXECUTABLE=/usr/bin/python3 -DLAMMPS_SIZES=smallbig -DBUILD_SHARED_LIBS=on \
    -DWITH_JPEG=off -DWITH_PNG=off -DWITH_FFMPEG=off -DWITH_GZIP=off -DWITH_CURL=off \
    -DDOWNLOAD_POTENTIALS=off -DBUILD_TOOLS=off -DBUILD_LAMMPS_GUI=off \
    >"$BUILD.configure.log" 2>&1 || die "cmake failed, see $BUILD.configure.log"
  log "compiling (about 15 minutes on 2 idle cores)"
  cmake --build "$BUILD" -j"$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)" >"$BUILD.build.log" 2>&1 \
    || die "build failed, see $BUILD.build.log"
fi
# LAMMPS's Python module used in place (PYTHONPATH=$SRC/python) loads the liblammps.so
# that sits beside it, as 'make install-python' would put it: no LD_LIBRARY_PATH, which
# would also capture Debian's lmp (both libraries are liblammps.so.0)
ln -sfn "$BUILD/liblammps.so" "$SRC/python/lammps/liblammps.so"
echo "$BUILD/lmp"
