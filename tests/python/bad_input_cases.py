"""Malformed commands and files, each with the error it must get (doc/errors.md).

  PYTHONPATH=. /usr/bin/python3 tests/python/bad_input_cases.py [--markdown doc/errors.md]

(from the repository root) runs every case with Debian's lmp (or DMPVALVE_LMP) and prints (or writes into doc/errors.md, between its
markers) the table of what each case gets; tests/python/test_bad_input.py runs the same cases
and checks the expected words. A case is a small deck: BASE (a 2D box of SPH fluid, the styles
set up as in the valve deck) with one line replaced or added, a deck of its own (restarts),
or the valve deck with one -var or one edited file. VALID holds inputs that look like
mistakes but are not: each must run through, and doc/errors.md says why it is valid. The
cases at the decks' and the tools' doors are in door_cases.py; --classify says what each of
them gets on this checkout (its message, a traceback, another error, or a run that goes on).
"""
import argparse
import os
import re
import shutil
import sys
import tempfile

import door_cases
from dmpvalve import lmp as driver
from dmpvalve.paths import ROOT
from geometry import scene

# the well-formed deck the cases start from; {KEY} slots are replaced per case
BASE_LINES = {
    "load": "include {ROOT}/inputs/include/dmpvalve.in",
    "units": "units si",
    "dimension": "dimension 2",
    "boundary": "boundary p p p",
    "atom_style": "atom_style bond",
    "map": "atom_modify map array",
    "region": "region box block 0 1e-3 0 1e-3 -5e-5 5e-5 units box",
    "box": "create_box 4 box bond/types 1 extra/bond/per/atom 4 extra/special/per/atom 4",
    "lattice": "lattice sq 1e-4 origin 0.5 0.5 0.0",
    "atoms": "create_atoms 1 box",
    "state": "include {ROOT}/inputs/include/sph_state.in",
    "types": "set type 1 type/fraction 2 0.1 5",
    "rho": "set group all d_rho 1056",
    "mass": "mass * 1.056e-5",
    "pair_style": "pair_style hybrid/overlay dmp/sph dmp/lj42 3.0",
    "pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 0.0035 2.5e-4",
    "pair_lj": "pair_coeff 2 2 dmp/lj42 1e-8 1e-4",
    "pair_none": "pair_coeff 1*4 3*4 none",
    "neigh": "neighbor 5e-5 bin",
    "groups": "group fluid type 1 2",
    "fix": "fix sph fluid dmp/sph",
    "fix2d": "fix 2d all enforce2d",
    "timestep": "timestep 1e-6",
    "run": "run 5",
}

FSI_LINES = {  # a fluid box with a bonded solid pair coupled by dmp/fsi
    "types": "set type 1 type/fraction 3 0.05 5",
    "pair_style": "pair_style hybrid/overlay dmp/sph dmp/fsi",
    "pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 0.0035 2.5e-4",
    "pair_lj": "pair_coeff 1*2 3*4 dmp/fsi 1e-4 8e-5 0.0035 2.5e-4",
    "pair_none": "pair_coeff 3*4 3*4 none",
}

CONTRACT = ["group wall type 3", "group sec1 id <= 50", "group sec2 id > 50",
            "fix pulse wall dmp/contract 0.008 0.0 section1 sec1 section2 sec2"]


# a 3D box of the same fluid (10 x 10 x 10 particles)
BOX3D = {"dimension": "dimension 3", "region": "region box block 0 1e-3 0 1e-3 0 1e-3 units box",
         "lattice": "lattice sc 1e-4 origin 0.5 0.5 0.5", "mass": "mass * 1.056e-9",
         "fix2d": ""}

# fix dmp/contract on the fluid (integrated by fix dmp/sph), sections split at id 50
CONTRACT_OK = ["group wall type 1", "group sec1 id <= 50", "group sec2 id > 50",
               "fix pulse wall dmp/contract 0.008 5e-4 section1 sec1 section2 sec2"]

# the restart cases: BASE with contraction, 5 steps, then a restart file; the second deck
# reads it and defines what the file does not hold (per-atom state, fixes, hybrid coeffs)
RESTART_PRE = dict(add=CONTRACT_OK + ["run 5", "write_restart {TMP}/base.restart"])
RESTART_DECK = ["include {ROOT}/inputs/include/dmpvalve.in", "read_restart {TMP}/base.restart",
                "include {ROOT}/inputs/include/sph_state.in",
                "pair_coeff 1*2 1*2 dmp/sph 1056 10 0.0035 2.5e-4",
                "pair_coeff 2 2 dmp/lj42 1e-8 1e-4", "pair_coeff 1*4 3*4 none",
                "neighbor 5e-5 bin", "fix sph fluid dmp/sph",
                "fix pulse wall dmp/contract 0.008 5e-4 section1 sec1 section2 sec2",
                "fix 2d all enforce2d", "timestep 1e-6", "run 5"]


def restart_deck(old, new):
    """RESTART_DECK with one line replaced."""
    k = RESTART_DECK.index(old)
    return RESTART_DECK[:k] + ([new] if new else []) + RESTART_DECK[k + 1:]


def case(cid, what, expect, change=None, add=(), base=None, valve=None, valve_edit=None,
         lines=None, pre=None, reason=None):
    """One case: BASE with `base`, then `change` (key: line) and `add` (lines before the 2D
    fix); or its own deck `lines`; or the valve deck (`valve`: -var values). `pre`: a BASE
    case run first in the same folder (e.g. to write a restart file). `expect`: the words of
    its error; for a VALID case None, with `reason`."""
    return dict(id=cid, what=what, expect=expect, change=change or {}, add=list(add),
                base=base or {}, valve=valve, valve_edit=valve_edit, lines=lines, pre=pre,
                reason=reason)


def lsm_case(cid, what, expect, args, before=(), after=()):
    """A fix dmp/lsm case: the FSI box's solid particles (type 3) under 'fix lsm solid
    dmp/lsm ARGS', with `before` and `after` lines around it."""
    return case(cid, what, expect, base=FSI_LINES,
                add=["group solid type 3", *before, f"fix lsm solid dmp/lsm {args}".rstrip(),
                     *after])


CASES = [
    # --- pair_style dmp/sph ------------------------------------------------------------------
    case("sph-missing-coeff", "pair_coeff of dmp/sph with a coefficient missing",
         "needs 6 values 'I J rho0 c0 mu h', got 5",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 0.0035"}),
    case("sph-extra-coeff", "pair_coeff of dmp/sph with one coefficient too many",
         "needs 6 values 'I J rho0 c0 mu h', got 7",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 0.0035 2.5e-4 1"}),
    case("sph-negative-h", "negative kernel support h",
         "kernel support radius h = -0.00025 must be > 0",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 0.0035 -2.5e-4"}),
    case("sph-negative-rho0", "negative rest density",
         "rest density rho0 = -1056 must be > 0",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph -1056 10 0.0035 2.5e-4"}),
    case("sph-zero-c0", "zero sound speed", "sound speed c0 = 0 must be > 0",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 0 0.0035 2.5e-4"}),
    case("sph-negative-mu", "negative viscosity", "dynamic viscosity mu = -0.0035 must be >= 0",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 -0.0035 2.5e-4"}),
    case("sph-not-a-number", "a word where a number belongs",
         "Expected floating point parameter instead of 'water'",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph water 10 0.0035 2.5e-4"}),
    case("sph-unknown-keyword", "unknown pair_style dmp/sph keyword", "noslip plain|mirror",
         {"pair_style": "pair_style hybrid/overlay dmp/sph slip mirror dmp/lj42 3.0"}),
    case("sph-bad-noslip", "noslip value that does not exist",
         "noslip value 'sticky' is not 'plain' or 'mirror'",
         {"pair_style": "pair_style hybrid/overlay dmp/sph noslip sticky dmp/lj42 3.0"}),
    case("sph-bad-simd", "instruction-set copy of the pair loop that does not exist",
         "simd value 'sse9' is not 'auto', 'baseline', 'avx2' or 'avx512'",
         {"pair_style": "pair_style hybrid/overlay dmp/sph simd sse9 dmp/lj42 3.0"}),
    case("sph-bad-prune", "a margin of the pruned neighbour list beyond h",
         "prune 1.5 must be a fraction of h in (0, 1)",
         {"pair_style": "pair_style hybrid/overlay dmp/sph prune 1.5 dmp/lj42 3.0"}),
    case("sph-core-too-wide", "a core repulsion reaching the particles' rest spacing",
         "the core would push apart particles at their rest spacing",
         {"pair_style": "pair_style hybrid/overlay dmp/sph core 0.5 dmp/lj42 3.0"}),
    case("sph-no-state", "the per-atom SPH state (fix property/atom) is not defined",
         "needs the per-atom SPH property 'rho', which is not defined",
         {"state": "", "rho": ""}),
    case("sph-no-density", "SPH particles with density 0 (no d_rho given)",
         "has density 0", {"rho": ""}),
    case("sph-overlap", "two SPH particles at the same place (a duplicated lattice)",
         "the same particle twice", add=["create_atoms 1 single 5e-5 5e-5 0.0 units box",
                                         "set group all d_rho 1056"]),
    # --- fix dmp/sph ---------------------------------------------------------------------------
    case("fix-unknown-keyword", "unknown fix dmp/sph keyword", "unknown keyword 'fast'",
         {"fix": "fix sph fluid dmp/sph fast"}),
    case("fix-force-short", "body force with two components instead of three",
         "keyword 'force' needs three numbers", {"fix": "fix sph fluid dmp/sph force 1e-4"}),
    case("fix-force-z-2d", "body force with a z component in a 2D run",
         "force z component 3 in a 2D run", {"fix": "fix sph fluid dmp/sph force 1 0 3"}),
    case("fix-inner-no-group", "respa inner group that does not exist",
         "inner group 'nosuch' does not exist",
         {"fix": "fix sph fluid dmp/sph inner nosuch"}),
    case("fix-bad-density", "density mode that does not exist",
         "density value 'exact' is not 'predict', 'halfstep' or 'ab2'",
         {"fix": "fix sph fluid dmp/sph density exact"}),
    case("fix-negative-check", "negative stability-check interval",
         "check interval -5 must be >= 0", {"fix": "fix sph fluid dmp/sph check -5"}),
    case("fix-dt-acoustic", "time step above the acoustic limit 0.25 h/c0 (2x: 1.25e-5 s)",
         "is above the acoustic limit", {"timestep": "timestep 1.25e-5"}),
    # --- pair_style dmp/lj42 -------------------------------------------------------------------
    case("lj42-negative-eps", "negative 4-2 strength", "eps = -1e-08 must be >= 0",
         {"pair_lj": "pair_coeff 2 2 dmp/lj42 -1e-8 1e-4"}),
    case("lj42-zero-rstar", "zero r*", "rstar = 0 must be > 0",
         {"pair_lj": "pair_coeff 2 2 dmp/lj42 1e-8 0"}),
    case("lj42-missing-coeff", "pair_coeff of dmp/lj42 without r*", "needs 'I J eps rstar [rc]'",
         {"pair_lj": "pair_coeff 2 2 dmp/lj42 1e-8"}),
    case("lj42-bad-units", "cutoff units that do not exist", "units 'nm' is not 'rstar' or 'box'",
         {"pair_style": "pair_style hybrid/overlay dmp/sph dmp/lj42 3.0 units nm"}),
    # --- pair_style dmp/fsi --------------------------------------------------------------------
    case("fsi-negative-K", "negative repulsion strength", "repulsion strength K = -0.0001 must be >= 0",
         base=dict(FSI_LINES, pair_lj="pair_coeff 1*2 3*4 dmp/fsi -1e-4 8e-5 0.0035 2.5e-4")),
    case("fsi-zero-h", "zero viscous-coupling support h", "kernel support h = 0 must be > 0",
         base=dict(FSI_LINES, pair_lj="pair_coeff 1*2 3*4 dmp/fsi 1e-4 8e-5 0.0035 0")),
    case("fsi-overlap", "a fluid particle on top of a solid one",
         "overlapping fluid and solid particles",
         base=FSI_LINES, add=["create_atoms 3 single 5.00001e-5 5e-5 0.0 units box",
                                      "set atom 1 type 1", "set group all d_rho 1056"]),
    # --- fix dmp/contract ----------------------------------------------------------------------
    case("contract-negative-F", "negative contraction force", "force F = -0.008 must be >= 0",
         add=CONTRACT[:3] + [CONTRACT[3].replace("0.008", "-0.008")]),
    case("contract-zero-period", "zero contraction period", "period 0 must be > 0",
         add=CONTRACT[:3] + [CONTRACT[3] + " period 0"]),
    case("contract-missing-group", "section group that does not exist",
         "section2 group 'flex2' does not exist",
         add=CONTRACT[:3] + [CONTRACT[3].replace("sec2", "flex2")]),
    case("contract-bad-waveform", "waveform that does not exist",
         "waveform 'sine' is not 'square' or 'smooth'",
         add=CONTRACT[:3] + [CONTRACT[3] + " waveform sine"]),
    case("contract-axis-outside", "fix dmp/contract with its axis above both walls (y = 2 mm "
         "over a 1 mm box)", "the axis y = 0.002 lies outside both walls",
         add=CONTRACT_OK[:3] + [CONTRACT_OK[3].replace("5e-4", "2e-3")]),
    case("contract-F-axis-swapped", "fix dmp/contract with F and axis swapped (F 0, axis 0.008)",
         "the axis y = 0.008 lies outside both walls",
         add=CONTRACT_OK[:3] + [CONTRACT_OK[3].replace("0.008 5e-4", "0.0 0.008")]),
    case("contract-period-below-dt", "fix dmp/contract with a cycle of one time step",
         "period 1e-06 is shorter than two time steps (dt = 1e-06)",
         add=CONTRACT_OK[:3] + [CONTRACT_OK[3] + " period 1e-6"]),
    # --- the valve deck and its files ----------------------------------------------------------
    case("valve-dt-springs", "valve deck with dt 2x the springs' stability limit",
         "above the stability limit 2/omega", valve={"dt": "1.53e-4", "respa": "1"}),
    case("valve-respa-dt", "valve deck with sub-steps dt/respa 3x the springs' limit",
         "(dt = 9.2e-4, respa = 4) is above the stability limit 2/omega",
         valve={"dt": "9.2e-4", "respa": "4"}),
    case("valve-dt-coupling", "valve deck with c0 = 2 m/s: its acoustic dt puts the 12-6 "
         "coupling at omega x dt = 2.4", "the fluid-solid 12-6 coupling takes omega x dt",
         valve={"c0": "2"}),
    case("valve-bad-exclude", "valve deck with exclude neither yes nor no",
         "exclude = maybe must be yes or no", valve={"exclude": "maybe"}),
    case("valve-bad-subcycle", "valve deck with an unknown way of sub-stepping the springs",
         "subcycle = fix must be lsm", valve={"subcycle": "fix"}),
    case("valve-bad-enforce2d", "valve deck with enforce2d on an unknown group",
         "enforce2d = fluid must be bodies or all", valve={"enforce2d": "fluid"}),
    case("valve-bad-balance", "valve deck with an unknown load-balance mode",
         "balance = even must be none, static or dynamic", valve={"balance": "even"}),
    case("valve-bad-respa-sticky", "valve deck with an unknown respa level of the sticky forces",
         "respa_sticky = middle must be inner or outer", valve={"respa_sticky": "middle"}),
    case("valve-respa-fraction", "valve deck with a fractional number of spring sub-steps",
         "respa = 2.5 must be auto or a whole number >= 1", valve={"respa": "2.5"}),
    case("valve-unknown-preset", "a preset the generator does not have",
         "the generator failed", valve={"preset": "huge", "geom": "{TMP}/nogeom"}),
    case("valve-missing-bonds", "a valve data file that lost its Bonds section",
         "regenerate the scene", valve={}, valve_edit="drop_bonds"),
    case("valve-wrong-atom-style", "a valve data file read with atom_style atomic",
         "No bonds allowed with", valve={}, valve_edit="atomic"),
    case("valve-3d", "the 2D valve deck in 3D (the generator's scene is 2D only)",
         "kernel support radius h = 0.002 is only 0.232 particle spacings", valve={},
         valve_edit="dim3"),
    # ============ issue 15: mistakes that used to run (a new user's decks from the doc pages)
    # --- unit styles: the SPH forces are mass*distance/time^2, without conversion ---------------
    case("units-real", "the deck in units real, where force->ftm2v is not 1",
         "that is not the force unit of 'units real'", {"units": "units real"}),
    case("units-metal", "the deck in units metal", "that is not the force unit of 'units metal'",
         {"units": "units metal"}),
    case("units-electron-fsi", "dmp/fsi's viscous term in units electron (dmp/fsi listed first)",
         "pair_style dmp/fsi (its viscous no-slip term) computes its forces as "
         "mass*distance/time^2",
         base=dict(FSI_LINES, pair_style="pair_style hybrid/overlay dmp/fsi dmp/sph"),
         change={"units": "units electron"}),
    # --- resolution: h, masses, initial density, time step --------------------------------------
    case("sph-h-below-spacing", "kernel support h equal to the particle spacing dx",
         "kernel support radius h = 0.0001 is only 1 particle spacings",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 0.0035 1e-4"}),
    case("sph-h-in-dx-units", "h given in units of dx (2.5) instead of as a distance",
         "kernel support radius h = 2.5 is 2.5e+04 particle spacings",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 0.0035 2.5"}),
    case("sph-mass-3d-in-2d", "a 2D deck with the 3D particle mass rho0 dx^3",
         "kernel support radius h = 0.00025 is 250 particle spacings",
         {"mass": "mass * 1.056e-9"}),
    case("sph-mass-2d-in-3d", "a 3D deck with the 2D particle mass rho0 dx^2",
         "kernel support radius h = 0.00025 is only 0.116 particle spacings",
         base=BOX3D, change={"mass": "mass * 1.056e-5"}),
    case("sph-mass-in-grams", "particle mass in grams in a units si deck (1.056e-2)",
         "kernel support radius h = 0.00025 is only 0.0791 particle spacings",
         {"mass": "mass * 1.056e-2"}),
    case("fix-rho-far-from-rho0", "initial density 2000 with rho0 = 1056",
         "at the start of the run (step 0) atom 1 (type 1) has density 2000 (rho0 1056)",
         {"rho": "set group all d_rho 2000"}),
    case("fix-rho-in-g-cm3", "initial density in g/cm^3 (1.056) in a units si deck",
         "at the start of the run (step 0) atom 1 (type 1) has density 1.056 (rho0 1056)",
         {"rho": "set group all d_rho 1.056"}),
    case("fix-dt-viscous", "viscosity in cP (3.5) in a units si deck: dt above the viscous limit",
         "is above the viscous limit 0.05 h^2/nu = 9.42857e-07 of the dmp/sph pair 1 1",
         {"pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1056 10 3.5 2.5e-4"}),
    case("neigh-default-skin", "no neighbor command: LAMMPS's default skin of units si, 1 mm",
         "neighbor skin 0.001 is 4 times the largest kernel support h = 0.00025",
         {"neigh": ""}),
    # --- double integration ---------------------------------------------------------------------
    case("fix-also-nve", "fix nve on all atoms besides fix dmp/sph on the fluid",
         "100 atoms of its group 'fluid' are also integrated by fix nve (nve, group 'all')",
         add=["fix nve all nve"]),
    case("fix-also-move", "fix move on the fluid besides fix dmp/sph",
         "are also integrated by fix drive (move, group 'fluid')",
         add=["fix drive fluid move linear 0.01 0.0 0.0"]),
    case("fix-two-sph", "a second moving fix dmp/sph on overlapping atoms",
         "100 atoms of its group 'fluid' are also in the group 'all' of fix sph2 dmp/sph: their "
         "density would be advanced twice per step, their positions and velocities too",
         add=["fix sph2 all dmp/sph"]),
    case("fix-sph-and-stationary", "fix dmp/sph stationary on atoms a moving fix dmp/sph has",
         "are also in the group 'all' of fix walls dmp/sph: their density would be advanced "
         "twice per step;", add=["fix walls all dmp/sph stationary"]),
    case("fix-sph-on-solids", "fix dmp/sph on all atoms, the dmp/fsi solids included",
         "have a type without an equation of state in pair_style dmp/sph",
         base=FSI_LINES, change={"fix": "fix sph all dmp/sph"}),
    case("respa-sph-inner", "run_style respa with the pair styles on the inner level",
         "run_style respa computes pair_style dmp/sph on level 2 of 3",
         add=["run_style respa 3 2 2 bond 1 pair 2"]),
    # --- fix dmp/lsm -------------------------------------------------------------------------------
    lsm_case("lsm-substeps-zero", "fix dmp/lsm with no spring sub-steps",
             "substeps 0 must be a whole number >= 1", "substeps 0"),
    lsm_case("lsm-substeps-fraction", "fix dmp/lsm with a fractional number of sub-steps",
             "substeps 2.5 must be a whole number >= 1", "substeps 2.5"),
    lsm_case("lsm-substeps-missing", "fix dmp/lsm's substeps keyword without its number",
             "keyword 'substeps' needs a whole number N >= 1", "substeps"),
    lsm_case("lsm-unknown-keyword", "unknown fix dmp/lsm keyword",
             "unknown keyword 'steps'; the only keyword is 'substeps N'", "steps 3"),
    lsm_case("lsm-under-respa", "fix dmp/lsm under run_style respa",
             "dmp/lsm sub-cycles the springs itself, under run_style verlet", "substeps 2",
             before=["bond_style harmonic", "bond_coeff 1 1e5 1e-4"],
             after=["run_style respa 2 2 bond 1 pair 2"]),
    lsm_case("lsm-no-bond-style", "fix dmp/lsm sub-cycling springs without a bond style",
             "substeps 3 sub-cycles the springs, but there is no bond style", "substeps 3"),
    lsm_case("lsm-also-nve", "fix nve on the bodies besides fix dmp/lsm",
             "atoms of its group 'solid' are also integrated by fix nve2 (nve, group 'solid')",
             "", after=["fix nve2 solid nve"]),
    # --- the scene: contraction, exclusions, the sticky potential --------------------------------
    case("contract-same-group", "fix dmp/contract with one group as both sections",
         "section1 and section2 are the same group 'sec1'",
         add=CONTRACT_OK[:3] + [CONTRACT_OK[3].replace("sec2", "sec1")]),
    case("contract-overlap", "fix dmp/contract sections that share atoms",
         "20 atoms of the fix group are in both section1 group 'sec1' and section2 group 'sec2'",
         add=["group wall type 1 2", "group sec1 id <= 60", "group sec2 id > 40",
              CONTRACT_OK[3]]),
    case("contract-not-integrated", "fix dmp/contract on a solid wall no fix integrates",
         "1 of the 1 atoms of section 1 (group 'sec1') in the fix group are moved by no time "
         "integrator", base=FSI_LINES,
         change={"types": "set type 1 type/fraction 3 0.05 5\nset atom 15 type 3\n"
                          "set atom 85 type 3"},
         add=["group wall id 15 85",
              "group sec1 id <= 50", "group sec2 id > 50", CONTRACT_OK[3]]),
    case("exclude-fluid-fluid", "neigh_modify exclude of the fluid type with itself",
         "'neigh_modify exclude type 1 1' removes pairs this style computes, and type 1 holds "
         "fluid particles", add=["neigh_modify exclude type 1 1"]),
    case("exclude-fluid-group", "neigh_modify exclude of the fluid group with itself",
         "'neigh_modify exclude group fluid fluid' removes pairs this style computes",
         add=["neigh_modify exclude group fluid fluid"]),
    case("exclude-molecule-intra", "neigh_modify exclude molecule/intra all (fluid: molecule 0)",
         "'neigh_modify exclude molecule/intra all' removes the pairs this style computes",
         add=["neigh_modify exclude molecule/intra all"]),
    case("exclude-fluid-solid", "neigh_modify exclude of the fluid-solid pairs of dmp/fsi",
         "pair_style dmp/fsi: 'neigh_modify exclude type 1 3' removes pairs this style computes",
         base=FSI_LINES, add=["neigh_modify exclude type 1 3"]),
    case("pair-none-fluid", "pair_coeff 1 2 none after the fluid's dmp/sph pairs (hybrid)",
         "dmp/sph does not compute the pair 1 2", add=["pair_coeff 1 2 none"]),
    case("fsi-fluid-fluid", "dmp/fsi given fluid-fluid pairs too (hybrid/overlay)",
         "pair_coeff 1 1 for dmp/fsi: both types hold fluid particles",
         base=FSI_LINES, add=["pair_coeff 1*2 1*2 dmp/fsi 1e-4 8e-5 0.0035 2.5e-4"]),
    case("lj42-cut-below-min", "dmp/lj42 cutoff 1.2 r*, below the potential's minimum",
         "the cutoff of types 2 2, 0.00012 (1.2 r*), is below the minimum of the 4-2 potential",
         {"pair_style": "pair_style hybrid/overlay dmp/sph dmp/lj42 1.2"}),
    case("lj42-pair-cut-below-min", "dmp/lj42 pair cutoff 1 r* on its pair_coeff line",
         "the cutoff of types 2 2, 0.0001 (1 r*), is below the minimum of the 4-2 potential",
         {"pair_lj": "pair_coeff 2 2 dmp/lj42 1e-8 1e-4 1.0"}),
    case("lj42-box-no-cutoff", "dmp/lj42 with units box and no cutoff (3 distance units)",
         "pair_coeff 2 2 for dmp/lj42: no cutoff: with 'units box' the cutoff is a distance",
         {"pair_style": "pair_style hybrid/overlay dmp/sph dmp/lj42 units box"}),
    case("lj42-box-rstar-multiple", "dmp/lj42 cutoff 3 with units box: 3 m, not 3 r*",
         "the cutoff of types 2 2, 3 (3e+04 r*), is above 20 r*",
         {"pair_style": "pair_style hybrid/overlay dmp/sph dmp/lj42 3.0 units box"}),
    case("lj42-box-below-min", "dmp/lj42 absolute cutoff 1.2e-4 with units box, below the minimum",
         "with 'units box' the cutoff is a distance, not a multiple of r*",
         {"pair_style": "pair_style hybrid/overlay dmp/sph dmp/lj42 1.2e-4 units box"}),
    # --- state bookkeeping across restarts -------------------------------------------------------
    case("restart-state-other-id", "the SPH state defined under another ID after read_restart",
         "the restart file holds the per-atom values of fix property/atom 'dmp_sph_state'",
         pre=RESTART_PRE, lines=restart_deck(
             "include {ROOT}/inputs/include/sph_state.in",
             "fix state all property/atom d_rho d_drho d2_vest 3\nset group all d_rho 1056")),
    case("restart-fix-other-id", "fix dmp/sph defined under another ID after read_restart",
         "the restart file holds the state of fix sph (dmp/sph: whether its velocity estimate "
         "is set)", pre=RESTART_PRE,
         lines=restart_deck("fix sph fluid dmp/sph", "fix integrate fluid dmp/sph")),
    case("restart-contract-other-id", "fix dmp/contract under another ID after read_restart",
         "the restart file holds the state of fix pulse (dmp/contract: its contraction clock)",
         pre=RESTART_PRE, lines=restart_deck(
             "fix pulse wall dmp/contract 0.008 5e-4 section1 sec1 section2 sec2",
             "fix squeeze wall dmp/contract 0.008 5e-4 section1 sec1 section2 sec2")),
    # --- bond_style dmp/spring ----------------------------------------------------------------
    case("spring-coeff-count", "bond_coeff of dmp/spring with bond_style harmonic's 2 "
         "coefficients (no gamma)",
         "bond_coeff for dmp/spring needs 4 values 'T K r0 gamma', got 3",
         add=["bond_style dmp/spring", "bond_coeff 1 1e5 1e-4"]),
    case("spring-negative-K", "negative spring constant of dmp/spring",
         "spring constant K = -1e5 must be >= 0",
         add=["bond_style dmp/spring", "bond_coeff 1 -1e5 1e-4 0.1"]),
    case("spring-negative-gamma", "negative dashpot of dmp/spring",
         "dashpot gamma = -0.1 must be >= 0",
         add=["bond_style dmp/spring", "bond_coeff 1 1e5 1e-4 -0.1"]),
    case("spring-not-a-number", "a word for dmp/spring's dashpot",
         "dashpot gamma = 'soft' is not a number",
         add=["bond_style dmp/spring", "bond_coeff 1 1e5 1e-4 soft"]),
    case("spring-no-ghost-velocities", "a dmp/spring dashpot without comm_modify vel yes",
         "which reads the velocities of ghost atoms, and they are not communicated; add "
         "'comm_modify vel yes'", add=["bond_style dmp/spring", "bond_coeff 1 1e5 1e-4 0.1"]),
]

# inputs that look like mistakes and are not: each runs through
VALID = [
    case("valid-units-cgs", "the BASE deck in units cgs (cm, g, s)", None,
         {"units": "units cgs", "region": "region box block 0 0.1 0 0.1 -5e-3 5e-3 units box",
          "lattice": "lattice sq 1e-2 origin 0.5 0.5 0.0", "rho": "set group all d_rho 1.056",
          "mass": "mass * 1.056e-4",
          "pair_sph": "pair_coeff 1*2 1*2 dmp/sph 1.056 1000 0.035 2.5e-2",
          "pair_lj": "pair_coeff 2 2 dmp/lj42 1e-3 1e-2", "neigh": "neighbor 5e-3 bin"},
         reason="its force unit, the dyne, is g cm/s^2, what the SPH forces are computed in; "
                "tests/python/test_units.py runs the same flow in si and in cgs and finds the "
                "same trajectory to round-off"),
    case("valid-sph-solid-under-nve", "SPH particles moved by fix nve, their density by fix "
         "dmp/sph stationary", None, {"groups": "group fluid type 1\ngroup solid type 2"},
         add=["fix rho2 solid dmp/sph stationary", "fix nve2 solid nve"],
         reason="a stationary fix dmp/sph moves nothing, so it may share atoms with another "
                "integrator; such particles are walls for dmp/sph (doc/fix_dmp_sph.md)"),
    case("valid-exclude-walls", "neigh_modify exclude of stationary SPH walls among themselves",
         None, {"groups": "group fluid type 1\ngroup walls type 2"},
         add=["fix walls walls dmp/sph stationary", "neigh_modify exclude type 2 2"],
         reason="walls that never move exchange nothing that changes the result; the channel "
                "decks do this (inputs/validation/include/channel.in)"),
    case("valid-fix-nve-on-solids", "fix nve on the dmp/fsi solids, fix dmp/sph on the fluid",
         None, base=FSI_LINES, add=["group solid type 3", "fix lsm solid nve"],
         reason="the solids' own integrator; dmp/fsi couples them to the fluid (doc/lsm.md)"),
    case("valid-contract-one-wall-each-side", "fix dmp/contract whose sections each lie wholly "
         "on one side of the axis", None, add=CONTRACT_OK,
         reason="the axis lies between the two (the lower and the upper half of the box): each "
                "is pushed toward it, as a lower and an upper wall are"),
    case("valid-lsm-one-substep-no-bonds", "fix dmp/lsm with its default single sub-step on "
         "solids without springs", None, base=FSI_LINES,
         add=["group solid type 3", "fix lsm solid dmp/lsm"],
         reason="one sub-step is plain velocity Verlet (fix nve's run, bit for bit), which "
                "needs no bonds (doc/fix_dmp_lsm.md)"),
]


def deck_text(c, tmp):
    if c["lines"] is not None:
        return "\n".join(v.format(ROOT=ROOT, TMP=tmp) for v in c["lines"]) + "\n"
    lines = dict(BASE_LINES)
    lines.update(c["base"])
    lines.update(c["change"])
    body = []
    for key, v in lines.items():
        if key == "fix2d":
            body += c["add"]  # before the 2D fix and the run
        if v:
            body.append(v)
    return "\n".join(v.format(ROOT=ROOT, TMP=tmp) for v in body) + "\n"


def _valve_files(c, tmp, tiny_geom):
    """A copy of the tiny scene with the case's edit; returns the -var list."""
    geom = os.path.join(tmp, "geom")
    os.makedirs(geom, exist_ok=True)
    for name in ("valve.data", "valve.params.in", "valve.json"):
        with open(os.path.join(tiny_geom, name)) as fh:
            text = fh.read()
        if name == "valve.data" and c["valve_edit"] == "drop_bonds":
            text = re.sub(r"\n\d+ bonds\n", "\n0 bonds\n", text)
            text = re.sub(r"\n\d+ bond types\n", "\n4 bond types\n", text)
            text = text.split("\nBonds\n")[0] + "\n"
        with open(os.path.join(geom, name), "w") as fh:
            fh.write(text)
    deck = os.path.join(ROOT, "inputs", "valve.in")
    if c["valve_edit"] in ("atomic", "dim3"):
        with open(deck) as fh:
            text = fh.read()
        if c["valve_edit"] == "atomic":
            text = text.replace("atom_style  bond", "atom_style  atomic")
        else:
            text = text.replace("dimension   2", "dimension   3")
        deck = os.path.join(tmp, "valve_edited.in")
        with open(deck, "w") as fh:
            fh.write(text)
    return deck, {"geom": geom}


def run_case(c, tmp, tiny_geom=None, lmp=None, plugin=None, nprocs=1):
    """Runs one case in folder tmp (on nprocs MPI ranks) through the run driver; returns
    (returncode, output). lmp and plugin default to the driver's (DMPVALVE_LMP,
    DMPVALVE_PLUGIN, else Debian's lmp and the deck's own plugin)."""
    os.makedirs(tmp, exist_ok=True)
    how = dict(lmp=lmp, plugin=plugin, nprocs=nprocs)
    if c["valve"] is not None:
        if c["valve_edit"]:
            deck, var = _valve_files(c, tmp, tiny_geom)
        else:
            deck, var = os.path.join(ROOT, "inputs", "valve.in"), {"geom": tiny_geom}
        var.update({k: v.format(TMP=tmp) for k, v in c["valve"].items()})
        var.setdefault("preset", "tiny")
        # overwrite yes: tmp is the case's own folder, which --markdown's fixed --tmp reuses
        variables = dict({"out": tmp, "time": "0.0001", "overwrite": "yes"}, **var)
    else:
        if c["pre"] is not None:
            pre = case(c["id"] + "-pre", "", None, **c["pre"])
            with open(os.path.join(tmp, "pre.in"), "w") as fh:
                fh.write(deck_text(pre, tmp))
            res = driver.run("pre.in", cwd=tmp, check=False, timeout=300, **how)
            if res.returncode != 0:
                return res.returncode, "the first deck failed:\n" + res.stdout + res.stderr
        deck = os.path.join(tmp, "case.in")
        with open(deck, "w") as fh:
            fh.write(deck_text(c, tmp))
        variables = {}
    res = driver.run(deck, variables, cwd=tmp, check=False, timeout=300, **how)
    return res.returncode, res.stdout + res.stderr


def error_line(output):
    """The first ERROR line of the output (LAMMPS's or the deck's own)."""
    for line in output.splitlines():
        if "ERROR" in line:
            return re.sub(r" \(src/[^)]*\)| \(/[^)]*\.cpp:\d+\)", "", line.strip())
    return "(no ERROR line)"


def portable(message, tmp):
    """The message with the case folders and the checkout as placeholders (TMP, DMP_ROOT):
    the table is read on other machines."""
    return message.replace(os.path.abspath(tmp), "TMP").replace(ROOT, "DMP_ROOT")


def markdown(rows):
    out = ["| # | what is wrong | case | the error it gets |", "|---|---|---|---|"]
    for k, (c, msg) in enumerate(rows, 1):
        msg = msg.replace("|", "\\|")
        out.append(f"| {k} | {c['what']} | `{c['id']}` | {msg} |")
    return "\n".join(out)


def markdown_valid(rows):
    out = ["| input | case | runs | why it is valid |", "|---|---|---|---|"]
    for c, ran in rows:
        out.append(f"| {c['what']} | `{c['id']}` | {'yes' if ran else 'NO'} | {c['reason']} |")
    return "\n".join(out)


def ran_through(rc, output):
    return rc == 0 and "Loop time" in output and "ERROR" not in output


def replace_between(text, start, end, table):
    head, rest = text.split(start)
    _, tail = rest.split(end)
    return head + start + "\n" + table + "\n" + end + tail


def doors(a):
    """The tables of door_cases (the decks' -var, the tools, the sweep, the generator): runs
    them as test_bad_input does and returns (cases table, valid table)."""
    rows, valid = [], []
    wanted = [c for c in door_cases.DECKS if not a.only or c["id"] in a.only]
    for k, batch in enumerate(door_cases.deck_batches(wanted)):
        tmp = os.path.join(a.tmp, f"doors-deck-{k}")
        rc, out = door_cases.run_deck_batch(batch, tmp, a.geom, plugin=a.plugin)
        for c in batch:
            line = next((ln for ln in out.splitlines() if c["expect"] in ln), error_line(out))
            rows.append((c, portable(line.strip(), a.tmp)))
            print(f"[{c['id']}] rc={rc}: {rows[-1][1]}", flush=True)
    fx = door_cases.tool_fixtures(os.path.join(a.tmp, "doors-fixtures"), a.geom, plugin=a.plugin)
    for c in door_cases.TOOLS + [c for c in door_cases.VALID if c["kind"] == "tool"]:
        if a.only and c["id"] not in a.only:
            continue
        tmp = os.path.join(a.tmp, c["id"])
        shutil.rmtree(tmp, ignore_errors=True)
        rc, out = door_cases.run_tool_case(c, tmp, fx)
        if c["expect"] is None:
            valid.append((c, rc == 0))
        else:
            msg = door_cases.tool_message(out)
            msg = portable(portable(msg, tmp), a.tmp)
            rows.append((c, msg.replace(portable(fx["GEOM"], a.tmp), "GEOM")))
        print(f"[{c['id']}] rc={rc}: {door_cases.tool_message(out)}", flush=True)
    decks = [c for c in door_cases.VALID if c["kind"] == "deck"]
    for k, batch in enumerate(door_cases.deck_batches(decks) if not a.only else []):
        tmp = os.path.join(a.tmp, f"doors-valid-deck-{k}")
        rc, out = door_cases.run_deck_batch(batch, tmp, a.geom, plugin=a.plugin)
        valid += [(c, ran_through(rc, out)) for c in batch]
    order = [c["id"] for c in door_cases.CASES]
    rows.sort(key=lambda r: order.index(r[0]["id"]))
    return markdown(rows), markdown_valid(valid)


# the cases of the main table that issue 31 added (fix dmp/contract's geometry)
DOOR_CONTRACT = ["contract-axis-outside", "contract-F-axis-swapped", "contract-period-below-dt"]


def classify(a):
    """What each door case (and DOOR_CONTRACT) gets on this checkout, each deck case in an lmp
    run of its own: its message, a traceback, another error, or a run that goes on; prints a
    line per case and the counts (the before/after figures of issue 31)."""
    def kind(c, rc, out):
        if "Traceback" in out:
            return "traceback"
        if rc != 0 and c["expect"] in out:
            return "its message"
        return "runs on" if rc == 0 else "another error"
    got = []
    for c in door_cases.DECKS:
        tmp = os.path.join(a.tmp, "classify", c["id"])
        got.append((c, *door_cases.run_deck_batch([c], tmp, a.geom, plugin=a.plugin)))
    fx = door_cases.tool_fixtures(os.path.join(a.tmp, "classify-fixtures"), a.geom,
                                  plugin=a.plugin)
    for c in door_cases.TOOLS:
        got.append((c, *door_cases.run_tool_case(c, os.path.join(a.tmp, "classify", c["id"]),
                                                 fx)))
    for c in (x for x in CASES if x["id"] in DOOR_CONTRACT):
        got.append((c, *run_case(c, os.path.join(a.tmp, "classify", c["id"]), a.geom,
                                 plugin=a.plugin)))
    counts = {}
    for c, rc, out in got:
        k = kind(c, rc, out)
        counts[k] = counts.get(k, 0) + 1
        print(f"{c['id']:30s} {k:14s} {door_cases.tool_message(out)[:110]}", flush=True)
    print(f"{len(got)} cases: " + ", ".join(f"{n} {k}" for k, n in sorted(counts.items())))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--markdown", help="write the table into this file between its markers")
    ap.add_argument("--tmp", default=os.path.join(tempfile.gettempdir(), "dmpvalve-bad-input"))
    ap.add_argument("--geom", help="the tiny scene (default: build/valve/tiny-s1, generated "
                                   "when missing)")
    ap.add_argument("--plugin", help="plugin library (default: the loader's)")
    ap.add_argument("--only", nargs="*", help="case ids to run")
    ap.add_argument("--classify", action="store_true",
                    help="only say what each case of issue 31 gets (one lmp run each)")
    a = ap.parse_args(argv)
    a.geom = a.geom or scene.ensure("tiny", 1).folder
    if a.classify:
        return classify(a)
    rows, valid = [], []
    for c in CASES:
        if a.only and c["id"] not in a.only:
            continue
        rc, out = run_case(c, os.path.join(a.tmp, c["id"]), a.geom, plugin=a.plugin)
        rows.append((c, portable(error_line(out), a.tmp)))
        print(f"[{c['id']}] rc={rc}: {rows[-1][1]}", flush=True)
    for c in VALID:
        if a.only and c["id"] not in a.only:
            continue
        rc, out = run_case(c, os.path.join(a.tmp, c["id"]), a.geom, plugin=a.plugin)
        valid.append((c, ran_through(rc, out)))
        print(f"[{c['id']}] rc={rc}: {'runs' if valid[-1][1] else error_line(out)}", flush=True)
    table, vtable = markdown(rows), markdown_valid(valid)
    dtable, dvtable = doors(a)
    if a.markdown:
        with open(a.markdown) as fh:
            text = fh.read()
        text = replace_between(text, "<!-- cases: start -->", "<!-- cases: end -->", table)
        text = replace_between(text, "<!-- valid: start -->", "<!-- valid: end -->", vtable)
        text = replace_between(text, "<!-- doors: start -->", "<!-- doors: end -->", dtable)
        text = replace_between(text, "<!-- doors-valid: start -->", "<!-- doors-valid: end -->",
                               dvtable)
        with open(a.markdown, "w") as fh:
            fh.write(text)
    else:
        print(table)
        print(vtable)
        print(dtable)
        print(dvtable)
    return 0


if __name__ == "__main__":
    sys.exit(main())
