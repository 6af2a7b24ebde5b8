"""The paper's question: do the valves gather agglomerates by hydrodynamics alone, or only
with an attraction between the sticky particles and the leaflets (eps_wall)? (doc/sweep.md,
"Near the leaflets with and without eps_wall")

  /usr/bin/python3 -m bench.eps_wall_contrast [--preset small] [--eps 1e-7 1e-6 1e-5]
        [--seeds 1 2] [--time 3] [--nframes 61] [--jobs 2] [--window all]
        [--out results/eps-wall-contrast]

Runs analysis.sweep four ways (resumable, like every sweep): without the sticky-leaflet
attraction (the paper's model, eps_wall = 0) and with it as strong as the particles' own
(eps_wall = eps, the in-vitro case the paper contrasts), each with two draws of the sticky
particles (--seeds). Each run folder is OUT/wall-<none|same>-s<seed>/eps_<eps>/. Then per
run analysis.leaflet_accumulation: sticky particles and agglomerates in the sinus pockets and
along the leaflets (near), on the leaflets, and their residence times, averaged over the
--window. Writes OUT/contrast.csv (every run) and OUT/contrast.md: per eps, both cases'
means over the draws, the difference (same - none), and the draws' spread (largest minus
smallest over the seeds, the larger of the two cases', as analysis.sweep_report and
bench.valve_compare take it); a difference counts where it exceeds twice that spread.

With ``--keep BASE`` each sweep keeps its runs' small outputs (analysis.sweep_keep) where the
eps sweep's report finds them: eps_wall = 0 in ``BASE/main`` (seed 1, the eight-eps sweep of
``make sweep``) and ``BASE/seed2`` (its second draw), eps_wall = eps in
``BASE/eps-wall-s<seed>``; runs held there are not run again, and the tables are made from
the kept summaries (valve_leaflets.json) where the dumps are gone.
"""
import argparse
import os
import shutil
import time

import numpy as np

from analysis import sweep
from analysis.cli import write_rows
from analysis.leaflet_accumulation import run_summary
from analysis.run_record import scene_default

MEASURES = [("n_near", "agglomerates near"), ("mean_near", "their mean size"),
            ("n_sticky_near", "sticky particles near"), ("n_on", "agglomerates on a leaflet"),
            ("mean_on", "their mean size"), ("residence_near", "residence near (s)"),
            ("residence_on", "residence on (s)")]


def log(msg):
    print(f"[bench.eps_wall_contrast {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def sweep_folder(out, wall, seed):
    return os.path.join(out, f"wall-{wall}-s{seed}")


def kept_folder(base, wall, seed):
    """Where --keep puts a sweep's kept runs: the eps sweep's own folders for eps_wall = 0
    (main for seed 1, seed<N> for the others), eps-wall-s<N> for eps_wall = eps."""
    if wall == "none":
        return os.path.join(base, "main" if seed == 1 else f"seed{seed}")
    return os.path.join(base, f"eps-wall-s{seed}")


def run_sweeps(args):
    """The four sweeps, one after the other (each runs its eps values --jobs at a time);
    returns the exit codes."""
    codes = {}
    for wall in ("none", "same"):
        for seed in args.seeds:
            folder = sweep_folder(args.out, wall, seed)
            log(f"sweep eps_wall = {wall}, seed {seed} -> {folder}")
            argv = ["--out", folder, "--preset", args.preset, "--seed", str(seed),
                    "--eps", *[repr(e) for e in args.eps], "--eps-wall", wall,
                    "--time", repr(args.time), "--period", repr(args.period),
                    "--nframes", str(args.nframes), "--jobs", str(args.jobs),
                    "--np", str(args.np), "--no-report"] + sum((["--var", v] for v in args.var), [])
            if args.keep:
                argv += ["--keep", kept_folder(args.keep, wall, seed)]
            if args.quiet:
                argv.append("--quiet")
            codes[(wall, seed)] = sweep.main(argv)
    return codes


def collect(args):
    """One row per finished run: its case, seed, eps and leaflet measures."""
    rows = []
    for wall in ("none", "same"):
        for seed in args.seeds:
            for eps in args.eps:
                folder = os.path.join(sweep_folder(args.out, wall, seed), sweep.eps_label(eps))
                if args.keep and not os.path.isfile(os.path.join(folder, "done.json")):
                    folder = os.path.join(kept_folder(args.keep, wall, seed), sweep.eps_label(eps))
                if not os.path.isfile(os.path.join(folder, "done.json")):
                    log(f"{folder}: not finished, left out")
                    continue
                s = run_summary(folder, args.window)
                rows.append({"wall": wall, "seed": seed, "eps": eps,
                             **{k: s[k] for k, _ in MEASURES},
                             "t_from": s["t_from"], "t_to": s["t_to"], "frames": s["frames"]})
    return rows


def contrast(rows, eps, key):
    """(mean none, mean same, difference, spread) of one measure at one eps over the draws;
    spread: the range of the draws (largest minus smallest), the larger of the two cases'.
    (Until 24 Dec 2026 half the range, which let a difference of one range count.)"""
    out = []
    for wall in ("none", "same"):
        v = np.array([r[key] for r in rows if r["eps"] == eps and r["wall"] == wall], float)
        out.append(v)
    if any(len(v) == 0 for v in out):
        return None
    means = [float(np.nanmean(v)) for v in out]
    spread = max(float(np.nanmax(v) - np.nanmin(v)) for v in out)
    return means[0], means[1], means[1] - means[0], spread


def write_tables(args, rows):
    path = os.path.join(args.out, "contrast.csv")
    if rows:
        write_rows(path, rows)
    lines = [f"# Near the leaflets with and without eps_wall ({args.preset}, {args.time:g} s, "
             f"seeds {' '.join(map(str, args.seeds))}, window {args.window})", "",
             "| eps (J, paper) | measure | eps_wall = 0 | eps_wall = eps | difference | "
             "draws' spread | beyond 2 x spread |", "|---|---|---|---|---|---|---|"]
    for eps in args.eps:
        for key, name in MEASURES:
            c = contrast(rows, eps, key)
            if c is None:
                continue
            none, same, diff, spread = c
            sig = "yes" if abs(diff) > 2.0 * spread else "no"
            lines.append(f"| {eps:.0e} | {name} | {none:.3g} | {same:.3g} | {diff:+.3g} | "
                         f"{spread:.2g} | {sig} |")
    with open(os.path.join(args.out, "contrast.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    log(f"wrote {path} and contrast.md")
    if args.keep and rows:
        # beside the kept runs, so that the table is committed with them
        write_rows(os.path.join(args.keep, "eps_wall_contrast.csv"), rows)
        shutil.copyfile(os.path.join(args.out, "contrast.md"),
                        os.path.join(args.keep, "eps_wall_contrast.md"))
    return lines


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results/eps-wall-contrast")
    ap.add_argument("--preset", default="small", choices=("tiny", "small", "medium", "paper"))
    ap.add_argument("--eps", type=float, nargs="+", default=[1e-7, 1e-6, 1e-5],
                    help="paper-equivalent eps values (J per m), scaled as the sweep does")
    ap.add_argument("--seeds", type=int, nargs=2, default=[1, 2],
                    help="the two draws of the sticky particles")
    ap.add_argument("--time", type=float, default=3.0)
    ap.add_argument("--period", type=float, default=None,
                    help="contraction cycle (s; default: the scene's)")
    ap.add_argument("--nframes", type=int, default=61)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--window", choices=("last-cycle", "all"), default="all",
                    help="the frames each run's measures average (default all)")
    ap.add_argument("--var", action="append", default=[], metavar="NAME=VALUE",
                    help="another -var of inputs/valve.in, for every run")
    ap.add_argument("--keep", help="base folder of the kept runs (bench/results/sweep): "
                                   "resumed from, tabulated from")
    ap.add_argument("--analyse-only", action="store_true", help="run nothing, tabulate")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    if a.seeds[0] == a.seeds[1]:
        ap.error(f"--seeds {a.seeds[0]} {a.seeds[1]}: two different draws are needed for the "
                 "spread")
    a.out = os.path.abspath(a.out)
    a.keep = os.path.abspath(a.keep) if a.keep else None
    a.period = a.period if a.period is not None else scene_default("period", a.preset)
    return a


def main(argv=None):
    args = parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    codes = {} if args.analyse_only else run_sweeps(args)
    lines = write_tables(args, collect(args))
    print("\n".join(lines))
    return 1 if any(codes.values()) else 0


if __name__ == "__main__":
    raise SystemExit(main())
