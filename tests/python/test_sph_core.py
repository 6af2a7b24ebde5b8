"""The core of dmp/sph (`pair_style dmp/sph ... core FRACTION|no`): a repulsion k (rc - r)
between two SPH particles closer than rc = FRACTION h, k = (c0/h)^2 m_i m_j/(m_i + m_j).

Two particles at rest at rho0 feel no SPH force at all (p = 0, no relative velocity), so the
force of a run 0 is the core's alone: it must be the formula's to round-off, with its energy
0.5 k (rc - r)^2 in the pair energy, on 1 and 2 ranks (the pair straddles the ranks' border),
newton on and off; without the core the force is exactly zero. A run of the pair shows that
the core parts them, where without it they stay together.
Out-of-range values stop with the keyword's message."""
import numpy as np
import pytest

from analysis.dumps import read_dump
from conftest import ROOT, run_lmp, summary

H, DX, RHO0, C0 = 2.5e-4, 1e-4, 1056.0, 10.0
MASS = RHO0 * DX * DX
K = (C0 / H) ** 2 * MASS / 2.0      # reduced mass of two equal particles


def _deck(path, core, r, newton, run=0):
    # the box is 2 mm wide: at x = 1 mm the two ranks of a 2-rank run meet, and the pair sits
    # across that border
    x1, x2 = 1e-3 - r / 2, 1e-3 + r / 2
    core_kw = f"core {core}" if core is not None else ""
    return f"""
include {ROOT}/inputs/include/dmpvalve.in
units si
dimension 2
newton {newton}
boundary p p p
atom_style atomic
atom_modify map array
region box block 0 2e-3 0 2e-3 -5e-5 5e-5 units box
create_box 1 box
create_atoms 1 single {x1!r} 1e-3 0.0 units box
create_atoms 1 single {x2!r} 1e-3 0.0 units box
include {ROOT}/inputs/include/sph_state.in
mass * {MASS!r}
set group all d_rho {RHO0}
pair_style dmp/sph {core_kw}
pair_coeff * * {RHO0} {C0} 0.0035 {H}
neighbor 5e-5 bin
neigh_modify every 1 delay 0 check yes
fix integrate all dmp/sph
fix 2d all enforce2d
compute pst all pair dmp/sph
thermo_style custom step pe ke c_pst[5]
thermo_modify norm no
timestep 1e-6
run {run}
write_dump all custom {path} id x fx modify sort id format float %.17g
print "CORE pe=$(pe:%.17g) ke=$(ke:%.17g) incore=$(c_pst[5])"
"""


def _run(tmp_path, core, r, newton, nprocs, run=0):
    name = f"core_{core}_{newton}_np{nprocs}_{run}"
    deck, dump = tmp_path / f"{name}.in", tmp_path / f"{name}.dump"
    deck.write_text(_deck(dump, core, r, newton, run))
    res = run_lmp(str(deck), nprocs=nprocs, timeout=120)
    return read_dump(dump), summary(res.stdout, "CORE")


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("newton", ["on", "off"])
def test_core_force_and_energy_are_the_formulas(plugin_built, tmp_path, newton, nprocs):
    r, frac = 0.1 * H, 0.2
    rc = frac * H
    atoms, stats = _run(tmp_path, frac, r, newton, nprocs)
    f_expect = K * (rc - r)
    # atom 1 is on the left: pushed to -x, atom 2 to +x
    assert atoms["fx"][0] == pytest.approx(-f_expect, rel=1e-12)
    assert atoms["fx"][1] == pytest.approx(f_expect, rel=1e-12)
    assert stats["pe"] == pytest.approx(0.5 * K * (rc - r) ** 2, rel=1e-12)
    assert stats["incore"] == 1


def test_without_core_the_pair_at_rest_feels_nothing(plugin_built, tmp_path):
    atoms, stats = _run(tmp_path, None, 0.1 * H, "on", 1)
    assert np.all(atoms["fx"] == 0.0)
    assert stats["pe"] == 0.0 and stats["incore"] == 0


def test_core_parts_the_pair_and_keeps_their_momentum(plugin_built, tmp_path):
    """200 steps of 1e-6 s (0.04 h/c0; the core's period is 2 pi h/c0 = 157 steps): the pair
    0.05 h apart leaves the core, symmetrically about where it started (the forces are equal
    and opposite). Without the core the same pair stays exactly where it is: at rest and at
    rho0 nothing in the SPH parts it (the pairing this keyword is for)."""
    r, frac = 0.05 * H, 0.2
    rc = frac * H
    atoms, stats = _run(tmp_path, frac, r, "on", 1, run=200)
    sep = atoms["x"][1] - atoms["x"][0]
    assert sep > rc, sep
    assert stats["incore"] == 0 and stats["ke"] > 0.0
    assert atoms["x"][0] + atoms["x"][1] == pytest.approx(2e-3, abs=1e-15)
    still, stats0 = _run(tmp_path, None, r, "on", 1, run=200)
    assert still["x"][1] - still["x"][0] == pytest.approx(r, rel=1e-9)
    assert stats0["ke"] == 0.0


@pytest.mark.parametrize("value, expect", [
    ("1.5", "pair_style dmp/sph: core 1.5 must be a fraction of h in (0, 1)"),
    ("0", "pair_style dmp/sph: core 0 must be a fraction of h in (0, 1)"),
    ("", "keyword 'core' needs a value"),
    # 0.4 h = 1 dx: the lattice at rest would be pushed apart
    ("0.4", "the core would push apart particles at their rest spacing"),
])
def test_bad_core_value_stops(plugin_built, tmp_path, value, expect):
    deck = tmp_path / "bad.in"
    deck.write_text(_deck(tmp_path / "bad.dump", value, 0.1 * H, "on"))
    res = run_lmp(str(deck), check=False, timeout=120)
    out = res.stdout + res.stderr
    assert res.returncode != 0 and expect in out, out[-2000:]
    assert "Loop time" not in out
