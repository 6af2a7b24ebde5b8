"""Convergence of the valve with dx: the same scene at several presets, the same window of the
cycle, the valve's observables side by side (doc/scaling.md, "Convergence").

  /usr/bin/python3 -m bench.valve_convergence [--presets tiny small medium paper]
        [--time 1.5] [--limit paper=0.2] [--np 2] [--F-calib 1] [--eps 1e-16]
        [--out results/convergence]

Each preset runs inputs/valve.in from t = 0 for --time (default: the first contraction
half-cycle, period/2, in which section 1 contracts, valve 1 closes and valve 2 opens) at the
same F_calib (the force per wall length is the same at every preset: F = F_calib x Table 1's
F scaled by dx), eps = 1e-16 by default (the flow alone: the sticky attraction moves the
fluid at rest, which is the agglomeration's business, not the valve's). `--limit P=T` stops
preset P at T seconds (the paper preset does not fit a half-cycle into two hours here); every
preset is then also compared over [0, T]. `--use P=FOLDER` takes preset P's run from FOLDER
(e.g. a full cycle run for another purpose, or an analysis.valve_job run in pieces), and
stops with an error if that run does not reach the window: it never runs into it. A run folder that already holds its run's last line
is read, not run again, so the study resumes after a stop (and so is a folder whose series
reaches the window's end: a longer run stopped past it).

Observables, from the run's valve_thermo.txt: vmax (largest fluid speed), gap1_min (valve 1,
which closes), gap2_max (valve 2, which opens), both between the tips' centres and, as
gap1_surf and gap2_surf, between their surfaces (less dx: the rest gap the rules keep at every
preset, 0 at contact), the volume pumped through the section in the
middle of flexible section 1 (integral of Q dt), the backflow fraction (integral of the
negative Q over that of |Q|), and beside the single particle's vmax the field speed (the
largest speed of the velocity field on 2 mm cells in the valves, analysis.field_speed, from
the run's dumps or its saved valve_frames.csv; NaN for a series saved without them). Writes OUT/convergence.csv, OUT/convergence.md (the table, the
differences from the finest preset), OUT/convergence.png (the figures against dx),
OUT/series.png (the presets' series of both gaps, the flow rate and the largest speed over
the window, overlaid), and each preset's series over its
window with its run record in OUT/series/PRESET/ (valve_thermo.txt, valve_run.txt,
valve_frames.csv where there is one): a few tens
of kB, small enough to keep with the tables (bench/results/valve/convergence-paper/series/), and a
folder that `--use PRESET=OUT/series/PRESET` reads again, so that a table can be redone
without its runs (whose dumps and restarts are gigabytes at the paper preset).
"""
import argparse
import os
import shutil
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dmpvalve import lmp  # noqa: E402
from analysis.cli import write_rows  # noqa: E402
from analysis import valve_cycles  # noqa: E402
from analysis.run_record import read_run_record, scene_default  # noqa: E402
from dmpvalve.paths import ROOT  # noqa: E402
from analysis.valve_plots import flow_figures, read_series  # noqa: E402
from geometry import scene as scenes  # noqa: E402
from geometry.params import PRESETS  # noqa: E402

DECK = os.path.join(ROOT, "inputs", "valve.in")
OBSERVABLES = ("vmax", "field_speed", "gap1_min", "gap2_max", "gap1_surf", "gap2_surf",
               "volume", "backflow")
LABELS = {"vmax": "vmax (m/s)", "field_speed": "field speed, 2 mm cells (m/s)",
          "gap1_min": "gap of valve 1, min (mm)",
          "gap2_max": "gap of valve 2, max (mm)",
          "gap1_surf": "valve 1 between surfaces, min (mm)",
          "gap2_surf": "valve 2 between surfaces, max (mm)", "volume": "volume pumped (mm^2)",
          "backflow": "backflow fraction"}


def log(msg):
    print(f"[bench.valve_convergence {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def in_window(t, upto):
    """Which times (float or array) belong to the window [0, upto]: a row written at upto
    itself, up to round-off in its printed time, is in it."""
    return t <= upto + 1e-12


def window_end(args, preset):
    """The end of the preset's window: its --limit, else --time."""
    return args.limit.get(preset, args.time)


def observables(series, upto=None, dx=None, fields=None):
    """The valve's figures over [0, upto] of a run's series (dict of arrays): the run's own
    cycle figures (analysis.valve_plots.flow_figures) of the window, in mm and mm^2. The gaps
    are between the tips' centres; with the preset's `dx` also between their surfaces (the
    centres' distance less dx: a solid particle stands for a square of side dx), which is
    what the similarity rules keep (geometry/rules.py, "Surfaces": the same rest gap at every
    preset, contact at 0), so that presets compare there and not by their dx."""
    keep = in_window(series["time"], upto if upto is not None else series["time"][-1])
    window = {k: v[keep] for k, v in series.items()}
    f = flow_figures(window, period=1.0)     # (the period only counts cycles, unused here)
    return {"t_end": f["t_end"], "vmax": f["vmax"], "gap1_min": f["gap1_min"] * 1e3,
            "gap2_max": f["gap2_max"] * 1e3,
            "gap1_surf": (f["gap1_min"] - dx) * 1e3 if dx else float("nan"),
            "gap2_surf": (f["gap2_max"] - dx) * 1e3 if dx else float("nan"),
            "volume": float(np.sum(window["Q"] * np.gradient(window["time"]))) * 1e6,
            "backflow": f["backflow_fraction"],
            "field_speed": largest_field_speed(fields, f["t_end"])}


def field_speeds(folder):
    """(time, field speed) of the run's frames (analysis.valve_cycles: from its dumps, or its
    saved valve_frames.csv), or None where it has neither (a series saved before the field
    speed was measured): the convergence tables give both speeds (issue 27, item 3). A
    dump or frames file that is there but broken stops the study with its error."""
    if not any(os.path.isfile(os.path.join(folder, f))
               for f in ("valve.dump", valve_cycles.FRAMES)):
        return None
    rec = read_run_record(folder)
    fr = valve_cycles.frames(folder, valve_cycles.run_scene_or_default(rec, folder),
                             float(rec["dt"]))
    return np.atleast_1d(fr["time"]), np.atleast_1d(fr["field_speed"])


def largest_field_speed(fields, upto):
    """The largest field speed of the frames in [0, upto]; NaN without frames."""
    if fields is None:
        return float("nan")
    keep = in_window(fields[0], upto)
    return float(fields[1][keep].max()) if keep.any() else float("nan")


def series_end(out):
    """The last time of the run's series in `out` (None: no series)."""
    try:
        t = read_series(out)["time"]
    except (OSError, ValueError):
        return None
    return float(t[-1]) if len(t) > 1 else None


def finished(out, T):
    """True when the run in `out` printed its last line (the deck's VALVE summary, in its
    log.lammps), or its series reaches T: a longer run stopped once past the window (its
    rows up to T are the same as a run that ends at T would write, the frames and the
    restart aside), or a run in pieces (analysis.valve_job keeps its logs in job/)."""
    path = os.path.join(out, "log.lammps")
    if os.path.isfile(path):
        with open(path, errors="replace") as fh:
            if any(line.startswith("VALVE preset=") for line in fh):
                return True
    try:
        t = read_series(out)["time"]
    except (OSError, ValueError):
        return False
    return len(t) > 1 and t[-1] >= T - (t[-1] - t[-2])


def run_folder(args, preset):
    """Where the preset's run is: --use's folder, else OUT/PRESET-tT."""
    T = window_end(args, preset)
    return args.use.get(preset) or os.path.join(args.out, f"{preset}-t{T:g}")


def run_valve(out, T, prepare, nprocs, say, name):
    """Runs inputs/valve.in for T seconds into `out`, unless the run there is finished
    (finished()); prepare() gives the deck's variables and a line saying what runs, and is
    called only for a run (it may have to build the scene). `say` logs, `name` is the run's.
    Returns `out`."""
    if finished(out, T):
        say(f"{name}: reusing {out}")
        return out
    variables, what = prepare()
    os.makedirs(out, exist_ok=True)
    say(f"{name}: {what} -> {out}")
    t0 = time.time()
    # overwrite yes: `out` is this bench's own folder (a --use folder is never run into) and
    # holds at most an unfinished attempt of this same run
    lmp.run(DECK, dict(variables, time=T, out=out, overwrite="yes"), nprocs=nprocs,
            log=os.path.join(out, "log.lammps"), screen="none")
    say(f"{name}: done in {time.time() - t0:.0f} s")
    return out


def run_preset(args, preset):
    """Runs (or reuses) the preset's window; returns its folder."""
    T = window_end(args, preset)

    def prepare():
        sc = scenes.ensure(preset, seed=args.seed, quiet=True)
        F = sc.contraction_force(args.F_calib)
        variables = {"preset": preset, "geom": sc.folder, "period": args.period,
                     "eps": args.eps, "F": repr(F), "nframes": args.nframes}
        return variables, (f"dx = {sc.dx:g} m, {sc.value('natoms'):.0f} particles, "
                           f"t = 0..{T:g} s, F = {F:.4g} N/m on {args.np} rank(s)")

    if preset in args.use:
        # a folder given with --use holds someone's run: read it, never run into it
        folder = args.use[preset]
        if not finished(folder, T):
            end = series_end(folder)
            raise SystemExit(
                f"valve_convergence: --use {preset}={folder}: the run there "
                + (f"ends at t = {end:g} s" if end is not None else "has no valve_thermo.txt")
                + f", before the window's {T:g} s; finish it (a valve_job run: the same "
                f"command again), or give --time or --limit {preset}=SECONDS within it")
        log(f"{preset}: reusing {folder} (--use)")
        return folder
    return run_valve(run_folder(args, preset), T, prepare, args.np, log, preset)


def save_series(folder, dest, upto):
    """Copies the run's series in `folder` up to t = `upto` (the rows a run ending there
    would have written) and its run record (valve_run.txt, where there is one) into `dest`;
    a no-op where `dest` is `folder` itself (a saved series passed back with --use)."""
    if os.path.realpath(folder) == os.path.realpath(dest):
        return
    os.makedirs(dest, exist_ok=True)
    with open(os.path.join(folder, "valve_thermo.txt")) as fh:
        lines = fh.readlines()
    keep = [ln for ln in lines if ln.startswith("#") or not ln.strip()
            or in_window(float(ln.split()[0]), upto)]
    with open(os.path.join(dest, "valve_thermo.txt"), "w") as fh:
        fh.writelines(keep)
    record = os.path.join(folder, "valve_run.txt")
    if os.path.isfile(record):
        shutil.copyfile(record, os.path.join(dest, "valve_run.txt"))
    frames = os.path.join(folder, valve_cycles.FRAMES)
    if os.path.isfile(frames):
        with open(frames) as fh:
            head, *rows = fh.readlines()
        with open(os.path.join(dest, valve_cycles.FRAMES), "w") as fh:
            fh.writelines([head] + [r for r in rows if in_window(float(r.split(",")[0]), upto)])


def study(args):
    rows, series, fields = [], {}, {}
    for preset in args.presets:
        folder = run_preset(args, preset)
        T = window_end(args, preset)
        fields[preset] = field_speeds(folder)
        save_series(folder, os.path.join(args.out, "series", preset), T)
        series[preset] = s = read_series(folder)
        full = observables(s, upto=T, dx=PRESETS[preset], fields=fields[preset])
        rows.append(dict(preset=preset, dx=PRESETS[preset], window=f"0-{full['t_end']:g} s",
                         **full))
    # the common window: the shortest run, so a truncated paper run is compared fairly
    common = min(r["t_end"] for r in rows)
    if any(abs(r["t_end"] - common) > 1e-6 for r in rows):
        rows = [r for r in rows if abs(r["t_end"] - common) > 1e-6]
        for preset in args.presets:
            rows.append(dict(preset=preset, dx=PRESETS[preset], window=f"0-{common:g} s",
                             **observables(series[preset], upto=common, dx=PRESETS[preset],
                                           fields=fields[preset])))
    return rows, series


def relative_to_finest(rows):
    """Each row's relative difference from the finest preset in the same window."""
    diffs = []
    for window in dict.fromkeys(r["window"] for r in rows):
        same = [r for r in rows if r["window"] == window]
        ref = min(same, key=lambda r: r["dx"])
        for r in same:
            d = {k: (r[k] - ref[k]) / abs(ref[k]) if ref[k] else float("nan") for k in OBSERVABLES}
            diffs.append(dict(preset=r["preset"], window=window, finest=ref["preset"], **d))
    return diffs


def write(args, rows, diffs, series):
    os.makedirs(args.out, exist_ok=True)
    write_rows(os.path.join(args.out, "convergence.csv"), rows)
    lines = ["| preset | dx (m) | window | t_end (s) | " + " | ".join(LABELS[k] for k in OBSERVABLES)
             + " |", "|" + "---|" * (4 + len(OBSERVABLES))]
    for r in rows:
        lines.append(f"| {r['preset']} | {r['dx']:g} | {r['window']} | {r['t_end']:.3g} | "
                     + " | ".join(f"{r[k]:.4g}" for k in OBSERVABLES) + " |")
    lines += ["", "Relative difference from the finest preset in the same window:", "",
              "| preset | window | finest | " + " | ".join(OBSERVABLES) + " |",
              "|" + "---|" * (3 + len(OBSERVABLES))]
    for d in diffs:
        lines.append(f"| {d['preset']} | {d['window']} | {d['finest']} | "
                     + " | ".join(f"{100 * d[k]:+.1f}%" for k in OBSERVABLES) + " |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "convergence.md"), "w") as fh:
        fh.write(text)
    print(text)
    fig, axes = plt.subplots(1, len(OBSERVABLES), figsize=(3.2 * len(OBSERVABLES), 3.0))
    for ax, k in zip(axes, OBSERVABLES):
        for window in dict.fromkeys(r["window"] for r in rows):
            same = sorted((r for r in rows if r["window"] == window), key=lambda r: r["dx"])
            ax.plot([r["dx"] * 1e3 for r in same], [r[k] for r in same], "o-", label=window)
        ax.set_xscale("log")
        ax.set_xlabel("dx (mm)")
        ax.set_title(LABELS[k], fontsize=9)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "convergence.png"), dpi=110)
    plt.close(fig)
    plot_series(series, {p: window_end(args, p) for p in series},
                os.path.join(args.out, "series.png"))
    log(f"wrote {args.out}/convergence.csv, convergence.md, convergence.png, series.png")


SERIES_PANELS = (("gap1", 1e3, "valve 1 gap (mm)"), ("gap2", 1e3, "valve 2 gap (mm)"),
                 ("Q", 1e6, "flow rate Q (mm^2/s)"), ("vmax", 1.0, "largest fluid speed (m/s)"))


def plot_series(series, ends, path):
    """The presets' series over their windows (ends: preset -> the window's end), one curve
    per preset in each panel: where in the half-cycle the presets part, which the table's
    extremes do not show."""
    fig, axes = plt.subplots(1, len(SERIES_PANELS), figsize=(3.4 * len(SERIES_PANELS), 3.0))
    for preset, s in sorted(series.items(), key=lambda kv: -PRESETS[kv[0]]):
        keep = in_window(s["time"], ends[preset])
        for ax, (col, scale, _) in zip(axes, SERIES_PANELS):
            ax.plot(s["time"][keep], s[col][keep] * scale, lw=1.0,
                    label=f"{preset} (dx = {PRESETS[preset] * 1e3:g} mm)")
    for ax, (_, _, label) in zip(axes, SERIES_PANELS):
        ax.set_xlabel("t (s)")
        ax.set_title(label, fontsize=9)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def parse_limit(items, what="--limit", value="SECONDS", conv=float):
    out = {}
    for item in items or []:
        preset, _, t = item.partition("=")
        if preset not in PRESETS or not t:
            raise SystemExit(f"bench.valve_convergence: {what} {item}: give PRESET={value}, "
                             f"PRESET one of {', '.join(PRESETS)}")
        out[preset] = conv(t)
    return out


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="+", default=["tiny", "small", "medium"],
                    choices=list(PRESETS))
    ap.add_argument("--period", type=float, default=None,
                    help="contraction cycle (s; default: the scene's)")
    ap.add_argument("--time", type=float, help="window from t = 0 (s); default period/2")
    ap.add_argument("--limit", nargs="*", help="PRESET=SECONDS: a shorter run for a preset")
    ap.add_argument("--use", nargs="*", help="PRESET=FOLDER: take the preset's run from FOLDER "
                    "(a valve.in run of the same scene and F from t = 0, at least as long)")
    ap.add_argument("--F-calib", type=float, default=None,
                    help="F / Table 1's F at every preset (default: the scene's F_calib)")
    ap.add_argument("--eps", type=float, default=1e-16, help="sticky strength (J per m)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--np", type=int, default=2, help="MPI ranks per run")
    ap.add_argument("--nframes", type=int, default=6)
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "convergence"))
    a = ap.parse_args(argv)
    a.period = a.period if a.period is not None else scene_default("period")
    a.time = a.time if a.time is not None else a.period / 2
    a.limit = parse_limit(a.limit)
    a.use = parse_limit(a.use, "--use", "FOLDER", str)
    if a.F_calib is None:
        a.F_calib = scene_default("F_calib")
    return a


def main(argv=None):
    args = parse_args(argv)
    rows, series = study(args)
    write(args, rows, relative_to_finest(rows), series)


if __name__ == "__main__":
    main()
