"""Speed against error on the valve scene (inputs/valve.in).

Every setting runs the same short scene: the first half of a compressed contraction
cycle (period 0.6 s, run 0.3 s: section 1 squeezes, valve 1 closes, valve 2 opens), at
Table 1's force per wall particle (0.008 N per 1e-4 m of wall) and a strong stickiness
(eps = 1e-5 J in paper units, scaled to each preset as the sweep does, x (dx/1e-4)^2), so
all four observables move well beyond the noise. Each setting changes what trades accuracy
for speed on the scaled scene, whose step the fluid sets (dt = cfl h/c0 is below the
springs' step at tiny and small):

  resolution dx    preset tiny (dx = 0.8 mm) or small (0.4 mm)
  density rule     -var density: fix dmp/sph's predict, halfstep (LAMMPS's fix sph
                   scheme, the paper's code) or ab2 (Adams-Bashforth-Moulton, stable to
                   about 0.25 h/c0, the deck's default at 0.125: doc/fix_dmp_sph.md)
  time step        -var cfl: dt = cfl h/c0 (the springs sub-stepped by the deck's respa
                   rule where dt exceeds their own step)
  sound speed c0   -var c0 (10 m/s in the paper; at a fixed cfl, half the c0 is twice dt)
  neighbour skin   -var skin (x h)

and is measured against the reference (small preset, predict at half its own step, cfl
0.03125: the default until ab2 at 0.125 h/c0 replaced it, and the rule the front was first
measured against):

  e_flow   |mean flow rate - ref| / |ref|, the flow through the section between the valves
  e_vmax   |max fluid speed - ref| / ref
  e_gap    RMS over time of both leaflet gaps' difference from the reference series,
           over the reference's largest gap excursion
  e_agg    |final mean agglomerate size - ref| / ref
  error    the largest of the four (error_mech: of the first three, the valve mechanics)

Cost is LAMMPS's loop time per simulated second on one core (two runs share the machine's
two cores at a time, each on one rank). The Pareto front is the set of settings no other
setting beats in both cost and error, over all settings and per preset (the preset fixes dx;
the deck's defaults are the other knobs). The setting inputs/valve.in runs unasked (its
density rule, cfl, c0, skin and respa rule) is marked "default", LAMMPS's own scheme
(halfstep, the SPH package the paper ran) "paper". A second sticky-particle draw (seed 2) of
predict at 0.0625 h/c0 per preset shows the realisation noise: errors below it do not rank settings.
A setting that loses stability is listed as unstable with the error that stopped it.

    /usr/bin/python3 -m bench.valve_speed_error --out results/bench-valve --repeats 2  # 7 min
    /usr/bin/python3 -m bench.valve_speed_error --out results/bench-valve-quick --quick    # ~1 min

Writes into --out: runs/<setting>/ (each run's folder: log, thermo series, dump),
speed_error.csv, speed_error.md (the table), speed_error.png; the last stdout line is
key=value pairs (cost and error of each setting, the speed-up at equal error).
"""
import argparse
import math
import csv
import os
import re
import shutil
import sys
import time

import numpy as np

from analysis import agglomerates
from analysis.run_record import read_run_record
from analysis.valve_plots import read_series
from dmpvalve.paths import VALVE_DECK
from dmpvalve import lmp
from geometry import rules
from geometry import scene as scenes

PERIOD = 0.6
RUN_TIME = 0.3
EPS_PAPER = 1e-5    # J per m at the paper's dx; each preset runs it x its eps_scale


def setting(name, preset, density=None, cfl=None, c0=None, skin=None, seed=1, role=""):
    """One point of the front: what it gives beyond the deck's defaults (None: the deck's)."""
    return dict(name=name, preset=preset, density=density, cfl=cfl, c0=c0, skin=skin,
                seed=seed, role=role)


# the shipped defaults, as inputs/valve.in declares them
_DECK = lmp.deck_defaults(VALVE_DECK)
DEFAULTS = dict(respa=_DECK["respa"], skin=float(_DECK["skin"]))
# the deck's density rule (the same at every preset; its step per preset: default_cfl)
DEFAULT_DENSITY = rules.default_step("small", _DECK["density"], _DECK["cfl"])[0]


def default_cfl(scene):
    """The deck's acoustic factor for the scene's preset: its density rule's default step
    (-var density auto, -var cfl auto: geometry.rules.default_step)."""
    return rules.default_step(scene.preset, _DECK["density"], _DECK["cfl"])[1]


# every setting names its density rule and step, so that a name says what runs whatever the
# deck's default is; the reference is predict (the paper's rule) at half its step, the
# noise predict's second draw (the default was predict at 0.0625 h/c0 until ab2 at 0.125)
PREDICT = dict(density="predict", cfl=0.0625)
SETTINGS = [
    setting("ref", "small", density="predict", cfl=0.03125, role="reference"),
    setting("s-predict", "small", **PREDICT),
    setting("s-predict-seed2", "small", seed=2, role="noise", **PREDICT),
    setting("s-halfstep", "small", density="halfstep", cfl=0.0625, role="paper"),
    setting("s-predict-0.1", "small", density="predict", cfl=0.1),
    setting("s-predict-c0_5", "small", c0=5, **PREDICT),
    setting("s-ab2", "small", density="ab2", cfl=0.0625),
    setting("s-ab2-0.125", "small", density="ab2", cfl=0.125),
    setting("s-ab2-0.125-skin0.1", "small", density="ab2", cfl=0.125, skin=0.1),
    setting("s-ab2-0.125-skin0.4", "small", density="ab2", cfl=0.125, skin=0.4),
    setting("s-ab2-0.18", "small", density="ab2", cfl=0.18),
    setting("t-predict", "tiny", **PREDICT),
    setting("t-predict-seed2", "tiny", seed=2, role="noise", **PREDICT),
    setting("t-halfstep", "tiny", density="halfstep", cfl=0.0625, role="paper"),
    setting("t-predict-0.1", "tiny", density="predict", cfl=0.1),
    setting("t-ab2-0.125", "tiny", density="ab2", cfl=0.125),
    setting("t-ab2-0.18", "tiny", density="ab2", cfl=0.18),
    setting("t-ab2-0.25", "tiny", density="ab2", cfl=0.25),
    setting("t-ab2-0.3", "tiny", density="ab2", cfl=0.3),
]
QUICK = ["t-predict", "t-halfstep", "t-ab2-0.125"]


def log(msg=""):
    print(msg, flush=True)


def is_default(s, scene):
    """Whether a setting is what inputs/valve.in runs when told nothing: the deck's density
    rule at its default step, c0 and skin, seed 1."""
    return (s["density"] in (None, DEFAULT_DENSITY) and s["cfl"] in (None, default_cfl(scene))
            and not (s["c0"] or s["skin"]) and s["seed"] == 1 and s["role"] != "reference")


def knobs(s, scene):
    """What a setting runs with: its own density rule, cfl, c0 and skin or the deck's, and
    the step and springs' sub-steps the deck's rules give for them (geometry.rules)."""
    density = s["density"] or DEFAULT_DENSITY
    c0 = s["c0"] or scene.value("c0")
    cfl = s["cfl"] or rules.default_step(scene.preset, density, "auto")[1]
    st = scene.step(respa=DEFAULTS["respa"], cfl=cfl, c0=c0)
    return dict(density=density, dt=st["dt"], dt_sp=st["dt_sp"], respa=st["respa"], c0=c0,
                cfl=cfl, skin=s["skin"] or DEFAULTS["skin"])


class Job:
    """One setting: its folder, its lmp command line, its process."""

    def __init__(self, s, args, repeat=1):
        self.s = s
        self.geom = scenes.scene_folder(s["preset"], s["seed"])
        self.scene = scenes.load(self.geom)
        self.k = knobs(s, self.scene)
        name = s["name"] + (f"-r{repeat}" if repeat > 1 else "")
        self.folder = os.path.join(args.out, "runs", name)
        self.proc = None
        self.t0 = None
        self.args = args

    def start(self):
        os.makedirs(self.folder, exist_ok=True)
        scene = self.scene
        s, k = self.s, self.k
        deck = os.path.join(self.folder, "valve.in")
        shutil.copyfile(VALVE_DECK, deck)
        v = dict(geom=self.geom, preset=s["preset"], seed=s["seed"],
                 time=self.args.time, period=PERIOD, F=scene.F_table1,
                 eps=EPS_PAPER * scene.eps_scale, out=self.folder, nframes=2,
                 density=k["density"], cfl=repr(k["cfl"]), c0=k["c0"], skin=k["skin"],
                 overwrite="yes")    # runs/NAME: this bench's own; dt by the deck's rule
        self.t0 = time.time()
        self.proc = lmp.start(deck, v, lmp=self.args.lmp, screen="none",
                              log=os.path.join(self.folder, "log.lammps"))

    def result(self):
        """Observables and cost of a finished run."""
        runs = lmp.read_log(os.path.join(self.folder, "log.lammps"))
        loop = runs[-1]
        series = read_series(self.folder)
        scene = self.scene
        rec = read_run_record(self.folder)
        dt = rec["dt"]
        if abs(dt - self.k["dt"]) > 1e-9 * self.k["dt"] or int(rec["respa"]) != self.k["respa"]:
            raise RuntimeError(f"{self.s['name']}: the deck took dt = {dt:.6g} s with respa "
                               f"{rec['respa']:g}, geometry.rules gives {self.k['dt']:.6g} s with "
                               f"{self.k['respa']}: the deck and geometry/rules.py disagree "
                               "(test_the_decks_default_step_is_the_one_python_computes)")
        rows, _, _, _ = agglomerates.analyse(
            os.path.join(self.folder, "valve.dump"),
            **agglomerates.scene_options(scene, regions=False), dt=dt, quiet=True)
        t = series["time"]
        # the agglomerates are compared at the end of the run, the same time for every setting
        if abs(rows[-1]["time"] - loop["steps"] * dt) > 0.5 * dt:
            raise RuntimeError(f"{self.s['name']}: the last frame is at t = {rows[-1]['time']:.6g} s, "
                               f"not at the run's end {loop['steps'] * dt:.6g} s: rerun it with this "
                               "inputs/valve.in (it dumps the last step)")
        return dict(self.s, **self.k, atoms=loop["atoms"], steps=loop["steps"],
                    loop=loop["loop"],
                    cost=loop["loop"] / t[-1], pct_pair=loop.get("pct_pair"),
                    pct_bond=loop.get("pct_bond"), pct_modify=loop.get("pct_modify"),
                    neigh_builds=loop.get("neigh_builds"),
                    mean_flow=float(np.trapz(series["Q"], t) / (t[-1] - t[0])),
                    vmax=float(series["vmax"].max()), agg=float(rows[-1]["mean_size"]),
                    n_outside=int(series["n_outside"].max()), series=series)


def run_all(jobs, njobs):
    pending, running, done, failed = list(jobs), [], [], []
    t_start = time.time()
    while pending or running:
        while pending and len(running) < njobs:
            j = pending.pop(0)
            j.start()
            running.append(j)
            log(f"[bench] start {os.path.basename(j.folder)} ({j.s['preset']}, {j.k['density']} "
                f"at cfl {j.k['cfl']:g}, {j.k['respa']} spring step(s) a step)")
        time.sleep(1.0)
        for j in list(running):
            rc = j.proc.poll()
            if rc is None:
                continue
            running.remove(j)
            if rc != 0:
                err = j.proc.stderr.read()
                logf = os.path.join(j.folder, "log.lammps")
                tail = open(logf).read()[-600:] if os.path.isfile(logf) else err[-600:]
                failed.append((j, tail))
                log(f"[bench] FAILED {os.path.basename(j.folder)} (rc {rc}): "
                    f"{tail.strip().splitlines()[-1:]}")
            else:
                done.append(j)
                log(f"[bench] done {os.path.basename(j.folder)} in {time.time() - j.t0:.0f} s "
                    f"({len(done) + len(failed)}/{len(jobs)}, {time.time() - t_start:.0f} s so far)")
    return done, failed


def relative(diff, scale):
    """diff / scale; a reference that did not move (scale 0: a smoke run too short for the
    valve to open) gives 0 for no difference and inf for any, never a NaN"""
    if scale != 0:
        return diff / scale
    return 0.0 if diff == 0 else math.inf


def errors_against(r, ref, other=None):
    """The four relative errors of result r against the reference result; with other, the
    differences between r and other on the reference's scales (the realisation noise)."""
    other = other or ref
    t = ref["series"]["time"]
    excursion = max(np.max(np.abs(ref["series"][g] - ref["series"][g][0])) for g in ("gap1", "gap2"))
    diffs = [np.interp(t, r["series"]["time"], r["series"][g]) -
             np.interp(t, other["series"]["time"], other["series"][g]) for g in ("gap1", "gap2")]
    e = dict(e_flow=relative(abs(r["mean_flow"] - other["mean_flow"]), abs(ref["mean_flow"])),
             e_vmax=relative(abs(r["vmax"] - other["vmax"]), ref["vmax"]),
             e_gap=relative(float(np.sqrt(np.mean(np.concatenate(diffs) ** 2))), excursion),
             e_agg=relative(abs(r["agg"] - other["agg"]), ref["agg"]))
    e["error"] = max(e.values())
    e["error_mech"] = max(e["e_flow"], e["e_vmax"], e["e_gap"])
    return e


def pareto(rows, key="error"):
    """Names of the rows that no other row beats in both cost and `key` (an error)."""
    front = []
    for a in rows:
        beaten = any(b["cost"] <= a["cost"] and b[key] <= a[key] and
                     (b["cost"] < a["cost"] or b[key] < a[key]) for b in rows)
        if not beaten:
            front.append(a["name"])
    return front


OBSERVABLES = ("e_flow", "e_vmax", "e_gap", "e_agg")


def in_noise_units(e, noise):
    """The largest of a setting's four errors, each over the realisation noise of the same
    observable (its preset's seed 2 against seed 1): 1 is 'as far from the reference as
    another draw is from this one' on the observable that is worst off. Why: over half a
    cycle the flow of two draws differs by tens of percent while their largest speed agrees
    within 2%, so the plain largest error ranks settings by the noisiest observable."""
    return max(relative(e[k], noise[k]) for k in OBSERVABLES)


COLS = ["name", "preset", "role", "default", "density", "cfl", "dt", "respa", "c0", "skin", "atoms",
        "steps",
        "cost", "mean_flow", "vmax", "agg", "e_flow", "e_vmax", "e_gap", "e_agg", "error",
        "error_mech", "x_noise", "cost_slowest", "repeats",
        "pareto", "pct_pair", "pct_bond", "pct_modify", "neigh_builds", "n_outside"]


def fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def write_outputs(out, rows, front, unstable, noise, rank="error"):
    with open(os.path.join(out, "speed_error.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLS)
        for r in rows:
            w.writerow([fmt(r.get(c)) for c in COLS])
    md = ["| setting | preset | density | cfl | dt (us) | respa | c0 | skin/h | "
          "s per sim-s, 1 core (slowest) | e_flow | e_vmax | e_gap | e_agg | error | x noise | "
          "front |",
          "|" + "---|" * 16]
    for r in sorted(rows, key=lambda r: r["cost"]):
        md.append("| " + " | ".join([
            r["name"] + "".join(f" ({t})" for t in (r["role"], "default" if r["default"] else "")
                                if t), r["preset"], r["density"], fmt(r["cfl"]),
            fmt(r["dt"] * 1e6), str(r["respa"]), fmt(r["c0"]), fmt(r["skin"]),
            f"{r['cost']:.1f}" + (f" ({r['cost_slowest']:.1f})" if r["repeats"] > 1 else ""),
            f"{r['e_flow']:.3f}", f"{r['e_vmax']:.3f}", f"{r['e_gap']:.3f}",
            f"{r['e_agg']:.3f}", f"{r['error']:.3f}",
            "" if r.get("x_noise") is None else f"{r['x_noise']:.2f}",
            "yes" if r["pareto"] else ""]) + " |")
    for preset, e in noise.items():
        md.append(f"| noise, {preset}: seed 2 against {e['twin']} | {preset} |" + " |" * 7 +
                  "".join(f" {e[k]:.3f} |" for k in OBSERVABLES + ("error",)) + " 1 | |")
    for name, why in unstable.items():
        md.append(f"| {name} | unstable: {why} |" + " |" * 14)
    with open(os.path.join(out, "speed_error.md"), "w") as fh:
        fh.write("\n".join(md) + "\n")
    plot(os.path.join(out, "speed_error.png"), rows, front, noise, rank)


def plot(path, rows, front, noise, rank="error"):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    marks = {"tiny": "o", "small": "s"}
    for r in rows:
        if r["role"] in ("reference", "noise"):
            continue
        colour = "tab:red" if r["default"] else {"paper": "tab:blue"}.get(r["role"], "k")
        y = max(r[rank], 1e-4)
        ax.scatter(r["cost"], y, marker=marks[r["preset"]], c=colour, s=36, zorder=3)
        ax.annotate(r["name"], (r["cost"], y), fontsize=7, xytext=(4, 3),
                    textcoords="offset points")
    fr = sorted([r for r in rows if r["name"] in front], key=lambda r: r["cost"])
    ax.step([r["cost"] for r in fr], [max(r[rank], 1e-4) for r in fr], where="post",
            c="tab:green", lw=1.2, label="Pareto front")
    if rank == "x_noise":
        ax.axhline(1.0, c="tab:gray", ls=":", lw=1, label="a second draw (seed 2 vs 1)")
        ax.set_ylabel("largest error over its observable's realisation noise")
    else:
        for preset, ls in (("small", ":"), ("tiny", "-.")):
            if preset in noise:
                ax.axhline(noise[preset]["error"], c="tab:gray", ls=ls, lw=1,
                           label=f"realisation noise, {preset} (seed 2 vs 1)")
        ax.set_ylabel("error against the reference (largest of flow, vmax, gaps, agglomerates)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cost: loop time per simulated second, one core (s)")
    ax.set_title("valve, half a compressed cycle: o tiny, s small; red default")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="output folder")
    ap.add_argument("--jobs", type=int, default=max(1, min(2, os.cpu_count() or 1)),
                    help="runs at a time, one rank each (default: 2 or the core count)")
    ap.add_argument("--lmp", default=lmp.default_lmp(),
                    help="LAMMPS binary (default DMPVALVE_LMP, else lmp)")
    ap.add_argument("--only", nargs="+", help="run only these settings (and the reference)")
    ap.add_argument("--quick", action="store_true",
                    help=f"smoke test: {', '.join(QUICK)} for 0.02 s, {QUICK[0]} as reference")
    ap.add_argument("--repeats", type=int, default=1,
                    help="run every setting this many times; its cost is the fastest (default 1)")
    ap.add_argument("--reuse", action="store_true",
                    help="keep the results of settings whose folder has a finished log")
    return ap.parse_args(argv)


def stop_reason(tail):
    """The last ERROR line of a failed run's log tail (else its last line), without the
    source location LAMMPS appends, which names the build's folder on this machine."""
    lines = tail.strip().splitlines() or [""]
    errs = [ln for ln in lines if "ERROR" in ln]
    return re.sub(r"\s*\([^()]*\.(?:cpp|h):\d+\)\s*$", "", (errs or lines)[-1].strip())


def finished(folder):
    """A run folder from an earlier invocation holds a complete result: LAMMPS ended, and the
    dump's last frame is the run's last step (older decks could stop the dumps short)."""
    logf = os.path.join(folder, "log.lammps")
    dump = os.path.join(folder, "valve.dump")
    if not (os.path.isfile(logf) and os.path.isfile(dump)):
        return False
    text = open(logf, errors="replace").read()
    runs = lmp.parse_log(text)
    if "Total wall time" not in text or not runs:
        return False
    stamps = re.findall(r"ITEM: TIMESTEP\n(\d+)", open(dump).read())
    return bool(stamps) and int(stamps[-1]) == runs[-1]["steps"]


def main(argv=None):
    args = parse_args(argv)
    args.out = os.path.abspath(args.out)
    settings = SETTINGS
    args.time = RUN_TIME
    if args.quick:
        settings = [dict(s, role="reference" if s["name"] == QUICK[0] else s["role"])
                    for s in SETTINGS if s["name"] in QUICK]
        args.time = 0.02
    elif args.only:
        unknown = set(args.only) - {s["name"] for s in SETTINGS}
        if unknown:
            sys.exit(f"valve_speed_error: unknown settings {sorted(unknown)}; "
                     f"the settings are {[s['name'] for s in SETTINGS]}")
        settings = [s for s in SETTINGS if s["name"] in args.only or s["role"] == "reference"]
    for s in settings:
        scenes.ensure(s["preset"], s["seed"])
    jobs = [Job(s, args) for s in settings]
    # the longest first (steps x particles), so the two slots finish together; each repeat
    # (the same runs again, for their time alone) in the reverse order of the one before,
    # so that a slow spell of the machine falls on other settings each time
    order = sorted(jobs, key=lambda j: -(3.3 if j.s["preset"] == "small" else 1.0) / j.k["dt"])
    todo = [j for j in order if not (args.reuse and finished(j.folder))]
    repeats = {j.s["name"]: [] for j in jobs}
    for n in range(2, args.repeats + 1):
        order = order[::-1]
        for j in order:
            again = Job(j.s, args, repeat=n)
            repeats[j.s["name"]].append(again)
            if not (args.reuse and finished(again.folder)):
                todo.append(again)
    t0 = time.time()
    done, failed = run_all(todo, args.jobs)
    # a setting that loses stability is a result (the edge of the stable region), not a
    # failure of the benchmark: it is listed as unstable with the error that stopped it
    unstable = {}
    for j, tail in failed:
        unstable[j.s["name"]] = stop_reason(tail)
        log(f"--- {j.s['name']} stopped: {unstable[j.s['name']]}")
    log(f"[bench] all runs done in {time.time() - t0:.0f} s")
    jobs = [j for j in jobs if j.s["name"] not in unstable]
    if not any(j.s["role"] == "reference" for j in jobs):
        sys.exit(f"valve_speed_error: the reference run failed: {unstable}")

    results = [j.result() for j in jobs]
    for r in results:
        # the cost is the fastest of the repeats: what the setting costs when the machine
        # lets it run (its own work); the slowest beside it says how much the machine varied
        costs = [r["cost"]] + [lmp.read_log(os.path.join(j.folder, "log.lammps"))[-1]["loop"]
                               / r["series"]["time"][-1] for j in repeats[r["name"]]
                               if j.s["name"] not in unstable]
        r.update(cost=min(costs), cost_slowest=max(costs), repeats=len(costs))
    ref = next(r for r in results if r["role"] == "reference")
    # realisation noise per preset: a second sticky draw against the same setting's first
    noise = {}
    for r in results:
        if r["role"] == "noise":
            twin = next((q for q in results if q["preset"] == r["preset"] and q["seed"] == 1 and
                         q["role"] != "reference" and
                         all(q[k] == r[k] for k in ("density", "cfl", "c0", "skin"))), None)
            if twin:
                noise[r["preset"]] = dict(errors_against(r, ref, twin), twin=twin["name"])
    rows = []
    for j, r in zip(jobs, results):
        row = dict(r, **errors_against(r, ref))
        row["default"] = is_default(j.s, j.scene)
        row["x_noise"] = in_noise_units(row, noise[r["preset"]]) if r["preset"] in noise else None
        rows.append(row)
    # the second draws measure noise; they are not settings of their own. The front ranks
    # errors in units of that noise where every preset has its draw (see in_noise_units),
    # else the plain largest error (--quick, --only)
    scored = [r for r in rows if r["role"] not in ("reference", "noise")]
    rank = "x_noise" if all(r["x_noise"] is not None for r in scored) else "error"
    front = pareto(scored, rank)
    for r in rows:
        r["pareto"] = r["name"] in front
    os.makedirs(args.out, exist_ok=True)
    write_outputs(args.out, rows, front, unstable, noise, rank)

    # per preset: the default on the front or not, LAMMPS's own scheme (halfstep) against it,
    # and the speed-up at equal error: the cheapest setting of the preset whose error (as the
    # front ranks it) is at most the default's or the realisation noise's, whichever is larger
    kv = {"front_ranks": rank}
    for preset in ("tiny", "small"):
        dflt = next((r for r in scored if r["preset"] == preset and r["default"]), None)
        if not dflt:
            continue
        same = [r for r in scored if r["preset"] == preset]
        kv[f"default_on_front_{preset}"] = dflt["name"] in pareto(same, rank)
        kv[f"default_on_front_all_{preset}"] = dflt["pareto"]
        kv[f"default_{rank}_{preset}"] = dflt[rank]
        paper = next((r for r in same if r["role"] == "paper"), None)
        if paper:
            kv[f"paper_cost_over_default_{preset}"] = paper["cost"] / dflt["cost"]
            kv[f"paper_{rank}_{preset}"] = paper[rank]
        tol = max(dflt[rank], 1.0 if rank == "x_noise" else noise.get(preset, {}).get(rank, 0.0))
        best = min((r for r in same if r[rank] <= tol), key=lambda r: r["cost"])
        kv[f"speedup_equal_error_{preset}"] = dflt["cost"] / best["cost"]
        kv[f"speedup_equal_error_{preset}_by"] = best["name"]
    kv["unstable"] = ",".join(sorted(unstable)) or "none"
    for r in scored:
        kv[f"cost_{r['name']}"] = round(r["cost"], 2)
        kv[f"error_{r['name']}"] = round(r["error"], 4)
        if r["x_noise"] is not None:
            kv[f"x_noise_{r['name']}"] = round(r["x_noise"], 3)
    for preset, e in noise.items():
        kv[f"noise_{preset}"] = round(e["error"], 4)
    log(open(os.path.join(args.out, "speed_error.md")).read())
    log(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in kv.items()))


if __name__ == "__main__":
    main()
