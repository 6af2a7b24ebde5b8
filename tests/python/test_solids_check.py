"""geometry.solids_check: the scene's LSM bodies (a leaflet, a flexible strip) at the coarse
presets bend like the paper-resolution body, as the similarity rules of geometry/rules.py
intend; measured with LAMMPS (minimize, NVE ring-down) and the lattice's own matrices.

Runs with the suite's lmp (DMPVALVE_LMP, so also under make test-2025); the check needs no
plugin. The whole check (paper's ring-downs included) takes ~30 s, run once per module."""
import shutil

import pytest

from conftest import LMP
from geometry import solids_check as sc

COARSE = ("tiny", "small", "medium")
ALL = COARSE + (sc.REFERENCE,)
SCALING_TOL = 0.10       # the requirement: each preset within 10% of the paper body
EIGEN_TOL = 0.03         # LAMMPS's ring-down against the lattice's eigenfrequency
BEAM_TOL = 0.15          # the paper body against Euler-Bernoulli
LINEAR_TOL = 0.02        # twice the load, twice the deflection


@pytest.fixture(scope="module")
def lmp():
    if shutil.which(LMP) is None:
        pytest.skip(f"{LMP} not found (DMPVALVE_LMP, or Debian's lmp: make setup)")
    return LMP


@pytest.fixture(scope="module")
def results(lmp, tmp_path_factory):
    return sc.check(COARSE, lmp=lmp, out=str(tmp_path_factory.mktemp("solids_check")),
                    quiet=True)


@pytest.fixture(scope="module")
def errors(results):
    return sc.compare(COARSE, results)


def _cases(presets):
    return [(p, b) for p in presets for b in sc.BODIES]


@pytest.mark.parametrize("preset,body", _cases(COARSE))
def test_deflection_within_10_percent_of_paper(errors, results, preset, body):
    """The static deflection under the same load per length: the rules keep q Lfree^4 / D."""
    assert abs(errors[preset][body]["deflection"]) < SCALING_TOL, \
        (results[preset][body]["deflection"], results[sc.REFERENCE][body]["deflection"])


@pytest.mark.parametrize("preset,body", _cases(COARSE))
def test_frequency_within_10_percent_of_paper(errors, results, preset, body):
    """The first bending frequency, both sides by LAMMPS's ring-down: the rules keep
    D / (mu Lfree^4)."""
    r, ref = results[preset][body], results[sc.REFERENCE][body]
    assert r["omega_lammps"] is not None and ref["omega_lammps"] is not None
    assert abs(errors[preset][body]["omega"]) < SCALING_TOL, (r["omega_lammps"],
                                                               ref["omega_lammps"])


@pytest.mark.parametrize("preset,body", _cases(ALL))
def test_lammps_frequency_is_the_lattice_eigenfrequency(results, preset, body):
    """LAMMPS integrates the lattice the eigen solve describes (spring 2K, mass, anchors): a
    wrong spring convention would be off by sqrt(2)."""
    r = results[preset][body]
    assert r["omega_lammps"] == pytest.approx(r["omega_eigen"], rel=EIGEN_TOL)


@pytest.mark.parametrize("preset,body", _cases(ALL))
def test_lammps_static_state_is_the_lattice_equilibrium(results, preset, body):
    """LAMMPS's forces vanish (to round-off) at the harmonic lattice's static state, and the
    minimization leaves it there."""
    r = results[preset][body]
    assert r["start"]["fnorm_rel"] < sc.FTOL_REL, r["start"]
    assert r["minimize"]["fnorm_rel"] < sc.FTOL_REL, r["minimize"]
    assert r["deflection"] == pytest.approx(r["deflection_newton"], rel=1e-6)
    assert r["deflection"] == pytest.approx(r["deflection_linear"], rel=0.01)


@pytest.mark.parametrize("body", sc.BODIES)
def test_paper_body_matches_beam_theory(results, body):
    """A measurement broken the same way at every preset would pass the comparisons: the
    paper body against Euler-Bernoulli (D = K a^3, 4.5 K a^3; module docstring)."""
    r = results[sc.REFERENCE][body]
    assert r["deflection"] == pytest.approx(r["deflection_beam"], rel=BEAM_TOL)
    assert r["omega_lammps"] == pytest.approx(r["omega_beam"], rel=BEAM_TOL)


@pytest.mark.parametrize("body", sc.BODIES)
def test_lammps_alone_finds_the_static_state(lmp, tmp_path, body):
    """From the rest lattice (HFTN) LAMMPS reaches the state the checks start it in."""
    r = sc.measure(body, "tiny", lmp=lmp, out=str(tmp_path), nve=False, start="rest")
    assert r["minimize"]["fnorm_rel"] < sc.FTOL_REL, r["minimize"]
    assert r["deflection"] == pytest.approx(r["deflection_newton"], rel=1e-4)


@pytest.mark.parametrize("preset,start", [("tiny", "rest"), (sc.REFERENCE, "newton")])
@pytest.mark.parametrize("body", sc.BODIES)
def test_deflection_is_linear_in_the_load(lmp, tmp_path, preset, start, body):
    """Twice the load, twice the deflection: the loads stay in the linear range (the strip's
    membrane stiffening is strongest at the paper's dx, its thinnest)."""
    w = [sc.measure(body, preset, lmp=lmp, out=str(tmp_path / str(f)), nve=False,
                    start=start, q_factor=f)["deflection"] for f in (1.0, 2.0)]
    assert w[1] / w[0] == pytest.approx(2.0, rel=LINEAR_TOL), w


@pytest.mark.parametrize("preset", ["tiny", "small", "paper"])
@pytest.mark.parametrize("body", sc.BODIES)
def test_first_mode_damping_under_both_readings(preset, body):
    """The modal projection of each reading's damping matrix: fix viscous gives
    gamma / (2 m omega1); a dashpot on every spring, whose matrix is the stiffness's with 2K ->
    gamma_bond, gives the Kelvin-Voigt omega1 tau / 2 with tau = gamma_bond / (2K); both kept
    by the similarity rules within 1% of the paper body's."""
    b = sc.body(body, preset)
    lin = sc.linear(b, sc.load_q(body))
    z = sc.modal_damping(b, lin["mode"], lin["omega"])
    assert z["viscous"] == pytest.approx(b["gamma"] / (2 * b["mass"] * lin["omega"]), rel=1e-9)
    assert z["bond"] == pytest.approx(lin["omega"] * b["gamma_bond"] / (2 * b["K"]) / 2, rel=1e-6)
    ref = sc.body(body, "paper")
    lref = sc.linear(ref, sc.load_q(body))
    zref = sc.modal_damping(ref, lref["mode"], lref["omega"])
    assert z["viscous"] == pytest.approx(zref["viscous"], rel=0.01)
    assert z["bond"] == pytest.approx(zref["bond"], rel=0.01)
    # Table 1's numbers: overdamped bending under fix viscous, almost none as dashpots
    assert z["viscous"] > 50 and z["bond"] < 1e-4
