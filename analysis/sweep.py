"""The eps sweep: inputs/valve.in once per stickiness eps, resumable, in parallel or under MPI.

  /usr/bin/python3 -m analysis.sweep --out results/sweep [--preset tiny] [--eps 1e-8 1e-7 ...]
                                     [--time 6] [--jobs 2] [--np 1] [--var NAME=VALUE ...]

Each eps runs in its own folder ``OUT/eps_<eps>/`` (the paper-equivalent eps, below), from a
copy of inputs/valve.in made there when the run starts (LAMMPS reads its input lazily, so
editing the deck during a sweep cannot reach a running job), with the deck's usual outputs (valve.dump, valve_sph.dump, valve_thermo.txt, log.lammps), then its
agglomerate series (``valve_agglomerates.csv``, analysis.agglomerates with the scene's
valve.json). A run that finished is recorded in its ``done.json`` (parameters, wall time,
steps) and skipped when the sweep is started again with the same parameters, so a sweep that
was stopped continues where it was; a finished run with other parameters is never
overwritten (the driver stops and names the folder). A run whose lmp fails leaves
``failed.json`` with the exit code and the log's tail, the other runs go on, and the driver
exits 1 at the end. ``OUT/sweep.json`` lists the runs for ``analysis.sweep_report``, which
the driver calls last (``--no-report`` skips it).

**Kept outputs** (``--keep KEEP``, what ``make sweep`` commits under bench/results/sweep/).
Each run that finishes has its small outputs copied to ``KEEP/eps_<eps>/``
(analysis.sweep_keep: series, run record, done.json, the figures' three frames; not the
dumps), and the report is made from KEEP. A run that KEEP holds with the same parameters is
finished even where OUT is empty (a fresh machine, a clone): the sweep resumes from what is
committed. A run cut off part-way starts again from its beginning (at ``small``, up to one
run's 35 min on one core): its dumps, 100 MB, are not committed, and a restart file would
need them to make the run's figures.

**eps at another resolution** (``--eps-scale``, default ``mass``). The paper's eps (J per m)
belongs to its dx = 1e-4 m. The deck's particle mass rho0 dx^2 and fluid-solid Krep already
scale with (dx / 1e-4)^2 (geometry/rules.py), so the kinetic energy that breaks a pair and
the well depth eps keep their ratio when eps scales the same way: the run gets eps_run =
eps x the scene's eps_scale, (dx / 1e-4)^2, and the folders, tables and figures keep the
paper-equivalent eps. ``--eps-scale none`` passes eps as it is.

**Progress** every ``--progress`` seconds: runs done, each running run's simulated time (the
last row of its valve_thermo.txt) and an estimated time left from the rates measured so far.
"""
import argparse
import os
import shutil
import sys
import time

from analysis import valve_plots
from dmpvalve.paths import ROOT, VALVE_DECK
from dmpvalve import lmp
from analysis import run_check, sweep_keep
from analysis.cli import UserError, positive, var_option
from analysis.valve_job import read_json, write_json_atomic
from analysis.run_record import scene_default
from geometry import rules
from geometry import scene as scenes
from geometry.params import GeometryError

DEFAULT_EPS = (1e-16, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 2e-5)


class SweepError(RuntimeError):
    """A sweep that cannot go on; the message names the cause and the fix."""


def eps_label(eps):
    return f"eps_{eps:.3g}".replace("+", "")


def run_step(args):
    """The fluid's step the runs take: {density, cfl} from -var density and -var cfl or, where
    not given, the deck's defaults for the preset (geometry.rules.default_step); cfl None
    with -var dt."""
    deck, given = lmp.deck_defaults(VALVE_DECK), dict(args.var)
    density, cfl = rules.default_step(args.preset, given.get("density", deck["density"]),
                                      given.get("cfl", deck["cfl"]))
    return {"density": density, "cfl": None if "dt" in given else cfl}


def run_parameters(args, scene):
    """What decides a run's result: compared with done.json to skip or refuse a folder."""
    return {"preset": args.preset, "seed": args.seed, "time": args.time,
            "period": args.period, "nframes": args.nframes, "eps_scale": args.eps_scale,
            "dx": scene.dx, "np": args.np, "vars": dict(args.var), "step": run_step(args)}


def eps_for_run(eps, how, scene):
    """The eps a run gets for the paper-equivalent eps: scaled to the scene's dx (mass) or
    as it is (none)."""
    return eps * scene.eps_scale if how == "mass" else eps


def eps_wall_option(text):
    """--eps-wall: 'none' (no sticky-leaflet attraction, the paper's model), 'same' (the
    run's own eps, the in-vitro contrast) or a paper-equivalent strength in J per m."""
    if text in ("none", "same"):
        return text
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--eps-wall {text!r} is not 'none', 'same' or a strength in J per m") from None
    if not value > 0.0:
        raise argparse.ArgumentTypeError(
            f"--eps-wall {text!r} must be > 0 (or 'none' for no attraction to the leaflets)")
    return value


def eps_wall_for_run(option, eps_run, how, scene):
    """The deck's eps_wall for a run: None (the deck's default, 0), the run's eps, or the
    paper-equivalent value scaled as eps is."""
    if option == "none":
        return None
    return eps_run if option == "same" else eps_for_run(option, how, scene)


class Run:
    """One eps of the sweep: its folder, command and state."""

    def __init__(self, eps, args, geom, params, scene):
        self.eps = eps
        self.scene = scene
        self.eps_run = eps_for_run(eps, args.eps_scale, scene)
        self.folder = os.path.join(args.out, eps_label(eps))
        self.params = dict(params, eps=eps, eps_run=self.eps_run)
        self.eps_wall_run = eps_wall_for_run(args.eps_wall, self.eps_run, args.eps_scale, scene)
        if self.eps_wall_run is not None:      # absent for the paper's model: as before
            self.params.update(eps_wall=args.eps_wall, eps_wall_run=self.eps_wall_run)
        self.time = args.time
        self.proc = None
        self.t_start = None
        self.wall = None
        self.log = os.path.join(self.folder, "log.lammps")
        # the deck is copied into the run folder when the run starts: LAMMPS reads its input
        # lazily, so an edit of inputs/valve.in during a long sweep would otherwise reach the
        # runs mid-way; the copy also records the deck each result came from
        self.deck = os.path.join(self.folder, "valve.in")
        self.kept = os.path.join(args.keep, eps_label(eps)) if args.keep else None
        variables = dict(geom=geom, preset=args.preset, seed=args.seed, eps=repr(self.eps_run),
                         time=repr(args.time), period=repr(args.period), nframes=args.nframes,
                         out=self.folder, overwrite="yes")
        # overwrite yes: the folder is the sweep's, and start() clears it before each attempt
        if self.eps_wall_run is not None:
            variables["eps_wall"] = repr(self.eps_wall_run)
        variables.update(dict(args.var))    # the last --var of a name wins
        self.variables = variables
        self.cmd = lmp.command(self.deck, variables, nprocs=args.np, lmp=args.lmp,
                               log=self.log, screen="none", mpirun=args.mpirun)

    # --- state on disk -------------------------------------------------------------
    def done_file(self):
        return os.path.join(self.folder, "done.json")

    def finished(self):
        """True when the run folder's done.json, or the kept one's, holds the same
        parameters (a run finished here and not kept yet is kept now); SweepError when one
        holds others."""
        here = self.done_params(self.done_file())
        kept = self.done_params(os.path.join(self.kept, "done.json")) if self.kept else None
        if here is None and kept is None:
            return False
        if here is not None and self.kept and kept is None:
            sweep_keep.keep_run(self.folder, self.kept, self.scene, float(here["summary"]["dt"]))
        self.wall = (here or kept).get("wall_s")
        return True

    def done_params(self, path):
        """done.json at path (None where absent), refused unless of this run's parameters."""
        if not os.path.isfile(path):
            return None
        try:
            done = read_json(path)
        except ValueError as exc:
            raise SweepError(f"{path} is unreadable ({exc}): remove it to run eps={self.eps:g} "
                             "again (its folder is then cleared)") from None
        there = sweep_keep.with_step(done.get("params", {}), os.path.dirname(path))
        if there.get("step") != self.params["step"] and there.get("step") is not None:
            s, h = there["step"], self.params["step"]
            raise SweepError(
                f"{os.path.dirname(path)} holds a run at density {s['density']}, cfl "
                f"{s['cfl']}; this sweep runs density {h['density']}, cfl {h['cfl']} (given, "
                f"or the deck's default for preset {self.params['preset']}): give it another "
                f"--out and --keep, or --var density={s['density']} --var cfl={s['cfl']} to "
                f"go on with that run's step")
        if there != sweep_keep.with_step(self.params):
            raise SweepError(
                f"{os.path.dirname(path)} holds a finished run with other parameters "
                f"({done.get('params')} instead of {self.params}); give another --out "
                f"(or --keep) or move that folder away: the sweep does not overwrite "
                f"finished runs")
        return done

    def simulated(self):
        """Simulated time reached: the last row of valve_thermo.txt (0 before the first)."""
        path = os.path.join(self.folder, "valve_thermo.txt")
        try:
            with open(path, "rb") as fh:
                fh.seek(0, os.SEEK_END)
                fh.seek(max(0, fh.tell() - 400))
                lines = fh.read().decode(errors="replace").splitlines()
            rows = [ln for ln in lines if ln.strip() and not ln.startswith("#")]
            return float(rows[-1].split()[0]) if rows else 0.0
        except (OSError, ValueError, IndexError):
            return 0.0

    # --- running ---------------------------------------------------------------------
    def clear(self):
        """Removes what an earlier, unfinished attempt left (a run without done.json), the
        sweep's own marks (command.txt, the deck's copy) last: a kill part-way leaves files
        of that one attempt, still marked as the sweep's, and the next attempt writes into an
        empty folder, so that no folder holds two attempts' files."""
        if not os.path.isdir(self.folder):
            return
        names = sorted(os.listdir(self.folder), key=lambda n: n in ("command.txt", "valve.in"))
        for name in names:
            path = os.path.join(self.folder, name)
            if os.path.isfile(path) or os.path.islink(path):
                os.remove(path)

    def start(self):
        self.clear()
        os.makedirs(self.folder, exist_ok=True)
        shutil.copyfile(VALVE_DECK, self.deck)
        with open(os.path.join(self.folder, "command.txt"), "w") as fh:
            fh.write(" ".join(self.cmd) + "\n")
        self.t_start = time.time()
        self.proc = lmp.launch(self.cmd, cwd=ROOT)

    def poll(self):
        """None while running; else True (finished and analysed) or False (failed)."""
        rc = self.proc.poll()
        if rc is None:
            return None
        self.wall = time.time() - self.t_start
        err = self.proc.stderr.read() if self.proc.stderr else ""
        summary = self.summary_line()
        problems = self.gaps(summary) if rc == 0 and summary is not None else []
        if rc != 0 or summary is None or problems:
            write_json_atomic(os.path.join(self.folder, "failed.json"),
                              {"rc": rc, "command": self.cmd, "stderr": err[-4000:],
                               "problems": problems, "log_tail": lmp.log_tail(self.log)})
            return False
        self.analyse(summary)
        # the one write that makes the run finished: after the check and the analysis
        write_json_atomic(self.done_file(), {"params": self.params, "wall_s": self.wall,
                                             "summary": summary, "command": self.cmd})
        if self.kept:
            sweep_keep.keep_run(self.folder, self.kept, self.scene, float(summary["dt"]))
        return True

    def gaps(self, summary):
        """What run_check finds wrong with the run's rows and frames ([] when whole)."""
        return run_check.check(self.folder, int(summary["steps"]), float(summary["dt"]),
                               self.variables, self.deck)

    def summary_line(self):
        """The deck's last line 'VALVE key=value ...' as a dict, None when missing."""
        if not os.path.isfile(self.log):
            return None
        with open(self.log, errors="replace") as fh:
            return lmp.summary(fh.read(), "VALVE")

    def analyse(self, summary):
        """Agglomerate series of the run's dump, with the scene's near-leaflet regions: what
        analysis.valve_plots writes for any valve run (valve_agglomerates.csv/.png,
        valve_sizes_all.csv)."""
        valve_plots.agglomerate_figures(self.folder, {"dt": float(summary["dt"]),
                                                      "eps": self.eps_run}, self.scene)


def hms(seconds):
    seconds = int(max(0, seconds))
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


def progress_line(runs, pending, running, t0):
    """'[sweep] 3/8 done | eps=1e-08 62% ... | elapsed | left ~' with a rate-based estimate."""
    done = [r for r in runs if r.wall is not None and r not in running]
    parts = []
    rates = [r.wall / r.time for r in done if r.wall]
    for r in running:
        sim = r.simulated()
        el = time.time() - r.t_start
        if sim > 0:
            rates.append(el / sim)
        parts.append(f"eps={r.eps:.0e} {100 * sim / r.time:3.0f}%")
    rate = sum(rates) / len(rates) if rates else None
    left = "?"
    if rate:
        work = sum(max(0.0, r.time - r.simulated()) for r in running) + \
            sum(r.time for r in pending)
        slots = max(1, len(running))
        left = "~" + hms(rate * work / slots)
    return (f"[sweep] {len(done)}/{len(runs)} done | " + " ".join(parts) +
            f" | elapsed {hms(time.time() - t0)} | left {left}")


def check_folders(args):
    """Refuses, before any run, a sweep whose runs would write over outputs they did not
    write: two eps that share a folder name (eps_label keeps 3 digits), an --out that is a
    folder of another kind (a run's or a scene's), and a run folder holding outputs of a run
    no sweep started (a valve_run.txt without the sweep's command.txt)."""
    for marker, what in (("valve_run.txt", "a valve run folder"), ("valve.json", "a scene folder")):
        if os.path.isfile(os.path.join(args.out, marker)):
            raise SweepError(f"--out {args.out} is {what} (its {marker}), not a sweep folder; "
                             f"give a folder of its own for the sweep")
    by_label = {}
    for e in args.eps:
        by_label.setdefault(eps_label(e), []).append(e)
    for label, same in by_label.items():
        if len(same) > 1:
            raise SweepError(f"--eps {' and '.join(f'{e:g}' for e in same)} would share the run "
                             f"folder {os.path.join(args.out, label)} (folder names keep 3 "
                             f"digits of eps): give eps values that differ in those")
    for label in by_label:
        folder = os.path.join(args.out, label)
        if os.path.isfile(os.path.join(folder, "valve_run.txt")) and \
                not os.path.isfile(os.path.join(folder, "command.txt")):
            raise SweepError(f"{folder} holds the outputs of a run this sweep did not start "
                             f"(a valve_run.txt, no command.txt): move it away or give another "
                             f"--out; the sweep does not write over them")


def run_sweep(args):
    geom = args.geom or scenes.scene_folder(args.preset, args.seed)
    # generated once before any run starts (parallel runs would race for it)
    try:
        scene = scenes.ensure(args.preset, args.seed, geom, quiet=args.quiet)
    except (GeometryError, scenes.SceneError) as e:
        raise SweepError(f"no scene for preset {args.preset} in {geom}: {e}") from None
    params = run_parameters(args, scene)
    os.makedirs(args.out, exist_ok=True)
    runs = [Run(e, args, geom, params, scene) for e in args.eps]
    pending = [r for r in runs if not r.finished()]
    skipped = len(runs) - len(pending)
    write_index(args, runs, geom)
    if not args.quiet:
        print(f"[sweep] {len(runs)} runs in {args.out}: {skipped} finished before, "
              f"{len(pending)} to run, {args.jobs} at a time, {args.np} rank(s) each", flush=True)
    if args.dry_run:
        for r in pending:
            print(" ".join(r.cmd))
        return 0
    t0 = time.time()
    running, failed = [], []
    last = 0.0
    while pending or running:
        while pending and len(running) < args.jobs:
            r = pending.pop(0)
            r.start()
            running.append(r)
        time.sleep(0.5)
        for r in list(running):
            state = r.poll()
            if state is None:
                continue
            running.remove(r)
            if state:
                if not args.quiet:
                    print(f"[sweep] eps={r.eps:.3g} finished in {hms(r.wall)} "
                          f"({r.wall / r.time:.1f} s per simulated second)", flush=True)
            else:
                failed.append(r)
                print(f"[sweep] eps={r.eps:.3g} FAILED: see {r.folder}/failed.json",
                      file=sys.stderr, flush=True)
        if not args.quiet and time.time() - last > args.progress and (running or pending):
            print(progress_line(runs, pending, running, t0), flush=True)
            last = time.time()
    write_index(args, runs, geom, wall_total=time.time() - t0)
    if failed:
        print(f"[sweep] {len(failed)} run(s) failed: " +
              ", ".join(r.folder for r in failed), file=sys.stderr)
        return 1
    if not args.no_report:
        from analysis import sweep_report
        sweep_report.main([args.keep or args.out] + (["--quiet"] if args.quiet else []))
    return 0


def write_index(args, runs, geom, wall_total=None):
    """OUT/sweep.json: what analysis.sweep_report reads."""
    path = os.path.join(args.out, "sweep.json")
    old = {}
    if os.path.isfile(path):
        try:
            old = read_json(path)
        except ValueError as exc:
            raise SweepError(f"{path} is unreadable ({exc}): remove it (the sweep writes it "
                             "again; only the wall time it summed is lost)") from None
    index = {"preset": args.preset, "seed": args.seed, "time": args.time,
             "period": args.period, "eps_scale": args.eps_scale, "np": args.np,
             "jobs": args.jobs, "geom": geom, "vars": dict(args.var), "step": run_step(args),
             "runs": [{"eps": r.eps, "eps_run": r.eps_run,
                       "folder": os.path.relpath(r.folder, args.out)} for r in runs],
             "wall_total_s": old.get("wall_total_s", 0.0) + (wall_total or 0.0)}
    write_json_atomic(path, index)
    if args.keep:
        # the runs' wall times are kept per run (done.json); the sweep's total adds the jobs'
        sweep_keep.write_kept_index(args.keep, index,
                                    sweep_keep.kept_wall(args.keep) + (wall_total or 0.0))


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="python3 -m analysis.sweep",
                                 description="The eps sweep of inputs/valve.in (resumable).")
    ap.add_argument("--out", required=True, help="sweep folder (one subfolder per eps)")
    ap.add_argument("--preset", default="tiny", choices=("tiny", "small", "medium", "paper"))
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--geom", help="scene folder (default build/valve/PRESET-sSEED)")
    ap.add_argument("--keep", help="folder of each finished run's small outputs, from which "
                                   "the sweep resumes and the report is made "
                                   "(bench/results/sweep/...; analysis.sweep_keep)")
    ap.add_argument("--eps", type=positive, nargs="+", default=list(DEFAULT_EPS),
                    help="paper-equivalent eps values, J per m (default: %(default)s)")
    ap.add_argument("--eps-scale", choices=("mass", "none"), default="mass",
                    help="eps_run = eps (dx/1e-4)^2 (mass, default) or eps (none)")
    ap.add_argument("--eps-wall", type=eps_wall_option, default="none",
                    help="4-2 attraction sticky-leaflet: none (default, the paper's model), "
                         "same (each run's eps) or a paper-equivalent value (scaled as eps)")
    ap.add_argument("--time", type=positive, default=6.0, help="simulated time per run (s)")
    ap.add_argument("--period", type=positive, default=None,
                    help="contraction cycle (s; default: the scene's)")
    ap.add_argument("--nframes", type=int, default=30, help="dump frames per run")
    ap.add_argument("--jobs", type=int, default=max(1, os.cpu_count() or 1),
                    help="runs at once (default: the number of cores)")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks per run")
    ap.add_argument("--var", type=var_option, action="append", default=[],
                    metavar="NAME=VALUE", help="another -var of inputs/valve.in (repeatable)")
    ap.add_argument("--lmp", default=lmp.default_lmp(),
                    help="LAMMPS binary (default DMPVALVE_LMP, else lmp)")
    ap.add_argument("--mpirun", default=os.environ.get("DMPVALVE_MPIRUN", "mpirun --oversubscribe"),
                    help="MPI launcher with --np > 1 (default DMPVALVE_MPIRUN, else "
                         "mpirun --oversubscribe)")
    ap.add_argument("--progress", type=float, default=30.0, help="seconds between progress lines")
    ap.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    ap.add_argument("--no-report", action="store_true", help="skip analysis.sweep_report")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    if a.jobs < 1 or a.np < 1 or a.nframes < 2:
        ap.error(f"--jobs and --np must be >= 1 and --nframes >= 2 (got jobs={a.jobs}, "
                 f"np={a.np}, nframes={a.nframes})")
    if len(set(a.eps)) != len(a.eps):
        ap.error(f"--eps lists a value twice: {a.eps}")
    reserved = {"eps", "eps_wall", "time", "period", "nframes", "out", "geom", "preset", "seed",
                "dmp_root"}
    clash = reserved & {k for k, _ in a.var}
    if clash:
        ap.error(f"--var {sorted(clash)[0]}=...: set it with its own option (--{sorted(clash)[0]})")
    a.out = os.path.abspath(a.out)
    a.geom = os.path.abspath(a.geom) if a.geom else None
    a.keep = os.path.abspath(a.keep) if a.keep else None
    if a.keep and os.path.realpath(a.keep) == os.path.realpath(a.out):
        ap.error(f"--keep {a.keep} is the --out folder: give the kept outputs a folder of "
                 f"their own")
    a.period = a.period if a.period is not None else scene_default("period", a.preset)
    return a


def main(argv=None):
    args = parse_args(argv)
    try:
        check_folders(args)
        return run_sweep(args)
    except (SweepError, UserError) as e:
        print(f"analysis.sweep: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
