"""inputs/valve.in on the tiny preset: a short run of the whole scene, and MPI agreement."""
import math
import os

import numpy as np
import pytest

from analysis import valve_plots
from analysis.valve_plots import flow_figures, read_series
from conftest import run_lmp
from dmpvalve.paths import VALVE_DECK as DECK
from analysis.dumps import read_frames
from dmpvalve.lmp import deck_defaults
from geometry import rules


def test_one_compressed_cycle(plugin_built, tiny_geometry, tiny_scene, tmp_path):
    """One contraction cycle (period shortened to 1.2 s so the test stays short): valve 2
    opens while section 1 contracts and valve 1 while section 2 does; the net flow runs
    one way; no fluid particle leaves the lumen; the run stays stable. The force is Table 1's
    0.008 N per 1e-4 m of wall (0.064 N per tiny-preset particle), 5 times the calibrated
    default of its day (F_calib 0.2; 2.3 times today's 0.44), so the compressed cycle moves the
    leaflets well beyond the noise. The checks hold under the deck's default reading (dashpot
    leaflets) as under fix viscous ones, with which they were first measured. The flow alone (eps = 1e-16): the sticky particles' clumping
    at rest is the sweep's business (doc/sweep.md)."""
    res = run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=1.2, period=1.2,
                             out=tmp_path, nframes=6, F=tiny_scene.F_table1, eps=1e-16))
    assert "VALVE preset=tiny" in res.stdout
    s = read_series(str(tmp_path))
    figs = flow_figures(s, 1.2)
    assert figs["n_outside_max"] == 0
    assert figs["vmax"] < 1.0, figs
    first = s["time"] < 0.6
    second = s["time"] >= 0.6
    gap0 = s["gap1"][0]
    # section 1 (between valve 1 and valve 2) squeezes: valve 2 opens, valve 1 does not
    assert s["gap2"][first].max() > 1.2 * gap0
    assert s["gap1"][first].max() < 1.1 * gap0
    # section 2 squeezes: valve 1 opens
    assert s["gap1"][second].max() > 1.2 * gap0
    assert figs["net_flow_per_cycle"] > 0
    assert figs["backflow_fraction"] < 0.5
    # leaflets never pass through each other: the two tips of a valve stay apart
    assert min(s["gap1"].min(), s["gap2"].min()) > 0.2 * gap0
    frames = read_frames(tmp_path / "valve.dump")
    assert len(frames) >= 6
    d = frames[-1][2]
    assert np.all(np.isfinite(d["vx"])) and len(d["id"]) == len(frames[0][2]["id"])
    # the results folder of make run: figures, the cycle summary and the agglomerate series
    # (the run record valve_run.txt gives the period, dt and the scene's valve.json)
    valve_plots.main([str(tmp_path)])
    for name in ("valve_series.png", "valve_velocity.png", "valve_agglomerates.png"):
        assert os.path.getsize(tmp_path / name) > 1000, name
    # the animation: one GIF frame per dumped frame, small enough for a browser
    from PIL import Image
    gif = Image.open(tmp_path / "valve_cycle.gif")
    assert gif.n_frames == len(frames) and os.path.getsize(tmp_path / "valve_cycle.gif") < 5e6
    agg = np.genfromtxt(tmp_path / "valve_agglomerates.csv", delimiter=",", names=True)
    assert len(agg) == len(frames) and agg["mean_size"][0] == 1.0
    assert np.all(agg["n_sticky"] == np.sum(frames[0][2]["type"] == tiny_scene.types["sticky"]))
    dt = float(dict(ln.split() for ln in open(tmp_path / "valve_run.txt"))["dt"])
    # from a time on (the sweep's last cycle): the frames at or after it, no other
    from analysis.valve_animation import animate
    late = animate(str(tmp_path), str(tmp_path / "late.gif"), scene=tiny_scene, dt=dt,
                   quiet=True, since=0.6)
    n_late = sum(1 for f in frames if f[0] * dt >= 0.6 - 1e-12)
    assert 0 < n_late < len(frames) and Image.open(late).n_frames == n_late
    # the step the deck took by its rule (its default respa and cfl) is the one Python
    # computes by the same rule, to the last bit
    deck = deck_defaults(DECK)
    cfl = rules.default_step("tiny", deck["density"], deck["cfl"])[1]
    assert dt == tiny_scene.step(respa=deck["respa"], cfl=cfl)["dt"]
    # and so are its springs' sub-steps: respa auto, no sub-cycling at tiny (dt_sp > dt_ac)
    rec = dict(ln.split() for ln in open(tmp_path / "valve_run.txt"))
    assert deck["respa"] == "auto" and rec["respa_rule"] == "auto"
    assert int(rec["respa"]) == tiny_scene.step(respa="auto", cfl=cfl)["respa"] == 1
    assert (rec["density"], float(rec["cfl"])) == rules.default_step("tiny") == ("ab2", 0.125)
    assert agg["time"][-1] == pytest.approx(frames[-1][0] * dt, rel=1e-9)
    summary = dict(ln.strip().split(",") for ln in open(tmp_path / "valve_summary.csv"))
    assert float(summary["net_flow_per_cycle"]) == pytest.approx(figs["net_flow_per_cycle"])


def test_same_run_on_1_and_2_ranks(plugin_built, tiny_geometry, tmp_path):
    dumps = []
    for nprocs in (1, 2):
        out = tmp_path / f"np{nprocs}"
        out.mkdir()
        run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=0.004, period=0.6,
                           out=out, nframes=1), nprocs=nprocs)
        dumps.append(read_frames(out / "valve.dump")[-1][2])
    a, b = dumps
    for key in ("x", "y", "vx", "vy"):
        scale = np.max(np.abs(a[key]))
        assert np.max(np.abs(a[key] - b[key])) < 1e-9 * scale, key


def test_dumps_end_at_the_last_step(plugin_built, tiny_geometry, tiny_scene, tmp_path):
    """A run whose frame interval does not divide its steps (3 frames over 0.002 s: 160
    Verlet steps of the deck's dt, frames every 54): the frames are 0, 54, 108 and the last
    step 160 (written after the run), in both dumps, so "the agglomerates at the end" are at
    the end."""
    run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=0.002, out=tmp_path, nframes=3,
                       respa=1))
    deck = deck_defaults(DECK)
    dt = tiny_scene.step(respa=1, cfl=rules.default_step("tiny", deck["density"], deck["cfl"])[1])["dt"]
    nsteps = math.ceil(0.002 / dt)
    every = math.ceil(nsteps / 3)
    assert nsteps % every != 0                   # the case this test is about
    want = list(range(0, nsteps, every)) + [nsteps]
    for name in ("valve.dump", "valve_sph.dump"):
        frames = read_frames(tmp_path / name)
        assert [f[0] for f in frames] == want, name
        assert len(frames[-1][2]["id"]) == tiny_scene.counts["total"]


@pytest.mark.parametrize("extra, rule", [({}, "acoustic"), ({"dt": 1e-5}, "user"),
                                         ({"respa": 4}, "acoustic")])
def test_run_record_holds_every_time_step_limit(plugin_built, tiny_geometry, tiny_scene,
                                                tmp_path, extra, rule):
    """valve_run.txt gives each term's 1/omega, omega x the step it takes, the stiffest and
    the rule that set dt; the values are the formulas' on the scene's numbers (computed here
    from valve.params.in, not from the deck)."""
    run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=1e-4, out=tmp_path, **extra))
    # one "key value" per line, as every reader of the record assumes
    rec = dict(ln.split() for ln in open(tmp_path / "valve_run.txt"))
    terms = ("ac", "visc", "sp", "fsi", "lj42")
    lim = {k: rec[f"dt_limit_{k}"] for k in terms}
    w = {k: rec[f"omega_step_{k}"] for k in terms}
    v = tiny_scene.value
    dt, respa = float(rec["dt"]), int(rec["respa"])
    expect = {"ac": v("h") / v("c0"),
              "sp": 1.0 / math.sqrt(12.0 * v("Kb_leaf") / v("mass_solid")),
              "fsi": 1.0 / math.sqrt(18.0 * v("Krep") / (2 ** (1 / 3) * v("rstar_fsi") ** 2)
                                     / v("mass"))}
    for k, val in expect.items():
        assert float(lim[k]) == pytest.approx(val, rel=1e-3), k
    assert float(w["ac"]) == pytest.approx(dt / expect["ac"], rel=1e-2)
    assert float(w["sp"]) == pytest.approx(dt / respa / expect["sp"], rel=1e-2)
    assert rec["dt_rule"] == rule
    stiffest = max(w, key=lambda k: float(w[k]))
    assert rec["dt_stiffest"] == stiffest


def test_run_record_holds_every_physical_parameter(plugin_built, tiny_geometry, tiny_scene,
                                                   tmp_path):
    """valve_run.txt gives back every physical parameter a run was given, those the
    benchmarks override included (force, period, waveform, the sticky strengths, the core,
    c0, mu, the springs' K, the damping, the sub-steps): the analysis reads a run's
    parameters there rather than assuming the deck's defaults (analysis.run_record)."""
    from analysis.run_record import read_run_record, run_period
    v = tiny_scene.value
    given = dict(F=0.011, period=2.0, waveform="square", eps=1e-7, eps_wall=2e-8, core=0.2,
                 c0=12.0, mu=0.004, Kb_leaf=0.9 * v("Kb_leaf"), Kb_flex=0.8 * v("Kb_flex"),
                 gamma_leaf=0.5 * v("gamma_leaf"), gamma_flex=0.5 * v("gamma_flex"), respa=2,
                 damping_leaf="viscous")
    run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=1e-4, out=tmp_path, **given))
    rec = read_run_record(str(tmp_path))
    for key, val in given.items():
        assert rec[key] == (val if isinstance(val, str) else pytest.approx(val, rel=1e-5)), key
    # the walls keep the default reading's fix viscous; the given F is recorded as its
    # F_calib, a multiple of Table 1's force per particle
    assert rec["damping_flex"] == "viscous"
    assert rec["F_calib"] == pytest.approx(0.011 / tiny_scene.F_table1, rel=1e-5)
    assert run_period(rec) == 2.0
    assert float(rec["dt"]) == pytest.approx(tiny_scene.step(respa=2, cfl=float(rec["cfl"]),
                                                             c0=12.0)["dt"], rel=1e-12)


@pytest.mark.parametrize("given, leaf, flex, F_calib", [
    ({}, "bond", "viscous", 0.44),                                   # the default: mixed
    ({"damping": "viscous"}, "viscous", "viscous", 0.58),
    ({"damping": "bond"}, "bond", "bond", 0.44),
    ({"damping_leaf": "viscous"}, "viscous", "viscous", 0.58),       # mixed's walls kept
    ({"F_calib": 0.3}, "bond", "viscous", 0.3),
])
def test_the_force_follows_the_leaflets_reading(plugin_built, tiny_geometry, tiny_scene,
                                                tmp_path, given, leaf, flex, F_calib):
    """F_calib auto takes the field-speed calibration of the leaflets' reading (0.44 with
    dashpots, 0.58 with fix viscous: doc/valve.md, "Calibration of F"); the run record says
    which reading and force the run took."""
    from analysis.run_record import read_run_record
    run_lmp(DECK, dict(geom=tiny_geometry, preset="tiny", time=1e-4, out=tmp_path, **given))
    rec = read_run_record(str(tmp_path))
    assert (rec["damping_leaf"], rec["damping_flex"]) == (leaf, flex)
    assert rec["F_calib"] == pytest.approx(F_calib, rel=1e-9)
    assert rec["F"] == pytest.approx(F_calib * tiny_scene.F_table1, rel=1e-12)


@pytest.mark.parametrize("preset, given", [
    ("tiny", {}), ("small", {}), ("small", {"density": "predict"}),
    ("tiny", {"density": "predict"}), ("small", {"cfl": "0.1"}), ("small", {"density": "halfstep"})])
def test_the_decks_default_step_is_the_one_python_computes(plugin_built, tmp_path, preset, given):
    """-var density auto and -var cfl auto (the deck's defaults): ab2 at 0.125 h/c0 at
    every preset, each rule's own step where only the rule is given (predict: 0.0625); the run
    record says what geometry.rules.default_step says, and the step follows from it."""
    from geometry import scene as scenes
    sc = scenes.ensure(preset, 1, png=False)
    run_lmp(DECK, dict(given, geom=sc.folder, preset=preset, time=1e-6, nframes=1, out=tmp_path))
    rec = dict(ln.split() for ln in open(tmp_path / "valve_run.txt"))
    density, cfl = rules.default_step(preset, given.get("density", "auto"), given.get("cfl", "auto"))
    assert (rec["density"], float(rec["cfl"])) == (density, cfl)
    assert float(rec["dt"]) == sc.step(respa="auto", cfl=cfl)["dt"]
    assert int(rec["respa"]) == sc.step(respa="auto", cfl=cfl)["respa"]
