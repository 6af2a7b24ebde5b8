"""Speed against error on the valve scene (inputs/valve.in).

Every setting runs the same short scene: the first half of a compressed contraction
cycle (period 0.6 s, run 0.3 s: section 1 squeezes, valve 1 closes, valve 2 opens), at
Table 1's force per wall particle (0.008 N per 1e-4 m of wall) and a strong stickiness
(eps = 1e-5 J in paper units, scaled to each preset as the sweep does, x (dx/1e-4)^2), so
all four observables move well beyond the noise. Each setting changes what trades accuracy
for speed:

  resolution dx    preset tiny (dx = 0.8 mm, 3,556 particles) or small (0.4 mm, 11,796)
  time step        dt as a multiple of the springs' step dt_sp = 1/sqrt(12 Kb_leaf/m)
  sound speed c0   -var c0 (10 m/s in the paper)
  sub-cycling      -var respa N: the springs take N sub-steps of dt/N (fix dmp/lsm, the
                   deck's default, every other force on the outer step; "-respa" in a
                   setting's name: LAMMPS's run_style respa, the sticky 4-2 forces on its
                   inner level with the springs)
  neighbour skin   -var skin (x h)

and is measured against the reference (small preset, Verlet, dt = dt_sp/2, c0 = 10 m/s):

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
respa rule, cfl, c0, skin; respa auto is Verlet at tiny and small, so there the default is
also the paper's scheme) is marked "default" (is_default), the paper's scheme (Verlet at the
springs' step) "paper".
A second sticky-particle draw (seed 2) of one setting per preset shows the realisation
noise: errors below it do not rank settings.

    /usr/bin/python3 -m bench.valve_speed_error --out results/bench-valve        # ~15 min, 2 cores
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


def setting(name, preset, dt_sp=1.0, respa=1, c0=None, skin=None, cfl=None, seed=1, role="",
            subcycle="lsm"):
    return dict(name=name, preset=preset, dt_sp=dt_sp, respa=respa, c0=c0, skin=skin, cfl=cfl,
                seed=seed, role=role, subcycle=subcycle)


# the shipped defaults, as inputs/valve.in declares them
_DECK = lmp.deck_defaults(VALVE_DECK)
DEFAULTS = dict(respa=_DECK["respa"], skin=float(_DECK["skin"]))


def default_cfl(scene):
    """The deck's acoustic factor for the scene's preset: its density rule's default step
    (-var density auto, -var cfl auto: geometry.rules.default_step)."""
    return rules.default_step(scene.preset, _DECK["density"], _DECK["cfl"])[1]

SETTINGS = [
    setting("ref", "small", dt_sp=0.5, role="reference"),
    setting("s-verlet", "small", role="paper"),
    setting("s-respa2", "small", dt_sp=2, respa=2),
    setting("s-respa4", "small", dt_sp=4, respa=4),
    setting("s-respa6", "small", dt_sp=6, respa=6),
    setting("s-respa4-respa", "small", dt_sp=4, respa=4, subcycle="respa"),
    setting("s-respa4-seed2", "small", dt_sp=4, respa=4, seed=2, role="noise"),
    setting("s-respa4-skin0.1", "small", dt_sp=4, respa=4, skin=0.1),
    setting("s-respa10-c0_5", "small", dt_sp=10, respa=10, c0=5),
    setting("t-verlet", "tiny", role="paper"),
    setting("t-verlet-seed2", "tiny", seed=2, role="noise"),
    setting("t-verlet-dt0.5", "tiny", dt_sp=0.5),
    setting("t-verlet-c0_20", "tiny", c0=20),
    setting("t-respa2", "tiny", dt_sp=2, respa=2),
    setting("t-respa4", "tiny", dt_sp=4, respa=4),
    setting("t-respa6", "tiny", dt_sp=6, respa=6),
    setting("t-respa4-skin0.1", "tiny", dt_sp=4, respa=4, skin=0.1),
    setting("t-respa4-skin0.4", "tiny", dt_sp=4, respa=4, skin=0.4),
    setting("t-respa3-c0_20", "tiny", dt_sp=3, respa=3, c0=20),
    setting("t-respa10-c0_5", "tiny", dt_sp=10, respa=10, c0=5),
    setting("t-respa10-cfl0.2", "tiny", dt_sp=10, respa=10, cfl=0.2),
]
QUICK = ["t-verlet", "t-respa4", "t-respa6"]


def log(msg=""):
    print(msg, flush=True)


def is_default(s, scene):
    """Whether a setting is what inputs/valve.in runs when told nothing: its springs'
    sub-steps by the deck's rule (respa auto: 1 at tiny and small, where the default is then
    also the paper's scheme, Verlet at the smaller of the springs' and the acoustic step)."""
    n = scene.step(respa=DEFAULTS["respa"], cfl=default_cfl(scene))["respa"]
    return (s["respa"] == n and s["dt_sp"] == n and s["seed"] == 1 and s["subcycle"] == "lsm"
            and not (s["c0"] or s["cfl"] or s["skin"]) and s["role"] != "reference")


def knobs(s, scene):
    """What a setting runs with: its own c0, cfl and skin or the deck's, and the step the
    deck's rule gives for dt_sp springs' steps (geometry.rules; dt_sp too)."""
    c0, cfl = s["c0"] or scene.value("c0"), s["cfl"] or default_cfl(scene)
    st = scene.step(respa=s["dt_sp"], cfl=cfl, c0=c0)
    return dict(dt=st["dt"], dt_sp=st["dt_sp"], c0=c0, cfl=cfl,
                skin=s["skin"] or DEFAULTS["skin"])


class Job:
    """One setting: its folder, its lmp command line, its process."""

    def __init__(self, s, args):
        self.s = s
        self.geom = scenes.scene_folder(s["preset"], s["seed"])
        self.folder = os.path.join(args.out, "runs", s["name"])
        self.proc = None
        self.t0 = None
        self.args = args

    def start(self):
        os.makedirs(self.folder, exist_ok=True)
        scene = scenes.load(self.geom)
        s, k = self.s, knobs(self.s, scene)
        deck = os.path.join(self.folder, "valve.in")
        shutil.copyfile(VALVE_DECK, deck)
        v = dict(geom=self.geom, preset=s["preset"], seed=s["seed"],
                 time=self.args.time, period=PERIOD, F=scene.F_table1,
                 eps=EPS_PAPER * scene.eps_scale, out=self.folder, nframes=2,
                 dt=repr(k["dt"]), respa=s["respa"], c0=k["c0"], cfl=k["cfl"], skin=k["skin"],
                 subcycle=s["subcycle"], overwrite="yes")    # runs/NAME: this bench's own
        self.t0 = time.time()
        self.proc = lmp.start(deck, v, lmp=self.args.lmp, screen="none",
                              log=os.path.join(self.folder, "log.lammps"))

    def result(self):
        """Observables and cost of a finished run."""
        runs = lmp.read_log(os.path.join(self.folder, "log.lammps"))
        loop = runs[-1]
        series = read_series(self.folder)
        scene = scenes.load(self.geom)
        dt = read_run_record(self.folder)["dt"]
        rows, _, _, _ = agglomerates.analyse(
            os.path.join(self.folder, "valve.dump"),
            **agglomerates.scene_options(scene, regions=False), dt=dt, quiet=True)
        t = series["time"]
        # the agglomerates are compared at the end of the run, the same time for every setting
        if abs(rows[-1]["time"] - loop["steps"] * dt) > 0.5 * dt:
            raise RuntimeError(f"{self.s['name']}: the last frame is at t = {rows[-1]['time']:.6g} s, "
                               f"not at the run's end {loop['steps'] * dt:.6g} s: rerun it with this "
                               "inputs/valve.in (it dumps the last step)")
        return dict(self.s, atoms=loop["atoms"], steps=loop["steps"], loop=loop["loop"],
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
            log(f"[bench] start {j.s['name']} ({j.s['preset']}, respa {j.s['respa']})")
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
                log(f"[bench] FAILED {j.s['name']} (rc {rc}): {tail.strip().splitlines()[-1:]}")
            else:
                done.append(j)
                log(f"[bench] done {j.s['name']} in {time.time() - j.t0:.0f} s "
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


def pareto(rows):
    """Names of the rows that no other row beats in both cost and error."""
    front = []
    for a in rows:
        beaten = any(b["cost"] <= a["cost"] and b["error"] <= a["error"] and
                     (b["cost"] < a["cost"] or b["error"] < a["error"]) for b in rows)
        if not beaten:
            front.append(a["name"])
    return front


COLS = ["name", "preset", "role", "default", "respa", "dt_sp", "c0", "cfl", "skin", "atoms", "steps",
        "cost", "mean_flow", "vmax", "agg", "e_flow", "e_vmax", "e_gap", "e_agg", "error",
        "error_mech",
        "pareto", "pct_pair", "pct_bond", "pct_modify", "neigh_builds", "n_outside"]


def fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def write_outputs(out, rows, front, unstable, noise):
    with open(os.path.join(out, "speed_error.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLS)
        for r in rows:
            w.writerow([fmt(r.get(c)) for c in COLS])
    md = ["| setting | preset | respa | dt/dt_sp | c0 | cfl | skin/h | s per sim-s (1 core) | "
          "e_flow | e_vmax | e_gap | e_agg | error | front |", "|" + "---|" * 14]
    for r in sorted(rows, key=lambda r: r["cost"]):
        md.append("| " + " | ".join([
            r["name"] + "".join(f" ({t})" for t in (r["role"], "default" if r["default"] else "")
                                if t), r["preset"], str(r["respa"]),
            fmt(r["dt_eff"]), fmt(r["c0_eff"]), fmt(r["cfl_eff"]), fmt(r["skin_eff"]),
            f"{r['cost']:.1f}", f"{r['e_flow']:.3f}", f"{r['e_vmax']:.3f}", f"{r['e_gap']:.3f}",
            f"{r['e_agg']:.3f}", f"{r['error']:.3f}", "yes" if r["pareto"] else ""]) + " |")
    for preset, e in noise.items():
        md.append(f"| noise, {preset}: seed 2 against {e['twin']} | {preset} |" + " |" * 6 +
                  "".join(f" {e[k]:.3f} |" for k in ("e_flow", "e_vmax", "e_gap", "e_agg", "error")) + " |")
    for name, why in unstable.items():
        md.append(f"| {name} | unstable: {why} |" + " |" * 12)
    with open(os.path.join(out, "speed_error.md"), "w") as fh:
        fh.write("\n".join(md) + "\n")
    plot(os.path.join(out, "speed_error.png"), rows, front, noise)


def plot(path, rows, front, noise):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    marks = {"tiny": "o", "small": "s"}
    for r in rows:
        if r["role"] == "reference":
            continue
        colour = "tab:red" if r["default"] else {"paper": "tab:blue",
                                                  "noise": "tab:gray"}.get(r["role"], "k")
        ax.scatter(r["cost"], max(r["error"], 1e-4), marker=marks[r["preset"]], c=colour, s=36,
                   zorder=3)
        ax.annotate(r["name"], (r["cost"], max(r["error"], 1e-4)), fontsize=7,
                    xytext=(4, 3), textcoords="offset points")
    fr = sorted([r for r in rows if r["name"] in front and r["role"] != "reference"],
                key=lambda r: r["cost"])
    ax.step([r["cost"] for r in fr], [max(r["error"], 1e-4) for r in fr], where="post",
            c="tab:green", lw=1.2, label="Pareto front")
    for preset, ls in (("small", ":"), ("tiny", "-.")):
        if preset in noise:
            ax.axhline(noise[preset]["error"], c="tab:gray", ls=ls, lw=1,
                       label=f"realisation noise, {preset} (seed 2 vs 1)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cost: loop time per simulated second, one core (s)")
    ax.set_ylabel("error against the reference (largest of flow, vmax, gaps, agglomerates)")
    ax.set_title("valve, half a compressed cycle: o tiny, s small; red default, blue paper scheme")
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
                    help=f"smoke test: {', '.join(QUICK)} for 0.02 s, t-verlet as reference")
    ap.add_argument("--reuse", action="store_true",
                    help="keep the results of settings whose folder has a finished log")
    return ap.parse_args(argv)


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
        settings = [dict(s, role="reference" if s["name"] == "t-verlet" else s["role"])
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
    todo = [j for j in jobs if not (args.reuse and finished(j.folder))]
    # the longest first, so the two slots finish together
    todo.sort(key=lambda j: -(3.3 if j.s["preset"] == "small" else 1.0) / j.s["dt_sp"] * (
        1.0 if j.s["respa"] == 1 else 0.6))
    t0 = time.time()
    done, failed = run_all(todo, args.jobs)
    # a setting that loses stability is a result (the edge of the stable region), not a
    # failure of the benchmark: it is listed as unstable with the error that stopped it
    unstable = {}
    for j, tail in failed:
        errs = [ln for ln in tail.splitlines() if "ERROR" in ln]
        unstable[j.s["name"]] = errs[-1].strip() if errs else tail.strip().splitlines()[-1]
        log(f"--- {j.s['name']} stopped: {unstable[j.s['name']]}")
    log(f"[bench] all runs done in {time.time() - t0:.0f} s")
    jobs = [j for j in jobs if j.s["name"] not in unstable]
    if not any(j.s["role"] == "reference" for j in jobs):
        sys.exit(f"valve_speed_error: the reference run failed: {unstable}")

    results = [j.result() for j in jobs]
    ref = next(r for r in results if r["role"] == "reference")
    # realisation noise per preset: a second sticky draw against the same setting's first
    noise = {}
    for r in results:
        if r["role"] == "noise":
            twin = next((q for q in results if q["preset"] == r["preset"] and q["seed"] == 1 and
                         q["respa"] == r["respa"] and q["dt_sp"] == r["dt_sp"] and
                         q["c0"] == r["c0"] and q["skin"] == r["skin"]), None)
            if twin:
                noise[r["preset"]] = dict(errors_against(r, ref, twin), twin=twin["name"])
    rows = []
    for r in results:
        scene = scenes.load(scenes.scene_folder(r["preset"], r["seed"]))
        row = dict(r, **errors_against(r, ref))
        k = knobs(r, scene)
        row.update(default=is_default(r, scene), dt_eff=k["dt"] / k["dt_sp"], c0_eff=k["c0"],
                   cfl_eff=k["dt"] * k["c0"] / scene.value("h"), skin_eff=k["skin"])
        rows.append(row)
    # the second draws measure noise; they are not settings of their own
    scored = [r for r in rows if r["role"] not in ("reference", "noise")]
    front = pareto(scored)
    for r in rows:
        r["pareto"] = r["name"] in front
    os.makedirs(args.out, exist_ok=True)
    write_outputs(args.out, rows, front, unstable, noise)

    # speed-up at equal error, per preset, over the paper's scheme (Verlet at the springs'
    # step): the shipped default's, and the cheapest setting's of that preset at least as
    # accurate as the paper's scheme or within the realisation noise of it; once over all four
    # observables, once over the valve mechanics alone (flow, vmax, gaps)
    kv = {}
    for preset in ("tiny", "small"):
        paper = next((r for r in scored if r["preset"] == preset and r["role"] == "paper"), None)
        dflt = next((r for r in scored if r["preset"] == preset and r["default"]), None)
        if not (paper and dflt):
            continue
        same = [r for r in scored if r["preset"] == preset]
        kv[f"default_on_front_{preset}"] = dflt["name"] in pareto(same)
        kv[f"default_on_front_all_{preset}"] = dflt["pareto"]
        kv[f"default_speedup_{preset}"] = paper["cost"] / dflt["cost"]
        kv[f"default_error_{preset}"] = dflt["error"]
        kv[f"paper_error_{preset}"] = paper["error"]
        for tag, key in (("", "error"), ("_mech", "error_mech")):
            tol = max(paper[key], noise.get(preset, {}).get(key, 0.0))
            best = min((r for r in same if r[key] <= tol), key=lambda r: r["cost"])
            kv[f"speedup_equal_error{tag}_{preset}"] = paper["cost"] / best["cost"]
            kv[f"speedup_equal_error{tag}_{preset}_by"] = best["name"]
    kv["unstable"] = ",".join(sorted(unstable)) or "none"
    for r in scored:
        kv[f"cost_{r['name']}"] = round(r["cost"], 2)
        kv[f"error_{r['name']}"] = round(r["error"], 4)
    for preset, e in noise.items():
        kv[f"noise_{preset}"] = round(e["error"], 4)
    log(open(os.path.join(args.out, "speed_error.md")).read())
    log(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in kv.items()))


if __name__ == "__main__":
    main()
