"""The valve benchmarks (bench/valve_speed_error.py, bench/valve_scaling.py): their pieces on
made-up input, their smoke runs, and the shipped defaults they mark."""
import csv
import os
import re

import numpy as np
import pytest

from bench import valve_scaling as vsc
from bench import valve_speed_error as vse


def test_defaults_marked_on_the_plot_are_the_decks(tiny_scene):
    """The 'default' points of the speed-error plot run what inputs/valve.in runs unasked:
    its density rule and cfl (read from the deck), its skin, and so the step and the springs'
    sub-steps the deck takes itself; exactly one setting per preset is it, and the reference
    is predict (the paper's rule) at half its step."""
    from geometry import scene as scenes
    for preset in ("tiny", "small"):
        sc = tiny_scene if preset == "tiny" else scenes.ensure("small", 1, png=False)
        dflt = [s for s in vse.SETTINGS if s["preset"] == preset and vse.is_default(s, sc)]
        assert len(dflt) == 1, (preset, dflt)
        s = dflt[0]
        assert s["c0"] is None and s["skin"] is None and s["seed"] == 1
        k = vse.knobs(s, sc)
        want = sc.step(respa=vse.DEFAULTS["respa"], cfl=vse.default_cfl(sc))
        assert (k["dt"], k["respa"]) == (want["dt"], want["respa"])
        assert k["density"] == vse.DEFAULT_DENSITY
    small = scenes.ensure("small", 1, png=False)
    ref = [s for s in vse.SETTINGS if s["role"] == "reference"]
    assert len(ref) == 1 and ref[0]["preset"] == "small"
    kr = vse.knobs(ref[0], small)
    kd = vse.knobs(next(s for s in vse.SETTINGS if s["name"] == "s-predict"), small)
    assert kr["density"] == kd["density"] and kr["dt"] == pytest.approx(kd["dt"] / 2, rel=1e-12)
    # a step beyond the springs' own takes sub-steps by the deck's rule (ab2 at 0.125 h/c0)
    k2 = vse.knobs(next(s for s in vse.SETTINGS if s["name"] == "s-ab2-0.125"), small)
    assert k2["dt"] == pytest.approx(2 * kd["dt"], rel=1e-12) and k2["respa"] == 2


def test_errors_in_units_of_the_noise_rank_the_quiet_observables():
    """A 20% flow error where two draws differ by 40% is half a noise unit; a 3% speed error
    where they differ by 1.5% is two: the setting's x_noise is 2, and the front ranks it so."""
    noise = dict(e_flow=0.4, e_vmax=0.015, e_gap=0.1, e_agg=0.05)
    e = dict(e_flow=0.2, e_vmax=0.03, e_gap=0.05, e_agg=0.0)
    assert vse.in_noise_units(e, noise) == pytest.approx(2.0)
    # an observable the draws did not move counts any difference as infinitely far
    assert vse.in_noise_units(dict(e, e_agg=0.01), dict(noise, e_agg=0.0)) == np.inf
    rows = [dict(name="loud", cost=1.0, error=0.1, x_noise=3.0),
            dict(name="quiet", cost=2.0, error=0.3, x_noise=1.0)]
    assert vse.pareto(rows) == ["loud"]
    assert vse.pareto(rows, "x_noise") == ["loud", "quiet"]


def test_a_stopped_run_is_listed_by_its_error_without_the_build_folder():
    where = os.path.abspath(os.path.join("src-plugin", "pair_dmp_sph_checks.cpp"))
    tail = ("   6720  0.042 3.3e-07\nERROR on proc 0: pair_style dmp/sph: atom 2640 (type 1) has "
            f"density -1562.5; reduce the time step ({where}:165)\n"
            "Last command: run ${nsteps} upto\n")
    assert vse.stop_reason(tail) == ("ERROR on proc 0: pair_style dmp/sph: atom 2640 (type 1) "
                                     "has density -1562.5; reduce the time step")
    assert vse.stop_reason("quit 1\n") == "quit 1"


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
    vse.main(["--out", str(tmp_path), "--quick", "--jobs", "2", "--repeats", "2"])
    rows = list(np.genfromtxt(tmp_path / "speed_error.csv", delimiter=",", names=True,
                              dtype=None, encoding=None))
    assert {r["name"] for r in rows} == set(vse.QUICK)
    ref = [r for r in rows if r["role"] == "reference"][0]
    assert ref["error"] == 0.0
    for r in rows:
        assert r["cost"] > 0 and np.isfinite(r["error"]) and r["n_outside"] == 0
        # the cost is the faster of the two repeats, each a run of its own
        assert r["repeats"] == 2 and r["cost"] <= r["cost_slowest"]
        assert (tmp_path / "runs" / f"{r['name']}-r2" / "log.lammps").is_file()
    # each run takes the steps its dt (the deck's rule for its setting) gives for the same
    # simulated time: ab2 at 0.125 h/c0 half the steps of predict at 0.0625
    steps = {r["name"]: r["steps"] for r in rows}
    from geometry import scene as scenes
    sc = scenes.load(scenes.scene_folder("tiny", 1))
    dt = {s["name"]: vse.knobs(s, sc)["dt"] for s in vse.SETTINGS if s["name"] in steps}
    for name in steps:
        assert steps[name] * dt[name] == pytest.approx(steps["t-predict"] * dt["t-predict"],
                                                       rel=0.01), name
    assert steps["t-ab2-0.125"] * 2 == pytest.approx(steps["t-predict"], abs=2)
    assert {r["name"]: r["density"] for r in rows} == {
        "t-predict": "predict", "t-halfstep": "halfstep", "t-ab2-0.125": "ab2"}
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
    from geometry import scene as scenes
    tiny = scenes.load(scenes.scene_folder("tiny", 1))
    auto = tiny.step(respa=vse.DEFAULTS["respa"], cfl=vse.default_cfl(tiny))["respa"]
    assert shipped["respa"] == auto and verlet["respa"] == 1
    before = [r for r in rows if r["name"] == "profile-before-16"][0]
    assert before["respa"] == 4
    assert os.path.getsize(tmp_path / "scaling.png") > 1000


def test_scaling_strong_only_smoke_run(plugin_built, tmp_path):
    """bench/valve_scaling.py --quick --strong-only: the shipped deck on 1 and 2 ranks, its
    table and runs.csv; efficiency is the 1-rank time over cores x the n-rank time."""
    vsc.main(["--out", str(tmp_path), "--quick", "--strong-only"])
    rows = list(np.genfromtxt(tmp_path / "runs.csv", delimiter=",", names=True, dtype=None,
                              encoding=None))
    assert [r["name"] for r in rows] == ["strong-np1", "strong-np2-none", "strong-np2-static"]
    assert [r["nprocs"] for r in rows] == [1, 2, 2]
    md = open(tmp_path / "scaling.md").read()
    assert "## Strong scaling, tiny preset, the shipped deck" in md
    lines = {ln.split("|")[1].strip(): ln for ln in md.splitlines() if ln.startswith("| np")}
    for r in rows:
        eff = rows[0]["loop"] / (min(r["nprocs"], vsc.CORES) * r["loop"])
        cells = [c.strip() for c in lines[r["name"][len("strong-"):]].split("|")[1:-1]]
        assert cells[1] == str(r["nprocs"]) and cells[4] == vsc.fmt(eff, ".2f"), cells


def test_convergence_reads_a_use_folder_and_never_runs_into_it(tmp_path):
    """--use P=FOLDER: a run in pieces (analysis.valve_job: no log.lammps beside the series)
    that reaches the window is read; one that stops short is an error naming the folder and
    where its series ends, and the folder is left as it was (no run started into it)."""
    from bench import valve_convergence as vcv
    rows = "\n".join(f"{t:g} 0 0.01 0.001 0.001 0 0 0" for t in np.arange(0.0, 1.51, 0.015))
    done, short = tmp_path / "done", tmp_path / "short"
    for d, text in ((done, rows), (short, "\n".join(rows.splitlines()[:40]))):
        d.mkdir()
        (d / "valve_thermo.txt").write_text("# time Q vmax gap1 gap2 n_outside F1 F2\n" + text)
    args = vcv.parse_args(["--presets", "medium", "--use", f"medium={done}", "--time", "1.5",
                           "--out", str(tmp_path / "out")])
    assert vcv.run_preset(args, "medium") == str(done)
    args.use["medium"] = str(short)
    before = sorted(os.listdir(short))
    with pytest.raises(SystemExit, match=r"--use medium=.*short: the run there ends at "
                                         r"t = 0\.585 s, before the window's 1\.5 s"):
        vcv.run_preset(args, "medium")
    assert sorted(os.listdir(short)) == before


def test_convergence_observables_on_a_made_up_series():
    """bench/valve_convergence.py: the valve's figures over a window, and the differences
    from the finest preset, on a series whose answers are known."""
    from bench import valve_convergence as vcv
    t = np.linspace(0.0, 1.0, 101)
    q = np.where(t < 0.8, 1.0, -0.5)                      # forward, then backward
    s = {"time": t, "Q": q, "vmax": 0.1 * t, "gap1": 1e-3 - 0.5e-3 * t, "gap2": 1e-3 + t * 1e-3,
         "n_outside": np.zeros_like(t)}
    o = vcv.observables(s)
    assert o["vmax"] == pytest.approx(0.1) and o["gap1_min"] == pytest.approx(0.5)
    assert o["gap2_max"] == pytest.approx(2.0)
    # between the tips' surfaces: the centres' distance less dx (none without dx)
    assert np.isnan(o["gap1_surf"])
    os_ = vcv.observables(s, dx=1e-4)
    assert os_["gap1_surf"] == pytest.approx(0.4) and os_["gap2_surf"] == pytest.approx(1.9)
    assert o["volume"] == pytest.approx((0.8 - 0.1) * 1e6, rel=0.02)
    assert o["backflow"] == pytest.approx(0.1 / 0.9, rel=0.05)
    assert np.isnan(o["field_speed"])                     # no frames: no field speed
    frames = (np.array([0.0, 0.4, 0.9]), np.array([0.01, 0.03, 0.05]))
    assert vcv.observables(s, upto=0.5, fields=frames)["field_speed"] == pytest.approx(0.03)
    w = vcv.observables(s, upto=0.5)
    assert w["t_end"] == pytest.approx(0.5) and w["vmax"] == pytest.approx(0.05)
    assert w["backflow"] == 0.0
    rows = [dict(preset="small", dx=4e-4, window="0-1 s", **o),
            dict(preset="medium", dx=2e-4, window="0-1 s", **dict(o, vmax=0.2))]
    d = {r["preset"]: r for r in vcv.relative_to_finest(rows)}
    assert d["medium"]["vmax"] == 0.0 and d["small"]["vmax"] == pytest.approx(-0.5)
    assert d["small"]["finest"] == "medium"
    assert vcv.parse_limit(["paper=0.2"]) == {"paper": 0.2}
    with pytest.raises(SystemExit, match="PRESET=SECONDS"):
        vcv.parse_limit(["huge=1"])


def test_convergence_smoke_run(plugin_built, tmp_path):
    """The study on two presets with a shorter run for one: both windows in the table, the
    finest preset at 0 difference, the figure; a second call reuses the finished runs."""
    from bench import valve_convergence as vcv
    args = ["--presets", "tiny", "small", "--time", "0.01", "--limit", "small=0.005",
            "--np", "1", "--out", str(tmp_path)]
    vcv.main(args)
    rows = list(np.genfromtxt(tmp_path / "convergence.csv", delimiter=",", names=True,
                              dtype=None, encoding=None))
    assert {(r["preset"], r["window"]) for r in rows} == {
        ("tiny", "0-0.01 s"), ("tiny", "0-0.005 s"), ("small", "0-0.005 s")}
    for r in rows:
        assert np.isfinite(r["vmax"]) and r["gap1_min"] > 0
        # both speeds: the field's, on 2 mm cells, never above the fastest particle's
        assert 0 <= r["field_speed"] <= r["vmax"] * (1 + 1e-9)
    md = open(tmp_path / "convergence.md").read()
    assert "| small | 0-0.005 s | small | +0.0% |" in md
    assert os.path.getsize(tmp_path / "convergence.png") > 1000
    assert os.path.getsize(tmp_path / "series.png") > 1000
    log = tmp_path / "tiny-t0.01" / "log.lammps"
    before = os.path.getmtime(log)
    vcv.main(args)
    assert os.path.getmtime(log) == before
    # the saved series, cut to each preset's window, give the same table without the runs
    saved = tmp_path / "series"
    assert (saved / "tiny" / "valve_run.txt").read_text().startswith("preset tiny")
    assert np.loadtxt(saved / "small" / "valve_thermo.txt", ndmin=2)[-1, 0] <= 0.005 + 1e-12
    assert (saved / "small" / "valve_frames.csv").is_file()
    again = tmp_path / "again"
    vcv.main(["--presets", "tiny", "small", "--time", "0.01", "--limit", "small=0.005",
              "--use", f"tiny={saved / 'tiny'}", f"small={saved / 'small'}", "--out", str(again)])
    assert (again / "convergence.md").read_text() == md


def test_force_figures_on_a_made_up_cycle():
    """bench/valve_force.py: each valve's narrowest gap in its own half of the cycle, and the
    issue-12 criteria, on a series whose answers are known."""
    from bench import valve_force as vf
    dx, period = 4e-4, 3.0
    t = np.linspace(0.0, period, 301)[:-1]
    first = t < period / 2
    # valve 1 closes to 1 dx in the first half (and opens wide in the second, which must not
    # count); valve 2 closes only to 2 dx in the second half (and is at 1 dx in the first,
    # which must not count either)
    gap1 = np.where(first, 1e-3 - (1e-3 - dx) * np.sin(np.pi * t / period), 3e-3)
    gap2 = np.where(first, dx, 2 * dx)
    q = np.where(first, 2.0, -0.1)
    s = {"time": t, "Q": q, "vmax": np.full_like(t, 0.045), "gap1": gap1, "gap2": gap2,
         "n_outside": np.zeros_like(t)}
    f = vf.figures(s, period, dx)
    assert f["gap1_closed_dx"] == pytest.approx(1.0, abs=1e-3) and f["ok_valve1"]
    assert f["gap2_closed_dx"] == pytest.approx(2.0) and not f["ok_valve2"]
    assert f["vmax_vs_paper"] == pytest.approx(0.125) and f["ok_vmax"]
    assert f["backflow"] == pytest.approx(0.1 / 2.1, rel=0.02) and f["ok_backflow"]
    assert not f["ok_all"]
    f2 = vf.figures(dict(s, gap2=np.full_like(t, dx), vmax=np.full_like(t, 0.06)), period, dx)
    assert f2["ok_valve2"] and not f2["ok_vmax"] and not f2["ok_all"]
    assert vf.case_name(0.2, 1.0) == "F0.2" and vf.case_name(1.0, 0.05) == "F1-g0.05"
    with pytest.raises(SystemExit, match="NAME=FOLDER"):
        vf.parse_args(["--use", "F0.2"])
    assert vf.parse_args(["--cases", "0.2:1", "1:0.05"]).cases == [(0.2, 1.0), (1.0, 0.05)]
    for bad in ("0.2", "a:b"):
        with pytest.raises(SystemExit, match="F_calib:leaf_damping pairs"):
            vf.parse_args(["--cases", bad])


def test_force_smoke_run(plugin_built, tmp_path):
    """Two cases on tiny for a few steps (one with the leaflets' damping changed, which must
    reach the deck), the table and the figure; a second call reuses the finished runs."""
    from bench import valve_force as vf
    args = ["--preset", "tiny", "--F-calib", "1", "--leaf-damping", "1", "0.5", "--time", "0.005",
            "--jobs", "1", "--out", str(tmp_path)]
    vf.main(args)
    md = open(tmp_path / "force.md").read()
    assert "| F1 | 1 | 1 |" in md and "| F1-g0.5 | 1 | 0.5 |" in md
    run = open(tmp_path / "F1-g0.5" / "log.lammps").read()
    assert re.search(r"fix damp_l\s+leaflet\s+viscous 0.4\n", run)  # tiny's 0.8 kg/s, halved
    assert os.path.getsize(tmp_path / "force.png") > 1000
    log = tmp_path / "F1" / "log.lammps"
    before = os.path.getmtime(log)
    vf.main(args)
    assert os.path.getmtime(log) == before


def test_eps_wall_contrast_spread_is_the_range_of_the_draws():
    """Draws 2 apart without the attraction, 1 apart with it: the spread is 2 (the larger
    range), so a difference of 3 is within twice it and one of 5 beyond."""
    from bench import eps_wall_contrast as ewc
    rows = [{"wall": w, "seed": k, "eps": 1e-6, "near": v} for w, vals in
            (("none", (10.0, 12.0)), ("same", (13.5, 14.5))) for k, v in enumerate(vals, 1)]
    none, same, diff, spread = ewc.contrast(rows, 1e-6, "near")
    assert (none, same, diff, spread) == (11.0, 14.0, 3.0, 2.0)
    assert not abs(diff) > 2 * spread
    moved = [dict(r, near=r["near"] + 2 * (r["wall"] == "same")) for r in rows]
    _, _, diff, spread = ewc.contrast(moved, 1e-6, "near")
    assert diff == 5.0 and abs(diff) > 2 * spread
    assert ewc.contrast(rows, 1e-9, "near") is None


def test_eps_wall_contrast_smoke_run(plugin_built, tmp_path):
    """bench.eps_wall_contrast end to end on tiny (one eps, 0.02 s, two draws, both cases):
    eps_wall reaches the decks (0 without, the run's scaled eps with), and with the
    attraction more agglomerates sit on the leaflets in each draw (measured: 10.2 against 4,
    11.5 against 9), which the table reports."""
    from bench import eps_wall_contrast as ewc
    out = tmp_path / "contrast"
    assert ewc.main(["--preset", "tiny", "--eps", "1e-6", "--time", "0.02", "--nframes", "3",
                     "--jobs", "2", "--out", str(out), "--quiet"]) == 0
    for wall, expect in (("none", 0.0), ("same", 64e-6)):
        for seed in (1, 2):
            rec = dict(ln.split() for ln in open(out / f"wall-{wall}-s{seed}" / "eps_1e-06" /
                                                 "valve_run.txt"))
            assert float(rec["eps_wall"]) == pytest.approx(expect) and int(rec["seed"]) == seed
    rows = list(csv.DictReader(open(out / "contrast.csv")))
    assert len(rows) == 4
    on = {(r["wall"], r["seed"]): float(r["n_on"]) for r in rows}
    assert on[("same", "1")] > on[("none", "1")] and on[("same", "2")] > on[("none", "2")]
    table = (out / "contrast.md").read_text()
    assert "| 1e-06 | agglomerates on a leaflet |" in table


def test_eps_wall_contrast_keeps_its_runs_and_tabulates_from_them(plugin_built, tmp_path):
    """With --keep the four sweeps keep their runs where the eps sweep's report finds them
    (main, seed2, eps-wall-s1, eps-wall-s2), and a fresh --out tabulates the same rows from
    the kept summaries, without the dumps."""
    from bench import eps_wall_contrast as ewc
    keep = tmp_path / "kept"
    common = ["--preset", "tiny", "--eps", "1e-6", "--time", "0.02", "--nframes", "3",
              "--jobs", "2", "--keep", str(keep), "--quiet"]
    assert ewc.main(common + ["--out", str(tmp_path / "runs")]) == 0
    for part in ("main", "seed2", "eps-wall-s1", "eps-wall-s2"):
        assert os.path.isfile(keep / part / "eps_1e-06" / "valve_leaflets.json")
    assert ewc.main(common + ["--out", str(tmp_path / "fresh"), "--analyse-only"]) == 0
    from_dumps = list(csv.DictReader(open(tmp_path / "runs" / "contrast.csv")))
    from_kept = list(csv.DictReader(open(tmp_path / "fresh" / "contrast.csv")))
    assert len(from_kept) == 4 and from_kept == from_dumps
    assert (keep / "eps_wall_contrast.md").read_text() == \
        (tmp_path / "fresh" / "contrast.md").read_text()


def _fake_run(folder, q_scale, agg_end, seed):
    """A valve run folder as the deck and analysis.valve_plots leave it: a cycle of 3 s whose
    flow is q_scale times a fixed waveform, and a mean agglomerate size rising to agg_end."""
    folder.mkdir()
    t = np.linspace(0.0, 3.0, 301)
    q = q_scale * (np.sin(2 * np.pi * t / 3.0) + 0.2) * 1e-5
    gap = 1e-3 + 0.5e-3 * np.sin(np.pi * t / 3.0)
    rows = np.column_stack([t, q, 0.04 + 0.001 * seed + 0 * t, gap, 2e-3 - 0.5 * (gap - 1e-3),
                            0 * t, 0 * t, 0 * t])
    np.savetxt(folder / "valve_thermo.txt", rows)
    (folder / "valve_run.txt").write_text(f"period 3.0\nseed {seed}\n")
    with open(folder / "valve_agglomerates.csv", "w") as fh:
        fh.write("frame,time,mean_size\n")
        for k, tt in enumerate(np.linspace(0, 3, 7)):
            fh.write(f"{k},{tt},{1 + (agg_end - 1) * tt / 3}\n")
    return str(folder)


def test_valve_compare_judges_differences_by_the_draws_spread(tmp_path):
    """bench.valve_compare: a setting whose flow differs from the reference's by more than the
    spread of the reference's two draws is outside the noise, one within it is inside; the
    agglomerate size is read at the times asked."""
    from bench import valve_compare as vc
    runs = [("ref", _fake_run(tmp_path / "r1", 1.00, 4.0, 1)),
            ("ref", _fake_run(tmp_path / "r2", 1.02, 4.2, 2)),
            ("near", _fake_run(tmp_path / "n1", 1.01, 4.1, 1)),
            ("far", _fake_run(tmp_path / "f1", 1.50, 6.0, 1))]
    rows = vc.compare(runs, "ref", [1.5, 3.0])
    get = {(r["setting"], r["observable"]): r for r in rows}
    flow = get[("ref", "net_flow_per_cycle")]
    assert flow["draws"] == 2 and flow["spread"] == pytest.approx(0.02 * flow["mean"] / 1.01,
                                                                   rel=1e-6)
    assert get[("near", "net_flow_per_cycle")]["within_noise"] is True
    far = get[("far", "net_flow_per_cycle")]
    assert far["within_noise"] is False and far["rel_diff"] == pytest.approx(1.5 / 1.01 - 1,
                                                                             rel=1e-6)
    assert get[("ref", "agg_3")]["mean"] == pytest.approx(4.1)
    assert get[("far", "agg_1.5")]["mean"] == pytest.approx(3.5)
    md = vc.markdown(rows, "ref")
    assert "far - ref (within noise)" in md and "(no)" in md and "(yes)" in md
    with pytest.raises(SystemExit, match="reference 'none'"):
        vc.compare(runs, "none", [3.0])


def test_valve_compare_redoes_its_table_from_saved_series(tmp_path, capsys):
    """--save keeps each run's series under NAME-K; --saved gives the same table without the
    runs; a setting name that cannot be a folder is refused with the fix."""
    from bench import valve_compare as vc
    args = ["--ref", "ref",
            "--run", f"ref={_fake_run(tmp_path / 'r1', 1.00, 4.0, 1)}",
            "--run", f"ref={_fake_run(tmp_path / 'r2', 1.02, 4.2, 2)}",
            "--run", f"far={_fake_run(tmp_path / 'f1', 1.50, 6.0, 1)}"]
    first = vc.main(args + ["--save", str(tmp_path / "saved")])
    assert sorted(p.name for p in (tmp_path / "saved").iterdir()) == ["far-1", "ref-1", "ref-2"]
    again = vc.main(["--ref", "ref", "--saved", str(tmp_path / "saved")])
    def key(rows):
        return {(r["setting"], r["observable"]): r for r in rows}
    assert key(again) == key(first) and len(again) == len(first)
    with pytest.raises(SystemExit):
        vc.main(["--ref", "dt/2", "--run", f"dt/2={tmp_path / 'r1'}", "--save", str(tmp_path / "x")])
    assert "without '/'" in capsys.readouterr().err
