"""bond_style dmp/spring (doc/bond_dmp_spring.md) on an LSM body: a periodic strip of square
lattice (axial springs damped, diagonal ones not) vibrating freely. The same trajectory on 1,
2 and 4 ranks with newton on and off, under fix nve, fix dmp/lsm's sub-steps and run_style
respa (bonds on the inner level); the sub-stepped runs equal fix nve at the sub-step; the
coefficients come back from write_restart and write_data unchanged."""
import filecmp

import numpy as np
import pytest

from analysis.dumps import read_frames
from analysis.validate import last_frame_by_site
from conftest import ROOT, run_lmp, summary

A = 1e-4    # lattice spacing = axial rest length
DT = 5e-7   # fix nve's step, 0.16 of Verlet's limit 2/omega_max of this body
STEPS = 400
# the axial springs' coefficients have more digits than %g keeps (6): a round trip through
# write_data that lost any would show
K1, G1 = "100000.12345678901", "0.45678901234567891"
K2, G2 = "50000", "0"

# the body: 24 x 6 particles, periodic in x (bonds across the boundary: ghosts on one rank
# too), free edges in y; random velocities (decomposition-independent: loop geom) at ~0.5
# m/s, some 3% of the spacing in displacement
SETUP = """include {root}/inputs/include/dmpvalve.in
variable out    index .
variable steps  index {steps}
variable dt     index {dt}
variable integ  index nve
variable nsub   index 1
variable newton index on
variable g1     index {g1}
units si
dimension 2
boundary p f p
atom_style bond
atom_modify map array
newton ${{newton}}
region box block 0 $(24*{a}) 0 $(12*{a}) $(-0.5*{a}) $(0.5*{a}) units box
create_box 1 box bond/types 2 extra/bond/per/atom 8 extra/special/per/atom 30
lattice sq {a} origin 0.5 0.5 0.0
region body block INF INF $(3*{a}) $(9*{a}) INF INF units box
create_atoms 1 region body
mass 1 1.056e-5
bond_style dmp/spring
bond_coeff 1 {k1} {a} ${{g1}}
bond_coeff 2 {k2} $(sqrt(2)*{a}) {g2}
special_bonds lj 0.0 1.0 1.0
neighbor $(0.3*{a}) bin
comm_modify cutoff $(3*{a}) vel yes
pair_style zero $(1.5*{a})
pair_coeff * *
create_bonds many all all 1 $(0.99*{a}) $(1.01*{a})
create_bonds many all all 2 $(1.40*{a}) $(1.43*{a})
velocity all create 2e17 4928 loop geom
"""

INTEGRATE = """if "${integ} == lsm" then "fix integ all dmp/lsm substeps ${nsub}" &
   else "fix integ all nve"
if "${integ} == respa" then "run_style respa 2 ${nsub} bond 1 pair 2"
timestep ${dt}
variable e equal ke+ebond
thermo_style custom step ke ebond
thermo_modify norm no
run 0
variable e0 equal $(v_e:%.17g)
dump d all custom ${steps} ${out}/body.dump id type x y vx vy
dump_modify d format float %.17g
run ${steps}
undump d
print "BODY e0=${e0} e1=$(v_e:%.17g)"
"""

# after the first half: the files, then the second half in the same input
SAVE = """write_restart ${out}/body.restart
write_data ${out}/body.data
dump d all custom ${steps} ${out}/split.dump id type x y vx vy
dump_modify d format float %.17g
run ${steps}
"""

# the two continuations: from the restart file (style and coefficients from the file), and
# from the data file (style named, coefficients from its Bond Coeffs section)
RESUME_RESTART = """include {root}/inputs/include/dmpvalve.in
read_restart {out}/body.restart
"""
RESUME_DATA = """include {root}/inputs/include/dmpvalve.in
units si
dimension 2
boundary p f p
atom_style bond
atom_modify map array
bond_style dmp/spring
pair_style zero $(1.5*{a})
read_data {out}/body.data
special_bonds lj 0.0 1.0 1.0
"""
RESUME_REST = """variable out    index .
variable steps  index {steps}
variable dt     index {dt}
variable integ  index nve
variable nsub   index 1
neighbor $(0.3*{a}) bin
comm_modify cutoff $(3*{a}) vel yes
pair_style zero $(1.5*{a})
pair_coeff * *
"""


def _deck(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _body_deck(tmp_path, save=False):
    text = SETUP.format(root=ROOT, a=A, steps=STEPS, dt=DT, k1=K1, g1=G1, k2=K2, g2=G2)
    name = "body_save.in" if save else "body.in"
    return _deck(tmp_path, name, text + INTEGRATE + (SAVE if save else ""))


def _run(deck, out, nprocs=1, **variables):
    out.mkdir(parents=True, exist_ok=True)
    res = run_lmp(deck, dict(out=out, **variables), nprocs=nprocs)
    frames = read_frames(str(out / "body.dump"))
    assert len(frames) == 2, "the dump holds the lattice and the last frame"
    return summary(res.stdout, "BODY"), _final_by_site(out / "body.dump", frames)


def _final_by_site(dump, frames):
    """x, y, vx, vy at the last frame by the lattice site each atom started on (atom IDs
    differ between decompositions; the atoms move less than half a spacing), with the box
    length in x for the periodic wrap."""
    last = last_frame_by_site(str(dump), A, fields=("x", "y", "vx", "vy"))
    return last, frames[-1].bounds[0, 1] - frames[-1].bounds[0, 0]


def _difference(a, b, box):
    """Largest difference of position (in lattice spacings) and velocity (relative to the
    largest speed) between two final frames."""
    (fa, _), (fb, _) = a, b
    dx = fb["x"] - fa["x"]
    dx -= box * np.round(dx / box)
    pos = max(np.abs(dx).max(), np.abs(fb["y"] - fa["y"]).max()) / A
    vmax = max(np.abs(fa["vx"]).max(), np.abs(fa["vy"]).max())
    vel = max(np.abs(fb["vx"] - fa["vx"]).max(), np.abs(fb["vy"] - fa["vy"]).max()) / vmax
    return pos, vel


# each scheme at its own step: fix dmp/lsm and respa take 4 spring sub-steps per step of 4 DT
SCHEMES = {"nve": dict(integ="nve", nsub=1, dt=DT, steps=STEPS),
           "lsm": dict(integ="lsm", nsub=4, dt=4 * DT, steps=STEPS // 4),
           "respa": dict(integ="respa", nsub=4, dt=4 * DT, steps=STEPS // 4)}


@pytest.fixture(scope="module")
def body_deck(plugin_built, tmp_path_factory):
    return _body_deck(tmp_path_factory.mktemp("body"))


@pytest.fixture(scope="module")
def nve_reference(body_deck, tmp_path_factory):
    return _run(body_deck, tmp_path_factory.mktemp("nve"), **SCHEMES["nve"])


@pytest.mark.parametrize("scheme", ["nve", "lsm", "respa"])
@pytest.mark.parametrize("newton", ["on", "off"])
def test_same_run_on_1_2_4_ranks(body_deck, nve_reference, tmp_path, scheme, newton):
    """Each scheme on 1, 2 and 4 ranks, newton on and off: the same final positions within
    1e-12 lattice spacings and velocities within 1e-10 of the largest speed (measured: at most
    1.7e-14 and 1.2e-12). The dashpots take 93% of the body's energy in that time (a run that
    lost them is caught). With spring forces alone the sub-stepped schemes are velocity
    Verlet at the sub-step: they end where fix nve at DT ends, within the same bounds
    (respa: bit for bit). Without the ghosts' velocities between fix dmp/lsm's sub-steps, 2
    and 4 ranks differ from 1 by 2e-4 to 6e-3 spacings and 1-6% of the speed."""
    runs = {}
    for nprocs in (1, 2, 4):
        s, final = _run(body_deck, tmp_path / f"np{nprocs}", nprocs=nprocs, newton=newton,
                        **SCHEMES[scheme])
        assert s["e1"] < 0.8 * s["e0"], (scheme, nprocs, s)
        runs[nprocs] = final
    box = runs[1][1]
    for nprocs in (2, 4):
        pos, vel = _difference(runs[1], runs[nprocs], box)
        assert pos < 1e-12 and vel < 1e-10, (scheme, newton, nprocs, pos, vel)
    pos, vel = _difference(nve_reference[1], runs[1], box)
    assert pos < 1e-12 and vel < 1e-10, (scheme, newton, "against nve at DT", pos, vel)


# the same body with the damped springs a sub-style of bond_style hybrid, the others harmonic
HYBRID = ("""bond_style dmp/spring
bond_coeff 1 {k1} {a} ${{g1}}
bond_coeff 2 {k2} $(sqrt(2)*{a}) {g2}
""", """bond_style hybrid dmp/spring harmonic
bond_coeff 1 dmp/spring {k1} {a} ${{g1}}
bond_coeff 2 harmonic {k2} $(sqrt(2)*{a})
""")


def test_hybrid_substyle_under_substeps(plugin_built, nve_reference, tmp_path):
    """dmp/spring under bond_style hybrid (the undamped springs harmonic) with fix dmp/lsm's 4
    sub-steps, on 1 and 2 ranks: fix dmp/lsm finds the dashpot inside the hybrid and sends the
    ghosts' velocities, so both end where the plain style under fix nve at DT ends (within
    the bounds of test_same_run_on_1_2_4_ranks; gamma = 0 is harmonic bit for bit)."""
    with open(_body_deck(tmp_path)) as fh:
        text = fh.read()
    plain, hybrid = (h.format(a=A, k1=K1, k2=K2, g2=G2) for h in HYBRID)
    assert text.count(plain) == 1
    deck = _deck(tmp_path, "hybrid.in", text.replace(plain, hybrid))
    ref = nve_reference[1]
    for nprocs in (1, 2):
        _, final = _run(deck, tmp_path / f"np{nprocs}", nprocs=nprocs, **SCHEMES["lsm"])
        pos, vel = _difference(ref, final, ref[1])
        assert pos < 1e-12 and vel < 1e-10, (nprocs, pos, vel)


def test_the_force_pass_hands_fix_dmp_lsm_the_same_bond_forces(plugin_built, tmp_path):
    """With 2 or more sub-steps fix dmp/lsm needs the bond forces alone at each step's
    positions. bond_style dmp/spring hands it a copy of those it adds in Verlet's force pass;
    as a sub-style of hybrid it cannot (the hybrid's other styles would be missing), and the
    fix evaluates the bonds once more itself. The two ways must give the same run bit for
    bit: 4 sub-steps on 2 ranks, newton on (the ghosts' rows go back to their owners) and
    off. A tap that missed a row's zeroing, a ghost's share or a bond would part them."""
    with open(_body_deck(tmp_path)) as fh:
        text = fh.read()
    plain = HYBRID[0].format(a=A, k1=K1, k2=K2, g2=G2)
    alone = plain.replace("bond_style dmp/spring", "bond_style hybrid dmp/spring").replace(
        "bond_coeff 1 ", "bond_coeff 1 dmp/spring ").replace("bond_coeff 2 ",
                                                             "bond_coeff 2 dmp/spring ")
    assert text.count(plain) == 1
    decks = {"tap": _deck(tmp_path, "tap.in", text),
             "own": _deck(tmp_path, "own.in", text.replace(plain, alone))}
    for newton in ("on", "off"):
        dumps = []
        for name, deck in decks.items():
            out = tmp_path / f"{name}-{newton}"
            _run(deck, out, nprocs=2, newton=newton, **SCHEMES["lsm"])
            dumps.append(out / "body.dump")
        assert filecmp.cmp(*dumps, shallow=False), newton


def _bond_coeffs(path):
    """The Bond Coeffs section of a data file: its header comment and {type: [K, r0, gamma]}."""
    lines = open(path).read().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("Bond Coeffs"))
    coeffs = {}
    for ln in lines[k + 2:]:
        if not ln.strip():
            break
        words = ln.split()
        coeffs[int(words[0])] = [float(w) for w in words[1:]]
    return lines[k], coeffs


def _final_by_id(dump):
    """The last frame's x, y, vx, vy ordered by atom ID (the same atoms in every piece)."""
    frames = read_frames(str(dump))
    last = frames[-1].atoms
    order = np.argsort(last["id"])
    return ({f: last[f][order] for f in ("x", "y", "vx", "vy")},
            frames[-1].bounds[0, 1] - frames[-1].bounds[0, 0])


def test_restart_and_data_round_trip(plugin_built, tmp_path):
    """write_data's Bond Coeffs section holds K, r0 and gamma exactly as given (shortest
    round-trip digits; bond_style harmonic's %g keeps 6), and write_restart keeps them too:
    the run resumed from the restart file (no bond_coeff line) and the one resumed from the
    data file (its Bond Coeffs section) end where the same input's second 'run' ends
    (positions within 1e-12 spacings, velocities within 1e-10 of the largest), damped as
    that run, and write the coefficients back unchanged. (A new run's first force pass takes
    the full-step velocities where the running one had the half-kicked ones, so a run split
    in two differs from the unsplit one by O(gamma dt / m) of a dashpot force: measured 5e-6
    of the energy here, with gamma dt / m = 0.02.)"""
    saved = tmp_path / "saved"
    half = dict(SCHEMES["nve"], steps=STEPS // 2)
    first, _ = _run(_body_deck(tmp_path, save=True), saved, **half)
    header, coeffs = _bond_coeffs(saved / "body.data")
    assert header == "Bond Coeffs # dmp/spring"
    assert coeffs == {1: [float(K1), A, float(G1)], 2: [float(K2), np.sqrt(2) * A, float(G2)]}
    split = _final_by_id(saved / "split.dump")
    for name, head in (("restart", RESUME_RESTART), ("data", RESUME_DATA)):
        text = (head.format(root=ROOT, out=saved, a=A)
                + RESUME_REST.format(a=A, steps=STEPS // 2, dt=DT) + INTEGRATE + "write_data ${out}/again.data\n")
        out = tmp_path / name
        s, _ = _run(_deck(tmp_path, f"resume_{name}.in", text), out, **half)
        assert _bond_coeffs(out / "again.data") == (header, coeffs), name
        assert s["e0"] == pytest.approx(first["e1"], rel=1e-12), (name, s, first)
        assert s["e1"] < 0.8 * s["e0"], (name, s)    # still damped: a lost gamma would show
        pos, vel = _difference(split, _final_by_id(out / "body.dump"), split[1])
        assert pos < 1e-12 and vel < 1e-10, (name, pos, vel)
