"""Table 1's damping read both ways: the valve cycle by cycle under each reading (doc/scaling.md,
"The damping read two ways").

  /usr/bin/python3 -m bench.valve_damping [--preset small] [--cases viscous mixed bond]
        [--F-calib viscous=0.2 ...] [--time 15] [--piece 3] [--nframes-per-s 10]
        [--np 1] [--jobs 2] [--out results/damping-PRESET]
        [--save bench/results/valve/damping-PRESET] [--from-saved]

A case is a reading of k_v (viscous: fix viscous on every LSM particle; bond: a dashpot on
every spring, bond_style dmp/spring; mixed: dashpots on the leaflets, fix viscous on the
flexible walls, which stand for the tissue around the vein) at its own F_calib (default the
deck's F_calib auto, the field-speed calibration of the leaflets' reading; before 24 Dec 2026 the
scene's). Each case runs inputs/valve.in over --time in restartable pieces of --piece s
(analysis.valve_job: a stopped study resumes where it was, even on another day), --jobs
cases at a time, with eps = 1e-6 J, --nframes-per-s frames and 100 rows per simulated second.
From each run, analysis.valve_cycles gives the per-cycle table (backflow, net flow of each
half, each valve's closest gap in its half, its closing delay, the sections' recoil, the
particle and field speeds). Every finished piece's series (valve_thermo.txt, valve_run.txt,
valve_frames.csv, valve_cycles.csv: small text files) is copied into --save/CASE, and
--from-saved redoes the table from --save alone, without the runs. Writes SAVE/cycles.csv and
SAVE/cycles.md.
"""
import argparse
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

from analysis import valve_cycles
from analysis.cli import pair_option, write_rows
from analysis.run_record import read_run_record
from dmpvalve.paths import ROOT
from geometry import scene as scenes

# Table 1's "max velocity in the valve", read from the paper's velocity field (Figure 3)
FIELD_SPEED_PAPER = 0.04
# the speed grows as F^0.94 at small (doc/scaling.md, "Force and leaflet damping over a full
# cycle": 0.047, 0.096, 0.184 m/s at F_calib 0.2, 0.5, 1)
SPEED_EXPONENT = 0.94
READINGS = {"viscous": {"damping_leaf": "viscous", "damping_flex": "viscous"},
            "bond": {"damping_leaf": "bond", "damping_flex": "bond"},
            "mixed": {"damping_leaf": "bond", "damping_flex": "viscous"}}
SERIES = ("valve_thermo.txt", "valve_run.txt", valve_cycles.FRAMES)


def log(msg):
    print(f"[bench.valve_damping {time.strftime('%H:%M:%S')}] {msg}", flush=True)


def case_variables(args, case):
    F_calib = args.F_calib.get(case, "auto")
    v = dict(READINGS[case], preset=args.preset, seed=str(args.seed), eps="1e-6",
             F_calib=str(F_calib), nframes=str(int(round(args.nframes_per_s * args.time))),
             nrows=str(int(round(100 * args.time))))
    return v, F_calib


def run_case(args, case):
    """analysis.valve_job for one case (resumes a stopped one); returns its exit code."""
    variables, F_calib = case_variables(args, case)
    out = os.path.join(args.out, case)
    log(f"{case}: F_calib {F_calib}, 0..{args.time:g} s in pieces of {args.piece:g} s -> {out}")
    cmd = [sys.executable, "-m", "analysis.valve_job", "--out", out, "--time", repr(args.time),
           "--piece", repr(args.piece), "--np", str(args.np), "--no-analysis", "--quiet"]
    cmd += sum((["--var", f"{k}={v}"] for k, v in variables.items()), [])
    return subprocess.run(cmd, cwd=ROOT).returncode


def save_case(run, dest):
    """The run's series into dest, the run record's scene folder made relative to the
    checkout (a record names the folder as the deck saw it)."""
    os.makedirs(dest, exist_ok=True)
    for name in SERIES:
        with open(os.path.join(run, name)) as fh:
            text = fh.read()
        if name == "valve_run.txt":
            text = re.sub(r"(?m)^geom .*?(build/valve/\S+)$", r"geom \1", text)
        with open(os.path.join(dest, name), "w") as fh:
            fh.write(text)


def calibration(folder, target=FIELD_SPEED_PAPER, exponent=SPEED_EXPONENT):
    """F_calib that gives the field speed `target` (m/s), from a run at another force: its
    largest field speed (valve_frames.csv) and F over Table 1's (its record and scene),
    scaled by speed ~ F^exponent. Returns (F_calib of the run, its field speed, at time,
    F_calib for the target)."""
    rec = read_run_record(folder)
    scene = valve_cycles.run_scene_or_default(rec, folder)
    fr = valve_cycles.frames(folder, scene, float(rec["dt"]))
    k = int(fr["field_speed"].argmax())
    F_calib = float(rec["F"]) / scene.F_table1
    fs = float(fr["field_speed"][k])
    return F_calib, fs, float(fr["time"][k]), F_calib * (target / fs) ** (1.0 / exponent)


def table(args):
    rows = []
    for case in args.cases:
        folder = os.path.join(args.save, case)
        for r in valve_cycles.cycles(folder):
            r["run"] = case
            rows.append(r)
    write_rows(os.path.join(args.save, "cycles.csv"), rows)
    md = valve_cycles.markdown(rows)
    with open(os.path.join(args.save, "cycles.md"), "w") as fh:
        fh.write(f"# {args.preset}: the valve cycle by cycle under each reading of k_v\n\n"
                 f"`/usr/bin/python3 -m bench.valve_damping --preset {args.preset} --cases "
                 f"{' '.join(args.cases)} --from-saved`\n\n{md}\n")
    return md


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="small", choices=["tiny", "small", "medium", "paper"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cases", nargs="+", default=["viscous", "mixed", "bond"],
                    choices=list(READINGS))
    ap.add_argument("--F-calib", type=pair_option("--F-calib", "CASE=F_CALIB"), nargs="+",
                    default=[], help="a case's F over Table 1's [the deck's F_calib auto: the "
                         "field-speed calibration of its leaflets' reading]")
    ap.add_argument("--time", type=float, default=15.0)
    ap.add_argument("--piece", type=float, default=3.0)
    ap.add_argument("--nframes-per-s", type=float, default=10.0)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", help="run folders [results/damping-PRESET]")
    ap.add_argument("--save", help="series folders [bench/results/valve/damping-PRESET]")
    ap.add_argument("--from-saved", action="store_true", help="the table from --save alone")
    ap.add_argument("--calibrate", nargs="+", metavar="FOLDER",
                    help="only print, for each run folder (or saved series), the F_calib that "
                         f"gives a field speed of {FIELD_SPEED_PAPER:g} m/s")
    a = ap.parse_args(argv)
    a.out = a.out or os.path.join(ROOT, "results", f"damping-{a.preset}")
    a.save = a.save or os.path.join(ROOT, "bench", "results", "valve", f"damping-{a.preset}")
    try:
        a.F_calib = {k: float(v) for k, v in a.F_calib}
    except ValueError:
        ap.error("--F-calib takes CASE=NUMBER")
    bad = set(a.F_calib) - set(a.cases)
    if bad:
        ap.error(f"--F-calib names {sorted(bad)}, which are not among --cases {a.cases}")
    return a


def main(argv=None):
    args = parse_args(argv)
    if args.calibrate:
        print("| run | F_calib | largest field speed (m/s) | at (s) | F_calib for "
              f"{FIELD_SPEED_PAPER:g} m/s |\n|---|---|---|---|---|")
        for folder in args.calibrate:
            F_calib, fs, t, new = calibration(folder)
            print(f"| {folder} | {F_calib:.3g} | {fs:.4g} | {t:.3g} | {new:.3g} |")
        return
    if not args.from_saved:
        # the scene made once here, before the cases' runs could each start generating it
        scenes.ensure(args.preset, seed=args.seed, quiet=True)
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            codes = dict(zip(args.cases, pool.map(lambda c: run_case(args, c), args.cases)))
        for case, rc in codes.items():
            run = os.path.join(args.out, case)
            if os.path.isfile(os.path.join(run, "valve_thermo.txt")):
                valve_cycles.cycles(run)                 # writes valve_frames.csv
                save_case(run, os.path.join(args.save, case))
            if rc:
                log(f"{case}: analysis.valve_job exited {rc} (3: stopped for the wall time; "
                    f"run the same command again to go on)")
    try:
        print(table(args))
    except (ValueError, OSError) as e:
        sys.exit(f"bench.valve_damping: {e}")


if __name__ == "__main__":
    main()
