"""The valve benchmarks (bench/valve_speed_error.py, bench/valve_scaling.py): their pieces on
made-up input, their smoke runs, and the shipped defaults they mark."""
import os

import numpy as np
import pytest

from bench import valve_scaling as vsc
from bench import valve_speed_error as vse


def test_defaults_marked_on_the_plot_are_the_decks(tiny_scene):
    """The 'default' points of the speed-error plot run what inputs/valve.in runs unasked:
    its respa, cfl and skin (read from the deck), and so the step the deck takes itself."""
    dflt = [s for s in vse.SETTINGS if s["role"] == "default"]
    assert dflt and all(s["respa"] == s["dt_sp"] == vse.DEFAULTS["respa"] and s["c0"] is None
                        and s["skin"] is None and s["cfl"] is None for s in dflt)
    k = vse.knobs(dflt[0], tiny_scene)
    assert k["dt"] == tiny_scene.step(respa=vse.DEFAULTS["respa"], cfl=vse.DEFAULTS["cfl"])["dt"]


def test_pareto_front_keeps_only_the_unbeaten():
    rows = [dict(name="a", cost=1.0, error=0.5), dict(name="b", cost=2.0, error=0.1),
            dict(name="c", cost=3.0, error=0.2), dict(name="d", cost=0.5, error=0.9),
            dict(name="e", cost=2.0, error=0.1)]
    assert vse.pareto(rows) == ["a", "b", "d", "e"]


def test_errors_against_the_reference():
    t = np.linspace(0.0, 1.0, 11)
    ref = dict(mean_flow=2.0, vmax=0.5, agg=4.0,
               series=dict(time=t, gap1=1e-3 + 0 * t, gap2=1e-3 + 1e-3 * t))
    same = vse.errors_against(ref, ref)
    assert same["error"] == 0.0
    off = dict(mean_flow=1.0, vmax=0.55, agg=4.0,
               series=dict(time=t, gap1=1e-3 + 0 * t, gap2=1.1e-3 + 1e-3 * t))
    e = vse.errors_against(off, ref)
    assert e["e_flow"] == pytest.approx(0.5) and e["e_vmax"] == pytest.approx(0.1)
    # gap2 is off by 0.1 mm over an excursion of 1 mm, gap1 not at all: RMS 0.1/sqrt(2)
    assert e["e_gap"] == pytest.approx(0.1 / np.sqrt(2))
    assert e["error"] == pytest.approx(0.5)


def test_styles_of_a_perf_profile():
    syms = [(60.0, "void LAMMPS_NS::PairDMPSPH::eval<2, 1, 1, 1>(bool)"),
            (10.0, "LAMMPS_NS::NPairHalfBinNewton::build(LAMMPS_NS::NeighList*)"),
            (5.0, "LAMMPS_NS::BondHarmonic::compute(int, int)"), (1.0, "memcpy")]
    assert vsc.by_style(syms) == {"pair dmp/sph": 60.0, "neighbour lists": 10.0,
                                  "bond harmonic": 5.0, "other": 1.0}


def test_speed_error_smoke_run(plugin_built, tmp_path):
    vse.main(["--out", str(tmp_path), "--quick", "--jobs", "2"])
    rows = list(np.genfromtxt(tmp_path / "speed_error.csv", delimiter=",", names=True,
                              dtype=None, encoding=None))
    assert {r["name"] for r in rows} == set(vse.QUICK)
    ref = [r for r in rows if r["role"] == "reference"][0]
    assert ref["error"] == 0.0
    for r in rows:
        assert r["cost"] > 0 and np.isfinite(r["error"]) and r["n_outside"] == 0
    # sub-cycled runs take fewer steps for the same simulated time
    steps = {r["name"]: r["steps"] for r in rows}
    assert steps["t-respa4"] * 4 == pytest.approx(steps["t-verlet"], rel=0.01)
    assert os.path.getsize(tmp_path / "speed_error.png") > 1000


def test_scaling_smoke_run(plugin_built, tmp_path):
    """bench/valve_scaling.py --quick: the tiny preset through every part (profile, strong and
    weak scaling, projection) and its outputs."""
    vsc.main(["--out", str(tmp_path), "--quick"])
    md = open(tmp_path / "scaling.md").read()
    for head in ("## Profile", "## Strong scaling", "## Weak scaling", "## Projection"):
        assert head in md, head
    rows = list(np.genfromtxt(tmp_path / "runs.csv", delimiter=",", names=True, dtype=None,
                              encoding=None))
    names = {r["name"] for r in rows}
    assert {"profile-verlet", "profile-shipped", "strong-np2-static", "weak-np4"} <= names
    for r in rows:
        assert r["ms_per_step"] > 0 and r["steps"] > 0
    shipped = [r for r in rows if r["name"] == "profile-shipped"][0]
    verlet = [r for r in rows if r["name"] == "profile-verlet"][0]
    assert shipped["respa"] == vse.DEFAULTS["respa"] and verlet["respa"] == 1
    assert os.path.getsize(tmp_path / "scaling.png") > 1000
