"""Interleaved A/B timing of dmpvalve plugin builds on the channel deck of sph_throughput.py,
or on a window of the valve deck.

    /usr/bin/python3 -m bench.plugin_ab OLD.so NEW.so [--res 100] [--nx 100] [--steps 4000]
        [--repeats 3] [--np 1] [--simd auto] [--fused yes] [--out DIR]
    /usr/bin/python3 -m bench.plugin_ab OLD.so NEW.so --scene valve [--preset small]
        [--start 1.2] [--steps 4000] [--density ab2] [--cfl 0.125] [--repeats 3]

Every repeat runs each plugin once, in turn, so that a slow phase of a shared machine hits
all of them alike; the table keeps each plugin's fastest repeat and gives ns per
particle-step for the whole step and for LAMMPS's Pair and Modify sections, and each plugin
against the first. The flow's max |vy| / umax at the end is printed beside them: builds of
the same model give the same flow to round-off (bench/README.md, "Four neighbours per
pass", was measured so). Debian's lmp runs every plugin (`--lmp` for another).

With `--scene valve` the window is `--steps` steps of inputs/valve.in continued from a restart
at `--start` s, which the first plugin writes once: a channel or a valve at t = 0 sits on its
lattice, where every branch of a pair loop is predictable, and it runs about 1.5 times faster
than the same fluid once it moves (doc/performance.md, "Branches the moving fluid
mispredicts"). Each window dumps its last frame at %.17g, and the table says whether it is
the first plugin's byte for byte: builds meant to change no arithmetic are checked so."""
import argparse
import filecmp
import os
import shutil

from dmpvalve.paths import BUILD, ROOT
from analysis.run_record import read_run_record
from bench.sph_throughput import THROUGHPUT_DECK, make_variants, ns_per_particle_step, run_lammps

VALVE_DECK = os.path.join("inputs", "valve.in")


def timing(run):
    """ns per particle-step per core of the whole loop and of Pair and Modify."""
    return dict(total=ns_per_particle_step(run, run["loop"]),
                pair=ns_per_particle_step(run, run.get("t_pair", float("nan"))),
                modify=ns_per_particle_step(run, run.get("t_modify", float("nan"))),
                vyrel=run.get("v_vyrel", float("nan")))


def valve_vars(args, plugin, out, end):
    return dict(dmp_plugin=os.path.abspath(plugin), preset=args.preset, time=repr(end),
                nframes=1, nrows=2, density=args.density, cfl=args.cfl, simd=args.simd,
                dumpfmt="%.17g", out=out)


def valve_start(args):
    """The first plugin's run to --start s, which writes the restart every window continues
    from; returns its folder and the step dt it took."""
    start = os.path.join(args.out, "start")
    os.makedirs(start, exist_ok=True)
    print(f"[start] the valve to {args.start} s with {os.path.basename(args.plugins[0])}",
          flush=True)
    run_lammps(args.lmp, VALVE_DECK, dict(valve_vars(args, args.plugins[0], start, args.start),
                                          overwrite="yes", restart="yes"),
               os.path.join(start, "log.lammps"), np=args.np)
    return start, float(read_run_record(start)["dt"])


def valve_window(args, plugin, start, dt, tag):
    """--steps steps from the restart in a copy of the start folder; the run of the log."""
    win = os.path.join(args.out, tag)
    shutil.rmtree(win, ignore_errors=True)
    shutil.copytree(start, win)
    logfile = os.path.join(win, "window.log")
    _, runs = run_lammps(args.lmp, VALVE_DECK,
                         dict(valve_vars(args, plugin, win, args.start + args.steps * dt),
                              **{"continue": "yes"}), logfile, np=args.np)
    return runs[-1], os.path.join(win, "valve.dump")


def channel_window(args, plugin, label, rep):
    # sph_throughput's dmp_plain (the peer's model), with this plugin
    _, model, _ = make_variants(args.lmp, None, os.path.abspath(plugin), False,
                                codes=("dmp_plain",))["dmp_plain"]
    variables = dict(model, res=args.res, nx=args.nx, steps=args.steps, umax=0.1,
                     simd=args.simd, fused=args.fused)
    logfile = os.path.join(args.out, f"{label[0]}_r{rep}.log")
    _, runs = run_lammps(args.lmp, THROUGHPUT_DECK, variables, logfile, np=args.np)
    return runs[-1]


def measure(args):
    """{label: [timing of each repeat]} over the interleaved repeats."""
    os.makedirs(args.out, exist_ok=True)
    labels = [f"{k}:{os.path.basename(p)}" for k, p in zip("ABCDEFGH", args.plugins)]
    out = {label: [] for label in labels}
    total = args.repeats * len(labels)
    start = dt = first_dump = None
    if args.scene == "valve":
        start, dt = valve_start(args)
    k = 0
    for rep in range(args.repeats):
        for label, plugin in zip(labels, args.plugins):
            k += 1
            if args.scene == "valve":
                run, dump = valve_window(args, plugin, start, dt, f"{label[0]}_r{rep}")
                t = timing(run)
                first_dump = first_dump or dump
                t["same"] = filecmp.cmp(dump, first_dump, shallow=False)
            else:
                t = timing(channel_window(args, plugin, label, rep))
            out[label].append(t)
            print(f"[{k}/{total}] repeat {rep} {label}: total {t['total']:.1f} Pair {t['pair']:.1f} "
                  f"Modify {t['modify']:.1f} ns per particle-step", flush=True)
    return out


def table(results):
    """The markdown table of each plugin's fastest repeat, against the first plugin: the flow's
    max |vy| / umax (the channel), or whether every window's last frame is the first
    plugin's byte for byte (the valve)."""
    valve = "same" in next(iter(results.values()))[0]
    last = "last frame the first's, every repeat" if valve else "max vy / umax"
    rows = [f"| plugin | total | Pair | Modify | total / first | Pair / first | {last} |",
            "|---|---|---|---|---|---|---|"]
    best = {label: min(ts, key=lambda t: t["total"]) for label, ts in results.items()}
    first = next(iter(best.values()))
    for label, t in best.items():
        check = ("yes" if all(r["same"] for r in results[label]) else "**no**") if valve \
            else f"{t['vyrel']:.10g}"
        rows.append(f"| {label} | {t['total']:.1f} | {t['pair']:.1f} | {t['modify']:.1f} | "
                    f"{t['total'] / first['total']:.3f} | {t['pair'] / first['pair']:.3f} | "
                    f"{check} |")
    return "\n".join(rows)


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("plugins", nargs="+", help="plugin builds (.so), the first is the reference")
    ap.add_argument("--scene", default="channel", choices=["channel", "valve"],
                    help="the channel from rest, or a valve window from a restart [channel]")
    ap.add_argument("--preset", default="small", help="valve: the scene's preset [small]")
    ap.add_argument("--start", type=float, default=1.2,
                    help="valve: the window starts from a restart at this time, s [1.2]")
    ap.add_argument("--density", default="ab2", choices=["predict", "ab2", "halfstep"],
                    help="valve: fix dmp/sph's density rule [ab2]")
    ap.add_argument("--cfl", type=float, default=0.125, help="valve: dt c0/h [0.125]")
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
    if args.scene == "valve" and not args.start > 0:
        ap.error(f"--start {args.start}: the valve window needs a restart at a time > 0 s")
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
