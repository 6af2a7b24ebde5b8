"""Sticky particles in a fluid at rest: does the 4-2 attraction gather them before any flow
does? (doc/agglomeration.md)

  /usr/bin/python3 -m bench.agglomeration_rest [--preset small] [--spacings 2 3]
        [--eps 1e-16 1e-8 1e-7 1e-6 1e-5] [--cases SPACING:EPS ...] [--time 0.1]
        [--nframes 20] [--jobs 1] [--out results/agglomeration-rest]

For each starting spacing of the sticky particles (the scene parameter sticky_spacing, in dx:
2 is the previous scene's draw, 3 today's, beyond the 4-2 reach 3 r*) the valve scene of
--preset is built into OUT/geom-sp<spacing>, and inputs/valve.in runs it with no contraction
force (F = 0: the fluid stays at rest) for --time at every --eps. The eps values are the
paper's (J, at dx = 1e-4 m); each run takes eps (dx / 1e-4)^2, as the sweep does
(geometry.rules.energy_scale). A folder that holds its run's last line is read, not run again.

Per run: the sticky particles' partners within the 4-2 reach at t = 0 (from the scene), then
from valve.dump (analysis.agglomerates, the sweep's definition: cutoff 1.83 r*) the mean
agglomerate size and the largest agglomerate at the first frame after t = 0 and at the end,
and the time at which the mean size first reaches 1.5. The finding holds when every run of a
spacing stays within NOISE of that spacing's eps = 1e-16 run. Writes OUT/rest.csv,
OUT/rest.md and OUT/rest.png (mean size against time, one panel per spacing).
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

from analysis import agglomerates  # noqa: E402
from analysis.cli import write_rows  # noqa: E402
from analysis.run_record import read_run_record  # noqa: E402
from bench.valve_convergence import run_valve  # noqa: E402
from geometry import scene as scenes  # noqa: E402
from geometry.params import PRESETS  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

REACH = 3.0        # the 4-2 potential's cutoff, in r* = dx (pair dmp/lj42, the paper's)
NOISE = 0.02       # mean size within 2% of the eps = 1e-16 run: "at rest, nothing happens"
GROWN = 1.5        # the mean size that counts as agglomerated


def log(msg):
    print(f"[bench.agglomeration_rest {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def scene_for(args, spacing):
    """The preset's scene with the sticky particles started `spacing` dx apart (built once)."""
    folder = os.path.join(args.out, f"geom-sp{spacing:g}")
    try:
        sc = scenes.load(folder)
        if float(sc.params["sticky_spacing"]) == spacing and sc.params["preset"] == args.preset:
            return sc
    except (scenes.SceneError, KeyError):
        pass
    log(f"building the {args.preset} scene with sticky_spacing = {spacing:g} dx in {folder}")
    return scenes.generate(folder, args.preset, seed=args.seed, png=False,
                           overrides={"sticky_spacing": spacing})


def partners_at_start(frame, dx):
    """Mean number of other sticky particles within the 4-2 reach of a sticky one, and the
    closest pair (dx), in a dump frame (periodic in x, as the valve)."""
    h, pos = frame.header, frame.pos[:, :2]
    wrapped, box = agglomerates.box_coords(pos, h.lo[:2], h.hi[:2], (True, False))
    tree = cKDTree(wrapped, boxsize=box)
    pairs = tree.query_pairs(REACH * dx, output_type="ndarray")
    d, _ = tree.query(wrapped, k=2)
    return 2.0 * len(pairs) / max(len(pos), 1), float(d[:, 1].min() / dx)


def run_name(spacing, eps):
    return f"sp{spacing:g}-eps{eps:g}"


def run_case(args, sc, spacing, eps):
    eps_run = eps * sc.value("eps_scale")

    def prepare():
        variables = {"preset": args.preset, "geom": sc.folder, "eps": repr(eps_run), "F": 0.0,
                     "nframes": args.nframes}
        return variables, (f"{args.preset} at rest, sticky particles {spacing:g} dx apart, "
                           f"eps = {eps:g} J (run: {eps_run:.4g} J/m), 0..{args.time:g} s")

    return run_valve(os.path.join(args.out, run_name(spacing, eps)), args.time, prepare,
                     args.np, log, run_name(spacing, eps))


def series(folder, sc):
    rows, _, _, _ = agglomerates.analyse(os.path.join(folder, "valve.dump"),
                                         **agglomerates.scene_options(sc, regions=False),
                                         dt=float(read_run_record(folder)["dt"]))
    t = np.array([r["time"] for r in rows])
    return t, np.array([r["mean_size"] for r in rows]), np.array([r["largest"] for r in rows])


def figures(t, mean, largest):
    grown = np.flatnonzero(mean >= GROWN)
    return {"mean_first": float(mean[1]) if len(mean) > 1 else float("nan"),
            "t_first": float(t[1]) if len(t) > 1 else float("nan"),
            "mean_end": float(mean[-1]), "largest_end": int(largest[-1]),
            "t_end": float(t[-1]),
            "t_grown": float(t[grown[0]]) if len(grown) else float("nan")}


def study(args):
    cases = args.cases or list(itertools.product(args.spacings, args.eps))
    scs = {s: scene_for(args, s) for s in sorted({c[0] for c in cases})}
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        folders = list(pool.map(lambda c: run_case(args, scs[c[0]], *c), cases))
    rows, curves = [], {}
    for (spacing, eps), folder in zip(cases, folders):
        sc = scs[spacing]
        t, mean, largest = series(folder, sc)
        curves[(spacing, eps)] = (t, mean)
        first = next(iter(agglomerates.sticky_frames(os.path.join(folder, "valve.dump"),
                                                     sc.types["sticky"])))
        partners, closest = partners_at_start(first, sc.dx)
        rows.append(dict(preset=args.preset, spacing=spacing, draw=sc.meta.get("sticky_draw", ""),
                         closest_dx=closest, partners=partners, eps=eps,
                         eps_run=eps * sc.value("eps_scale"), **figures(t, mean, largest)))
    # the reference: the weakest eps of the same start, else the weakest of all (at
    # eps = 1e-16 nothing moves the sticky particles, whatever their start)
    weakest = min(r["eps"] for r in rows)
    for r in rows:
        same = [q for q in rows if q["spacing"] == r["spacing"] and q["eps"] == weakest]
        ref = same[0] if same else next(q for q in rows if q["eps"] == weakest)
        r["vs_reference"] = r["mean_end"] / ref["mean_end"] - 1
        r["at_rest_quiet"] = abs(r["vs_reference"]) <= NOISE
    return rows, curves


def write_outputs(args, rows, curves):
    os.makedirs(args.out, exist_ok=True)
    write_rows(os.path.join(args.out, "rest.csv"), rows)
    lines = ["| start | closest (dx) | partners within 3 r* | eps (J) | mean size at "
             "t1 | mean size at the end | largest at the end | mean size reaches 1.5 at | "
             "vs eps = 1e-16 | quiet at rest |", "|" + "---|" * 10]
    for r in rows:
        grown = f"{r['t_grown'] * 1e3:.3g} ms" if np.isfinite(r["t_grown"]) else "never"
        lines.append(
            f"| {r['draw']} ({r['spacing']:g} dx) | {r['closest_dx']:.2f} | {r['partners']:.2f} | "
            f"{r['eps']:g} | {r['mean_first']:.3f} (t1 = {r['t_first'] * 1e3:.3g} ms) | "
            f"{r['mean_end']:.3f} (t = {r['t_end']:g} s) | {r['largest_end']} | {grown} | "
            f"{r['vs_reference']:+.1%} | {'yes' if r['at_rest_quiet'] else 'no'} |")
    text = (f"{args.preset} preset (dx = {PRESETS[args.preset]:g} m), no contraction force, "
            f"{args.time:g} s; eps is the paper's, each run takes eps (dx/1e-4)^2\n\n"
            + "\n".join(lines) + "\n")
    with open(os.path.join(args.out, "rest.md"), "w") as fh:
        fh.write(text)
    spacings = sorted({s for s, _ in curves})
    fig, axes = plt.subplots(1, len(spacings), figsize=(5 * len(spacings), 3.6), sharey=True,
                             squeeze=False)
    for ax, spacing in zip(axes[0], spacings):
        for eps in sorted(e for s, e in curves if s == spacing):
            t, mean = curves[(spacing, eps)]
            ax.plot(t * 1e3, mean, marker=".", label=f"eps = {eps:g} J")
        draw = next(r["draw"] for r in rows if r["spacing"] == spacing)
        ax.set_title(f"{args.preset} at rest, {draw} start ({spacing:g} dx)", fontsize=9)
        ax.set_xlabel("t (ms)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("mean agglomerate size")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "rest.png"), dpi=120)
    plt.close(fig)
    return text


def parse_case(text):
    """'SPACING:EPS' -> (spacing, eps)."""
    try:
        spacing, eps = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not SPACING:EPS, e.g. 2:1e-6") from None
    return spacing, eps


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", choices=list(PRESETS), default="small")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--spacings", type=float, nargs="+", default=[2.0, 3.0],
                    help="sticky_spacing values (dx): 2 the previous draw, 3 today's")
    ap.add_argument("--eps", type=float, nargs="+", default=[1e-16, 1e-8, 1e-7, 1e-6, 1e-5],
                    help="the paper's eps (J at dx = 1e-4 m); the smallest is the reference")
    ap.add_argument("--cases", type=parse_case, nargs="+", metavar="SPACING:EPS",
                    help="run these pairs instead of every --spacings x --eps")
    ap.add_argument("--time", type=float, default=0.1, help="simulated seconds at rest")
    ap.add_argument("--nframes", type=int, default=20)
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per run")
    ap.add_argument("--jobs", type=int, default=1, help="runs at once")
    ap.add_argument("--out", default="results/agglomeration-rest")
    args = ap.parse_args(argv)
    for name in ("time",):
        if getattr(args, name) <= 0:
            ap.error(f"--{name} must be > 0")
    if any(e <= 0 for e in args.eps + [c[1] for c in args.cases or []]):
        ap.error("--eps: every value must be > 0 (the reference is the smallest, e.g. 1e-16)")
    return args


def main(argv=None):
    args = parse_args(argv)
    rows, curves = study(args)
    print(write_outputs(args, rows, curves), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
