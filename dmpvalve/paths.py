"""Where the checkout's parts are, for every module that runs a deck or reads a scene.

The checkout's Python is four packages: `dmpvalve` (this base: these paths and the one way
to run LAMMPS, `dmpvalve.lmp`), `geometry` (the valve scene: generator, contract, loader),
`analysis` (the one reader of text dumps, `analysis.dumps`; validation metrics, figures,
the eps sweep, the cluster job) and `bench` (benchmarks). Everything runs from the checkout
with Debian's Python, no install step (`pyproject.toml` holds the metadata and the
command-line entry points).
"""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))   # the checkout
INPUTS = os.path.join(ROOT, "inputs")
VALVE_DECK = os.path.join(INPUTS, "valve.in")
VALIDATION_DECKS = os.path.join(INPUTS, "validation")
BUILD = os.path.join(ROOT, "build")
# outside the checkout: the cache of scripts/setup.sh, bench/build_peer.sh and
# scripts/build_lammps_2025.sh (DMPVALVE_CACHE overrides, as there)
CACHE = os.environ.get("DMPVALVE_CACHE", os.path.expanduser("~/.cache/dmpvalve"))
PEER_LMP = os.path.join(CACHE, "lammps-peer", "lmp")             # LAMMPS 2021 + SPH, PLUGIN
LMP_2025 = os.path.join(CACHE, "lammps-2025-build", "lmp")       # LAMMPS 4 Feb 2025
BUILD_2025 = os.path.join(ROOT, "build-2025")                    # the plugin built for it
