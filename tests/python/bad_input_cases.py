"""Malformed commands and files, each with the error it must get (doc/errors.md).

  /usr/bin/python3 tests/python/bad_input_cases.py [--markdown doc/errors.md]

runs every case with Debian's lmp and prints (or writes into doc/errors.md, between its
markers) the table of what each case gets; tests/python/test_bad_input.py runs the same cases
and checks the expected words. A case is a small deck: BASE (a 2D box of SPH fluid with a
bonded pair, the styles set up as in the valve deck) with one line replaced or added, or the
valve deck with one -var or one edited file.
"""
import argparse
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))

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


def case(cid, what, expect, change=None, add=(), base=None, valve=None, valve_edit=None):
    return dict(id=cid, what=what, expect=expect, change=change or {}, add=list(add),
                base=base or {}, valve=valve, valve_edit=valve_edit)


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
    case("fix-bad-density", "density mode that does not exist",
         "density value 'exact' is not 'predict' or 'halfstep'",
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
    # --- the valve deck and its files ----------------------------------------------------------
    case("valve-dt-springs", "valve deck with dt 2x the springs' stability limit",
         "above the stability limit 2/omega", valve={"dt": "1.3425e-5", "respa": "1"}),
    case("valve-respa-dt", "valve deck with sub-steps dt/respa 3x the springs' limit",
         "(dt = 4e-5, respa = 4) is above the stability limit 2/omega",
         valve={"dt": "4e-5", "respa": "4"}),
    case("valve-bad-exclude", "valve deck with exclude neither yes nor no",
         "exclude = maybe must be yes or no", valve={"exclude": "maybe"}),
    case("valve-bad-balance", "valve deck with an unknown load-balance mode",
         "balance = even must be none, static or dynamic", valve={"balance": "even"}),
    case("valve-bad-respa-sticky", "valve deck with an unknown respa level of the sticky forces",
         "respa_sticky = middle must be inner or outer", valve={"respa_sticky": "middle"}),
    case("valve-respa-fraction", "valve deck with a fractional number of spring sub-steps",
         "respa = 2.5 must be a whole number >= 1", valve={"respa": "2.5"}),
    case("valve-unknown-preset", "a preset the generator does not have",
         "the generator failed", valve={"preset": "huge", "geom": "{TMP}/nogeom"}),
    case("valve-missing-bonds", "a valve data file that lost its Bonds section",
         "regenerate the scene", valve={}, valve_edit="drop_bonds"),
    case("valve-wrong-atom-style", "a valve data file read with atom_style atomic",
         "No bonds allowed with this atom style", valve={}, valve_edit="atomic"),
    case("valve-3d", "the 2D valve deck in 3D (the generator's scene is 2D only)",
         "Cannot use fix enforce2d with 3d simulation", valve={}, valve_edit="dim3"),
]


def deck_text(c, tmp):
    lines = dict(BASE_LINES)
    lines.update(c["base"])
    lines.update(c["change"])
    body = [v.format(ROOT=ROOT, TMP=tmp) for v in lines.values() if v]
    if c["add"]:
        k = list(lines).index("fix2d")
        body[k:k] = c["add"]  # before the 2D fix and the run
    return "\n".join(body) + "\n"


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


def run_case(c, tmp, tiny_geom=None, lmp="lmp", plugin=None):
    """Runs one case in folder tmp; returns (returncode, output)."""
    os.makedirs(tmp, exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    extra = ["-var", "dmp_plugin", plugin] if plugin else []
    if c["valve"] is not None:
        if c["valve_edit"]:
            deck, var = _valve_files(c, tmp, tiny_geom)
        else:
            deck, var = os.path.join(ROOT, "inputs", "valve.in"), {"geom": tiny_geom}
        var.update({k: v.format(TMP=tmp) for k, v in c["valve"].items()})
        var.setdefault("preset", "tiny")
        cmd = [lmp, "-in", deck, "-log", "none", "-var", "dmp_root", ROOT, "-var", "out", tmp,
               "-var", "time", "0.0001"] + extra
        for k, v in var.items():
            cmd += ["-var", k, str(v)]
    else:
        deck = os.path.join(tmp, "case.in")
        with open(deck, "w") as fh:
            fh.write(deck_text(c, tmp))
        cmd = [lmp, "-in", deck, "-log", "none", "-var", "dmp_root", ROOT] + extra
    res = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True, timeout=300)
    return res.returncode, res.stdout + res.stderr


def error_line(output):
    """The first ERROR line of the output (LAMMPS's or the deck's own)."""
    for line in output.splitlines():
        if "ERROR" in line:
            return re.sub(r" \(src/[^)]*\)| \(/[^)]*\.cpp:\d+\)", "", line.strip())
    return "(no ERROR line)"


def markdown(rows):
    out = ["| # | what is wrong | case | the error it gets |", "|---|---|---|---|"]
    for k, (c, msg) in enumerate(rows, 1):
        msg = msg.replace("|", "\\|")
        out.append(f"| {k} | {c['what']} | `{c['id']}` | {msg} |")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--markdown", help="write the table into this file between its markers")
    ap.add_argument("--tmp", default="/tmp/dmpvalve-bad-input")
    ap.add_argument("--geom", default=os.path.join(ROOT, "build", "valve", "tiny-s1"))
    ap.add_argument("--plugin", help="plugin library (default: the loader's)")
    ap.add_argument("--only", nargs="*", help="case ids to run")
    a = ap.parse_args(argv)
    rows = []
    for c in CASES:
        if a.only and c["id"] not in a.only:
            continue
        rc, out = run_case(c, os.path.join(a.tmp, c["id"]), a.geom, plugin=a.plugin)
        rows.append((c, error_line(out)))
        print(f"[{c['id']}] rc={rc}: {rows[-1][1]}", flush=True)
    table = markdown(rows)
    if a.markdown:
        with open(a.markdown) as fh:
            text = fh.read()
        start, end = "<!-- cases: start -->", "<!-- cases: end -->"
        head, rest = text.split(start)
        _, tail = rest.split(end)
        with open(a.markdown, "w") as fh:
            fh.write(head + start + "\n" + table + "\n" + end + tail)
    else:
        print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
