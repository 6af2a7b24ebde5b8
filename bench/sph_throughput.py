"""Speed-against-error benchmark of pair_style dmp/sph against LAMMPS's SPH package.

Part 1, throughput: bench/poiseuille_throughput.in (2D Poiseuille channel at
the paper's dx = 1e-4 m, h = 2.5e-4 m, c0 = 10 m/s, dt = 1e-6 s, blood) at a
few sizes, each run by dmp/sph (noslip plain and noslip mirror, Debian's lmp
with the plugin) and by the peer (sph/taitwater/morris + fix sph in an lmp
built from the same source, bench/build_peer.sh), interleaved and repeated.
From LAMMPS's "Loop time of X on N procs for S steps with A atoms" it gives
particle-steps per second per core, and keeps the MPI task timing breakdown.

Part 2, error: inputs/validation/poiseuille.in (Morris et al. 1997 start-up
case) at a few resolutions with each code, relative L2 velocity error
against the series solution at nu t / L^2 = 0.05, 0.1, 0.5
(analysis.validate.channel_errors). dmp/sph noslip plain and the peer
implement the same model: their errors (and velocities) must agree.

    /usr/bin/python3 -m bench.sph_throughput --out results/bench --np 1 2        # full, ~12 min
    /usr/bin/python3 -m bench.sph_throughput --out results/bench-quick --quick  # smoke test, ~15 s

Writes into --out: throughput_runs.csv (every run), throughput.csv (per size,
code and rank count), errors.csv, summary.txt, sph_throughput.png, logs/.
The last line of stdout is the summary as key=value pairs.
"""
import argparse
import csv
import math
import os
import re
import shutil
import statistics
import subprocess
import time

from dmpvalve.paths import BUILD, PEER_LMP, ROOT
from dmpvalve import lmp

THROUGHPUT_DECK = "bench/poiseuille_throughput.in"
VALIDATION_DECK = "inputs/validation/poiseuille.in"
DEFAULT_PEER = PEER_LMP
SECTIONS = ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")
# Morris's case of the validation deck
MORRIS = dict(L=1e-3, nu=1e-6, F=1e-4)


def log(msg=""):
    print(msg, flush=True)


# --------------------------------------------------------------------------- variants

ALL_CODES = ("dmp_plain", "dmp_mirror", "peer", "dmp_plain_peerbin", "dmp_plain_predict")
ERROR_CODES = ("peer", "dmp_plain", "dmp_mirror", "dmp_plain_predict")


def make_variants(lmp, peer, plugin, samebin, codes=ALL_CODES):
    """name -> (binary, deck variables, label). The dmp runs use Debian's lmp.

    dmp_plain is the peer's model: the same wall model (noslip plain) and
    LAMMPS fix sph's half-step density update (fix dmp/sph density halfstep),
    so it must reproduce the peer's numbers. dmp_mirror is dmp/sph as its
    decks use it: mirrored wall velocities and the predicted density (the
    default of fix dmp/sph). dmp_plain_predict separates the two changes.
    """
    v = {
        "dmp_plain": (lmp, {"style": "dmp", "noslip": "plain", "density": "halfstep", "dmp_plugin": plugin},
                      "dmp/sph plain + halfstep (peer's model)"),
        "dmp_mirror": (lmp, {"style": "dmp", "noslip": "mirror", "density": "predict", "dmp_plugin": plugin},
                       "dmp/sph mirror + predict (dmp default)"),
        "peer": (peer, {"style": "peer"}, "peer (LAMMPS SPH package)"),
        "dmp_plain_peerbin": (peer, {"style": "dmp", "noslip": "plain", "density": "halfstep",
                                     "dmp_loader": "plugin", "dmp_plugin": plugin},
                              "dmp/sph plain + halfstep in the peer's lmp"),
        "dmp_plain_predict": (lmp, {"style": "dmp", "noslip": "plain", "density": "predict", "dmp_plugin": plugin},
                              "dmp/sph plain + predict"),
    }
    if not samebin:
        v.pop("dmp_plain_peerbin")
    return {k: val for k, val in v.items() if k in codes}


def peer_loads_plugins(peer, plugin):
    """True if the peer lmp really loads plugins (needs a shared-library build)."""
    try:
        p = subprocess.run([peer, "-log", "none", "-echo", "screen"], input=f"plugin load {plugin}\n",
                           capture_output=True, text=True, timeout=60, cwd=ROOT)
    except (OSError, subprocess.TimeoutExpired):
        return False
    out = p.stdout + p.stderr
    return p.returncode == 0 and "Ignoring plugin" not in out and "ERROR" not in out


# --------------------------------------------------------------------------- running LAMMPS

def run_lammps(binary, deck, variables, logfile, np=1, timeout=1800):
    t0 = time.time()
    p = lmp.run(deck, variables, nprocs=np, lmp=binary, log=logfile, screen="none",
                timeout=timeout, check=False)
    wall = time.time() - t0
    if p.returncode != 0:
        raise RuntimeError(lmp.failure(p.args, p.returncode, p.stdout, p.stderr, log=logfile))
    return wall, lmp.read_log(logfile)


# --------------------------------------------------------------------------- part 1

def parse_size(tok):
    m = re.fullmatch(r"(\d+)x(\d+)", tok)
    if not m:
        raise argparse.ArgumentTypeError(f"size '{tok}' is not RESxNX, e.g. 100x100")
    res, nx = int(m.group(1)), int(m.group(2))
    n = res * nx
    label = f"{n // 1000}k" if n >= 1000 else str(n)
    return dict(res=res, nx=nx, label=label)


def failure_reason(text):
    """One line on why a LAMMPS run failed: its ERROR line, or the signal it died of."""
    for pat in (r"(ERROR[^\n]*)", r"(exited on signal \d+ \([^)]*\))", r"(Signal: [^\n]*)", r"\(rc (\d+)\)"):
        m = re.search(pat, text)
        if m:
            return m.group(1).strip()
    return text.strip().splitlines()[0][:200] if text.strip() else "unknown"


def throughput(args, variants, outdir, failed):
    logdir = os.path.join(outdir, "logs")
    rows = []
    plan = [(s, st, np) for s, st in zip(args.sizes, args.steps) for np in args.np]
    total = len(plan) * len(variants) * args.repeats
    k = 0
    # interleaved: every repeat visits every size and code once, so slow
    # phases of a noisy machine hit all codes alike
    for rep in range(args.repeats):
        for size, steps, np in plan:
            for name, (binary, dvars, _) in variants.items():
                k += 1
                vars_ = dict(dvars, res=size["res"], nx=size["nx"], steps=steps, umax=args.umax)
                if dvars.get("style") == "dmp":
                    vars_["simd"] = args.simd
                    vars_["prune"] = args.prune
                    vars_["fused"] = args.fused
                lf = os.path.join(logdir, f"tp_{size['label']}_{name}_np{np}_r{rep}.log")
                if (size["label"], name, np) in failed:
                    continue    # failed before: deterministic (a crash), don't retry
                load_before = os.getloadavg()[0]
                try:
                    wall, runs = run_lammps(binary, THROUGHPUT_DECK, vars_, lf, np=np)
                except (RuntimeError, subprocess.TimeoutExpired) as exc:
                    why = failure_reason(str(exc))
                    failed[(size["label"], name, np)] = why
                    log(f"[{k:3d}/{total}] {size['label']:>4} np{np} {name:<18} FAILED: {why} (log {lf})")
                    continue
                r = runs[-1]
                mps = r["atoms"] * r["steps"] / r["loop"] / r["procs"] / 1e6
                r["vyrel"] = r.pop("v_vyrel", float("nan"))
                if not r["vyrel"] < args.max_vyrel:
                    log(f"  WARNING: max |vy| / umax = {r['vyrel']:.3g} at the end of {lf}: the flow left the "
                        f"steady profile (lattice instability), the timing is not representative; use "
                        f"fewer --steps or a smaller --umax")
                # other load on the machine: the 1-minute load average before the run
                # (includes the previous run of this benchmark, about 1 per rank)
                row = dict(size=size["label"], res=size["res"], nx=size["nx"], code=name, np=np,
                           repeat=rep, wall=round(wall, 3), mps_per_core=mps, load1_before=load_before, **r)
                rows.append(row)
                log(f"[{k:3d}/{total}] {size['label']:>4} np{np} {name:<18} {r['atoms']:6d} atoms "
                    f"{r['steps']:6d} steps  loop {r['loop']:8.3f} s  {mps:7.3f} M particle-steps/s/core  "
                    f"Pair {r.get('pct_pair', float('nan')):5.1f}%  Modify {r.get('pct_modify', float('nan')):5.1f}%  "
                    f"builds {r.get('neigh_builds', -1)}  max|vy|/umax {r['vyrel']:.2g}  load {load_before:.1f}")
    return rows


def ns_per_particle_step(run, seconds):
    """Nanoseconds per particle-step per core that `seconds` of a run's loop (all of it, or
    one section of LAMMPS's timing breakdown) stand for."""
    return seconds * run["procs"] / (run["atoms"] * run["steps"]) * 1e9


def summarise_throughput(rows, stat):
    """(size, code, np) -> summary dict; the representative run is the best
    (shortest loop) or the median one, as asked."""
    groups = {}
    for r in rows:
        groups.setdefault((r["size"], r["code"], r["np"]), []).append(r)
    out = {}
    for key, rs in groups.items():
        rs = sorted(rs, key=lambda r: r["loop"])
        rep = rs[0] if stat == "best" else rs[(len(rs) - 1) // 2]
        mps = [r["mps_per_core"] for r in rs]
        s = dict(size=key[0], code=key[1], np=key[2], res=rep["res"], nx=rep["nx"], atoms=rep["atoms"],
                 steps=rep["steps"], n=len(rs), loop=rep["loop"], mps_per_core=rep["mps_per_core"],
                 mps_best=max(mps), mps_median=statistics.median(mps), mps_worst=min(mps),
                 spread=(max(mps) - min(mps)) / statistics.median(mps),
                 neigh_builds=rep.get("neigh_builds"), neighs_per_atom=rep.get("neighs_per_atom"),
                 vyrel=rep.get("vyrel"))
        for sec in SECTIONS:
            s[f"pct_{sec.lower()}"] = rep.get(f"pct_{sec.lower()}")
            s[f"t_{sec.lower()}"] = rep.get(f"t_{sec.lower()}")
            t = rep.get(f"t_{sec.lower()}")
            s[f"ns_{sec.lower()}"] = ns_per_particle_step(rep, t) if t is not None else None
        out[key] = s
    return out


# --------------------------------------------------------------------------- part 2

def errors(args, variants, outdir):
    from analysis.validate import TSTARS, channel_errors, dump_path
    from analysis.dumps import read_dump

    rows = []
    names = [n for n in ERROR_CODES if n in variants]
    total = len(names) * len(args.error_res)
    k = 0
    for res in args.error_res:
        for name in names:
            k += 1
            binary, dvars, _ = variants[name]
            d = os.path.join(outdir, "validation", name)
            os.makedirs(d, exist_ok=True)
            vars_ = {kk: vv for kk, vv in dvars.items() if kk != "dmp_loader"}
            vars_.update(res=res, out=d, check="no")
            lf = os.path.join(outdir, "logs", f"val_{name}_res{res}.log")
            wall, runs = run_lammps(binary, VALIDATION_DECK, vars_, lf)
            err = channel_errors("poiseuille", d, res, MORRIS["L"], MORRIS["nu"], MORRIS["F"])
            loop = sum(r["loop"] for r in runs)
            row = dict(code=name, res=res, atoms=runs[-1]["atoms"],
                       steps=sum(r["steps"] for r in runs), loop=loop,
                       max_err=max(err.values()), **{f"err_t{ts:g}": e for ts, e in err.items()})
            rows.append(row)
            log(f"[{k:2d}/{total}] res {res:3d} {name:<17} err t*=0.05 {err[0.05]:.5g}  0.1 {err[0.1]:.5g}  "
                f"0.5 {err[0.5]:.5g}  max {row['max_err']:.5g}  ({row['steps']} steps, loop {loop:.2f} s)")

    # correctness check: dmp plain and the peer are the same model
    agree = []
    if "peer" in names and "dmp_plain" in names:
        import numpy as np
        for res in args.error_res:
            ep = next(r for r in rows if r["code"] == "peer" and r["res"] == res)
            ed = next(r for r in rows if r["code"] == "dmp_plain" and r["res"] == res)
            a = dict(res=res)
            worst = 0.0
            for ts in TSTARS:
                rel = abs(ed[f"err_t{ts:g}"] - ep[f"err_t{ts:g}"]) / ep[f"err_t{ts:g}"]
                a[f"rel_err_diff_t{ts:g}"] = rel
                worst = max(worst, rel)
                dp = read_dump(dump_path(os.path.join(outdir, "validation", "peer"), "poiseuille", res, ts))
                dd = read_dump(dump_path(os.path.join(outdir, "validation", "dmp_plain"), "poiseuille", res, ts))
                if not np.array_equal(dp["id"], dd["id"]):
                    raise RuntimeError(f"res {res} t*={ts}: peer and dmp dumps hold different atoms")
                a[f"vel_diff_t{ts:g}"] = float(np.max(np.abs(dd["vx"] - dp["vx"])) / np.max(np.abs(dp["vx"])))
            a["rel_err_diff"] = worst
            a["vel_diff"] = max(a[f"vel_diff_t{ts:g}"] for ts in TSTARS)
            a["digits"] = -math.log10(max(worst, 1e-16))
            agree.append(a)
            log(f"       res {res:3d} dmp plain vs peer: errors differ by {worst:.2e} (relative, "
                f"{a['digits']:.1f} digits); max |vx_dmp - vx_peer| / max |vx| = {a['vel_diff']:.2e}")
    return rows, agree


# --------------------------------------------------------------------------- profile

def perf_profile(args, variants, outdir, size, steps):
    """perf record (user space) of one run of each code; the top symbols by
    self time. None and the reason if perf is missing or not permitted."""
    if shutil.which("perf") is None:
        return None, "perf is not installed"
    res = {}
    # the peer's model if it runs (dmp_plain), else the first dmp code asked for (--codes)
    dmp = next((c for c in ("dmp_plain",) + tuple(variants) if c in variants and c != "peer"),
               None)
    for name in (dmp, "peer"):
        if name not in variants:
            continue
        binary, dvars, _ = variants[name]
        data = os.path.join(outdir, f"perf_{name}.data")
        p = lmp.run(THROUGHPUT_DECK, dict(dvars, res=size["res"], nx=size["nx"], steps=steps,
                                          umax=args.umax),
                    lmp=binary, screen="none", check=False,
                    prefix=["perf", "record", "--all-user", "-F", "999", "-o", data, "--"])
        if p.returncode != 0:
            return None, f"perf record failed: {p.stderr.strip()[-300:]}"
        rep = subprocess.run(["perf", "report", "-i", data, "--stdio", "--no-children",
                              "--sort", "dso,symbol", "--percent-limit", "0.7"],
                             capture_output=True, text=True)
        lines = []
        for line in rep.stdout.splitlines():
            if not line.strip() or line.startswith("#"):
                continue
            m = re.match(r"\s*([0-9.]+)%\s+(\S+)\s+\[\.\]\s+(.*?)\s*$", line) or \
                re.match(r"\s*([0-9.]+)%\s+(\S+)\s+\[k\]\s+(.*?)\s*$", line)
            if m:
                lines.append((float(m.group(1)), m.group(2), re.sub(r"\s+-\s+-\s*$", "", m.group(3))))
        res[name] = lines[:14]
        os.remove(data)
    return res, None


# --------------------------------------------------------------------------- output

def write_csv(path, rows):
    if not rows:
        return
    keys = []
    for r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def plot(path, summ, errs, variants, sizes, nps, labels):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = {"dmp_plain": "tab:blue", "dmp_mirror": "tab:green", "peer": "tab:red",
              "dmp_plain_peerbin": "tab:cyan", "dmp_plain_predict": "tab:purple"}
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.8))
    # (a) throughput per core
    names = list(variants)
    groups = [(s["label"], np) for s in sizes for np in nps]
    w = 0.8 / len(names)
    for i, n in enumerate(names):
        vals = [summ.get((g[0], n, g[1]), {}).get("mps_per_core", 0.0) for g in groups]
        lo = [v - summ.get((g[0], n, g[1]), {}).get("mps_worst", v) for v, g in zip(vals, groups)]
        hi = [summ.get((g[0], n, g[1]), {}).get("mps_best", v) - v for v, g in zip(vals, groups)]
        xs = [j + (i - (len(names) - 1) / 2) * w for j in range(len(groups))]
        ax[0].bar(xs, vals, w, yerr=[lo, hi], capsize=3, color=colors.get(n), label=variants[n][2])
    ax[0].set_xticks(range(len(groups)))
    ax[0].set_xticklabels([f"{g[0]} ({g[1]} rank{'s' if g[1] > 1 else ''})" for g in groups])
    ax[0].set_ylabel("million particle-steps / s / core")
    ax[0].set_title("throughput, Poiseuille channel at dx = 1e-4 m")
    top = max([x["mps_best"] for x in summ.values()] or [1.0])
    ax[0].set_ylim(0, 1.6 * top)    # room for the legend above the bars
    if ax[0].get_legend_handles_labels()[0]:
        ax[0].legend(fontsize=7, loc="upper left")
    # (b) error against resolution
    for n in ("peer", "dmp_plain", "dmp_mirror", "dmp_plain_predict"):
        rs = sorted((r for r in errs if r["code"] == n), key=lambda r: r["res"])
        if rs:
            ax[1].loglog([r["res"] for r in rs], [r["max_err"] for r in rs], "o-" if n != "peer" else "s--",
                         color=colors[n], label=labels[n], mfc="none" if n == "peer" else None,
                         ms=9 if n == "peer" else 5)
    ress = sorted({r["res"] for r in errs})
    if ress:
        ax[1].set_xticks(ress)
        ax[1].set_xticks([], minor=True)
        ax[1].set_xticklabels([str(r) for r in ress])
    ax[1].set_xlabel("resolution L/dx")
    ax[1].set_ylabel("max relative L2 error of vx (t* = 0.05, 0.1, 0.5)")
    ax[1].set_title("error, Morris Poiseuille start-up")
    if ax[1].get_legend_handles_labels()[0]:
        ax[1].legend(fontsize=8)
    # (c) error against the cost of the validation run
    for n in ("peer", "dmp_plain", "dmp_mirror", "dmp_plain_predict"):
        rs = sorted((r for r in errs if r["code"] == n), key=lambda r: r["res"])
        if rs:
            ax[2].loglog([r["loop"] for r in rs], [r["max_err"] for r in rs], "o-", color=colors[n],
                         label=labels[n])
            for r in rs:
                ax[2].annotate(f"{r['res']}", (r["loop"], r["max_err"]), fontsize=7,
                               textcoords="offset points", xytext=(3, 3))
    ax[2].set_xlabel("loop time of the validation deck (s, 1 core)")
    ax[2].set_ylabel("max relative L2 error")
    ax[2].set_title("error against cost (labels: L/dx)")
    if ax[2].get_legend_handles_labels()[0]:
        ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fmt(v, spec=".3g"):
    return "n/a" if v is None else format(v, spec)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--out", required=True, help="results folder (created)")
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: sizes 40x40 100x100, few steps, 1 repeat, error at res 10 20")
    ap.add_argument("--lmp", default=shutil.which("lmp") or "/usr/bin/lmp", help="Debian's lmp (dmp/sph runs)")
    ap.add_argument("--peer", default=DEFAULT_PEER, help="peer lmp with the SPH package (bench/build_peer.sh)")
    ap.add_argument("--plugin", default=os.path.join(BUILD, "dmpvalveplugin.so"),
                    help="dmpvalve plugin library the dmp runs load (default build/dmpvalveplugin.so)")
    ap.add_argument("--sizes", nargs="+", type=parse_size, default=None,
                    help="throughput sizes RESxNX (particles across x columns); default 100x100 300x300")
    ap.add_argument("--steps", nargs="+", type=int, default=None,
                    help="time steps of each throughput run, one per size (or one for all); default 8000 2000 "
                         "(the sheared lattice of both codes goes unstable after about 9000 steps at 10k)")
    ap.add_argument("--repeats", type=int, default=None, help="runs of each measurement (default 3)")
    ap.add_argument("--stat", choices=["best", "median"], default="best",
                    help="which of the repeats represents a measurement (default best: the shortest loop "
                         "time, least disturbed by other load)")
    ap.add_argument("--np", nargs="+", type=int, default=[1],
                    help="MPI rank counts of the throughput runs, e.g. --np 1 2 (default 1)")
    ap.add_argument("--codes", nargs="+", choices=ALL_CODES,
                    default=["dmp_plain", "dmp_mirror", "peer", "dmp_plain_peerbin"],
                    help="codes of the throughput runs (default: all but dmp_plain_predict; "
                         "dmp_plain_peerbin only where the peer's lmp loads plugins)")
    ap.add_argument("--umax", type=float, default=0.1, help="centre speed of the channel flow, m/s (default 0.1)")
    ap.add_argument("--simd", choices=["auto", "baseline", "avx2", "avx512", "default"], default="auto",
                    help="pair_style dmp/sph simd keyword of the throughput runs (default auto: the fastest "
                         "copy of the pair loop this CPU runs; 'default' passes none, for older plugins)")
    ap.add_argument("--prune", default="default",
                    help="pair_style dmp/sph prune keyword of the throughput runs: a margin (fraction "
                         "of h), 'no' (LAMMPS's list as it is) or 'default' (none passed: the "
                         "style's default, 0.04; for plugins older than the keyword)")
    ap.add_argument("--fused", choices=["yes", "no"], default="no",
                    help="dmp runs: yes gives the channel's body force to fix dmp/sph's 'force' "
                         "keyword (also in the plane) instead of fix addforce and fix enforce2d, "
                         "the same trajectory bit for bit (default no: the peer's commands)")
    ap.add_argument("--max-vyrel", type=float, default=0.05,
                    help="warn when a throughput run ends with max |vy| / umax above this (default 0.05)")
    ap.add_argument("--error-res", nargs="+", type=int, default=None,
                    help="resolutions of the error runs (default 10 20 40)")
    ap.add_argument("--samebin", choices=["auto", "yes", "no"], default="auto",
                    help="also run dmp/sph plain inside the peer's lmp (plugin load), which removes the "
                         "difference of the two LAMMPS builds; auto: if that lmp loads plugins")
    ap.add_argument("--perf", choices=["auto", "no"], default="auto",
                    help="perf record one run of each code at the first size (auto: if perf works)")
    ap.add_argument("--skip-throughput", action="store_true")
    ap.add_argument("--skip-error", action="store_true")
    args = ap.parse_args(argv)

    if args.quick:
        args.sizes = args.sizes or [parse_size("40x40"), parse_size("100x100")]
        args.steps = args.steps or [2000, 500]
        args.repeats = args.repeats or 1
        args.error_res = args.error_res or [10, 20]
    args.sizes = args.sizes or [parse_size("100x100"), parse_size("300x300")]
    args.steps = args.steps or [8000, 2000]
    args.repeats = args.repeats or 3
    args.error_res = args.error_res or [10, 20, 40]
    if len(args.steps) == 1:
        args.steps = args.steps * len(args.sizes)
    if len(args.steps) != len(args.sizes):
        ap.error("--steps takes one value, or one per size")

    for b, what in ((args.lmp, "--lmp"), (args.peer, "--peer (build it: bash bench/build_peer.sh)")):
        if not (os.path.isfile(b) and os.access(b, os.X_OK)):
            ap.error(f"{what}: no executable at {b}")
    plugin = os.path.abspath(args.plugin)
    if not os.path.isfile(plugin):
        ap.error(f"no plugin at {plugin}; build it: cmake --build {ROOT}/build -j2")

    outdir = os.path.abspath(args.out)
    os.makedirs(os.path.join(outdir, "logs"), exist_ok=True)

    samebin = False
    if args.samebin != "no":
        samebin = peer_loads_plugins(args.peer, plugin)
        if args.samebin == "yes" and not samebin:
            ap.error(f"--samebin yes: {args.peer} does not load plugins (it must be built with "
                     "BUILD_SHARED_LIBS=on; rerun bash bench/build_peer.sh)")
    variants = make_variants(args.lmp, args.peer, plugin, samebin, args.codes)
    all_variants = make_variants(args.lmp, args.peer, plugin, samebin)

    try:
        head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True).stdout.strip()
    except OSError:
        head = "?"
    log(f"sph_throughput: {len(os.sched_getaffinity(0))} cores; lmp {args.lmp}; peer {args.peer}; "
        f"plugin {plugin} (built {time.strftime('%Y-%m-%d %H:%M', time.localtime(os.path.getmtime(plugin)))}); "
        f"repository HEAD {head}")
    log(f"  codes: {', '.join(variants)}" + ("" if samebin else
        "  (dmp/sph in the peer's lmp skipped: that lmp does not load plugins)"))
    sizes_txt = " ".join(f"{s['res']}x{s['nx']}" for s in args.sizes)
    log(f"  sizes {sizes_txt}, steps {args.steps}, "
        f"ranks {args.np}, repeats {args.repeats} (representative: {args.stat}), umax {args.umax} m/s, "
        f"dmp/sph simd {args.simd}, prune {args.prune}, fused body force {args.fused}")

    t_start = time.time()
    summ, rows, failed = {}, [], {}
    if not args.skip_throughput:
        log("\n== throughput (bench/poiseuille_throughput.in)")
        rows = throughput(args, variants, outdir, failed)
        write_csv(os.path.join(outdir, "throughput_runs.csv"), rows)
        summ = summarise_throughput(rows, args.stat)
        write_csv(os.path.join(outdir, "throughput.csv"), list(summ.values()))

    errs, agree = [], []
    if not args.skip_error:
        log("\n== error (inputs/validation/poiseuille.in, Morris case)")
        errs, agree = errors(args, all_variants, outdir)
        write_csv(os.path.join(outdir, "errors.csv"), errs)
        write_csv(os.path.join(outdir, "agreement.csv"), agree)

    prof, prof_why = None, "skipped (--perf no)"
    if args.perf == "auto" and not args.skip_throughput:
        log("\n== perf profile")
        s0 = args.sizes[0]
        prof, prof_why = perf_profile(args, variants, outdir, s0, args.steps[0])
        if prof is None:
            log(f"  no profile: {prof_why}")

    # ------------------------------------------------------------------ report
    rep = []
    kv = {}
    if summ:
        rep.append("Throughput: million particle-steps per second per core "
                   f"({args.stat} of {args.repeats}; range over the repeats)")
        rep.append(f"{'size':>5} {'ranks':>5} {'code':<18} {'atoms':>6} {'steps':>6} {'Mps/core':>9} "
                   f"{'range':>15} {'x peer':>7} {'ns/p-step':>9}  Pair%  Neigh% Comm%  Modify% Other%")
        for s in args.sizes:
            for np in args.np:
                peer = summ.get((s["label"], "peer", np))
                for n in variants:
                    x = summ.get((s["label"], n, np))
                    if not x:
                        continue
                    ratio = x["mps_per_core"] / peer["mps_per_core"] if peer else None
                    rep.append(f"{s['label']:>5} {np:>5} {n:<18} {x['atoms']:>6} {x['steps']:>6} "
                               f"{x['mps_per_core']:>9.3f} {x['mps_worst']:>7.3f}-{x['mps_best']:<7.3f} "
                               f"{fmt(ratio, '.2f'):>7} {1e3 / x['mps_per_core']:>9.1f}  "
                               + " ".join(f"{fmt(x[f'pct_{sec}'], '5.1f'):>6}"
                                          for sec in ("pair", "neigh", "comm", "modify", "other")))
                    suffix = s["label"] + ("" if np == 1 else f"_np{np}")
                    short = {"dmp_plain": "dmp", "dmp_mirror": "dmp_mirror", "peer": "peer",
                             "dmp_plain_peerbin": "dmp_peerbin", "dmp_plain_predict": "dmp_predict"}[n]
                    kv[f"mps_{short}_{suffix}"] = x["mps_per_core"]
                    if n in ("dmp_plain", "peer"):
                        kv[f"pair_frac_{short}_{suffix}"] = x["pct_pair"] / 100.0
                    if peer and n == "dmp_plain":
                        kv[f"ratio_{suffix}"] = ratio
                    if peer and n == "dmp_mirror":
                        kv[f"ratio_mirror_{suffix}"] = ratio
                    if peer and n == "dmp_plain_peerbin":
                        kv[f"ratio_samebin_{suffix}"] = ratio
                    if peer and n == "dmp_plain_predict":
                        kv[f"ratio_predict_{suffix}"] = ratio
        for (lab, n, np), why in failed.items():
            rep.append(f"{lab:>5} {np:>5} {n:<18} FAILED: {why}")
        rep.append("")
        rep.append("Time per particle-step by section (ns, per core; from LAMMPS's MPI task timing breakdown)")
        rep.append(f"{'size':>5} {'ranks':>5} {'code':<18} " + " ".join(f"{sec:>7}" for sec in SECTIONS)
                   + f" {'total':>7} {'builds':>6} {'neigh/atom':>10} {'|vy|/umax':>10}")
        for s in args.sizes:
            for np in args.np:
                for n in variants:
                    x = summ.get((s["label"], n, np))
                    if not x:
                        continue
                    tot = sum(x[f"ns_{sec.lower()}"] or 0.0 for sec in SECTIONS)
                    rep.append(f"{s['label']:>5} {np:>5} {n:<18} "
                               + " ".join(f"{fmt(x[f'ns_{sec.lower()}'], '7.1f'):>7}" for sec in SECTIONS)
                               + f" {tot:7.1f} {fmt(x['neigh_builds'], 'd'):>6} {fmt(x['neighs_per_atom'], '.2f'):>10}"
                               + f" {fmt(x['vyrel'], '.3g'):>10}")
        rep.append("")
    if errs:
        rep.append("Error: relative L2 error of vx against the series solution (Morris case, "
                   "L = 1e-3, nu = 1e-6, F = 1e-4, c0 = 1e-2, h = 2.5 dx)")
        rep.append(f"{'res':>4} {'code':<17} {'t*=0.05':>10} {'t*=0.1':>10} {'t*=0.5':>10} {'max':>10} "
                   f"{'loop s':>7}")
        for res in args.error_res:
            for r in (r for r in errs if r["res"] == res):
                rep.append(f"{res:>4} {r['code']:<17} {r['err_t0.05']:>10.5g} {r['err_t0.1']:>10.5g} "
                           f"{r['err_t0.5']:>10.5g} {r['max_err']:>10.5g} {r['loop']:>7.2f}")
                kv[f"err_{r['code']}_res{res}"] = r["max_err"]
        rep.append("")
        if agree:
            rep.append("Correctness: dmp/sph noslip plain + density halfstep against the peer (same model)")
            for a in agree:
                rep.append(f"  res {a['res']:3d}: errors differ by {a['rel_err_diff']:.2e} relative "
                           f"({a['digits']:.1f} digits); max |vx_dmp - vx_peer| / max |vx| = {a['vel_diff']:.2e}")
            kv["agree_digits_min"] = min(a["digits"] for a in agree)
            kv["vel_diff_max"] = max(a["vel_diff"] for a in agree)
            rep.append("")
    if not args.skip_throughput:
        rep.append(f"Profile (perf record, {args.sizes[0]['label']}, {args.steps[0]} steps; "
                   "user-space self time by symbol, start-up included):")
        if prof:
            for n, lines in prof.items():
                rep.append(f"  {n}:")
                for pct, dso, sym in lines:
                    rep.append(f"    {pct:6.2f}%  {dso:<22} {sym[:90]}")
        else:
            rep.append(f"  perf unavailable: {prof_why}")
        rep.append("")
    if rows:
        loads = [r["load1_before"] for r in rows]
        rep.append(f"machine load (1-min average before each run, this benchmark's own previous run "
                   f"included): median {statistics.median(loads):.2f}, max {max(loads):.2f} on "
                   f"{os.cpu_count()} cores")
    rep.append(f"benchmark time {time.time() - t_start:.0f} s")

    text = "\n".join(rep)
    log("\n" + text)
    line = " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in kv.items())
    with open(os.path.join(outdir, "summary.txt"), "w") as fh:
        fh.write(text + "\n\n" + line + "\n")
    if summ or errs:
        plot(os.path.join(outdir, "sph_throughput.png"), summ, errs, variants, args.sizes,
             args.np if summ else [], {n: v[2] for n, v in all_variants.items()})
        log(f"wrote {outdir}/{{throughput_runs,throughput,errors,agreement}}.csv, summary.txt, sph_throughput.png")
    print(line, flush=True)


if __name__ == "__main__":
    main()
