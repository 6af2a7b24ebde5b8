"""Interleaved A/B timing of dmpvalve plugin builds on the channel deck of sph_throughput.py.

    /usr/bin/python3 -m bench.plugin_ab OLD.so NEW.so [--res 100] [--nx 100] [--steps 4000]
        [--repeats 3] [--np 1] [--simd auto] [--fused yes] [--out DIR]

Every repeat runs each plugin once, in turn, so that a slow phase of a shared machine hits
all of them alike; the table keeps each plugin's fastest repeat and gives ns per
particle-step for the whole step and for LAMMPS's Pair and Modify sections, and each plugin
against the first. The flow's max |vy| / umax at the end is printed beside them: builds of
the same model give the same flow to round-off (bench/README.md, "Four neighbours per
pass", was measured so). Debian's lmp runs every plugin (`--lmp` for another)."""
import argparse
import os
import shutil

from dmpvalve.paths import BUILD, ROOT
from bench.sph_throughput import THROUGHPUT_DECK, make_variants, ns_per_particle_step, run_lammps


def timing(run):
    """ns per particle-step per core of the whole loop and of Pair and Modify."""
    return dict(total=ns_per_particle_step(run, run["loop"]),
                pair=ns_per_particle_step(run, run.get("t_pair", float("nan"))),
                modify=ns_per_particle_step(run, run.get("t_modify", float("nan"))),
                vyrel=run.get("v_vyrel", float("nan")))


def measure(args):
    """{label: [timing of each repeat]} over the interleaved repeats."""
    os.makedirs(args.out, exist_ok=True)
    labels = [f"{k}:{os.path.basename(p)}" for k, p in zip("ABCDEFGH", args.plugins)]
    out = {label: [] for label in labels}
    total = args.repeats * len(labels)
    k = 0
    for rep in range(args.repeats):
        for label, plugin in zip(labels, args.plugins):
            k += 1
            # sph_throughput's dmp_plain (the peer's model), with this plugin
            _, model, _ = make_variants(args.lmp, None, os.path.abspath(plugin), False,
                                        codes=("dmp_plain",))["dmp_plain"]
            variables = dict(model, res=args.res, nx=args.nx, steps=args.steps, umax=0.1,
                             simd=args.simd, fused=args.fused)
            logfile = os.path.join(args.out, f"{label[0]}_r{rep}.log")
            _, runs = run_lammps(args.lmp, THROUGHPUT_DECK, variables, logfile, np=args.np)
            t = timing(runs[-1])
            out[label].append(t)
            print(f"[{k}/{total}] repeat {rep} {label}: total {t['total']:.1f} Pair {t['pair']:.1f} "
                  f"Modify {t['modify']:.1f} ns per particle-step", flush=True)
    return out


def table(results):
    """The markdown table of each plugin's fastest repeat, against the first plugin."""
    rows = ["| plugin | total | Pair | Modify | total / first | Pair / first | max vy / umax |",
            "|---|---|---|---|---|---|---|"]
    best = {label: min(ts, key=lambda t: t["total"]) for label, ts in results.items()}
    first = next(iter(best.values()))
    for label, t in best.items():
        rows.append(f"| {label} | {t['total']:.1f} | {t['pair']:.1f} | {t['modify']:.1f} | "
                    f"{t['total'] / first['total']:.3f} | {t['pair'] / first['pair']:.3f} | "
                    f"{t['vyrel']:.10g} |")
    return "\n".join(rows)


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("plugins", nargs="+", help="plugin builds (.so), the first is the reference")
    ap.add_argument("--res", type=int, default=100, help="particles across the channel [100]")
    ap.add_argument("--nx", type=int, default=100, help="particles along it [100]")
    ap.add_argument("--steps", type=int, default=4000, help="time steps per run [4000]")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats [3]")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per run [1]")
    ap.add_argument("--simd", default="auto", choices=["auto", "baseline", "avx2", "avx512"])
    ap.add_argument("--fused", default="yes", choices=["yes", "no"],
                    help="fix dmp/sph's body force (yes) or fix addforce (no)")
    ap.add_argument("--lmp", default=shutil.which("lmp") or "/usr/bin/lmp")
    ap.add_argument("--out", default=os.path.join(BUILD, "plugin-ab"), help="folder of the logs")
    args = ap.parse_args(argv)
    if len(args.plugins) > 8:
        ap.error(f"{len(args.plugins)} plugins given; at most 8 (A to H)")
    for p in args.plugins:
        if not os.path.isfile(p):
            ap.error(f"plugin '{p}' does not exist; build one (make build) or give its path")
    return args


def main(argv=None):
    args = parse_args(argv)
    os.chdir(ROOT)
    results = measure(args)
    text = table(results)
    print(text)
    with open(os.path.join(args.out, "ab.md"), "w") as fh:
        fh.write(text + "\n")
    return results


if __name__ == "__main__":
    main()
