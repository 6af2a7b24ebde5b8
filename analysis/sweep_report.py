"""Figures 3 to 6 of Baksamawi et al. (2021) and a report from an eps sweep (analysis.sweep).

  /usr/bin/python3 -m analysis.sweep_report OUT [--t-report T] [--tol 0.05]
                                            [--draws DIR] [--compare LABEL=DIR ...]

reads OUT/sweep.json and each run's valve_agglomerates.csv, valve_thermo.txt, valve_frames.csv
and valve.dump (or, in a kept sweep, analysis.sweep_keep's figure_frames.npz), and writes in
OUT, each figure as PNG plus the CSV of what it shows:

* ``fig3_velocity``: fluid speed while section 1 and while section 2 contract (the run of
  ``--fig-eps``, default 1e-6 J where the sweep has it, else the largest eps), last cycle,
  with the field speed (analysis.field_speed) of each frame;
* ``fig4_mean_size_time``: mean agglomerate size (singles count 1) against time, per eps;
* ``fig5_mean_size_log_eps``: mean size at ``--t-report`` against log10 eps, the onset
  bracket and the linear fit over the paper's Figure 5 range;
* ``fig6_agglomerates``: the last frame of the ``--fig-eps`` run, sticky particles coloured by
  the size of their agglomerate, around each valve, near-leaflet regions outlined;
* ``backflow_cycles.csv``: the valve's backflow and gaps in every cycle of every run
  (analysis.valve_cycles);
* ``report.md``: the sweep's table and, for each claim of the paper, whether it is reproduced.

**Noise** (``--draws DIR``: the same sweep at another seed, usually at a few eps). The spread
at an eps is the difference between the two draws' values there (mean size at t_report,
near/elsewhere ratio, mean backflow per cycle). A run agglomerates only where its mean size
exceeds the reference's by more than twice the spread of the draw nearest in log10 eps (the
mean size's noise grows with its size), and a backflow above the reference's, or another
sweep's, beyond twice the backflow's spread there (it grows with eps: 0.9 points at 1e-9 J,
12 at 2e-5 J at `small`); the rise of Fig. 5 and larger agglomerates near the leaflets count
only beyond twice the largest spread of their quantity. Without draws, the verdicts say that
the noise is unmeasured.
``--compare LABEL=DIR`` (repeatable) sets another sweep beside this one at the eps both hold
(the eps_wall contrast, the other damping reading), each difference against twice the spread.

**Definitions** (the report repeats them). The reference is the run of the smallest eps
(1e-16: no attraction): its mean size above 1 counts sticky particles that merely sit closer
than the cutoff. A run *agglomerates* when its mean size at t_report exceeds the reference's
by more than ``--tol`` (relative). The onset is bracketed by the largest eps that does not
and the smallest that does. The fit is mean size = a + b log10 eps over the paper's Figure 5
range, 1e-8 to 1e-6 J (from the bracket's lower end when that lies inside it); a second fit
over every agglomerating run is reported too. *Plateau*: the growth of the mean
size over the last third of the run, against that over the first third (< 0.5: levelling
off). *Near the leaflets*: mean size near / elsewhere, over the frames of the last third.
t_report defaults to the paper's 12.5 s of 15 s scaled to the run: 12.5/15 of its time.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

from analysis import agglomerates, checks, density_deviation, sweep_keep  # noqa: E402
from analysis import valve_cycles  # noqa: E402
from analysis import valve_plots  # noqa: E402
from analysis.cli import UserError, run_main  # noqa: E402
from analysis.field_speed import CELL_DEFAULT, frame_speeds  # noqa: E402

PAPER = {"t_report": 12.5, "t_total": 15.0, "onset": 1e-8, "fit_max": 1e-6}


def read_csv(path):
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}


def read_density(folder):
    """The largest |rho/rho0 - 1| of the fluid over the run: from valve_density.csv (kept by
    analysis.sweep_keep) or the run's dumps; NaN where the folder has neither."""
    path = os.path.join(folder, "valve_density.csv")
    if os.path.isfile(path):
        return float(np.max(read_csv(path)["largest"]))
    if os.path.isfile(os.path.join(folder, "valve_sph.dump")):
        return max(r["largest"] for r in density_deviation.run_series(folder))
    return math.nan


def load(out):
    checks.folder_kind(out, "sweep")
    with open(os.path.join(out, "sweep.json")) as fh:
        index = json.load(fh)
    runs, left_out = [], []
    for r in sorted(index["runs"], key=lambda r: r["eps"]):
        folder = os.path.join(out, r["folder"])
        done = os.path.join(folder, "done.json")
        if not os.path.isfile(done):
            left_out.append(r["eps"])   # named in the report, not dropped without a word
            continue
        with open(done) as fh:
            d = json.load(fh)
        runs.append(dict(r, folder=folder, wall_s=d["wall_s"], summary=d["summary"],
                         seed=index.get("seed"),
                         agg=read_csv(os.path.join(folder, "valve_agglomerates.csv")),
                         density=read_density(folder),
                         series=valve_plots.read_series(folder)))
    if not runs:
        raise UserError(f"no finished run in {out} (no done.json); run python3 -m "
                        f"analysis.sweep --out {out} first")
    return dict(index, left_out=left_out), runs


def value_at(agg, key, t):
    """The column at time t, linear between the two frames around it (the end frames
    outside the run)."""
    return float(np.interp(t, agg["time"], agg[key]))


def late(agg, key, frac=1 / 3):
    """Mean of a column over the frames of the last `frac` of the run."""
    t = agg["time"]
    sel = t >= t[-1] - frac * (t[-1] - t[0])
    v = agg[key][sel]
    v = v[np.isfinite(v)]
    return float(np.mean(v)) if v.size else math.nan


def growth_ratio(agg):
    """Growth of the mean size over the last third of the run over that in the first third."""
    t, m = agg["time"], agg["mean_size"]
    edges = t[0] + (t[-1] - t[0]) * np.array([0, 1 / 3, 2 / 3, 1])
    v = np.interp(edges, t, m)
    first, last = v[1] - v[0], v[3] - v[2]
    return last / first if first > 0 else math.nan


def _fit(eps, mean, sel):
    """(slope, intercept, R^2) of mean = a + b log10 eps over sel; nan below 3 points."""
    if np.count_nonzero(sel) < 3:
        return math.nan, math.nan, math.nan
    fit = stats.linregress(np.log10(eps[sel]), mean[sel])
    return fit.slope, fit.intercept, fit.rvalue ** 2


def near_far(agg):
    """Mean size near the leaflets over that elsewhere, over the last third of the run."""
    return late(agg, "mean_near") / late(agg, "mean_far")


def run_cycles(run):
    """analysis.valve_cycles' rows of the run, read once (none for a run without a folder)."""
    if "cycles" not in run:
        run["cycles"] = valve_cycles.cycles(run["folder"]) if run.get("folder") else []
    return run["cycles"]


def mean_backflow(run):
    """The run's backflow per cycle, averaged over its complete cycles (NaN where none)."""
    bf = [c["backflow"] for c in run_cycles(run)]
    return float(np.mean(bf)) if bf else math.nan


def paired(runs, other, t_report):
    """(eps, {"mean": (here, there), "near_far": ..., "backflow": ...}) at each eps both
    sweeps hold, in this sweep's order: the mean size at t_report, near/elsewhere and the
    mean backflow per cycle."""
    there = {r["eps"]: r for r in other}
    for r in runs:
        o = there.get(r["eps"])
        if o is not None:
            yield r["eps"], {
                "mean": (value_at(r["agg"], "mean_size", t_report),
                         value_at(o["agg"], "mean_size", t_report)),
                "near_far": (near_far(r["agg"]), near_far(o["agg"])),
                "backflow": (mean_backflow(r), mean_backflow(o))}


SPREAD_KEYS = ("mean", "near_far", "backflow")


def draw_spread(runs, draws, t_report):
    """The spread between two draws at each eps both sweeps hold: |difference| of the mean
    size at t_report, of the near/elsewhere ratio and of the mean backflow; the thresholds
    are the largest of each (None when the sweeps share no eps)."""
    rows = [dict(eps=e, **v, **{f"d_{k}": abs(v[k][0] - v[k][1]) for k in SPREAD_KEYS})
            for e, v in paired(runs, draws, t_report)]
    if not rows:
        return None
    return {"rows": rows, "seed": draws[0].get("seed"),
            **{k: largest([r[f"d_{k}"] for r in rows]) for k in SPREAD_KEYS}}


def largest(values):
    """The largest finite value (NaN where none is: a quantity the runs do not hold)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(v.max()) if v.size else math.nan


def spread_at(noise, eps, key="mean"):
    """The spread of the draw nearest to eps in log10 eps: a difference at eps is judged
    against the noise of its own size range (at `small`, 15 s, the mean size moved by 0.17
    between draws at 1e-9 J and by 3.0 at 1e-6 J), not the largest of the sweep."""
    row = min(noise["rows"], key=lambda r: abs(math.log10(r["eps"] / eps)))
    return row[f"d_{key}"]


def analyse_sweep(runs, t_report, tol, noise=None):
    """The sweep's figures of merit; with noise (draw_spread), a difference counts only
    where it exceeds twice the spread."""
    eps = np.array([r["eps"] for r in runs])
    mean = np.array([value_at(r["agg"], "mean_size", t_report) for r in runs])
    ref = mean[0]
    excess = mean / ref - 1
    # agglomeration at an eps: above the reference by more than twice the draws' spread
    # near that eps; the rise of Fig. 5 against the largest spread
    margins = np.array([2 * spread_at(noise, e) if noise else 0.0 for e in eps])
    agglomerates_ = (excess > tol) & (mean - ref > margins)
    res = {"eps": eps, "mean": mean, "ref": ref, "excess": excess, "agg": agglomerates_,
           "ref_eps": eps[0], "noise": noise, "margins": margins,
           "margin": 2 * noise["mean"] if noise else 0.0,
           "margin_near_far": 2 * noise["near_far"] if noise else 0.0}
    above = np.flatnonzero(agglomerates_)
    if above.size:
        first = above[0]
        res["onset_hi"] = eps[first]
        res["onset_lo"] = eps[first - 1] if first > 0 else math.nan
    else:
        res["onset_hi"] = res["onset_lo"] = math.nan
    # the paper's Figure 5 range, 1e-8 to 1e-6 J, from the onset's lower end when that lies
    # inside it (the knee belongs to the line, as in the paper's figure)
    lo = res["onset_lo"] if np.isfinite(res["onset_lo"]) else res["onset_hi"]
    lo = max(lo, PAPER["onset"]) if np.isfinite(lo) else math.nan
    sel = (eps >= lo * (1 - 1e-9)) & (eps <= PAPER["fit_max"] * (1 + 1e-9)) \
        if np.isfinite(lo) else eps < 0
    res["fit_sel"] = sel
    res["slope"], res["intercept"], res["r2"] = _fit(eps, mean, sel)
    # and over every agglomerating run, for the record
    res["slope_all"], _, res["r2_all"] = _fit(eps, mean, agglomerates_)
    res["spearman"] = float(stats.spearmanr(eps, mean).correlation) if len(eps) > 2 else math.nan
    res["growth"] = np.array([growth_ratio(r["agg"]) for r in runs])
    res["near_far"] = np.array([near_far(r["agg"]) for r in runs])
    fit_eps = eps[sel]
    res["rise"] = float(mean[sel][-1] - mean[sel][0]) if fit_eps.size >= 2 else math.nan
    return res


# ---------------------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------------------

def write_rows(path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def fig3(picks, scene, out):
    """The paper's Figure 3 from the picked frames (analysis.sweep_keep.figure_frames);
    returns {label: (largest particle speed, field speed)} of the fluid in the valves."""
    valve_plots.plot_velocity(None, picks, os.path.join(out, "fig3_velocity.png"),
                              scene.fluid_types)
    rows, speeds = [], {}
    for label, (step, _, d) in picks:
        fluid = np.isin(d["type"], scene.fluid_types)
        sp = np.hypot(d["vx"], d["vy"])
        # 6 digits: the figure's data, not a restart (a frame is 10^4 rows)
        rows += [(label, step, int(i), f"{x:.6g}", f"{y:.6g}", f"{vx:.6g}", f"{vy:.6g}",
                  f"{v:.6g}") for i, x, y, vx, vy, v in
                 zip(d["id"][fluid], d["x"][fluid], d["y"][fluid], d["vx"][fluid],
                     d["vy"][fluid], sp[fluid])]
        fs = frame_speeds(d, scene, CELL_DEFAULT)      # the cells of valve_cycles' series
        speeds[label] = (fs["particle_speed"], fs["field_speed"])
    write_rows(os.path.join(out, "fig3_velocity.csv"),
               ("phase", "timestep", "id", "x", "y", "vx", "vy", "speed"), rows)
    return speeds


def fig4(runs, out):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cmap = plt.get_cmap("viridis")
    rows = []
    for k, r in enumerate(runs):
        a = r["agg"]
        ax.plot(a["time"], a["mean_size"], "o-", ms=3,
                color=cmap(k / max(1, len(runs) - 1)), label=f"eps = {r['eps']:.0e} J")
        rows += [(r["eps"], t, m, n, lg) for t, m, n, lg in
                 zip(a["time"], a["mean_size"], a["n_agglomerates"], a["largest"])]
    ax.set_xlabel("time [s]")
    ax.set_ylabel("mean agglomerate size")
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_mean_size_time.png"), dpi=120)
    plt.close(fig)
    write_rows(os.path.join(out, "fig4_mean_size_time.csv"),
               ("eps", "time", "mean_size", "n_agglomerates", "largest"), rows)


def fig5(res, t_report, out):
    eps, mean = res["eps"], res["mean"]
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(np.log10(eps), mean, "ko", label=f"mean size at t = {t_report:.3g} s")
    ax.axhline(res["ref"], color="0.6", ls=":", label="eps = 1e-16 reference")
    if np.isfinite(res["onset_hi"]):
        lo = res["onset_lo"] if np.isfinite(res["onset_lo"]) else res["onset_hi"]
        ax.axvspan(math.log10(lo), math.log10(res["onset_hi"]), color="tab:orange", alpha=0.2,
                   label="onset bracket")
    if np.isfinite(res["slope"]):
        xs = np.log10(eps[res["fit_sel"]])
        ax.plot(xs, res["intercept"] + res["slope"] * xs, "-", color="tab:blue",
                label=f"fit: slope {res['slope']:.3g} per decade, R$^2$ = {res['r2']:.3f}")
    ax.axvline(math.log10(PAPER["onset"]), color="tab:red", ls="--", lw=0.8,
               label="paper's onset 1e-8 J")
    ax.set_xlabel("log10 eps [J]")
    ax.set_ylabel("mean agglomerate size")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_mean_size_log_eps.png"), dpi=120)
    plt.close(fig)
    fit = res["intercept"] + res["slope"] * np.log10(eps)
    write_rows(os.path.join(out, "fig5_mean_size_log_eps.csv"),
               ("eps", "log10_eps", "mean_size", "excess_over_reference", "agglomerates",
                "in_fit", "fit"),
               [(e, math.log10(e), m, x, int(a), int(s), f if s else "") for e, m, x, a, s, f in
                zip(eps, mean, res["excess"], res["agg"], res["fit_sel"], fit)])


def fig6(run, last, scene, out):
    """Last frame: sticky particles by agglomerate size, around each valve."""
    step, bounds, d = last
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    sticky = d["type"] == scene.types["sticky"]
    pos = np.column_stack([d["x"][sticky], d["y"][sticky]])
    opts = agglomerates.scene_options(scene)
    polys = opts["polygons"]
    _, labels = agglomerates.label_agglomerates(pos, lo[:2], hi[:2], (True, False), opts["cutoff"])
    sizes = np.bincount(labels)[labels]
    near = agglomerates.inside_regions(pos, polys, lo[:2], hi[:2], (True, False))
    xv = [scene.derived["xvalve1"], scene.derived["xvalve2"]]
    half = 0.6 * scene.derived["D"] * 2
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    vmax = max(2, int(sizes.max()))
    solid = np.isin(d["type"], scene.solid_types)
    fluid = d["type"] == scene.types["fluid"]
    for ax, x0, name in zip(axes, xv, ("valve 1", "valve 2")):
        ax.scatter(d["x"][fluid] * 1e3, d["y"][fluid] * 1e3, s=2, c="0.85", linewidths=0)
        ax.scatter(d["x"][solid] * 1e3, d["y"][solid] * 1e3, s=3, c="k", linewidths=0)
        sc = ax.scatter(pos[:, 0] * 1e3, pos[:, 1] * 1e3, s=14, c=sizes, cmap="plasma_r",
                        vmin=1, vmax=vmax, linewidths=0)
        for poly in polys.values():
            p = np.asarray(poly)
            ax.plot(np.append(p[:, 0], p[0, 0]) * 1e3, np.append(p[:, 1], p[0, 1]) * 1e3,
                    "--", color="tab:green", lw=0.8)
        ax.set_xlim((x0 - half) * 1e3, (x0 + half) * 1e3)
        ax.set_aspect("equal")
        ax.set_title(f"{name}, eps = {run['eps']:.0e} J, step {step}")
        ax.set_xlabel("x [mm]")
    axes[0].set_ylabel("y [mm]")
    fig.colorbar(sc, ax=axes, label="agglomerate size", shrink=0.8)
    fig.savefig(os.path.join(out, "fig6_agglomerates.png"), dpi=120)
    plt.close(fig)
    ids = d["id"][sticky]
    write_rows(os.path.join(out, "fig6_agglomerates.csv"),
               ("id", "x", "y", "agglomerate", "size", "near_leaflet"),
               [(int(i), x, y, int(lab), int(s), int(n)) for i, x, y, lab, s, n in
                zip(ids, pos[:, 0], pos[:, 1], labels, sizes, near)])


# ---------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------

def yes(flag):
    return "**yes**" if flag else "**no**"


def noise_note(res, key="margin"):
    """What a difference is measured against, for the claims' numbers."""
    if res["noise"] is None:
        return "noise unmeasured (no second draw)"
    return f"2 x spread of two draws = {res[key]:.3f}"


def claims(res):
    eps = res["eps"]
    small = (eps < PAPER["onset"]) & (eps > res["ref_eps"])
    above = res["agg"]
    out = []
    ok = bool(small.any()) and not bool(np.any(res["agg"][small]))
    if res["noise"] is None:
        detail = ", ".join(f"{e:.0e}: {x:+.3f}" for e, x in
                           zip(eps[small], res["excess"][small])) + f" ({noise_note(res)})"
    else:
        detail = ", ".join(f"{e:.0e}: {x:+.3f} (mean size {m - res['ref']:+.3f}, 2 x spread "
                           f"of two draws there {g:.3f})" for e, x, m, g in
                           zip(eps[small], res["excess"][small], res["mean"][small],
                               res["margins"][small]))
    out.append(("No agglomeration at small eps (below 1e-8 J)",
                f"excess mean size over the 1e-16 reference at eps < 1e-8: {detail}", yes(ok)))
    if np.isfinite(res["onset_hi"]):
        lo, hi = res["onset_lo"], res["onset_hi"]
        inside = (hi >= PAPER["onset"] / 10) and ((not np.isfinite(lo)) or lo <= PAPER["onset"] * 10)
        out.append(("Onset of agglomeration near 1e-8 J",
                    f"onset between {lo:.0e} and {hi:.0e} J (within a decade of 1e-8: "
                    f"{'yes' if inside else 'no'})", yes(inside)))
    else:
        out.append(("Onset of agglomeration near 1e-8 J", "no run agglomerates", yes(False)))
    lin = np.isfinite(res["r2"]) and res["r2"] >= 0.9 and res["slope"] > 0 and \
        res["rise"] > res["margin"]
    out.append(("Mean size linear in log10 eps above the onset (Fig. 5)",
                f"rise over the fit range {res['rise']:.3f} ({noise_note(res)}); "
                f"slope {res['slope']:.3g} per decade, R^2 = {res['r2']:.3f} over the "
                f"{int(np.count_nonzero(res['fit_sel']))} runs in 1e-8 to 1e-6 J (over every "
                f"agglomerating run: slope {res['slope_all']:.3g}, R^2 = {res['r2_all']:.3f})",
                yes(lin)))
    out.append(("The larger eps, the larger the agglomerates",
                f"Spearman rank correlation of mean size with eps {res['spearman']:.3f}",
                yes(res["spearman"] >= 0.9)))
    g = res["growth"][above]
    plateau = g.size > 0 and bool(np.all(np.isfinite(g))) and bool(np.all(g < 0.5))
    out.append(("Mean size levels off in time (plateau, Fig. 4)",
                "growth in the last third / first third of the run: " +
                (", ".join(f"{e:.0e}: {x:.2f}" for e, x in zip(eps[above], g)) or "no run"),
                yes(plateau)))
    nf = res["near_far"][above]
    larger = nf.size > 0 and bool(np.nanmean(nf) - 1 > res["margin_near_far"]) and \
        np.count_nonzero(nf > 1) > nf.size / 2
    out.append(("Larger agglomerates near the leaflets (Fig. 6)",
                "mean size near / elsewhere, last third: " +
                (", ".join(f"{e:.0e}: {x:.2f}" for e, x in zip(eps[above], nf)) or "no run") +
                f" ({noise_note(res, 'margin_near_far')})", yes(larger)))
    return out


def cycle_rows(runs, out):
    """analysis.valve_cycles' rows of every run (eps added), written to backflow_cycles.csv."""
    rows = []
    for r in runs:
        for c in run_cycles(r):
            rows.append(dict(eps=r["eps"], **{k: v for k, v in c.items() if k != "run"}))
    if rows:
        write_rows(os.path.join(out, "backflow_cycles.csv"), list(rows[0]),
                   [list(row.values()) for row in rows])
    return rows


def cycles_section(rows):
    if not rows:
        return ["No run holds a complete contraction cycle."]
    ncyc = max(r["cycle"] for r in rows)
    by_eps = {}
    for r in rows:
        by_eps.setdefault(r["eps"], {})[r["cycle"]] = r
    lines = ["Backflow (backward over total volume through the flow section) and the closest "
             "gap of valve 1 / valve 2 in its closing half (dx between the tips' surfaces), "
             "per cycle (`backflow_cycles.csv`):", "",
             "| eps [J] | " + " | ".join(f"cycle {k}" for k in range(1, ncyc + 1)) +
             " | mean backflow |",
             "|---|" + "---|" * (ncyc + 1)]
    for e, cyc in by_eps.items():
        cells = [f"{cyc[k]['backflow']:.1%} ({cyc[k]['gap1_dx']:.2f} / {cyc[k]['gap2_dx']:.2f})"
                 if k in cyc else "" for k in range(1, ncyc + 1)]
        mean = np.mean([c["backflow"] for c in cyc.values()])
        lines.append(f"| {e:.0e} | " + " | ".join(cells) + f" | {mean:.1%} |")
    return lines


def pct(x):
    return "n/a" if not np.isfinite(x) else f"{x:.1%}"


def noise_section(noise, runs):
    if noise is None:
        return ["No second draw given (`--draws`): the claims' differences are not measured "
                "against the noise of the random start."]
    lines = [f"Two draws (seed 1 here, seed {noise['seed']} in `--draws`) at each eps both "
             f"hold. A difference in mean size or in mean backflow at an eps counts where it "
             f"exceeds twice the spread of the draw nearest in log10 eps; the rise of Fig. 5 "
             f"and near/elsewhere take twice the largest spread: mean size "
             f"{2 * noise['mean']:.3f}, near/elsewhere {2 * noise['near_far']:.3f}.", "",
             "| eps [J] | mean size, draw 1 / 2 | spread | near/elsewhere, draw 1 / 2 | spread "
             "| mean backflow, draw 1 / 2 | spread |",
             "|---|---|---|---|---|---|---|"]
    for r in noise["rows"]:
        lines.append(f"| {r['eps']:.0e} | {r['mean'][0]:.3f} / {r['mean'][1]:.3f} | "
                     f"{r['d_mean']:.3f} | {r['near_far'][0]:.2f} / {r['near_far'][1]:.2f} | "
                     f"{r['d_near_far']:.2f} | {pct(r['backflow'][0])} / "
                     f"{pct(r['backflow'][1])} | {pct(r['d_backflow'])} |")
    # not in the paper: do agglomerates hold the valves open? every run's backflow (both
    # draws where there are two) against the reference run's
    ref = mean_backflow(runs[0])
    if np.isfinite(ref):
        drawn = {r["eps"]: r["backflow"] for r in noise["rows"]}
        lines += ["", f"Agglomerates holding the valves open (not in the paper): mean backflow "
                      f"above the {runs[0]['eps']:.0e} J reference ({pct(ref)}), both draws "
                      f"where there are two, against twice the backflow's spread of the draw "
                      f"nearest in log10 eps:", ""]
        for r in runs[1:]:
            both = drawn.get(r["eps"], (mean_backflow(r),))
            rise = [100 * (b - ref) for b in both]
            margin = 2 * spread_at(noise, r["eps"], "backflow")
            lines.append(f"* {r['eps']:.0e} J: " + " / ".join(f"{x:+.1f}" for x in rise) +
                         f" points{' (one draw)' if len(both) == 1 else ''}, twice the spread "
                         f"{100 * margin:.1f}: "
                         f"{yes(min(rise) > 100 * margin)}")
    return lines


def compare_section(label, runs, other, t_report, res):
    """This sweep beside another at the eps both hold: mean size, near/elsewhere and mean
    backflow, each difference against twice the draws' spread (the mean size's and the
    backflow's near that eps)."""
    lines = [f"### {label}", "",
             f"| eps [J] | mean size here / {label} | difference | beyond 2 x spread | "
             f"near/elsewhere here / {label} | difference | beyond 2 x spread | "
             f"mean backflow here / {label} | difference | beyond 2 x spread |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    noise = res["noise"]

    def beyond(d, margin):
        return "unmeasured" if noise is None else ("**yes**" if abs(d) > margin else "no")

    for e, v in paired(runs, other, t_report):
        (m1, m2), (n1, n2), (b1, b2) = v["mean"], v["near_far"], v["backflow"]
        m_margin = 2 * spread_at(noise, e) if noise else 0.0
        b_margin = 2 * spread_at(noise, e, "backflow") if noise else 0.0
        lines.append(f"| {e:.0e} | {m1:.3f} / {m2:.3f} | {m2 - m1:+.3f} | "
                     f"{beyond(m2 - m1, m_margin)} | {n1:.2f} / {n2:.2f} | {n2 - n1:+.2f} | "
                     f"{beyond(n2 - n1, res['margin_near_far'])} | {pct(b1)} / {pct(b2)} | "
                     f"{100 * (b2 - b1):+.1f} points | "
                     f"{beyond(b2 - b1, b_margin) if np.isfinite(b2 - b1) else 'n/a'} |")
    if len(lines) == 4:
        lines.append(f"(no eps in common with {label})")
    return lines


def write_report(index, runs, res, t_report, tol, vmax3, out, sections=()):
    lines = ["# eps sweep: agglomeration in the dual venous valve", ""]
    n_sticky = int(runs[0]["agg"]["n_sticky"][0])
    walls = [r["wall_s"] for r in runs]
    lines += [f"Scene: preset `{index['preset']}` (seed {index['seed']}), "
              f"{int(runs[0]['summary'].get('atoms', 0))} particles, {n_sticky} sticky; "
              f"{index['time']:g} s simulated per run, contraction period {index['period']:g} s; "
              f"eps scaling `{index['eps_scale']}` (eps_run = eps (dx/1e-4)^2 for `mass`); "
              f"extra variables {index['vars'] or 'none'}.",
              f"Runs: {len(runs)}, {index['jobs']} at a time, {index['np']} rank(s) each; "
              f"wall time of the sweep {index.get('wall_total_s', 0) / 60:.1f} min "
              f"(per run {min(walls) / 60:.1f} to {max(walls) / 60:.1f} min).",
              *([f"Left out (no done.json: not finished, or failed): eps "
                 f"{', '.join(f'{e:g}' for e in index['left_out'])}; the table, figures and "
                 f"claims are of the {len(runs)} finished run{'s' * (len(runs) != 1)}."] if index.get("left_out") else []),
              f"Mean sizes at t_report = {t_report:.3g} s (the paper's 12.5 s of 15 s, "
              f"scaled); agglomeration = mean size more than {100 * tol:g}% above the eps = "
              f"{res['ref_eps']:.0e} reference ({res['ref']:.4f}).", "",
              "| eps [J] | eps_run [J] | mean size | excess | largest | mean near | "
              "mean elsewhere | near/elsewhere (last third) | growth last/first third | "
              "vmax [m/s] | largest \\|rho/rho0 - 1\\| | wall [min] |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for k, r in enumerate(runs):
        a = r["agg"]
        lines.append(
            f"| {r['eps']:.0e} | {r['eps_run']:.3g} | {res['mean'][k]:.3f} | "
            f"{res['excess'][k]:+.3f} | {value_at(a, 'largest', t_report):.0f} | "
            f"{value_at(a, 'mean_near', t_report):.3f} | {value_at(a, 'mean_far', t_report):.3f} | "
            f"{res['near_far'][k]:.2f} | {res['growth'][k]:.2f} | "
            f"{np.max(r['series']['vmax']):.3f} | {r['density']:.4f} | {r['wall_s'] / 60:.1f} |")
    lines += ["", "## The paper's claims", "", "| claim | our numbers | reproduced |",
              "|---|---|---|"]
    lines += [f"| {c} | {n} | {v} |" for c, n, v in claims(res)]
    for title, body in sections:
        lines += ["", f"## {title}", "", *body]
    fig_eps, speeds = vmax3
    lines += ["", "## Figures", "",
              f"* `fig3_velocity.png`: fluid speed, eps = {fig_eps:.0e} J, last cycle: " +
              ", ".join(f"{k}: particles up to {v:.3f} m/s, field (cells of "
                        f"{CELL_DEFAULT * 1e3:g} mm) {f:.3f} m/s" for k, (v, f) in speeds.items()),
              "* `fig4_mean_size_time.png`, `fig5_mean_size_log_eps.png`, "
              "`fig6_agglomerates.png` (and a CSV of each)", "",
              "Definitions: see `python3 -m analysis.sweep_report --help` and doc/sweep.md."]
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return lines


def compare_option(text):
    label, sep, folder = text.partition("=")
    if not sep or not label or not folder:
        raise argparse.ArgumentTypeError(f"--compare {text!r}: give LABEL=DIR (a sweep folder)")
    return label, folder


def pick_run(runs, fig_eps):
    """Figures 3 and 6 show the run at fig_eps (nearest in log eps), by default 1e-6 J where
    the sweep has it (the paper's Figure 3 eps), else the largest."""
    if fig_eps is None:
        fig_eps = 1e-6 if any(abs(math.log10(r["eps"]) + 6) < 1e-9 for r in runs) else \
            runs[-1]["eps"]
    return min(runs, key=lambda r: abs(math.log(r["eps"] / fig_eps)))


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m analysis.sweep_report",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("out", help="sweep folder (with sweep.json), or a kept one")
    ap.add_argument("--t-report", type=float,
                    help="time of Figure 5 (default 12.5/15 of the run's time)")
    ap.add_argument("--tol", type=float, default=0.05,
                    help="relative excess mean size that counts as agglomeration")
    ap.add_argument("--fig-eps", type=float,
                    help="eps of Figures 3 and 6 (default 1e-6 J where run, else the largest)")
    ap.add_argument("--draws", help="the same sweep at another seed: the noise of the claims")
    ap.add_argument("--compare", type=compare_option, action="append", default=[],
                    metavar="LABEL=DIR", help="another sweep to set beside this one")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    index, runs = load(a.out)
    t_report = a.t_report or index["time"] * PAPER["t_report"] / PAPER["t_total"]
    for r in runs:
        checks.within_run(t_report, r["agg"]["time"], "--t-report" if a.t_report else
                          "t_report", os.path.join(r["folder"], "valve_agglomerates.csv"))
    noise = None
    if a.draws:
        noise = draw_spread(runs, load(a.draws)[1], t_report)
        if noise is None:
            raise UserError(f"--draws {a.draws} holds no eps of {a.out}: run the second draw "
                            f"at eps this sweep has")
    res = analyse_sweep(runs, t_report, a.tol, noise)
    pick = pick_run(runs, a.fig_eps)
    scene = sweep_keep.sweep_scene(index)
    picks, last = sweep_keep.figure_frames(pick["folder"])   # Figs. 3 and 6
    speeds = fig3(picks, scene, a.out)
    fig4(runs, a.out)
    fig5(res, t_report, a.out)
    fig6(pick, last, scene, a.out)
    sections = [("The valve in every cycle", cycles_section(cycle_rows(runs, a.out))),
                ("Noise: two draws", noise_section(noise, runs))]
    if a.compare:
        body = []
        for label, folder in a.compare:
            body += compare_section(label, runs, load(folder)[1], t_report, res) + [""]
        sections.append(("Other sweeps beside this one", body))
    lines = write_report(index, runs, res, t_report, a.tol, (pick["eps"], speeds), a.out,
                         sections)
    if not a.quiet:
        print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(run_main(main, "analysis.sweep_report"))
