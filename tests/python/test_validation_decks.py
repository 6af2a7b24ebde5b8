"""The validation decks of inputs/validation/, run with Debian's lmp, checked on their summaries."""
import os

import pytest

from analysis.validate import trajectory_difference
from conftest import ROOT, run_lmp, summary

DECKS = os.path.join(ROOT, "inputs", "validation")
RESOLUTIONS = (10, 20, 40)


def _channel(flow, tmp_path, **extra):
    errs = {}
    for res in RESOLUTIONS:
        out = run_lmp(os.path.join(DECKS, f"{flow}.in"),
                      dict(res=res, out=tmp_path, **extra)).stdout
        errs[res] = summary(out, flow.upper())
    return errs


@pytest.mark.parametrize("flow", ["poiseuille", "couette"])
def test_channel_startup_converges(plugin_built, tmp_path, flow):
    """Error falls as resolution rises at each nu t/L^2, and is below 2% at the finest."""
    errs = _channel(flow, tmp_path)
    for key in ("err_t0.05", "err_t0.1", "err_t0.5"):
        series = [errs[r][key] for r in RESOLUTIONS]
        assert all(b < a for a, b in zip(series, series[1:])), f"{flow} {key} not falling: {series}"
        assert series[-1] < 0.02, f"{flow} {key} at res {RESOLUTIONS[-1]} is {series[-1]:.4f}"


def test_plain_walls_have_first_order_slip(plugin_built, tmp_path):
    """Walls entering with their own velocity (LAMMPS SPH's model) slip by O(dx): the
    mirror no-slip option must beat them, or it has no reason to exist."""
    plain = summary(run_lmp(os.path.join(DECKS, "poiseuille.in"),
                            dict(res=20, out=tmp_path, noslip="plain")).stdout, "POISEUILLE")
    mirror = summary(run_lmp(os.path.join(DECKS, "poiseuille.in"),
                             dict(res=20, out=tmp_path, noslip="mirror")).stdout, "POISEUILLE")
    assert plain["max_err"] > 3 * mirror["max_err"]


def test_hydrostatic_column(plugin_built, tmp_path):
    res_errs = []
    for res in (10, 20):
        s = summary(run_lmp(os.path.join(DECKS, "hydrostatic.in"),
                            dict(res=res, out=tmp_path)).stdout, "HYDROSTATIC")
        assert s["residual_speed"] < 1e-5, f"column not at rest: {s}"
        res_errs.append(s["err_p"])
    assert res_errs[1] < res_errs[0]
    assert res_errs[1] < 0.06, f"hydrostatic pressure error {res_errs[1]:.3f}"


def test_periodic_box_conserves_momentum_and_mass(plugin_built, tmp_path):
    s = summary(run_lmp(os.path.join(DECKS, "periodic_box.in"), dict(out=tmp_path)).stdout,
                "PERIODIC_BOX")
    assert s["steps"] == 1000
    assert s["atoms_change"] == 0
    assert abs(s["mass_change"]) < 4e-15
    assert s["momentum_drift"] < 1e-13


def _box_run(tmp_path, nprocs, newton):
    out = tmp_path / f"np{nprocs}_newton{newton}"
    out.mkdir()
    run_lmp(os.path.join(DECKS, "periodic_box.in"),
            dict(out=out, newton=newton, obstacle="yes"), nprocs=nprocs)
    stem = out / f"periodic_box_newton{newton}_obstacleyes"
    return (f"{stem}_lattice.dump", f"{stem}.dump")


@pytest.mark.parametrize("newton", ["on", "off"])
def test_same_trajectory_on_1_2_4_ranks(plugin_built, tmp_path, newton):
    """1000 steps with stationary walls (mirror no-slip), random flow and atom migration:
    the same state on 1, 2 and 4 ranks within 1e-10 relative."""
    ref = _box_run(tmp_path, 1, newton)
    for nprocs in (2, 4):
        diff = trajectory_difference(ref, _box_run(tmp_path, nprocs, newton), dx=1e-4)
        assert max(diff.values()) < 1e-10, f"{nprocs} ranks, newton {newton}: {diff}"


def test_newton_on_and_off_agree(plugin_built, tmp_path):
    diff = trajectory_difference(_box_run(tmp_path, 1, "on"), _box_run(tmp_path, 1, "off"),
                                 dx=1e-4)
    assert max(diff.values()) < 1e-10, diff


def test_predicted_density_damps_a_random_flow_that_halfstep_amplifies(plugin_built, tmp_path):
    """Stability at the paper's parameters: unforced random flow must decay under viscosity.
    LAMMPS's fix sph scheme (density halfstep, kept as an option) lags the pressure by half a
    step and makes the same flow gain energy; the default (density predict) does not."""
    runs = {}
    for density in ("predict", "halfstep"):
        runs[density] = summary(run_lmp(os.path.join(DECKS, "periodic_box.in"),
                                        dict(out=tmp_path, steps=10000, density=density)).stdout,
                                "PERIODIC_BOX")
    assert runs["predict"]["pabs_growth"] < 0.2, runs
    assert runs["halfstep"]["pabs_growth"] > 2.0, runs
    assert runs["predict"]["momentum_drift"] < 1e-13


def test_large_box_on_two_ranks_starts(plugin_built, tmp_path):
    """Regression: 90k atoms created on 2 ranks. With the SPH state fix defined before
    create_atoms, LAMMPS 29 Sep 2021 crashes there (create_atoms shrinks the per-atom
    arrays, fix property/atom clears past their end); the decks define it after."""
    s = summary(run_lmp(os.path.join(DECKS, "periodic_box.in"),
                        dict(out=tmp_path, n=300, steps=2), nprocs=2).stdout, "PERIODIC_BOX")
    assert s["atoms_change"] == 0
