#!/usr/bin/env bash
# Bit-identity check of a change that must not change behaviour: runs, with the checkout ROOT
# (its generator, decks and build/dmpvalveplugin.so), the tiny valve scene for 0.02 s (1490
# steps, 17-digit dumps) and every validation deck, into OUT. Compare two checkouts with
#   git worktree add ../base REV && cmake -S ../base -B ../base/build -DDMP_BUILD_TESTS=OFF \
#     && cmake --build ../base/build -j
#   scripts/identity_check.sh ../base results/ident-base
#   scripts/identity_check.sh "$PWD" results/ident-new
#   diff results/ident-base/summaries.txt results/ident-new/summaries.txt
#   for f in valve/valve.dump valve/valve_sph.dump valve/valve_thermo.txt geom/valve.data; do
#     cmp results/ident-base/$f results/ident-new/$f; done
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 ROOT OUT" >&2; exit 2; }
# both made absolute: the generator runs from ROOT, the decks from here
ROOT=$(cd "$1" && pwd); OUT=$(mkdir -p "$2" && cd "$2" && pwd)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
G=$OUT/geom; rm -rf "$G"
(cd "$ROOT" && PYTHONPATH=$ROOT /usr/bin/python3 -m geometry.valve --preset tiny --seed 1 --out "$G" --no-png --quiet)
# the run folder is this script's: cleared, so a second check into OUT is a fresh run (the deck
# refuses a fresh run over another run's outputs; an older ROOT has no -var overwrite)
rm -rf "$OUT/valve"; mkdir -p "$OUT/valve"
lmp -in "$ROOT/inputs/valve.in" -var dmp_root "$ROOT" -var geom "$G" -var preset tiny -var time 0.02 \
    -var period 0.6 -var nframes 4 -var dumpfmt %.17g -var out "$OUT/valve" -log none >"$OUT/valve.log" 2>&1
grep "^VALVE" "$OUT/valve.log" >"$OUT/summaries.txt"
for d in "poiseuille -var res 20" "couette -var res 20" "hydrostatic -var res 20" "periodic_box" \
         "fsi_couette -var res 20" "lsm_cantilever" "fsi_box -var g 0"; do
  set -- $d; deck=$1; shift
  mkdir -p "$OUT/$deck"
  lmp -in "$ROOT/inputs/validation/$deck.in" -var dmp_root "$ROOT" -var out "$OUT/$deck" "$@" -log none 2>&1 \
    | grep -E "^[A-Z_]+ " | tail -1 >>"$OUT/summaries.txt"
done
cat "$OUT/summaries.txt"
