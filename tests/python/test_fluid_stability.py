"""bench.fluid_stability: the linear analysis of fix dmp/sph's density rules (the growth laws
of each rule, the stable step's scaling with nu/(c0 h)) and a small periodic box whose
measured growth rate agrees with it (about 8 s on one rank)."""
import csv
import math

import numpy as np
import pytest

from bench import fluid_stability as fs
from conftest import run_lmp


def growth_per_step(tau, density):
    """|g| - 1 of the undamped wave (no viscosity) at omega dt = tau."""
    g = np.abs(np.linalg.eigvals(fs.step_matrices([tau], 0.0, density))).max()
    return g - 1.0


def test_growth_laws_of_the_density_rules():
    # predict gains as (omega dt)^4 per step, halfstep as (omega dt)^2: halving the step
    # divides them by 16 and 4; ab2 loses energy
    p1, p2 = growth_per_step(0.1, "predict"), growth_per_step(0.2, "predict")
    h1, h2 = growth_per_step(0.1, "halfstep"), growth_per_step(0.2, "halfstep")
    assert p1 > 0 and 14 < p2 / p1 < 18
    assert h1 > 0 and 3.5 < h2 / h1 < 4.5
    assert h1 > 50 * p1
    assert all(growth_per_step(t, "ab2") < 0 for t in (0.1, 0.3, 0.6))
    with pytest.raises(ValueError, match="not predict, halfstep or ab2"):
        fs.step_matrices([0.1], 0.0, "leapfrog")


def test_stable_step_scales_with_the_viscosity():
    # the viscosity's share per step against predict's (omega dt)^4: the stable cfl goes as
    # (nu/(c0 h))^(1/3), so an 8 times coarser dx halves it; ab2's does not depend on it
    modes = fs.lattice_modes(nk=31)
    fine, coarse = (fs.stable_cfl(dx, "predict", modes=modes) for dx in (1e-4, 8e-4))
    assert 1.9 < fine / coarse < 2.1
    assert coarse < 0.1 < fine    # the valve's tiny preset grows at 0.1 h/c0, the paper's not
    assert fs.stable_cfl(8e-4, "ab2", modes=modes) > 0.3
    assert fs.predicted_rate(coarse * 0.95, 8e-4, "predict", modes)[0] == 0.0
    assert fs.predicted_rate(coarse * 1.05, 8e-4, "predict", modes)[0] > 0.0


def test_the_box_grows_as_the_analysis_says(plugin_built, tmp_path):
    # halfstep at 0.1 h/c0 on the tiny preset's dx: ~490 1/s, fast enough for 0.02 s of a
    # 12 x 12 box; predict at half the stable step decays
    modes = fs.lattice_modes(box=12)
    fast = fs.run_variant("box-halfstep", 8e-4, 0.1, 0.02, str(tmp_path), n=12)
    theory = fs.predicted_rate(0.1, 8e-4, "halfstep", modes)[0]
    assert theory > 300
    assert abs(fast["sigma"] / theory - 1) < 0.25, (fast, theory)
    slow = fs.run_variant("box", 8e-4, 0.025, 0.05, str(tmp_path), n=12)
    assert slow["sigma"] < 0 and slow["amp_ratio"] < 1 and not slow["stopped"]


def test_cli_table_and_csv(plugin_built, tmp_path, capsys):
    path = tmp_path / "rows.csv"
    assert fs.main(["--variants", "box-halfstep", "--cfl", "0.1", "--time", "0.01", "--n", "12",
                    "--csv", str(path)]) == 0
    out = capsys.readouterr().out
    assert "FLUID_STABILITY variant=box-halfstep" in out
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1 and float(rows[0]["sigma"]) > 0
    assert math.isfinite(float(rows[0]["sigma_theory"]))


@pytest.mark.parametrize("argv, words", [
    (["--variants", "box,nope"], "unknown nope"),
    (["--cfl", "0.1,x"], "give numbers separated by commas"),
    (["--n", "4"], "--n must be >= 8"),
])
def test_bad_arguments_are_named(argv, words, capsys):
    with pytest.raises(SystemExit):
        fs.main(argv)
    assert words in capsys.readouterr().err


def test_ab2_runs_where_predict_grows(plugin_built, tmp_path):
    # at 0.2 h/c0 on the tiny preset's dx predict grows (~200 1/s) and ab2 decays
    grows = fs.run_variant("box", 8e-4, 0.2, 0.03, str(tmp_path), n=12)
    ab2 = fs.run_variant("box-ab2", 8e-4, 0.2, 0.03, str(tmp_path), n=12)
    assert grows["sigma"] > 50, grows
    assert ab2["sigma"] < 0 and ab2["amp_ratio"] < 1 and not ab2["stopped"], ab2


def test_ab2_converges_to_predict_as_the_step_shrinks(plugin_built, tmp_path):
    """Both rules integrate the same equations, so at a small step the box decays alike.
    Until 24 Dec 2026 ab2's corrector started from its own prediction, keeping dt/2 (drho -
    drho_prev) in every step's density: an artificial damping of sound that does not vanish
    with the step fast enough (at 1/64 h/c0 the box kept 0.098 of its initial sqrt(KE)
    against predict's 0.121 at the small preset's dx)."""
    kw = dict(n=12)
    p = fs.run_variant("box", 8e-4, 0.015625, 0.03, str(tmp_path), **kw)
    a = fs.run_variant("box-ab2", 8e-4, 0.015625, 0.03, str(tmp_path), **kw)
    assert abs(a["amp_ratio"] / p["amp_ratio"] - 1) < 0.01, (p, a)
    # and at its own step it stays nearer predict at a small one than the old corrector did
    a8 = fs.run_variant("box-ab2", 8e-4, 0.125, 0.03, str(tmp_path), **kw)
    assert abs(a8["amp_ratio"] / p["amp_ratio"] - 1) < 0.1, (p, a8)


def test_the_analysis_of_ab2_is_the_fixs_corrector():
    """The analysed pair (step_matrices) corrects from rho(t): its sound waves decay at the
    physical rate as the step shrinks, within 5% at 1/128 h/c0, as predict's do."""
    k, keff, lam = fs.lattice_modes(2.5)
    dx, c0, nu = 4e-4, fs.FLUID["c0"], fs.FLUID["mu"] / fs.FLUID["rho0"]
    dt = 0.0078125 * 2.5 * dx / c0
    i = int(np.argmin(np.abs(np.hypot(*k.T) - 0.5)))
    rates = {}
    for rule in ("predict", "ab2"):
        g = np.linalg.eigvals(fs.step_matrices(c0 * keff[i:i + 1] / dx * dt,
                                               nu * lam[i:i + 1] / dx ** 2 * dt, rule))[0]
        rates[rule] = math.log(np.abs(g).max()) / dt
    assert rates["ab2"] < 0 and abs(rates["ab2"] / rates["predict"] - 1) < 0.05, rates


@pytest.mark.parametrize("density, cfl, warns", [
    ("predict", 0.1, True),      # above 0.95 (nu/(c0 h))^(1/3) = 0.052 at dx = 8e-4 m
    ("predict", 0.04, False),
    ("halfstep", 0.04, True),    # its limit is 2 nu/(c0 h) = 3.3e-4
    ("ab2", 0.2, False),
])
def test_warning_above_the_rules_stable_step(plugin_built, tmp_path, density, cfl, warns):
    spec = dict(fs.BASE, density=density)
    path = tmp_path / "in.box"
    path.write_text(fs.deck(spec, 8e-4, cfl, 1e-4, n=8, dump=str(tmp_path / "end.dump")))
    out = run_lmp(str(path), cwd=str(tmp_path), timeout=120).stdout
    said = "above the stable step" in out and f"of 'density {density}'" in out
    assert said == warns, out[-3000:]


def test_ab2_continues_from_a_restart_exactly(plugin_built, tmp_path):
    # the rate of the step before travels in the restart file: 150 + write_restart + 150
    # steps, and the same 150 again from the file, agree bit for bit (a run split in two is
    # not one run bit for bit with any density rule: the second run sorts the atoms anew)
    from analysis.dumps import read_dump
    from conftest import ROOT
    from sph_box import DUMP, FIXES, SETUP
    fixes = FIXES.replace("dmp/sph stationary", "dmp/sph stationary density ab2")
    fixes = fixes.replace("fix integrate fluid dmp/sph\n", "fix integrate fluid dmp/sph density ab2\n")
    assert fixes.count("density ab2") == 2
    (tmp_path / "split.in").write_text(
        SETUP + fixes + f"run 150\nwrite_restart {tmp_path / 'mid.restart'}\nrun 150\n"
        + DUMP.format(path=tmp_path / "split.dump"))
    run_lmp(str(tmp_path / "split.in"))
    (tmp_path / "resumed.in").write_text(
        f"include {ROOT}/inputs/include/dmpvalve.in\nread_restart {tmp_path / 'mid.restart'}\n"
        f"include {ROOT}/inputs/include/sph_state.in\n" + fixes + "run 150\n"
        + DUMP.format(path=tmp_path / "resumed.dump"))
    run_lmp(str(tmp_path / "resumed.in"))
    # the same split run with new fixes for the second half (vest kept): no history there
    refix = ("unfix integrate\nunfix walls\n"
             + fixes.replace("density ab2\n", "density ab2 vest keep\n", 1))
    (tmp_path / "fresh.in").write_text(
        SETUP + fixes + "run 150\n" + refix + "run 150\n" + DUMP.format(path=tmp_path / "fresh.dump"))
    run_lmp(str(tmp_path / "fresh.in"))
    a, b = read_dump(tmp_path / "split.dump"), read_dump(tmp_path / "resumed.dump")
    for key in ("x", "y", "vx", "vy", "d_rho", "d_drho"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    # ... and that history is what the restart file carried: without it the run differs
    c = read_dump(tmp_path / "fresh.dump")
    assert np.abs(c["vx"] - a["vx"]).max() > 0
