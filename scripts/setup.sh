#!/usr/bin/env bash
# dmpvalve set-up on Debian bookworm: installs the Debian packages that are
# missing and fetches Debian's source package of the installed lammps (the
# full headers liblammps-dev lacks) into the cache folder, outside the repo.
# Idempotent: a second run does nothing but check.
set -euo pipefail

CACHE="${DMPVALVE_CACHE:-$HOME/.cache/dmpvalve}"
PACKAGES=(lammps liblammps-dev openmpi-bin libopenmpi-dev python3-lammps python3-mdanalysis
          python3-numpy python3-scipy python3-matplotlib python3-pil python3-pytest python3-pyflakes
          googletest libgtest-dev cmake g++ make xz-utils dpkg-dev patch clang-format-14)

log() { echo "[setup] $*"; }

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  log "installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
else
  log "all Debian packages present"
fi

# Debian's source package of exactly the installed lammps version
debver=$(dpkg-query -W -f='${Version}' lammps)
srcver=${debver%+b*}                     # binNMU suffix: same source
tree="$CACHE/lammps-$srcver"
if [ ! -f "$tree/src/version.h" ]; then
  log "fetching Debian source package lammps $srcver into $tree"
  work="$CACHE/apt-src"
  mkdir -p "$work/lists/partial"
  uri=$(grep -rhoE '^(URIs:|deb) +http[^ ]+' /etc/apt/sources.list /etc/apt/sources.list.d/ 2>/dev/null \
        | awk '{print $2}' | grep -E '/debian/?$' | head -n1 || true)
  [ -n "$uri" ] || { echo "setup: no Debian mirror found in /etc/apt; cannot fetch the lammps source" >&2; exit 1; }
  echo "deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $uri bookworm main" > "$work/src.list"
  opts=(-o "Dir::Etc::SourceList=$work/src.list" -o Dir::Etc::SourceParts=/dev/null
        -o "Dir::State::Lists=$work/lists")
  apt-get "${opts[@]}" update -qq
  (cd "$work" && apt-get "${opts[@]}" source --download-only "lammps=$srcver" 2>&1 | grep -v "^W: Download is performed unsandboxed" || true)
  dsc=$(ls "$work"/lammps_"${srcver#*:}".dsc)
  rm -rf "$tree.tmp"
  dpkg-source --no-check -x "$dsc" "$tree.tmp" >/dev/null
  mv "$tree.tmp" "$tree"
  rm -f "$work"/lammps_*.orig.tar.xz "$CACHE"/lammps_*.orig.tar.xz "$CACHE"/lammps_*.debian.tar.xz "$CACHE"/lammps_*.dsc
fi
ln -sfn "$tree" "$CACHE/lammps-debian"
log "LAMMPS source tree: $CACHE/lammps-debian -> $tree"
