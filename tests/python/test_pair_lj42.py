"""pair_style dmp/lj42 against LAMMPS's mie/cut 4 2, finite differences, and its guards."""

import numpy as np
import pytest

from conftest import ROOT, run_lmp
from lammps_session import new_lammps

RSTAR = 1e-4
EPS = 2e-5


def _box(lmp, style_lines, n=14, seed=7, shift="no", dim=2):
    """Perturbed lattice of two types at spacing ~1.2 r*, so pairs span the whole 0.7-3 r* range."""
    a = 1.2 * RSTAR
    cmds = ["units si", f"dimension {dim}", "boundary p p p", "atom_style atomic",
            f"region b block 0 {n * a} 0 {n * a} {-0.5 * a if dim == 2 else 0} "
            f"{0.5 * a if dim == 2 else 4 * a} units box",
            "create_box 2 b",
            f"lattice {'sq' if dim == 2 else 'sc'} {a} origin 0.5 0.5 {0.0 if dim == 2 else 0.5}",
            "create_atoms 1 box", "set type 1 type/fraction 2 0.5 11",
            f"displace_atoms all random {0.25 * a} {0.25 * a} {0 if dim == 2 else 0.25 * a} "
            f"{seed} units box",
            "mass * 1e-5", "neighbor 2e-5 bin"]
    cmds += style_lines
    cmds += [f"pair_modify shift {shift}", "thermo_style custom step pe press pxx pyy pxy",
             "run 0"]
    for c in cmds:
        lmp.command(c)


def _state(lmp):
    ids = lmp.numpy.extract_atom("id").copy()
    order = np.argsort(ids)
    f = lmp.numpy.extract_atom("f")[order].copy()
    thermo = {k: lmp.get_thermo(k) for k in ("pe", "press", "pxx", "pyy", "pxy")}
    return f, thermo


COEFFS = [("1 1", 1.0 * EPS, RSTAR), ("2 2", 0.5 * EPS, 0.9 * RSTAR), ("1 2", 0.3 * EPS, RSTAR)]


@pytest.mark.parametrize("shift", ["no", "yes"])
@pytest.mark.parametrize("dim", [2, 3])
def test_identical_to_mie_cut_4_2(plugin_built, shift, dim):
    ours, theirs = new_lammps(), new_lammps()
    _box(ours, ["pair_style dmp/lj42 3.0"]
         + [f"pair_coeff {t} {e} {r}" for t, e, r in COEFFS], shift=shift, dim=dim)
    _box(theirs, ["pair_style mie/cut 1.0"]
         + [f"pair_coeff {t} {e} {r} 4.0 2.0 {3 * r}" for t, e, r in COEFFS], shift=shift, dim=dim)
    f1, t1 = _state(ours)
    f2, t2 = _state(theirs)
    assert np.abs(f1).max() > 0
    np.testing.assert_allclose(f1, f2, rtol=1e-12, atol=1e-12 * np.abs(f2).max())
    for k in t1:
        assert t1[k] == pytest.approx(t2[k], rel=1e-12, abs=1e-12 * abs(t2["press"])), k
    ours.close()
    theirs.close()


def test_force_is_minus_gradient_and_minimum_at_sqrt2_rstar(plugin_built):
    lmp = new_lammps()
    for c in ["units si", "dimension 3", "boundary f f f", "atom_style atomic",
              "region b block -1e-3 1e-3 -1e-3 1e-3 -1e-3 1e-3 units box", "create_box 1 b",
              "create_atoms 1 single 0 0 0 units box", "create_atoms 1 single 1e-4 0 0 units box",
              "mass 1 1e-5", "pair_style dmp/lj42", f"pair_coeff 1 1 {EPS} {RSTAR}",
              "neighbor 1e-5 bin", "run 0"]:
        lmp.command(c)

    def energy_force(r):
        lmp.command(f"set atom 2 x {r}")
        lmp.command("run 0")
        return lmp.get_thermo("pe"), lmp.numpy.extract_atom("f")[1, 0]

    for r in np.linspace(0.8 * RSTAR, 2.9 * RSTAR, 9):
        h = 1e-6 * RSTAR
        e_plus, _ = energy_force(r + h)
        e_minus, _ = energy_force(r - h)
        e0, f0 = energy_force(r)
        assert e0 == pytest.approx(4 * EPS * ((RSTAR / r) ** 4 - (RSTAR / r) ** 2), rel=1e-12)
        assert f0 == pytest.approx(-(e_plus - e_minus) / (2 * h), rel=1e-6, abs=1e-9 * EPS / RSTAR)
    e_min, f_min = energy_force(np.sqrt(2) * RSTAR)
    assert e_min == pytest.approx(-EPS, rel=1e-12)
    assert abs(f_min) < 1e-10 * EPS / RSTAR
    # beyond the cutoff, nothing
    e_out, f_out = energy_force(3.01 * RSTAR)
    assert e_out == 0.0 and f_out == 0.0
    lmp.close()


def _deck(tmp_path, body):
    deck = tmp_path / "in.lj42"
    deck.write_text(f"include {ROOT}/inputs/include/dmpvalve.in\nunits si\ndimension 2\n"
                    "boundary p p p\natom_style atomic\n"
                    "region b block 0 1e-3 0 1e-3 -1e-4 1e-4 units box\ncreate_box 1 b\n"
                    "mass 1 1e-5\n" + body)
    return str(deck)


@pytest.mark.parametrize("body, message", [
    ("pair_style dmp/lj42 -1\n", "pair_style dmp/lj42: cutoff -1 must be > 0"),
    ("pair_style dmp/lj42 3 units metres\n", "units 'metres' is not 'rstar' or 'box'"),
    ("pair_style dmp/lj42\npair_coeff 1 1 1e-8\n", "needs 'I J eps rstar [rc]', got 3 values"),
    ("pair_style dmp/lj42\npair_coeff 1 1 -1e-8 1e-4\n", "eps = -1e-08 must be >= 0"),
    ("pair_style dmp/lj42\npair_coeff 1 1 1e-8 0\n", "rstar = 0 must be > 0"),
    ("create_atoms 1 single 5e-4 5e-4 0 units box\ncreate_atoms 1 single 5e-4 5e-4 0 units box\n"
     "pair_style dmp/lj42\npair_coeff 1 1 1e-8 1e-4\nneighbor 1e-5 bin\nrun 0\n",
     "are 0 apart, below 0.001 r*: the 4-2 potential is singular"),
])
def test_bad_input_gets_a_named_error(plugin_built, tmp_path, body, message):
    res = run_lmp(_deck(tmp_path, body), check=False)
    assert res.returncode != 0
    assert message in res.stdout, res.stdout[-1500:]
