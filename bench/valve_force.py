"""The valve over a full cycle against the contraction force and the leaflets' damping: which
setting pumps one way at the paper's speed (doc/scaling.md, "The force").

  /usr/bin/python3 -m bench.valve_force [--preset small] [--F-calib 0.2 0.5 1]
        [--leaf-damping 1] [--cases F:D ...] [--waveform smooth] [--time 3] [--np 2 | --jobs 2]
        [--use NAME=FOLDER ...] [--out results/force]

Every combination of --F-calib (F over Table 1's F, scaled by dx as the scene scales it) and
--leaf-damping (a factor on the leaflets' fix viscous damping gamma_leaf, kg/s, of the scene,
which keeps Table 1's damping per length) runs inputs/valve.in for --time from t = 0 with eps = 1e-16 (the flow alone), in
OUT/<name> (name: F<F_calib>, plus -g<factor> when the damping is changed). A folder that holds
its run's last line is read, not run again, so the study resumes after a stop; --use takes a
case's run from another folder (a run of the same scene, force and damping).

Per case, from valve_thermo.txt:
- vmax, the largest fluid speed over the run, against the paper's 0.04 m/s (within 25%);
- the gap of valve 1 at its narrowest in the first half-cycle (section 1 contracts) and of
  valve 2 in the second, in mm and in dx: a valve is closed when its tips come within
  CLOSED_DX dx (no fluid particle fits between them: one there would sit within 0.75 dx of
  both tips, inside their 12-6 repulsion);
- the backflow fraction (integral of negative Q over that of |Q|, at most 5%) and the net flow
  per cycle.
Writes OUT/force.csv, OUT/force.md and OUT/force.png (backflow against vmax, each case named).
"""
import argparse
import itertools
import os
import time
from concurrent.futures import ThreadPoolExecutor

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis.cli import write_rows  # noqa: E402
from analysis.run_record import scene_default  # noqa: E402
from dmpvalve.paths import ROOT  # noqa: E402
from analysis.valve_plots import flow_figures, read_series  # noqa: E402
from bench.valve_convergence import run_valve  # noqa: E402
from geometry import scene as scenes  # noqa: E402
from geometry.params import PRESETS  # noqa: E402

VMAX_PAPER = 0.04        # m/s, Table 1's "max velocity in the valve"
VMAX_TOL = 0.25          # issue 12: vmax within 25% of the paper's
BACKFLOW_MAX = 0.05      # issue 12: at most 5% of the volume flows backward
CLOSED_DX = 1.5          # tips within 1.5 dx: no fluid particle between them


def log(msg):
    print(f"[bench.valve_force {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def case_name(F_calib, leaf_damping):
    return f"F{F_calib:g}" + ("" if leaf_damping == 1 else f"-g{leaf_damping:g}")


def figures(series, period, dx):
    """The case's figures from its series (dict of arrays, SI units): each valve's narrowest
    gap in the half of the cycle in which it should be closed, the run's vmax, backflow and net
    flow, and whether each criterion is met."""
    t = series["time"]
    f = flow_figures(series, period)
    phase = np.mod(t, period)
    first, second = phase < period / 2, phase >= period / 2
    g1 = float(np.min(series["gap1"][first])) if first.any() else float("nan")
    g2 = float(np.min(series["gap2"][second])) if second.any() else float("nan")
    out = {"t_end": f["t_end"], "vmax": f["vmax"], "vmax_vs_paper": f["vmax"] / VMAX_PAPER - 1,
           "gap1_closed_mm": g1 * 1e3, "gap1_closed_dx": g1 / dx,
           "gap2_closed_mm": g2 * 1e3, "gap2_closed_dx": g2 / dx,
           "backflow": f["backflow_fraction"], "net_flow": f["net_flow_per_cycle"],
           "n_outside_max": f["n_outside_max"]}
    out["ok_vmax"] = abs(out["vmax_vs_paper"]) <= VMAX_TOL
    out["ok_valve1"] = out["gap1_closed_dx"] <= CLOSED_DX
    out["ok_valve2"] = out["gap2_closed_dx"] <= CLOSED_DX
    out["ok_backflow"] = out["backflow"] <= BACKFLOW_MAX
    out["ok_all"] = all(out[k] for k in ("ok_vmax", "ok_valve1", "ok_valve2", "ok_backflow"))
    return out


def run_case(args, sc, F_calib, leaf_damping):
    """Runs (or reuses) one case; returns its folder."""
    name = case_name(F_calib, leaf_damping)
    F, gamma = sc.contraction_force(F_calib), sc.leaflet_damping(leaf_damping)

    def prepare():
        # the study of the leaflets' fix viscous drag (doc/scaling.md, "Force and leaflet
        # damping over a full cycle"): the viscous reading, whatever the deck's default
        variables = {"preset": args.preset, "geom": sc.folder, "period": args.period,
                     "eps": 1e-16, "F": repr(F), "waveform": args.waveform,
                     "nframes": args.nframes, "damping": "viscous"}
        if leaf_damping != 1:
            variables["gamma_leaf"] = repr(gamma)
        return variables, (f"{args.preset}, F = {F:.4g} N/m, gamma_leaf = {gamma:.4g} kg/s, "
                           f"0..{args.time:g} s")

    out = args.use.get(name) or os.path.join(args.out, name)
    return run_valve(out, args.time, prepare, args.np, log, name)


def study(args):
    sc = scenes.ensure(args.preset, seed=args.seed, quiet=True)
    cases = args.cases or list(itertools.product(args.F_calib, args.leaf_damping))
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        folders = list(pool.map(lambda c: run_case(args, sc, *c), cases))
    rows = []
    for (F_calib, leaf_damping), folder in zip(cases, folders):
        rows.append(dict(case=case_name(F_calib, leaf_damping), preset=args.preset,
                         F_calib=F_calib, leaf_damping=leaf_damping,
                         gamma_leaf=sc.leaflet_damping(leaf_damping), waveform=args.waveform,
                         **figures(read_series(folder), args.period, sc.dx)))
    return rows


def markdown(rows):
    yes = {True: "yes", False: "no"}
    lines = ["| case | F_calib | leaflet damping factor | t_end (s) | vmax (m/s) | vmax vs 0.04 | "
             "valve 1 closed, 1st half (mm / dx) | valve 2 closed, 2nd half (mm / dx) | "
             "backflow | net flow per cycle (m^2) | all criteria |",
             "|" + "---|" * 11]
    for r in rows:
        lines.append(
            f"| {r['case']} | {r['F_calib']:g} | {r['leaf_damping']:g} | {r['t_end']:.3g} | "
            f"{r['vmax']:.4f} | {100 * r['vmax_vs_paper']:+.0f}% ({yes[r['ok_vmax']]}) | "
            f"{r['gap1_closed_mm']:.2f} / {r['gap1_closed_dx']:.2f} ({yes[r['ok_valve1']]}) | "
            f"{r['gap2_closed_mm']:.2f} / {r['gap2_closed_dx']:.2f} ({yes[r['ok_valve2']]}) | "
            f"{100 * r['backflow']:.1f}% ({yes[r['ok_backflow']]}) | {r['net_flow']:.3g} | "
            f"{yes[r['ok_all']]} |")
    return "\n".join(lines) + "\n"


def write(args, rows):
    os.makedirs(args.out, exist_ok=True)
    write_rows(os.path.join(args.out, "force.csv"), rows)
    text = markdown(rows)
    with open(os.path.join(args.out, "force.md"), "w") as fh:
        fh.write(text)
    print(text)
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    ax.axvspan(VMAX_PAPER * (1 - VMAX_TOL), VMAX_PAPER * (1 + VMAX_TOL), color="0.9",
               label="vmax: 0.04 m/s +-25%")
    ax.axhline(100 * BACKFLOW_MAX, color="0.5", ls="--", label="backflow 5%")
    for r in rows:
        ax.plot(r["vmax"], 100 * r["backflow"], "o", color="C0" if r["ok_all"] else "C3")
        ax.annotate(r["case"], (r["vmax"], 100 * r["backflow"]), fontsize=8,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("vmax over the run (m/s)")
    ax.set_ylabel("backflow (%)")
    ax.set_title(f"{args.preset}, one cycle of {args.period:g} s, {args.waveform} waveform",
                 fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "force.png"), dpi=110)
    log(f"wrote {args.out}/force.csv, force.md, force.png")


def parse_case(text):
    """'F_calib:leaf_damping' -> (F_calib, leaf_damping)."""
    try:
        F_calib, leaf_damping = (float(x) for x in text.split(":"))
    except ValueError:
        raise SystemExit(f"bench.valve_force: --cases {text}: give F_calib:leaf_damping pairs, "
                         f"e.g. 0.2:1") from None
    return F_calib, leaf_damping


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="small", choices=list(PRESETS))
    ap.add_argument("--F-calib", type=float, nargs="+", default=[0.2, 0.5, 1.0],
                    help="F over Table 1's F (scaled by dx)")
    ap.add_argument("--leaf-damping", type=float, nargs="+", default=[1.0],
                    help="factors on the scene's leaflet damping gamma_leaf (Table 1's per length)")
    ap.add_argument("--cases", nargs="+", metavar="F:D",
                    help="the cases as F_calib:leaf_damping pairs, instead of every combination")
    ap.add_argument("--waveform", default="smooth", choices=["smooth", "square"])
    ap.add_argument("--period", type=float, default=None,
                    help="contraction cycle (s; default: the scene's)")
    ap.add_argument("--time", type=float, default=None, help="run length (s); default period")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per run")
    ap.add_argument("--jobs", type=int, default=2, help="runs at once")
    ap.add_argument("--use", nargs="*", help="NAME=FOLDER: take case NAME (e.g. F0.2) from FOLDER")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--nframes", type=int, default=6)
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "force"))
    a = ap.parse_args(argv)
    a.period = a.period if a.period is not None else scene_default("period", a.preset)
    a.time = a.time if a.time is not None else a.period
    items, a.use = a.use or [], {}
    for item in items:
        name, _, folder = item.partition("=")
        if not folder:
            raise SystemExit(f"bench.valve_force: --use {item}: give NAME=FOLDER, e.g. "
                             f"F0.2=results/convergence/small-full")
        a.use[name] = folder
    a.cases = [parse_case(c) for c in a.cases or []]
    if min(a.F_calib + a.leaf_damping + [x for c in a.cases for x in c]) <= 0:
        raise SystemExit("bench.valve_force: --F-calib and --leaf-damping must be positive")
    return a


def main(argv=None):
    args = parse_args(argv)
    write(args, study(args))


if __name__ == "__main__":
    main()
