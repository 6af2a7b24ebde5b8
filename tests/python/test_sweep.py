"""analysis.sweep and analysis.sweep_report: a tiny two-eps sweep end to end (resume, refusal
to overwrite, a failing run), and the report's claim logic on synthetic series."""
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from analysis import sweep, sweep_keep, sweep_report
from analysis.cli import UserError
from conftest import ROOT, mpi_env
from geometry import scene as scenes
from geometry.scene import load as load_scene


def _sweep(args, check=True):
    res = subprocess.run([sys.executable, "-m", "analysis.sweep", *args], cwd=ROOT,
                         env=mpi_env(), capture_output=True, text=True, timeout=600)
    if check:
        assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return res


@pytest.fixture(scope="module")
def tiny_sweep(plugin_built, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    geom = tmp_path_factory.mktemp("geom")
    # sticky particles started inside the 4-2 reach (sticky_spacing 2), so that eps shows in
    # 0.03 s without a flow; the sweep reads a scene it finds in --geom
    scenes.generate(geom, "tiny", png=False, overrides={"sticky_spacing": 2.0})
    args = ["--out", str(out), "--geom", str(geom), "--preset", "tiny", "--time", "0.03",
            "--eps", "1e-16", "1e-5", "--nframes", "4", "--jobs", "2", "--progress", "1"]
    res = _sweep(args)
    return out, geom, args, res


def test_two_eps_sweep_writes_runs_figures_and_report(tiny_sweep):
    out, geom, _, res = tiny_sweep
    assert "2 to run" in res.stdout and "finished in" in res.stdout
    index = json.load(open(out / "sweep.json"))
    assert [r["eps"] for r in index["runs"]] == [1e-16, 1e-5]
    dx = load_scene(geom).dx
    # the mass scaling of eps: eps_run = eps (dx / 1e-4)^2
    assert index["runs"][1]["eps_run"] == pytest.approx(1e-5 * (dx / 1e-4) ** 2, rel=1e-12)
    for r in index["runs"]:
        done = json.load(open(out / r["folder"] / "done.json"))
        assert done["params"]["eps_run"] == r["eps_run"]
        assert done["summary"]["n_outside"] == 0
        assert os.path.isfile(out / r["folder"] / "valve_agglomerates.csv")
    for stem in ("fig3_velocity", "fig4_mean_size_time", "fig5_mean_size_log_eps",
                 "fig6_agglomerates"):
        assert os.path.getsize(out / f"{stem}.png") > 1000
        assert os.path.getsize(out / f"{stem}.csv") > 20
    ref = sweep_report.read_csv(out / "eps_1e-16" / "valve_agglomerates.csv")
    sticky = sweep_report.read_csv(out / "eps_1e-05" / "valve_agglomerates.csv")
    # the 2 dx draw: everyone alone at t = 0; no attraction keeps it so for 0.03 s
    assert sticky["mean_size"][0] == 1.0 and ref["mean_size"][-1] < 1.05
    # eps = 1e-5 J pulls the sticky particles together within 0.03 s
    assert sticky["mean_size"][-1] > 1.5
    report = open(out / "report.md").read()
    assert "| 1e-05 |" in report and "## The paper's claims" in report
    # Figure 4's CSV holds every frame of both runs
    fig4 = np.genfromtxt(out / "fig4_mean_size_time.csv", delimiter=",", names=True)
    assert len(fig4) == len(ref["time"]) + len(sticky["time"])


def test_sweep_resumes_and_never_overwrites(tiny_sweep):
    out, _, args, _ = tiny_sweep
    stamp = os.path.getmtime(out / "eps_1e-05" / "done.json")
    res = _sweep(args + ["--no-report"])
    assert "2 finished before, 0 to run" in res.stdout
    assert os.path.getmtime(out / "eps_1e-05" / "done.json") == stamp
    # the same folder with another simulated time: refused, nothing touched
    changed = [a if a != "0.03" else "0.04" for a in args]
    res = _sweep(changed + ["--no-report"], check=False)
    assert res.returncode == 2
    assert "holds a finished run with other parameters" in res.stderr
    assert os.path.getmtime(out / "eps_1e-05" / "done.json") == stamp


def test_report_names_the_runs_it_leaves_out(tiny_sweep, tmp_path):
    """A run without done.json (stopped, failed) is not in the tables: the report says so."""
    out, _, _, _ = tiny_sweep
    copy = tmp_path / "sweep"
    shutil.copytree(out, copy)
    os.remove(copy / "eps_1e-05" / "done.json")
    assert sweep_report.main([str(copy), "--quiet"]) == 0
    report = (copy / "report.md").read_text()
    assert "Left out (no done.json: not finished, or failed): eps 1e-05;" in report
    assert "claims are of the 1 finished run." in report


def test_failing_run_is_recorded_and_the_sweep_exits_1(plugin_built, tiny_sweep, tmp_path):
    _, geom, _, _ = tiny_sweep
    res = _sweep(["--out", str(tmp_path), "--geom", str(geom), "--time", "0.01",
                  "--eps", "1e-8", "--var", "waveform=bogus", "--no-report"], check=False)
    assert res.returncode == 1
    failed = json.load(open(tmp_path / "eps_1e-08" / "failed.json"))
    assert failed["rc"] != 0 and "bogus" in failed["log_tail"]
    assert not os.path.exists(tmp_path / "eps_1e-08" / "done.json")


@pytest.mark.parametrize("bad, msg", [
    (["--eps", "1e-8", "1e-8"], "lists a value twice"),
    (["--eps", "-1"], "must be > 0"),
    (["--var", "eps=1"], "set it with its own option"),
    (["--var", "novalue"], "NAME=VALUE"),
    (["--jobs", "0"], "--jobs and --np must be >= 1"),
    (["--eps-wall", "sticky"], "is not 'none', 'same' or a strength"),
    (["--eps-wall", "0"], "must be > 0"),
    (["--var", "eps_wall=1e-6"], "set it with its own option"),
])
def test_bad_arguments(bad, msg, tmp_path, capsys):
    with pytest.raises(SystemExit):
        sweep.parse_args(["--out", str(tmp_path)] + bad)
    assert msg in capsys.readouterr().err


# --- the report's claim logic on synthetic series -----------------------------------------

def _run(eps, mean_end, near_far=1.5, shape="plateau"):
    t = np.linspace(0, 5, 41)
    grow = 1 - np.exp(-t / 1.0) if shape == "plateau" else t / t[-1]
    mean = 1 + (mean_end - 1) * grow
    far = mean / np.where(mean > 1.01, near_far, 1.0) ** 0.5
    near = far * np.where(mean > 1.01, near_far, 1.0)
    agg = {"time": t, "mean_size": mean, "mean_near": near, "mean_far": far,
           "largest": np.ceil(mean * 3), "n_sticky": np.full_like(t, 200),
           "n_agglomerates": 200 / mean}
    return {"eps": eps, "eps_run": eps, "agg": agg, "wall_s": 60.0,
            "series": {"vmax": np.full(5, 0.05)}, "summary": {"atoms": 3556}}


def test_claims_on_a_series_with_the_papers_shape():
    """Flat below 1e-8, then linear in log10 eps: onset bracket (1e-9, 1e-8] or (1e-8, 1e-7],
    slope and R^2 exact, plateau and near-leaflet ratio found."""
    eps = [1e-16, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 2e-5]
    runs = [_run(e, 1.0 + max(0.0, 0.8 * (math.log10(e) + 8))) for e in eps]
    res = sweep_report.analyse_sweep(runs, t_report=5.0 * 12.5 / 15, tol=0.05)
    assert res["onset_lo"] == 1e-8 and res["onset_hi"] == 1e-7
    # fit from the bracket's lower end to 1e-6: 1e-8, 1e-7, 1e-6
    assert list(np.array(eps)[res["fit_sel"]]) == [1e-8, 1e-7, 1e-6]
    factor = 1 - math.exp(-12.5 / 15 * 5)
    assert res["slope"] == pytest.approx(0.8 * factor, rel=1e-3)   # frames 0.125 s apart
    assert res["r2"] == pytest.approx(1.0, abs=1e-12)
    verdicts = {c: v for c, _, v in sweep_report.claims(res)}
    assert all(v == "**yes**" for v in verdicts.values()), verdicts


def test_claims_fail_where_the_series_does_not_have_them():
    """Agglomeration at every eps, linear growth in time, no near-leaflet excess: the
    small-eps, plateau and near-leaflet claims are reported as not reproduced."""
    eps = [1e-16, 1e-10, 1e-9, 1e-8, 1e-7]
    runs = [_run(1e-16, 1.0)] + [_run(e, 2.0 + 0.01 * k, near_far=0.8, shape="linear")
                                 for k, e in enumerate(eps[1:])]
    res = sweep_report.analyse_sweep(runs, t_report=5.0, tol=0.05)
    verdicts = {c.split(" (")[0]: v for c, _, v in sweep_report.claims(res)}
    assert verdicts["No agglomeration at small eps"] == "**no**"
    assert verdicts["Mean size levels off in time"] == "**no**"
    assert verdicts["Larger agglomerates near the leaflets"] == "**no**"
    assert res["onset_lo"] == 1e-16 and res["onset_hi"] == 1e-10


@pytest.mark.parametrize("option, expect", [("none", None), ("same", 64e-6), (2e-6, 128e-6)])
def test_eps_wall_reaches_the_deck_scaled_as_eps(tiny_scene, tmp_path, option, expect):
    """--eps-wall same gives each run its own (scaled) eps as eps_wall, a number is scaled
    as eps is (x (dx/1e-4)^2 = 64 at tiny), none leaves the deck's 0 and the run's
    parameters as they were (so finished sweeps of the paper's model are still recognised)."""
    args = sweep.parse_args(["--out", str(tmp_path), "--eps", "1e-6"] +
                            ["--eps-wall", str(option)])
    run = sweep.Run(1e-6, args, str(tmp_path / "geom"), {"preset": "tiny"}, tiny_scene)
    if expect is None:
        assert "eps_wall" not in run.params and "eps_wall" not in run.cmd
    else:
        assert run.params["eps_wall_run"] == pytest.approx(expect)
        i = run.cmd.index("eps_wall")
        assert run.cmd[i - 1] == "-var" and float(run.cmd[i + 1]) == pytest.approx(expect)


# --- the kept outputs: the report and the resume from a folder without dumps ----------------

@pytest.fixture(scope="module")
def kept_sweep(tiny_sweep, tmp_path_factory):
    """The tiny sweep's runs kept by analysis.sweep_keep into a folder of their own."""
    out, geom, args, _ = tiny_sweep
    keep = tmp_path_factory.mktemp("kept")
    assert sweep_keep.main([str(out), str(keep), "--quiet"]) == 0
    return out, keep, args


def test_kept_runs_hold_what_the_report_needs_and_no_dump(kept_sweep):
    out, keep, args = kept_sweep
    geom = args[args.index("--geom") + 1]
    from analysis import sweep_keep
    for label in ("eps_1e-16", "eps_1e-05"):
        names = set(os.listdir(keep / label))
        assert {"done.json", "valve_run.txt", "valve_thermo.txt", "valve_agglomerates.csv",
                "valve_frames.csv", "valve_density.csv", "valve_leaflets.json",
                sweep_keep.FIGURE_FRAMES} <= names
        assert not any(n.endswith(".dump") or n.endswith(".restart") for n in names)
        kept, done = (json.load(open(f / label / "done.json")) for f in (keep, out))
        assert all(kept[k] == done[k] for k in ("params", "wall_s", "summary"))
        # no machine's folder: the checkout's relative, the sweep's under SWEEP/
        assert not any(t.startswith((str(out), ROOT)) for t in kept["command"]), kept["command"]
        assert f"SWEEP/{label}/valve.in" in kept["command"]
        rec = dict(ln.rstrip("\n").partition(" ")[::2] for ln in open(keep / label /
                                                                     "valve_run.txt"))
        assert rec["geom"] == geom      # a folder outside the checkout stays as it is
    # the figures' frames: Fig. 3's phase frames and the last one, in float32
    picks = sweep_keep.load_figure_frames(str(keep / "eps_1e-05" / sweep_keep.FIGURE_FRAMES))
    dumped = sweep_keep.pick_figure_frames(str(out / "eps_1e-05"))
    assert [p[0] for p in picks] == [p[0] for p in dumped]
    for (_, (step, _, a)), (_, (step_d, _, b)) in zip(picks, dumped):
        assert step == step_d
        order_a, order_b = np.argsort(a["id"]), np.argsort(b["id"])
        for col in ("x", "y", "vx", "vy"):
            np.testing.assert_allclose(a[col][order_a], b[col][order_b], rtol=1e-6, atol=1e-12)
        assert np.array_equal(a["type"][order_a], b["type"][order_b])


def _table(report):
    """The report's lines up to the figures (the run table, claims, cycles, noise)."""
    text = report.read_text()
    return text[:text.index("## Figures")]


def test_report_from_the_kept_folder_equals_the_one_from_the_runs(kept_sweep):
    out, keep, _ = kept_sweep
    assert sweep_report.main([str(out), "--quiet"]) == 0
    assert sweep_report.main([str(keep), "--quiet"]) == 0
    assert _table(keep / "report.md") == _table(out / "report.md")
    for stem in ("fig3_velocity", "fig5_mean_size_log_eps", "fig6_agglomerates"):
        assert os.path.getsize(keep / f"{stem}.png") > 1000
    # Fig. 6's sizes come from the kept frame: the same agglomerates as from the dump
    a = np.genfromtxt(out / "fig6_agglomerates.csv", delimiter=",", names=True)
    b = np.genfromtxt(keep / "fig6_agglomerates.csv", delimiter=",", names=True)
    assert np.array_equal(a["size"], b["size"]) and np.array_equal(a["id"], b["id"])


def test_sweep_resumes_from_the_kept_folder_alone(kept_sweep, tmp_path):
    """A fresh --out with the kept folder: nothing runs, the report comes from the kept
    outputs; a kept run with other parameters is refused."""
    _, keep, args = kept_sweep
    fresh = tmp_path / "fresh"
    i = args.index("--out")
    moved = args[:i + 1] + [str(fresh)] + args[i + 2:]
    res = _sweep(moved + ["--keep", str(keep)])
    assert "2 finished before, 0 to run" in res.stdout
    assert not any(p.name.endswith(".dump") for p in fresh.rglob("*"))
    assert "| 1e-05 |" in (keep / "report.md").read_text()
    changed = [a if a != "0.03" else "0.04" for a in moved]
    res = _sweep(changed + ["--keep", str(keep), "--no-report"], check=False)
    assert res.returncode == 2 and "holds a finished run with other parameters" in res.stderr


def test_keep_is_refused_as_the_out_folder(tmp_path, capsys):
    with pytest.raises(SystemExit):
        sweep.parse_args(["--out", str(tmp_path), "--keep", str(tmp_path)])
    assert "is the --out folder" in capsys.readouterr().err


def test_a_difference_within_twice_the_draws_spread_is_not_a_finding():
    """Two draws 0.2 apart at 1e-6: a rise of 0.3 over the reference no longer counts as
    agglomeration, one of 0.5 does; the near-leaflet excess likewise."""
    eps = [1e-16, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6]
    t_report = 5.0 * 12.5 / 15
    runs = [_run(1e-16, 1.0)] + [_run(e, 1.0 + (0.3 if e < 1e-6 else 0.5), near_far=1.3)
                                 for e in eps[1:]]
    draws = [dict(_run(1e-6, 1.7, near_far=1.1), seed=2)]
    noise = sweep_report.draw_spread(runs, draws, t_report)
    m = runs[-1]["agg"]["mean_size"]
    assert noise["mean"] == pytest.approx(abs(np.interp(t_report, runs[-1]["agg"]["time"], m) -
                                              np.interp(t_report, draws[0]["agg"]["time"],
                                                        draws[0]["agg"]["mean_size"])))
    plain = sweep_report.analyse_sweep(runs, t_report, 0.05)
    noisy = sweep_report.analyse_sweep(runs, t_report, 0.05, noise)
    assert plain["agg"][1:].all()
    assert list(noisy["agg"]) == [False] * 5 + [True]
    assert noisy["onset_lo"] == 1e-7 and noisy["onset_hi"] == 1e-6
    verdicts = {c.split(" (")[0]: (n, v) for c, n, v in sweep_report.claims(noisy)}
    near, verdict = verdicts["Larger agglomerates near the leaflets"]
    assert verdict == "**no**" and "2 x spread of two draws" in near
    assert "noise unmeasured" in sweep_report.claims(plain)[0][1]


def test_compare_section_marks_differences_beyond_the_spread():
    t_report = 5.0 * 12.5 / 15
    runs = [_run(1e-16, 1.0), _run(1e-6, 2.0)]
    other = [_run(1e-6, 2.05), _run(1e-5, 3.0)]
    noise = sweep_report.draw_spread(runs, [dict(_run(1e-6, 1.9), seed=2)], t_report)
    res = sweep_report.analyse_sweep(runs, t_report, 0.05, noise)
    lines = sweep_report.compare_section("viscous", runs, other, t_report, res)
    rows = [ln for ln in lines if ln.startswith("| 1e")]
    assert len(rows) == 1 and rows[0].startswith("| 1e-06 |")
    assert rows[0].split("|")[4].strip() == "no"       # 0.05 apart, spread 0.1 x 2
    far = sweep_report.compare_section("x", runs, [_run(1e-6, 2.5)], t_report, res)
    assert [ln for ln in far if ln.startswith("| 1e")][0].split("|")[4].strip() == "**yes**"


def _with_backflow(run, backflow):
    return dict(run, cycles=[{"backflow": backflow}] * 5)


def test_each_eps_is_judged_against_the_spread_near_it():
    """Draws 0.02 apart at 1e-9 and 1.0 apart at 1e-6: 1e-9's 0.3 above the reference counts
    (twice its own spread, 0.04, not twice 1e-6's, 2.0), while 1e-6's 1.5 does not."""
    t_report = 5.0 * 12.5 / 15
    runs = [_run(1e-16, 1.0), _run(1e-9, 1.3), _run(1e-6, 2.5)]
    draws = [dict(_run(1e-9, 1.32), seed=2), dict(_run(1e-6, 3.5), seed=2)]
    noise = sweep_report.draw_spread(runs, draws, t_report)
    assert sweep_report.spread_at(noise, 1e-10) == pytest.approx(noise["rows"][0]["d_mean"])
    assert sweep_report.spread_at(noise, 1e-5) == pytest.approx(noise["rows"][1]["d_mean"])
    res = sweep_report.analyse_sweep(runs, t_report, 0.05, noise)
    assert list(res["agg"]) == [False, True, False]
    small = sweep_report.claims(res)[0]
    assert small[2] == "**no**" and "2 x spread of two draws there 0.0" in small[1]


def test_backflow_against_the_draws_spread_in_noise_and_compare():
    """Mean backflow 6% without attraction, 15% and 17% in the two draws at 1e-6: the rise
    (at least 9 points) exceeds twice the spread (4 points); another sweep 1 point off at
    1e-6 is within it, one 10 points off beyond."""
    t_report = 5.0 * 12.5 / 15
    runs = [_with_backflow(_run(1e-16, 1.0), 0.06), _with_backflow(_run(1e-6, 2.0), 0.15)]
    draws = [dict(_with_backflow(_run(1e-6, 2.1), 0.17), seed=2)]
    noise = sweep_report.draw_spread(runs, draws, t_report)
    assert noise["backflow"] == pytest.approx(0.02)
    lines = sweep_report.noise_section(noise, runs)
    assert "* 1e-06 J: +9.0 / +11.0 points, twice the spread 4.0: **yes**" in lines, lines
    res = sweep_report.analyse_sweep(runs, t_report, 0.05, noise)
    for other, verdict in ((0.16, "no"), (0.25, "**yes**")):
        rows = [ln for ln in sweep_report.compare_section(
            "viscous", runs, [_with_backflow(_run(1e-6, 2.0), other)], t_report, res)
            if ln.startswith("| 1e")]
        assert rows[0].split("|")[10].strip() == verdict, rows


def test_backflow_is_judged_against_the_spread_of_its_own_eps():
    """The backflow's noise grows with eps (at `small` 0.9 points between the draws at 1e-9 J,
    12 at 2e-5 J): a 5-point rise at 1e-9 J is beyond its own draws' spread (1 point), though
    within the 2e-5 J draws' (12 points); the same 5 points at 2e-5 J are within."""
    t_report = 5.0 * 12.5 / 15
    runs = [_with_backflow(_run(1e-16, 1.0), 0.06), _with_backflow(_run(1e-9, 1.1), 0.11),
            _with_backflow(_run(2e-5, 9.0), 0.30)]
    draws = [dict(_with_backflow(_run(1e-9, 1.1), 0.12), seed=2),
             dict(_with_backflow(_run(2e-5, 9.5), 0.18), seed=2)]
    noise = sweep_report.draw_spread(runs, draws, t_report)
    assert noise["backflow"] == pytest.approx(0.12)
    lines = sweep_report.noise_section(noise, runs)
    assert "* 1e-09 J: +5.0 / +6.0 points, twice the spread 2.0: **yes**" in lines, lines
    assert "* 2e-05 J: +24.0 / +12.0 points, twice the spread 24.0: **no**" in lines, lines
    res = sweep_report.analyse_sweep(runs, t_report, 0.05, noise)
    rows = [ln for ln in sweep_report.compare_section(
        "ab2", runs, [_with_backflow(_run(1e-9, 1.1), 0.16), _with_backflow(_run(2e-5, 9.0), 0.35)],
        t_report, res) if ln.startswith("| ")][1:]
    verdict = {r.split("|")[1].strip(): r.split("|")[10].strip() for r in rows}
    assert verdict == {"1e-09": "**yes**", "2e-05": "no"}, rows


def _index(eps, **kw):
    return dict({"preset": "small", "seed": 1, "time": 15.0, "period": 3.0,
                 "eps_scale": "mass", "np": 1, "jobs": 2, "vars": {},
                 "geom": "build/valve/small-s1",
                 "runs": [{"eps": e, "eps_run": 16 * e, "folder": sweep.eps_label(e)}
                          for e in eps]}, **kw)


def test_a_sweep_of_some_eps_adds_to_the_kept_index(tmp_path):
    """The contrast's eps_wall = 0 side keeps into the eps sweep's folder with two of its
    eight eps: the kept index keeps all eight (in eps order) and takes the new ones."""
    keep = str(tmp_path / "main")
    eight = [2e-5, 1e-16, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5]
    sweep_keep.write_kept_index(keep, _index(eight), 100.0)
    sweep_keep.write_kept_index(keep, _index([1e-6, 1e-9], jobs=1), 100.0)
    sweep_keep.write_kept_index(keep, _index([3e-5]), 120.0)
    kept = json.loads((tmp_path / "main" / "sweep.json").read_text())
    assert [r["eps"] for r in kept["runs"]] == sorted(eight + [3e-5])
    assert kept["wall_total_s"] == 120.0 and kept["jobs"] == 2
    with pytest.raises(UserError, match=r"is of another sweep \(time 15.0 there, 6.0 here\)"):
        sweep_keep.write_kept_index(keep, _index([1e-6], time=6.0), 1.0)


def test_a_run_that_finishes_is_kept_at_once(tiny_sweep, tmp_path):
    _, geom, _, _ = tiny_sweep
    keep = tmp_path / "kept"
    _sweep(["--out", str(tmp_path / "out"), "--geom", str(geom), "--preset", "tiny", "--time",
            "0.01", "--eps", "1e-8", "--nframes", "2", "--keep", str(keep), "--no-report"])
    kept, done = (json.load(open(f / "eps_1e-08" / "done.json")) for f in (keep, tmp_path / "out"))
    assert kept["params"] == done["params"] and kept["summary"] == done["summary"]
    assert os.path.isfile(keep / "eps_1e-08" / "figure_frames.npz")
    index = json.load(open(keep / "sweep.json"))
    assert index["geom"] == str(geom) and [r["eps"] for r in index["runs"]] == [1e-8]


def test_portable_folders_name_no_machine():
    from analysis.sweep_keep import portable
    anchors = [("/x/wt", "."), ("/y/results/sweep", "SWEEP")]
    assert portable("/x/wt/build/valve/small-s1", anchors) == "build/valve/small-s1"
    assert portable("/y/results/sweep/eps_1e-06/valve.in", anchors) == "SWEEP/eps_1e-06/valve.in"
    assert portable("/x/wt", anchors) == "."
    assert portable("/x/wtx/a", anchors) == "/x/wtx/a"      # a prefix of a name is no folder
    assert portable("1.6e-05", anchors) == "1.6e-05"


def test_cycles_section_gives_each_cycle_and_the_mean():
    rows = [dict(eps=1e-6, cycle=k, backflow=b, gap1_dx=0.5, gap2_dx=7.0)
            for k, b in ((1, 0.10), (2, 0.30))]
    lines = sweep_report.cycles_section(rows)
    assert lines[-1] == "| 1e-06 | 10.0% (0.50 / 7.00) | 30.0% (0.50 / 7.00) | 20.0% |"
    assert sweep_report.cycles_section([]) == ["No run holds a complete contraction cycle."]


def test_a_kept_run_of_another_step_is_refused_whatever_the_default(kept_sweep, tmp_path):
    """Runs are told apart by the fluid's step they took, not by whether it was given: a kept
    run written before the index had a step (params without one) and recorded at density
    predict, cfl 0.0625 is refused by a sweep at tiny's default (ab2, 0.125), with both steps
    named, and taken by the sweep that gives that step as -var; an index of that step merges
    with a sweep giving it and refuses one at the default."""
    _, keep, args = kept_sweep
    old = tmp_path / "old"
    shutil.copytree(keep, old)
    for run in ("eps_1e-16", "eps_1e-05"):
        rec = old / run / "valve_run.txt"
        lines = [ln for ln in rec.read_text().splitlines()
                 if not ln.startswith(("density ", "cfl "))]
        rec.write_text("\n".join(lines + ["density predict", "cfl 0.0625"]) + "\n")
        done = json.loads((old / run / "done.json").read_text())
        del done["params"]["step"]
        (old / run / "done.json").write_text(json.dumps(done))
    index = json.loads((old / "sweep.json").read_text())
    del index["step"]
    (old / "sweep.json").write_text(json.dumps(index))
    i = args.index("--out")
    fresh = args[:i + 1] + [str(tmp_path / "fresh")] + args[i + 2:] + ["--keep", str(old),
                                                                       "--no-report"]
    res = _sweep(fresh, check=False)
    assert res.returncode == 2
    assert ("holds a run at density predict, cfl 0.0625; this sweep runs density ab2, cfl "
            "0.125") in res.stderr
    res = _sweep(fresh + ["--var", "density=predict", "--var", "cfl=0.0625"])
    assert "2 finished before, 0 to run" in res.stdout
    kept = json.loads((old / "sweep.json").read_text())
    assert kept["step"] == {"density": "predict", "cfl": 0.0625}
    with pytest.raises(UserError, match="is of another sweep"):
        sweep_keep.merged_runs(str(old / "sweep.json"),
                               dict(kept, vars={}, step={"density": "ab2", "cfl": 0.125}))
