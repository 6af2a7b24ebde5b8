"""Profile and MPI scaling of the valve deck at the paper's resolution (inputs/valve.in).

Part 1, profile (paper preset, 168,880 particles, one rank): the LAMMPS timing breakdown
of the scene as shipped (respa auto: 3 spring sub-steps per step), with Verlet (-var respa
1, the paper's scheme), with 4 and 6 sub-steps, as the deck was when issue 16 was filed
(before-16), and with the "only what the scene needs" change undone
(-var exclude no: pair work between the fixed wall and the anchors, which never move); a
per-function profile (perf) of Verlet and of the shipped deck shows which style the time
goes to.

Part 2, strong scaling: the paper preset on 1 and 2 ranks (this machine's cores) and on 4
ranks oversubscribed, with the domains as LAMMPS cuts them and with 'balance shift x'
(-var balance static); efficiency = t(1) / (n t(n)), with n the cores in use.

Part 3, weak scaling: the same valve at a spacing that keeps the particles per rank fixed
(dx = 4e-4 m on 1 rank, 4e-4/sqrt(2) on 2, 2e-4 on 4 oversubscribed), time per
particle-step against one rank.

Part 4, a projection of the paper's 15 s run on a cluster node from the measured
throughput and efficiencies.

    /usr/bin/python3 -m bench.valve_scaling --out results/bench-scaling      # ~8 min on 2 cores
    /usr/bin/python3 -m bench.valve_scaling --out results/bench-scaling-quick --quick  # tiny, ~1 min

Writes into --out: runs.csv (every run: ms/step, particle-steps/s, the timing breakdown and
its spread over ranks), profile.txt (perf), scaling.md (the tables), scaling.png, logs/; the
last stdout line is key=value pairs.
"""
import argparse
import csv
import math
import os
import re
import shutil
import subprocess
import time

from bench.valve_speed_error import DEFAULTS, default_cfl
from dmpvalve.paths import VALVE_DECK
from dmpvalve import lmp
from geometry import scene as scenes

SECTIONS = ("Pair", "Bond", "Neigh", "Comm", "Output", "Modify", "Other")
CORES = os.cpu_count() or 1
PAPER_TIME = 15.0


def log(msg=""):
    print(msg, flush=True)


def run_valve(args, name, geom, nprocs, steps, extra=None, perf=None):
    """inputs/valve.in for a given number of steps -> a row of runs.csv."""
    scene = scenes.load(geom)
    st = scene.step(respa=(extra or {}).get("respa", DEFAULTS["respa"]), cfl=default_cfl(scene))
    dt, respa = st["dt"], st["respa"]
    folder = os.path.join(args.out, "logs", name)
    os.makedirs(folder, exist_ok=True)
    logf = os.path.join(folder, "log.lammps")
    # one thermo row and one frame at the end: a short run would otherwise spend a long run's
    # 200 rows of output on a few hundred steps
    v = dict(geom=geom, preset="custom", time=repr(steps * dt * (1 - 1e-9)),
             out=folder, nframes=1, nrows=1, dt=repr(dt), **(extra or {}))
    v["overwrite"] = "yes"    # logs/NAME is this bench's: each measurement runs it anew
    prefix = ["perf", "record", "--all-user", "-F", "499", "-o", perf, "--"] if perf else None
    t0 = time.time()
    res = lmp.run(VALVE_DECK, v, nprocs=nprocs, lmp=args.lmp, log=logf, screen="none",
                  mpirun="mpirun --oversubscribe", prefix=prefix, check=False)
    if res.returncode != 0:
        tail = open(logf).read()[-1500:] if os.path.isfile(logf) else res.stderr[-1500:]
        raise RuntimeError(f"{name} failed (rc {res.returncode}):\n{tail}")
    run = lmp.read_log(logf)[-1]
    # the time steps without the one frame written at the end (LAMMPS's Output section)
    loop = run["loop"] - run.get("t_output", 0.0)
    row = dict(name=name, nprocs=nprocs, cores=min(nprocs, CORES), atoms=run["atoms"],
               steps=run["steps"], dt=dt, respa=respa, loop=loop, loop_with_output=run["loop"],
               ms_per_step=1e3 * loop / run["steps"],
               mps=run["atoms"] * run["steps"] / loop / 1e6,
               s_per_sim_s=loop / (run["steps"] * dt), wall=time.time() - t0,
               neigh_builds=run.get("neigh_builds"))
    for sec in (s.lower() for s in SECTIONS):
        row[f"pct_{sec}"] = run.get(f"pct_{sec}")
        if f"max_{sec}" in run:     # LAMMPS gives no spread for Other
            row[f"{sec}_max_over_avg"] = run[f"max_{sec}"] / run[f"t_{sec}"] if run[f"t_{sec}"] > 0 else None
    log(f"[scaling] {name}: {nprocs} rank(s), {row['atoms']} atoms, {row['ms_per_step']:.2f} ms/step, "
        f"{row['mps']:.2f} M particle-steps/s, pair {row['pct_pair']}%, comm {row['pct_comm']}%")
    return row


def perf_report(data, limit=1.0):
    rep = subprocess.run(["perf", "report", "-i", data, "--stdio", "--no-children",
                          "--sort", "symbol", "--percent-limit", str(limit)],
                         capture_output=True, text=True)
    rows = []
    for line in rep.stdout.splitlines():
        m = re.match(r"\s*([0-9.]+)%\s+\[[.k]\]\s+(.*?)\s*$", line)
        if m:
            # perf pads the symbol column and ends it with the (empty) source columns " - -"
            rows.append((float(m.group(1)), re.sub(r"\s+-\s+-\s*$", "", m.group(2))))
    return rows


STYLE_OF = [("PairDMPSPH", "pair dmp/sph"), ("PairDMPFSI", "pair dmp/fsi"),
            ("PairDMPLJ42", "pair dmp/lj42"), ("PairHybrid", "pair hybrid/overlay"),
            ("WallMirror", "dmp/sph mirror walls"), ("BondHarmonic", "bond harmonic"),
            ("NPair", "neighbour lists"), ("NStencil", "neighbour lists"),
            ("NBin", "neighbour lists"), ("Neighbor", "neighbour lists"),
            ("FixDMPSPH", "fix dmp/sph"), ("FixDMPContract", "fix dmp/contract"),
            ("FixViscous", "fix viscous"), ("FixNVE", "fix nve"), ("FixEnforce2D", "fix enforce2d"),
            ("FixRespa", "run_style respa"), ("Respa", "run_style respa"),
            ("Comm", "communication"), ("AtomVec", "communication"),
            ("Compute", "computes (thermo, print)"), ("Variable", "computes (thermo, print)"),
            ("Dump", "output")]


def by_style(symbols):
    """perf's self time per symbol, summed per LAMMPS style (first matching class name)."""
    out = {}
    for pct, sym in symbols:
        style = next((s for key, s in STYLE_OF if key in sym), "other")
        out[style] = out.get(style, 0.0) + pct
    return dict(sorted(out.items(), key=lambda kv: -kv[1]))


def write_csv(path, rows):
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


def fmt(v, spec=".3g"):
    return "" if v is None else format(v, spec)


def table(rows, cols, heads):
    out = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for r in rows:
        out.append("| " + " | ".join(c(r) if callable(c) else str(r.get(c, "")) for c in cols) + " |")
    return "\n".join(out)


def plot(path, strong, weak):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for lbl, rows in strong.items():
        axes[0].plot([r["nprocs"] for r in rows], [r["eff"] for r in rows], "o-", label=lbl)
    axes[0].set_xlabel("MPI ranks (2 cores: 4 ranks oversubscribed)")
    axes[0].set_ylabel("strong-scaling efficiency t1 / (cores tn)")
    axes[0].set_title("paper preset, 168,880 particles")
    axes[0].legend(fontsize=8)
    axes[1].plot([r["nprocs"] for r in weak], [r["eff"] for r in weak], "s-")
    axes[1].set_xlabel("MPI ranks (particles per rank fixed)")
    axes[1].set_ylabel("weak-scaling efficiency")
    axes[1].set_title("valve at dx = 4e-4 / sqrt(ranks)")
    for ax in axes:
        ax.set_ylim(0, 1.1)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# the profile's variants: the deck as shipped (respa auto: 3 springs' sub-steps at the paper's
# dx), the paper's scheme, the fixed sub-step counts, and "before-16": the deck's default
# when issue 16 was filed (4 sub-steps, every fluid particle on the inner level, the baseline
# copy of the pair loop, enforce2d on every atom), the same scene and code, so that the gain
# is measured in one run
PROFILE_VARIANTS = (("shipped", {}), ("verlet", {"respa": 1}),
                    ("before-16", {"respa": 4, "subcycle": "respa", "respa_inner": "all",
                                   "simd": "baseline", "enforce2d": "all"}),
                    ("respa-auto", {"subcycle": "respa"}),
                    ("respa4", {"respa": 4, "subcycle": "respa"}),
                    ("lsm4", {"respa": 4}), ("exclude-no", {"exclude": "no"}),
                    ("lsm6", {"respa": 6}))


def profile_table(prof, preset="paper"):
    base = prof["shipped"]
    return "\n".join([
        f"## Profile, {preset} preset, 1 rank", "",
        table([prof[k] for k in prof],
              ["variant", "respa", lambda r: fmt(r["ms_per_step"], ".2f"),
               lambda r: fmt(r["s_per_sim_s"], ".0f"), lambda r: fmt(r["mps"], ".2f"),
               "pct_pair", "pct_bond", "pct_neigh", "pct_comm", "pct_modify", "pct_other",
               lambda r: fmt(r["s_per_sim_s"] / base["s_per_sim_s"], ".2f")],
              ["variant", "respa", "ms/step", "s per sim-s", "M p-steps/s", "Pair %", "Bond %",
               "Neigh %", "Comm %", "Modify %", "Other %", "cost per sim-s vs shipped"])])


def profile_kv(prof):
    base = prof["shipped"]
    kv = dict(ms_step_shipped=base["ms_per_step"], respa_shipped=base["respa"],
              ms_step_before16=prof["before-16"]["ms_per_step"],
              step_vs_before16=base["ms_per_step"] / prof["before-16"]["ms_per_step"],
              speedup_exclude=prof["exclude-no"]["loop"] / base["loop"],
              step_vs_respa_auto=base["ms_per_step"] / prof["respa-auto"]["ms_per_step"],
              shipped_gain=prof["verlet"]["s_per_sim_s"] / base["s_per_sim_s"],
              respa4_gain=prof["verlet"]["s_per_sim_s"] / prof["respa4"]["s_per_sim_s"],
              lsm4_gain=prof["verlet"]["s_per_sim_s"] / prof["lsm4"]["s_per_sim_s"],
              lsm6_gain=prof["verlet"]["s_per_sim_s"] / prof["lsm6"]["s_per_sim_s"])
    return " ".join(f"{k}={v:.4g}" for k, v in kv.items())


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--lmp", default=lmp.default_lmp(),
                    help="LAMMPS binary (default DMPVALVE_LMP, else lmp)")
    ap.add_argument("--steps", type=int, default=400, help="steps per paper-preset run [400]")
    ap.add_argument("--node-cores", type=int, default=64,
                    help="cores of the cluster node of the projection [64]")
    ap.add_argument("--perf", choices=("yes", "no"), default="yes")
    ap.add_argument("--quick", action="store_true", help="tiny preset, 200 steps, no perf")
    ap.add_argument("--repeats", type=int, default=1,
                    help="interleaved repeats of the profile's variants, the fastest kept [1]")
    ap.add_argument("--profile-only", action="store_true",
                    help="part 1 alone (the profile's variants, no perf, no scaling)")
    ap.add_argument("--strong-only", action="store_true",
                    help="part 2 alone: the shipped deck on 1 and 2 ranks (as cut and "
                         "'balance static'), --repeats times interleaved, the fastest kept")
    return ap.parse_args(argv)


STRONG_ONLY = (("np1", 1, {}), ("np2-none", 2, {}), ("np2-static", 2, {"balance": "static"}))


def interleaved_fastest(args, prefix, geom, steps, variants, rows):
    """Every variant (name, ranks, extra -var values) run --repeats times, interleaved so that
    a slow phase of the machine hits them all; each run appended to rows; returns the fastest
    run of each variant by name (the least disturbed by other load)."""
    best = {}
    for rep in range(args.repeats):
        for name, n, extra in variants:
            tag = f"{prefix}-{name}" + (f"-r{rep + 1}" if args.repeats > 1 else "")
            r = run_valve(args, tag, geom, n, steps, extra)
            r["variant"] = name
            rows.append(r)
            if name not in best or r["loop"] < best[name]["loop"]:
                best[name] = r
    return best


def strong_only(args, geom, steps, preset):
    """The shipped deck on 1 and 2 ranks in one run: ms per step, efficiency per core."""
    rows = []
    best = interleaved_fastest(args, "strong", geom, steps, STRONG_ONLY, rows)
    one = best["np1"]
    for r in best.values():
        r["speedup"] = one["loop"] / r["loop"]
        r["eff"] = r["speedup"] / min(r["nprocs"], CORES)
    write_csv(os.path.join(args.out, "runs.csv"), rows)
    text = "\n".join([f"## Strong scaling, {preset} preset, the shipped deck", "",
                      table(list(best.values()),
                            ["variant", "nprocs", lambda r: fmt(r["ms_per_step"], ".2f"),
                             lambda r: fmt(r["speedup"], ".2f"), lambda r: fmt(r["eff"], ".2f"),
                             "pct_comm", "pct_modify"],
                            ["variant", "ranks", "ms/step", "speed-up",
                             "efficiency (per core in use)", "Comm %", "Modify %"])])
    with open(os.path.join(args.out, "scaling.md"), "w") as fh:
        fh.write(text + "\n")
    log(text)
    log(" ".join(f"ms_{k}={v['ms_per_step']:.4g} eff_{k}={v['eff']:.3g}" for k, v in best.items()))


def main(argv=None):
    args = parse_args(argv)
    args.out = os.path.abspath(args.out)
    os.makedirs(args.out, exist_ok=True)
    preset = "tiny" if args.quick else "paper"
    steps = 200 if args.quick else args.steps
    geom = scenes.ensure(preset, 1).folder
    if args.strong_only:
        strong_only(args, geom, steps, preset)
        return
    rows = []

    # --- part 1: profile; the variants interleaved, the fastest of --repeats kept (the least
    # disturbed by other load on the machine)
    prof = interleaved_fastest(args, "profile", geom, steps,
                               [(name, 1, extra) for name, extra in PROFILE_VARIANTS], rows)
    if args.profile_only:
        write_csv(os.path.join(args.out, "runs.csv"), rows)
        text = profile_table(prof, preset)
        with open(os.path.join(args.out, "scaling.md"), "w") as fh:
            fh.write(text + "\n")
        log(text)
        log(profile_kv(prof))
        return
    perf_lines = []
    if args.perf == "yes" and not args.quick and shutil.which("perf"):
        for name, extra in (("verlet", {"respa": 1}), ("shipped", {})):
            data = os.path.join(args.out, f"perf_{name}.data")
            run_valve(args, f"perf-{name}", geom, 1, steps, extra, perf=data)
            syms = perf_report(data)
            styles = by_style(syms)
            perf_lines.append(f"== {name}: self time per style (perf, user space)")
            perf_lines += [f"{pct:6.2f}%  {st}" for st, pct in styles.items()]
            perf_lines.append(f"-- {name}: top symbols")
            perf_lines += [f"{pct:6.2f}%  {sym}" for pct, sym in syms[:15]]
            prof[name]["perf_styles"] = styles
            os.remove(data)
        with open(os.path.join(args.out, "profile.txt"), "w") as fh:
            fh.write("\n".join(perf_lines) + "\n")

    # --- part 2: strong scaling
    strong = {"domains as cut": [], "balance shift x": []}
    base = prof["shipped"]
    for n in (1, 2, 4):
        for lbl, extra in (("domains as cut", {}), ("balance shift x", {"balance": "static"})):
            if n == 1:
                r = dict(base)
            else:
                r = run_valve(args, f"strong-np{n}-{extra.get('balance', 'none')}", geom, n, steps, extra)
                rows.append(r)
            r["eff"] = base["loop"] / (min(n, CORES) * r["loop"])
            r["speedup"] = base["loop"] / r["loop"]
            strong[lbl].append(r)

    # --- part 3: weak scaling (particles per rank fixed)
    weak = []
    for n in (1, 2, 4):
        dx = 4e-4 / math.sqrt(n)
        g = os.path.join(scenes.SCENES, f"weak-dx{dx:.3e}")
        scenes.ensure("small", 1, g, dx=dx, png=False, regenerate=True)
        r = run_valve(args, f"weak-np{n}", g, n, 300 if not args.quick else 100)
        r["per_rank_atoms"] = r["atoms"] / n
        # time per particle-step per core in use, against one rank
        r["ns_per_pstep_core"] = 1e9 * r["loop"] * min(n, CORES) / (r["atoms"] * r["steps"])
        weak.append(r)
        rows.append(r)
    for r in weak:
        r["eff"] = weak[0]["ns_per_pstep_core"] / r["ns_per_pstep_core"]

    write_csv(os.path.join(args.out, "runs.csv"), rows)
    plot(os.path.join(args.out, "scaling.png"), strong, weak)

    # --- part 4: projection of the paper run (15 s) on a cluster node
    e2 = strong["balance shift x"][1]["eff"] if len(strong["balance shift x"]) > 1 else 1.0
    e_weak4 = weak[-1]["eff"]
    e_node = min(e2, e_weak4)
    proj = []
    for name in ("verlet", "shipped"):
        r = prof[name]
        core_s = r["s_per_sim_s"] * PAPER_TIME
        wall_h = core_s / (args.node_cores * e_node) / 3600
        proj.append(dict(variant=name, core_hours=core_s / 3600, node_hours=wall_h))

    md = [profile_table(prof, preset), "", "## Strong scaling, paper preset", ""]
    for lbl, rs in strong.items():
        md += [f"{lbl}:", "", table(rs, ["nprocs", lambda r: fmt(r["ms_per_step"], ".2f"),
                                         lambda r: fmt(r["speedup"], ".2f"), lambda r: fmt(r["eff"], ".2f"),
                                         "pct_comm", lambda r: fmt(r.get("pair_max_over_avg"), ".3f")],
                                    ["ranks", "ms/step", "speed-up", "efficiency (per core in use)",
                                     "Comm %", "Pair max/avg over ranks"]), ""]
    md += ["## Weak scaling", "",
           table(weak, ["nprocs", "atoms", lambda r: fmt(r["ns_per_pstep_core"], ".1f"),
                        lambda r: fmt(r["eff"], ".2f"), "pct_comm"],
                 ["ranks", "particles", "ns per particle-step per core", "efficiency", "Comm %"]),
           "", f"## Projection of the paper's 15 s on a {args.node_cores}-core node "
           f"(efficiency {e_node:.2f}, the lower of 2-rank strong and 4-rank weak)", "",
           table(proj, ["variant", lambda r: fmt(r["core_hours"], ".0f"), lambda r: fmt(r["node_hours"], ".1f")],
                 ["variant", "core-hours", "node wall hours"])]
    text = "\n".join(md) + "\n"
    with open(os.path.join(args.out, "scaling.md"), "w") as fh:
        fh.write(text)
    log(text)
    if perf_lines:
        log("\n".join(perf_lines))
    kv = dict(eff_strong2=strong["domains as cut"][1]["eff"],
              eff_strong2_balanced=strong["balance shift x"][1]["eff"],
              eff_weak2=weak[1]["eff"], eff_weak4=weak[2]["eff"],
              node_hours_verlet=proj[0]["node_hours"], node_hours_shipped=proj[1]["node_hours"])
    log(profile_kv(prof) + " " + " ".join(f"{k}={v:.4g}" for k, v in kv.items()))


if __name__ == "__main__":
    main()
